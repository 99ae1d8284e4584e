//! penumbra's headless wgpu renderer: the GPU context, the frame's targets, the forward
//! renderer, and the shadow techniques behind one [`Technique`] interface.

pub mod gpu;
pub mod light_space;
pub mod params;
pub mod renderer;
pub mod scene_gpu;
pub mod shaders;
pub mod technique;
pub mod techniques;
pub mod uniforms;
pub mod volumes;

pub use gpu::{AdapterSummary, Gpu};
pub use params::{ParamSpec, ParamValue, Params};
pub use renderer::{FrameOutput, Renderer};
pub use scene_gpu::SceneGpu;
pub use technique::{
    FrameContext, Scored, ShadowKind, StageTime, Technique, TechniqueInfo, find_technique,
};
pub use techniques::REGISTRY;

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter, device lost, a GPU call failed.
    #[error("{0}")]
    Gpu(String),
    /// A user-supplied value the GPU cannot take (sizes, limits, parameters).
    #[error("{0}")]
    Input(String),
}
