//! `shadow-volumes`: exact hard shadows by stencil counting (TECHNIQUES.md §3; Crow 1977,
//! Heidmann 1991, Everitt & Kilgard 2002 for z-fail and the infinite far plane).
//!
//! Per light: the volumes of the casting triangles' silhouettes are built (`extrusion=gpu`: a
//! compute shader over the triangle-adjacency buffers, appending side quads and caps to vertex
//! buffers drawn with `draw_indirect`; `extrusion=cpu`: [`crate::volumes::extrude_cpu`], the
//! reference), then drawn into the camera's stencil buffer against the scene's depth, both
//! faces in one pass (two-sided stencil, wrapping increments):
//! - `zpass`: front faces in front of the surface increment, back faces decrement; the stencil
//!   starts at the number of volumes containing the camera (`camera_count=on`; off shows the
//!   classic failure: shadows inverted wherever the camera sits in one);
//! - `zfail`: back faces behind the surface increment, front faces decrement, near and far
//!   caps drawn: robust wherever the camera is;
//! - `auto`: z-pass where no occluder lies between the light and the camera's near clip volume
//!   (then no volume can reach the near plane and the count starts at 0), z-fail otherwise.
//!
//! Vertices at infinity are homogeneous (w = 0) and the volumes are drawn with unclipped depth
//! (depth clamp), so the far plane never cuts them. A full-screen pass then writes visibility
//! 0 where the stencil is not 0. Hard shadows only (umbra); all light kinds; the stencil is
//! cleared per light. `debug=volumes` shows the volumes' overdraw (fill is this method's cost).

use std::time::Instant;

use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

use crate::RenderError;
use crate::gpu::Gpu;
use crate::params::{ParamKind, ParamSpec, Params};
use crate::renderer::{
    COLOR_FORMAT, PipelineDesc, Timestamps, pipeline, stencil_pass, texture_entry, uniform_entry,
};
use crate::technique::{
    FrameContext, FrameLayouts, Scored, ShadowKind, StageTime, Technique, TechniqueInfo,
    VISIBILITY_FORMAT,
};
use crate::volumes::{
    LightSource, Nudge, VolumeMesh, camera_count, extrude_cpu, near_clip_may_be_shadowed,
    near_rectangle,
};

pub const PARAMS: &[ParamSpec] = &[
    ParamSpec {
        name: "method",
        kind: ParamKind::Choice(&["auto", "zpass", "zfail"]),
        default: "auto",
        help: "stencil counting: z-pass (in front of the surface), z-fail (behind it, with caps), or auto per light",
    },
    ParamSpec {
        name: "extrusion",
        kind: ParamKind::Choice(&["gpu", "cpu"]),
        default: "gpu",
        help: "where the volumes are built: a compute shader over triangle adjacency, or the CPU reference",
    },
    ParamSpec {
        name: "camera_count",
        kind: ParamKind::Choice(&["on", "off"]),
        default: "on",
        help: "z-pass: start the stencil at the number of volumes containing the camera (off shows why it is needed)",
    },
    ParamSpec {
        name: "debug",
        kind: ParamKind::Choice(&["none", "volumes"]),
        default: "none",
        help: "volumes: the volumes' overdraw over the image as a heat map (blue 1 layer ... red 16 and more)",
    },
];

pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "shadow-volumes",
    description: "exact hard shadows by stencil counting: silhouettes from half-edge adjacency extruded to infinity on the GPU (compute) or CPU; z-pass, z-fail, auto",
    kind: ShadowKind::Hard,
    scored: Scored::Surfaces,
    params: PARAMS,
    create,
    shaders,
};

const EXTRUDE: &str = include_str!("../shaders/shadow_volumes/extrude.wgsl");
const STENCIL: &str = include_str!("../shaders/shadow_volumes/stencil.wgsl");

fn stencil_source() -> String {
    crate::shaders::compose(&[crate::shaders::VIEW, STENCIL])
}

fn shaders() -> Vec<(&'static str, String)> {
    vec![
        ("extrude", EXTRUDE.to_string()),
        ("stencil", stencil_source()),
    ]
}

