//! `--set KEY=VALUE` against every technique's declared parameters: each line of the input is
//! one `--set` (see `penumbra_render::registry::check_sets_against_every_technique`).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        penumbra_render::registry::check_sets_against_every_technique(text);
    }
});
