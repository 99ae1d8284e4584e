//! The shadow-map family against the reference: defaults, biases, several lights, cube maps,
//! cascades (scores, shimmer, debug views) and PCSS.

use glam::Vec3;
use penumbra_eval::compare::ResultRow;
use penumbra_eval::shimmer::shimmer;
use penumbra_eval::tune::tune;
use penumbra_render::{REGISTRY, find_technique};

use crate::common::{H, W, run, run_full, score, spec, with_session, with_session_at};

fn wrong(r: &ResultRow) -> f64 {
    r.score.wrong_pct
}

/// The acceptance run on the default scene (640×360, 2048² map): `none` misses every cast
/// shadow (a few percent of the lit-facing pixels, all false light); the shadow map with its
/// default biases gets all but a sliver right; every row is consistent.
#[test]
fn none_and_shadow_map_score_as_documented() {
    let none = &score("default", "none", &[])[0];
    let sm = &score("default", "shadow-map", &[])[0];
    for r in [none, sm] {
        let s = r.score;
        assert!((s.wrong_pct - s.false_shadow_pct - s.false_light_pct).abs() < 1e-9);
        assert_eq!(r.layer, "light");
        assert_eq!(r.light, Some(0));
    }
    assert_eq!(sm.reference, "hard");
    assert_eq!(sm.params["map_size"], 2048);
    assert!(none.score.false_light_pct > 3.0 && none.score.false_shadow_pct == 0.0);
    assert!(wrong(sm) < 3.0, "shadow-map wrong_pct {}", wrong(sm));
    assert!(wrong(sm) < none.score.false_light_pct / 3.0);
}

/// Every cure zeroed, the equal test flips all over lit surfaces: acne is false shadow, an
/// order of magnitude more than with the defaults, not a few pixels.
#[test]
fn zero_bias_shows_acne_as_false_shadow() {
    let good = score("default", "shadow-map", &[])[0]
        .score
        .false_shadow_pct;
    let acne = score(
        "default",
        "shadow-map",
        &["bias=0", "slope_bias=0", "normal_offset=0", "cull=none"],
    )[0]
    .score
    .false_shadow_pct;
    assert!(
        acne > 5.0 * good && acne > 10.0,
        "no bias: {acne} % vs defaults: {good} %"
    );
}

/// The family's bias acceptance (640×360, 2048² map), both sides of every object in the map
/// (`cull=none`: where the biases are the only cure; `cull=auto` stores closed objects' back
/// faces and the tuned bias there is 0): the tuned biases get ≤ 1.5 % wrong; zeroing every
/// cure multiplies false shadow (acne) at least 5×; ten times the tuned bias, or 64 texels
/// where that is less, multiplies false light (peter-panning) at least 3×.
#[test]
fn tune_finds_biases_and_their_artifacts_show_when_pushed() {
    with_session("default", |s| {
        let sm = find_technique("shadow-map").expect("shadow-map");
        let fixed = ["map_size=2048".to_string(), "cull=none".to_string()];
        let t = tune(s, sm, &fixed).expect("tune");
        assert_eq!(t.grid.len(), 175);
        assert!(t.best_wrong_pct <= 1.5, "{}", t.best_wrong_pct);
        let [b, sl, no] = t.best;
        let at = |s: &mut _, bias: f32, slope: f32, offset: f32| {
            let sets = [
                format!("bias={bias}"),
                format!("slope_bias={slope}"),
                format!("normal_offset={offset}"),
                "cull=none".to_string(),
            ];
            let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
            run(s, "shadow-map", &sets).1[0].score
        };
        let tuned = at(s, b, sl, no);
        assert!(tuned.wrong_pct <= 1.5, "{tuned:?}");
        let zero = at(s, 0.0, 0.0, 0.0);
        assert!(zero.false_shadow_pct >= 5.0 * tuned.false_shadow_pct);
        // The tuned constant bias is 0 here (the slope bias does the work, in texels), and
        // ten times 0 is no test: pushed to the peter-panning view's 64 texels instead.
        let pushed = at(s, (10.0 * b).max(64.0), sl, no);
        assert!(
            pushed.false_light_pct >= 3.0 * tuned.false_light_pct,
            "bias {b} texels: {tuned:?}; ×10: {pushed:?}"
        );
    });
}

