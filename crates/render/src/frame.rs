//! The frame contract between the renderer and the techniques: the targets' formats, the
//! view, the bind-group layouts every technique can build against, and what a technique is
//! handed while it prepares and records ([`FrameContext`]).
//!
//! A frame's **visibility layers** are one `Rgba16Float` array: layer `i < lights` is light
//! `i`'s visibility (red; green, blue and alpha tint the image for debug views), cleared to 1
//! (lit); layer `lights` is the **ambient layer**, cleared to 1, which the lighting pass
//! multiplies into the ambient term (ambient-occlusion techniques write it). Fragment passes
//! render into single layers; where the adapter allows it (`Gpu::storage_visibility`; Vulkan
//! and GL both do here) compute shaders write them through
//! [`VisibilityTargets::storage`] as a write-only `texture_storage_2d_array`.

use glam::{Mat4, Vec3};
use penumbra_scene::{Aabb, Camera, Light, Scene};

use crate::gpu::Gpu;
use crate::profiler::Profiler;
use crate::scene_gpu::SceneGpu;

/// The lit image.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// World positions and normals as f32 bits (GL cannot render to `R32Float`/`Rgba32Float`).
pub const GBUFFER_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Uint;
/// The visibility layers (and the ambient layer after them).
pub const VISIBILITY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// Linear RGB of pixels no surface covers.
pub const BACKGROUND: wgpu::Color = wgpu::Color {
    r: 0.32,
    g: 0.40,
    b: 0.52,
    a: 1.0,
};

/// What a frame is seen from: the camera and the image size. The camera moves by changing
/// the view, never the scene.
#[derive(Clone, Debug)]
pub struct View {
    /// The camera the image is seen from.
    pub camera: Camera,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// The camera camera-dependent maps (cascades) are fitted to, when it is not `camera`
    /// (`shimmer` holds the surface points still while the maps follow a moving camera).
    pub fit_camera: Option<Camera>,
}

impl View {
    /// `camera` at `width` × `height` pixels, its maps fitted to the same camera.
    pub fn new(camera: Camera, width: u32, height: u32) -> View {
        View {
            camera,
            width,
            height,
            fit_camera: None,
        }
    }

    /// The scene's own camera.
    pub fn of_scene(scene: &Scene, width: u32, height: u32) -> View {
        View::new(scene.camera.clone(), width, height)
    }

    /// The same view, with maps fitted to `camera` instead.
    pub fn fitting(mut self, camera: Camera) -> View {
        self.fit_camera = Some(camera);
        self
    }

    /// Width over height, for the projection.
    pub fn aspect(&self) -> f32 {
        self.width as f32 / self.height as f32
    }

    /// The camera's matrices for a scene with these bounds (its clip planes are fitted to them).
    pub fn info(&self, bounds: &Aabb) -> ViewInfo {
        ViewInfo {
            width: self.width,
            height: self.height,
            view: self.camera.view(),
            proj: self.camera.projection(self.aspect(), bounds),
        }
    }
}

/// The camera view of the frame, as matrices.
#[derive(Clone, Copy, Debug)]
pub struct ViewInfo {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// World to camera space (right-handed, looking down −z).
    pub view: Mat4,
    /// Camera to clip space: right-handed perspective, WebGPU's [0, 1] depth, its near and far
    /// planes fitted to the scene's bounds.
    pub proj: Mat4,
}

/// Bind group layouts every technique can build its pipelines against.
pub struct FrameLayouts {
    /// Group 0: `View` uniform and the `Light` storage array.
    pub frame: wgpu::BindGroupLayout,
    /// Group 1 of full-screen passes: the G-buffer (position and normal, Rgba32Uint).
    pub gbuffer: wgpu::BindGroupLayout,
    /// The camera's depth alone (an unfilterable `texture_2d<f32>`), for passes that read the
    /// depth buffer.
    pub depth: wgpu::BindGroupLayout,
    /// The visibility layers and the ambient layer sampled (`texture_2d_array<f32>`), for the
    /// debug views drawn after the frame (`Technique::overlay`).
    pub visibility: wgpu::BindGroupLayout,
    /// The visibility layers as a write-only storage texture array, for compute passes
    /// (None where the adapter cannot store to `Rgba16Float`).
    pub visibility_storage: Option<wgpu::BindGroupLayout>,
    /// The scene's vertices (`SceneVertexData`, 40 bytes each) and indices as read-only
    /// storage buffers, for compute passes (`shaders/common/scene_storage.wgsl`).
    pub scene_geometry: wgpu::BindGroupLayout,
}

/// The fixed places of the bind groups every technique shares: its WGSL declares them there
/// (`shaders/common/frame_group.wgsl`, `shaders/common/gbuffer_read.wgsl`) and its passes bind
/// [`FrameBindings`] there; a technique's own groups come after.
pub mod group {
    /// The frame: the `View` uniform, the lights, the facet planes ([`super::FrameBindings::frame`]).
    pub const FRAME: u32 = 0;
    /// The G-buffer of full-screen passes ([`super::FrameBindings::gbuffer`]).
    pub const GBUFFER: u32 = 1;
}

/// The frame's inputs a technique's passes bind, by role: each made with the layout of the
/// same name in [`FrameLayouts`] (the technique's pipelines are built against those).
#[derive(Clone, Copy)]
pub struct FrameBindings<'a> {
    /// Group 0 (layout `frame`): the `View` uniform, the lights and the facet planes.
    pub frame: &'a wgpu::BindGroup,
    /// The G-buffer (layout `gbuffer`, group 1 of full-screen passes; `load_surface` in
    /// `shaders/common/gbuffer_read.wgsl`): per pixel the world position and normal as f32
    /// bits, the object and the triangle seen.
    pub gbuffer: &'a wgpu::BindGroup,
    /// The camera's depth alone as an unfilterable `texture_2d<f32>` (layout `depth`; naga's
    /// GLSL has no plain read of a `texture_depth_2d`), to read with `textureLoad(...).x` in a
    /// pass that does not attach it: the depth exactly as the camera's projection made it.
    pub depth: &'a wgpu::BindGroup,
    /// The scene's vertices and indices for compute passes (layout `scene_geometry`).
    pub scene_geometry: &'a wgpu::BindGroup,
}

