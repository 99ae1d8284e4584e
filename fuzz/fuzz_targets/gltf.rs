//! The glTF loader on arbitrary bytes: a `.glb` when the input starts with the binary magic,
//! else a `.gltf` (JSON, buffers embedded as data URIs); both as a mesh file and as a scene.
#![no_main]

use std::path::PathBuf;
use std::sync::LazyLock;

use libfuzzer_sys::fuzz_target;
use penumbra_scene::fuzzing;

static DIR: LazyLock<PathBuf> = LazyLock::new(|| fuzzing::scratch_dir("gltf"));

fuzz_target!(|data: &[u8]| fuzzing::gltf(data, &DIR));
