//! `shadow-volumes`: exact hard shadows by stencil counting (TECHNIQUES.md §3; Crow 1977,
//! Heidmann 1991, Everitt & Kilgard 2002 for z-fail and the infinite far plane).
//!
//! Per light: the volumes of the casting triangles' silhouettes are built (`extrusion=gpu`: a
//! compute shader over the scene's adjacency (`crate::silhouette`), appending side quads and
//! caps to vertex buffers drawn with `draw_indirect`; `extrusion=cpu`:
//! [`geometry::extrude_cpu`], the reference), then drawn into the camera's stencil buffer
//! against the scene's depth, both faces in one pass (two-sided stencil, wrapping increments):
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
//!
//! The adjacency and the volume buffers are built once per scene generation; per frame only
//! the per-light parameters (and, on the CPU path, the volumes) are uploaded.

pub mod geometry;
mod pipelines;

use bytemuck::{Pod, Zeroable};

use crate::error::RenderError;
use crate::frame::{FrameContext, FrameLayouts};
use crate::gpu::Gpu;
use crate::params::{ParamKind, ParamSpec, Params};
use crate::pass::{UniformRing, colour_pass, read_back_target, stencil_pass};
use crate::shared::SharedStruct;
use crate::silhouette::LightSource;
use crate::silhouette::gpu::{AdjacencyGpu, WORKGROUP, adjacency_source};
use crate::technique::{
    Reference, Scored, TeachingView, Technique, TechniqueInfo, ViewSection, ViewSet,
};
use geometry::{Nudge, camera_count, extrude_cpu, near_clip_may_be_shadowed, near_rectangle};
use pipelines::{OVERDRAW_FORMAT, Pipelines};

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
    reference: Reference::Hard,
    scored: Scored::Surfaces,
    params: PARAMS,
    create,
    shaders,
    structs: &[EXTRUDE_PARAMS_STRUCT],
    views: &[TeachingView {
        slug: "volume-overdraw",
        caption: "shadow-volumes with debug=volumes: how many volume faces cover each pixel (blue 1, red 16 and more)",
        section: ViewSection::Inside,
        from_tuned: false,
        sets: &[ViewSet::Value("debug=volumes")],
    }],
};

const EXTRUDE: &str = include_str!("../../shaders/shadow_volumes/extrude.wgsl");
const STENCIL: &str = include_str!("../../shaders/shadow_volumes/stencil.wgsl");

fn extrude_source() -> String {
    crate::shaders::compose(&[&adjacency_source(1), EXTRUDE])
}

fn stencil_source() -> String {
    crate::shaders::compose(&[crate::shaders::VIEW, STENCIL])
}

fn shaders() -> Vec<(&'static str, String)> {
    vec![("extrude", extrude_source()), ("stencil", stencil_source())]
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

pub const EXTRUDE_PARAMS_STRUCT: SharedStruct = crate::shared::shared_struct!(ExtrudeParamsGpu as "ExtrudeParams" {
    light, eye, nudge_per_dist2, triangle_count, row_threads, _pad
});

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

/// The scene's adjacency for one scene generation, and what the GPU path appends to.
struct Volumes {
    adjacency: AdjacencyGpu,
    /// `extrusion=gpu` only: the CPU path uploads its own volumes.
    gpu: Option<GpuVolumes>,
}

struct GpuVolumes {
    sides: wgpu::Buffer,
    caps: wgpu::Buffer,
    counts: wgpu::Buffer,
    /// Group 0 of the extrusion, over `params` (rebuilt when the ring grows).
    bind_group: wgpu::BindGroup,
}

/// A vertex buffer kept between frames, grown (a new allocation) only when too small.
struct GrowBuffer {
    buffer: wgpu::Buffer,
    capacity: u64,
}

impl GrowBuffer {
    fn write(slot: &mut Option<GrowBuffer>, gpu: &Gpu, data: &[[f32; 4]]) {
        let bytes = (data.len().max(3) as u64) * VEC4;
        if slot.as_ref().is_none_or(|b| b.capacity < bytes) {
            let capacity = bytes.next_power_of_two();
            *slot = Some(GrowBuffer {
                buffer: gpu.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("cpu volumes"),
                    size: capacity,
                    usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                }),
                capacity,
            });
        }
        if let Some(b) = slot
            && !data.is_empty()
        {
            gpu.queue
                .write_buffer(&b.buffer, 0, bytemuck::cast_slice(data));
        }
    }
}

/// One light's volumes as the CPU path uploaded them.
#[derive(Default)]
struct CpuVolumes {
    sides: Option<GrowBuffer>,
    caps: Option<GrowBuffer>,
    side_vertices: u32,
    cap_vertices: u32,
}

