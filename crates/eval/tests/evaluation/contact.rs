//! Contact shadows (`contact`, every member of the shadow-map family): a short march toward
//! the light through the G-buffer, multiplied into the map's visibility, at the family's one
//! default set (16 steps, 2 % of the camera distance, 3 % thickness), at 640×360.

use crate::common::{models_example, run, spec, with_session};

const MEMBERS: [&str; 3] = ["shadow-map", "pcf", "vsm"];

/// (false light %, false shadow %) of each light of `technique` with `sets` on `scene`.
fn errors(scene: &str, technique: &str, sets: &[&str]) -> Vec<(f64, f64)> {
    with_session(scene, |s| {
        run(s, technique, sets)
            .1
            .iter()
            .map(|r| (r.score.false_light_pct, r.score.false_shadow_pct))
            .collect()
    })
}

/// The march only darkens, so false light never grows (an exact property of the product);
/// false shadow grows by at most 0.02 pp (the acceptance bound: the march's tests, the
/// seen surface facing away from the light, the sample behind its plane, within the
/// thickness, reject the lit surfaces it passes behind; measured +0.000 on default, +0.004
/// on pillars, +0.000 on the bunny, +0.001 on models, +0.005 on soft-cow).
fn assert_no_harm(scene: &str) {
    for t in MEMBERS {
        let off = errors(scene, t, &["contact=off"]);
        let on = errors(scene, t, &["contact=on"]);
        for ((fl0, fs0), (fl1, fs1)) in off.iter().zip(&on) {
            eprintln!(
                "{scene} {t}: false light {fl0:.4} -> {fl1:.4}, false shadow {fs0:.4} -> {fs1:.4}"
            );
            assert!(fl1 <= fl0, "{scene} {t}: false light grew {fl0} -> {fl1}");
            assert!(
                fs1 - fs0 <= 0.02,
                "{scene} {t}: false shadow {fs0} -> {fs1}"
            );
        }
    }
}

#[test]
fn contact_does_no_harm_on_default() {
    assert_no_harm("default");
}

#[test]
fn contact_does_no_harm_on_the_mesh_examples() {
    for example in ["examples/bunny.toml", "examples/models.toml"] {
        if let Some(scene) = models_example(&spec(example)) {
            assert_no_harm(&scene);
        }
    }
}

/// On pillars the maps lose the beams' shadow where they meet the pillars (bias, texels):
/// the march brings it back. pcf's false light at least halved (the acceptance: 0.136 →
/// 0.022 % measured), shadow-map's cut by more than a third (0.078 → 0.042 %: short of
/// halved, what is left lies farther from the beams than the march reaches), and the
/// false shadow bound holds there too.
#[test]
fn contact_restores_the_joints_on_pillars() {
    assert_no_harm("pillars");
    let fl = |t: &str, c: &str| errors("pillars", t, &[c])[0].0;
    let (pcf_off, pcf_on) = (fl("pcf", "contact=off"), fl("pcf", "contact=on"));
    assert!(pcf_on <= 0.5 * pcf_off, "pcf: {pcf_off} -> {pcf_on}");
    let (sm_off, sm_on) = (
        fl("shadow-map", "contact=off"),
        fl("shadow-map", "contact=on"),
    );
    assert!(sm_on <= 0.65 * sm_off, "shadow-map: {sm_off} -> {sm_on}");
}

/// `contact=only` is the march alone: it finds some shadow (the box's foot on default, the
/// beams' joints), but it is nearly a subset of the truth's: its false shadow (where the
/// truth is lit) ≤ 0.02 % of the surface, while it misses most of the shadow (false light
/// well above the map's: screen-space shadows cannot see long shadows).
#[test]
fn contact_alone_is_a_subset_of_the_shadow() {
    for scene in ["default", "pillars"] {
        let map = errors(scene, "shadow-map", &["contact=off"])[0];
        let (fl, fs) = errors(scene, "shadow-map", &["contact=only"])[0];
        eprintln!("{scene}: contact alone: false light {fl:.3} %, false shadow {fs:.4} %");
        assert!(
            fs <= 0.02,
            "{scene}: contact alone shadows lit points: {fs}"
        );
        assert!(
            fl > 10.0 * map.0.max(0.1),
            "{scene}: {fl} against the map's {}",
            map.0
        );
    }
}
