//! Every input the fuzzers (`fuzz/`, `scripts/fuzz.sh`) found, minimised, under
//! `tests/fuzz-regressions/<target>/`, run through the same checks as the fuzz target
//! (`penumbra_scene::fuzzing`), plus what each one must now give.

use std::path::{Path, PathBuf};

use penumbra_scene::fuzzing;

fn inputs(target: &str) -> Vec<PathBuf> {
    penumbra_scene::fuzzing::regression_inputs(Path::new(env!("CARGO_MANIFEST_DIR")), target)
}

fn named(target: &str, name: &str) -> Vec<u8> {
    bytes(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fuzz-regressions")
            .join(target)
            .join(name),
    )
}

fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Each target's findings pass its checks (no panic, whole meshes, one-line errors).
#[test]
fn every_finding_passes_its_target() {
    let dir = fuzzing::scratch_dir("regressions");
    let mut n = 0;
    for p in inputs("toml_scene") {
        fuzzing::toml_scene(&bytes(&p), &dir);
        n += 1;
    }
    for p in inputs("obj") {
        fuzzing::obj(&bytes(&p), &dir);
        n += 1;
    }
    for p in inputs("gltf") {
        fuzzing::gltf(&bytes(&p), &dir);
        n += 1;
    }
    for p in inputs("halfedge") {
        fuzzing::halfedge(&bytes(&p), false);
        n += 1;
    }
    for p in inputs("gltf_export") {
        fuzzing::export_round_trip(&bytes(&p), &dir);
        n += 1;
    }
    assert!(n >= 7, "the findings are checked in: {n}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A camera coordinate of 1.9e39 is a finite TOML float but not a finite f32: refused with
/// its key, in one line (it used to load as an infinite camera position).
#[test]
fn numbers_past_f32_are_refused_by_key() {
    let src = named("toml_scene", "camera-past-f32-range.toml");
    let e = penumbra_scene::load::parse_scene_toml(
        std::str::from_utf8(&src).expect("utf-8"),
        &penumbra_scene::load::Source {
            label: "s.toml",
            dir: Path::new("."),
        },
    )
    .expect_err("refused");
    assert_eq!(
        e.to_string(),
        "s.toml: camera.position[1]: not a finite number"
    );
}

/// A GLB whose header gives a length below its own 12 bytes used to wrap to a 4 GB allocation
/// inside the gltf crate (an overflow panic in debug builds): now one line, before gltf reads.
#[test]
fn a_glb_length_below_its_header_is_one_error() {
    let dir = fuzzing::scratch_dir("glb-regression");
    let p = dir.join("short.glb");
    std::fs::write(&p, named("gltf", "glb-length-below-header.glb")).expect("write");
    let e = penumbra_scene::load::load_mesh_file(&p).expect_err("refused");
    assert!(
        e.to_string()
            .ends_with("malformed glTF: binary header says 0 bytes, the file has 12"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Coincident vertices make the weld tolerance denormal; the weld's cell keys used to saturate
/// and overflow. Now they weld into one vertex (and the soup's triangles are degenerate).
#[test]
fn coincident_vertices_weld_into_one() {
    let w = penumbra_scene::mesh::weld_by_position(&[glam::Vec3::splat(0.25); 4]);
    assert_eq!((w.positions.len(), w.remap), (1, vec![0, 0, 0, 0]));
    let far = [
        glam::Vec3::splat(1e20),
        glam::Vec3::splat(1e20) + glam::Vec3::X * 1e15,
    ];
    assert_eq!(
        penumbra_scene::mesh::weld_by_position(&far).positions.len(),
        2
    );
}

/// Panics inside the third-party parsers on hostile input are contained: one error line
/// naming the file, nothing else. gltf-json's validation indexes an accessor out of range (a
/// panic in any build); tobj overflows a texture-coordinate index (a panic where overflow is
/// checked, as in the fuzz build; here, in release, tobj's own error).
#[test]
fn third_party_parser_panics_are_one_error_line() {
    let dir = fuzzing::scratch_dir("parser-panics");
    let load = |file: &str, data: Vec<u8>| {
        let ext = file.rsplit('.').next().expect("extension");
        let p = dir.join(format!("input.{ext}"));
        std::fs::write(&p, data).expect("write");
        let m = penumbra_scene::load::load_mesh_file(&p)
            .expect_err("refused")
            .to_string();
        assert!(!m.contains('\n'), "{m}");
        (p, m)
    };
    let f = "accessor-index-out-of-range-in-gltf-json.gltf";
    let (p, m) = load(f, named("gltf", f));
    let want = format!(
        "{}: malformed glTF: its parser failed (index out of bounds",
        p.display()
    );
    assert!(m.starts_with(&want), "{m}");
    let f = "texcoord-index-overflow-in-tobj.obj";
    let (p, m) = load(f, named("obj", f));
    assert!(
        m.starts_with(&format!("{}:", p.display())) && m.contains("malformed OBJ"),
        "{m}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A mesh name with a line break in it (`mesh = "\n"`, and the fuzzer's first find, a path
/// `…\ny.obj`) used to split the error in two lines; the break is now shown escaped.
#[test]
fn a_line_break_in_a_mesh_path_stays_on_one_line() {
    let parse = |src: &str| {
        penumbra_scene::load::parse_scene_toml(
            src,
            &penumbra_scene::load::Source {
                label: "s.toml",
                dir: Path::new("/nowhere"),
            },
        )
        .expect_err("refused")
        .to_string()
    };
    let src = named("toml_scene", "newline-in-mesh-path.toml");
    let e = parse(std::str::from_utf8(&src).expect("utf-8"));
    assert!(
        e.starts_with("s.toml: object[0]: mesh \"\\n\" is neither"),
        "{e}"
    );
    let e = parse("[[object]]\nmesh = \"a\\nb.obj\"\n");
    assert_eq!(e, "/nowhere/a\\nb.obj: mesh file not found");
}

/// CI's fuzzer found a glTF scene loading with an infinite camera. Three ways there: a camera
/// node (or a light's) whose translation is past f32 (1e39 parses as infinity), and meshes
/// spanning ±3e38, whose framing camera overflows. Each is now one error naming the file
/// (and the node).
#[test]
fn overflowing_placements_in_gltf_are_refused() {
    let dir = fuzzing::scratch_dir("gltf-placements");
    let scene_error = |file: &str| {
        let p = dir.join(file);
        std::fs::write(&p, named("gltf", file)).expect("write");
        let e = penumbra_scene::load::load_scene_file(&p)
            .expect_err("refused")
            .to_string();
        assert!(!e.contains('\n'), "{e}");
        (p.display().to_string(), e)
    };
    for (file, node) in [
        ("camera-node-translation-overflows.gltf", 1),
        ("light-node-translation-overflows.gltf", 1),
    ] {
        let (p, e) = scene_error(file);
        assert_eq!(
            e,
            format!(
                "{p}: node {node}: its world transform is not finite (a light or camera cannot be placed)"
            )
        );
    }
    let (p, e) = scene_error("scene-bounds-overflow.gltf");
    assert!(
        e.starts_with(&format!("{p}: the scene's bounds (")) && e.ends_with("give it one"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Sizes read from a file, multiplied or negated, in checked arithmetic (an audit after the
/// `npy` target's find): an OBJ face index of i64::MIN (negating it overflowed: a panic, since
/// this crate checks overflow in release too), a glTF accessor of 2^40 elements without a
/// buffer view (the reader allocated for them up front: an abort, which no panic handler
/// catches), and one of 2^62 elements whose last lies past 2^64 bytes. Each one error line naming
/// the file and what is wrong.
#[test]
fn sizes_from_a_file_are_checked_before_use() {
    let dir = fuzzing::scratch_dir("checked-sizes");
    let mesh_error = |file: &str| {
        let ext = file.rsplit('.').next().expect("extension");
        let p = dir.join(format!("input.{ext}"));
        std::fs::write(&p, named(ext, file)).expect("write");
        let e = penumbra_scene::load::load_mesh_file(&p)
            .expect_err("refused")
            .to_string();
        assert!(!e.contains('\n'), "{e}");
        (p.display().to_string(), e)
    };
    let (p, e) = mesh_error("face-index-i64-min.obj");
    assert!(
        e.starts_with(&format!("{p}:")) && e.contains("bad face vertex `-9223372036854775808`"),
        "{e}"
    );
    let (p, e) = mesh_error("viewless-accessor-count-2-40.gltf");
    assert_eq!(
        e,
        format!("{p}: accessor 0: 1099511627776 elements without a buffer view (at most 16777216)")
    );
    let (p, e) = mesh_error("accessor-overruns-view.gltf");
    assert!(
        e.starts_with(&format!("{p}:")) && e.contains("overrun its buffer view"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// CI's fuzzer (`gltf_export`, seed 1): a ground plane 7.7e28 wide is finite, but the distance
/// to its far corner is not, so the camera's fitted far plane was infinite and the export
/// wrote it as JSON null. Refused at load, naming the file.
#[test]
fn bounds_past_the_clip_planes_are_refused() {
    let src = named("gltf_export", "plane-past-the-clip-planes.toml");
    let e = penumbra_scene::load::parse_scene_toml(
        std::str::from_utf8(&src).expect("utf-8"),
        &penumbra_scene::load::Source {
            label: "s.toml",
            dir: Path::new("."),
        },
    )
    .expect_err("refused")
    .to_string();
    assert!(
        e.starts_with("s.toml: the scene's bounds (")
            && e.ends_with("are too large for the camera's clip planes in f32"),
        "{e}"
    );
}

/// CI's fuzzer again (`gltf_export`, seed 1): a sun's direction with z = -7.7e28 is finite,
/// but its length is not, so it normalised to the zero vector and the export placed the sun
/// at a null translation. Refused at load, naming the light.
#[test]
fn a_direction_past_f32_squares_is_refused() {
    let src = named("gltf_export", "direction-past-f32-squares.toml");
    let e = penumbra_scene::load::parse_scene_toml(
        std::str::from_utf8(&src).expect("utf-8"),
        &penumbra_scene::load::Source {
            label: "s.toml",
            dir: Path::new("."),
        },
    )
    .expect_err("refused")
    .to_string();
    assert!(
        e.starts_with("s.toml: light[1]")
            && e.ends_with("direction is too large to normalise in f32"),
        "{e}"
    );
}
