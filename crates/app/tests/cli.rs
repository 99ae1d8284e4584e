//! End-to-end tests of the `penumbra` binary, for what only the binary can show: bad input
//! gives one clear line and no output; a good run writes the documented files, and nothing
//! else on stderr. (The techniques' scores are tested in process: `penumbra-eval`'s tests.)

use std::path::{Path, PathBuf};
use std::process::Command;

struct Run {
    code: i32,
    stderr_lines: Vec<String>,
    stdout: String,
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("penumbra-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("tmp dir");
    d
}

fn penumbra(dir: &Path, args: &[&str]) -> Run {
    let out = Command::new(env!("CARGO_BIN_EXE_penumbra"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run penumbra");
    let stderr = String::from_utf8_lossy(&out.stderr);
    Run {
        code: out.status.code().unwrap_or(-1),
        // Every line: Mesa's device-select layer is skipped, so it prints nothing of its own.
        stderr_lines: stderr.lines().map(str::to_string).collect(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
    }
}

/// Runs a render that must fail with one line mentioning every `needles`, and leave no PNG.
fn fails(dir: &Path, args: &[&str], needles: &[&str]) {
    let mut full = vec!["render", "--out", "out.png"];
    if !args
        .iter()
        .any(|a| a.starts_with("--width") || a.starts_with("--height"))
    {
        full.extend_from_slice(&["--width", "64", "--height", "36"]);
    }
    full.extend_from_slice(args);
    let r = penumbra(dir, &full);
    assert_ne!(r.code, 0, "{args:?} must fail");
    assert_eq!(
        r.stderr_lines.len(),
        1,
        "{args:?}: one line, got {:?}",
        r.stderr_lines
    );
    let line = &r.stderr_lines[0];
    assert!(!line.contains("panicked"), "{line}");
    assert!(line.starts_with("error: "), "{line}");
    for n in needles {
        assert!(line.contains(n), "{args:?}: {line:?} should mention {n:?}");
    }
    assert!(
        !dir.join("out.png").exists(),
        "{args:?}: no output on failure"
    );
    assert!(!dir.join("out.png.tmp").exists());
}

const GOOD: &str = r#"
[camera]
position = [0.0, 2.0, 6.0]
target = [0.0, 0.5, 0.0]

[[light]]
kind = "point"
position = [2.0, 5.0, 2.0]

[[object]]
mesh = "plane"
size = [10.0, 10.0]

[[object]]
mesh = "MESH"
"#;

#[test]
fn bad_input_gives_one_clear_line_and_no_output() {
    let d = tmpdir("bad");
    let w = |name: &str, text: &str| std::fs::write(d.join(name), text).expect("write");
    w("missing-mesh.toml", &GOOD.replace("MESH", "nothere.obj"));
    w("bad.obj", "v 0 0 0\nv 1 0 0\nv oops 1 0\nf 1 2 3\n");
    w("bad-obj.toml", &GOOD.replace("MESH", "bad.obj"));
    w("empty.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    w("empty-obj.toml", &GOOD.replace("MESH", "empty.obj"));
    w(
        "bad.gltf",
        "{ \"asset\": { \"version\": \"2.0\" }, \"nodes\": [ }",
    );
    w("bad.toml", "[camera]\nposition = [0.0, 2.0\n");
    w(
        "nan.toml",
        &GOOD
            .replace("MESH", "sphere")
            .replace("[2.0, 5.0, 2.0]", "[2.0, nan, 2.0]"),
    );

    fails(
        &d,
        &["--scene", "nofile.toml"],
        &["nofile.toml", "not found"],
    );
    fails(
        &d,
        &["--scene", "missing-mesh.toml"],
        &["nothere.obj", "not found"],
    );
    fails(
        &d,
        &["--scene", "bad-obj.toml"],
        &["bad.obj:3", "malformed OBJ"],
    );
    fails(
        &d,
        &["--scene", "empty-obj.toml"],
        &["empty.obj", "no triangles"],
    );
    fails(
        &d,
        &["--scene", "bad.gltf"],
        &["bad.gltf", "malformed glTF", "line 1"],
    );
    fails(&d, &["--scene", "bad.toml"], &["bad.toml:2"]);
    fails(
        &d,
        &["--scene", "nan.toml"],
        &["nan.toml", "light[0].position[1]", "finite"],
    );
    fails(
        &d,
        &["--scene", "nosuchscene"],
        &["nosuchscene", "default, pillars, room"],
    );
    fails(
        &d,
        &["--technique", "raytrace-magic"],
        &["raytrace-magic", "none, shadow-map"],
    );
    fails(
        &d,
        &["--set", "bais=0.1"],
        &[
            "bais",
            "bias, contact, contact_length, contact_steps, contact_thickness, cull, debug, frustum, map_size",
        ],
    );
    fails(&d, &["--set", "bias=nan"], &["bias", "finite"]);
    fails(&d, &["--width", "0"], &["--width", "at least 1"]);
    fails(&d, &["--height", "0"], &["--height", "at least 1"]);
    fails(
        &d,
        &["--width", "100000"],
        &["100000", "max_texture_dimension_2d"],
    );
    fails(&d, &["--set", "map_size=100000"], &["map_size", "16384"]);

    // compare shares the loaders and parameter checks, and checks its own options.
    // A command that must fail with one line mentioning every needle, and write no `out`.
    let refuses = |full: Vec<&str>, out: &str, needles: &[&str]| {
        let r = penumbra(&d, &full);
        assert_ne!(r.code, 0, "{full:?}");
        assert_eq!(r.stderr_lines.len(), 1, "{full:?}: {:?}", r.stderr_lines);
        for n in needles {
            assert!(
                r.stderr_lines[0].contains(n),
                "{:?} should mention {n}",
                r.stderr_lines[0]
            );
        }
        assert!(!d.join(out).exists());
    };
    let compare = |args: &[&str], needles: &[&str]| {
        let mut full = vec!["compare", "--json", "r.json"];
        if !args.contains(&"--width") {
            full.extend_from_slice(&["--width", "64", "--height", "36"]);
        }
        full.extend_from_slice(args);
        refuses(full, "r.json", needles);
    };
    compare(&["--technique", "nope"], &["nope", "shadow-map"]);
    compare(
        &["--set", "frobnicate=3"],
        &["frobnicate", "bias, blend, blocker_samples"],
    );
    compare(&["--samples", "0"], &["--samples 0"]);
    compare(
        &["--samples", "100000000"],
        &["--samples 100000000", "16384"],
    );
    compare(
        &["--width", "16000", "--height", "16000"],
        &["16000", "pixels"],
    );
    compare(&["--scene", "missing-mesh.toml"], &["nothere.obj"]);

    // bench volumes checks its options and the technique's parameters before any work.
    let bench = |args: &[&str], needles: &[&str]| {
        let mut full = vec!["bench", "volumes", "--json", "b.json", "--scene", "default"];
        full.extend_from_slice(args);
        refuses(full, "b.json", needles);
    };
    bench(&["--frames", "0"], &["--frames 0", "1..=10000"]);
    bench(
        &["--set", "method=sideways"],
        &["method=sideways", "auto, zpass, zfail"],
    );
    bench(
        &["--set", "bias=1"],
        &["shadow-volumes has no parameter", "extrusion"],
    );
    bench(&["--width", "0"], &["--width", "at least 1"]);

    // The ambient-occlusion options and technique lists are checked too.
    compare(
        &["--ao-falloff", "cubic"],
        &["--ao-falloff cubic", "step, linear, sqrt, exp"],
    );
    compare(&["--ao-radius", "-1"], &["--ao-radius", "positive"]);
    compare(&["--ao-samples", "0"], &["--ao-samples 0"]);
    compare(&["--technique", "pcf,laser"], &["laser", "shadow-volumes"]);
    compare(&["--technique", "pcf,"], &["empty name"]);
    fails(
        &d,
        &["--technique", "pcf,nope"],
        &["nope", "none, shadow-map"],
    );
    fails(&d, &["--frames", "20000"], &["--frames 20000", "10000"]);
    // Hardware ray queries where the adapter has none (lavapipe and llvmpipe): one line naming
    // the missing feature, for both ray-traced techniques.
    for t in ["ray-traced", "rtao"] {
        fails(
            &d,
            &["--technique", t, "--set", "backend=ray-query"],
            &[t, "EXPERIMENTAL_RAY_QUERY", "backend=compute"],
        );
    }
    fails(
        &d,
        &["--technique", "pcss", "--ao", "pcf"],
        &["--ao", "gtao"],
    );
    fails(
        &d,
        &["--technique", "gtao", "--ao", "ssao"],
        &["--technique gtao", "shadow techniques only"],
    );
    // Tuning over several scenes is for the biases: an AO technique is refused before any work.
    let r = penumbra(
        &d,
        &[
            "tune",
            "--scene",
            "default",
            "--scene",
            "room",
            "--technique",
            "ssao",
            "--json",
            "t.json",
        ],
    );
    assert_ne!(r.code, 0);
    assert_eq!(r.stderr_lines.len(), 1, "{:?}", r.stderr_lines);
    assert!(
        r.stderr_lines[0].contains("--technique ssao") && r.stderr_lines[0].contains("one --scene"),
        "{:?}",
        r.stderr_lines
    );
    assert!(!d.join("t.json").exists());
    std::fs::remove_dir_all(&d).ok();
}

/// `compare` writes every reference beside the scores (`reference_ao.npy` H×W, the hard and
/// area ones H×W×L), one result row per technique and layer in the order of the comma list,
/// and the JSON records how ambient occlusion was defined.
#[test]
fn compare_writes_every_reference_and_a_row_per_layer() {
    let d = tmpdir("compare");
    let r = penumbra(
        &d,
        &[
            "compare",
            "--technique",
            "shadow-map,none",
            "--width",
            "160",
            "--height",
            "90",
            "--samples",
            "4",
            "--ao-samples",
            "8",
            "--json",
            "r.json",
            "--out-dir",
            "out",
        ],
    );
    assert_eq!(r.code, 0, "{:?}", r.stderr_lines);
    assert!(r.stderr_lines.is_empty(), "{:?}", r.stderr_lines);
    let shape = |name: &str| penumbra_metrics::read_npy_f32(&d.join("out").join(name)).expect(name);
    assert_eq!(shape("reference_hard.npy").0, vec![90, 160, 1]);
    assert_eq!(shape("reference_area.npy").0, vec![90, 160, 1]);
    let (s, ao) = shape("reference_ao.npy");
    assert_eq!(s, vec![90, 160]);
    let surface: Vec<f32> = ao.iter().copied().filter(|v| !v.is_nan()).collect();
    assert!(surface.iter().all(|v| (0.0..=1.0).contains(v)) && surface.len() > 1000);
    for f in [
        "reference_ao.png",
        "shadow-map/heatmap.png",
        "none/visibility.npy",
    ] {
        assert!(d.join("out").join(f).exists(), "{f}");
    }
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("r.json")).expect("json"))
            .expect("parse");
    let techniques: Vec<&str> = j["results"]
        .as_array()
        .expect("results")
        .iter()
        .map(|r| r["technique"].as_str().expect("name"))
        .collect();
    assert_eq!(techniques, ["shadow-map", "none"]);
    let row = &j["results"][0];
    assert_eq!(
        (row["layer"].as_str(), row["light"].as_u64()),
        (Some("light"), Some(0))
    );
    for key in [
        "wrong_pct",
        "false_shadow_pct",
        "false_light_pct",
        "mae",
        "penumbra_mae",
        "flip_mean",
        "wall_ms",
        "gpu_ms",
        "stages",
        "reference",
    ] {
        assert!(row.get(key).is_some(), "row field {key}");
    }
    assert_eq!(j["ao"]["falloff"], "linear");
    assert!(j["ao"]["radius"].as_f64().is_some_and(|r| r > 0.0));
    std::fs::remove_dir_all(&d).ok();
}

/// `render --frames N` measures a steady-state loop first and says what it allocated after
/// the first frame (nothing); with a comma list it writes one image per technique.
#[test]
fn render_measures_a_steady_loop_and_takes_a_technique_list() {
    let d = tmpdir("frames");
    let r = penumbra(
        &d,
        &[
            "render",
            "--technique",
            "shadow-map,pcf",
            "--frames",
            "5",
            "--width",
            "160",
            "--height",
            "90",
            "--out",
            "a.png",
            "--dump",
            "dump",
        ],
    );
    assert_eq!(r.code, 0, "{:?}", r.stderr_lines);
    assert!(
        r.stdout.contains("0 buffers, 0 textures, 0 bind groups"),
        "{}",
        r.stdout
    );
    assert!(d.join("a-shadow-map.png").exists() && d.join("a-pcf.png").exists());
    let meta: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(d.join("dump/pcf/frame.json")).expect("frame.json"),
    )
    .expect("parse");
    assert_eq!(meta["frame_loop"]["frames"], 5);
    assert_eq!(meta["frame_loop"]["created_after_first"]["textures"], 0);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn no_adapter_names_the_package_to_install() {
    let d = tmpdir("noadapter");
    // Point the Vulkan loader at no driver: no adapter at all.
    let out = Command::new(env!("CARGO_BIN_EXE_penumbra"))
        .args(["render", "--out", "out.png"])
        .env("WGPU_BACKEND", "vulkan")
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .current_dir(&d)
        .output()
        .expect("run");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("mesa-vulkan-drivers") && !err.contains("panicked"),
        "{err}"
    );
    assert!(!d.join("out.png").exists());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn render_writes_png_and_dump_with_documented_shapes() {
    let d = tmpdir("good");
    let r = penumbra(
        &d,
        &[
            "render",
            "--scene",
            "default",
            "--technique",
            "shadow-map",
            "--width",
            "160",
            "--height",
            "90",
            "--out",
            "a.png",
            "--dump",
            "dump",
        ],
    );
    assert_eq!(r.code, 0, "{:?}", r.stderr_lines);
    // No stray lines (Mesa's `XDG_RUNTIME_DIR is invalid` among them) on a good run.
    assert!(r.stderr_lines.is_empty(), "{:?}", r.stderr_lines);
    let png = std::fs::read(d.join("a.png")).expect("png");
    assert_eq!(&png[1..4], b"PNG");
    let shape =
        |name: &str| penumbra_metrics::read_npy_f32(&d.join("dump").join(name)).expect(name);
    let (s, pos) = shape("position.npy");
    assert_eq!(s, vec![90, 160, 3]);
    assert_eq!(shape("normal.npy").0, vec![90, 160, 3]);
    let (s, vis) = shape("visibility.npy");
    assert_eq!(s, vec![90, 160, 1]);
    // Row 0 is the top of the image: the default camera sees sky there, ground at the bottom.
    assert!(
        pos[..160 * 3].iter().all(|v| v.is_nan()),
        "top row is background"
    );
    let last = &pos[89 * 160 * 3..];
    assert!(last.iter().all(|v| v.is_finite()), "bottom row is ground");
    // The default scene has shadows: some surface pixels are dark, most are lit.
    let dark = vis.iter().filter(|v| **v < 0.5).count();
    assert!(dark > 100 && dark < vis.len() / 2, "{dark}");
    assert!(d.join("dump/image.png").exists());
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("dump/frame.json")).expect("json"))
            .expect("parse");
    assert!(["vulkan", "gl"].contains(&meta["backend"].as_str().unwrap_or("")));
    assert!(meta["params"]["bias"].is_number() && meta["params"]["map_size"].is_number());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn list_and_scenes_export_round_trip() {
    let d = tmpdir("list");
    let r = penumbra(&d, &["list"]);
    assert_eq!(r.code, 0);
    assert!(
        r.stdout.contains("shadow-map") && r.stdout.contains("none") && r.stdout.contains("bias")
    );
    let r = penumbra(&d, &["scenes"]);
    assert!(
        r.stdout.contains("default") && r.stdout.contains("pillars") && r.stdout.contains("room")
    );
    let r = penumbra(&d, &["scenes", "--export", "room"]);
    assert_eq!(r.code, 0);
    std::fs::write(d.join("room.toml"), &r.stdout).expect("write");
    let scene = penumbra_scene::load_scene(d.join("room.toml").to_str().expect("utf8"))
        .expect("exported scene loads");
    assert_eq!(scene.name, "room");
    let r = penumbra(&d, &["scenes", "--export", "nope"]);
    assert_ne!(r.code, 0);
    assert!(r.stderr_lines[0].contains("default, pillars, room"));
    std::fs::remove_dir_all(&d).ok();
}

/// `bench frames` writes, per technique, the median and spread of wall and GPU ms over the
/// asked-for frames, the ratio to `none` (measured first in the same run, whatever the list),
/// the stages, and the machine's description; `none`, which draws only the G-buffer and the
/// lighting, has the lowest GPU time; a sweep writes a series and an exponent per technique.
#[test]
fn bench_frames_writes_medians_ratios_and_a_sweep() {
    let d = tmpdir("bench-frames");
    let r = penumbra(
        &d,
        &[
            "bench",
            "frames",
            "--technique",
            "shadow-map,gtao,ray-traced",
            // The file's shape, not its figures, at the smallest size and count that give
            // every field (each technique's frames and its light sweep were 37 s at 320×180
            // and 30 frames: the suite's longest end-to-end run).
            "--width",
            "160",
            "--height",
            "90",
            "--frames",
            "5",
            "--warmup",
            "2",
            "--sweep-lights",
            "--json",
            "f.json",
            "--plots",
            "plots",
        ],
    );
    assert_eq!(r.code, 0, "{:?}", r.stderr_lines);
    let text = std::fs::read_to_string(d.join("f.json")).expect("f.json");
    let j: serde_json::Value = serde_json::from_str(&text).expect("json");
    for key in [
        "adapter",
        "backend",
        "driver",
        "cpu",
        "git_revision",
        "width",
        "frames",
    ] {
        assert!(j.get(key).is_some(), "field {key}");
    }
    let rows = j["techniques"].as_array().expect("techniques");
    let names: Vec<&str> = rows
        .iter()
        .filter_map(|r| r["technique"].as_str())
        .collect();
    assert_eq!(names, ["none", "shadow-map", "gtao", "ray-traced"]);
    let gpu = |r: &serde_json::Value| r["gpu_ms"]["median"].as_f64().expect("gpu median");
    for row in rows {
        assert_eq!(row["frames"], 5);
        assert!(row["wall_ms"]["median"].as_f64().is_some_and(|w| w > 0.0));
        assert!(row["wall_ms"]["p90"].as_f64() >= row["wall_ms"]["p10"].as_f64());
        assert!(row["gpu_ratio"].as_f64().is_some() && row["stages"].is_array());
        assert!(
            gpu(row) >= gpu(&rows[0]),
            "{}: below none",
            row["technique"]
        );
    }
    assert_eq!(rows[0]["gpu_ratio"].as_f64(), Some(1.0));
    let sweep = &j["sweeps"][0];
    assert_eq!(sweep["variable"], "lights");
    let sm = sweep["series"]
        .as_array()
        .and_then(|a| a.iter().find(|s| s["technique"] == "shadow-map"))
        .expect("shadow-map series");
    assert_eq!(sm["ms"].as_array().map(|a| a.len()), Some(5));
    assert!(sm["exponent"].as_f64().is_some());
    assert!(r.stdout.contains("x none"));
    // The plot, and the report's reading of the same file (`report --bench`).
    let svg = std::fs::read_to_string(d.join("plots/lights.svg")).expect("plots/lights.svg");
    assert_eq!(svg.matches("<polyline").count(), 4, "a line per technique");
    let b = penumbra_eval::report::BenchFile::read(&d.join("f.json")).expect("report reads it");
    assert_eq!((b.techniques.len(), b.sweeps.len()), (4, 1));
    let html = penumbra_eval::report::cost_section(&d, 0, &b).expect("cost section");
    assert!(html.contains("cost_0_lights.svg") && d.join("cost_0_lights.svg").exists());
    let bad = d.join("bad.json");
    std::fs::write(&bad, "{\"scene\": 3}").expect("write");
    let e = penumbra_eval::report::BenchFile::read(&bad).expect_err("not a bench file");
    assert!(
        e.to_string()
            .contains("bad.json: not a `penumbra bench frames --json` file")
    );
    std::fs::remove_dir_all(&d).ok();
}

/// `bench reference --rays-out` writes every hard shadow ray it traces (7 f32 each, unit
/// directions), the scene's triangles (9 f32 each) and a header counting both; it takes one
/// scene only.
#[test]
fn bench_reference_writes_its_rays() {
    let d = tmpdir("rays-out");
    let args = [
        "bench",
        "reference",
        "--scene",
        "default",
        "--width",
        "64",
        "--height",
        "36",
        "--samples",
        "4",
        "--rays-out",
        "rays.f32",
    ];
    let r = penumbra(&d, &args);
    assert_eq!(r.code, 0, "{:?}", r.stderr_lines);
    let header: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("rays.f32.json")).expect("header"))
            .expect("json");
    let rays = std::fs::read(d.join("rays.f32")).expect("rays");
    let tris = std::fs::read(d.join("rays.f32.triangles")).expect("triangles");
    let n = header["rays"].as_u64().expect("rays");
    assert!(
        n > 1000 && rays.len() as u64 == n * 7 * 4,
        "{n} rays, {} bytes",
        rays.len()
    );
    assert_eq!(
        tris.len() as u64,
        header["triangles"].as_u64().expect("count") * 9 * 4
    );
    let f: Vec<f32> = rays
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    for ray in f.chunks_exact(7) {
        let len = (ray[3] * ray[3] + ray[4] * ray[4] + ray[5] * ray[5]).sqrt();
        assert!((len - 1.0).abs() < 1e-4 && ray[6] > 0.0);
    }
    let mut two = args.to_vec();
    two.extend(["--scene", "room"]);
    let r = penumbra(&d, &two);
    assert_ne!(r.code, 0);
    assert!(
        r.stderr_lines
            .iter()
            .any(|l| l.contains("exactly one --scene"))
    );
    std::fs::remove_dir_all(&d).ok();
}

