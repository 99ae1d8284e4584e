//! pcss's `denoise` (`shaders/shadow_map/denoise.wgsl`): the visibility pass of each light
//! renders into a spare target the size of the image, and a full-screen pass blurs it,
//! edge-aware over the G-buffer, into the light's layer. The spare is kept while the image
//! size stays.

use bytemuck::{Pod, Zeroable};

use crate::frame::{FrameContext, FrameLayouts, VISIBILITY_FORMAT, group};
use crate::gpu::Gpu;
use crate::pass::{
    PipelineDesc, bind_group_layout, colour_pass, pipeline_layout, read_back_target, target,
    texture_entry, uniform_entry,
};
use crate::shared::SharedStruct;

pub const DENOISE_WGSL: &str = include_str!("../../shaders/shadow_map/denoise.wgsl");

/// The module: the G-buffer reader and the blur.
pub fn denoise_source() -> String {
    crate::shaders::fullscreen(DENOISE_WGSL)
}

/// Matches `Denoise` in `denoise.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct DenoiseGpu {
    pub radius: i32,
    pub sigma: f32,
    pub _pad1: u32,
    pub _pad2: u32,
}

pub const DENOISE_STRUCT: SharedStruct =
    crate::shared::shared_struct!(DenoiseGpu as "Denoise" { radius, sigma, _pad1, _pad2 });

/// The blur's world-distance deviation, as a fraction of the scene's bounding-box diagonal
/// (2 cm on `default`, 1.7 cm on `soft-cow`). Measured there at radius 1: 1, 2 and 3 cm give
/// penumbra MAE within 0.004 of one another, 2 cm the lowest.
pub const SIGMA_OF_DIAGONAL: f32 = 0.0015;

pub struct Denoise {
    radius: u32,
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
    /// The deviation the uniform holds (None before the first frame).
    sigma: Option<f32>,
    /// The spare target: its size, view and the blur's bind group over it.
    spare: Option<((u32, u32), wgpu::TextureView, wgpu::BindGroup)>,
}

impl Denoise {
    pub fn new(gpu: &Gpu, layouts: &FrameLayouts, radius: u32) -> Denoise {
        let layout = bind_group_layout(
            gpu,
            "denoise",
            &[
                uniform_entry::<DenoiseGpu>(0, wgpu::ShaderStages::FRAGMENT),
                texture_entry(
                    1,
                    wgpu::TextureSampleType::Float { filterable: false },
                    wgpu::TextureViewDimension::D2,
                ),
            ],
        );
        let module = gpu.shader("denoise", &denoise_source());
        let pl = pipeline_layout(
            gpu,
            "denoise",
            &[None, Some(&layouts.gbuffer), Some(&layout)],
        );
        let pipeline = PipelineDesc {
            label: "denoise",
            layout: &pl,
            module: &module,
            vertex: "vs_fullscreen",
            buffers: &[],
            primitive: Default::default(),
            depth_stencil: None,
            fragment: Some("fs_denoise"),
            targets: &[target(VISIBILITY_FORMAT)],
        }
        .build(gpu);
        let uniform = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("denoise"),
            size: size_of::<DenoiseGpu>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Denoise {
            radius,
            pipeline,
            layout,
            uniform,
            sigma: None,
            spare: None,
        }
    }

    /// Makes the spare target for an image of `size` (again only when the size changes) and
    /// sets the blur's deviation for a scene of bounding-box diagonal `diagonal`.
    pub fn ensure(&mut self, gpu: &Gpu, size: (u32, u32), diagonal: f32) {
        let sigma = (diagonal * SIGMA_OF_DIAGONAL).max(1e-6);
        if self.sigma != Some(sigma) {
            let u = DenoiseGpu {
                radius: self.radius as i32,
                sigma,
                _pad1: 0,
                _pad2: 0,
            };
            gpu.queue
                .write_buffer(&self.uniform, 0, bytemuck::bytes_of(&u));
            self.sigma = Some(sigma);
        }
        if self.spare.as_ref().is_some_and(|(s, _, _)| *s == size) {
            return;
        }
        let texture =
            read_back_target(gpu, "visibility before denoise", size, 1, VISIBILITY_FORMAT);
        let view = texture.create_view(&Default::default());
        let bg = gpu.bind_group(
            "denoise",
            &self.layout,
            &[
                self.uniform.as_entire_binding(),
                wgpu::BindingResource::TextureView(&view),
            ],
        );
        self.spare = Some((size, view, bg));
    }

    /// Where the visibility pass renders while denoising.
    pub fn spare(&self) -> Option<&wgpu::TextureView> {
        self.spare.as_ref().map(|(_, v, _)| v)
    }

    /// The blur of the spare into light `l`'s layer.
    pub fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder, l: usize) {
        let Some((_, _, bg)) = &self.spare else {
            return;
        };
        let mut pass = colour_pass(enc, "denoise", ctx.layer(l), None);
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(group::GBUFFER, ctx.bindings.gbuffer, &[]);
        pass.set_bind_group(2, bg, &[]);
        pass.draw(0..3, 0..1);
    }
}
