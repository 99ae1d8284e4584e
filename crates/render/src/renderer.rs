//! The forward renderer. A frame is three steps:
//!
//! 1. **G-buffer / depth pre-pass** (camera): depth-stencil, exact world position and normal.
//! 2. **Visibility** (the active technique): one layer per light, 1 = lit.
//! 3. **Lighting** (camera, depth test `Equal` against step 1): Lambert + Blinn-Phong per light
//!    times its visibility, plus ambient.
//!
//! Then everything is read back: the lit image, positions, normals and visibility.

use std::time::Instant;

use glam::{Vec3, Vec4};
use wgpu::util::DeviceExt;

use crate::RenderError;
use crate::gpu::{Gpu, Readback};
use crate::scene_gpu::{SceneGpu, VERTEX_LAYOUT};
use crate::technique::{FrameContext, FrameLayouts, Technique, VISIBILITY_FORMAT, ViewInfo};
use crate::uniforms::ViewUniform;

pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
pub const GBUFFER_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Uint;
/// Linear RGB of pixels no surface covers.
pub const BACKGROUND: wgpu::Color = wgpu::Color {
    r: 0.32,
    g: 0.40,
    b: 0.52,
    a: 1.0,
};

/// Everything a frame produced, on the CPU. Row 0 is the top of the image.
pub struct FrameOutput {
    pub width: u32,
    pub height: u32,
    pub lights: usize,
    /// sRGB-encoded RGBA8.
    pub color: Vec<u8>,
    /// World-space position per pixel, NaN where no surface.
    pub position: Vec<[f32; 3]>,
    /// Unit world-space normal (facing the camera), NaN where no surface.
    pub normal: Vec<[f32; 3]>,
    /// Visibility in [0, 1], `lights` values per pixel (pixel-major).
    pub visibility: Vec<f32>,
    /// Wall-clock time of the whole frame (pre-pass, technique, lighting, read-back), in ms.
    pub wall_ms: f64,
    /// GPU time of the technique's passes alone (timestamp queries), where the adapter has them.
    pub gpu_ms: Option<f64>,
    /// Per pixel, the index of the scene object seen there, or [`NO_OBJECT`].
    pub object_id: Vec<u32>,
    /// The technique's own stages (per light), where it times them.
    pub stages: Vec<crate::technique::StageTime>,
}

pub const NO_OBJECT: u32 = u32::MAX;

impl FrameOutput {
    pub fn is_surface(&self, i: usize) -> bool {
        !self.position[i][0].is_nan()
    }
}

/// A render pass over one colour target without depth: cleared to `clear`, or loaded as it is.
pub fn colour_pass<'e>(
    enc: &'e mut wgpu::CommandEncoder,
    label: &str,
    view: &wgpu::TextureView,
    clear: Option<wgpu::Color>,
) -> wgpu::RenderPass<'e> {
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: clear.map_or(wgpu::LoadOp::Load, wgpu::LoadOp::Clear),
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: None,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// A render pass writing one colour target (loaded) against the camera's depth-stencil buffer:
/// the scene's depth kept, the stencil cleared to `stencil_clear`. The stencil techniques'
/// passes (one per light, or per light and receiver).
pub fn stencil_pass<'e>(
    enc: &'e mut wgpu::CommandEncoder,
    label: &str,
    color: &wgpu::TextureView,
    depth_stencil: &wgpu::TextureView,
    stencil_clear: u32,
) -> wgpu::RenderPass<'e> {
    fn keep<V>(load: wgpu::LoadOp<V>) -> wgpu::Operations<V> {
        wgpu::Operations {
            load,
            store: wgpu::StoreOp::Store,
        }
    }
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: color,
            depth_slice: None,
            resolve_target: None,
            ops: keep(wgpu::LoadOp::Load),
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth_stencil,
            depth_ops: Some(keep(wgpu::LoadOp::Load)),
            stencil_ops: Some(keep(wgpu::LoadOp::Clear(stencil_clear))),
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// The shape of most pipelines here: one vertex and one fragment entry point of one module,
/// one colour target.
pub struct PipelineDesc<'a> {
    pub label: &'a str,
    pub layout: &'a wgpu::PipelineLayout,
    pub module: &'a wgpu::ShaderModule,
    pub vertex: &'a str,
    pub buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    pub primitive: wgpu::PrimitiveState,
    pub depth_stencil: Option<wgpu::DepthStencilState>,
    pub fragment: &'a str,
    pub target: wgpu::ColorTargetState,
}

