//! Ambient-occlusion techniques against the ray-traced obscurance (`reference_ao`), every
//! technique whose reference is `ao` at once: the tests hold for each AO technique the
//! registry lists.

use penumbra_render::{REGISTRY, Reference, TechniqueInfo};

use crate::common::{spec, with_session, with_session_at};

fn ao_techniques() -> Vec<&'static TechniqueInfo> {
    REGISTRY
        .iter()
        .filter(|t| t.reference == Reference::Ao)
        .collect()
}

/// One frame's ambient layer of `info` at its defaults.
fn ambient_of(s: &mut penumbra_eval::Session<'static>, info: &'static TechniqueInfo) -> Vec<f32> {
    let params = info.params_from(&[]).expect("defaults");
    s.run_scored(info, params).expect("run").frame.ambient
}

/// An open plane with nothing above it has nothing to occlude its ambient light: every AO
/// technique gives 1 within 0.02 on every surface pixel of it.
#[test]
fn an_open_plane_is_unoccluded() {
    let techniques = ao_techniques();
    assert!(!techniques.is_empty());
    with_session(
        &spec("crates/eval/tests/evaluation/scenes/open-plane.toml"),
        |s| {
            let reference = s.reference(Reference::Ao).expect("ao").values.clone();
            for info in techniques {
                let ao = ambient_of(s, info);
                let (mut worst, mut n) = (0.0f32, 0usize);
                for (a, r) in ao.iter().zip(&reference) {
                    if !r.is_nan() {
                        worst = worst.max((a - 1.0).abs());
                        n += 1;
                    }
                }
                eprintln!(
                    "{}: open plane, worst |AO − 1| {worst:.4} over {n} pixels",
                    info.name
                );
                assert!(n > 10_000 && worst <= 0.02, "{}: {worst}", info.name);
            }
        },
    );
}

/// AO techniques that see other objects. `ao-self` is a mesh's occlusion of itself, blind to
/// every other object by design (issue 12, item 5), and the room's corners lie between
/// separate objects (a floor box and a wall box meet there): it cannot darken them, and its
/// own test is a lone closed mesh instead.
fn inter_object_ao_techniques() -> Vec<&'static TechniqueInfo> {
    ao_techniques()
        .into_iter()
        .filter(|t| t.name != "ao-self")
        .collect()
}

/// In the room's corners (where the reference's obscurance is below 0.6) every AO technique
/// that sees other objects darkens: its mean AO there is below 0.95 and at least 0.05 below
/// its mean on the open surfaces (reference above 0.95).
#[test]
fn the_rooms_corners_darken() {
    with_session("room", |s| {
        let reference = s.reference(Reference::Ao).expect("ao").values.clone();
        for info in inter_object_ao_techniques() {
            let ao = ambient_of(s, info);
            let mean_where = |pick: &dyn Fn(f32) -> bool| {
                let (mut sum, mut n) = (0.0f64, 0usize);
                for (a, r) in ao.iter().zip(&reference) {
                    if !r.is_nan() && pick(*r) {
                        sum += *a as f64;
                        n += 1;
                    }
                }
                (sum / n.max(1) as f64, n)
            };
            let (corners, nc) = mean_where(&|r| r < 0.6);
            let (open, no) = mean_where(&|r| r > 0.95);
            eprintln!(
                "{}: room corners {corners:.3} ({nc} px), open {open:.3} ({no} px)",
                info.name
            );
            assert!(nc > 500 && no > 10_000);
            assert!(corners < 0.95 && corners < open - 0.05, "{}", info.name);
        }
    });
}

/// `debug=ao` draws the ambient layer itself: the image's bytes are the layer's values (within
/// the 8-bit and f16 roundings), for every AO technique.
#[test]
fn the_ao_debug_view_shows_the_ambient_layer() {
    with_session("room", |s| {
        for info in ao_techniques() {
            let params = info.params_from(&["debug=ao".into()]).expect("debug");
            let frame = s.run_scored(info, params).expect("run").frame;
            let mut worst = 0.0f32;
            for (i, a) in frame.ambient.iter().enumerate() {
                if a.is_finite() {
                    worst =
                        worst.max((frame.color[4 * i] as f32 / 255.0 - a.clamp(0.0, 1.0)).abs());
                }
            }
            assert!(worst <= 2.5 / 255.0, "{}: {worst}", info.name);
        }
    });
}

/// GTAO at its defaults (medium: 2 slices x 2 steps) scores better than SSAO against the
/// ray-traced obscurance where both see the same occluders (`default`: objects on a floor;
/// `room`: corners, a table, boxes), and within issue 12's bound of 0.07. Measured at 640 x 360
/// with 256 AO rays: 0.011 vs 0.012 on default, 0.022 vs 0.025 on room; the suite's reference
/// is the same for both, so the order holds whatever its noise.
#[test]
fn gtao_beats_ssao() {
    for scene in ["default", "room"] {
        with_session(scene, |s| {
            let mae = |s: &mut penumbra_eval::Session<'static>, name: &str| {
                let info = penumbra_render::find_technique(name).expect("registered");
                let params = info.params_from(&[]).expect("defaults");
                s.run_scored(info, params).expect("run").scores[0].mae
            };
            let (gtao, ssao) = (mae(s, "gtao"), mae(s, "ssao"));
            eprintln!("{scene}: gtao ao_mae {gtao:.4}, ssao {ssao:.4}");
            assert!(
                gtao <= 0.07 && gtao < ssao,
                "{scene}: gtao {gtao} ssao {ssao}"
            );
        });
    }
}

