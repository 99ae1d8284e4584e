//! `penumbra export` and `penumbra score` end to end: what only the binary shows. Each class of
//! bad input to `score` is one line, a non-zero exit and no output file; a good run writes
//! compare's JSON with technique = "outside:NAME", the alignment and the meta pairs; a
//! mistake in the outside renderer's output is named (flipped rows).

use std::path::{Path, PathBuf};
use std::process::Command;

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("penumbra-score-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("tmp dir");
    d
}

fn penumbra(dir: &Path, args: &[&str]) -> (i32, Vec<String>) {
    let out = Command::new(env!("CARGO_BIN_EXE_penumbra"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run penumbra");
    let stderr = String::from_utf8_lossy(&out.stderr);
    (
        out.status.code().unwrap_or(-1),
        stderr.lines().map(str::to_string).collect(),
    )
}

const SIZE: [&str; 4] = ["--width", "64", "--height", "36"];

/// `score` with `args` must fail with one line holding every needle, and write no JSON.
fn score_fails(dir: &Path, args: &[&str], needles: &[&str]) {
    let mut full = vec!["score", "--json", "out.json"];
    full.extend_from_slice(&SIZE);
    full.extend_from_slice(args);
    let (code, lines) = penumbra(dir, &full);
    assert_ne!(code, 0, "{args:?} must fail");
    assert_eq!(lines.len(), 1, "{args:?}: one line, got {lines:?}");
    let line = &lines[0];
    assert!(
        line.starts_with("error: ") && !line.contains("panicked"),
        "{line}"
    );
    for n in needles {
        assert!(line.contains(n), "{args:?}: {line:?} should mention {n:?}");
    }
    assert!(!dir.join("out.json").exists(), "{args:?}: no output file");
    let stray: Vec<_> = std::fs::read_dir(dir)
        .expect("dir")
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(stray.is_empty(), "{stray:?}");
}

fn npy(path: &Path, shape: &[u64], data: &[f32]) {
    penumbra_metrics::write_npy_f32(path, shape, data).expect("npy");
}

fn png(path: &Path, img: image::DynamicImage) {
    img.save(path).expect("png");
}

#[test]
fn score_refuses_each_bad_input_in_one_line() {
    let d = tmpdir("bad");
    // A good frame to start from: penumbra's own dump.
    let (code, lines) = penumbra(
        &d,
        &[
            "render",
            "--technique",
            "shadow-map",
            "--width",
            "64",
            "--height",
            "36",
            "--out",
            "a.png",
            "--dump",
            "dump",
        ],
    );
    assert_eq!(code, 0, "{lines:?}");
    let vis = "dump/visibility.npy";
    let pos = "dump/position.npy";
    let (_, positions) = penumbra_metrics::read_npy_f32(&d.join(pos)).expect("positions");

    // Missing file.
    score_fails(
        &d,
        &["--visibility", "nope.npy", "--positions", pos],
        &["nope.npy", "not found"],
    );
    // Wrong size.
    npy(&d.join("small.npy"), &[10, 10], &[1.0; 100]);
    score_fails(
        &d,
        &["--visibility", "small.npy", "--positions", pos],
        &["small.npy", "10×10", "64×36"],
    );
    // A PNG with the wrong channel count (RGB for a one-light scene).
    png(
        &d.join("rgb.png"),
        image::DynamicImage::ImageRgb8(image::RgbImage::new(64, 36)),
    );
    score_fails(
        &d,
        &["--visibility", "rgb.png", "--positions", pos],
        &["rgb.png", "3 channels", "needs 1"],
    );
    // Not an image at all.
    std::fs::write(d.join("junk.png"), b"not a png").expect("write");
    score_fails(
        &d,
        &["--visibility", "junk.png", "--positions", pos],
        &["junk.png", "not a PNG"],
    );
    // A depth PNG must be 16-bit grey or RGBA8 float bits.
    png(
        &d.join("d8.png"),
        image::DynamicImage::ImageLuma8(image::GrayImage::new(64, 36)),
    );
    score_fails(
        &d,
        &["--visibility", vis, "--depth", "d8.png"],
        &["d8.png", "8-bit"],
    );
    // NaN visibility on the surface.
    npy(&d.join("nan.npy"), &[36, 64], &[f32::NAN; 64 * 36]);
    score_fails(
        &d,
        &["--visibility", "nan.npy", "--positions", pos],
        &["NaN", "aligned pixels"],
    );
    // A value that is no visibility.
    npy(&d.join("big.npy"), &[36, 64], &[3.0; 64 * 36]);
    score_fails(
        &d,
        &["--visibility", "big.npy", "--positions", pos],
        &["value 3", "[0, 1]"],
    );
    // Infinite positions.
    let mut inf = positions.clone();
    inf[35 * 64 * 3] = f32::INFINITY;
    npy(&d.join("inf.npy"), &[36, 64, 3], &inf);
    score_fails(
        &d,
        &["--visibility", vis, "--positions", "inf.npy"],
        &["inf.npy", "infinite"],
    );
    // A depth that reconstructs off every surface: a flat 0.5 is a wall in front of the scene.
    npy(&d.join("wall.npy"), &[36, 64], &[0.5; 64 * 36]);
    score_fails(
        &d,
        &["--visibility", vis, "--depth", "wall.npy"],
        &["align", "camera likely differs"],
    );
    // A depth with nothing in it.
    npy(&d.join("clear.npy"), &[36, 64], &[1.0; 64 * 36]);
    score_fails(
        &d,
        &["--visibility", vis, "--depth", "clear.npy"],
        &["clear.npy", "no pixel has a surface"],
    );
    // Out of its convention's range.
    npy(&d.join("range.npy"), &[36, 64], &[7.0; 64 * 36]);
    score_fails(
        &d,
        &["--visibility", vis, "--depth", "range.npy"],
        &["range.npy", "outside the ndc01 range"],
    );
    // Rows flipped: named as such.
    let flipped: Vec<f32> = positions
        .chunks_exact(64 * 3)
        .rev()
        .flatten()
        .copied()
        .collect();
    npy(&d.join("flipped.npy"), &[36, 64, 3], &flipped);
    score_fails(
        &d,
        &["--visibility", vis, "--positions", "flipped.npy"],
        &["rows look flipped"],
    );
    // Parameters.
    score_fails(
        &d,
        &[
            "--visibility",
            vis,
            "--positions",
            pos,
            "--tolerance",
            "NaN",
        ],
        &["--tolerance"],
    );
    score_fails(
        &d,
        &["--visibility", vis, "--positions", pos, "--meta", "novalue"],
        &["--meta novalue"],
    );
    score_fails(&d, &["--visibility", vis], &["--positions", "--depth"]);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn export_then_score_writes_compares_json_for_an_outside_renderer() {
    let d = tmpdir("good");
    let (code, lines) = penumbra(
        &d,
        &[
            "export",
            "--scene",
            "default",
            "--out",
            "s.glb",
            "--camera-json",
            "cam.json",
            "--width",
            "64",
            "--height",
            "36",
        ],
    );
    assert_eq!(code, 0, "{lines:?}");
    let cam: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("cam.json")).expect("cam"))
            .expect("json");
    assert_eq!(cam["width"], 64);
    assert_eq!(cam["view"].as_array().map(|a| a.len()), Some(16));
    let (code, lines) = penumbra(
        &d,
        &[
            "render",
            "--scene",
            "s.glb",
            "--technique",
            "pcf",
            "--width",
            "64",
            "--height",
            "36",
            "--out",
            "a.png",
            "--dump",
            "dump",
        ],
    );
    assert_eq!(code, 0, "{lines:?}");
    let (code, lines) = penumbra(
        &d,
        &[
            "score",
            "--scene",
            "s.glb",
            "--width",
            "64",
            "--height",
            "36",
            "--visibility",
            "dump/visibility.npy",
            "--positions",
            "dump/position.npy",
            "--name",
            "mine",
            "--meta",
            "filter=pcf",
            "--json",
            "s.json",
            "--out-dir",
            "out",
        ],
    );
    assert_eq!(code, 0, "{lines:?}");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("s.json")).expect("json"))
            .expect("parse");
    let row = &j["results"][0];
    assert_eq!(row["technique"], "outside:mine");
    assert_eq!(row["meta"]["filter"], "pcf");
    assert_eq!(
        row["aligned_pct"], 100.0,
        "penumbra's own frame aligns everywhere"
    );
    // The default scene's light has a radius: the area truth by default.
    assert_eq!(row["reference"], "area");
    assert_eq!(j["origin"], "geometric");
    for f in ["heatmap.png", "image.png", "aligned.png"] {
        assert!(d.join("out").join(f).exists(), "{f}");
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn export_refuses_bad_input_in_one_line() {
    let d = tmpdir("export-bad");
    for (args, needle) in [
        (&["--out", "nodir/x.glb"][..], "does not exist"),
        (&["--out", "x.obj"][..], "must end in .glb or .gltf"),
        (
            &["--scene", "nosuch", "--out", "x.glb"][..],
            "valid built-in scenes",
        ),
        (&["--width", "0", "--out", "x.glb"][..], "--width 0"),
    ] {
        let mut full = vec!["export"];
        full.extend_from_slice(args);
        let (code, lines) = penumbra(&d, &full);
        assert_ne!(code, 0, "{args:?}");
        assert_eq!(lines.len(), 1, "{args:?}: {lines:?}");
        assert!(lines[0].contains(needle), "{args:?}: {:?}", lines[0]);
    }
    let left: Vec<_> = std::fs::read_dir(&d).expect("dir").collect();
    assert!(left.is_empty(), "nothing written: {left:?}");
    std::fs::remove_dir_all(&d).ok();
}
