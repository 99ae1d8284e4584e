//! The checks the fuzz targets (`fuzz/`) run on each input, here so that the regression tests
//! (`tests/fuzz_regressions.rs`, over the minimised inputs in `tests/fuzz-regressions/`) run
//! exactly the same ones. Each function panics where an invariant breaks: a loaded mesh must be
//! whole (triangles, indices in range, finite positions, a finite normal per vertex), a scene's
//! transforms, lights and camera finite, an error one line; a half-edge build must pass
//! [`HalfEdgeMesh::check`] and weld consistently.

use std::fmt::Display;
use std::path::{Path, PathBuf};

use glam::Vec3;

use crate::halfedge::NONE;
use crate::load::{Source, load_mesh_file, load_scene_file, parse_scene_toml};
use crate::{HalfEdgeMesh, Mesh, Scene};

/// A tiny OBJ for scene files to point at (`mesh = "tiny.obj"`).
pub const TINY_OBJ: &str =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n";

/// A scratch folder for one process, with `tiny.obj` in it.
pub fn scratch_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("penumbra-fuzz-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("scratch dir");
    std::fs::write(d.join("tiny.obj"), TINY_OBJ).expect("tiny.obj");
    d
}

/// The regression inputs a crate keeps for fuzz target `target`
/// (`<crate_dir>/tests/fuzz-regressions/<target>/`), sorted; none where the folder is missing.
pub fn regression_inputs(crate_dir: &Path, target: &str) -> Vec<PathBuf> {
    let dir = crate_dir.join("tests/fuzz-regressions").join(target);
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    v.sort();
    v
}

/// An error is one non-empty line (the CLI prints it as `error: …`).
pub fn assert_one_line(e: &impl Display) {
    let s = e.to_string();
    assert!(!s.is_empty(), "empty error message");
    assert!(!s.contains('\n'), "error of more than one line: {s:?}");
}

/// A mesh is whole: indices in triangles and in range, positions finite, one finite normal
/// per vertex.
fn assert_whole_mesh(m: &Mesh) {
    assert_eq!(m.indices.len() % 3, 0, "indices not in triangles");
    let n = m.positions.len();
    assert!(
        m.indices.iter().all(|&i| (i as usize) < n),
        "index out of range"
    );
    assert!(
        m.positions.iter().all(|p| p.is_finite()),
        "non-finite position"
    );
    assert_eq!(m.normals.len(), n, "normals per vertex");
    assert!(m.normals.iter().all(|v| v.is_finite()), "non-finite normal");
}

/// A scene is whole: every mesh whole, every transform finite, every light's numbers finite,
/// and the camera's position, target and field of view finite.
fn assert_whole_scene(s: &Scene) {
    for o in &s.objects {
        assert_whole_mesh(&o.mesh);
        assert!(
            o.transform.is_finite(),
            "non-finite transform of {}",
            o.name
        );
    }
    for l in &s.lights {
        assert!(
            l.position_ws.is_finite() && l.direction_ws.is_finite(),
            "non-finite light"
        );
        assert!(
            l.radius.is_finite() && l.intensity.is_finite(),
            "non-finite light"
        );
        assert!(
            l.color.is_finite() && l.angular_radius_deg.is_finite(),
            "non-finite light"
        );
    }
    let c = &s.camera;
    assert!(
        c.position_ws.is_finite() && c.target_ws.is_finite(),
        "non-finite camera"
    );
    assert!(c.fov_y_deg.is_finite(), "non-finite camera");
}

/// The TOML scene parser and builder on `data`, with `dir` (holding `tiny.obj`) beside it.
pub fn toml_scene(data: &[u8], dir: &Path) {
    let Ok(src) = std::str::from_utf8(data) else {
        return;
    };
    match parse_scene_toml(
        src,
        &Source {
            label: "fuzz.toml",
            dir,
        },
    ) {
        Ok(s) => assert_whole_scene(&s),
        Err(e) => assert_one_line(&e),
    }
}

/// The OBJ loader on `data` (written to `dir/input.obj`).
pub fn obj(data: &[u8], dir: &Path) {
    let path = dir.join("input.obj");
    std::fs::write(&path, data).expect("write input");
    match load_mesh_file(&path) {
        Ok(m) => assert_whole_mesh(&m),
        Err(e) => assert_one_line(&e),
    }
}

/// The glTF loader on `data`: `.glb` when it starts with the binary magic, else `.gltf`; as a
/// mesh file and as a scene.
pub fn gltf(data: &[u8], dir: &Path) {
    let name = if data.starts_with(b"glTF") {
        "input.glb"
    } else {
        "input.gltf"
    };
    let path = dir.join(name);
    std::fs::write(&path, data).expect("write input");
    match load_mesh_file(&path) {
        Ok(m) => assert_whole_mesh(&m),
        Err(e) => assert_one_line(&e),
    }
    match load_scene_file(&path) {
        Ok(s) => assert_whole_scene(&s),
        Err(e) => assert_one_line(&e),
    }
}

