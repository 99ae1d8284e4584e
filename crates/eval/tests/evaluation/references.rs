//! The references themselves: the hard one against an independent ray cast, ambient occlusion
//! against closed forms (an open plane is unoccluded; a room's corners are not), and the
//! ambient layer scored against it.

use std::sync::OnceLock;

use glam::Vec3;
use penumbra_eval::compare::rows;
use penumbra_eval::given::GivenVisibility;
use penumbra_eval::{Session, SessionOptions};
use penumbra_reference::geometric;
use penumbra_render::{Reference, Scored, TechniqueInfo};

use crate::common::{gpu, gpu_turn, with_session};

/// 400 random surface pixels of the default scene: the BVH's hard reference agrees with a
/// brute-force ray cast against every triangle from the same geometric origin (the facet's
/// own shadow where the light is below it, else Wächter & Binder's offset along the facet
/// normal).
#[test]
fn reference_hard_agrees_with_a_brute_force_ray_cast() {
    with_session("default", |s| {
        let hard = s.reference(Reference::Hard).expect("hard").values.clone();
        let tris = s.scene.triangles_ws();
        let light = s.scene.lights[0].clone();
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
            let p = Vec3::from_array(s.geometric.positions[i]);
            let n = s.geometric.normal(i);
            let blocked = if geometric::above(n, light.dir_to_light(p)) {
                let o = geometric::offset_origin(p, n);
                let to = light.position_ws - o;
                penumbra_reference::brute_force_occluded(&tris, o, to.normalize(), to.length())
            } else {
                true
            };
            checked += 1;
            shadowed += blocked as u32;
            disagree += (blocked != (hard[i] == 0.0)) as u32;
        }
        assert!(
            shadowed > 10,
            "the sample includes shadowed pixels: {shadowed}"
        );
        // Two independent intersection routines may split a ray that grazes a shared edge
        // exactly; 400 random pixels should not contain one.
        assert_eq!(disagree, 0, "{disagree} of {checked} pixels disagree");
    });
}

/// An icosphere of level 1 (80 facets, smooth normals: each vertex's normal is its direction
/// from the centre), built here, alone in the scene and lit from the side by a point light.
const ICO_SPHERE: &str = r#"
name = "ico-sphere"
[camera]
position = [0.0, 0.4, 4.0]
target = [0.0, 0.0, 0.0]
fov_y_deg = 30.0
[[light]]
kind = "point"
position = [6.0, 0.5, 0.5]
# A placeholder (a TOML scene needs an object): replaced by the icosphere built below.
[[object]]
mesh = "plane"
size = [0.01, 0.01]
"#;

fn icosphere_level_1() -> penumbra_scene::Mesh {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut positions: Vec<Vec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|v| Vec3::from_array(*v).normalize())
    .collect();
    let faces: [[u32; 3]; 20] = [
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    // One subdivision: each face into four, the edge midpoints pushed onto the sphere (shared
    // between the two faces of an edge).
    let mut mid = std::collections::HashMap::new();
    let mut midpoint = |a: u32, b: u32, positions: &mut Vec<Vec3>| {
        *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
            let m = ((positions[a as usize] + positions[b as usize]) * 0.5).normalize();
            positions.push(m);
            positions.len() as u32 - 1
        })
    };
    let mut indices = Vec::new();
    for [a, b, c] in faces {
        let (ab, bc, ca) = (
            midpoint(a, b, &mut positions),
            midpoint(b, c, &mut positions),
            midpoint(c, a, &mut positions),
        );
        indices.extend([a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca]);
    }
    let normals = positions.clone();
    penumbra_scene::Mesh {
        positions,
        normals,
        indices,
    }
}

