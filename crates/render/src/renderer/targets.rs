//! The frame's targets, kept while the image size and the light count stay the same: the
//! camera's depth-stencil buffer, the G-buffer, the lit image, the visibility layers (one per
//! light, then the ambient layer) and their bind groups; read-back buffers are made the first
//! time a frame asks for them.

use std::cell::{Cell, OnceCell};

use glam::Vec3;

use super::{FrameOutput, NO_OBJECT, NO_TRIANGLE, Read, layer_readbacks, surface_points_of};
use crate::error::RenderError;
use crate::frame::{COLOR_FORMAT, FrameLayouts, GBUFFER_FORMAT, VISIBILITY_FORMAT};
use crate::gpu::{Gpu, Readback};
use crate::pass::{colour_attachment, render_pass};
use crate::scene_gpu::SceneGpu;

struct Readbacks {
    color: Readback,
    position: Readback,
    normal: Readback,
    layers: Vec<Readback>,
}

pub(super) struct Targets {
    width: u32,
    height: u32,
    lights: usize,
    pub depth_view: wgpu::TextureView,
    /// The depth aspect alone, for sampling (`FrameBindings::depth`).
    pub depth_bg: wgpu::BindGroup,
    position: wgpu::Texture,
    position_view: wgpu::TextureView,
    normal: wgpu::Texture,
    normal_view: wgpu::TextureView,
    pub color: wgpu::Texture,
    pub color_view: wgpu::TextureView,
    pub visibility: wgpu::Texture,
    /// Layer i < lights: light i; layer `lights`: the ambient layer.
    pub layer_views: Vec<wgpu::TextureView>,
    pub vis_bg: wgpu::BindGroup,
    pub gbuffer_bg: wgpu::BindGroup,
    pub storage_bg: Option<wgpu::BindGroup>,
    readbacks: OnceCell<Readbacks>,
    points: OnceCell<Readback>,
    /// `points` holds the G-buffer's positions as they are now (read this frame, or in a
    /// frame whose G-buffer is still there): a frame reading surfaces needs no second copy.
    points_current: Cell<bool>,
}

/// Layers of the visibility array: the lights' and the ambient one, at least two (wgpu's GL
/// backend takes a one-layer array for a plain 2-D texture), and not a multiple of six on a
/// square image (GL would take it for a cube map).
fn layer_count(width: u32, height: u32, lights: usize) -> u32 {
    let n = (lights as u32 + 1).max(2);
    if width == height && n.is_multiple_of(6) {
        n + 1
    } else {
        n
    }
}

/// The camera's depth alone, for passes that read it (`FrameBindings::depth`).
fn depth_group(gpu: &Gpu, layouts: &FrameLayouts, depth: &wgpu::Texture) -> wgpu::BindGroup {
    let depth_only = depth.create_view(&wgpu::TextureViewDescriptor {
        aspect: wgpu::TextureAspect::DepthOnly,
        ..Default::default()
    });
    gpu.bind_group(
        "scene depth",
        &layouts.depth,
        &[wgpu::BindingResource::TextureView(&depth_only)],
    )
}

