//! The hard shadow volumes of every light, as `shadow-volumes` and `soft-shadow-volumes` both
//! draw them: the scene's adjacency (built once per scene generation), the volumes built per
//! light on the GPU (the extrusion compute pass) or the CPU ([`super::geometry::extrude_cpu_cast`]),
//! and their draw calls. Which triangles cast is chosen per light and object (`cast` bits,
//! `crate::silhouette::CAST_*`).

use super::ExtrudeParamsGpu;
use super::geometry::{Nudge, extrude_cpu_cast};
use super::pipelines::{OVERDRAW_FORMAT, Pipelines};
use crate::error::RenderError;
use crate::frame::{FrameContext, FrameLayouts, group};
use crate::gpu::Gpu;
use crate::pass::{GrowBuffer, UniformRing, colour_pass, read_back_target};
use crate::silhouette::LightSource;
use crate::silhouette::gpu::{AdjacencyGpu, WORKGROUP};

/// Worst case per triangle: three side quads, and both caps.
const MAX_SIDE_VERTICES: u64 = 18;
const MAX_CAP_VERTICES: u64 = 6;
const VEC4: u64 = 16;

/// What the extrusion appends to on the GPU path.
struct GpuVolumes {
    sides: wgpu::Buffer,
    caps: wgpu::Buffer,
    counts: wgpu::Buffer,
}

/// One light's volumes as the CPU path uploaded them.
#[derive(Default)]
struct CpuVolumes {
    sides: Option<GrowBuffer>,
    caps: Option<GrowBuffer>,
    side_vertices: u32,
    cap_vertices: u32,
}

/// Every light's hard volumes: their pipelines, the scene's adjacency on the GPU, the per-light
/// extrusion parameters and cast bits, and what the extrusion wrote (GPU) or the CPU uploaded.
pub struct HardVolumes {
    /// Whether the volumes are built by the compute pass (`extrusion=gpu`) or on the CPU.
    pub gpu_extrusion: bool,
    /// The pipelines, shared with the technique's own passes.
    pub p: Pipelines,
    params: UniformRing<ExtrudeParamsGpu>,
    adjacency: Option<AdjacencyGpu>,
    gpu: Option<GpuVolumes>,
    /// Per light and object, the cast bits (u32 each).
    cast: Option<GrowBuffer>,
    /// Group 0 of the extrusion (rebuilt when a buffer under it is new).
    bind_group: Option<wgpu::BindGroup>,
    /// Group 2 of the facet passes: the same parameters, read for their light.
    light_bind_group: Option<wgpu::BindGroup>,
    cpu: Vec<CpuVolumes>,
}

/// The per-light inputs of [`HardVolumes::prepare`].
pub struct LightVolume {
    /// The light the volumes are cast from (a point or a direction).
    pub source: LightSource,
    /// Per object: which triangles cast.
    pub cast: Vec<u8>,
}

impl HardVolumes {
    /// The pipelines and an empty uniform ring; nothing per scene or light until
    /// [`HardVolumes::prepare_scene`] and [`HardVolumes::prepare`].
    pub fn new(gpu: &Gpu, layouts: &FrameLayouts, gpu_extrusion: bool) -> HardVolumes {
        HardVolumes {
            gpu_extrusion,
            p: Pipelines::new(gpu, layouts),
            params: UniformRing::new(gpu, "extrusion params", 1),
            adjacency: None,
            gpu: None,
            cast: None,
            bind_group: None,
            light_bind_group: None,
            cpu: Vec::new(),
        }
    }

    /// Group 2 of the facet passes (`Pipelines::facet`, `apply_add`) for light `l`: the bind
    /// group and its dynamic offset; None before [`HardVolumes::prepare`].
    pub fn light_binding(&self, l: usize) -> Option<(&wgpu::BindGroup, u32)> {
        self.light_bind_group
            .as_ref()
            .map(|bg| (bg, self.params.offset(l)))
    }

    /// An error naming the feature when the adapter cannot draw volumes reaching infinity.
    pub fn check_gpu(gpu: &Gpu, technique: &str) -> Result<(), RenderError> {
        if gpu.unclipped_depth {
            return Ok(());
        }
        Err(RenderError::Gpu(format!(
            "{technique} needs the DEPTH_CLIP_CONTROL feature (unclipped depth, for volumes reaching infinity), which {} does not offer",
            gpu.summary.name
        )))
    }

