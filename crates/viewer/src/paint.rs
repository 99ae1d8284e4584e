//! The viewer's GPU pieces besides the renderer: the textures the panel draws the view from
//! (a copy of each side's lit image, or a layer drawn grey), the canvas everything is painted
//! into (read back for screenshots), and the copy of the canvas onto a window's surface.

use penumbra_render::frame::COLOR_FORMAT;
use penumbra_render::pass::{
    PipelineDesc, bind_group_layout, colour_pass, pipeline_layout, target, texture_entry,
    uniform_entry,
};
use penumbra_render::shaders::compose;
use penumbra_render::{Gpu, RenderError};

const COMMON_WGSL: &str = include_str!("common.wgsl");
const LAYER_WGSL: &str = include_str!("layer.wgsl");
const BLIT_WGSL: &str = include_str!("blit.wgsl");

/// The canvas and the views' format (sRGB-encoded, as the renderer's lit image).
pub const CANVAS_FORMAT: wgpu::TextureFormat = COLOR_FORMAT;

/// The pictures' format: [`CANVAS_FORMAT`]'s bytes without the sRGB decoding (a copy
/// between the two keeps the bytes).
pub const PICTURE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// A texture of the viewer's own, `TEXTURE_BINDING | RENDER_ATTACHMENT | COPY_DST | COPY_SRC`.
pub struct Target {
    /// The 2D texture, one mip level, one sample.
    pub(crate) texture: wgpu::Texture,
    /// Its default view (the texture's own format).
    pub(crate) view: wgpu::TextureView,
    /// Width and height in pixels, as asked (the texture itself is at least 1 × 1).
    pub size: (u32, u32),
}

impl Target {
    /// The canvas: sRGB, so egui's linear output is encoded as it is written.
    pub fn canvas(gpu: &Gpu, size: (u32, u32)) -> Target {
        Target::new(gpu, "canvas", size, CANVAS_FORMAT)
    }

    /// A picture egui draws: the encoded bytes in plain `Rgba8Unorm`, because egui's shader
    /// treats texture values as gamma-encoded (an sRGB view would hand it decoded linear
    /// values; a second view format is not available on GL).
    pub fn picture(gpu: &Gpu, label: &str, size: (u32, u32)) -> Target {
        Target::new(gpu, label, size, PICTURE_FORMAT)
    }

    fn new(gpu: &Gpu, label: &str, size: (u32, u32), format: wgpu::TextureFormat) -> Target {
        let texture = gpu.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width: size.0.max(1),
                height: size.1.max(1),
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_DST
                | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        Target {
            texture,
            view,
            size,
        }
    }

    /// Copies a renderer's lit image (same size) into this texture, byte for byte.
    pub fn copy_from(&self, enc: &mut wgpu::CommandEncoder, color: &wgpu::Texture) {
        let extent = wgpu::Extent3d {
            width: self.size.0,
            height: self.size.1,
            depth_or_array_layers: 1,
        };
        enc.copy_texture_to_texture(color.as_image_copy(), self.texture.as_image_copy(), extent);
    }

    /// Reads the texture back as tightly packed RGBA8 rows (sRGB-encoded).
    pub fn read(&self, gpu: &Gpu) -> Result<Vec<u8>, RenderError> {
        let readback = penumbra_render::gpu::Readback::for_texture(gpu, &self.texture);
        let mut enc = gpu.device.create_command_encoder(&Default::default());
        readback.record(&mut enc, &self.texture, 0);
        gpu.queue.submit([enc.finish()]);
        readback.read(gpu)
    }
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct LayerUniform {
    layer: u32,
    _pad: [u32; 3],
}

/// Draws one visibility layer grey into a picture (sRGB-encoded by the shader).
pub struct LayerPass {
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::RenderPipeline,
    uniform: wgpu::Buffer,
    /// The bind group and the visibility texture it was made for.
    bound: Option<(wgpu::Texture, wgpu::BindGroup)>,
}

impl LayerPass {
    /// Builds the pass's pipeline (into [`PICTURE_FORMAT`]), bind group layout and uniform;
    /// the visibility texture is bound on the first [`LayerPass::record`].
    pub fn new(gpu: &Gpu) -> LayerPass {
        let layout = bind_group_layout(
            gpu,
            "viewer layer",
            &[
                texture_entry(
                    0,
                    wgpu::TextureSampleType::Float { filterable: false },
                    wgpu::TextureViewDimension::D2Array,
                ),
                uniform_entry::<LayerUniform>(1, wgpu::ShaderStages::FRAGMENT),
            ],
        );
        let module = gpu.shader("viewer layer", &compose(&[COMMON_WGSL, LAYER_WGSL]));
        let pl = pipeline_layout(gpu, "viewer layer", &[Some(&layout)]);
        let targets = [target(PICTURE_FORMAT)];
        let pipeline =
            PipelineDesc::fullscreen("viewer layer", &pl, &module, "fs_layer", &targets).build(gpu);
        let uniform = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("viewer layer"),
            size: size_of::<LayerUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        LayerPass {
            layout,
            pipeline,
            uniform,
            bound: None,
        }
    }

