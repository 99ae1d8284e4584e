//! GPU tests of the render crate, on whichever backend WGPU_BACKEND selects (CI runs both):
//! shadows where closed forms put them, the frame contract (steady-state frames allocate
//! nothing, compute writes the layers and reads the scene, the ambient layer lights the
//! ambient term), silhouettes on the GPU as on the CPU.

mod emitter;
mod footprint;
mod frame;
mod from_depth;
mod silhouettes;
mod virtual_maps;

use std::path::Path;
use std::sync::OnceLock;

use penumbra_render::Gpu;
use penumbra_scene::Scene;
use penumbra_scene::load::{Source, parse_scene_toml};

/// The GPU every test of this binary shares.
pub fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Gpu> = OnceLock::new();
    GPU.get_or_init(|| Gpu::new().unwrap_or_else(|e| panic!("GPU tests need an adapter: {e}")))
}

pub fn toml_scene(src: &str) -> Scene {
    parse_scene_toml(
        src,
        &Source {
            label: "test",
            dir: Path::new("."),
        },
    )
    .expect("test scene")
}
