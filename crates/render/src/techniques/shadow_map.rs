//! `shadow-map`: the classic two-pass shadow map (TECHNIQUES.md §2).
//!
//! Per light: (1) render the scene's depth from the light into a square depth map, through a
//! frustum fitted to the scene (`light_space`): perspective for point and spot lights,
//! orthographic for directional ones; (2) for every camera pixel, project its exact world
//! position (from the G-buffer) into the light and compare its depth, moved `bias` world units
//! towards the light, with the map: nearer or equal is lit. One comparison, nearest texel:
//! a hard shadow.
//!
//! Artifacts on purpose: `bias=0` shows shadow acne (the "equal" test on a discretised map);
//! a large bias shows peter-panning (the thin pole's shadow leaves it).

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec4};
use wgpu::util::DeviceExt;

use crate::RenderError;
use crate::gpu::Gpu;
use crate::light_space::fit_light_frustum;
use crate::params::{ParamKind, ParamSpec, Params};
use crate::renderer::texture_entry;
use crate::scene_gpu::VERTEX_LAYOUT;
use crate::technique::{
    FrameContext, FrameLayouts, ShadowKind, Technique, TechniqueInfo, VISIBILITY_FORMAT,
};

pub const PARAMS: &[ParamSpec] = &[
    ParamSpec {
        name: "map_size",
        kind: ParamKind::Int {
            min: 16,
            max: 16384,
        },
        default: "2048",
        help: "shadow map width and height in texels",
    },
    ParamSpec {
        name: "bias",
        kind: ParamKind::Float {
            min: 0.0,
            max: 100.0,
        },
        default: "0.05",
        help: "constant depth bias in world units along the light's view axis (0 shows acne, large values peter-panning)",
    },
];

pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "shadow-map",
    description: "shadow map: depth from the light, one depth comparison per pixel (hard shadows)",
    kind: ShadowKind::Hard,
    params: PARAMS,
    create,
    shaders,
};

const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

fn source() -> String {
    crate::shaders::fullscreen(include_str!("../shaders/shadow_map/shadow_map.wgsl"))
}

fn shaders() -> Vec<(&'static str, String)> {
    vec![("shadow_map", source())]
}

/// Matches `ShadowLight` in `shaders/shadow_map/shadow_map.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct ShadowLightGpu {
    pub view_proj: Mat4,
    pub params: Vec4,
    pub extra: Vec4,
}

struct LightMap {
    light_bg: wgpu::BindGroup,
    map_view: wgpu::TextureView,
    map_bg: wgpu::BindGroup,
}

pub struct ShadowMap {
    map_size: u32,
    bias: f32,
    light_layout: wgpu::BindGroupLayout,
    map_layout: wgpu::BindGroupLayout,
    depth_pipeline: wgpu::RenderPipeline,
    vis_pipeline: wgpu::RenderPipeline,
    sampler: wgpu::Sampler,
    maps: Vec<LightMap>,
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    let map_size = params.int("map_size");
    gpu.check_texture_size("shadow-map map_size", map_size, map_size)?;
    let device = &gpu.device;
    let light_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("shadow light"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }],
    });
    let map_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("shadow map"),
        entries: &[
            texture_entry(
                0,
                wgpu::TextureSampleType::Depth,
                wgpu::TextureViewDimension::D2,
            ),
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                count: None,
            },
        ],
    });
    let src = source();
    let module = gpu.shader("shadow_map", &src);
    let depth_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("shadow depth"),
        bind_group_layouts: &[None, None, Some(&light_layout)],
        immediate_size: 0,
    });
    let depth_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("shadow depth"),
        layout: Some(&depth_layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_depth"),
            compilation_options: Default::default(),
            buffers: &[Some(VERTEX_LAYOUT)],
        },
        // Both faces are stored: the scene's surfaces are two-sided (open meshes cast too),
        // as they are for the reference ray tracer.
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: None,
        multiview_mask: None,
        cache: None,
    });
    let vis_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("shadow visibility"),
        bind_group_layouts: &[
            None,
            Some(&layouts.gbuffer),
            Some(&light_layout),
            Some(&map_layout),
        ],
        immediate_size: 0,
    });
    let vis_pipeline = fullscreen_pipeline(gpu, &module, "fs_visibility", &vis_layout);
    let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("shadow comparison"),
        compare: Some(wgpu::CompareFunction::LessEqual),
        mag_filter: wgpu::FilterMode::Nearest,
        min_filter: wgpu::FilterMode::Nearest,
        ..Default::default()
    });
    Ok(Box::new(ShadowMap {
        map_size,
        bias: params.float("bias"),
        light_layout,
        map_layout,
        depth_pipeline,
        vis_pipeline,
        sampler,
        maps: Vec::new(),
    }))
}

/// A full-screen pipeline writing one visibility layer.
pub fn fullscreen_pipeline(
    gpu: &Gpu,
    module: &wgpu::ShaderModule,
    fs: &str,
    layout: &wgpu::PipelineLayout,
) -> wgpu::RenderPipeline {
    gpu.device
        .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(fs),
            layout: Some(layout),
            vertex: wgpu::VertexState {
                module,
                entry_point: Some("vs_fullscreen"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module,
                entry_point: Some(fs),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: VISIBILITY_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        })
}

impl Technique for ShadowMap {
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        let device = &ctx.gpu.device;
        self.maps.clear();
        for light in &ctx.scene.scene.lights {
            let f = fit_light_frustum(light, &ctx.scene.bounds_ws);
            let u = ShadowLightGpu {
                view_proj: f.view_proj(),
                params: Vec4::new(
                    if f.perspective { 1.0 } else { 0.0 },
                    f.near,
                    f.far,
                    self.bias,
                ),
                extra: Vec4::new(self.map_size as f32, 0.0, 0.0, 0.0),
            };
            let ubo = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("shadow light"),
                contents: bytemuck::bytes_of(&u),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let light_bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("shadow light"),
                layout: &self.light_layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: ubo.as_entire_binding(),
                }],
            });
            let map = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("shadow map"),
                size: wgpu::Extent3d {
                    width: self.map_size,
                    height: self.map_size,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: DEPTH_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            });
            let map_view = map.create_view(&Default::default());
            let map_bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("shadow map"),
                layout: &self.map_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::TextureView(&map_view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::Sampler(&self.sampler),
                    },
                ],
            });
            self.maps.push(LightMap {
                light_bg,
                map_view,
                map_bg,
            });
        }
        Ok(())
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        for (i, m) in self.maps.iter().enumerate() {
            {
                let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("shadow depth"),
                    color_attachments: &[],
                    depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                        view: &m.map_view,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(1.0),
                            store: wgpu::StoreOp::Store,
                        }),
                        stencil_ops: None,
                    }),
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                pass.set_pipeline(&self.depth_pipeline);
                pass.set_bind_group(2, &m.light_bg, &[]);
                ctx.scene.draw(&mut pass);
            }
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("shadow visibility"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &ctx.visibility_layers[i],
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.vis_pipeline);
            pass.set_bind_group(1, ctx.gbuffer_bind_group, &[]);
            pass.set_bind_group(2, &m.light_bg, &[]);
            pass.set_bind_group(3, &m.map_bg, &[]);
            pass.draw(0..3, 0..1);
        }
    }
}