/// The closed form of the terminator: on a convex mesh nothing but the facet itself can hide
/// the light, so the hard truth is dark on exactly the pixels whose facet faces away from the
/// light — every one of them, the terminator band's (smooth normal toward the light) included
/// — and lit everywhere else. The coarse sphere (80 facets, up to 20° between a facet and its
/// corners' normals) has a wide band: tens of pixels at 320×180.
#[test]
fn the_coarse_spheres_dark_pixels_are_its_turned_away_facets() {
    let source = penumbra_scene::load::Source {
        label: "ico-sphere.toml",
        dir: std::path::Path::new("."),
    };
    let mut scene = penumbra_scene::load::parse_scene_toml(ICO_SPHERE, &source).expect("scene");
    let ico = icosphere_level_1();
    assert_eq!(ico.triangle_count(), 80);
    scene.objects = vec![penumbra_scene::Object {
        name: "ico".into(),
        mesh: std::sync::Arc::new(ico),
        transform: glam::Mat4::IDENTITY,
        color: Vec3::ONE,
    }];
    let _turn = gpu_turn();
    let mut s = Session::new(gpu(), &scene, SessionOptions::new(320, 180, 1)).expect("session");
    let hard = s.reference(Reference::Hard).expect("hard").values.clone();
    let light = scene.lights[0].clone();
    let eye = scene.camera.position_ws;
    let (mut band, mut dark, mut lit, mut inside) = (0, 0, 0, 0);
    for (i, v) in hard.iter().enumerate() {
        if v.is_nan() {
            continue;
        }
        // The facet drawn at the pixel, from the scene's own triangles (not the session's).
        let tri = scene.triangles_ws()[s.base.triangle[i] as usize];
        let facet = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
        let p = Vec3::from_array(s.base.position[i]);
        let away = facet.dot(light.position_ws - p) <= 0.0;
        if facet.dot(eye - p) <= 0.0 {
            // A facet seen from behind (the two-sided G-buffer lets a far-side triangle win a
            // silhouette pixel whose centre passes outside the near side): the view inside the
            // closed sphere, where the light is hidden whichever way the facet faces.
            assert_eq!(*v, 0.0, "pixel {i}, seen from inside the sphere");
            inside += 1;
        } else {
            assert_eq!(
                *v == 0.0,
                away,
                "pixel {i}: truth {v}, facet turned away {away}"
            );
        }
        // The band by its definition: the shading normal toward the light, the seen facet not.
        let seen = s.geometric.normal(i);
        let shading = Vec3::from_array(s.base.normal[i]);
        let to_light = light.position_ws - p;
        band += (shading.dot(to_light) > 0.0 && seen.dot(to_light) <= 0.0) as u32;
        dark += (*v == 0.0) as u32;
        lit += (*v != 0.0) as u32;
    }
    eprintln!(
        "ico-sphere: {dark} dark pixels ({band} in the terminator band), {lit} lit, {inside} seen from inside"
    );
    assert!(band > 20, "the band is tens of pixels wide: {band}");
    assert!(dark > 1000 && lit > 1000, "{dark} dark, {lit} lit");
    // Silhouette pixels only: a few tens at most of some 20,000.
    assert!(inside < 50, "{inside} pixels seen from inside");
    assert_eq!(s.terminator_px[0] as u32, band);
}

const OPEN_PLANE: &str = r#"
name = "open-plane"
[camera]
position = [0.0, 3.0, 4.0]
target = [0.0, 0.0, 0.0]
[[light]]
kind = "directional"
direction = [0.2, -1.0, 0.1]
[[object]]
mesh = "plane"
size = [6.0, 6.0]
"#;

/// Nothing above an open plane can occlude it: its obscurance is exactly 1 on every surface
/// pixel, whatever the falloff (every ray escapes, ρ = 1).
#[test]
fn ao_of_an_open_plane_is_one_everywhere() {
    let source = penumbra_scene::load::Source {
        label: "open-plane.toml",
        dir: std::path::Path::new("."),
    };
    let scene = penumbra_scene::load::parse_scene_toml(OPEN_PLANE, &source).expect("scene");
    for falloff in ["step", "linear", "sqrt", "exp"] {
        let mut opts = SessionOptions::new(160, 90, 1);
        opts.ao.falloff = Some(falloff.into());
        opts.ao.samples = 16;
        let _turn = gpu_turn();
        let mut s = Session::new(gpu(), &scene, opts).expect("session");
        let ao = s.reference(Reference::Ao).expect("ao").values.clone();
        let surface: Vec<f32> = ao.iter().copied().filter(|v| !v.is_nan()).collect();
        assert!(surface.len() > 5000, "the plane fills much of the view");
        assert!(
            surface.iter().all(|&v| v == 1.0),
            "{falloff}: AO below 1 on an open plane"
        );
    }
}

