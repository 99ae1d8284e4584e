//! The glTF export's round trip: a TOML scene from arbitrary text (with `tiny.obj` beside
//! it), exported as .glb and loaded back, must be the same scene bit for bit.
#![no_main]

use std::path::PathBuf;
use std::sync::LazyLock;

use libfuzzer_sys::fuzz_target;
use penumbra_scene::fuzzing;

static DIR: LazyLock<PathBuf> = LazyLock::new(|| fuzzing::scratch_dir("export"));

fuzz_target!(|data: &[u8]| fuzzing::export_round_trip(data, &DIR));
