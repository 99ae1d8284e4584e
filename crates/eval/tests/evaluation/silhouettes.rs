//! Soft shadows from silhouettes: `soft-shadow-volumes` and `smoothies` against the area
//! reference.

use penumbra_metrics::score::VisibilityScore;
use penumbra_render::find_technique;

use crate::common::{models_example, spec, with_session_at};

/// One frame of `name` with `sets`: its visibility (light 0 of every pixel) and its score.
fn frame_of(
    s: &mut penumbra_eval::Session<'static>,
    name: &str,
    sets: &[&str],
) -> (Vec<f32>, VisibilityScore) {
    let info = find_technique(name).expect("technique");
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let params = info.params_from(&sets).expect("params");
    let frame = s.visibility_frame(info, &params).expect("frame");
    let score = s.scores(info, &frame).expect("scores")[0];
    let lights = s.scene.lights.len();
    let vis = frame.visibility.iter().step_by(lights).copied().collect();
    (vis, score)
}

/// Soft shadow volumes (640×360, the area reference at 256 samples) on `default`, on the
/// shared models (`examples/models.toml`: open, holed, seamed meshes) and with the camera
/// standing in a penumbra (`examples/camera-in-penumbra.toml`, where a wedge holds the camera
/// and is drawn full-screen): penumbra MAE within 0.06, each zone within 0.08, at most 0.3 %
/// of pixels wrong, and below pcss's penumbra MAE on every one. Measured: 0.011 (pcss 0.065),
/// 0.051 (pcss 0.149), 0.008 (pcss 0.075). What is left on the models is the method's own
/// error: one silhouette (the centre's) for the whole light, and penumbrae of different
/// loops summed where they overlap.
#[test]
fn soft_shadow_volumes_beat_pcss_on_every_scene() {
    let mut scenes = vec![
        "default".to_string(),
        spec("examples/camera-in-penumbra.toml"),
    ];
    scenes.extend(models_example(&spec("examples/models.toml")));
    for scene in scenes {
        with_session_at(&scene, (640, 360), 256, |s| {
            let (_, ssv) = frame_of(s, "soft-shadow-volumes", &[]);
            let (_, pcss) = frame_of(s, "pcss", &[]);
            let pen = ssv.penumbra_mae.expect("a penumbra");
            let pcss_pen = pcss.penumbra_mae.expect("a penumbra");
            eprintln!("{scene}: soft-shadow-volumes {ssv:?}; pcss penumbra {pcss_pen:.4}");
            let zones = [ssv.inner_penumbra_mae, ssv.outer_penumbra_mae];
            assert!(
                pen <= 0.06 && pen < pcss_pen,
                "{scene}: {pen} vs pcss {pcss_pen}"
            );
            assert!(
                zones.iter().all(|z| z.is_some_and(|z| z <= 0.08)),
                "{scene}: {zones:?}"
            );
            assert!(ssv.wrong_pct <= 0.3, "{scene}: {ssv:?}");
        });
    }
}

/// The wedges built by the compute shader and by the CPU reference give the same visibility:
/// MAE within 0.001 over every surface pixel, on the default scene and with the camera inside
/// a wedge (measured 0: the same records, bit for bit, drawn by the same passes).
#[test]
fn gpu_and_cpu_wedges_give_the_same_visibility() {
    for scene in [
        "default".to_string(),
        spec("examples/camera-in-penumbra.toml"),
    ] {
        with_session_at(&scene, (640, 360), 256, |s| {
            let (gpu, _) = frame_of(s, "soft-shadow-volumes", &["extrusion=gpu"]);
            let (cpu, _) = frame_of(s, "soft-shadow-volumes", &["extrusion=cpu"]);
            let mask = &s.masks[0];
            let (mut sum, mut n) = (0.0f64, 0usize);
            for i in (0..mask.len()).filter(|&i| mask[i]) {
                sum += (gpu[i] - cpu[i]).abs() as f64;
                n += 1;
            }
            let mae = sum / n.max(1) as f64;
            eprintln!("{scene}: gpu vs cpu wedges, MAE {mae:.6} over {n} pixels");
            assert!(n > 1000 && mae <= 0.001, "{scene}: {mae}");
        });
    }
}

/// Smoothies (640×360, the area reference at 256 samples) model the outer penumbra only: on
/// `default` its error there is within 0.10 (measured 0.032), and its inner-penumbra error is
/// larger than the outer one (measured 0.20), because the method never lightens the hard
/// shadow: the inner penumbra, lit by part of the light, stays as dark as the umbra. The same
/// holds off the default scene, on the cow and suzanne under a point light and a 2° sun
/// (outer 0.040 and 0.045). The paper's linear ramp (`falloff=linear`, from 0 at the hard
/// edge where the truth is 1/2) is worse in the outer penumbra than the default disc falloff.
#[test]
fn smoothies_model_the_outer_penumbra_only() {
    let mut scenes = vec!["default".to_string()];
    for example in ["soft-cow", "soft-sun"] {
        scenes.extend(models_example(&spec(&format!("examples/{example}.toml"))));
    }
    for (k, scene) in scenes.iter().enumerate() {
        with_session_at(scene, (640, 360), 256, |s| {
            let (_, r) = frame_of(s, "smoothies", &[]);
            eprintln!("{scene}: smoothies {r:?}");
            let (inner, outer) = (
                r.inner_penumbra_mae.expect("inner"),
                r.outer_penumbra_mae.expect("outer"),
            );
            assert!(
                outer <= 0.10 && inner > outer,
                "{scene}: inner {inner}, outer {outer}"
            );
            if k == 0 {
                let (_, linear) = frame_of(s, "smoothies", &["falloff=linear"]);
                let lin = linear.outer_penumbra_mae.expect("outer");
                eprintln!("{scene}: falloff=linear outer {lin:.4}");
                assert!(lin > outer, "linear {lin} vs disc {outer}");
            }
        });
    }
}

/// Several lights, one layer each (`examples/two-lights.toml`: a 10 cm point light and a 0.5°
/// sun): soft shadow volumes keep every layer's penumbra MAE within 0.06 (measured
/// 0.019 and 0.046) and smoothies every layer's outer penumbra within 0.10 (0.032, 0.038); the
/// wedge and smoothie buffers are shared by the lights in turn, so a light that reused another's
/// would fail here.
#[test]
fn silhouette_techniques_shade_every_light() {
    with_session_at(&spec("examples/two-lights.toml"), (640, 360), 256, |s| {
        assert!(s.scene.lights.len() >= 2);
        for (name, zone, limit) in [("soft-shadow-volumes", 0, 0.06), ("smoothies", 2, 0.10)] {
            let info = find_technique(name).expect("technique");
            let params = info.params_from(&[]).expect("params");
            let frame = s.visibility_frame(info, &params).expect("frame");
            for (l, r) in s.scores(info, &frame).expect("scores").iter().enumerate() {
                let e = [r.penumbra_mae, r.inner_penumbra_mae, r.outer_penumbra_mae][zone];
                eprintln!("two-lights, {name}, light {l}: {r:?}");
                assert!(e.is_some_and(|e| e <= limit), "{name} light {l}: {e:?}");
            }
        }
    });
}