/// Matches `ExtrudeParams` in `extrude.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct ExtrudeParamsGpu {
    pub light: [f32; 4],
    pub eye: [f32; 4],
    pub nudge_per_dist2: f32,
    pub triangle_count: u32,
    pub row_threads: u32,
    pub _pad: u32,
}

/// Uniform slots are this far apart (wgpu's minimum uniform offset alignment is at most 256).
const UNIFORM_STRIDE: u64 = 256;
const WORKGROUP: u32 = 64;
/// Worst case per triangle: three side quads, and both caps.
const MAX_SIDE_VERTICES: u64 = 18;
const MAX_CAP_VERTICES: u64 = 6;
const VEC4: u64 = 16;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Method {
    Auto,
    ZPass,
    ZFail,
}

/// The scene's adjacency on the GPU and the buffers the extrusion appends to.
struct GpuScene {
    scene_key: usize,
    mesh: VolumeMesh,
    sides: wgpu::Buffer,
    caps: wgpu::Buffer,
    counts: wgpu::Buffer,
    params: wgpu::Buffer,
    bind_groups: Vec<wgpu::BindGroup>,
    groups: (u32, u32),
}

/// One light's plan for this frame.
struct LightPlan {
    zfail: bool,
    stencil_start: u32,
    /// CPU path: the volumes as uploaded (sides, side vertices, caps, cap vertices).
    cpu: Option<(wgpu::Buffer, u32, wgpu::Buffer, u32)>,
    cpu_ms: Option<f64>,
}

struct Overdraw {
    size: (u32, u32),
    view: wgpu::TextureView,
    bind_group: wgpu::BindGroup,
}

pub struct ShadowVolumes {
    method: Method,
    gpu_extrusion: bool,
    use_camera_count: bool,
    debug: bool,
    compute_layout: wgpu::BindGroupLayout,
    reset: wgpu::ComputePipeline,
    extrude: wgpu::ComputePipeline,
    zpass: wgpu::RenderPipeline,
    zfail: wgpu::RenderPipeline,
    apply: wgpu::RenderPipeline,
    overdraw_pipeline: wgpu::RenderPipeline,
    heat: wgpu::RenderPipeline,
    heat_layout: wgpu::BindGroupLayout,
    scene: Option<GpuScene>,
    plans: Vec<LightPlan>,
    overdraw: Option<Overdraw>,
    timestamps: Option<Timestamps>,
}

const VOLUME_VERTEX: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
    array_stride: VEC4,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &wgpu::vertex_attr_array![0 => Float32x4],
};