/// Light is additive: a point light and a sun give one result each per technique, each scored
/// on its own visibility, and the lit image matches the image lit by the reference. An
/// ambient-occlusion technique gives its one ambient row whatever the lights.
#[test]
fn two_lights_give_two_results_and_a_correct_image() {
    let scene = spec("examples/two-lights.toml");
    with_session(&scene, |s| {
        for info in REGISTRY {
            // FLIP is asserted for the two maps: their full run; the rest need only rows.
            let (_, rows) = if matches!(info.name, "shadow-map" | "cube-shadow-map") {
                run_full(s, info.name, &[])
            } else {
                run(s, info.name, &[])
            };
            if info.reference.is_ambient() {
                assert_eq!(rows.len(), 1, "{}", info.name);
                assert_eq!(rows[0].layer, "ambient");
                continue;
            }
            assert_eq!(rows.len(), 2, "{}", info.name);
            if matches!(info.name, "shadow-map" | "cube-shadow-map") {
                for r in &rows {
                    // Each light's own shadows are right, and so is their sum: FLIP against
                    // the image lit with the reference visibility.
                    assert!(wrong(r) < 1.5 && r.flip_mean < 0.02, "{r:?}");
                }
            }
            if info.name == "none" {
                let kinds: Vec<_> = rows.iter().map(|r| r.light_kind).collect();
                assert_eq!(kinds, [Some("point"), Some("directional")]);
            }
        }
    });
}

/// The room's point light through six cube faces (1024² each): ≤ 2 % wrong, and not one wrong
/// pixel in the directions where two faces meet (where the cube's edges project).
#[test]
fn cube_shadow_map_is_right_in_the_room_and_has_no_seams() {
    with_session("room", |s| {
        let (r, rows) = run(s, "cube-shadow-map", &["map_size=1024"]);
        assert!(wrong(&rows[0]) <= 2.0, "{:?}", rows[0]);
        let hard = s
            .reference(penumbra_render::Reference::Hard)
            .expect("hard")
            .values
            .clone();
        let light = s.scene.lights[0].position_ws;
        let f = &r.frame;
        let (mut seam_pixels, mut seam_wrong) = (0, 0);
        for i in 0..hard.len() {
            if hard[i].is_nan() {
                continue;
            }
            let p = Vec3::from_array(f.position[i]);
            if Vec3::from_array(f.normal[i]).dot(light - p) <= 0.0 {
                continue; // attached shadow: not scored
            }
            let a = (p - light).abs();
            let mut c = [a.x, a.y, a.z];
            c.sort_by(|x, y| y.total_cmp(x));
            // Within about 1° of a face boundary: the two largest components nearly equal.
            if (c[0] - c[1]) >= 0.02 * c[0] {
                continue;
            }
            seam_pixels += 1;
            // A wrong pixel on a reference shadow edge is aliasing, not a seam: count only
            // those whose 3×3 neighbourhood in the reference is all lit or all shadowed.
            let (x, y) = ((i % W) as i64, (i / W) as i64);
            let on_edge = (-1..=1).any(|dy| {
                (-1..=1).any(|dx| {
                    let (nx, ny) = (x + dx, y + dy);
                    (0..W as i64).contains(&nx)
                        && (0..H as i64).contains(&ny)
                        && (hard[(ny * W as i64 + nx) as usize] - hard[i]).abs() > 0.5
                })
            });
            if (f.visibility[i] - hard[i]).abs() > 0.5 && !on_edge {
                seam_wrong += 1;
            }
        }
        assert!(
            seam_pixels > 500,
            "the view crosses the cube's edges: {seam_pixels}"
        );
        assert_eq!(
            seam_wrong, 0,
            "{seam_wrong} wrong of {seam_pixels} along the seams"
        );
    });
}

/// Stable cascades do not crawl over the world as the camera moves and turns: over 60 frames
/// their flicker (surface points held still, maps following the camera) is at most a fifth
/// of unstabilised cascades', for the default sample-fitted cascades and for the classic
/// whole-slice fit (bounding spheres), and a shadow map fixed to the scene does not flicker.
/// At 320×180: the bounds are ratios of flicker, which the image size scales alike.
#[test]
fn stabilised_cascades_do_not_shimmer() {
    with_session_at("pillars", (320, 180), 64, |s| {
        let mut flicker = |technique: &str, sets: &[&str]| {
            let info = find_technique(technique).expect("technique");
            let sets: Vec<String> = sets.iter().map(|x| x.to_string()).collect();
            let params = info.params_from(&sets).expect("params");
            shimmer(s, info, &params, 60).expect("shimmer").flicker_pct
        };
        for (fit, crawl) in [("fit=samples", 0.005), ("fit=slice", 0.05)] {
            let stable = flicker("cascaded", &[fit, "stabilize=true"]);
            let unstable = flicker("cascaded", &[fit, "stabilize=false"]);
            assert!(
                unstable > crawl,
                "{fit}: unstabilised cascades crawl: {unstable} %"
            );
            assert!(
                stable <= unstable / 5.0,
                "{fit}: {stable} % vs {unstable} %"
            );
        }
        assert_eq!(
            flicker("shadow-map", &[]),
            0.0,
            "a map fitted to the scene alone never moves"
        );
    });
}

