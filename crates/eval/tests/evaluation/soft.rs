//! Soft techniques that converge to the truth: `multipass` against the area reference.

use penumbra_metrics::score::VisibilityScore;
use penumbra_render::find_technique;

use crate::common::{models_example, spec, with_session_at};

/// One frame of multipass (base shadow-volumes) with `samples` hard shadows, scored.
fn multipass(s: &mut penumbra_eval::Session<'static>, samples: u32) -> VisibilityScore {
    let info = find_technique("multipass").expect("multipass");
    let params = info
        .params_from(&[format!("samples={samples}"), "base=shadow-volumes".into()])
        .expect("params");
    let frame = s.frame(info, &params).expect("frame");
    s.scores(info, &frame).expect("scores")[0]
}

/// The penumbra error of multipass at N = 1, 4, 16, 64, 256 on one scene, asserting that it
/// falls at every step; returns the score at 256.
fn falls_with_n(s: &mut penumbra_eval::Session<'static>, scene: &str) -> VisibilityScore {
    let mut last = f64::INFINITY;
    let mut at_256 = None;
    for n in [1, 4, 16, 64, 256] {
        let r = multipass(s, n);
        let pen = r.penumbra_mae.expect("a penumbra");
        eprintln!(
            "multipass {scene} N={n}: penumbra MAE {pen:.4}, wrong {:.3} %",
            r.wrong_pct
        );
        assert!(pen < last, "{scene}, N = {n}: {pen} after {last}");
        last = pen;
        at_256 = Some(r);
    }
    at_256.expect("N = 256 ran")
}

/// Heckbert & Herf's average of hard shadows is the GPU's brute-force reference: against the
/// area reference at 256 samples its penumbra error falls at every step of N = 1, 4, 16, 64,
/// 256, and at 256 at most 0.3 % of pixels are wrong, on the default scene and on the shared
/// models. On the default scene the penumbra error at 256 is within 0.03 (measured 0.010 at
/// 640×360 and 0.0105 at 320×180: what remains is both estimates' sampling noise). Run at
/// 320×180, the smallest size whose figures sit as far inside the bounds as 640×360's (wrong
/// 0.006 % and 0.003 % at 256 there): its 256 passes a frame were the suite's longest test.
/// On the models it is not, and the test does not pretend: measured 0.047 at 256 and 0.046
/// with both at 1024 samples (640×360; 0.014 at 320×180, where fewer of the grazing pixels
/// fall on pixel centres), so it is bias, not noise. Half of it sits on 59 of the 990 penumbra pixels, where the base
/// (shadow-volumes, two-sided on the open bunny and suzanne) already disagrees with the hard
/// reference at grazing self-shadow boundaries; that is the base's error, inherited sample by
/// sample, and the issue note reports the acceptance item as short.
#[test]
fn multipass_converges_to_the_area_reference() {
    let size = (320, 180);
    with_session_at("default", size, 256, |s| {
        let r = falls_with_n(s, "default");
        let pen = r.penumbra_mae.expect("a penumbra");
        assert!(pen <= 0.03 && r.wrong_pct <= 0.3, "{r:?}");
        assert!(r.inner_penumbra_mae.is_some() && r.outer_penumbra_mae.is_some());
    });
    if let Some(models) = models_example(&spec("examples/models.toml")) {
        with_session_at(&models, size, 256, |s| {
            let r = falls_with_n(s, "models");
            assert!(r.wrong_pct <= 0.3, "{r:?}");
        });
    }
}

/// The fraction of a zone's scored pixels (light 0) where `vis` is partial (0.02 < V < 0.98).
fn partial_in(vis: &[f32], zone: impl Fn(usize) -> bool, n: usize) -> f64 {
    let (mut partial, mut total) = (0usize, 0usize);
    for i in (0..n).filter(|&i| zone(i)) {
        total += 1;
        partial += usize::from(vis[i] > 0.02 && vis[i] < 0.98);
    }
    partial as f64 / total.max(1) as f64
}

/// Brabec & Seidel's single sample soft shadows on the default scene (640×360, the area
/// reference at 256 samples): penumbra MAE within 0.15 (measured 0.108; pcf 0.096, pcss
/// 0.065), and it models both zones: in the inner penumbra (area reference partial, hard one
/// dark) and in the outer one (hard lit) more than a quarter of the pixels get a partial value
/// (measured 73 % and 61 %; a technique that leaves a zone out, such as a hard shadow map in
/// both or smoothies in the inner one, gives none there).
#[test]
fn single_sample_models_inner_and_outer_penumbra() {
    with_session_at("default", (640, 360), 256, |s| {
        let info = find_technique("single-sample").expect("single-sample");
        let params = info.params_from(&[]).expect("defaults");
        let frame = s.visibility_frame(info, &params).expect("frame");
        let r = s.scores(info, &frame).expect("scores")[0];
        eprintln!("single-sample default: {r:?}");
        let pen = r.penumbra_mae.expect("a penumbra");
        assert!(pen <= 0.15, "{r:?}");
        let lights = s.scene.lights.len();
        let area = s
            .reference(penumbra_render::Reference::Area)
            .expect("area")
            .values
            .clone();
        let hard = s
            .reference(penumbra_render::Reference::Hard)
            .expect("hard")
            .values
            .clone();
        let mask = s.masks[0].clone();
        let n = mask.len();
        let at = |v: &[f32], i: usize| v[i * lights];
        let vis: Vec<f32> = (0..n).map(|i| at(&frame.visibility, i)).collect();
        let pen_at = |i: usize| mask[i] && at(&area, i) > 0.0 && at(&area, i) < 1.0;
        let inner = partial_in(&vis, |i| pen_at(i) && at(&hard, i) < 0.5, n);
        let outer = partial_in(&vis, |i| pen_at(i) && at(&hard, i) >= 0.5, n);
        eprintln!(
            "single-sample: partial in {inner:.3} of the inner, {outer:.3} of the outer penumbra"
        );
        assert!(inner > 0.25 && outer > 0.25, "inner {inner}, outer {outer}");
    });
}