pub fn pipeline(device: &wgpu::Device, d: PipelineDesc) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(d.label),
        layout: Some(d.layout),
        vertex: wgpu::VertexState {
            module: d.module,
            entry_point: Some(d.vertex),
            compilation_options: Default::default(),
            buffers: d.buffers,
        },
        primitive: d.primitive,
        depth_stencil: d.depth_stencil,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: d.module,
            entry_point: Some(d.fragment),
            compilation_options: Default::default(),
            targets: &[Some(d.target)],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// A row of GPU timestamps written between passes (needs `TIMESTAMP_QUERY_INSIDE_ENCODERS`,
/// which [`Gpu::timestamps`] says the device has); read back once the frame is done.
pub struct Timestamps {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    read: wgpu::Buffer,
    count: u32,
    period_ns: f32,
}

impl Timestamps {
    pub fn new(gpu: &Gpu, count: u32) -> Timestamps {
        let count = count.max(2);
        let set = gpu.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("timestamps"),
            ty: wgpu::QueryType::Timestamp,
            count,
        });
        let buf = |usage| {
            gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamps"),
                size: 8 * count as u64,
                usage,
                mapped_at_creation: false,
            })
        };
        Timestamps {
            set,
            resolve: buf(wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC),
            read: buf(wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ),
            count,
            period_ns: gpu.queue.get_timestamp_period(),
        }
    }
    pub fn write(&self, enc: &mut wgpu::CommandEncoder, i: u32) {
        enc.write_timestamp(&self.set, i);
    }
    /// Copies the first `n` timestamps to the read-back buffer (after the last `write`).
    pub fn resolve(&self, enc: &mut wgpu::CommandEncoder, n: u32) {
        let n = n.clamp(1, self.count);
        enc.resolve_query_set(&self.set, 0..n, &self.resolve, 0);
        enc.copy_buffer_to_buffer(&self.resolve, 0, &self.read, 0, 8 * n as u64);
    }
    /// Milliseconds between timestamp `i` and `i + 1`, for every `i`.
    pub fn read_ms(&self, gpu: &Gpu, n: u32) -> Result<Vec<f64>, RenderError> {
        let bytes = gpu.read_buffer(&self.read)?;
        let t: &[u64] = bytemuck::cast_slice(&bytes);
        let n = (n as usize).clamp(1, t.len());
        Ok(t[..n]
            .windows(2)
            .map(|w| w[1].saturating_sub(w[0]) as f64 * self.period_ns as f64 * 1e-6)
            .collect())
    }
}

pub struct Renderer {
    pub layouts: FrameLayouts,
    vis_layout: wgpu::BindGroupLayout,
    gbuffer_pipeline: wgpu::RenderPipeline,
    lighting_pipeline: wgpu::RenderPipeline,
}

/// A uniform-buffer binding visible to `vis`.
pub fn uniform_entry(binding: u32, vis: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: vis,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

pub fn texture_entry(
    binding: u32,
    sample_type: wgpu::TextureSampleType,
    dim: wgpu::TextureViewDimension,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Texture {
            sample_type,
            view_dimension: dim,
            multisampled: false,
        },
        count: None,
    }
}