/// `ao-object` (256 rays per vertex, the reference's own estimator at the vertices) is within
/// issue 12's bound of 0.04 on `default` and `room`, and baking against occluders simplified to
/// 25 % of their triangles costs at most 0.01 more. Measured at 640 x 360 against 256 AO rays:
/// 0.006 and 0.011 on default, 0.013 and 0.016 on room.
#[test]
fn ao_object_matches_and_simplifying_costs_little() {
    for scene in ["default", "room"] {
        with_session(scene, |s| {
            let info = penumbra_render::find_technique("ao-object").expect("registered");
            let mut mae = |sets: &[String]| {
                let params = info.params_from(sets).expect("params");
                s.run_scored(info, params).expect("run").scores[0].mae
            };
            let full = mae(&[]);
            let simplified = mae(&["simplify=0.25".into()]);
            eprintln!("{scene}: ao-object ao_mae {full:.4}, simplified to 25 % {simplified:.4}");
            assert!(full <= 0.04, "{scene}: {full}");
            assert!(simplified - full <= 0.01, "{scene}: {full} → {simplified}");
        });
    }
}

/// `ao-self` on what it is for, one closed mesh with nothing else within the AO radius (a
/// torus facing itself across its hole): `ao_mae` within issue 12's 0.10, and closer to the
/// reference than a constant 1 (no AO at all) is, so the one-ring's concavity carries real
/// information. Measured at 640 x 360, 256 AO rays: 0.0015 against 0.0046 for the constant;
/// on `spot` alone (../shared/models) 0.015 against 0.021.
#[test]
fn ao_self_on_a_lone_closed_mesh() {
    with_session(
        &spec("crates/eval/tests/evaluation/scenes/lone-torus.toml"),
        |s| {
            let reference = s.reference(Reference::Ao).expect("ao").values.clone();
            let info = penumbra_render::find_technique("ao-self").expect("registered");
            let params = info.params_from(&[]).expect("defaults");
            let run = s.run_scored(info, params).expect("run");
            let mae = run.scores[0].mae;
            let (mut open, mut n) = (0.0f64, 0usize);
            for r in reference.iter().filter(|r| !r.is_nan()) {
                open += (1.0 - *r as f64).abs();
                n += 1;
            }
            let constant = open / n.max(1) as f64;
            eprintln!("lone torus: ao-self ao_mae {mae:.4}, a constant 1 {constant:.4} ({n} px)");
            assert!(n > 10_000);
            assert!(
                mae <= 0.10 && (mae as f64) < constant,
                "{mae} vs {constant}"
            );
        },
    );
}

/// `tune` for an AO technique searches its radius scale, bias and intensity against the traced
/// obscurance: the full grid (6 values each), whose point at the defaults scores what a plain
/// run at the defaults scores and whose best parameters, run again, score its best; and the
/// bias curve shows SSAO's own artifact: with no bias every surface occludes itself (its
/// sample points sit on the surface, half of them "behind" it by rounding), at least five
/// times worse than the best (measured 0.116 against 0.010 at 640×360, 0.193 against 0.0097 at
/// the 320×180 it runs at).
#[test]
fn tune_searches_an_ao_techniques_knobs() {
    // 320×180: 216 frames of SSAO; the bounds are the grid's own equalities and a ratio.
    with_session_at("default", (320, 180), 64, |s| {
        let info = penumbra_render::find_technique("ssao").expect("registered");
        let t = penumbra_eval::tune_ao::tune_ao(s, info, &[]).expect("tune");
        let names: Vec<&str> = t.axes.iter().map(|(n, _)| *n).collect();
        assert_eq!(names, ["radius_scale", "bias", "intensity"]);
        assert_eq!(t.grid.len(), 6 * 6 * 6);
        let plain = ambient_mae(s, info, &[]);
        assert!(
            (t.default_ao_mae - plain).abs() < 1e-9,
            "{} vs {plain}",
            t.default_ao_mae
        );
        let again = s
            .run_scored(info, t.best_params.clone())
            .expect("run")
            .scores[0]
            .mae;
        assert!(
            (again - t.best_ao_mae).abs() < 1e-9,
            "{again} vs {}",
            t.best_ao_mae
        );
        let no_bias = t
            .curve(1)
            .iter()
            .find(|(v, _)| *v == 0.0)
            .expect("bias 0")
            .1;
        eprintln!(
            "ssao tune: best {:.4}, defaults {:.4}, bias 0 {no_bias:.4}",
            t.best_ao_mae, t.default_ao_mae
        );
        assert!(t.best_ao_mae <= t.default_ao_mae && no_bias > 5.0 * t.best_ao_mae);
    });
}

fn ambient_mae(
    s: &mut penumbra_eval::Session<'static>,
    info: &'static TechniqueInfo,
    sets: &[String],
) -> f64 {
    let params = info.params_from(sets).expect("params");
    s.run_scored(info, params).expect("run").scores[0].mae
}