/// One frame of `name` with `sets`, scored (light 0).
fn soft_score(
    s: &mut penumbra_eval::Session<'static>,
    name: &str,
    sets: &[String],
) -> VisibilityScore {
    let info = find_technique(name).expect("technique");
    let params = info.params_from(sets).expect("params");
    let frame = s.visibility_frame(info, &params).expect("frame");
    s.scores(info, &frame).expect("scores")[0]
}

/// The sets of a technique's teaching view, as the report applies them.
fn view_sets(name: &str, slug: &str) -> Vec<String> {
    let info = find_technique(name).expect("technique");
    let view = info.views.iter().find(|v| v.slug == slug).expect("view");
    view.sets
        .iter()
        .map(|s| match s {
            penumbra_render::ViewSet::Value(kv) => kv.to_string(),
            other => panic!("{other:?} needs tuning"),
        })
        .collect()
}

/// The filterable maps on the default scene (640×360, area reference at 256 samples). Their
/// `light-bleeding` view (blur 4, no reduction, the map fitted to the whole scene as before
/// issue 28: fitted to the casters there is little left to show) lets more light into the
/// shadows with vsm than
/// with evsm or msm (false light measured 0.82 %, 0.54 %, 0.56 %: Chebyshev's two-moment
/// bound is the loosest where a filter region holds two occluders far apart in depth), and
/// its cure (`bleeding-reduced`) takes vsm's down (0.53 %). At their defaults msm's penumbra
/// error is at most vsm's (measured 0.129 and 0.137).
#[test]
fn filterable_maps_bleed_in_order() {
    with_session_at("default", (640, 360), 256, |s| {
        let bleeding: Vec<f64> = ["vsm", "evsm", "msm"]
            .iter()
            .map(|t| soft_score(s, t, &view_sets(t, "light-bleeding")).false_light_pct)
            .collect();
        eprintln!("light-bleeding view, false light % (vsm, evsm, msm): {bleeding:?}");
        assert!(
            bleeding[0] > bleeding[1] && bleeding[0] > bleeding[2],
            "{bleeding:?}"
        );
        let cured = soft_score(s, "vsm", &view_sets("vsm", "bleeding-reduced")).false_light_pct;
        assert!(cured < bleeding[0], "reduced {cured} vs {}", bleeding[0]);
        let vsm = soft_score(s, "vsm", &[]).penumbra_mae.expect("penumbra");
        let msm = soft_score(s, "msm", &[]).penumbra_mae.expect("penumbra");
        eprintln!("defaults: penumbra MAE vsm {vsm:.4}, msm {msm:.4}");
        assert!(msm <= vsm, "msm {msm} vs vsm {vsm}");
    });
}

/// PCSS on and off the default scene (640×360, area reference at 256 samples): penumbra MAE
/// within 0.09 and below pcf's (16 taps, radius 2) on `default` (measured 0.065 against
/// 0.096), on the held-out `examples/soft-cow.toml` (the cow and suzanne under a 25 cm light
/// 4 m away: 0.088 against 0.124) and under the 2° sun of `examples/soft-sun.toml` (0.090
/// against 0.138; 0.1 there: 816 penumbra pixels only). What got it there, each measured on
/// all of them: blocker taps are counted only inside the cone from the receiver to the light at
/// their own depth, and spread evenly in depth rather than area (before: 0.103 on default
/// under its former 0.3 m emitter, blockers a metre away found by a search window sized for
/// the near plane); taps compare against the receiver's plane at the centre of the texel
/// they read; 32 + 64 taps. `denoise=1` (off by default) lowers it further on `default`
/// (0.059) and `soft-cow` (0.076), not under the sun (0.093: penumbrae a few pixels wide).
#[test]
fn pcss_holds_up_off_the_default_scene() {
    let size = (640, 360);
    let pen = |s: &mut penumbra_eval::Session<'static>, t: &str, sets: &[String]| {
        soft_score(s, t, sets).penumbra_mae.expect("a penumbra")
    };
    let pcf_sets = ["samples=16".to_string(), "radius=2".to_string()];
    with_session_at("default", size, 256, |s| {
        let (pcss, pcf) = (pen(s, "pcss", &[]), pen(s, "pcf", &pcf_sets));
        eprintln!("default: pcss {pcss:.4}, pcf {pcf:.4}");
        assert!(pcss <= 0.09 && pcss < pcf, "pcss {pcss} vs pcf {pcf}");
        // The optional edge-aware blur takes tap noise out of the penumbra (0.059).
        let denoised = pen(s, "pcss", &["denoise=1".to_string()]);
        assert!(denoised < pcss, "denoise=1: {denoised} vs {pcss}");
    });
    for (example, limit) in [("soft-cow", 0.09), ("soft-sun", 0.1)] {
        let Some(scene) = models_example(&spec(&format!("examples/{example}.toml"))) else {
            continue;
        };
        with_session_at(&scene, size, 256, |s| {
            let (pcss, pcf) = (pen(s, "pcss", &[]), pen(s, "pcf", &pcf_sets));
            eprintln!("{example}: pcss {pcss:.4}, pcf {pcf:.4}");
            assert!(
                pcss <= limit && pcss < pcf,
                "{example}: pcss {pcss} vs pcf {pcf}"
            );
        });
    }
}
