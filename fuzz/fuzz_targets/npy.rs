//! `penumbra score`'s npy reader on arbitrary bytes (penumbra_metrics::fuzzing::npy).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| penumbra_metrics::fuzzing::npy(data));