    /// The scene's adjacency, once [`HardVolumes::prepare_scene`] built it.
    pub fn adjacency(&self) -> Option<&AdjacencyGpu> {
        self.adjacency.as_ref()
    }

    /// Builds the adjacency (and the GPU path's buffers) when the scene generation changed.
    pub fn prepare_scene(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        if self
            .adjacency
            .as_ref()
            .is_some_and(|a| a.generation == ctx.scene.generation)
        {
            return Ok(());
        }
        let adjacency = AdjacencyGpu::build(ctx.gpu, ctx.scene, &self.p.adjacency_layout)?;
        self.gpu = if self.gpu_extrusion {
            Some(gpu_volumes(ctx.gpu, adjacency.triangle_count())?)
        } else {
            None
        };
        self.adjacency = Some(adjacency);
        self.bind_group = None;
        Ok(())
    }

    /// The nudge of the near caps for this frame's camera.
    pub fn nudge(ctx: &FrameContext) -> Nudge {
        let bounds = &ctx.scene.bounds_ws;
        Nudge::for_camera(
            ctx.camera.position_ws,
            ctx.camera.clip_planes(bounds).0,
            bounds.extent().length(),
        )
    }

    /// The per-light, per-object cast bits as [`HardVolumes::prepare`] uploaded them (light
    /// `l`'s at `l × objects`), for passes that follow the same casting rule.
    pub fn cast_bits(&self) -> Option<&wgpu::Buffer> {
        self.cast.as_ref().map(|c| &c.buffer)
    }

    /// Per light: the extrusion's parameters and cast bits uploaded (GPU path), or the
    /// volumes built and uploaded (CPU path, timed as a CPU stage). Returns whether the
    /// cast-bits buffer is new (bind groups over it must be made again).
    pub fn prepare(&mut self, ctx: &FrameContext, lights: &[LightVolume]) -> bool {
        let Some(adj) = &self.adjacency else {
            return false;
        };
        let gpu = ctx.gpu;
        let nudge = Self::nudge(ctx);
        let objects = adj.mesh.objects.len().max(1);
        let mut uniforms = Vec::with_capacity(lights.len());
        let mut bits = vec![0u32; objects * lights.len().max(1)];
        self.cpu.resize_with(lights.len(), Default::default);
        for (l, light) in lights.iter().enumerate() {
            for (o, c) in light.cast.iter().enumerate().take(objects) {
                bits[l * objects + o] = *c as u32;
            }
            uniforms.push(ExtrudeParamsGpu {
                light: light.source.to_vec4().to_array(),
                eye: nudge.eye.extend(nudge.min).to_array(),
                nudge_per_dist2: nudge.per_dist2,
                triangle_count: adj.triangle_count(),
                row_threads: adj.groups.0 * WORKGROUP,
                cast_offset: (l * objects) as u32,
            });
            if !self.gpu_extrusion {
                let e = ctx
                    .profiler
                    .time_cpu(format!("light {l}: silhouettes + extrusion (cpu)"), || {
                        extrude_cpu_cast(&adj.mesh, light.source, &nudge, &light.cast)
                    });
                let c = &mut self.cpu[l];
                let usage = wgpu::BufferUsages::VERTEX;
                GrowBuffer::write(&mut c.sides, gpu, "cpu volume sides", usage, &e.sides);
                GrowBuffer::write(&mut c.caps, gpu, "cpu volume caps", usage, &e.caps);
                (c.side_vertices, c.cap_vertices) = (e.sides.len() as u32, e.caps.len() as u32);
            }
        }
        let grew = self.params.write(gpu, &uniforms);
        if grew || self.light_bind_group.is_none() {
            self.light_bind_group = Some(gpu.bind_group(
                "shadow-volumes light",
                &self.p.light_layout,
                &[self.params.binding()],
            ));
        }
        let st = wgpu::BufferUsages::STORAGE;
        let new_cast = GrowBuffer::write(&mut self.cast, gpu, "volume cast bits", st, &bits);
        if let (Some(v), Some(cast)) = (&self.gpu, &self.cast)
            && (grew || new_cast || self.bind_group.is_none())
        {
            self.bind_group = Some(gpu.bind_group(
                "extrusion",
                &self.p.extrude_layout,
                &[
                    self.params.binding(),
                    v.sides.as_entire_binding(),
                    v.caps.as_entire_binding(),
                    v.counts.as_entire_binding(),
                    cast.buffer.as_entire_binding(),
                ],
            ));
        }
        new_cast
    }

