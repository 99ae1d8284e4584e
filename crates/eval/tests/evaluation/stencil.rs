//! The stencil techniques (`shadow-volumes`, `planar`) against the reference, at the
//! acceptance size (640×360).

use glam::Vec3;
use penumbra_eval::{Session, SessionOptions};
use penumbra_reference::Tracer;
use penumbra_render::{FrameOutput, Reference, find_technique};
use penumbra_scene::{Light, LightKind, Scene};

use crate::common::{
    H, W, gpu, gpu_turn, models_example, run, score, score_full, spec, with_session,
};

/// Wrong pixels (scored: surface, facing light `l`) that are *not* on a shadow boundary.
/// A pixel is on one when, within 2 pixels, a neighbour's reference visibility differs by
/// more than a half, or a neighbour is not scored (background, or facing away from the light:
/// silhouettes, terminators and contact edges, where one surface meets another); or when its
/// pixel's footprint holds a boundary in space: the exact ray along the light (no offset
/// along the normal) from its point, or from a point halfway to a neighbour's, disagrees with
/// the reference (sub-pixel shadows of thin parts, creases of real meshes, boundaries within
/// the reference's ray offset). Returns (wrong, off boundaries).
fn wrong_off_boundaries(frame: &FrameOutput, hard: &[f32], scene: &Scene) -> (usize, usize) {
    let lights = scene.lights.len();
    let (vis, pos, nrm) = (&frame.visibility, &frame.position, &frame.normal);
    let tracer = Tracer::new(&scene.triangles_ws());
    let step = scene.bounds_ws().extent().length() * 1e-6;
    let exact = |light: &Light, p: Vec3| -> f32 {
        let (dir, tmax) = match light.kind {
            LightKind::Directional => (-light.direction_ws.normalize(), 1e30),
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
            let p = Vec3::from_array(pos[i]);
            !hard[i * lights + l].is_nan()
                && p.is_finite()
                && Vec3::from_array(nrm[i]).dot(light.dir_to_light(p)) > 0.0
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
            let inside =
                |nx: i64, ny: i64| (0..W as i64).contains(&nx) && (0..H as i64).contains(&ny);
            let near_edge = (-2..=2).any(|dy: i64| {
                (-2..=2).any(|dx: i64| {
                    let (nx, ny) = (x + dx, y + dy);
                    let j = ny as usize * W + nx as usize;
                    inside(nx, ny) && (!scored(j) || (hard[j * lights + l] - r).abs() > 0.5)
                })
            });
            let p = Vec3::from_array(pos[i]);
            let footprint_splits = || {
                exact(light, p) != r
                    || (-1..=1).any(|dy: i64| {
                        (-1..=1).any(|dx: i64| {
                            let (nx, ny) = (x + dx, y + dy);
                            if !inside(nx, ny) {
                                return false;
                            }
                            let q = Vec3::from_array(pos[ny as usize * W + nx as usize]);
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
fn assert_exact(scene: &str, sets: &[&str]) {
    with_session(scene, |s| {
        let (r, rows) = run(s, "shadow-volumes", sets);
        assert_eq!(rows.len(), s.scene.lights.len());
        for row in &rows {
            assert!(row.score.wrong_pct <= 0.3, "{scene} {sets:?}: {row:?}");
        }
        let hard = s.reference(Reference::Hard).expect("hard").values.clone();
        let (wrong, off) = wrong_off_boundaries(&r.frame, &hard, &s.scene);
        eprintln!("{scene} {sets:?}: {wrong} wrong pixels, {off} off shadow boundaries");
        assert_eq!(
            off, 0,
            "{scene}: {off} of {wrong} wrong pixels inside shadows or lit areas"
        );
    });
}

#[test]
fn shadow_volumes_are_exact_on_default() {
    assert_exact("default", &[]);
}

#[test]
fn shadow_volumes_are_exact_on_pillars() {
    assert_exact("pillars", &[]);
}

#[test]
fn shadow_volumes_are_exact_on_room() {
    assert_exact("room", &[]);
}

#[test]
fn shadow_volumes_are_exact_with_two_lights() {
    assert_exact(&spec("examples/two-lights.toml"), &[]);
}

/// Real meshes: holes (bunny), seams (spot), disconnected open parts (suzanne), non-manifold
/// self-intersecting parts (teapot), all fitted over one ground plane.
#[test]
fn shadow_volumes_are_exact_on_the_shared_models() {
    if let Some(scene) = models_example(&spec("examples/models.toml")) {
        assert_exact(&scene, &[]);
    }
}

/// The camera stands inside the canopy's shadow from light 0 (a point light above), not in
/// any shadow of light 1 (a spot from the side). z-pass without the camera's count inverts
/// light 0's shadows (most scored pixels wrong) and leaves light 1's right; z-fail, auto and
/// z-pass with the count are exact for both, and auto picks z-fail for light 0 only.
#[test]
fn camera_inside_a_shadow_needs_the_count_or_z_fail() {
    let scene = spec("examples/camera-in-shadow.toml");
    let off = score(
        &scene,
        "shadow-volumes",
        &["method=zpass", "camera_count=off"],
    );
    assert_eq!(off.len(), 2);
    assert!(
        off[0].score.wrong_pct > 50.0,
        "z-pass without the count: {:?}",
        off[0]
    );
    assert!(
        off[1].score.wrong_pct <= 0.3,
        "the spot's shadows: {:?}",
        off[1]
    );
    for sets in [
        &["method=zfail"][..],
        &["method=auto"],
        &["method=zpass", "camera_count=on"],
    ] {
        // The stages are the timed frame's (the scored frame has no timestamps).
        let r = score_full(&scene, "shadow-volumes", sets);
        for l in &r {
            assert!(l.score.wrong_pct <= 0.3, "{sets:?}: {l:?}");
        }
        if sets == ["method=auto"] {
            let has = |name: &str| r[0].stages.iter().any(|s| s.stage == name);
            assert!(has("light 0: stencil pass (z-fail)"), "{:?}", r[0].stages);
            assert!(has("light 1: stencil pass (z-pass)"), "{:?}", r[0].stages);
        }
    }
}

/// The compute-shader extrusion and the CPU reference give the same pixels (acceptance: at
/// most 0.01 % differ), for point and directional lights, open and closed meshes, on both
/// backends. On GL it also guards the renderer's clears in a submission of their own: with
/// them in the frame's, llvmpipe lost tiles of about one `extrusion=cpu` stencil pass in ten
/// (4 of 6 runs of this test failed).
#[test]
fn gpu_and_cpu_extrusion_give_the_same_pixels() {
    let mut scenes = vec![
        "default".to_string(),
        "pillars".to_string(),
        spec("examples/two-lights.toml"),
    ];
    scenes.extend(models_example(&spec("examples/models.toml")));
    for scene in &scenes {
        with_session(scene, |s| {
            for m in ["method=zpass", "method=zfail"] {
                let g = run(s, "shadow-volumes", &["extrusion=gpu", m])
                    .0
                    .frame
                    .visibility;
                let c = run(s, "shadow-volumes", &["extrusion=cpu", m])
                    .0
                    .frame
                    .visibility;
                assert_eq!(g.len(), c.len());
                let differ = g
                    .iter()
                    .zip(&c)
                    .filter(|(a, b)| (*a - *b).abs() > 0.5)
                    .count();
                let shadowed = c.iter().filter(|v| **v < 0.5).count();
                assert!(
                    shadowed > 1000,
                    "{scene}: the view has shadows ({shadowed})"
                );
                assert!(
                    differ as f64 <= 1e-4 * g.len() as f64,
                    "{scene} {m}: {differ} of {} values differ",
                    g.len()
                );
            }
        });
    }
}

/// `debug=volumes` tints where volumes are drawn and nowhere else: the sky at the top of the
/// default view (the volumes all go down from the light) is untouched, much of the rest is.
#[test]
fn volume_debug_view_shows_overdraw_where_volumes_are() {
    with_session("default", |s| {
        let a = run(s, "shadow-volumes", &[]).0.frame.color;
        let b = run(s, "shadow-volumes", &["debug=volumes"]).0.frame.color;
        let px = |im: &[u8], i: usize| [im[4 * i], im[4 * i + 1], im[4 * i + 2]];
        let top_changed = (0..W * 40).filter(|&i| px(&a, i) != px(&b, i)).count();
        assert_eq!(top_changed, 0, "the sky has no volumes");
        let changed = (0..W * H).filter(|&i| px(&a, i) != px(&b, i)).count();
        assert!(
            changed > W * H / 5,
            "overdraw drawn over the volumes: {changed}"
        );
    });
}

/// `planar` on the default scene: at most 1 % of the ground's pixels wrong against the hard
/// reference (the acceptance bound), scored on plane-receiver pixels only, as the row says.
#[test]
fn planar_is_right_on_the_ground_and_scored_there_only() {
    let r = score("default", "planar", &[]);
    assert!(r[0].score.wrong_pct <= 1.0, "{:?}", r[0]);
    assert_eq!(r[0].scored_pixels, "plane-receiver pixels facing the light");
    let all = score("default", "none", &[]);
    let (plane_px, all_px) = (r[0].score.pixels, all[0].score.pixels);
    assert!(
        plane_px > 1000 && plane_px < all_px,
        "{plane_px} of {all_px}"
    );
}

/// No double blending: at half opacity, a ground pixel shadowed by two occluders at once (the
/// ring's shadow over the box's) has exactly the visibility of one shadowed by a single
/// occluder, 0.5; without the stencil (`stencil=off`) the overlaps come out darker.
#[test]
fn planar_overlapping_shadows_darken_once() {
    let (once, twice, pos, scene) = with_session("default", |s| {
        let once = run(s, "planar", &["opacity=0.5"]).0.frame;
        let twice = run(s, "planar", &["opacity=0.5", "stencil=off"])
            .0
            .frame
            .visibility;
        (once.visibility, twice, once.position, s.scene.clone())
    });
    // Which occluders block each ground pixel's ray to the light (one tracer per object).
    let light = scene.lights[0].position_ws;
    let ground = scene
        .objects
        .iter()
        .position(|o| o.name == "ground")
        .expect("ground");
    let tracers: Vec<Tracer> = scene
        .objects
        .iter()
        .map(|o| {
            let tris: Vec<[Vec3; 3]> = o
                .mesh
                .triangles()
                .map(|t| t.map(|p| o.transform.transform_point3(p)))
                .collect();
            Tracer::new(&tris)
        })
        .collect();
    let (mut single, mut overlap, mut twice_darker) = (0, 0, 0);
    for i in 0..W * H {
        let p = Vec3::from_array(pos[i]);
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
}

/// Two plane receivers (a shelf over the ground: one stencil pass each) and two lights
/// (additive, one layer each): `planar` stays within the 1 % bound on both lights, the shelf
/// shadowing the ground included, and so do `shadow-volumes` (0.3 %).
#[test]
fn planar_handles_several_planes_and_lights() {
    let scene = spec("examples/planes.toml");
    with_session(&scene, |s| {
        let flat = s
            .scene
            .objects
            .iter()
            .filter(|o| o.flat_plane().is_some())
            .count();
        assert_eq!(flat, 2, "ground and shelf are the receivers");
        let (r, rows) = run(s, "planar", &[]);
        assert_eq!(rows.len(), 2);
        for l in &rows {
            assert!(l.score.wrong_pct <= 1.0, "{l:?}");
        }
        for l in &run(s, "shadow-volumes", &[]).1 {
            assert!(l.score.wrong_pct <= 0.3, "{l:?}");
        }
        // Both receivers get shadows: the sphere's on the shelf (1.2 m up), the shelf's and
        // the sphere's on the ground, for each light.
        let (vis, pos) = (&r.frame.visibility, &r.frame.position);
        for l in 0..2 {
            let shadowed_at = |h: f32| {
                (0..W * H)
                    .filter(|&i| (pos[i][1] - h).abs() < 1e-3 && vis[2 * i + l] < 0.5)
                    .count()
            };
            assert!(shadowed_at(1.2) > 100, "light {l}: shadow on the shelf");
            assert!(shadowed_at(0.0) > 1000, "light {l}: shadows on the ground");
        }
    });
}

/// Occluders below the plane or beyond the light cast nothing with `planar`: a box sunk under
/// the ground and one above the point light leave the ground fully lit (both would project onto
/// it without the clipping), while a box between the light and the ground does cast.
#[test]
fn planar_ignores_occluders_below_the_plane_or_beyond_the_light() {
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
    let shadowed = |src: &str| {
        let source = penumbra_scene::load::Source {
            label: "clip.toml",
            dir: std::path::Path::new("."),
        };
        let scene = penumbra_scene::load::parse_scene_toml(src, &source).expect("scene");
        let _turn = gpu_turn();
        let mut s = Session::new(gpu(), &scene, SessionOptions::new(320, 180, 1)).expect("session");
        let info = find_technique("planar").expect("planar");
        let f = s
            .frame(info, &info.params_from(&[]).expect("params"))
            .expect("frame");
        f.visibility.iter().filter(|v| **v < 0.5).count()
    };
    assert_eq!(
        shadowed(&toml("")),
        0,
        "nothing between the light and the ground"
    );
    let between = "[[object]]\nname = \"between\"\nmesh = \"box\"\nsize = [0.5, 0.5, 0.5]\ntranslate = [0.0, 1.5, 0.0]\n";
    assert!(shadowed(&toml(between)) > 250, "the box between casts");
}
