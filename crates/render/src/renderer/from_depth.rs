//! Another renderer's frame as penumbra's G-buffer ([`Renderer::use_depth`]): a full-screen
//! pass reconstructs each pixel's world point from that renderer's depth buffer and its
//! inverse view-projection, the normal from the neighbouring points, and writes penumbra's
//! G-buffer and depth; the technique then runs as in penumbra's own frames and leaves its
//! visibility in [`Renderer::frame_textures`]'s layers (layer `l` for light `l`).

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec4};

use super::{GBUFFER_FORMAT, Renderer};
use crate::gpu::Gpu;
use crate::pass::{
    PipelineDesc, bind_group_layout, pipeline_layout, target, texture_entry, uniform_entry,
};
use crate::shared::SharedStruct;

/// Another renderer's depth buffer, the frame's surfaces.
pub struct DepthSource<'a> {
    /// Its depth (`Depth32Float` or `Depth24Plus`, made with `TEXTURE_BINDING`), the same size
    /// as the frames; read as an unfilterable float texture.
    pub depth: &'a wgpu::TextureView,
    /// That renderer's inverse view-projection: from its normalised device coordinates
    /// (x, y in [-1, 1], y up, depth in [0, 1]) to world space.
    pub inv_view_proj: Mat4,
    /// Reversed z: the far plane at depth 0 (else at 1).
    pub reversed_z: bool,
}

/// Matches `FromDepth` in `shaders/gbuffer_from_depth.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct FromDepthGpu {
    /// Their inverse view-projection.
    pub inv_view_proj: Mat4,
    /// penumbra's view-projection (the depth it writes).
    pub view_proj: Mat4,
    /// The eye, world space.
    pub eye: Vec4,
    /// Width, height, reversed, unused.
    pub shape: [u32; 4],
}

/// The struct shared with the pass's WGSL.
pub const FROM_DEPTH_STRUCT: SharedStruct = crate::shared::shared_struct!(FromDepthGpu as "FromDepth" {
    inv_view_proj, view_proj, eye, shape
});

/// The pass's module.
pub fn from_depth_source() -> String {
    include_str!("../shaders/gbuffer_from_depth.wgsl").to_string()
}

/// The reconstruction pass, bound to one depth buffer.
pub(super) struct FromDepth {
    pub pipeline: wgpu::RenderPipeline,
    pub bind_group: wgpu::BindGroup,
    pub uniform: wgpu::Buffer,
    pub inv_view_proj: Mat4,
    pub reversed_z: bool,
}

impl FromDepth {
    pub fn new(gpu: &Gpu, source: &DepthSource) -> FromDepth {
        let f = wgpu::ShaderStages::FRAGMENT;
        let layout = bind_group_layout(
            gpu,
            "gbuffer from depth",
            &[
                uniform_entry::<FromDepthGpu>(0, f),
                texture_entry(
                    1,
                    wgpu::TextureSampleType::Float { filterable: false },
                    wgpu::TextureViewDimension::D2,
                ),
            ],
        );
        let module = gpu.shader("gbuffer from depth", &from_depth_source());
        let pl = pipeline_layout(gpu, "gbuffer from depth", &[Some(&layout)]);
        let pipeline = PipelineDesc {
            label: "gbuffer from depth",
            layout: &pl,
            module: &module,
            vertex: "vs_from_depth",
            buffers: &[],
            primitive: Default::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: gpu.depth_stencil_format,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Always),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            fragment: Some("fs_from_depth"),
            targets: &[target(GBUFFER_FORMAT), target(GBUFFER_FORMAT)],
        }
        .build(gpu);
        let uniform = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gbuffer from depth"),
            size: size_of::<FromDepthGpu>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = gpu.bind_group(
            "gbuffer from depth",
            &layout,
            &[
                uniform.as_entire_binding(),
                wgpu::BindingResource::TextureView(source.depth),
            ],
        );
        FromDepth {
            pipeline,
            bind_group,
            uniform,
            inv_view_proj: source.inv_view_proj,
            reversed_z: source.reversed_z,
        }
    }
}

impl Renderer {
    /// Frames from now on take their surfaces from `source` (another renderer's depth buffer
    /// of the same view) instead of drawing penumbra's G-buffer: a technique runs inside that
    /// renderer's frame. Render with [`FrameRequest::REALTIME`](super::FrameRequest::REALTIME)
    /// (or any request) and sample the visibility layers of [`Renderer::frame_textures`].
    /// Techniques that read only the G-buffer and the scene (the shadow-map family,
    /// `ray-traced`) work so; the facet's own shadow is skipped (no triangle ids).
    pub fn use_depth(&mut self, gpu: &Gpu, source: &DepthSource) {
        self.from_depth = Some(FromDepth::new(gpu, source));
        self.gbuffer_of = None;
        self.points = None;
    }

    /// The other renderer's camera moved: its new inverse view-projection (the depth buffer
    /// given to [`Renderer::use_depth`] stays). Nothing is created.
    pub fn set_depth_transform(&mut self, inv_view_proj: Mat4) {
        if let Some(fd) = &mut self.from_depth {
            fd.inv_view_proj = inv_view_proj;
        }
    }

    /// Back to penumbra's own G-buffer.
    pub fn use_own_gbuffer(&mut self) {
        self.from_depth = None;
        self.gbuffer_of = None;
        self.points = None;
    }
}