/// One light's plan for this frame.
struct LightPlan {
    zfail: bool,
    stencil_start: u32,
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
    p: Pipelines,
    params: UniformRing<ExtrudeParamsGpu>,
    volumes: Option<Volumes>,
    cpu: Vec<CpuVolumes>,
    plans: Vec<LightPlan>,
    overdraw: Option<Overdraw>,
    /// The last prepare's context accumulated (count lit, add).
    accumulating: bool,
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
    let method = match params.choice("method") {
        "zpass" => Method::ZPass,
        "zfail" => Method::ZFail,
        _ => Method::Auto,
    };
    Ok(Box::new(ShadowVolumes {
        method,
        gpu_extrusion: params.choice("extrusion") == "gpu",
        use_camera_count: params.choice("camera_count") == "on",
        debug: params.choice("debug") == "volumes",
        p: Pipelines::new(gpu, layouts),
        params: UniformRing::new(gpu, "extrusion params", 1),
        volumes: None,
        cpu: Vec::new(),
        plans: Vec::new(),
        overdraw: None,
        accumulating: false,
    }))
}

impl ShadowVolumes {
    /// The adjacency, and for the GPU path the buffers the extrusion appends to.
    fn build_volumes(&self, ctx: &FrameContext) -> Result<Volumes, RenderError> {
        let adjacency = AdjacencyGpu::build(ctx.gpu, ctx.scene, &self.p.adjacency_layout)?;
        let gpu = if self.gpu_extrusion {
            Some(self.gpu_volumes(ctx.gpu, adjacency.triangle_count())?)
        } else {
            None
        };
        Ok(Volumes { adjacency, gpu })
    }

    /// Side and cap buffers sized for the worst case (every edge a silhouette), and the draw
    /// counts; an error naming the limit when they cannot be that large.
    fn gpu_volumes(&self, gpu: &Gpu, triangles: u32) -> Result<GpuVolumes, RenderError> {
        let tris = triangles.max(1) as u64;
        let limits = gpu.device.limits();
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
                    "shadow-volumes: {triangles} triangles need a {:.0} MB volume buffer, above this GPU's {what} ({:.0} MB); extrusion=cpu needs none",
                    side_bytes as f64 / 1e6,
                    limit as f64 / 1e6
                )));
            }
        }
        let st = wgpu::BufferUsages::STORAGE;
        let out = |label: &str, size: u64, usage| {
            gpu.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: st | usage,
                mapped_at_creation: false,
            })
        };
        let sides = out("volume sides", side_bytes, wgpu::BufferUsages::VERTEX);
        let caps = out(
            "volume caps",
            tris * MAX_CAP_VERTICES * VEC4,
            wgpu::BufferUsages::VERTEX,
        );
        let counts = out("volume draw counts", 32, wgpu::BufferUsages::INDIRECT);
        let bind_group = self.extrude_bind_group(gpu, &sides, &caps, &counts);
        Ok(GpuVolumes {
            sides,
            caps,
            counts,
            bind_group,
        })
    }

    fn extrude_bind_group(
        &self,
        gpu: &Gpu,
        sides: &wgpu::Buffer,
        caps: &wgpu::Buffer,
        counts: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        gpu.bind_group(
            "extrusion",
            &self.p.extrude_layout,
            &[
                self.params.binding(),
                sides.as_entire_binding(),
                caps.as_entire_binding(),
                counts.as_entire_binding(),
            ],
        )
    }

    fn draw_volumes<'a>(&'a self, pass: &mut wgpu::RenderPass<'a>, l: usize) {
        match (
            self.volumes.as_ref().and_then(|v| v.gpu.as_ref()),
            self.cpu.get(l),
        ) {
            (Some(v), _) => {
                pass.set_vertex_buffer(0, v.sides.slice(..));
                pass.draw_indirect(&v.counts, 0);
                pass.set_vertex_buffer(0, v.caps.slice(..));
                pass.draw_indirect(&v.counts, 16);
            }
            (None, Some(c)) => {
                if let (Some(s), Some(k)) = (&c.sides, &c.caps) {
                    pass.set_vertex_buffer(0, s.buffer.slice(..));
                    pass.draw(0..c.side_vertices, 0..1);
                    pass.set_vertex_buffer(0, k.buffer.slice(..));
                    pass.draw(0..c.cap_vertices, 0..1);
                }
            }
            _ => {}
        }
    }

    /// `debug=volumes`: the overdraw target, kept while the image size stays.
    fn prepare_overdraw(&mut self, gpu: &Gpu, size: (u32, u32)) {
        if !self.debug || self.overdraw.as_ref().is_some_and(|o| o.size == size) {
            return;
        }
        let tex = read_back_target(gpu, "volume overdraw", size, 1, OVERDRAW_FORMAT);
        let view = tex.create_view(&Default::default());
        let bind_group = gpu.bind_group(
            "volume overdraw",
            &self.p.heat_layout,
            &[wgpu::BindingResource::TextureView(&view)],
        );
        self.overdraw = Some(Overdraw {
            size,
            view,
            bind_group,
        });
    }
}

