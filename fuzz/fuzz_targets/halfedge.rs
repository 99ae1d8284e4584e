//! The half-edge build (welding, twins, boundary loops, non-manifold edges) from arbitrary
//! triangle soups, asserting `HalfEdgeMesh::check` (see `penumbra_scene::fuzzing::halfedge`
//! for the input's layout). `PENUMBRA_FUZZ_BREAK_TWIN=1` breaks one twin before the check, to
//! show that the target fails when an invariant does.
#![no_main]

use std::sync::LazyLock;

use libfuzzer_sys::fuzz_target;
use penumbra_scene::fuzzing;

static BREAK: LazyLock<bool> =
    LazyLock::new(|| std::env::var_os("PENUMBRA_FUZZ_BREAK_TWIN").is_some());

fuzz_target!(|data: &[u8]| fuzzing::halfedge(data, *BREAK));