    /// Records layer `layer` of `visibility` drawn grey into `out`.
    pub fn record(
        &mut self,
        gpu: &Gpu,
        enc: &mut wgpu::CommandEncoder,
        visibility: &wgpu::Texture,
        layer: u32,
        out: &Target,
    ) {
        let u = LayerUniform {
            layer,
            _pad: [0; 3],
        };
        gpu.queue
            .write_buffer(&self.uniform, 0, bytemuck::bytes_of(&u));
        if self.bound.as_ref().is_none_or(|(t, _)| t != visibility) {
            let view = visibility.create_view(&wgpu::TextureViewDescriptor {
                dimension: Some(wgpu::TextureViewDimension::D2Array),
                ..Default::default()
            });
            let bg = gpu.bind_group(
                "viewer layer",
                &self.layout,
                &[
                    wgpu::BindingResource::TextureView(&view),
                    self.uniform.as_entire_binding(),
                ],
            );
            self.bound = Some((visibility.clone(), bg));
        }
        let Some((_, bg)) = &self.bound else { return };
        let mut pass = colour_pass(enc, "viewer layer", &out.view, None);
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, bg, &[]);
        pass.draw(0..3, 0..1);
    }
}

/// Copies the canvas onto a window's surface texture (any format the surface offers: a
/// surface without sRGB gets the values encoded by the shader).
pub struct Blit {
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::RenderPipeline,
    bound: Option<(wgpu::Texture, wgpu::BindGroup)>,
}

impl Blit {
    /// Builds the copy's pipeline for a surface of `format`: a plain copy into an sRGB
    /// format, the shader's own sRGB encoding into any other.
    pub fn new(gpu: &Gpu, format: wgpu::TextureFormat) -> Blit {
        let layout = bind_group_layout(
            gpu,
            "viewer blit",
            &[texture_entry(
                0,
                wgpu::TextureSampleType::Float { filterable: false },
                wgpu::TextureViewDimension::D2,
            )],
        );
        let module = gpu.shader("viewer blit", &compose(&[COMMON_WGSL, BLIT_WGSL]));
        let pl = pipeline_layout(gpu, "viewer blit", &[Some(&layout)]);
        let targets = [target(format)];
        let fragment = if format.is_srgb() {
            "fs_blit"
        } else {
            "fs_blit_encode"
        };
        let pipeline =
            PipelineDesc::fullscreen("viewer blit", &pl, &module, fragment, &targets).build(gpu);
        Blit {
            layout,
            pipeline,
            bound: None,
        }
    }

    /// Records the copy of `canvas` onto `out` (a view of the surface's texture, the
    /// `format` given to [`Blit::new`]), cleared black first.
    pub(crate) fn record(
        &mut self,
        gpu: &Gpu,
        enc: &mut wgpu::CommandEncoder,
        canvas: &Target,
        out: &wgpu::TextureView,
    ) {
        if self
            .bound
            .as_ref()
            .is_none_or(|(t, _)| *t != canvas.texture)
        {
            let bg = gpu.bind_group(
                "viewer blit",
                &self.layout,
                &[wgpu::BindingResource::TextureView(&canvas.view)],
            );
            self.bound = Some((canvas.texture.clone(), bg));
        }
        let Some((_, bg)) = &self.bound else { return };
        let mut pass = colour_pass(enc, "viewer blit", out, Some(wgpu::Color::BLACK));
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, bg, &[]);
        pass.draw(0..3, 0..1);
    }
}