impl Technique for ShadowVolumes {
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        let gpu = ctx.gpu;
        if self
            .volumes
            .as_ref()
            .is_none_or(|v| v.adjacency.generation != ctx.scene.generation)
        {
            self.volumes = Some(self.build_volumes(ctx)?);
        }
        let Some(v) = &self.volumes else {
            return Ok(());
        };
        let eye = ctx.camera.position_ws;
        let near = near_rectangle((ctx.view.proj * ctx.view.view).inverse());
        let bounds = &ctx.scene.bounds_ws;
        let nudge = Nudge::for_camera(
            eye,
            ctx.camera.clip_planes(bounds).0,
            bounds.extent().length(),
        );
        let lights = ctx.lights;
        self.accumulating = ctx.accumulate;
        let mesh = &v.adjacency.mesh;
        let mut uniforms = Vec::with_capacity(lights.len());
        self.plans.clear();
        self.cpu.resize_with(lights.len(), Default::default);
        for (l, light) in lights.iter().enumerate() {
            let src = LightSource::of(light);
            let zfail = match self.method {
                Method::ZFail => true,
                Method::ZPass => false,
                Method::Auto => near_clip_may_be_shadowed(mesh, src, eye, near),
            };
            // z-fail counts behind the surface and needs no start value; auto chooses z-pass
            // only where no volume can contain the camera.
            let stencil_start = if self.method == Method::ZPass && self.use_camera_count {
                camera_count(mesh, src, eye) & 0xff
            } else {
                0
            };
            uniforms.push(ExtrudeParamsGpu {
                light: src.to_vec4().to_array(),
                eye: nudge.eye.extend(nudge.min).to_array(),
                nudge_per_dist2: nudge.per_dist2,
                triangle_count: v.adjacency.triangle_count(),
                row_threads: v.adjacency.groups.0 * WORKGROUP,
                _pad: 0,
            });
            if !self.gpu_extrusion {
                let e = ctx
                    .profiler
                    .time_cpu(format!("light {l}: silhouettes + extrusion (cpu)"), || {
                        extrude_cpu(mesh, src, &nudge)
                    });
                let c = &mut self.cpu[l];
                GrowBuffer::write(&mut c.sides, gpu, &e.sides);
                GrowBuffer::write(&mut c.caps, gpu, &e.caps);
                (c.side_vertices, c.cap_vertices) = (e.sides.len() as u32, e.caps.len() as u32);
            }
            self.plans.push(LightPlan {
                zfail,
                stencil_start,
            });
        }
        if self.params.write(gpu, &uniforms)
            && let Some(v) = self.volumes.as_ref().and_then(|v| v.gpu.as_ref())
        {
            let bg = self.extrude_bind_group(gpu, &v.sides, &v.caps, &v.counts);
            if let Some(v) = self.volumes.as_mut().and_then(|v| v.gpu.as_mut()) {
                v.bind_group = bg;
            }
        }
        self.prepare_overdraw(gpu, (ctx.view.width, ctx.view.height));
        Ok(())
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        let Some(v) = &self.volumes else {
            return;
        };
        let prof = ctx.profiler;
        for (l, plan) in self.plans.iter().enumerate() {
            if let Some(g) = &v.gpu {
                let s = prof.begin(enc, format!("light {l}: extrusion (gpu compute)"));
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("shadow volume extrusion"),
                    timestamp_writes: None,
                });
                pass.set_bind_group(0, &g.bind_group, &[self.params.offset(l)]);
                pass.set_bind_group(1, &v.adjacency.bind_group, &[]);
                pass.set_pipeline(&self.p.reset);
                pass.dispatch_workgroups(1, 1, 1);
                if v.adjacency.triangle_count() > 0 {
                    pass.set_pipeline(&self.p.extrude);
                    pass.dispatch_workgroups(v.adjacency.groups.0, v.adjacency.groups.1, 1);
                }
                drop(pass);
                prof.end(enc, s);
            }
            let method = if plan.zfail { "z-fail" } else { "z-pass" };
            let s = prof.begin(enc, format!("light {l}: stencil pass ({method})"));
            {
                let mut pass = stencil_pass(
                    enc,
                    "shadow volume stencil",
                    ctx.layer(l),
                    ctx.depth_stencil,
                    plan.stencil_start,
                );
                pass.set_bind_group(0, ctx.frame_bind_group, &[]);
                pass.set_pipeline(if plan.zfail {
                    &self.p.zfail
                } else {
                    &self.p.zpass
                });
                pass.set_stencil_reference(0);
                self.draw_volumes(&mut pass, l);
                pass.set_pipeline(if self.accumulating {
                    &self.p.apply_add
                } else {
                    &self.p.apply
                });
                pass.set_stencil_reference(0);
                pass.draw(0..3, 0..1);
            }
            prof.end(enc, s);
            if let Some(o) = &self.overdraw
                && self.debug
            {
                let clear = (l == 0).then_some(wgpu::Color::TRANSPARENT);
                let mut pass = colour_pass(enc, "volume overdraw", &o.view, clear);
                pass.set_bind_group(0, ctx.frame_bind_group, &[]);
                pass.set_pipeline(&self.p.overdraw);
                self.draw_volumes(&mut pass, l);
            }
        }
    }

    fn accumulates(&self) -> bool {
        true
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
        let mut pass = colour_pass(enc, "volume heat map", color, None);
        pass.set_pipeline(&self.p.heat);
        pass.set_bind_group(0, ctx.frame_bind_group, &[]);
        pass.set_bind_group(1, &o.bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
