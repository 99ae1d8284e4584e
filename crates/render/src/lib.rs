//! penumbra's headless wgpu renderer, layered one way, from the bottom:
//!
//! 1. [`error`], [`gpu`]: errors; the GPU context, resource creation (counted) and read-back;
//! 2. [`pass`], [`profiler`], [`shaders`], [`shared`]: pass and pipeline helpers, layout
//!    entries and the uniform ring, named GPU timing scopes, WGSL composition, structs
//!    shared with WGSL;
//! 3. [`frame`], [`uniforms`], [`scene_gpu`]: the frame contract (formats, layouts, the view,
//!    what a technique is handed), the scene on the GPU;
//! 4. [`technique`], [`params`]: the interface and declaration of a technique;
//! 5. [`renderer`] and [`techniques`] beside each other (with the CPU maths techniques share:
//!    [`light_space`], [`silhouette`], [`smoothies`], [`wedges`]); neither imports the other;
//! 6. [`registry`] on top: the list of techniques.

#![deny(missing_docs)]
pub mod error;
pub mod frame;
pub mod gpu;
pub mod light_space;
pub mod params;
pub mod pass;
pub mod profiler;
pub mod registry;
pub mod renderer;
pub mod scene_gpu;
pub mod shaders;
pub mod shared;
pub mod silhouette;
pub mod smoothies;
pub mod technique;
pub mod techniques;
pub mod uniforms;
pub mod wedges;

pub use error::RenderError;
pub use frame::{FrameContext, FrameLayouts, View, ViewInfo};
pub use gpu::{AdapterSummary, Created, Gpu};
pub use params::{ParamSpec, ParamValue, Params};
pub use profiler::StageTime;
pub use registry::{REGISTRY, all_techniques, find_technique, parse_techniques, register};
pub use renderer::{FrameOutput, FrameRequest, Read, Renderer};
pub use scene_gpu::SceneGpu;
pub use technique::{
    Change, Reference, Scored, TeachingView, Technique, TechniqueInfo, ViewSection, ViewSet,
};
