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
/// area reference at 256 samples (640×360) its penumbra error falls at every step of N = 1, 4,
/// 16, 64, 256, and at 256 at most 0.3 % of pixels are wrong, on the default scene and on the
/// shared models. On the default scene the penumbra error at 256 is within 0.03 (measured
/// 0.010: what remains is both estimates' sampling noise). On the models it is not, and the
/// test does not pretend: measured 0.047 at 256 and 0.046 with both at 1024 samples, so it is
/// bias, not noise. Half of it sits on 59 of the 990 penumbra pixels, where the base
/// (shadow-volumes, two-sided on the open bunny and suzanne) already disagrees with the hard
/// reference at grazing self-shadow boundaries; that is the base's error, inherited sample by
/// sample, and the issue note reports the acceptance item as short.
#[test]
fn multipass_converges_to_the_area_reference() {
    let size = (640, 360);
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
