//! A unit box above a plane, lit from above, must cast the shadow that similar triangles
//! predict.

use penumbra_render::{FrameOutput, FrameRequest, Renderer, SceneGpu, View, find_technique};

use crate::{gpu, toml_scene};

fn scene(light: &str) -> penumbra_scene::Scene {
    let src = format!(
        r#"
[camera]
position = [0.0, 7.0, 0.0]
target = [0.0, 0.0, 0.0]
fov_y_deg = 60.0
up = [0.0, 0.0, -1.0]

{light}

[[object]]
mesh = "plane"
size = [8.0, 8.0]

# A unit box from y = 1 to y = 2.
[[object]]
mesh = "box"
size = [1.0, 1.0, 1.0]
translate = [0.0, 1.5, 0.0]
"#
    );
    toml_scene(&src)
}

fn render(scene: &penumbra_scene::Scene, technique: &str, sets: &[&str]) -> FrameOutput {
    let gpu = gpu();
    let info = find_technique(technique).expect("technique");
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let params = info.params_from(&sets).expect("params");
    let mut renderer = Renderer::new(gpu);
    let sg = SceneGpu::new(gpu, scene);
    let mut t = info.build(gpu, &renderer.layouts, &params).expect("create");
    let view = View::of_scene(scene, 256, 256);
    renderer
        .render(gpu, &sg, &view, t.as_mut(), &FrameRequest::EVERYTHING)
        .expect("render")
}

/// Classifies every visible ground pixel against `in_shadow(x, z)` and its distance to the
/// shadow's edge. Returns (pixels checked, wrong beyond the margin, wrong within it).
fn check(
    frame: &FrameOutput,
    in_shadow: impl Fn(f32, f32) -> (bool, f32),
    margin: f32,
) -> (usize, usize, usize) {
    let (mut n, mut wrong_far, mut wrong_near) = (0, 0, 0);
    for (i, p) in frame.position.iter().enumerate() {
        if !frame.is_surface(i) || p[1].abs() > 1e-4 {
            continue; // background or the box
        }
        n += 1;
        let (expect_shadow, edge_dist) = in_shadow(p[0], p[2]);
        let shadowed = frame.visibility[i] < 0.5;
        if shadowed != expect_shadow {
            if edge_dist > margin {
                wrong_far += 1;
            } else {
                wrong_near += 1;
            }
        }
    }
    (n, wrong_far, wrong_near)
}

/// Signed distance outside an axis-aligned rectangle, for the margin test.
fn rect(x: f32, z: f32, x0: f32, x1: f32, z0: f32, z1: f32) -> (bool, f32) {
    let inside = x > x0 && x < x1 && z > z0 && z < z1;
    let d = if inside {
        (x - x0).min(x1 - x).min(z - z0).min(z1 - z)
    } else {
        let dx = (x0 - x).max(x - x1).max(0.0);
        let dz = (z0 - z).max(z - z1).max(0.0);
        dx.max(dz)
    };
    (inside, d)
}

#[test]
fn point_light_above_a_box_casts_the_similar_triangles_footprint() {
    // Light at height 4. The box's top face (y = 2) projects onto the ground scaled by
    // 4 / (4 - 2) = 2 (half-width 1.0); its bottom face (y = 1) by 4 / 3. The shadow is the
    // larger square, |x|, |z| < 1.
    let s = scene("[[light]]\nkind = \"point\"\nposition = [0.0, 4.0, 0.0]\n");
    let f = render(&s, "shadow-map", &["map_size=1024"]);
    // Margin: one shadow-map texel on the ground (at most: the 8 m plane seen under a ~110°
    // frustum from 4 m is ~11.5 m across 1024 texels, 1.1 cm; the map fitted to the box is
    // finer) plus one camera pixel (2·7·tan 30° / 256 = 3.2 cm), rounded up.
    let (n, far, near) = check(&f, |x, z| rect(x, z, -1.0, 1.0, -1.0, 1.0), 0.05);
    assert!(n > 20_000, "ground visible: {n}");
    assert_eq!(
        far, 0,
        "pixels wrong farther than the margin from the edge ({near} near it)"
    );
    // Only the band around the 8 m perimeter of the shadow may disagree: at most a few
    // hundred pixels (band area 8 m × 0.1 m over 3.2 cm pixels ≈ 780).
    assert!(near < 800, "{near}");

    // Without shadows every ground pixel is lit: the same check finds the whole footprint wrong.
    let f = render(&s, "none", &[]);
    let (_, far, _) = check(&f, |x, z| rect(x, z, -1.0, 1.0, -1.0, 1.0), 0.05);
    assert!(far > 1000, "none must miss the shadow: {far}");
}

#[test]
fn directional_light_shadow_is_the_box_swept_along_the_light() {
    // Light travels along (1, -2, 0): a point at height y lands y / 2 further along +x.
    // Bottom face (y = 1) lands on x in [0, 1], top face (y = 2) on [0.5, 1.5]: the shadow is
    // x in [0, 1.5], z in [-0.5, 0.5].
    let s = scene("[[light]]\nkind = \"directional\"\ndirection = [1.0, -2.0, 0.0]\n");
    let f = render(&s, "shadow-map", &["map_size=1024"]);
    // The orthographic map spans at most the scene's ~8.5 m across 1024 texels (8 mm; fitted
    // to the box, less) plus a pixel.
    let (n, far, near) = check(&f, |x, z| rect(x, z, 0.0, 1.5, -0.5, 0.5), 0.05);
    assert!(n > 20_000);
    assert_eq!(
        far, 0,
        "pixels wrong beyond the margin ({near} near the edge)"
    );
    assert!(near < 500, "{near}");
}

#[test]
fn dump_rows_start_at_the_top_and_normals_are_unit() {
    // The camera looks down with -z up on screen: the top image row sees the far side
    // (z < 0), the bottom row z > 0.
    let s = scene("[[light]]\nkind = \"point\"\nposition = [0.0, 4.0, 0.0]\n");
    let f = render(&s, "none", &[]);
    let w = f.width as usize;
    let h = f.height as usize;
    // A tenth of the way in: the plane's edge lies just inside the view.
    let top = f.position[(h / 10) * w + w / 2];
    let bottom = f.position[(h - 1 - h / 10) * w + w / 2];
    assert!(
        top[2] < -1.0 && bottom[2] > 1.0,
        "top {top:?} bottom {bottom:?}"
    );
    for (i, n) in f.normal.iter().enumerate() {
        if f.is_surface(i) {
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            assert!((len - 1.0).abs() < 1e-3, "normal {n:?}");
        }
    }
}