impl Targets {
    pub fn new(
        gpu: &Gpu,
        layouts: &FrameLayouts,
        width: u32,
        height: u32,
        lights: usize,
    ) -> Targets {
        let target = |label: &str, format, layers: u32, extra: wgpu::TextureUsages| {
            gpu.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: layers,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | extra,
                view_formats: &[],
            })
        };
        let sampled_copy = wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC;
        let depth = target(
            "depth-stencil",
            gpu.depth_stencil_format,
            1,
            wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let position = target("gbuffer position", GBUFFER_FORMAT, 1, sampled_copy);
        let normal = target("gbuffer normal", GBUFFER_FORMAT, 1, sampled_copy);
        let color = target("color", COLOR_FORMAT, 1, sampled_copy);
        let layers = layer_count(width, height, lights);
        let storage = if gpu.storage_visibility {
            wgpu::TextureUsages::STORAGE_BINDING
        } else {
            wgpu::TextureUsages::empty()
        };
        let visibility = target(
            "visibility",
            VISIBILITY_FORMAT,
            layers,
            sampled_copy | wgpu::TextureUsages::COPY_DST | storage,
        );
        let view_of = |t: &wgpu::Texture| t.create_view(&Default::default());
        let (position_view, normal_view) = (view_of(&position), view_of(&normal));
        let layer_views: Vec<wgpu::TextureView> = (0..=lights as u32)
            .map(|i| {
                visibility.create_view(&wgpu::TextureViewDescriptor {
                    label: Some("visibility layer"),
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: i,
                    array_layer_count: Some(1),
                    ..Default::default()
                })
            })
            .collect();
        let array_view = || {
            visibility.create_view(&wgpu::TextureViewDescriptor {
                dimension: Some(wgpu::TextureViewDimension::D2Array),
                ..Default::default()
            })
        };
        use wgpu::BindingResource::TextureView as Tv;
        let gbuffer_bg = gpu.bind_group(
            "gbuffer",
            &layouts.gbuffer,
            &[Tv(&position_view), Tv(&normal_view)],
        );
        let depth_bg = depth_group(gpu, layouts, &depth);
        let (sampled, stored) = (array_view(), array_view());
        let vis_bg = gpu.bind_group("visibility", &layouts.visibility, &[Tv(&sampled)]);
        let storage_bg = layouts
            .visibility_storage
            .as_ref()
            .map(|l| gpu.bind_group("visibility storage", l, &[Tv(&stored)]));
        Targets {
            width,
            height,
            lights,
            depth_view: view_of(&depth),
            depth_bg,
            position,
            position_view,
            normal,
            normal_view,
            color_view: view_of(&color),
            color,
            visibility,
            layer_views,
            vis_bg,
            gbuffer_bg,
            storage_bg,
            readbacks: OnceCell::new(),
            points: OnceCell::new(),
            points_current: Cell::new(false),
        }
    }

    pub fn fits(&self, width: u32, height: u32, lights: usize) -> bool {
        (self.width, self.height, self.lights) == (width, height, lights)
    }

    /// The G-buffer and the depth from another renderer's depth buffer (`from_depth`).
    pub fn gbuffer_from_depth_pass(
        &self,
        enc: &mut wgpu::CommandEncoder,
        pipeline: &wgpu::RenderPipeline,
        bind_group: &wgpu::BindGroup,
    ) {
        let mut pass = self.gbuffer_targets(enc, "gbuffer from depth");
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, bind_group, &[]);
        pass.draw(0..3, 0..1);
        drop(pass);
        self.points_current.set(false);
    }

    /// A pass into the G-buffer and the depth-stencil buffer, all cleared.
    fn gbuffer_targets<'e>(
        &self,
        enc: &'e mut wgpu::CommandEncoder,
        label: &str,
    ) -> wgpu::RenderPass<'e> {
        let clear = Some(wgpu::Color::TRANSPARENT);
        render_pass(
            enc,
            label,
            &[
                colour_attachment(&self.position_view, clear),
                colour_attachment(&self.normal_view, clear),
            ],
            Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(0),
                    store: wgpu::StoreOp::Store,
                }),
            }),
        )
    }

    /// The depth pre-pass writing the G-buffer (world positions and normals as f32 bits).
    pub fn gbuffer_pass(
        &self,
        enc: &mut wgpu::CommandEncoder,
        pipeline: &wgpu::RenderPipeline,
        frame_bg: &wgpu::BindGroup,
        scene: &SceneGpu,
    ) {
        let mut pass = self.gbuffer_targets(enc, "gbuffer");
        pass.set_pipeline(pipeline);
        pass.set_bind_group(crate::frame::group::FRAME, frame_bg, &[]);
        scene.draw(&mut pass);
        self.points_current.set(false);
    }

    /// Submits the work so far (the G-buffer) and reads back every pixel's surface point (NaN
    /// where none); `enc` is a fresh encoder afterwards.
    pub fn surface_points(
        &self,
        gpu: &Gpu,
        enc: &mut wgpu::CommandEncoder,
    ) -> Result<Vec<Vec3>, RenderError> {
        let rb = self
            .points
            .get_or_init(|| Readback::for_texture(gpu, &self.position));
        rb.record(enc, &self.position, 0);
        let first = std::mem::replace(enc, gpu.device.create_command_encoder(&Default::default()));
        gpu.queue.submit([first.finish()]);
        let mut points = Vec::new();
        gpu.map_read_all(&[rb.buffer()], |_, data| {
            points = rb.rows(data).flat_map(surface_points_of).collect();
        })?;
        self.points_current.set(true);
        Ok(points)
    }

    fn readbacks(&self, gpu: &Gpu) -> &Readbacks {
        self.readbacks.get_or_init(|| Readbacks {
            color: Readback::for_texture(gpu, &self.color),
            position: Readback::for_texture(gpu, &self.position),
            normal: Readback::for_texture(gpu, &self.normal),
            layers: layer_readbacks(gpu, &self.visibility, self.lights as u32 + 1),
        })
    }

    pub fn record_readback(
        &self,
        gpu: &Gpu,
        enc: &mut wgpu::CommandEncoder,
        read: Read,
        lights: usize,
    ) {
        if read == Read::Nothing {
            return;
        }
        let rb = self.readbacks(gpu);
        let layers = lights + read.image() as usize;
        for (l, r) in rb.layers.iter().enumerate().take(layers) {
            r.record(enc, &self.visibility, l as u32);
        }
        if read.surfaces() {
            if !self.points_current.get() {
                rb.position.record(enc, &self.position, 0);
            }
            rb.normal.record(enc, &self.normal, 0);
        }
        if read.image() {
            rb.color.record(enc, &self.color, 0);
        }
    }

    /// Where this frame's positions are read from: the surface points' read-back when it is
    /// current, else the frame's own.
    fn position_readback<'a>(&'a self, rb: &'a Readbacks) -> &'a Readback {
        match (self.points_current.get(), self.points.get()) {
            (true, Some(p)) => p,
            _ => &rb.position,
        }
    }

    /// The frame's outputs (after the read-back copies were submitted): every buffer mapped
    /// with one wait and decoded straight from the mapping.
    pub fn read(
        &self,
        gpu: &Gpu,
        submission: &wgpu::SubmissionIndex,
        read: Read,
        lights: usize,
    ) -> Result<FrameOutput, RenderError> {
        let mut out = FrameOutput {
            width: self.width,
            height: self.height,
            lights,
            color: Vec::new(),
            position: Vec::new(),
            normal: Vec::new(),
            object_id: Vec::new(),
            triangle: Vec::new(),
            visibility: Vec::new(),
            ambient: Vec::new(),
            wall_ms: 0.0,
            gpu_ms: None,
            frame_gpu_ms: None,
            stages: Vec::new(),
            notes: Vec::new(),
            measures: Vec::new(),
        };
        if read == Read::Nothing {
            return Ok(out);
        }
        let rb = self.readbacks(gpu);
        let n_px = (self.width * self.height) as usize;
        let surfaces = read.surfaces();
        // The ambient layer (index `lights`) only with the image.
        let layers = lights + read.image() as usize;
        let mut buffers: Vec<&Readback> = rb.layers.iter().take(layers).collect();
        if surfaces {
            buffers.extend([self.position_readback(rb), &rb.normal]);
        }
        if read.image() {
            buffers.push(&rb.color);
        }
        let raw: Vec<&wgpu::Buffer> = buffers.iter().map(|r| r.buffer()).collect();
        out.visibility = vec![0f32; n_px * lights];
        out.ambient = Vec::with_capacity(n_px);
        gpu.map_read_after(Some(submission), &raw, |i, data| {
            let rows = buffers[i].rows(data);
            if i < layers {
                let mut px = 0;
                for row in rows {
                    for texel in bytemuck::cast_slice::<u8, [half::f16; 4]>(row) {
                        let v = texel[0].to_f32().clamp(0.0, 1.0);
                        if i == lights {
                            out.ambient.push(v);
                        } else {
                            out.visibility[px * lights + i] = v;
                        }
                        px += 1;
                    }
                }
            } else if surfaces && i == layers {
                decode_positions(rows, n_px, &mut out);
            } else if surfaces && i == layers + 1 {
                decode_normals(rows, n_px, &mut out);
            } else {
                out.color = rows.flat_map(|r| r.iter().copied()).collect();
            }
        })?;
        Ok(out)
    }
}

