//! `ray-traced` and `rtao`: the GPU's rays (the compute BVH walk) against the CPU reference,
//! from the very same surface points and with the same ray offset.

use penumbra_render::{Reference, find_technique};

use crate::common::{H, W, models_example, spec, with_session, with_session_at};

/// Hard shadows (one ray to each light's centre) are the hard reference's: `wrong_pct` ≤ 0.02 %
/// on `default`, `room`, `pillars` and the shared models (issue 13). The two differ only in
/// their triangle tests (watertight on the GPU) and float rounding; measured 0 wrong pixels on
/// all four at 640 × 360. Any disagreeing pixel is listed with its ray.
#[test]
fn ray_traced_hard_shadows_are_the_references() {
    let mut scenes: Vec<String> = vec!["default".into(), "room".into(), "pillars".into()];
    scenes.extend(models_example(&spec("examples/models.toml")));
    let info = find_technique("ray-traced").expect("registered");
    for scene in &scenes {
        with_session(scene, |s| {
            let params = info.params_from(&[]).expect("defaults");
            assert_eq!(info.reference_for(&params), Reference::Hard);
            let run = s.run_scored(info, params).expect("run");
            let hard = s.reference(Reference::Hard).expect("hard").values.clone();
            let masks = s.masks_for(info);
            let lights = run.scores.len();
            for (l, score) in run.scores.iter().enumerate() {
                let wrong: Vec<String> = (0..W * H)
                    .filter(|&i| masks[l][i])
                    .filter(|&i| {
                        (run.frame.visibility[i * lights + l] - hard[i * lights + l]).abs() > 0.5
                    })
                    .take(10)
                    .map(|i| {
                        format!(
                            "pixel ({}, {}) from {:?} normal {:?} to light {l}: GPU {} CPU {}",
                            i % W,
                            i / W,
                            run.frame.position[i],
                            run.frame.normal[i],
                            run.frame.visibility[i * lights + l],
                            hard[i * lights + l]
                        )
                    })
                    .collect();
                eprintln!(
                    "{scene}: ray-traced light {l} wrong {:.4} %",
                    score.wrong_pct
                );
                assert!(
                    score.wrong_pct <= 0.02,
                    "{scene}: light {l} wrong {} %:\n{}",
                    score.wrong_pct,
                    wrong.join("\n")
                );
            }
        });
    }
}

/// Soft shadows, the emitter sampled as the reference samples it: at 64 samples the penumbra
/// MAE against the area reference (256 samples) is ≤ 0.03 on `default` and the models; at 4
/// samples with the bilateral filter (as wide as the penumbra, estimated from the occluders'
/// distances) ≤ 0.10 (issue 13). Measured 0.018 and 0.018; 0.059 and 0.093 (4 unfiltered:
/// 0.127 and 0.135).
#[test]
fn ray_traced_soft_shadows_converge_to_the_area_reference() {
    let mut scenes: Vec<String> = vec!["default".into()];
    scenes.extend(models_example(&spec("examples/models.toml")));
    let info = find_technique("ray-traced").expect("registered");
    for scene in &scenes {
        with_session_at(scene, (W as u32, H as u32), 256, |s| {
            let pen = |s: &mut penumbra_eval::Session<'static>, sets: &[&str]| {
                let sets: Vec<String> = sets.iter().map(|x| x.to_string()).collect();
                let params = info.params_from(&sets).expect("params");
                assert_eq!(info.reference_for(&params), Reference::Area);
                let run = s.run_scored(info, params).expect("run");
                run.scores[0].penumbra_mae.expect("a penumbra")
            };
            let many = pen(s, &["samples=64"]);
            let few = pen(s, &["samples=4", "denoise=bilateral"]);
            let raw = pen(s, &["samples=4"]);
            eprintln!("{scene}: penumbra MAE 64 {many:.4}, 4 bilateral {few:.4}, 4 raw {raw:.4}");
            assert!(many <= 0.03 && few <= 0.10, "{scene}: {many} {few}");
            assert!(few < raw, "{scene}: the filter must help: {few} vs {raw}");
        });
    }
}

/// `rtao` at 64 rays is the reference's obscurance estimator on the GPU: `ao_mae` ≤ 0.03 on
/// the AO issue's three scenes (issue 13); measured 0.0012, 0.0020, 0.0019 against 256 rays.
#[test]
fn rtao_matches_the_ao_reference() {
    let mut scenes: Vec<String> = vec!["default".into(), "room".into()];
    scenes.extend(models_example(&spec("examples/models.toml")));
    let info = find_technique("rtao").expect("registered");
    for scene in &scenes {
        with_session(scene, |s| {
            let params = info.params_from(&[]).expect("defaults");
            let mae = s.run_scored(info, params).expect("run").scores[0].mae;
            eprintln!("{scene}: rtao ao_mae {mae:.4}");
            assert!(mae <= 0.03, "{scene}: {mae}");
        });
    }
}

/// `hybrid` (PCF classifies, rays decide the unsure pixels) is as right as `ray-traced` —
/// `wrong_pct` within 0.05 percentage points — while tracing at most 20 % of the surface
/// pixels, on `default` and the models (issue 13). Measured at 640 × 360: 0.0015 % wrong with
/// 11.9 % traced; 0.016 % with 9.1 % (ray-traced: 0 on both).
#[test]
fn hybrid_traces_a_fifth_at_most_and_is_as_right_as_rays() {
    let mut scenes: Vec<String> = vec!["default".into()];
    scenes.extend(models_example(&spec("examples/models.toml")));
    for scene in &scenes {
        with_session(scene, |s| {
            let (_, rays) = crate::common::run(s, "ray-traced", &[]);
            // `traced_pct` comes a frame late: the timed frame's.
            let (_, hybrid) = crate::common::run_full(s, "hybrid", &[]);
            let traced = hybrid[0]
                .measures
                .get("traced_pct")
                .copied()
                .expect("traced_pct");
            let (h, r) = (hybrid[0].score.wrong_pct, rays[0].score.wrong_pct);
            eprintln!("{scene}: hybrid wrong {h:.4} % tracing {traced:.2} %, ray-traced {r:.4} %");
            assert!(
                (h - r).abs() <= 0.05 && traced <= 20.0 && traced > 0.0,
                "{scene}: {h} {r} {traced}"
            );
        });
    }
}
