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
//!
//! The public surface a program starts from is re-exported here: a [`Gpu`] (opened by
//! penumbra, or [`Gpu::from_device`] around your own device), a scene on it ([`SceneGpu`]),
//! a [`Renderer`], a technique found by name ([`find_technique`]) or registered at run time
//! ([`register`]), and a frame ([`Renderer::render`]) whose [`FrameOutput`] holds the
//! visibility per pixel and light. In someone else's frame, [`Renderer::use_depth`] takes
//! their depth instead of penumbra's G-buffer (see the `own-renderer` example).
//!
//! ```no_run
//! use penumbra_render::{FrameRequest, Gpu, Read, Renderer, SceneGpu, View, find_technique};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let gpu = Gpu::new()?;
//! let scene = penumbra_scene::load_scene("default")?;
//! let scene_gpu = SceneGpu::new(&gpu, &scene);
//! let mut renderer = Renderer::new(&gpu);
//! let info = find_technique("pcss")?;
//! let mut pcss = info.build(&gpu, &renderer.layouts, &info.params_from(&[])?)?;
//! let view = View::of_scene(&scene, 640, 360);
//! let request = FrameRequest::reading(Read::Visibility);
//! let frame = renderer.render(&gpu, &scene_gpu, &view, pcss.as_mut(), &request)?;
//! // One value per pixel and light, row 0 at the top: 1 lit, 0 in shadow.
//! let lit = frame.visibility.iter().filter(|&&v| v > 0.5).count();
//! println!("{lit} of {} pixel-lights lit", frame.visibility.len());
//! # Ok(())
//! # }
//! ```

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
pub use frame::{FrameBindings, FrameContext, FrameLayouts, View, ViewInfo, VisibilityTargets};
pub use gpu::{AdapterSummary, Created, Gpu};
pub use params::{ParamSpec, ParamValue, Params};
pub use profiler::StageTime;
pub use registry::{REGISTRY, all_techniques, find_technique, parse_techniques, register};
pub use renderer::{FrameOutput, FrameRequest, Read, Renderer};
pub use scene_gpu::SceneGpu;
pub use technique::{
    Change, Reference, Scored, TeachingView, Technique, TechniqueInfo, ViewSection, ViewSet,
};