/// Each class of bad input the fuzzers found (crates/scene/tests/fuzz-regressions/) fails a
/// render with one error line and no output file: a TOML number past f32's range, a GLB
/// whose header length is below 12 bytes, a glTF that panicked gltf-json's validation, an OBJ
/// that overflowed tobj's index arithmetic (here through a scene that uses it), and a line
/// break in a mesh name or path (shown escaped).
#[test]
fn fuzz_findings_fail_with_one_line_and_no_output() {
    let d = tmpdir("fuzz-findings");
    let reg = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scene/tests/fuzz-regressions");
    let copy = |from: &str, to: &str| {
        std::fs::copy(reg.join(from), d.join(to)).expect("copy regression input");
    };
    copy("toml_scene/camera-past-f32-range.toml", "big.toml");
    std::fs::write(d.join("tiny.obj"), penumbra_scene::fuzzing::TINY_OBJ).expect("tiny.obj");
    copy("gltf/glb-length-below-header.glb", "short.glb");
    copy(
        "gltf/accessor-index-out-of-range-in-gltf-json.gltf",
        "accessor.gltf",
    );
    copy("obj/texcoord-index-overflow-in-tobj.obj", "bad.obj");
    std::fs::write(d.join("uses-bad.toml"), "[[object]]\nmesh = \"bad.obj\"\n").expect("toml");
    fails(
        &d,
        &["--scene", "big.toml"],
        &["camera.position[1]", "finite"],
    );
    fails(
        &d,
        &["--scene", "short.glb"],
        &["short.glb", "binary header says 0 bytes"],
    );
    fails(
        &d,
        &["--scene", "accessor.gltf"],
        &["accessor.gltf", "its parser failed"],
    );
    fails(
        &d,
        &["--scene", "uses-bad.toml"],
        &["bad.obj", "malformed OBJ"],
    );
    copy("toml_scene/newline-in-mesh-path.toml", "newline.toml");
    fails(
        &d,
        &["--scene", "newline.toml"],
        &["mesh \"\\n\"", "neither a built-in"],
    );
    std::fs::write(
        d.join("newline-path.toml"),
        "[[object]]\nmesh = \"a\\nb.obj\"\n",
    )
    .expect("toml");
    fails(
        &d,
        &["--scene", "newline-path.toml"],
        &["a\\nb.obj: mesh file not found"],
    );
    std::fs::remove_dir_all(&d).ok();
}