impl Renderer {
    pub fn new(gpu: &Gpu) -> Renderer {
        let device = &gpu.device;
        let all =
            wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE;
        let frame = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("frame"),
            entries: &[
                uniform_entry(0, all),
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: all,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Storage { read_only: true },
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
            ],
        });
        let uint = wgpu::TextureSampleType::Uint;
        let d2 = wgpu::TextureViewDimension::D2;
        let gbuffer = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gbuffer"),
            entries: &[texture_entry(0, uint, d2), texture_entry(1, uint, d2)],
        });
        let vis_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("visibility"),
            entries: &[texture_entry(
                0,
                wgpu::TextureSampleType::Float { filterable: false },
                wgpu::TextureViewDimension::D2Array,
            )],
        });

        let gb_src = crate::shaders::gbuffer();
        let gb_mod = gpu.shader("gbuffer", &gb_src);
        let gb_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("gbuffer"),
            bind_group_layouts: &[Some(&frame)],
            immediate_size: 0,
        });
        let gbuffer_target = Some(wgpu::ColorTargetState {
            format: GBUFFER_FORMAT,
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
        });
        let gbuffer_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("gbuffer"),
            layout: Some(&gb_layout),
            vertex: wgpu::VertexState {
                module: &gb_mod,
                entry_point: Some("vs_scene"),
                compilation_options: Default::default(),
                buffers: &[Some(VERTEX_LAYOUT)],
            },
            primitive: wgpu::PrimitiveState::default(), // two-sided: no culling
            depth_stencil: Some(wgpu::DepthStencilState {
                format: gpu.depth_stencil_format,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &gb_mod,
                entry_point: Some("fs_gbuffer"),
                compilation_options: Default::default(),
                targets: &[gbuffer_target.clone(), gbuffer_target],
            }),
            multiview_mask: None,
            cache: None,
        });

        let li_src = crate::shaders::lighting();
        let li_mod = gpu.shader("lighting", &li_src);
        let li_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("lighting"),
            bind_group_layouts: &[Some(&frame), Some(&vis_layout)],
            immediate_size: 0,
        });
        let lighting_pipeline = pipeline(
            device,
            PipelineDesc {
                label: "lighting",
                layout: &li_layout,
                module: &li_mod,
                vertex: "vs_scene",
                buffers: &[Some(VERTEX_LAYOUT)],
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: gpu.depth_stencil_format,
                    depth_write_enabled: Some(false),
                    // Same vertex shader as the pre-pass: identical depths, so only the visible
                    // surface is shaded, once.
                    depth_compare: Some(wgpu::CompareFunction::Equal),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                fragment: "fs_lighting",
                target: wgpu::ColorTargetState {
                    format: COLOR_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                },
            },
        );

        Renderer {
            layouts: FrameLayouts { frame, gbuffer },
            vis_layout,
            gbuffer_pipeline,
            lighting_pipeline,
        }
    }

    /// Renders one frame of `scene` with `technique` and reads it all back.
    pub fn render(
        &self,
        gpu: &Gpu,
        scene: &SceneGpu,
        technique: &mut dyn Technique,
        width: u32,
        height: u32,
    ) -> Result<FrameOutput, RenderError> {
        self.render_fitting(gpu, scene, technique, width, height, &scene.scene.camera)
    }

    /// As [`Renderer::render`], but the technique fits its camera-dependent maps (cascades) to
    /// `shadow_camera` instead of the camera the image is seen from (`shimmer` holds the
    /// surface points still while the shadows follow a moving camera).
    pub fn render_fitting(
        &self,
        gpu: &Gpu,
        scene: &SceneGpu,
        technique: &mut dyn Technique,
        width: u32,
        height: u32,
        shadow_camera: &penumbra_scene::Camera,
    ) -> Result<FrameOutput, RenderError> {
        gpu.check_texture_size("image", width, height)?;
        let start = Instant::now();
        let device = &gpu.device;
        let cam = &scene.scene.camera;
        let view_m = cam.view();
        let proj = cam.projection(width as f32 / height as f32, &scene.bounds_ws);
        let view_proj = proj * view_m;
        let lights = scene.light_count();
        let view_u = ViewUniform {
            view_proj,
            inv_view_proj: view_proj.inverse(),
            camera_ws: cam.position_ws.extend(1.0),
            viewport: Vec4::new(
                width as f32,
                height as f32,
                1.0 / width as f32,
                1.0 / height as f32,
            ),
            ambient: scene.scene.ambient,
            light_count: lights as u32,
            _pad: [0; 2],
        };
        let view_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("view"),
            contents: bytemuck::bytes_of(&view_u),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let frame_bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame"),
            layout: &self.layouts.frame,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: view_buf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: scene.lights.as_entire_binding(),
                },
            ],
        });

        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let target = |label: &str, format, layers: u32, extra: wgpu::TextureUsages| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    depth_or_array_layers: layers,
                    ..size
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
        let color = target("color", COLOR_FORMAT, 1, wgpu::TextureUsages::COPY_SRC);
        // At least one layer (a scene may have no light) and, for GL, at least two: a
        // one-layer array texture can be mistaken there for a plain 2-D texture.
        let vis_layers = (lights as u32).max(2);
        let visibility = target(
            "visibility",
            VISIBILITY_FORMAT,
            vis_layers,
            sampled_copy | wgpu::TextureUsages::COPY_DST,
        );
        let view_of = |t: &wgpu::Texture| t.create_view(&Default::default());
        let depth_view = view_of(&depth);
        let position_view = view_of(&position);
        let normal_view = view_of(&normal);
        let color_view = view_of(&color);
        let vis_layer_views: Vec<wgpu::TextureView> = (0..vis_layers)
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
        let vis_array_view = visibility.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        let gbuffer_bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gbuffer"),
            layout: &self.layouts.gbuffer,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&position_view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&normal_view),
                },
            ],
        });
        let vis_bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("visibility"),
            layout: &self.vis_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&vis_array_view),
            }],
        });

        let mut enc = device.create_command_encoder(&Default::default());
        // 1. G-buffer and depth pre-pass.
        {
            let clear_u = wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                store: wgpu::StoreOp::Store,
            };
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("gbuffer"),
                color_attachments: &[
                    Some(wgpu::RenderPassColorAttachment {
                        view: &position_view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: clear_u,
                    }),
                    Some(wgpu::RenderPassColorAttachment {
                        view: &normal_view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: clear_u,
                    }),
                ],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(0),
                        store: wgpu::StoreOp::Store,
                    }),
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.gbuffer_pipeline);
            pass.set_bind_group(0, &frame_bg, &[]);
            scene.draw(&mut pass);
        }
        // Techniques that fit themselves to what the camera sees (sample-distribution
        // cascades) get the G-buffer's surface points before they prepare.
        let surface_points: Option<Vec<Vec3>> = if technique.wants_surface_points() {
            let rb = Readback::record(gpu, &mut enc, &position, 0);
            let first =
                std::mem::replace(&mut enc, device.create_command_encoder(&Default::default()));
            gpu.queue.submit([first.finish()]);
            let bytes = rb.finish(gpu)?;
            Some(
                bytemuck::cast_slice::<u8, [u32; 4]>(&bytes)
                    .iter()
                    .filter(|p| p[3] != 0)
                    .map(|p| {
                        Vec3::new(
                            f32::from_bits(p[0]),
                            f32::from_bits(p[1]),
                            f32::from_bits(p[2]),
                        )
                    })
                    .filter(|p| p.is_finite())
                    .collect(),
            )
        } else {
            None
        };
        // 2. Visibility: clear every layer to 1 (lit), then let the technique write.
        for v in &vis_layer_views {
            colour_pass(&mut enc, "clear visibility", v, Some(wgpu::Color::WHITE));
        }
        let ctx = FrameContext {
            gpu,
            scene,
            view: ViewInfo {
                width,
                height,
                view: view_m,
                proj,
            },
            layouts: &self.layouts,
            frame_bind_group: &frame_bg,
            gbuffer_bind_group: &gbuffer_bg,
            depth_stencil: &depth_view,
            visibility_layers: &vis_layer_views[..lights],
            visibility_texture: &visibility,
            shadow_camera,
            surface_points: surface_points.as_deref(),
        };
        technique.prepare(&ctx)?;
        gpu.check("preparing the technique")?;
        // GPU time of the technique's own passes, from timestamps around them.
        let timer = gpu.timestamps.then(|| Timestamps::new(gpu, 2));
        if let Some(t) = &timer {
            t.write(&mut enc, 0);
        }
        technique.record(&ctx, &mut enc);
        if let Some(t) = &timer {
            t.write(&mut enc, 1);
            t.resolve(&mut enc, 2);
        }
        // 3. Lighting.
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("lighting"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &color_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(BACKGROUND),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.lighting_pipeline);
            pass.set_bind_group(0, &frame_bg, &[]);
            pass.set_bind_group(1, &vis_bg, &[]);
            scene.draw(&mut pass);
        }
        technique.overlay(&ctx, &mut enc, &color_view);
        let rb_color = Readback::record(gpu, &mut enc, &color, 0);
        let rb_pos = Readback::record(gpu, &mut enc, &position, 0);
        let rb_nrm = Readback::record(gpu, &mut enc, &normal, 0);
        let rb_vis: Vec<Readback> = (0..lights as u32)
            .map(|l| Readback::record(gpu, &mut enc, &visibility, l))
            .collect();
        gpu.check("recording the frame")?;
        gpu.queue.submit([enc.finish()]);

        let color_px = rb_color.finish(gpu)?;
        let wall_ms = start.elapsed().as_secs_f64() * 1e3;
        let gpu_ms = match timer {
            Some(t) => t.read_ms(gpu, 2)?.first().copied(),
            None => None,
        };
        // The position's fourth word is the object's index + 1 (0: no surface).
        let decode = |bytes: Vec<u8>| -> Vec<([f32; 3], u32)> {
            bytemuck::cast_slice::<u8, [u32; 4]>(&bytes)
                .iter()
                .map(|p| {
                    (
                        [
                            f32::from_bits(p[0]),
                            f32::from_bits(p[1]),
                            f32::from_bits(p[2]),
                        ],
                        p[3],
                    )
                })
                .collect()
        };
        let pos = decode(rb_pos.finish(gpu)?);
        let nrm = decode(rb_nrm.finish(gpu)?);
        let nan = [f32::NAN; 3];
        let position: Vec<[f32; 3]> = pos
            .iter()
            .map(|(p, id)| if *id != 0 { *p } else { nan })
            .collect();
        let normal: Vec<[f32; 3]> = pos
            .iter()
            .zip(&nrm)
            .map(|((_, id), (n, _))| {
                if *id != 0 {
                    Vec3::from_array(*n).normalize_or_zero().to_array()
                } else {
                    nan
                }
            })
            .collect();
        let object_id: Vec<u32> = pos
            .iter()
            .map(|(_, id)| id.checked_sub(1).unwrap_or(NO_OBJECT))
            .collect();
        let n_px = (width * height) as usize;
        let mut visibility_out = vec![0f32; n_px * lights];
        for (l, rb) in rb_vis.into_iter().enumerate() {
            let bytes = rb.finish(gpu)?;
            let halves: &[half::f16] = bytemuck::cast_slice(&bytes);
            for i in 0..n_px {
                visibility_out[i * lights + l] = halves[4 * i].to_f32().clamp(0.0, 1.0);
            }
        }
        Ok(FrameOutput {
            width,
            height,
            lights,
            color: color_px,
            position,
            normal,
            visibility: visibility_out,
            wall_ms,
            gpu_ms,
            object_id,
            stages: technique.stages(gpu)?,
        })
    }
}