fn storage(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    if !gpu.unclipped_depth {
        return Err(RenderError::Gpu(format!(
            "shadow-volumes needs the DEPTH_CLIP_CONTROL feature (unclipped depth, for volumes \
             reaching infinity), which {} does not offer",
            gpu.summary.name
        )));
    }
    let device = &gpu.device;
    let method = match params.choice("method") {
        "zpass" => Method::ZPass,
        "zfail" => Method::ZFail,
        _ => Method::Auto,
    };

    let compute_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("shadow-volumes extrusion"),
        entries: &[
            uniform_entry(0, wgpu::ShaderStages::COMPUTE),
            storage(1, true),
            storage(2, true),
            storage(3, true),
            storage(4, false),
            storage(5, false),
            storage(6, false),
        ],
    });
    let ex_mod = gpu.shader("shadow-volumes extrude", EXTRUDE);
    let ex_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("shadow-volumes extrusion"),
        bind_group_layouts: &[Some(&compute_layout)],
        immediate_size: 0,
    });
    let compute = |entry: &str| {
        device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(entry),
            layout: Some(&ex_layout),
            module: &ex_mod,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            cache: None,
        })
    };
    let reset = compute("reset");
    let extrude = compute("extrude");

    let st_mod = gpu.shader("shadow-volumes stencil", &stencil_source());
    let layout0 = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("shadow-volumes"),
        bind_group_layouts: &[Some(&layouts.frame)],
        immediate_size: 0,
    });
    let heat_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("shadow-volumes overdraw"),
        entries: &[texture_entry(
            0,
            wgpu::TextureSampleType::Float { filterable: false },
            wgpu::TextureViewDimension::D2,
        )],
    });
    let layout_heat = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("shadow-volumes heat"),
        bind_group_layouts: &[Some(&layouts.frame), Some(&heat_layout)],
        immediate_size: 0,
    });
    let face = |pass_op, depth_fail_op| wgpu::StencilFaceState {
        compare: wgpu::CompareFunction::Always,
        fail_op: wgpu::StencilOperation::Keep,
        depth_fail_op,
        pass_op,
    };
    let (inc, dec, keep) = (
        wgpu::StencilOperation::IncrementWrap,
        wgpu::StencilOperation::DecrementWrap,
        wgpu::StencilOperation::Keep,
    );
    let volume_primitive = wgpu::PrimitiveState {
        cull_mode: None,
        unclipped_depth: true,
        ..Default::default()
    };
    let desc = |label, layout, vertex, buffers, primitive, depth_stencil, fragment, target| {
        pipeline(
            device,
            PipelineDesc {
                label,
                layout,
                module: &st_mod,
                vertex,
                buffers,
                primitive,
                depth_stencil,
                fragment,
                target,
            },
        )
    };
    let volume_buffers = [Some(VOLUME_VERTEX)];
    let masked = wgpu::ColorTargetState {
        format: VISIBILITY_FORMAT,
        blend: None,
        write_mask: wgpu::ColorWrites::empty(),
    };
    let depth_stencil = |depth_compare, front, back, write_mask| {
        Some(wgpu::DepthStencilState {
            format: gpu.depth_stencil_format,
            depth_write_enabled: Some(false),
            depth_compare: Some(depth_compare),
            stencil: wgpu::StencilState {
                front,
                back,
                read_mask: 0xff,
                write_mask,
            },
            bias: Default::default(),
        })
    };
    let volume = |label, front, back| {
        desc(
            label,
            &layout0,
            "vs_volume",
            &volume_buffers[..],
            volume_primitive,
            depth_stencil(wgpu::CompareFunction::Less, front, back, 0xff),
            "fs_nothing",
            masked.clone(),
        )
    };
    // Front faces (counter-clockwise on screen) enter a volume, back faces leave it.
    let zpass = volume("shadow volumes z-pass", face(inc, keep), face(dec, keep));
    let zfail = volume("shadow volumes z-fail", face(keep, dec), face(keep, inc));
    let not_zero = wgpu::StencilFaceState {
        compare: wgpu::CompareFunction::NotEqual,
        fail_op: keep,
        depth_fail_op: keep,
        pass_op: keep,
    };
    let apply = desc(
        "shadow volumes apply",
        &layout0,
        "vs_fullscreen",
        &[],
        Default::default(),
        depth_stencil(wgpu::CompareFunction::Always, not_zero, not_zero, 0),
        "fs_shadowed",
        wgpu::ColorTargetState {
            write_mask: wgpu::ColorWrites::ALL,
            ..masked.clone()
        },
    );
    let additive = wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    };
    let overdraw_pipeline = desc(
        "shadow volumes overdraw",
        &layout0,
        "vs_volume",
        &volume_buffers[..],
        volume_primitive,
        None,
        "fs_overdraw",
        wgpu::ColorTargetState {
            format: OVERDRAW_FORMAT,
            blend: Some(wgpu::BlendState {
                color: additive,
                alpha: additive,
            }),
            write_mask: wgpu::ColorWrites::ALL,
        },
    );
    let heat = desc(
        "shadow volumes heat map",
        &layout_heat,
        "vs_fullscreen",
        &[],
        Default::default(),
        None,
        "fs_heat",
        wgpu::ColorTargetState {
            format: COLOR_FORMAT,
            blend: Some(wgpu::BlendState::ALPHA_BLENDING),
            write_mask: wgpu::ColorWrites::ALL,
        },
    );
    Ok(Box::new(ShadowVolumes {
        method,
        gpu_extrusion: params.choice("extrusion") == "gpu",
        use_camera_count: params.choice("camera_count") == "on",
        debug: params.choice("debug") == "volumes",
        compute_layout,
        reset,
        extrude,
        zpass,
        zfail,
        apply,
        overdraw_pipeline,
        heat,
        heat_layout,
        scene: None,
        plans: Vec::new(),
        overdraw: None,
        timestamps: None,
    }))
}

