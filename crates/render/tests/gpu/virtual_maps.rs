//! The virtual shadow map's cache across frames: a still frame draws no page, a moved object
//! invalidates only the pages it touched, and what the cache then shows is what a new
//! instance draws from nothing.

use glam::{Mat4, Vec3};
use penumbra_render::{FrameOutput, FrameRequest, Renderer, SceneGpu, View, find_technique};

use crate::{gpu, toml_scene};

const SCENE: &str = r#"
[camera]
position = [0.0, 12.0, 9.0]
target = [0.0, 0.0, 0.0]
fov_y_deg = 50.0

[[light]]
kind = "directional"
direction = [-0.3, -1.0, -0.2]

[[object]]
mesh = "plane"
size = [24.0, 24.0]

[[object]]
mesh = "box"
size = [1.0, 1.0, 1.0]
translate = [-5.0, 0.5, 0.0]

[[object]]
mesh = "box"
size = [1.0, 1.0, 1.0]
translate = [5.0, 0.5, 0.0]
"#;

fn measure(f: &FrameOutput, key: &str) -> f64 {
    f.measures
        .iter()
        .find(|m| m.0 == key)
        .map(|m| m.1)
        .unwrap_or_else(|| panic!("{key} missing from {:?}", f.measures))
}

/// Frame 1 draws every page it requests; frame 2 (still) none; moving the second box by a
/// metre invalidates only pages around it (fewer than a tenth of those held: the first box,
/// 10 m away, and most of the ground keep theirs), and the frame after the move is the same,
/// pixel for pixel, as a new instance's first frame of the moved scene. A camera moving half a
/// metre a frame draws a counted few pages each frame, not the whole set.
#[test]
fn pages_are_kept_until_what_they_show_moves() {
    let gpu = gpu();
    let scene = toml_scene(SCENE);
    let info = find_technique("virtual-shadow-map").expect("technique");
    let params = info.params_from(&[]).expect("params");
    let mut renderer = Renderer::new(gpu);
    let mut sg = SceneGpu::new(gpu, &scene);
    let mut t = info.build(gpu, &renderer.layouts, &params).expect("create");
    let mut fresh = info.build(gpu, &renderer.layouts, &params).expect("create");
    let view = View::of_scene(&scene, 256, 256);
    let mut frame = |sg: &SceneGpu, view: &View, t: &mut Box<dyn penumbra_render::Technique>| {
        renderer
            .render(gpu, sg, view, t.as_mut(), &FrameRequest::EVERYTHING)
            .expect("render")
    };
    let f1 = frame(&sg, &view, &mut t);
    let requested = measure(&f1, "pages_requested");
    assert!(requested > 20.0, "{requested}");
    assert_eq!(measure(&f1, "pages_drawn"), requested);
    let f2 = frame(&sg, &view, &mut t);
    assert_eq!(measure(&f2, "pages_drawn"), 0.0);
    assert_eq!(f2.visibility, f1.visibility);

    let moved = Mat4::from_translation(Vec3::new(5.0, 0.5, 1.0));
    sg.set_object_transform(gpu, 2, moved).expect("move");
    let f3 = frame(&sg, &view, &mut t);
    let invalidated = measure(&f3, "pages_invalidated");
    eprintln!(
        "{requested} pages; the move invalidated {invalidated}, the next frame drew {}",
        measure(&f3, "pages_drawn")
    );
    assert!(
        invalidated > 0.0 && invalidated < 0.1 * requested,
        "{invalidated} of {requested}"
    );
    assert!(measure(&f3, "pages_drawn") <= invalidated + 0.1 * requested);
    let f4 = frame(&sg, &view, &mut fresh);
    assert!(
        f3.visibility == f4.visibility,
        "the cache after the move differs from a new map"
    );

    let mut drawn = Vec::new();
    let mut cam = scene.camera.clone();
    for _ in 0..3 {
        cam.position_ws += Vec3::new(0.5, 0.0, 0.0);
        cam.target_ws += Vec3::new(0.5, 0.0, 0.0);
        let v = View::new(cam.clone(), 256, 256);
        let f = frame(&sg, &v, &mut t);
        drawn.push(measure(&f, "pages_drawn"));
    }
    eprintln!("a camera moving 0.5 m a frame: pages drawn {drawn:?} of {requested}");
    assert!(drawn.iter().all(|&d| d < 0.5 * requested), "{drawn:?}");
}
