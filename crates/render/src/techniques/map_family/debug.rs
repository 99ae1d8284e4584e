//! `debug=shadow-map`: the first light's depth maps, one tile per face or cascade, drawn in the
//! bottom-left corner of the image (`shaders/shadow_map/debug.wgsl`). Its uniform and bind
//! group are kept; the bind group is made again only when the light's map is.

use bytemuck::{Pod, Zeroable};

use super::atlas::LightMap;
use crate::frame::COLOR_FORMAT;
use crate::gpu::Gpu;
use crate::pass::{
    PipelineDesc, bind_group_layout, colour_pass, pipeline_layout, target, texture_entry,
    uniform_entry,
};
use crate::shared::SharedStruct;

/// The debug view's own module (it shares nothing with the family's).
pub const DEBUG_WGSL: &str = include_str!("../../shaders/shadow_map/debug.wgsl");

/// Matches `DebugView` in `debug.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct DebugViewGpu {
    /// x, y, width, height of the overlay in pixels (from [`corner_rect`]).
    pub rect: [f32; 4],
    /// Tile columns, layers, 1 for a perspective map (0 orthographic), unused.
    pub grid: [f32; 4],
    /// The maps' near and far planes (world units along the light's axis), unused, unused.
    pub range: [f32; 4],
}

/// [`DebugViewGpu`]'s layout, checked against `DebugView` in `debug.wgsl`.
pub const DEBUG_VIEW_STRUCT: SharedStruct =
    crate::shared::shared_struct!(DebugViewGpu as "DebugView" { rect, grid, range });

/// Where the debug views' tiles go in an image of `size`: `cols` × `rows` square tiles, each
/// at most a third of the image's height, 8 pixels from its bottom-left corner (x, y, width,
/// height). The moments view uses one tile.
pub fn corner_rect((w, h): (u32, u32), cols: u32, rows: u32) -> [f32; 4] {
    let (w, h) = (w as f32, h as f32);
    let tile = (h / 3.0).min((w - 16.0) / cols as f32).max(1.0).floor();
    [
        8.0,
        (h - 8.0 - rows as f32 * tile).max(0.0),
        cols as f32 * tile,
        rows as f32 * tile,
    ]
}

/// The pass draws into `rect` (from `corner_rect`), cut to the image.
pub fn set_corner_viewport(pass: &mut wgpu::RenderPass, r: [f32; 4], (w, h): (u32, u32)) {
    let (w, h) = (w as f32, h as f32);
    pass.set_viewport(r[0], r[1], r[2].min(w - r[0]), r[3].min(h - r[1]), 0.0, 1.0);
}

/// The `debug=shadow-map` overlay: its pipeline, uniform and the bind group of the map it
/// last bound.
pub(crate) struct DebugOverlay {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
    /// The map generation it reads, and its bind group.
    bound: Option<(u64, wgpu::BindGroup)>,
    rect: [f32; 4],
}

impl DebugOverlay {
    /// Builds the pipeline and uniform; nothing is drawn until [`DebugOverlay::prepare`] binds
    /// a map.
    pub fn new(gpu: &Gpu) -> DebugOverlay {
        let layout = bind_group_layout(
            gpu,
            "debug view",
            &[
                uniform_entry::<DebugViewGpu>(0, wgpu::ShaderStages::FRAGMENT),
                texture_entry(
                    1,
                    wgpu::TextureSampleType::Uint,
                    wgpu::TextureViewDimension::D2Array,
                ),
            ],
        );
        let module = gpu.shader("shadow map debug view", DEBUG_WGSL);
        let pl = pipeline_layout(gpu, "debug view", &[Some(&layout)]);
        let pipeline = PipelineDesc {
            label: "debug view",
            layout: &pl,
            module: &module,
            vertex: "vs_debug",
            buffers: &[],
            primitive: Default::default(),
            depth_stencil: None,
            fragment: Some("fs_debug"),
            targets: &[target(COLOR_FORMAT)],
        }
        .build(gpu);
        let uniform = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("debug view"),
            size: size_of::<DebugViewGpu>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        DebugOverlay {
            pipeline,
            layout,
            uniform,
            bound: None,
            rect: [0.0; 4],
        }
    }

    /// Places the tiles for an image of `size` and binds `map` (made as map number
    /// `generation`).
    pub fn prepare(
        &mut self,
        gpu: &Gpu,
        map: &LightMap,
        generation: u64,
        size: (u32, u32),
        (perspective, near, far): (bool, f32, f32),
    ) {
        let Some(bits) = &map.bits_array else { return };
        let layers = map.shape.faces;
        let cols = match layers {
            1 => 1,
            2..=6 => 3,
            _ => 4,
        };
        self.rect = corner_rect(size, cols, layers.div_ceil(cols));
        let u = DebugViewGpu {
            rect: self.rect,
            grid: [
                cols as f32,
                layers as f32,
                if perspective { 1.0 } else { 0.0 },
                0.0,
            ],
            range: [near, far, 0.0, 0.0],
        };
        gpu.queue
            .write_buffer(&self.uniform, 0, bytemuck::bytes_of(&u));
        if self.bound.as_ref().is_none_or(|(g, _)| *g != generation) {
            let bg = gpu.bind_group(
                "debug view",
                &self.layout,
                &[
                    self.uniform.as_entire_binding(),
                    wgpu::BindingResource::TextureView(bits),
                ],
            );
            self.bound = Some((generation, bg));
        }
    }

    /// Draws the tiles into the bottom-left corner of `color` (an image of `size`); nothing
    /// before a map is bound.
    pub fn draw(
        &self,
        enc: &mut wgpu::CommandEncoder,
        color: &wgpu::TextureView,
        size: (u32, u32),
    ) {
        let Some((_, bg)) = &self.bound else { return };
        let mut pass = colour_pass(enc, "debug view", color, None);
        set_corner_viewport(&mut pass, self.rect, size);
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, bg, &[]);
        pass.draw(0..3, 0..1);
    }
}
