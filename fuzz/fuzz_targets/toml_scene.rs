//! The TOML scene parser and scene builder on arbitrary text, with `tiny.obj` beside it.
#![no_main]

use std::path::PathBuf;
use std::sync::LazyLock;

use libfuzzer_sys::fuzz_target;
use penumbra_scene::fuzzing;

static DIR: LazyLock<PathBuf> = LazyLock::new(|| fuzzing::scratch_dir("toml"));

fuzz_target!(|data: &[u8]| fuzzing::toml_scene(data, &DIR));