const OVERDRAW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

impl ShadowVolumes {
    fn build_scene(&self, ctx: &FrameContext) -> Result<GpuScene, RenderError> {
        let gpu = ctx.gpu;
        let device = &gpu.device;
        let mesh = VolumeMesh::build(&ctx.scene.scene);
        let tris = mesh.triangle_count().max(1) as u64;
        let limits = device.limits();
        let side_bytes = tris * MAX_SIDE_VERTICES * VEC4;
        for (what, limit) in [
            (
                "max_storage_buffer_binding_size",
                limits.max_storage_buffer_binding_size,
            ),
            ("max_buffer_size", limits.max_buffer_size),
        ] {
            if side_bytes > limit {
                return Err(RenderError::Input(format!(
                    "shadow-volumes: {} triangles need a {:.0} MB volume buffer, above this GPU's {what} ({:.0} MB)",
                    mesh.triangle_count(),
                    side_bytes as f64 / 1e6,
                    limit as f64 / 1e6
                )));
            }
        }
        let groups = (tris as u32).div_ceil(WORKGROUP);
        let max_groups = limits.max_compute_workgroups_per_dimension.max(1);
        let gx = groups.min(max_groups);
        let gy = groups.div_ceil(gx);
        if gy > max_groups {
            return Err(RenderError::Input(format!(
                "shadow-volumes: {} triangles exceed max_compute_workgroups_per_dimension ({max_groups}) squared",
                mesh.triangle_count()
            )));
        }
        let init = |label: &str, bytes: &[u8], usage| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytes,
                usage,
            })
        };
        // Storage buffers may not be empty: pad a scene without triangles.
        let nonempty = |v: &[[u32; 4]]| -> Vec<[u32; 4]> {
            if v.is_empty() {
                vec![[0; 4]]
            } else {
                v.to_vec()
            }
        };
        let mut positions = mesh.positions.clone();
        if positions.is_empty() {
            positions.push([0.0; 4]);
        }
        let st = wgpu::BufferUsages::STORAGE;
        let pos_buf = init("volume positions", bytemuck::cast_slice(&positions), st);
        let tri_buf = init(
            "volume triangles",
            bytemuck::cast_slice(&nonempty(&mesh.triangles)),
            st,
        );
        let adj_buf = init(
            "volume adjacency",
            bytemuck::cast_slice(&nonempty(&mesh.adjacency)),
            st,
        );
        let out = |label: &str, size: u64| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: st | wgpu::BufferUsages::VERTEX,
                mapped_at_creation: false,
            })
        };
        let sides = out("volume sides", side_bytes);
        let caps = out("volume caps", tris * MAX_CAP_VERTICES * VEC4);
        let counts = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("volume draw counts"),
            size: 32,
            usage: st | wgpu::BufferUsages::INDIRECT,
            mapped_at_creation: false,
        });
        let lights = ctx.scene.light_count().max(1) as u64;
        let params = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("extrusion params"),
            size: lights * UNIFORM_STRIDE,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_groups = (0..lights)
            .map(|l| {
                let entries = [
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                            buffer: &params,
                            offset: l * UNIFORM_STRIDE,
                            size: wgpu::BufferSize::new(size_of::<ExtrudeParamsGpu>() as u64),
                        }),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: pos_buf.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: tri_buf.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 3,
                        resource: adj_buf.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 4,
                        resource: sides.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 5,
                        resource: caps.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 6,
                        resource: counts.as_entire_binding(),
                    },
                ];
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("extrusion"),
                    layout: &self.compute_layout,
                    entries: &entries,
                })
            })
            .collect();
        Ok(GpuScene {
            scene_key: ctx.scene as *const _ as usize,
            mesh,
            sides,
            caps,
            counts,
            params,
            bind_groups,
            groups: (gx, gy),
        })
    }

    fn draw_volumes<'a>(
        &'a self,
        pass: &mut wgpu::RenderPass<'a>,
        sc: &'a GpuScene,
        plan: &'a LightPlan,
    ) {
        match &plan.cpu {
            Some((sides, n_sides, caps, n_caps)) => {
                pass.set_vertex_buffer(0, sides.slice(..));
                pass.draw(0..*n_sides, 0..1);
                pass.set_vertex_buffer(0, caps.slice(..));
                pass.draw(0..*n_caps, 0..1);
            }
            None => {
                pass.set_vertex_buffer(0, sc.sides.slice(..));
                pass.draw_indirect(&sc.counts, 0);
                pass.set_vertex_buffer(0, sc.caps.slice(..));
                pass.draw_indirect(&sc.counts, 16);
            }
        }
    }
}

