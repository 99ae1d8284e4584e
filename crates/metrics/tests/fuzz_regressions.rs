//! Every input the fuzzers found in `score`'s readers, under `tests/fuzz-regressions/<target>/`
//! (the same files seed the fuzz targets' corpora: `scripts/fuzz-corpus.py`), run through the
//! fuzz targets' own checks (`penumbra_metrics::fuzzing`), plus what each one must now give.

use std::path::{Path, PathBuf};

use penumbra_metrics::fuzzing;

fn inputs(target: &str) -> Vec<PathBuf> {
    penumbra_scene::fuzzing::regression_inputs(Path::new(env!("CARGO_MANIFEST_DIR")), target)
}

fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Each finding passes its target's checks (no panic; whole layers or a one-line error), and
/// the NPY ones pass the depth target's too (its NPY branch: mode byte 0).
#[test]
fn every_finding_passes_its_target() {
    let mut n = 0;
    for p in inputs("npy") {
        let b = bytes(&p);
        fuzzing::npy(&b);
        fuzzing::depth(&[[0u8].as_slice(), &b].concat());
        n += 1;
    }
    assert!(n >= 1, "the findings are checked in: {n}");
}

/// The `npy` target's find: a shape whose element count overflows 64 bits (npyz multiplied it
/// unchecked: a panic under overflow checks, which the release profile turns on for npyz, and
/// a wrapped count without). Refused on the overflow, in one line, before npyz parses it, by
/// the reader `score` uses and by the plain one alike.
#[test]
fn an_npy_shape_whose_count_overflows_is_refused_in_one_line() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fuzz-regressions/npy/npy-shape-overflow.npy");
    let e = penumbra_metrics::outside::npy_layers(&bytes(&p)).expect_err("refused");
    assert_eq!(
        format!("{e:#}"),
        "npy shape [2, 2, 444444444442, 444444444444444]: its element count overflows 64 bits"
    );
    let e = penumbra_metrics::read_npy_f32(&p).expect_err("refused");
    let s = format!("{e:#}");
    assert!(
        s.starts_with(&p.display().to_string())
            && s.contains("overflows 64 bits")
            && !s.contains('\n'),
        "{s}"
    );
}
