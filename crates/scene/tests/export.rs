//! `penumbra export`'s promise: a scene written as glTF and loaded back is the same scene, bit
//! for bit (every triangle, normal, colour, transform, light, the camera, ambient and AO), so
//! every technique's `compare` scores are the same; and another glTF reader sees the camera,
//! lights and materials a renderer needs without reading penumbra's extras.

use std::path::{Path, PathBuf};

use penumbra_scene::export::{EXTRAS_KEY, export_gltf};
use penumbra_scene::fuzzing::assert_same_scene;
use penumbra_scene::load::load_scene_file;
use penumbra_scene::{LightKind, Scene, load_scene};

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("penumbra-export-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn round_trip(scene: &Scene, dir: &Path) {
    let export = export_gltf(scene, 16.0 / 9.0);
    for ext in ["glb", "gltf"] {
        let path = dir.join(format!("{}.{ext}", scene.name));
        export.write(&path).expect("export writes");
        let back = load_scene_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_same_scene(scene, &back, &format!("{} as .{ext}", scene.name));
        // Written whole: no temporary file left beside it.
        let left: Vec<_> = std::fs::read_dir(dir)
            .expect("dir")
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(left.is_empty(), "{left:?}");
    }
}

#[test]
fn every_builtin_scene_loads_back_bit_for_bit() {
    let dir = tmp_dir("builtin");
    for b in penumbra_scene::BUILTIN_SCENES {
        round_trip(&load_scene(b.name).expect("builtin"), &dir);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn example_scenes_with_real_meshes_load_back_bit_for_bit() {
    if penumbra_scene::shared_models::for_test("stanford-bunny.obj").is_none() {
        return;
    }
    let dir = tmp_dir("examples");
    let examples = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    for name in ["models", "lone-spot", "soft-sun", "two-lights"] {
        let p = examples.join(format!("{name}.toml"));
        let s = load_scene_file(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        round_trip(&s, &dir);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// What another engine reads without the extras: the lights and the camera as glTF says them.
#[test]
fn plain_gltf_readers_see_the_lights_and_camera() {
    let scene = load_scene("default").expect("default");
    let dir = tmp_dir("plain");
    let path = dir.join("default.glb");
    export_gltf(&scene, 2.0).write(&path).expect("export");
    let (doc, _, _) = gltf::import(&path).expect("the gltf crate imports the export");
    let lights: Vec<_> = doc.lights().expect("KHR_lights_punctual").collect();
    assert_eq!(lights.len(), scene.lights.len());
    let node = doc
        .nodes()
        .find(|n| n.light().is_some())
        .expect("a light node");
    let t = node.transform().decomposed().0;
    let l = &scene.lights[0];
    assert_eq!(l.kind, LightKind::Point);
    assert_eq!(glam::Vec3::from_array(t), l.position_ws);
    let cam = doc.cameras().next().expect("a camera");
    let gltf::camera::Projection::Perspective(p) = cam.projection() else {
        panic!("perspective camera expected");
    };
    assert_eq!(p.aspect_ratio(), Some(2.0));
    let fov = p.yfov().to_degrees();
    assert!((fov - scene.camera.fov_y_deg).abs() < 1e-4, "{fov}");
    // The camera node looks at the target: its -Z axis is the view direction.
    let cnode = doc
        .nodes()
        .find(|n| n.camera().is_some())
        .expect("camera node");
    let (t, r, _) = cnode.transform().decomposed();
    let fwd = glam::Quat::from_array(r) * glam::Vec3::NEG_Z;
    let want = (scene.camera.target_ws - scene.camera.position_ws).normalize();
    assert!(fwd.dot(want) > 1.0 - 1e-5, "{fwd} vs {want}");
    assert!(glam::Vec3::from_array(t).distance(scene.camera.position_ws) < 1e-4);
    let extras = doc
        .scenes()
        .next()
        .and_then(|s| s.extras().clone())
        .expect("extras");
    assert!(extras.get().contains(EXTRAS_KEY));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn malformed_penumbra_extras_are_one_line_naming_the_file() {
    let scene = load_scene("default").expect("default");
    let dir = tmp_dir("bad");
    let path = dir.join("bad.gltf");
    export_gltf(&scene, 1.0).write(&path).expect("export");
    let text = std::fs::read_to_string(&path).expect("read");
    let bad = text.replacen("\"fov_y_deg\":", "\"fov_y_deg\":1e9,\"x\":", 1);
    assert!(bad != text, "the extras hold the camera's fov");
    std::fs::write(&path, bad).expect("write");
    let e = load_scene_file(&path)
        .expect_err("a 1e9-degree fov is refused")
        .0;
    assert!(
        e.contains("bad.gltf") && e.contains("fov_y_deg") && !e.contains('\n'),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