/// The cascades' acceptance on `pillars` (640×360): 4 cascades of 1024² (the defaults) get at
/// most half the wrong pixels of one 2048² shadow map on the same view, fitted to the scene as
/// when the acceptance was set (`frustum=scene`). Against the single map fitted to the
/// casters (issue 28, the default) the cascades do not halve it: 0.096 % to its 0.126 %.
#[test]
fn cascades_on_pillars_halve_the_single_maps_errors() {
    let cascaded = wrong(&score("pillars", "cascaded", &["cascades=4", "map_size=1024"])[0]);
    let single = wrong(&score("pillars", "shadow-map", &["map_size=2048", "frustum=scene"])[0]);
    assert!(
        cascaded <= single / 2.0,
        "cascaded {cascaded} % vs {single} %"
    );
}

/// `debug=cascades` tints the image by cascade: the nearest ground (bottom row) and the far
/// ground (near the horizon) get different tints, and without it nothing is tinted.
#[test]
fn cascade_debug_view_tints_each_cascade() {
    with_session("pillars", |s| {
        let plain = run(s, "cascaded", &[]).0.frame.color;
        let debug = run(s, "cascaded", &["debug=cascades"]).0.frame.color;
        let px = |im: &[u8], x: usize, y: usize| {
            let i = 4 * (y * W + x);
            [im[i], im[i + 1], im[i + 2]]
        };
        let ratio = |d: [u8; 3], p: [u8; 3]| [0, 1, 2].map(|k| d[k] as f32 / p[k].max(1) as f32);
        // The lit ground near the camera: bottom centre; far: just below the horizon.
        let rn = ratio(px(&debug, 320, 350), px(&plain, 320, 350));
        let rf = ratio(px(&debug, 320, 190), px(&plain, 320, 190));
        assert!(
            (0..3).any(|k| (rn[k] - rf[k]).abs() > 0.15),
            "near {rn:?} far {rf:?}"
        );
        assert!(
            rn.iter().chain(&rf).any(|r| *r < 0.9),
            "tinted: {rn:?} {rf:?}"
        );
    });
}

/// `debug=shadow-map` draws the light's maps in the bottom-left corner (six tiles for a cube)
/// and leaves the rest of the image as it was.
#[test]
fn shadow_map_debug_view_draws_in_the_corner_only() {
    with_session("room", |s| {
        let plain = run(s, "cube-shadow-map", &[]).0.frame.color;
        let debug = run(s, "cube-shadow-map", &["debug=shadow-map"])
            .0
            .frame
            .color;
        // Six faces of 120 px (a third of 360) in 3 columns and 2 rows, 8 px from the corner.
        let inside =
            |x: usize, y: usize| (8..8 + 360).contains(&x) && (360 - 8 - 240..360 - 8).contains(&y);
        let (mut changed_in, mut changed_out, mut n_in) = (0, 0, 0);
        for y in 0..H {
            for x in 0..W {
                let i = 4 * (y * W + x);
                let differs = plain[i..i + 3] != debug[i..i + 3];
                if inside(x, y) {
                    n_in += 1;
                    changed_in += differs as usize;
                } else {
                    changed_out += differs as usize;
                }
            }
        }
        assert_eq!(changed_out, 0, "the debug view stays in its corner");
        assert!(
            changed_in > n_in / 2,
            "{changed_in} of {n_in} corner pixels show the maps"
        );
    });
}

/// Contact hardening pays: on the default scene, PCSS's penumbra error is lower than PCF's at
/// the same number of taps (16), and its mean error over all lit-facing pixels stays ≤ 0.05.
#[test]
fn pcss_beats_pcf_in_the_penumbra() {
    let pcf = score("default", "pcf", &["samples=16"])[0].clone();
    let pcss = score("default", "pcss", &["samples=16"])[0].clone();
    assert_eq!(pcss.reference, "area");
    let pen = |r: &ResultRow| r.score.penumbra_mae.expect("a penumbra");
    assert!(pen(&pcss) < pen(&pcf), "pcss {pcss:?} vs pcf {pcf:?}");
    assert!(pcss.score.mae <= 0.05, "{pcss:?}");
    // Soft rows carry the penumbra's zones: inner and outer both present on this scene (the
    // point-light edge runs through every penumbra), their pixels adding up to the penumbra's.
    for r in [&pcf, &pcss] {
        let s = r.score;
        assert!(
            s.inner_penumbra_mae.is_some() && s.outer_penumbra_mae.is_some(),
            "{r:?}"
        );
        assert_eq!(
            s.inner_penumbra_pixels + s.outer_penumbra_pixels,
            s.penumbra_pixels
        );
        assert!(s.umbra_pixels > 0 && s.umbra_false_light_pct.is_some());
    }
    // Hard rows have none.
    let sm = &score("default", "shadow-map", &[])[0];
    assert!(sm.score.inner_penumbra_mae.is_none() && sm.score.umbra_false_light_pct.is_none());
}

