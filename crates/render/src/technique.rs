//! The interface every shadow technique implements, and what the renderer hands it.
//!
//! A technique fills one visibility layer per light (cleared to 1 = lit) for the current
//! camera view. It may read the G-buffer (exact world positions and normals), the camera's
//! depth-stencil buffer (already holding the scene's depth), and the scene's geometry.

use glam::Mat4;

use crate::RenderError;
use crate::gpu::Gpu;
use crate::params::{ParamSpec, Params};
use crate::scene_gpu::SceneGpu;

/// Whether a technique models the emitter's extent (scored against the area-light reference)
/// or gives point-light shadows (scored against the hard reference).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShadowKind {
    Hard,
    Soft,
}

impl ShadowKind {
    pub fn name(self) -> &'static str {
        match self {
            ShadowKind::Hard => "hard",
            ShadowKind::Soft => "soft",
        }
    }
}

/// Which pixels a technique's visibility is defined on, and so scored on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scored {
    /// Every surface pixel facing the light.
    Surfaces,
    /// Only pixels of the scene's flat receivers (`planar`: 1 elsewhere by definition).
    PlaneReceivers,
}

impl Scored {
    pub fn describe(self) -> &'static str {
        match self {
            Scored::Surfaces => "surface pixels facing the light",
            Scored::PlaneReceivers => "plane-receiver pixels facing the light",
        }
    }
}

/// Builds a technique from its parameters, against the renderer's frame layouts.
pub type CreateFn = fn(&Gpu, &FrameLayouts, &Params) -> Result<Box<dyn Technique>, RenderError>;

/// One entry of the registry.
pub struct TechniqueInfo {
    pub name: &'static str,
    pub description: &'static str,
    pub kind: ShadowKind,
    pub scored: Scored,
    pub params: &'static [ParamSpec],
    pub create: CreateFn,
    /// Every WGSL module the technique compiles (validated by a unit test).
    pub shaders: fn() -> Vec<(&'static str, String)>,
}

impl TechniqueInfo {
    /// Creates the technique; GPU errors (a shader the driver refused) become an error that
    /// names the technique.
    pub fn build(
        &self,
        gpu: &Gpu,
        layouts: &FrameLayouts,
        params: &Params,
    ) -> Result<Box<dyn Technique>, RenderError> {
        let t = (self.create)(gpu, layouts, params)?;
        gpu.check(&format!("creating technique {}", self.name))?;
        Ok(t)
    }
}

pub fn find_technique(name: &str) -> Result<&'static TechniqueInfo, RenderError> {
    crate::REGISTRY
        .iter()
        .find(|t| t.name == name)
        .ok_or_else(|| {
            let names: Vec<&str> = crate::REGISTRY.iter().map(|t| t.name).collect();
            RenderError::Input(format!(
                "unknown technique \"{name}\": valid techniques are {}",
                names.join(", ")
            ))
        })
}

/// The camera view of the frame.
#[derive(Clone, Copy, Debug)]
pub struct ViewInfo {
    pub width: u32,
    pub height: u32,
    pub view: Mat4,
    pub proj: Mat4,
}

/// Bind group layouts every technique can build its pipelines against.
pub struct FrameLayouts {
    /// Group 0: `View` uniform and the `Light` storage array.
    pub frame: wgpu::BindGroupLayout,
    /// Group 1 of full-screen passes: the G-buffer (position and normal, Rgba32Uint).
    pub gbuffer: wgpu::BindGroupLayout,
}

/// What a technique gets while it records its visibility.
pub struct FrameContext<'a> {
    pub gpu: &'a Gpu,
    pub scene: &'a SceneGpu,
    pub view: ViewInfo,
    pub layouts: &'a FrameLayouts,
    pub frame_bind_group: &'a wgpu::BindGroup,
    pub gbuffer_bind_group: &'a wgpu::BindGroup,
    /// The camera's depth-stencil buffer, holding the scene's depth (stencil cleared to 0).
    pub depth_stencil: &'a wgpu::TextureView,
    /// One render-target view per light: Rgba16Float, visibility in red, cleared to 1.
    pub visibility_layers: &'a [wgpu::TextureView],
    /// The texture behind `visibility_layers` (layer i = light i), for copies.
    pub visibility_texture: &'a wgpu::Texture,
    /// The camera camera-dependent maps (cascades) are fitted to: normally the view's own.
    pub shadow_camera: &'a penumbra_scene::Camera,
    /// The world positions of every pixel's surface, when the technique asked for them
    /// ([`Technique::wants_surface_points`]); None otherwise.
    pub surface_points: Option<&'a [glam::Vec3]>,
}

pub const VISIBILITY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// The time one stage of a technique took (one light's extrusion, its stencil pass...).
#[derive(Clone, Debug, PartialEq)]
pub struct StageTime {
    pub name: String,
    /// GPU time from timestamps around the stage.
    pub gpu_ms: Option<f64>,
    /// CPU wall time, for stages that run on the CPU.
    pub cpu_ms: Option<f64>,
}

pub trait Technique {
    /// Whether `prepare` needs the G-buffer's surface points (costs a read-back before the
    /// technique's passes). False by default.
    fn wants_surface_points(&self) -> bool {
        false
    }
    /// CPU work for this frame (light frusta, uploads); valid until the next call.
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError>;
    /// Records the GPU passes that write the visibility layers.
    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder);
    /// Debug views drawn over the lit image (`color`, after lighting). None by default.
    fn overlay(
        &self,
        _ctx: &FrameContext,
        _enc: &mut wgpu::CommandEncoder,
        _color: &wgpu::TextureView,
    ) {
    }
    /// The stages of the last frame and their times, read once the frame has finished.
    fn stages(&self, _gpu: &Gpu) -> Result<Vec<StageTime>, RenderError> {
        Ok(Vec::new())
    }
}