/// Positions and object ids from the G-buffer's position bits (the fourth word is the
/// object's index + 1, 0 where no surface: NaN there).
fn decode_positions<'d>(rows: impl Iterator<Item = &'d [u8]>, n: usize, out: &mut FrameOutput) {
    out.position = Vec::with_capacity(n);
    out.object_id = Vec::with_capacity(n);
    for row in rows {
        for w in bytemuck::cast_slice::<u8, [u32; 4]>(row) {
            let surface = w[3] != 0;
            out.position.push(if surface {
                [0, 1, 2].map(|k| f32::from_bits(w[k]))
            } else {
                [f32::NAN; 3]
            });
            out.object_id.push(w[3].checked_sub(1).unwrap_or(NO_OBJECT));
        }
    }
}

/// Unit normals and triangle ids from the G-buffer's normal bits (the fourth word is the
/// triangle's index + 1), NaN and [`NO_TRIANGLE`] where [`decode_positions`] found no surface
/// (it runs first).
fn decode_normals<'d>(rows: impl Iterator<Item = &'d [u8]>, n: usize, out: &mut FrameOutput) {
    out.normal = Vec::with_capacity(n);
    out.triangle = Vec::with_capacity(n);
    for row in rows {
        for w in bytemuck::cast_slice::<u8, [u32; 4]>(row) {
            let i = out.normal.len();
            let surface = out.object_id[i] != NO_OBJECT;
            out.triangle.push(match w[3].checked_sub(1) {
                Some(t) if surface => t,
                _ => NO_TRIANGLE,
            });
            out.normal.push(if out.object_id[i] != NO_OBJECT {
                Vec3::from_array([0, 1, 2].map(|k| f32::from_bits(w[k])))
                    .normalize_or_zero()
                    .to_array()
            } else {
                [f32::NAN; 3]
            });
        }
    }
}