/// Inside the room, where walls meet each other, the floor or the ceiling, they occlude:
/// obscurance well below 1 in the corners and along the edges the camera sees, and 1 (open)
/// on most of the floor farther than the AO radius from the walls.
#[test]
fn ao_inside_the_room_is_below_one_in_the_corners() {
    with_session("room", |s| {
        let ao = s.reference(Reference::Ao).expect("ao").values.clone();
        let radius = s.falloff.max_distance();
        // The built-in room's walls, floor and ceiling are 0.1 thick: their inner faces lie
        // 0.1 inside the scene's bounds.
        let b = s.scene.bounds_ws();
        let (lo, hi) = (b.min + Vec3::splat(0.1), b.max - Vec3::splat(0.1));
        let (mut corner_px, mut corner_sum, mut open_px, mut open_one) = (0, 0.0f64, 0, 0);
        for (i, p) in s.base.position.iter().enumerate() {
            let p = Vec3::from_array(*p);
            if !p.is_finite() {
                continue;
            }
            // Distance to the nearest inner face along each axis.
            let d = (p - lo).min(hi - p);
            let near = [d.x, d.y, d.z]
                .iter()
                .filter(|&&v| v < 0.1 * radius)
                .count();
            if near >= 2 {
                corner_px += 1;
                corner_sum += ao[i] as f64;
            }
            let (dx, dy, dz) = (d.x, p.y - lo.y, d.z);
            if dy.abs() < 1e-3 && dx > 1.5 * radius && dz > 1.5 * radius {
                open_px += 1;
                open_one += (ao[i] == 1.0) as usize;
            }
        }
        assert!(
            corner_px > 200,
            "the camera sees the room's corners and edges: {corner_px}"
        );
        let corner_mean = corner_sum / corner_px as f64;
        eprintln!(
            "room AO: {corner_px} corner pixels at {corner_mean:.3} mean, {open_one} of {open_px} open floor pixels at 1"
        );
        // Where two planes meet at a right angle, within a tenth of L_max of both, the other
        // plane fills about half the hemisphere within L_max: far from unoccluded.
        assert!(corner_mean < 0.8, "corner obscurance {corner_mean}");
        assert!(open_px > 100, "open floor pixels: {open_px}");
        // Occluders (the room's furniture) stand on the floor: most open floor is far from them.
        assert!(
            open_one * 2 > open_px,
            "{open_one} of {open_px} open floor pixels at 1"
        );
    });
}

/// What the test technique gives: every light's visibility, and the ambient layer.
type Given = (Vec<f32>, Vec<f32>);
static GIVEN_AO: OnceLock<std::sync::Mutex<Given>> = OnceLock::new();

/// Writes the given layers, as an AO technique writes its ambient layer.
fn given_ao(
    _: &penumbra_render::Gpu,
    _: &penumbra_render::FrameLayouts,
    _: &penumbra_render::Params,
) -> Result<Box<dyn penumbra_render::Technique>, penumbra_render::RenderError> {
    let (vis, ao) = GIVEN_AO.get().expect("set").lock().expect("lock").clone();
    Ok(Box::new(GivenVisibility::new(vis, Some(ao))))
}

static TEST_AO: TechniqueInfo = TechniqueInfo {
    name: "test-ambient",
    description: "writes a given ambient layer (test only)",
    reference: Reference::Ao,
    scored: Scored::Surfaces,
    samples_choose_reference: false,
    zone_note: None,
    params: &[],
    create: given_ao,
    shaders: Vec::new,
    structs: &[],
    views: &[],
};

/// A technique that writes the ambient layer is scored on it, against the AO reference, on
/// every surface pixel (one row, `layer` = ambient): the reference's own values score 0; all
/// ones (no occlusion) do not; and the lit image multiplies the ambient term by the layer.
#[test]
fn the_ambient_layer_is_scored_against_the_ao_reference() {
    with_session("room", |s| {
        let ao = s.reference(Reference::Ao).expect("ao").values.clone();
        let lit: Vec<f32> = ao
            .iter()
            .map(|v| if v.is_nan() { f32::NAN } else { 1.0 })
            .collect();
        let vis = vec![1.0; s.base.position.len() * s.scene.lights.len()];
        let mut score_with = |values: Vec<f32>| {
            *GIVEN_AO.get_or_init(Default::default).lock().expect("lock") = (vis.clone(), values);
            let params = TEST_AO.params_from(&[]).expect("params");
            let run = s.run_scored(&TEST_AO, params).expect("run");
            (rows(s, &run), run.frame)
        };
        let (exact, exact_frame) = score_with(ao.clone());
        assert_eq!(exact.len(), 1);
        let r = &exact[0];
        assert_eq!((r.layer, r.light, r.reference), ("ambient", None, "ao"));
        let surfaces = ao.iter().filter(|v| !v.is_nan()).count();
        assert_eq!(r.score.pixels, surfaces, "every surface pixel is scored");
        // f16 layers: the round trip is within half an ulp of 1 (2⁻¹¹).
        assert!(r.score.mae < 5e-4, "{:?}", r.score);
        let (open, open_frame) = score_with(lit);
        assert!(open[0].score.mae > 0.01, "{:?}", open[0].score);
        // The ambient row's own names: no occlusion at all is too bright by exactly its error.
        assert_eq!(open[0].ao_mae, Some(open[0].score.mae));
        let bias = open[0].ao_bias.expect("ao_bias");
        assert!(
            (bias - open[0].score.mae).abs() < 1e-9 && bias > 0.01,
            "{bias}"
        );
        // Occluded ambient is darker: summed over the image, the lit image loses light.
        let sum = |c: &[u8]| c.iter().map(|&x| x as u64).sum::<u64>();
        assert!(sum(&exact_frame.color) < sum(&open_frame.color));
    });
}