    /// The GPU path's extrusion of light `l` (nothing on the CPU path), timed.
    pub fn record_extrusion(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder, l: usize) {
        let (Some(adj), Some(bg)) = (&self.adjacency, &self.bind_group) else {
            return;
        };
        if self.gpu.is_none() {
            return;
        }
        let s = ctx
            .profiler
            .begin(enc, format!("light {l}: extrusion (gpu compute)"));
        let pipelines = (&self.p.reset, &self.p.extrude);
        adj.dispatch(
            enc,
            "shadow volume extrusion",
            (bg, self.params.offset(l)),
            pipelines,
        );
        ctx.profiler.end(enc, s);
    }

    /// Draws light `l`'s volumes (sides, then caps) with the pass's pipeline.
    pub fn draw<'a>(&'a self, pass: &mut wgpu::RenderPass<'a>, l: usize) {
        match (&self.gpu, self.cpu.get(l)) {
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
}

/// Side and cap buffers sized for the worst case (every edge a silhouette), and the draw
/// counts; an error naming the limit when they cannot be that large.
fn gpu_volumes(gpu: &Gpu, triangles: u32) -> Result<GpuVolumes, RenderError> {
    let tris = triangles.max(1) as u64;
    let side_bytes = tris * MAX_SIDE_VERTICES * VEC4;
    check_storage_size(
        gpu,
        "shadow-volumes",
        "volume",
        triangles,
        side_bytes,
        "extrusion=cpu needs none",
    )?;
    let st = wgpu::BufferUsages::STORAGE;
    let out = |label: &str, size: u64, usage| {
        gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage: st | usage,
            mapped_at_creation: false,
        })
    };
    Ok(GpuVolumes {
        sides: out("volume sides", side_bytes, wgpu::BufferUsages::VERTEX),
        caps: out(
            "volume caps",
            tris * MAX_CAP_VERTICES * VEC4,
            wgpu::BufferUsages::VERTEX,
        ),
        counts: out("volume draw counts", 32, wgpu::BufferUsages::INDIRECT),
    })
}

/// An error naming the limit when a storage buffer of `bytes` cannot be made, ending with
/// `hint` (what to use instead).
pub fn check_storage_size(
    gpu: &Gpu,
    technique: &str,
    what: &str,
    triangles: u32,
    bytes: u64,
    hint: &str,
) -> Result<(), RenderError> {
    let limits = gpu.device.limits();
    for (name, limit) in [
        (
            "max_storage_buffer_binding_size",
            limits.max_storage_buffer_binding_size,
        ),
        ("max_buffer_size", limits.max_buffer_size),
    ] {
        if bytes > limit {
            return Err(RenderError::Input(format!(
                "{technique}: {triangles} triangles need a {:.0} MB {what} buffer, above this GPU's {name} ({:.0} MB); {hint}",
                bytes as f64 / 1e6,
                limit as f64 / 1e6
            )));
        }
    }
    Ok(())
}

/// The overdraw debug views' target (`debug=volumes`, `debug=wedges`): faces counted into it
/// additively, then shown over the image as a heat map. Kept while the image size stays.
pub struct Overdraw {
    size: (u32, u32),
    /// The target the overdraw pass renders into ([`OVERDRAW_FORMAT`]).
    pub view: wgpu::TextureView,
    bind_group: wgpu::BindGroup,
}

impl Overdraw {
    /// Makes the target when there is none of this size.
    pub fn ensure(slot: &mut Option<Overdraw>, gpu: &Gpu, p: &Pipelines, size: (u32, u32)) {
        if slot.as_ref().is_some_and(|o| o.size == size) {
            return;
        }
        let tex = read_back_target(gpu, "overdraw", size, 1, OVERDRAW_FORMAT);
        let view = tex.create_view(&Default::default());
        let bind_group = gpu.bind_group(
            "overdraw",
            &p.heat_layout,
            &[wgpu::BindingResource::TextureView(&view)],
        );
        *slot = Some(Overdraw {
            size,
            view,
            bind_group,
        });
    }

    /// The counts as a heat map over the lit image.
    pub fn draw_heat(
        &self,
        ctx: &FrameContext,
        enc: &mut wgpu::CommandEncoder,
        color: &wgpu::TextureView,
        p: &Pipelines,
    ) {
        let mut pass = colour_pass(enc, "overdraw heat map", color, None);
        pass.set_pipeline(&p.heat);
        pass.set_bind_group(group::FRAME, ctx.bindings.frame, &[]);
        pass.set_bind_group(1, &self.bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