/// The half-edge build on a triangle soup decoded from `data`: byte 0 sets the vertex count
/// (1 to 64), then three bytes per vertex (signed coordinates on a grid of 1/4, so corners
/// coincide and weld often), then index bytes (modulo the count), three per triangle.
/// `break_twin` corrupts one twin before the check (to show that the check catches it).
pub fn halfedge(data: &[u8], break_twin: bool) {
    let Some((&count, rest)) = data.split_first() else {
        return;
    };
    let n = (count as usize % 64) + 1;
    if rest.len() < 3 * n {
        return;
    }
    let (coords, index_bytes) = rest.split_at(3 * n);
    let positions: Vec<Vec3> = coords
        .chunks_exact(3)
        .map(|c| Vec3::new(c[0] as i8 as f32, c[1] as i8 as f32, c[2] as i8 as f32) * 0.25)
        .collect();
    let indices: Vec<u32> = index_bytes
        .chunks_exact(3)
        .flat_map(|t| t.iter().map(|&i| (i as usize % n) as u32))
        .collect();
    let mut he = HalfEdgeMesh::build(&positions, &indices);
    if break_twin && let Some(h) = he.half_edges.iter().position(|e| e.twin != NONE) {
        let t = he.half_edges[h].twin as usize;
        he.half_edges[h].twin = he.half_edges[t].next;
    }
    if let Err(e) = he.check() {
        panic!("half-edge invariant broken: {e}");
    }
    assert_eq!(he.remap.len(), positions.len(), "one weld entry per vertex");
    assert!(
        he.remap.iter().all(|&w| (w as usize) < he.positions.len()),
        "weld out of range"
    );
    assert_eq!(
        he.report.faces + he.report.degenerate_faces,
        indices.len() / 3,
        "every triangle kept or counted degenerate"
    );
    let mut cells: Vec<[u32; 3]> = he
        .positions
        .iter()
        .map(|p| p.to_array().map(f32::to_bits))
        .collect();
    cells.sort_unstable();
    assert!(
        cells.windows(2).all(|w| w[0] != w[1]),
        "two welded vertices at one position"
    );
}

fn bits3(v: glam::Vec3) -> [u32; 3] {
    v.to_array().map(f32::to_bits)
}

/// Every field penumbra renders or scores with, compared by bits (an export loaded back
/// must be the scene it was).
pub fn assert_same_scene(a: &Scene, b: &Scene, what: &str) {
    assert_eq!(a.name, b.name, "{what}: name");
    assert_eq!(a.ambient.to_bits(), b.ambient.to_bits(), "{what}: ambient");
    assert_eq!(a.ambient_occlusion, b.ambient_occlusion, "{what}: AO");
    assert_eq!(a.camera, b.camera, "{what}: camera");
    assert_eq!(a.objects.len(), b.objects.len(), "{what}: objects");
    for (x, y) in a.objects.iter().zip(&b.objects) {
        let w = format!("{what}/{}", x.name);
        assert_eq!(x.name, y.name, "{w}: name");
        assert_eq!(bits3(x.color), bits3(y.color), "{w}: colour");
        assert_eq!(
            x.transform.to_cols_array().map(f32::to_bits),
            y.transform.to_cols_array().map(f32::to_bits),
            "{w}: transform"
        );
        assert_eq!(x.mesh.indices, y.mesh.indices, "{w}: indices");
        let p = |m: &Mesh| m.positions.iter().map(|v| bits3(*v)).collect::<Vec<_>>();
        let n = |m: &Mesh| m.normals.iter().map(|v| bits3(*v)).collect::<Vec<_>>();
        assert!(p(&x.mesh) == p(&y.mesh), "{w}: positions differ");
        assert!(n(&x.mesh) == n(&y.mesh), "{w}: normals differ");
    }
    let ta = a.triangles_ws();
    let tb = b.triangles_ws();
    assert!(
        ta.iter()
            .flatten()
            .map(|v| bits3(*v))
            .eq(tb.iter().flatten().map(|v| bits3(*v))),
        "{what}: world-space triangles differ"
    );
    assert_eq!(a.lights.len(), b.lights.len(), "{what}: lights");
    for (i, (x, y)) in a.lights.iter().zip(&b.lights).enumerate() {
        let w = format!("{what}: light {i}");
        assert_eq!(x.kind, y.kind, "{w}");
        assert_eq!(bits3(x.position_ws), bits3(y.position_ws), "{w}: position");
        assert_eq!(
            bits3(x.direction_ws),
            bits3(y.direction_ws),
            "{w}: direction"
        );
        assert_eq!(bits3(x.color), bits3(y.color), "{w}: colour");
        for (f, u, v) in [
            ("radius", x.radius, y.radius),
            ("angular radius", x.angular_radius_deg, y.angular_radius_deg),
            ("cone", x.cone_angle_deg, y.cone_angle_deg),
            ("intensity", x.intensity, y.intensity),
        ] {
            assert_eq!(u.to_bits(), v.to_bits(), "{w}: {f}");
        }
    }
}

/// The glTF export's round trip on a TOML scene decoded from `data` (see [`toml_scene`]):
/// exported as `.glb` into `dir` and loaded back, it must be the same scene, bit for bit.
pub fn export_round_trip(data: &[u8], dir: &Path) {
    let Ok(src) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(scene) = parse_scene_toml(
        src,
        &Source {
            label: "fuzz.toml",
            dir,
        },
    ) else {
        return;
    };
    let path = dir.join("export.glb");
    crate::export::export_gltf(&scene, 16.0 / 9.0)
        .write(&path)
        .expect("a loaded scene exports");
    match load_scene_file(&path) {
        Ok(back) => assert_same_scene(&scene, &back, "export round trip"),
        Err(e) => panic!("the export of a loaded scene does not load back: {e}"),
    }
}