/// `debug=moments` (vsm, evsm, msm) draws the first light's blurred moments in a 120 px tile
/// in the bottom-left corner: nothing outside it changes (the visibility neither), it shows
/// the same map as `debug=shadow-map` (black exactly where nothing was drawn, but for the
/// outline, where bilinear moments and nearest depths differ: within 1 % of the tile), and
/// its red marks the spread of depths somewhere (the occluders' outlines against the ground).
#[test]
fn moments_debug_view_shows_the_map_in_the_corner_only() {
    with_session("default", |s| {
        for t in ["vsm", "evsm", "msm"] {
            let plain = run(s, t, &[]).0.frame;
            let moments = run(s, t, &["debug=moments"]).0.frame;
            let depths = run(s, t, &["debug=shadow-map"]).0.frame.color;
            assert_eq!(plain.visibility, moments.visibility, "{t}: visibility");
            let tile =
                |x: usize, y: usize| (8..8 + 120).contains(&x) && (H - 8 - 120..H - 8).contains(&y);
            // The depth view's tile has a border: compare inside it.
            let inner = |x: usize, y: usize| {
                (11..8 + 117).contains(&x) && (H - 8 - 117..H - 11).contains(&y)
            };
            let (mut changed_out, mut mismatched, mut n_inner, mut red) = (0, 0, 0, 0);
            for y in 0..H {
                for x in 0..W {
                    let i = 4 * (y * W + x);
                    let px = &moments.color[i..i + 3];
                    if !tile(x, y) {
                        changed_out += (plain.color[i..i + 3] != *px) as usize;
                    } else if inner(x, y) {
                        n_inner += 1;
                        let black = |p: &[u8]| p.iter().all(|&c| c == 0);
                        mismatched += (black(px) != black(&depths[i..i + 3])) as usize;
                        red += (px[0] as i32 - px[1] as i32 > 80) as usize;
                    }
                }
            }
            eprintln!("{t}: {mismatched} of {n_inner} mismatched, {red} red");
            assert_eq!(changed_out, 0, "{t}: the moments view stays in its corner");
            assert!(
                mismatched * 100 <= n_inner,
                "{t}: {mismatched} of {n_inner} tile pixels disagree with the depth view"
            );
            assert!(red > 0, "{t}: no spread shown");
        }
    });
}

/// `scene` with every length multiplied by `k`: object transforms, light positions and sizes,
/// the camera and its clip planes, the AO radius.
fn scaled(scene: &penumbra_scene::Scene, k: f32) -> penumbra_scene::Scene {
    let mut s = scene.clone();
    let m = glam::Mat4::from_scale(Vec3::splat(k));
    for o in &mut s.objects {
        o.transform = m * o.transform;
    }
    for l in &mut s.lights {
        l.position_ws *= k;
        l.radius *= k;
    }
    let c = &mut s.camera;
    c.position_ws *= k;
    c.target_ws *= k;
    c.near = c.near.map(|n| n * k);
    c.far = c.far.map(|f| f * k);
    s.ambient_occlusion.radius = s.ambient_occlusion.radius.map(|r| r * k);
    s
}

/// Issue 28's scale acceptance: `default` and `examples/models.toml` with every length ×100
/// and ×0.01 score as the originals at the same defaults, within 0.02 pp (the biases are in
/// texels at the receiver and the fit follows the casters: nothing is in metres). The rest is
/// rounding: float positions, the truth's ULP-scaled ray offsets.
#[test]
fn scaled_scenes_score_as_the_originals() {
    use penumbra_eval::{Session, SessionOptions};
    const TECHNIQUES: [&str; 2] = ["shadow-map", "pcf"];
    let mut scenes = vec!["default".to_string()];
    scenes.extend(crate::common::models_example(&spec("examples/models.toml")));
    for name in &scenes {
        let base = penumbra_scene::load_scene(&spec(name)).expect("scene loads");
        let original = with_session(name, |s| TECHNIQUES.map(|t| wrong(&run(s, t, &[]).1[0])));
        for k in [100.0, 0.01] {
            let _turn = crate::common::gpu_turn();
            let opts = SessionOptions::new(W as u32, H as u32, 64);
            let mut s =
                Session::new(crate::common::gpu(), &scaled(&base, k), opts).expect("session");
            for (t, w0) in TECHNIQUES.iter().zip(original) {
                let w = wrong(&run(&mut s, t, &[]).1[0]);
                assert!(
                    (w - w0).abs() <= 0.02,
                    "{name} ×{k} {t}: {w:.4} % vs {w0:.4} % unscaled"
                );
            }
        }
    }
}
