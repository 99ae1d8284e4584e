//! The OBJ loader (tobj and penumbra's clean-up) on arbitrary bytes.
#![no_main]

use std::path::PathBuf;
use std::sync::LazyLock;

use libfuzzer_sys::fuzz_target;
use penumbra_scene::fuzzing;

static DIR: LazyLock<PathBuf> = LazyLock::new(|| fuzzing::scratch_dir("obj"));

fuzz_target!(|data: &[u8]| fuzzing::obj(data, &DIR));
