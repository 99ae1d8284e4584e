//! A technique from outside the registry (`examples/own-technique/technique.rs`, included
//! here as it is) scores the same registered in-tree, in this process, as in the example's
//! own run: the evaluation has no private path for built-in techniques.

#[path = "../examples/own-technique/technique.rs"]
mod technique;

use std::path::PathBuf;
use std::process::Command;

use penumbra_eval::compare::run_all;
use penumbra_eval::{Session, SessionOptions};
use penumbra_render::{Gpu, all_techniques, find_technique, parse_techniques, register};

/// The example's executable, built by `cargo test` beside this crate's binary.
fn example() -> PathBuf {
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_penumbra"));
    let dir = bin.parent().expect("the binary's directory");
    dir.join("examples").join("own-technique")
}

#[test]
fn own_technique_scores_as_the_same_code_registered_in_tree() {
    register(&technique::CPU_RAYS).expect("a new name");
    assert!(
        register(&technique::CPU_RAYS).is_err(),
        "a name is taken once"
    );
    let names: Vec<&str> = all_techniques().iter().map(|t| t.name).collect();
    assert_eq!(
        names.last(),
        Some(&"cpu-rays"),
        "listed after the built-in ones"
    );
    assert!(find_technique("cpu-rays").is_ok());
    let gpu = Gpu::new().expect("a GPU adapter (lavapipe or llvmpipe)");
    let scene = penumbra_scene::load_scene("default").expect("built-in scene");
    let mut session =
        Session::new(&gpu, &scene, SessionOptions::new(640, 360, 64)).expect("session");
    let runs = run_all(
        &mut session,
        &parse_techniques("cpu-rays").expect("registered"),
        &[],
    )
    .expect("scored");
    let mine = &runs[0].scores[0];
    // One ray per pixel from the G-buffer's point: near the truth, not on it (the truth starts
    // on the facet, with its own offset): a few hundredths of a percent on default.
    assert!(mine.wrong_pct < 0.2, "cpu-rays: wrong {} %", mine.wrong_pct);

    let json = std::env::temp_dir().join(format!("own-technique-{}.json", std::process::id()));
    let out = Command::new(example())
        .args(["--scene", "default", "--json"])
        .arg(&json)
        .output()
        .expect("the example runs (cargo test builds it)");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("cpu-rays") && stdout.contains("shadow-map"),
        "{stdout}"
    );
    let text = std::fs::read_to_string(&json).expect("its JSON");
    let _ = std::fs::remove_file(&json);
    let v: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    let row = v["results"]
        .as_array()
        .expect("rows")
        .iter()
        .find(|r| r["technique"] == "cpu-rays")
        .expect("a cpu-rays row");
    for (key, ours) in [
        ("wrong_pct", mine.wrong_pct),
        ("false_shadow_pct", mine.false_shadow_pct),
        ("false_light_pct", mine.false_light_pct),
        ("mae", mine.mae),
    ] {
        assert_eq!(row[key].as_f64(), Some(ours), "{key}");
    }
    assert_eq!(row["pixels"].as_u64(), Some(mine.pixels as u64));
}
