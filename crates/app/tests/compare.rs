//! End-to-end tests of `penumbra compare` and `penumbra report` on the default scene.

mod common;
use common::{image_rgb, json, run, tmpdir};

use std::path::PathBuf;
use std::process::Command;

use glam::Vec3;

fn result<'a>(j: &'a serde_json::Value, technique: &str) -> &'a serde_json::Value {
    j["results"]
        .as_array()
        .expect("results")
        .iter()
        .find(|r| r["technique"] == technique)
        .unwrap_or_else(|| panic!("no result for {technique}"))
}

/// The acceptance run: 640×360, every technique, a 2048² map.
#[test]
fn compare_all_scores_none_and_shadow_map_as_documented() {
    let d = tmpdir("all");
    run(
        &d,
        &[
            "compare",
            "--scene",
            "default",
            "--technique",
            "all",
            "--json",
            "r.json",
            "--out-dir",
            "out",
        ],
    );
    let j = json(&d.join("r.json"));
    for key in ["scene", "width", "height", "backend", "adapter", "results"] {
        assert!(!j[key].is_null(), "top-level field {key}");
    }
    assert_eq!(j["width"], 640);
    for r in j["results"].as_array().expect("results") {
        for key in [
            "technique",
            "params",
            "light",
            "reference",
            "wrong_pct",
            "false_shadow_pct",
            "false_light_pct",
            "mae",
            "penumbra_mae",
            "flip_mean",
            "wall_ms",
            "gpu_ms",
        ] {
            assert!(r.get(key).is_some(), "result field {key} in {r}");
        }
        let (w, s, l) = (
            r["wrong_pct"].as_f64(),
            r["false_shadow_pct"].as_f64(),
            r["false_light_pct"].as_f64(),
        );
        assert!(
            (w.expect("w") - s.expect("s") - l.expect("l")).abs() < 1e-9,
            "wrong = false shadow + false light"
        );
    }
    let none = result(&j, "none");
    let sm = result(&j, "shadow-map");
    assert_eq!(sm["reference"], "hard");
    assert_eq!(sm["params"]["map_size"], 2048);
    // `none` misses every cast shadow the light faces: in the default scene a few percent of
    // the lit-facing pixels, all of them false light.
    let none_fl = none["false_light_pct"].as_f64().expect("number");
    assert!(none_fl > 3.0 && none["false_shadow_pct"] == 0.0, "{none}");
    // The shadow map with its default bias gets all but a sliver right (the acceptance bound).
    let sm_wrong = sm["wrong_pct"].as_f64().expect("number");
    assert!(sm_wrong < 3.0, "shadow-map wrong_pct {sm_wrong}");
    assert!(sm_wrong < none_fl / 3.0);
    for f in [
        "reference_hard.npy",
        "reference_area.npy",
        "reference_hard.png",
        "reference_area.png",
        "shadow-map/image.png",
        "shadow-map/heatmap.png",
        "shadow-map/position.npy",
        "shadow-map/normal.npy",
        "shadow-map/visibility.npy",
        "none/heatmap.png",
    ] {
        assert!(d.join("out").join(f).exists(), "{f}");
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn zero_bias_shows_acne_as_false_shadow() {
    let d = tmpdir("acne");
    let base = [
        "compare",
        "--technique",
        "shadow-map",
        "--width",
        "320",
        "--height",
        "180",
        "--samples",
        "4",
    ];
    run(&d, &[&base[..], &["--json", "a.json"]].concat());
    // Every cure zeroed: constant bias, slope-scaled bias, normal offset.
    let zero = [
        "--set",
        "bias=0",
        "--set",
        "slope_bias=0",
        "--set",
        "normal_offset=0",
    ];
    run(&d, &[&base[..], &zero, &["--json", "b.json"]].concat());
    let fs = |f: &str| {
        result(&json(&d.join(f)), "shadow-map")["false_shadow_pct"]
            .as_f64()
            .expect("number")
    };
    let (good, acne) = (fs("a.json"), fs("b.json"));
    // Self-shadowing everywhere the equal test flips: an order of magnitude, not a few pixels.
    assert!(
        acne > 5.0 * good && acne > 10.0,
        "no bias: {acne} % vs defaults: {good} %"
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn reference_hard_agrees_with_a_brute_force_ray_cast() {
    let d = tmpdir("brute");
    run(
        &d,
        &[
            "compare",
            "--technique",
            "none",
            "--width",
            "320",
            "--height",
            "180",
            "--samples",
            "4",
            "--json",
            "r.json",
            "--out-dir",
            "out",
        ],
    );
    let (shape, hard) =
        penumbra_metrics::read_npy_f32(&d.join("out/reference_hard.npy")).expect("npy");
    assert_eq!(shape, vec![180, 320, 1]);
    let (_, pos) = penumbra_metrics::read_npy_f32(&d.join("out/none/position.npy")).expect("npy");
    let (_, nrm) = penumbra_metrics::read_npy_f32(&d.join("out/none/normal.npy")).expect("npy");
    let scene = penumbra_scene::load_scene("default").expect("scene");
    let tris = scene.triangles_ws();
    let light = &scene.lights[0];
    // Same ray offset as the reference documents: 1e-4 of the scene's diagonal.
    let eps = scene.bounds_ws().extent().length() * 1e-4;
    let mut rng = 12345u64;
    let (mut checked, mut shadowed, mut disagree) = (0, 0, 0);
    while checked < 400 {
        rng = rng
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let i = (rng >> 33) as usize % hard.len();
        if hard[i].is_nan() {
            continue;
        }
        let p = Vec3::from_slice(&pos[3 * i..3 * i + 3]);
        let n = Vec3::from_slice(&nrm[3 * i..3 * i + 3]);
        let o = p + n * eps;
        let to = light.position_ws - o;
        // An independent ray cast: every triangle tested, no BVH.
        let blocked =
            penumbra_reference::brute_force_occluded(&tris, o, to.normalize(), to.length());
        checked += 1;
        shadowed += blocked as u32;
        if blocked != (hard[i] == 0.0) {
            disagree += 1;
        }
    }
    assert!(
        shadowed > 10,
        "the sample includes shadowed pixels: {shadowed}"
    );
    // Two independent intersection routines may split a ray that grazes a shared edge
    // exactly; 400 random pixels should not contain one.
    assert_eq!(disagree, 0, "{disagree} of {checked} pixels disagree");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn report_writes_an_offline_page_with_all_its_images() {
    let d = tmpdir("report");
    run(
        &d,
        &[
            "report",
            "--out",
            "rep",
            "--width",
            "320",
            "--height",
            "180",
            "--samples",
            "4",
        ],
    );
    let html = std::fs::read_to_string(d.join("rep/index.html")).expect("index.html");
    assert!(
        !html.contains("src=\"http") && !html.contains("href=\"http"),
        "no network links"
    );
    let mut images = 0;
    for part in html.split("src=\"").skip(1) {
        let src = &part[..part.find('"').expect("closing quote")];
        assert!(d.join("rep").join(src).exists(), "missing image {src}");
        images += 1;
    }
    // Two references, image and heat map for each technique, three heat maps of shadow-map
    // artifacts provoked on purpose (acne, peter-panning, front-face culling), and three
    // views of the stencil techniques (double blending, blending once, volume overdraw).
    let techniques = penumbra_render_names();
    assert_eq!(images, 2 + 2 * techniques + 3 + 3, "{images} images");
    assert!(html.contains("peter-panning") && html.contains("Bias tuning"));
    assert!(html.contains("double-blending") && html.contains("volume-overdraw"));
    assert!(html.contains("<svg") && html.contains("sortable"));
    let all = json(&d.join("rep/results.json"));
    assert_eq!(all.as_array().map(|a| a.len()), Some(1));
    std::fs::remove_dir_all(&d).ok();
}

fn penumbra_render_names() -> usize {
    let out = Command::new(env!("CARGO_BIN_EXE_penumbra"))
        .arg("list")
        .output()
        .expect("list");
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter(|l| !l.starts_with(' '))
        .count()
}

/// The acceptance of the shadow-map family's biases, at 640×360 with a 2048² map: the tuned
/// biases get ≤ 1.5 % wrong; zeroing every cure multiplies false shadow (acne) at least 5×;
/// ten times the tuned bias multiplies false light (peter-panning) at least 3×.
#[test]
fn tune_finds_biases_and_their_artifacts_show_when_pushed() {
    let d = tmpdir("tune");
    run(
        &d,
        &[
            "tune",
            "--scene",
            "default",
            "--technique",
            "shadow-map",
            "--set",
            "map_size=2048",
            "--json",
            "t.json",
        ],
    );
    let t = json(&d.join("t.json"));
    let best = &t["best"];
    let (b, s, n) = (
        best["bias"].as_f64().expect("bias"),
        best["slope_bias"].as_f64().expect("slope_bias"),
        best["normal_offset"].as_f64().expect("normal_offset"),
    );
    assert!(t["best_wrong_pct"].as_f64().expect("wrong") <= 1.5, "{t}");
    assert_eq!(t["grid"].as_array().map(|g| g.len()), Some(175));
    let score = |bias: f64, slope: f64, offset: f64, out: &str| {
        let sets = [
            format!("bias={bias}"),
            format!("slope_bias={slope}"),
            format!("normal_offset={offset}"),
        ];
        let mut args = vec![
            "compare",
            "--technique",
            "shadow-map",
            "--samples",
            "1",
            "--json",
            out,
        ];
        for s in &sets {
            args.extend(["--set", s.as_str()]);
        }
        run(&d, &args);
        result(&json(&d.join(out)), "shadow-map").clone()
    };
    let tuned = score(b, s, n, "tuned.json");
    assert!(tuned["wrong_pct"].as_f64().expect("w") <= 1.5, "{tuned}");
    let zero = score(0.0, 0.0, 0.0, "zero.json");
    let f = |r: &serde_json::Value, k: &str| r[k].as_f64().expect("number");
    assert!(
        f(&zero, "false_shadow_pct") >= 5.0 * f(&tuned, "false_shadow_pct"),
        "acne: {zero} vs {tuned}"
    );
    let pushed = score(10.0 * b, s, n, "pushed.json");
    assert!(
        f(&pushed, "false_light_pct") >= 3.0 * f(&tuned, "false_light_pct"),
        "peter-panning: {pushed} vs {tuned}"
    );
    std::fs::remove_dir_all(&d).ok();
}

/// Light is additive: a point light and a sun give one result each per technique, each scored
/// on its own visibility, and the lit image matches the image lit by the reference.
#[test]
fn two_lights_give_two_results_and_a_correct_image() {
    let d = tmpdir("two");
    let scene = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/two-lights.toml");
    let scene = scene.to_str().expect("utf8 path");
    run(
        &d,
        &[
            "compare",
            "--scene",
            scene,
            "--technique",
            "all",
            "--samples",
            "16",
            "--json",
            "r.json",
        ],
    );
    let j = json(&d.join("r.json"));
    let results = j["results"].as_array().expect("results");
    let techniques = penumbra_render_names();
    assert_eq!(results.len(), 2 * techniques);
    for r in results
        .iter()
        .filter(|r| r["technique"] == "shadow-map" || r["technique"] == "cube-shadow-map")
    {
        // Each light's own shadows are right...
        assert!(r["wrong_pct"].as_f64().expect("w") < 1.5, "{r}");
        // ...and so is their sum: FLIP against the image lit with the reference visibility.
        assert!(r["flip_mean"].as_f64().expect("flip") < 0.02, "{r}");
    }
    let kinds: Vec<&str> = results
        .iter()
        .filter(|r| r["technique"] == "none")
        .map(|r| r["light_kind"].as_str().expect("kind"))
        .collect();
    assert_eq!(kinds, ["point", "directional"]);
    std::fs::remove_dir_all(&d).ok();
}

/// The room's point light through six cube faces (1024² each): ≤ 2 % wrong, and not one wrong
/// pixel in the directions where two faces meet (where the cube's edges project).
#[test]
fn cube_shadow_map_is_right_in_the_room_and_has_no_seams() {
    let d = tmpdir("cube");
    run(
        &d,
        &[
            "compare",
            "--scene",
            "room",
            "--technique",
            "cube-shadow-map",
            "--set",
            "map_size=1024",
            "--samples",
            "1",
            "--json",
            "r.json",
            "--out-dir",
            "out",
        ],
    );
    let r = result(&json(&d.join("r.json")), "cube-shadow-map").clone();
    assert!(r["wrong_pct"].as_f64().expect("w") <= 2.0, "{r}");
    let (_, hard) = penumbra_metrics::read_npy_f32(&d.join("out/reference_hard.npy")).expect("npy");
    let (_, vis) =
        penumbra_metrics::read_npy_f32(&d.join("out/cube-shadow-map/visibility.npy")).expect("npy");
    let (_, pos) =
        penumbra_metrics::read_npy_f32(&d.join("out/cube-shadow-map/position.npy")).expect("npy");
    let (_, nrm) =
        penumbra_metrics::read_npy_f32(&d.join("out/cube-shadow-map/normal.npy")).expect("npy");
    let scene = penumbra_scene::load_scene("room").expect("room");
    let light = scene.lights[0].position_ws;
    let (mut seam_pixels, mut seam_wrong) = (0, 0);
    for i in 0..hard.len() {
        if hard[i].is_nan() {
            continue;
        }
        let p = Vec3::from_slice(&pos[3 * i..3 * i + 3]);
        if Vec3::from_slice(&nrm[3 * i..3 * i + 3]).dot(light - p) <= 0.0 {
            continue; // attached shadow: not scored
        }
        let a = (p - light).abs();
        let mut s = [a.x, a.y, a.z];
        s.sort_by(|x, y| y.total_cmp(x));
        // Within about 1° of a face boundary: the two largest components nearly equal.
        if (s[0] - s[1]) < 0.02 * s[0] {
            seam_pixels += 1;
            // A wrong pixel on a reference shadow edge is aliasing, not a seam: count only
            // those whose 3×3 neighbourhood in the reference is all lit or all shadowed.
            let (x, y) = ((i % 640) as i64, (i / 640) as i64);
            let on_edge = (-1..=1).any(|dy| {
                (-1..=1).any(|dx| {
                    let (nx, ny) = (x + dx, y + dy);
                    (0..640).contains(&nx)
                        && (0..360).contains(&ny)
                        && (hard[(ny * 640 + nx) as usize] - hard[i]).abs() > 0.5
                })
            });
            if (vis[i] - hard[i]).abs() > 0.5 && !on_edge {
                seam_wrong += 1;
            }
        }
    }
    assert!(
        seam_pixels > 500,
        "the view crosses the cube's edges: {seam_pixels}"
    );
    assert_eq!(
        seam_wrong, 0,
        "{seam_wrong} wrong pixels of {seam_pixels} along the seams"
    );
    std::fs::remove_dir_all(&d).ok();
}

/// Stable cascades do not crawl over the world as the camera moves and turns: over 60 frames
/// at 640×360 their flicker (surface points held still, maps following the camera) is at most a
/// fifth of unstabilised cascades', for the default sample-fitted cascades and for the classic
/// whole-slice fit (bounding spheres), and a shadow map fixed to the scene does not flicker.
#[test]
fn stabilised_cascades_do_not_shimmer() {
    let d = tmpdir("shimmer");
    let flicker = |sets: &[&str], out: &str| {
        let mut args = vec![
            "shimmer",
            "--scene",
            "pillars",
            "--frames",
            "60",
            "--json",
            out,
            "--technique",
            "cascaded",
        ];
        for s in sets {
            args.extend(["--set", s]);
        }
        run(&d, &args);
        json(&d.join(out))["flicker_pct"]
            .as_f64()
            .expect("flicker_pct")
    };
    for (fit, crawl) in [("fit=samples", 0.005), ("fit=slice", 0.05)] {
        let stable = flicker(&[fit, "stabilize=true"], "s.json");
        let unstable = flicker(&[fit, "stabilize=false"], "u.json");
        assert!(
            unstable > crawl,
            "{fit}: unstabilised cascades crawl: {unstable} %"
        );
        assert!(
            stable <= unstable / 5.0,
            "{fit}: stabilised {stable} % vs {unstable} %"
        );
    }
    let mut args = vec![
        "shimmer", "--scene", "pillars", "--frames", "60", "--json", "f.json",
    ];
    args.extend(["--technique", "shadow-map"]);
    run(&d, &args);
    let fixed = json(&d.join("f.json"))["flicker_pct"]
        .as_f64()
        .expect("flicker_pct");
    assert_eq!(fixed, 0.0, "a map fitted to the scene alone never moves");
    std::fs::remove_dir_all(&d).ok();
}

/// The cascades' acceptance on `pillars` (640×360): 4 cascades of 1024² (the defaults) get at
/// most half the wrong pixels of one 2048² shadow map on the same view.
#[test]
fn cascades_on_pillars_halve_the_single_maps_errors() {
    let d = tmpdir("casc-pillars");
    let score = |technique: &str, sets: &[&str]| {
        let mut args = vec![
            "compare",
            "--scene",
            "pillars",
            "--technique",
            technique,
            "--samples",
            "1",
            "--json",
            "r.json",
        ];
        for s in sets {
            args.extend(["--set", s]);
        }
        run(&d, &args);
        result(&json(&d.join("r.json")), technique)["wrong_pct"]
            .as_f64()
            .expect("wrong_pct")
    };
    let cascaded = score("cascaded", &["cascades=4", "map_size=1024"]);
    let single = score("shadow-map", &["map_size=2048"]);
    assert!(
        cascaded <= single / 2.0,
        "cascaded {cascaded} % vs one 2048² map {single} %"
    );
    std::fs::remove_dir_all(&d).ok();
}

/// `debug=cascades` tints the image by cascade: the nearest ground (bottom row) and the far
/// ground (near the horizon) get different tints, and without it nothing is tinted.
#[test]
fn cascade_debug_view_tints_each_cascade() {
    let d = tmpdir("cascdebug");
    for (name, sets) in [
        ("plain.png", vec![]),
        ("debug.png", vec!["--set", "debug=cascades"]),
    ] {
        let mut args = vec![
            "render",
            "--scene",
            "pillars",
            "--technique",
            "cascaded",
            "--out",
            name,
        ];
        args.extend_from_slice(&sets);
        run(&d, &args);
    }
    let img = |name: &str| image_rgb(&d.join(name));
    let (plain, debug) = (img("plain.png"), img("debug.png"));
    let px = |im: &Vec<[u8; 3]>, x: usize, y: usize| im[y * 640 + x];
    // The lit ground near the camera: bottom centre; far: just below the horizon.
    let (near_p, near_d) = (px(&plain, 320, 350), px(&debug, 320, 350));
    let (far_p, far_d) = (px(&plain, 320, 190), px(&debug, 320, 190));
    let ratio = |d: [u8; 3], p: [u8; 3]| [0, 1, 2].map(|k| d[k] as f32 / p[k].max(1) as f32);
    let (rn, rf) = (ratio(near_d, near_p), ratio(far_d, far_p));
    assert!(
        (0..3).any(|k| (rn[k] - rf[k]).abs() > 0.15),
        "near {rn:?} far {rf:?}"
    );
    assert!(
        rn.iter().chain(&rf).any(|r| *r < 0.9),
        "some channel is tinted: {rn:?} {rf:?}"
    );
    std::fs::remove_dir_all(&d).ok();
}

/// `debug=shadow-map` draws the light's maps in the bottom-left corner (six tiles for a cube)
/// and leaves the rest of the image as it was.
#[test]
fn shadow_map_debug_view_draws_in_the_corner_only() {
    let d = tmpdir("smdebug");
    for (name, t, sets) in [
        ("plain.png", "cube-shadow-map", vec![]),
        (
            "debug.png",
            "cube-shadow-map",
            vec!["--set", "debug=shadow-map"],
        ),
    ] {
        let mut args = vec!["render", "--scene", "room", "--technique", t, "--out", name];
        args.extend_from_slice(&sets);
        run(&d, &args);
    }
    let (plain, debug) = (
        image_rgb(&d.join("plain.png")),
        image_rgb(&d.join("debug.png")),
    );
    // Six faces of 120 px (a third of 360) in 3 columns and 2 rows, 8 px from the corner.
    let inside =
        |x: usize, y: usize| (8..8 + 360).contains(&x) && (360 - 8 - 240..360 - 8).contains(&y);
    let (mut changed_in, mut changed_out, mut n_in) = (0, 0, 0);
    for y in 0..360 {
        for x in 0..640 {
            let differs = plain[y * 640 + x] != debug[y * 640 + x];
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
    std::fs::remove_dir_all(&d).ok();
}

/// Contact hardening pays: on the default scene, PCSS's penumbra error is lower than PCF's at
/// the same number of taps (16), and its mean error over all lit-facing pixels stays ≤ 0.05.
#[test]
fn pcss_beats_pcf_in_the_penumbra() {
    let d = tmpdir("pcss");
    run(
        &d,
        &[
            "compare",
            "--scene",
            "default",
            "--technique",
            "pcf",
            "--set",
            "samples=16",
            "--json",
            "pcf.json",
        ],
    );
    run(
        &d,
        &[
            "compare",
            "--scene",
            "default",
            "--technique",
            "pcss",
            "--set",
            "samples=16",
            "--json",
            "pcss.json",
        ],
    );
    let pcf = result(&json(&d.join("pcf.json")), "pcf").clone();
    let pcss = result(&json(&d.join("pcss.json")), "pcss").clone();
    let f = |r: &serde_json::Value, k: &str| r[k].as_f64().expect(k);
    assert_eq!(pcss["reference"], "area");
    assert!(
        f(&pcss, "penumbra_mae") < f(&pcf, "penumbra_mae"),
        "pcss {pcss} vs pcf {pcf}"
    );
    assert!(f(&pcss, "mae") <= 0.05, "{pcss}");
    std::fs::remove_dir_all(&d).ok();
}
