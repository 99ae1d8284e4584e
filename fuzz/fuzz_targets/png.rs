//! `penumbra score`'s png reader on arbitrary bytes (penumbra_metrics::fuzzing::png).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| penumbra_metrics::fuzzing::png(data));
