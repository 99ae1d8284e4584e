//! End-to-end tests of the stencil techniques (`shadow-volumes`, `planar`) against the
//! ray-traced reference, through the command line, at the acceptance size (640×360).

mod common;
use common::{image_rgb, json, run, tmpdir};

use std::path::{Path, PathBuf};

use glam::Vec3;
use penumbra_metrics::read_npy_f32;

const W: usize = 640;
const H: usize = 360;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn npy(path: &Path) -> Vec<f32> {
    read_npy_f32(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .1
}

/// Runs `compare` for one technique with `sets` and returns its JSON results (one per light).
fn compare(dir: &Path, scene: &str, technique: &str, sets: &[&str]) -> Vec<serde_json::Value> {
    let mut args = vec![
        "compare",
        "--scene",
        scene,
        "--technique",
        technique,
        "--samples",
        "1",
        "--json",
        "r.json",
        "--out-dir",
        "out",
    ];
    for s in sets {
        args.extend(["--set", s]);
    }
    run(dir, &args);
    json(&dir.join("r.json"))["results"]
        .as_array()
        .expect("results")
        .clone()
}

fn wrong_pct(r: &serde_json::Value) -> f64 {
    r["wrong_pct"].as_f64().expect("wrong_pct")
}

/// Wrong pixels (scored: surface, facing light `l`) that are *not* on a shadow boundary.
/// A pixel is on one when, within 2 pixels, a neighbour's reference visibility differs by
/// more than a half, or a neighbour is not scored (background, or facing away from the light:
/// silhouettes, terminators and contact edges, where one surface meets another); or when its
/// pixel's footprint holds a boundary in space: the exact ray along the light (no offset
/// along the normal) from its point, or from a point halfway to a neighbour's, disagrees with
/// the reference (sub-pixel shadows of thin parts, creases of real meshes, boundaries within
/// the reference's ray offset). Returns (wrong, off boundaries).
fn wrong_off_boundaries(
    out: &Path,
    technique: &str,
    scene: &penumbra_scene::Scene,
) -> (usize, usize) {
    let lights = scene.lights.len();
    let hard = npy(&out.join("reference_hard.npy"));
    let vis = npy(&out.join(technique).join("visibility.npy"));
    let pos = npy(&out.join(technique).join("position.npy"));
    let nrm = npy(&out.join(technique).join("normal.npy"));
    let tracer = penumbra_reference::Tracer::new(&scene.triangles_ws());
    let step = scene.bounds_ws().extent().length() * 1e-6;
    let exact = |light: &penumbra_scene::Light, p: Vec3| -> f32 {
        let (dir, tmax) = match light.kind {
            penumbra_scene::LightKind::Directional => (-light.direction_ws.normalize(), 1e30),
            _ => (
                (light.position_ws - p).normalize(),
                light.position_ws.distance(p),
            ),
        };
        if tracer.occluded(p + dir * step, dir, tmax - step) {
            0.0
        } else {
            1.0
        }
    };
    let (mut wrong, mut off) = (0, 0);
    for (l, light) in scene.lights.iter().enumerate() {
        let scored = |i: usize| {
            let p = Vec3::from_slice(&pos[3 * i..3 * i + 3]);
            !hard[i * lights + l].is_nan()
                && p.is_finite()
                && Vec3::from_slice(&nrm[3 * i..3 * i + 3]).dot(light.dir_to_light(p)) > 0.0
        };
        for i in 0..W * H {
            if !scored(i) {
                continue;
            }
            let r = hard[i * lights + l];
            if (vis[i * lights + l] - r).abs() <= 0.5 {
                continue;
            }
            wrong += 1;
            let (x, y) = ((i % W) as i64, (i / W) as i64);
            let near_edge = (-2..=2).any(|dy: i64| {
                (-2..=2).any(|dx: i64| {
                    let (nx, ny) = (x + dx, y + dy);
                    let j = ny as usize * W + nx as usize;
                    (0..W as i64).contains(&nx)
                        && (0..H as i64).contains(&ny)
                        && (!scored(j) || (hard[j * lights + l] - r).abs() > 0.5)
                })
            });
            let p = Vec3::from_slice(&pos[3 * i..3 * i + 3]);
            let footprint_splits = || {
                exact(light, p) != r
                    || (-1..=1).any(|dy: i64| {
                        (-1..=1).any(|dx: i64| {
                            let (nx, ny) = (x + dx, y + dy);
                            if !(0..W as i64).contains(&nx) || !(0..H as i64).contains(&ny) {
                                return false;
                            }
                            let j = ny as usize * W + nx as usize;
                            let q = Vec3::from_slice(&pos[3 * j..3 * j + 3]);
                            q.is_finite() && exact(light, (p + q) * 0.5) != r
                        })
                    })
            };
            if !near_edge && !footprint_splits() {
                off += 1;
            }
        }
    }
    (wrong, off)
}

/// `shadow-volumes` is exact up to the pixels a shadow boundary passes through: ≤ 0.3 % wrong
/// (the acceptance bound) and none of them farther than 2 pixels from a reference boundary.
fn assert_exact(scene_spec: &str, tag: &str, sets: &[&str]) {
    let d = tmpdir(tag);
    let spec = if scene_spec.contains('/') {
        repo().join(scene_spec).to_string_lossy().into_owned()
    } else {
        scene_spec.to_string()
    };
    let scene = penumbra_scene::load_scene(&spec).expect("scene");
    let results = compare(&d, &spec, "shadow-volumes", sets);
    assert_eq!(results.len(), scene.lights.len());
    for r in &results {
        assert!(wrong_pct(r) <= 0.3, "{scene_spec} {sets:?}: {r}");
    }
    let (wrong, off) = wrong_off_boundaries(&d.join("out"), "shadow-volumes", &scene);
    eprintln!("{scene_spec} {sets:?}: {wrong} wrong pixels, {off} off shadow boundaries");
    assert_eq!(
        off, 0,
        "{scene_spec}: {off} of {wrong} wrong pixels lie inside shadows or lit areas"
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn shadow_volumes_are_exact_on_default() {
    assert_exact("default", "default", &[]);
}

#[test]
fn shadow_volumes_are_exact_on_pillars() {
    assert_exact("pillars", "pillars", &[]);
}

#[test]
fn shadow_volumes_are_exact_on_room() {
    assert_exact("room", "room", &[]);
}

#[test]
fn shadow_volumes_are_exact_with_two_lights() {
    assert_exact("examples/two-lights.toml", "two-lights", &["method=zpass"]);
}

fn models_present() -> bool {
    let ok = repo().join("../shared/models/stanford-bunny.obj").exists();
    if !ok {
        eprintln!("skipped: ../shared/models/ is not beside the repository");
    }
    ok
}

/// Real meshes: holes (bunny), seams (spot), disconnected open parts (suzanne), non-manifold
/// self-intersecting parts (teapot), all fitted over one ground plane.
#[test]
fn shadow_volumes_are_exact_on_the_shared_models() {
    if models_present() {
        assert_exact("examples/models.toml", "models", &[]);
    }
}

/// The camera stands inside the canopy's shadow from light 0 (a point light above), not in
/// any shadow of light 1 (a spot from the side). z-pass without the camera's count inverts
/// light 0's shadows (most scored pixels wrong) and leaves light 1's right; z-fail, auto and
/// z-pass with the count are exact for both, and auto picks z-fail for light 0 only.
#[test]
fn camera_inside_a_shadow_needs_the_count_or_z_fail() {
    let scene = repo().join("examples/camera-in-shadow.toml");
    let scene = scene.to_str().expect("path");
    let d = tmpdir("cis-off");
    let r = compare(
        &d,
        scene,
        "shadow-volumes",
        &["method=zpass", "camera_count=off"],
    );
    assert_eq!(r.len(), 2);
    assert!(
        wrong_pct(&r[0]) > 50.0,
        "z-pass without the count: {}",
        r[0]
    );
    assert!(wrong_pct(&r[1]) <= 0.3, "the spot's shadows: {}", r[1]);
    for (tag, sets) in [
        ("cis-zfail", &["method=zfail"][..]),
        ("cis-auto", &["method=auto"][..]),
        ("cis-zpass", &["method=zpass", "camera_count=on"][..]),
    ] {
        let d = tmpdir(tag);
        let r = compare(&d, scene, "shadow-volumes", sets);
        for l in &r {
            assert!(wrong_pct(l) <= 0.3, "{sets:?}: {l}");
        }
        if tag == "cis-auto" {
            let stages: Vec<String> = r[0]["stages"]
                .as_array()
                .expect("stages")
                .iter()
                .map(|s| s["stage"].as_str().unwrap_or("").to_string())
                .collect();
            let has = |name: &str| stages.iter().any(|s| s == name);
            assert!(has("light 0: stencil pass (z-fail)"), "{stages:?}");
            assert!(has("light 1: stencil pass (z-pass)"), "{stages:?}");
        }
        std::fs::remove_dir_all(&d).ok();
    }
    std::fs::remove_dir_all(&d).ok();
}

/// Renders with `--dump` and returns the visibility.
fn render_visibility(dir: &Path, scene: &str, technique: &str, sets: &[&str]) -> Vec<f32> {
    let mut args = vec![
        "render",
        "--scene",
        scene,
        "--technique",
        technique,
        "--out",
        "a.png",
        "--dump",
        "dump",
    ];
    for s in sets {
        args.extend(["--set", s]);
    }
    run(dir, &args);
    npy(&dir.join("dump/visibility.npy"))
}

/// The compute-shader extrusion and the CPU reference give the same pixels (acceptance: at
/// most 0.01 % differ), for point and directional lights, open and closed meshes.
#[test]
fn gpu_and_cpu_extrusion_give_the_same_pixels() {
    let mut scenes = vec![
        "default".to_string(),
        "pillars".to_string(),
        repo()
            .join("examples/two-lights.toml")
            .to_string_lossy()
            .into_owned(),
    ];
    if models_present() {
        scenes.push(
            repo()
                .join("examples/models.toml")
                .to_string_lossy()
                .into_owned(),
        );
    }
    let d = tmpdir("gpu-cpu");
    for s in &scenes {
        for m in ["method=zpass", "method=zfail"] {
            let g = render_visibility(&d, s, "shadow-volumes", &["extrusion=gpu", m]);
            let c = render_visibility(&d, s, "shadow-volumes", &["extrusion=cpu", m]);
            assert_eq!(g.len(), c.len());
            let differ = g
                .iter()
                .zip(&c)
                .filter(|(a, b)| (*a - *b).abs() > 0.5)
                .count();
            let shadowed = c.iter().filter(|v| **v < 0.5).count();
            assert!(shadowed > 1000, "{s}: the view has shadows ({shadowed})");
            assert!(
                differ as f64 <= 1e-4 * g.len() as f64,
                "{s} {m}: {differ} of {} values differ",
                g.len()
            );
        }
    }
    std::fs::remove_dir_all(&d).ok();
}

/// `debug=volumes` tints where volumes are drawn and nowhere else: the sky at the top of the
/// default view (the volumes all go down from the light) is untouched, much of the rest is.
#[test]
fn volume_debug_view_shows_overdraw_where_volumes_are() {
    let d = tmpdir("debug");
    run(
        &d,
        &[
            "render",
            "--technique",
            "shadow-volumes",
            "--out",
            "plain.png",
        ],
    );
    run(
        &d,
        &[
            "render",
            "--technique",
            "shadow-volumes",
            "--set",
            "debug=volumes",
            "--out",
            "heat.png",
        ],
    );
    let (a, b) = (
        image_rgb(&d.join("plain.png")),
        image_rgb(&d.join("heat.png")),
    );
    let top_changed = (0..W * 40).filter(|&i| a[i] != b[i]).count();
    assert_eq!(top_changed, 0, "the sky has no volumes");
    let changed = a.iter().zip(&b).filter(|(x, y)| x != y).count();
    assert!(
        changed > W * H / 5,
        "overdraw drawn over the volumes: {changed}"
    );
    std::fs::remove_dir_all(&d).ok();
}

/// `planar` on the default scene: at most 1 % of the ground's pixels wrong against the hard
/// reference (the acceptance bound), scored on plane-receiver pixels only, as the JSON says.
#[test]
fn planar_is_right_on_the_ground_and_scored_there_only() {
    let d = tmpdir("planar");
    let r = compare(&d, "default", "planar", &[]);
    assert!(wrong_pct(&r[0]) <= 1.0, "{}", r[0]);
    assert_eq!(
        r[0]["scored_pixels"],
        "plane-receiver pixels facing the light"
    );
    let all = compare(&d, "default", "none", &[]);
    let (plane_px, all_px) = (
        r[0]["pixels"].as_u64().expect("pixels"),
        all[0]["pixels"].as_u64().expect("pixels"),
    );
    assert!(
        plane_px > 1000 && plane_px < all_px,
        "{plane_px} of {all_px}"
    );
    std::fs::remove_dir_all(&d).ok();
}

/// No double blending: at half opacity, a ground pixel shadowed by two occluders at once (the
/// ring's shadow over the box's) has exactly the visibility of one shadowed by a single
/// occluder, 0.5; without the stencil (`stencil=off`) the overlaps come out darker.
#[test]
fn planar_overlapping_shadows_darken_once() {
    let scene = penumbra_scene::load_scene("default").expect("default");
    let d = tmpdir("planar-overlap");
    let once = render_visibility(&d, "default", "planar", &["opacity=0.5"]);
    let pos = npy(&d.join("dump/position.npy"));
    let twice = render_visibility(&d, "default", "planar", &["opacity=0.5", "stencil=off"]);
    // Which occluders block each ground pixel's ray to the light (one tracer per object).
    let light = scene.lights[0].position_ws;
    let ground = scene
        .objects
        .iter()
        .position(|o| o.name == "ground")
        .expect("ground");
    let tracers: Vec<penumbra_reference::Tracer> = scene
        .objects
        .iter()
        .map(|o| {
            let tris: Vec<[Vec3; 3]> = o
                .mesh
                .triangles()
                .map(|t| t.map(|p| o.transform.transform_point3(p)))
                .collect();
            penumbra_reference::Tracer::new(&tris)
        })
        .collect();
    let (mut single, mut overlap, mut twice_darker) = (0, 0, 0);
    for i in 0..W * H {
        let p = Vec3::from_slice(&pos[3 * i..3 * i + 3]);
        if !p.is_finite() || p.y.abs() > 1e-4 {
            continue; // not the ground
        }
        let to = light - p;
        let o = p + Vec3::Y * 1e-3;
        let blockers = tracers
            .iter()
            .enumerate()
            .filter(|(k, t)| *k != ground && t.occluded(o, to.normalize(), to.length()))
            .count();
        // Well inside (3 px) a shadow: the rasterised outline may differ by a pixel.
        let inside = |v: &[f32]| {
            (-3..=3).all(|dy: i64| {
                (-3..=3).all(|dx: i64| {
                    let (x, y) = ((i % W) as i64 + dx, (i / W) as i64 + dy);
                    (0..W as i64).contains(&x)
                        && (0..H as i64).contains(&y)
                        && v[y as usize * W + x as usize] < 0.99
                })
            })
        };
        match blockers {
            0 => continue,
            1 if inside(&once) => {
                single += 1;
                assert_eq!(once[i], 0.5, "single occluder at pixel {i}");
            }
            n if n >= 2 && inside(&once) => {
                overlap += 1;
                assert_eq!(once[i], 0.5, "{n} occluders at pixel {i}: darkened once");
                if twice[i] < 0.5 - 1e-3 {
                    twice_darker += 1;
                }
            }
            _ => {}
        }
    }
    assert!(
        single > 1000 && overlap > 100,
        "single {single}, overlap {overlap}"
    );
    // Without the stencil even one closed occluder's front and back faces overlap: nearly
    // every overlap pixel is darker than 0.5.
    assert!(
        twice_darker * 10 > overlap * 9,
        "{twice_darker} of {overlap} darker without stencil"
    );
    std::fs::remove_dir_all(&d).ok();
}

/// Two plane receivers (a shelf over the ground: one stencil pass each) and two lights
/// (additive, one layer each): `planar` stays within the 1 % bound on both lights, the shelf
/// shadowing the ground included, and so do `shadow-volumes` (0.3 %).
#[test]
fn planar_handles_several_planes_and_lights() {
    let scene = repo().join("examples/planes.toml");
    let scene = scene.to_str().expect("path");
    let d = tmpdir("planes");
    let r = compare(&d, scene, "planar", &[]);
    assert_eq!(r.len(), 2);
    let s = penumbra_scene::load_scene(scene).expect("planes");
    assert_eq!(
        s.objects
            .iter()
            .filter(|o| o.flat_plane().is_some())
            .count(),
        2,
        "ground and shelf are the receivers"
    );
    for l in &r {
        assert!(wrong_pct(l) <= 1.0, "{l}");
    }
    let v = compare(&d, scene, "shadow-volumes", &[]);
    for l in &v {
        assert!(wrong_pct(l) <= 0.3, "{l}");
    }
    // Both receivers get shadows: the sphere's on the shelf (1.2 m up), the shelf's and the
    // sphere's on the ground, for each light.
    let vis = render_visibility(&d, scene, "planar", &[]);
    let pos = npy(&d.join("dump/position.npy"));
    for l in 0..2 {
        let shadowed_at = |h: f32| {
            (0..W * H)
                .filter(|&i| (pos[3 * i + 1] - h).abs() < 1e-3 && vis[2 * i + l] < 0.5)
                .count()
        };
        assert!(shadowed_at(1.2) > 100, "light {l}: shadow on the shelf");
        assert!(shadowed_at(0.0) > 1000, "light {l}: shadows on the ground");
    }
    std::fs::remove_dir_all(&d).ok();
}

/// Occluders below the plane or beyond the light cast nothing with `planar`: a box sunk under
/// the ground and one above the point light leave the ground fully lit (both would project onto
/// it without the clipping), while a box between the light and the ground does cast.
#[test]
fn planar_ignores_occluders_below_the_plane_or_beyond_the_light() {
    let d = tmpdir("planar-clip");
    let toml = |extra: &str| {
        format!(
            r#"
name = "clip"
[camera]
position = [0.0, 6.0, 6.0]
target = [0.0, 0.0, 0.0]
fov_y_deg = 50.0
[[light]]
kind = "point"
position = [0.0, 3.0, 0.0]
[[object]]
name = "ground"
mesh = "plane"
size = [8.0, 8.0]
[[object]]
name = "sunk"
mesh = "box"
size = [1.0, 1.0, 1.0]
translate = [0.5, -1.5, 0.5]
[[object]]
name = "above-the-light"
mesh = "box"
size = [1.0, 0.2, 1.0]
translate = [0.3, 4.0, 0.2]
{extra}"#
        )
    };
    std::fs::write(d.join("clip.toml"), toml("")).expect("write");
    let vis = render_visibility(&d, "clip.toml", "planar", &[]);
    let shadowed = vis.iter().filter(|v| **v < 0.5).count();
    assert_eq!(shadowed, 0, "nothing between the light and the ground");
    let between = "[[object]]\nname = \"between\"\nmesh = \"box\"\nsize = [0.5, 0.5, 0.5]\ntranslate = [0.0, 1.5, 0.0]\n";
    std::fs::write(d.join("clip2.toml"), toml(between)).expect("write");
    let vis = render_visibility(&d, "clip2.toml", "planar", &[]);
    assert!(
        vis.iter().filter(|v| **v < 0.5).count() > 1000,
        "the box between casts"
    );
    std::fs::remove_dir_all(&d).ok();
}
