//! Half-edge tests on real meshes from `../shared/models/` (beside the repository root).
//! Each test is skipped, with a message saying so, when that folder is absent (and fails
//! instead when `CI` is set).

use std::path::PathBuf;

use penumbra_scene::{HalfEdgeMesh, load::load_mesh_file};

fn model(name: &str) -> Option<PathBuf> {
    penumbra_scene::shared_models::for_test(name)
}

#[test]
fn spot_welds_into_a_closed_genus_0_surface() {
    let Some(p) = model("spot.obj") else { return };
    let mesh = load_mesh_file(&p).expect("spot.obj loads");
    let he = HalfEdgeMesh::from_mesh(&mesh);
    // spot is split along UV seams: without welding it would have boundary edges.
    assert!(
        he.positions.len() < mesh.positions.len(),
        "welding merged seam vertices"
    );
    assert_eq!(he.report.boundary_edges, 0, "{:?}", he.report);
    assert_eq!(he.report.non_manifold_edges, 0, "{:?}", he.report);
    assert_eq!(
        he.report.euler_characteristic(),
        2,
        "genus 0: {:?}",
        he.report
    );
    assert!(
        he.half_edges
            .iter()
            .all(|h| h.twin != penumbra_scene::halfedge::NONE)
    );
}

#[test]
fn bunny_boundary_loops_are_found() {
    let Some(p) = model("stanford-bunny.obj") else {
        return;
    };
    let mesh = load_mesh_file(&p).expect("bunny loads");
    let he = HalfEdgeMesh::from_mesh(&mesh);
    let loops = he.boundary_loops();
    // The scan has holes in its base: a handful of boundary loops, every boundary half-edge in
    // exactly one loop, and each loop closes (its last vertex leads back to its first).
    assert!(
        !loops.is_empty() && loops.len() < 20,
        "{} loops",
        loops.len()
    );
    let in_loops: usize = loops.iter().map(|l| l.len()).sum();
    assert_eq!(in_loops, he.report.boundary_edges);
    for l in &loops {
        assert!(l.len() >= 3, "a hole has at least 3 edges: {l:?}");
        let (first, last) = (l[0], *l.last().expect("non-empty"));
        let closes = he.one_ring(last).contains(&first);
        assert!(closes, "loop of {} does not close", l.len());
    }
    eprintln!(
        "bunny: {:?}, {} boundary loops of sizes {:?}",
        he.report,
        loops.len(),
        loops.iter().map(|l| l.len()).collect::<Vec<_>>()
    );
}

#[test]
fn messy_meshes_are_reported_not_fatal() {
    for name in ["suzanne.obj", "teapot.obj"] {
        let Some(p) = model(name) else { return };
        let mesh = load_mesh_file(&p).expect("loads");
        let he = HalfEdgeMesh::from_mesh(&mesh);
        // suzanne has open eye holes; the teapot has open, non-manifold seams.
        assert!(!he.report.is_closed_manifold(), "{name}: {:?}", he.report);
        assert_eq!(
            he.report.faces + he.report.degenerate_faces,
            mesh.triangle_count()
        );
        eprintln!("{name}: {:?}", he.report);
    }
}