/// Where a technique writes its result: one Rgba16Float layer per light (visibility in red,
/// cleared to 1) and the ambient layer after them; and the same layers bound for sampling,
/// for the overlays drawn once they are written.
#[derive(Clone, Copy)]
pub struct VisibilityTargets<'a> {
    /// One render-target view per light.
    pub layers: &'a [wgpu::TextureView],
    /// The ambient layer (after the lights' layers), cleared to 1.
    pub ambient: &'a wgpu::TextureView,
    /// The texture behind the layers (layer i = light i, layer `lights` = ambient), for copies.
    pub texture: &'a wgpu::Texture,
    /// The layers as a storage texture array for compute passes (layout `visibility_storage`),
    /// where the adapter allows.
    pub storage: Option<&'a wgpu::BindGroup>,
    /// The layers sampled (layout `visibility`): only while no pass writes them, in `overlay`.
    pub sampled: &'a wgpu::BindGroup,
}

/// What a technique gets while it prepares and records its visibility.
pub struct FrameContext<'a> {
    /// The device to create resources on (through its counting `create_*` methods).
    pub gpu: &'a Gpu,
    /// The scene's buffers and CPU copy; its `generation` says when scene-derived data is stale.
    pub scene: &'a SceneGpu,
    /// The lights to shadow: normally the scene's; a technique built on another (`multipass`)
    /// hands its base technique lights of its own (points sampled on the emitters).
    pub lights: &'a [Light],
    /// The layer each light's result goes to (None: light i to layer i).
    pub light_layers: Option<&'a [u32]>,
    /// Add each light's visibility into its layer (additive blending; the layer starts at 0)
    /// instead of writing it: several lights then count into one layer. Only techniques whose
    /// `TechniqueInfo` says so (`accumulates`) honour it.
    pub accumulate: bool,
    /// The frame's image size and camera matrices.
    pub view: ViewInfo,
    /// The camera the image is seen from.
    pub camera: &'a Camera,
    /// The camera camera-dependent maps (cascades) are fitted to: normally `camera`.
    pub shadow_camera: &'a Camera,
    /// The layouts the bind groups below were made with (the technique's pipelines were built
    /// against the same).
    pub layouts: &'a FrameLayouts,
    /// What the technique's passes read, as bind groups by role.
    pub bindings: FrameBindings<'a>,
    /// The camera's depth-stencil buffer, holding the scene's depth (stencil cleared to 0).
    pub depth_stencil: &'a wgpu::TextureView,
    /// Where the technique writes: the visibility layers and the ambient layer.
    pub targets: VisibilityTargets<'a>,
    /// The world positions of every pixel's surface, when the technique asked for them
    /// (`Technique::wants_surface_points`); None otherwise.
    pub surface_points: Option<&'a [Vec3]>,
    /// The same points per pixel (row-major from the top, `view.width` × `view.height`),
    /// NaN where no surface; None where `surface_points` is.
    pub surface_pixels: Option<&'a [Vec3]>,
    /// Named scopes for the technique's passes.
    pub profiler: &'a Profiler,
}

impl FrameLayouts {
    /// The layers' storage layout for a technique that writes them from compute, or an error
    /// naming `technique` where the adapter has no `Rgba16Float` storage textures.
    pub fn layer_storage(
        &self,
        gpu: &Gpu,
        technique: &str,
    ) -> Result<&wgpu::BindGroupLayout, crate::RenderError> {
        self.visibility_storage.as_ref().ok_or_else(|| {
            crate::RenderError::Input(format!(
                "{technique}: writes the layers from compute, which needs Rgba16Float storage textures; adapter \"{}\" has none",
                gpu.summary.name
            ))
        })
    }
}

impl FrameContext<'_> {
    /// The angle one pixel of the image spans at its centre: 2 tan(fov / 2) / height.
    pub fn pixel_angle(&self) -> f32 {
        2.0 * (0.5 * self.camera.fov_y_deg.to_radians()).tan() / self.view.height.max(1) as f32
    }

    /// The layer light `l`'s result goes to.
    pub fn layer(&self, l: usize) -> &wgpu::TextureView {
        let k = self.light_layers.map_or(l, |m| m[l] as usize);
        &self.targets.layers[k]
    }
}

/// Matches `Probe` in `shaders/frame_probe.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ProbeGpu {
    /// The visibility layer the probe writes.
    pub layer: u32,
    /// The triangle (its number in the scene's index buffer) whose first corner's height (y,
    /// clamped to [0, 1]) every pixel gets.
    pub triangle: u32,
    /// Pixels written across.
    pub width: u32,
    /// Pixels written down.
    pub height: u32,
}

pub(crate) const PROBE_STRUCT: crate::shared::SharedStruct =
    crate::shared::shared_struct!(ProbeGpu as "Probe" { layer, triangle, width, height });

/// The frame probe's module: a compute pass that reads the scene's triangles and writes a
/// visibility layer through the storage binding (the tests run it to show both work).
pub fn probe_source() -> String {
    crate::shaders::compose(&[
        &crate::shaders::scene_storage(1),
        include_str!("shaders/frame_probe.wgsl"),
    ])
}
