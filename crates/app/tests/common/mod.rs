//! Helpers shared by the end-to-end tests: a scratch folder, running the binary, reading JSON.
#![allow(dead_code)] // each test file uses its own subset

use std::path::{Path, PathBuf};
use std::process::Command;

/// A fresh, empty scratch folder for one test (named by the process and the test).
pub fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("penumbra-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("tmp dir");
    d
}

/// Runs `penumbra args...` in `dir` and asserts it succeeded (its stderr in the message).
pub fn run(dir: &Path, args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_penumbra"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

pub fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("json file")).expect("valid json")
}

/// The RGB pixels of a PNG.
pub fn image_rgb(path: &Path) -> Vec<[u8; 3]> {
    let img = image::open(path).expect("png").to_rgb8();
    img.pixels().map(|p| p.0).collect()
}