/// A hand-written glTF: one quad (two triangles) under a translated node with a red material,
/// a KHR_lights_punctual spot light and a camera. Node transforms, base colour, the light and
/// the camera must all arrive in the scene.
#[test]
fn gltf_scene_brings_meshes_transforms_colour_lights_and_camera() {
    let dir = std::env::temp_dir().join(format!("penumbra-gltf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp");
    let positions: [[f32; 3]; 4] = [
        [-1.0, 0.0, -1.0],
        [1.0, 0.0, -1.0],
        [1.0, 0.0, 1.0],
        [-1.0, 0.0, 1.0],
    ];
    let indices: [u16; 6] = [0, 2, 1, 0, 3, 2];
    let mut bin = Vec::new();
    for p in positions.iter().flatten() {
        bin.extend_from_slice(&p.to_le_bytes());
    }
    for i in indices {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    std::fs::write(dir.join("quad.bin"), &bin).expect("bin");
    let json = format!(
        r#"{{
  "asset": {{ "version": "2.0" }},
  "extensionsUsed": ["KHR_lights_punctual"],
  "extensions": {{ "KHR_lights_punctual": {{ "lights": [
      {{ "type": "spot", "color": [1.0, 0.5, 0.25], "intensity": 100.0,
         "spot": {{ "outerConeAngle": 0.5 }} }} ] }} }},
  "scene": 0,
  "scenes": [{{ "nodes": [0, 1, 2] }}],
  "nodes": [
    {{ "mesh": 0, "translation": [0.0, 2.0, 0.0] }},
    {{ "extensions": {{ "KHR_lights_punctual": {{ "light": 0 }} }}, "translation": [0.0, 5.0, 0.0],
       "rotation": [-0.7071068, 0.0, 0.0, 0.7071068] }},
    {{ "camera": 0, "translation": [0.0, 1.0, 6.0] }}
  ],
  "cameras": [{{ "type": "perspective", "perspective": {{ "yfov": 0.8, "znear": 0.1 }} }}],
  "materials": [{{ "pbrMetallicRoughness": {{ "baseColorFactor": [0.9, 0.1, 0.1, 1.0] }} }}],
  "meshes": [{{ "primitives": [{{ "attributes": {{ "POSITION": 0 }}, "indices": 1, "material": 0 }}] }}],
  "buffers": [{{ "uri": "quad.bin", "byteLength": {len} }}],
  "bufferViews": [
    {{ "buffer": 0, "byteOffset": 0, "byteLength": 48 }},
    {{ "buffer": 0, "byteOffset": 48, "byteLength": 12 }}
  ],
  "accessors": [
    {{ "bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
       "min": [-1.0, 0.0, -1.0], "max": [1.0, 0.0, 1.0] }},
    {{ "bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR" }}
  ]
}}"#,
        len = bin.len()
    );
    let path = dir.join("scene.gltf");
    std::fs::write(&path, json).expect("gltf");
    let scene = penumbra_scene::load::load_scene_file(&path).expect("glTF scene loads");
    assert_eq!(scene.objects.len(), 1);
    let o = &scene.objects[0];
    assert_eq!(o.mesh.triangle_count(), 2);
    let b = o.bounds_ws();
    assert!(
        (b.min.y - 2.0).abs() < 1e-6 && (b.max.y - 2.0).abs() < 1e-6,
        "node translation applied: {b:?}"
    );
    assert!((o.color - glam::Vec3::new(0.9, 0.1, 0.1)).length() < 1e-6);
    // Normals computed (the file has none), facing +y for this winding.
    assert!(
        o.mesh.normals.iter().all(|n| (n.y - 1.0).abs() < 1e-5),
        "{:?}",
        o.mesh.normals
    );
    assert_eq!(scene.lights.len(), 1);
    let l = &scene.lights[0];
    assert_eq!(l.kind, penumbra_scene::LightKind::Spot);
    assert!((l.position_ws.y - 5.0).abs() < 1e-5);
    // Rotated -90 degrees about x: the light's -z axis points down.
    assert!(
        (l.direction_ws - glam::Vec3::NEG_Y).length() < 1e-5,
        "{}",
        l.direction_ws
    );
    assert!((l.cone_angle_deg - 0.5f32.to_degrees()).abs() < 1e-3);
    assert_eq!(l.intensity, 1.0, "normalised to the brightest light");
    assert!((scene.camera.position_ws - glam::Vec3::new(0.0, 1.0, 6.0)).length() < 1e-6);
    assert!((scene.camera.fov_y_deg - 0.8f32.to_degrees()).abs() < 1e-3);
    std::fs::remove_dir_all(&dir).ok();
}
