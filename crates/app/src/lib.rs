//! **penumbra**, the library: real-time shadow techniques on wgpu, measured against ray-traced
//! ground truth. This crate is the one front door to it; the `penumbra` command-line program is
//! built beside it from the same package. What a program needs is here:
//!
//! - the scene: [`Scene`], [`Object`], [`Light`], [`Camera`], [`Mesh`] built in code, or
//!   [`load_scene`] (a built-in name, TOML, glTF); the half-edge mesh in [`scene`];
//! - the GPU and a frame: [`Gpu`] (opened here, or [`Gpu::from_device`] around your own
//!   device), [`SceneGpu`], [`Renderer`], a technique found by name ([`find_technique`]) or
//!   your own registered at run time ([`register`]), [`Renderer::render`] giving a
//!   [`FrameOutput`]; inside your own frame, [`Renderer::use_depth`] takes your depth;
//! - the truth: [`Tracer`] (hard and area visibility, AO, from any points) and the frame
//!   tracer in [`reference`](mod@reference);
//! - the scores: [`score_zones`] on arrays, and [`metrics`] for FLIP and the heat map;
//! - whole evaluations: [`Session`] (one scene, its G-buffer and traced references, a
//!   technique's run scored) and the report, tuning and benchmarks in [`eval`].
//!
//! Each layer is also whole under its own module ([`scene`], [`render`], [`reference`](mod@reference),
//! [`metrics`], [`eval`], [`viewer`]): the items re-exported at the root are the ones the
//! examples (`cargo run --release --example score-arrays | own-technique | own-renderer`)
//! use.
//!
//! The truth on arrays, without a GPU (a square 1 m above a point on the ground, under a
//! point light straight above: the point is in its shadow, a point 3 m away is lit):
//!
//! ```
//! use penumbra::{Light, LightKind, Tracer, score_zones};
//! use glam::Vec3;
//!
//! let square = [
//!     [Vec3::new(-0.5, 1.0, -0.5), Vec3::new(0.5, 1.0, -0.5), Vec3::new(0.5, 1.0, 0.5)],
//!     [Vec3::new(-0.5, 1.0, -0.5), Vec3::new(0.5, 1.0, 0.5), Vec3::new(-0.5, 1.0, 0.5)],
//! ];
//! let tracer = Tracer::new(&square);
//! let light = Light {
//!     kind: LightKind::Point,
//!     position_ws: Vec3::new(0.0, 4.0, 0.0),
//!     direction_ws: Vec3::NEG_Y,
//!     radius: 0.0,
//!     angular_radius_deg: 0.0,
//!     cone_angle_deg: 0.0,
//!     intensity: 1.0,
//!     color: Vec3::ONE,
//! };
//! let points = [Vec3::ZERO, Vec3::new(3.0, 0.0, 0.0)];
//! let truth: Vec<f32> = points
//!     .iter()
//!     .map(|&p| tracer.hard_visibility(&light, p, Vec3::Y))
//!     .collect();
//! assert_eq!(truth, [0.0, 1.0]);
//! // A guess that calls both lit is wrong on one point of two.
//! let score = score_zones(&[1.0, 1.0], &truth, None, &[true, true], 1, 0);
//! assert_eq!(score.wrong_pct, 50.0);
//! ```
//!
//! A technique's frame (it needs an adapter: lavapipe or llvmpipe will do):
//!
//! ```no_run
//! use penumbra::{FrameRequest, Gpu, Read, Renderer, SceneGpu, View, find_technique, load_scene};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let gpu = Gpu::new()?;
//! let scene = load_scene("default")?;
//! let scene_gpu = SceneGpu::new(&gpu, &scene);
//! let mut renderer = Renderer::new(&gpu);
//! let info = find_technique("pcf")?;
//! let mut pcf = info.build(&gpu, &renderer.layouts, &info.params_from(&[])?)?;
//! let view = View::of_scene(&scene, 640, 360);
//! let frame = renderer.render(&gpu, &scene_gpu, &view, pcf.as_mut(), &FrameRequest::reading(Read::Visibility))?;
//! println!("{} pixel-lights", frame.visibility.len());
//! # Ok(())
//! # }
//! ```

#![deny(missing_docs)]

/// The maths types the scene and the tracer take (`Vec3`, `Mat4`), the version penumbra uses.
pub use glam;
pub use penumbra_eval as eval;
pub use penumbra_metrics as metrics;
pub use penumbra_reference as reference;
pub use penumbra_render as render;
pub use penumbra_scene as scene;
pub use penumbra_viewer as viewer;

pub use penumbra_eval::{Session, SessionOptions, TechniqueRun};
pub use penumbra_metrics::score::{VisibilityScore, score_zones};
pub use penumbra_reference::Tracer;
pub use penumbra_render::{
    FrameContext, FrameOutput, FrameRequest, Gpu, Params, Read, Reference, RenderError, Renderer,
    SceneGpu, Scored, Technique, TechniqueInfo, View, all_techniques, find_technique,
    parse_techniques, register,
};
pub use penumbra_scene::{Camera, Light, LightKind, Mesh, Object, Scene, load_scene};