impl Technique for ShadowVolumes {
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        let key = ctx.scene as *const _ as usize;
        if self.scene.as_ref().is_none_or(|s| s.scene_key != key) {
            self.scene = Some(self.build_scene(ctx)?);
        }
        let Some(sc) = &self.scene else {
            return Ok(());
        };
        let gpu = ctx.gpu;
        let eye = ctx.scene.scene.camera.position_ws;
        let inv_vp = (ctx.view.proj * ctx.view.view).inverse();
        let near = near_rectangle(inv_vp);
        let tris = sc.mesh.triangle_count() as u32;
        let camera = &ctx.scene.scene.camera;
        let nudge = Nudge::for_camera(
            eye,
            camera.clip_planes(&ctx.scene.bounds_ws).0,
            ctx.scene.bounds_ws.extent().length(),
        );
        let mut plans = Vec::new();
        for (l, light) in ctx.scene.scene.lights.iter().enumerate() {
            let src = LightSource::of(light);
            let zfail = match self.method {
                Method::ZFail => true,
                Method::ZPass => false,
                Method::Auto => near_clip_may_be_shadowed(&sc.mesh, src, eye, near),
            };
            // z-fail counts behind the surface and needs no start value; auto chooses z-pass
            // only where no volume can contain the camera.
            let stencil_start = if self.method == Method::ZPass && self.use_camera_count {
                camera_count(&sc.mesh, src, eye) & 0xff
            } else {
                0
            };
            let p = ExtrudeParamsGpu {
                light: src.to_vec4().to_array(),
                eye: nudge.eye.extend(nudge.min).to_array(),
                nudge_per_dist2: nudge.per_dist2,
                triangle_count: tris,
                row_threads: sc.groups.0 * WORKGROUP,
                _pad: 0,
            };
            gpu.queue.write_buffer(
                &sc.params,
                l as u64 * UNIFORM_STRIDE,
                bytemuck::bytes_of(&p),
            );
            let (cpu, cpu_ms) = if self.gpu_extrusion {
                (None, None)
            } else {
                let start = Instant::now();
                let e = extrude_cpu(&sc.mesh, src, &nudge);
                let ms = start.elapsed().as_secs_f64() * 1e3;
                let upload = |label: &str, v: &[[f32; 4]]| {
                    let data: Vec<[f32; 4]> = if v.is_empty() {
                        vec![[0.0; 4]; 3]
                    } else {
                        v.to_vec()
                    };
                    gpu.device
                        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                            label: Some(label),
                            contents: bytemuck::cast_slice(&data),
                            usage: wgpu::BufferUsages::VERTEX,
                        })
                };
                let bufs = (
                    upload("cpu volume sides", &e.sides),
                    e.sides.len() as u32,
                    upload("cpu volume caps", &e.caps),
                    e.caps.len() as u32,
                );
                (Some(bufs), Some(ms))
            };
            plans.push(LightPlan {
                zfail,
                stencil_start,
                cpu,
                cpu_ms,
            });
        }
        self.plans = plans;
        let size = (ctx.view.width, ctx.view.height);
        if self.debug && self.overdraw.as_ref().is_none_or(|o| o.size != size) {
            let tex = gpu.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("volume overdraw"),
                size: wgpu::Extent3d {
                    width: size.0,
                    height: size.1,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: OVERDRAW_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            });
            let view = tex.create_view(&Default::default());
            let bind_group = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("volume overdraw"),
                layout: &self.heat_layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&view),
                }],
            });
            self.overdraw = Some(Overdraw {
                size,
                view,
                bind_group,
            });
        }
        let stamps = 3 * self.plans.len() as u32;
        self.timestamps = (gpu.timestamps && stamps > 0).then(|| Timestamps::new(gpu, stamps));
        Ok(())
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        let Some(sc) = &self.scene else {
            return;
        };
        for (l, plan) in self.plans.iter().enumerate() {
            let stamp = |enc: &mut wgpu::CommandEncoder, k: u32| {
                if let Some(t) = &self.timestamps {
                    t.write(enc, 3 * l as u32 + k);
                }
            };
            stamp(enc, 0);
            if plan.cpu.is_none() {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("shadow volume extrusion"),
                    timestamp_writes: None,
                });
                pass.set_bind_group(0, &sc.bind_groups[l], &[]);
                pass.set_pipeline(&self.reset);
                pass.dispatch_workgroups(1, 1, 1);
                if sc.mesh.triangle_count() > 0 {
                    pass.set_pipeline(&self.extrude);
                    pass.dispatch_workgroups(sc.groups.0, sc.groups.1, 1);
                }
            }
            stamp(enc, 1);
            {
                let mut pass = stencil_pass(
                    enc,
                    "shadow volume stencil",
                    &ctx.visibility_layers[l],
                    ctx.depth_stencil,
                    plan.stencil_start,
                );
                pass.set_bind_group(0, ctx.frame_bind_group, &[]);
                pass.set_pipeline(if plan.zfail { &self.zfail } else { &self.zpass });
                pass.set_stencil_reference(0);
                self.draw_volumes(&mut pass, sc, plan);
                pass.set_pipeline(&self.apply);
                pass.set_stencil_reference(0);
                pass.draw(0..3, 0..1);
            }
            stamp(enc, 2);
            if let Some(o) = &self.overdraw
                && self.debug
            {
                let clear = (l == 0).then_some(wgpu::Color::TRANSPARENT);
                let mut pass = crate::renderer::colour_pass(enc, "volume overdraw", &o.view, clear);
                pass.set_bind_group(0, ctx.frame_bind_group, &[]);
                pass.set_pipeline(&self.overdraw_pipeline);
                self.draw_volumes(&mut pass, sc, plan);
            }
        }
        if let Some(t) = &self.timestamps {
            t.resolve(enc, 3 * self.plans.len() as u32);
        }
    }

    fn overlay(
        &self,
        ctx: &FrameContext,
        enc: &mut wgpu::CommandEncoder,
        color: &wgpu::TextureView,
    ) {
        let Some(o) = &self.overdraw else {
            return;
        };
        if !self.debug || self.plans.is_empty() {
            return;
        }
        let mut pass = crate::renderer::colour_pass(enc, "volume heat map", color, None);
        pass.set_pipeline(&self.heat);
        pass.set_bind_group(0, ctx.frame_bind_group, &[]);
        pass.set_bind_group(1, &o.bind_group, &[]);
        pass.draw(0..3, 0..1);
    }

    fn stages(&self, gpu: &Gpu) -> Result<Vec<StageTime>, RenderError> {
        let ms = match &self.timestamps {
            Some(t) => Some(t.read_ms(gpu, 3 * self.plans.len() as u32)?),
            None => None,
        };
        let at = |i: usize| ms.as_ref().and_then(|m| m.get(i).copied());
        let mut out = Vec::new();
        for (l, plan) in self.plans.iter().enumerate() {
            let method = if plan.zfail { "z-fail" } else { "z-pass" };
            match plan.cpu_ms {
                Some(cpu) => out.push(StageTime {
                    name: format!("light {l}: silhouettes + extrusion (cpu)"),
                    gpu_ms: None,
                    cpu_ms: Some(cpu),
                }),
                None => out.push(StageTime {
                    name: format!("light {l}: extrusion (gpu compute)"),
                    gpu_ms: at(3 * l),
                    cpu_ms: None,
                }),
            }
            out.push(StageTime {
                name: format!("light {l}: stencil pass ({method})"),
                gpu_ms: at(3 * l + 1),
                cpu_ms: None,
            });
        }
        Ok(out)
    }
}
