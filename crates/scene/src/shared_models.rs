//! The real test meshes in `../shared/models/`, beside the repository (never committed into
//! it). Tests and benchmarks that read them find them here.

use std::path::PathBuf;

/// `../shared/models/` beside the repository root.
pub fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/models")
}

/// The path of one shared model for a test: `None` (with a note on stderr saying the test is
/// skipped) when it is missing, but a failure when the `CI` environment variable is set: CI
/// has the folder, so a missing model there is a broken set-up, not a reason to pass.
pub fn for_test(name: &str) -> Option<PathBuf> {
    let p = dir().join(name);
    if p.exists() {
        return Some(p);
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "{}: not found, and CI is set: the tests that read ../shared/models must run",
        p.display()
    );
    eprintln!(
        "skipped: {} not found (tests read ../shared/models beside the repository)",
        p.display()
    );
    None
}
