//! `soft-shadow-volumes`: penumbra wedges (TECHNIQUES.md §5; Assarsson & Akenine-Möller 2003,
//! and the analytic coverage of their Graphics Hardware 2003 paper).
//!
//! Per light:
//! 1. the hard shadow volume from the light's centre (`shadow-volumes`' code,
//!    [`HardVolumes`]) counts into the camera's stencil how many silhouette loops hide the
//!    centre, H;
//! 2. one **wedge** per silhouette edge of the same volumes (front and back planes through the
//!    edge tangent to the emitter, a plane at each end; `crate::wedges`), built on the GPU from
//!    the adjacency (a compute pass, `extrusion=gpu`) or on the CPU (`extrusion=cpu`, the
//!    reference, [`crate::wedges::build_wedges`]);
//! 3. each wedge's hull is rasterised (front faces against the scene's depth; a wedge holding
//!    the camera as a full-screen triangle) and, for the G-buffer point p of every covered pixel,
//!    the edge is projected from p onto the emitter (a disc seen from p: the sphere's, or the
//!    sun's) and its signed part of the disc, in closed form, is added to a per-pixel sum in
//!    **fixed-point integer atomics** (2⁻²⁰ of the emitter). Why not float blending: the only
//!    float target both backends blend is Rgba16Float (11 bits, and GL renders no R32Float),
//!    and integer sums are exact and independent of the order fragments arrive in;
//! 4. a full-screen resolve writes V = 1 − clamp(H + Σ, 0, 1), H the stencil count (the loops
//!    hiding the centre, told apart up to 4 by stencil tests): every loop's coverage summed.
//!
//! Umbra, inner and outer penumbra. The method's own errors: one silhouette, the centre's;
//! overlapping penumbrae of different loops are summed rather than united (too dark). Open
//! objects cast from one side only
//! ([`crate::silhouette::AdjacencyMesh::one_sided_cast`]): the hard volumes' rule (every
//! triangle of an open object casts) would count such an outline twice. Lights without extent
//! get the hard shadow. The cast bits are the hard volumes' own buffer
//! ([`HardVolumes::cast_bits`]): the wedges follow the same casting triangles.

mod pipelines;

use bytemuck::{Pod, Zeroable};

use crate::error::RenderError;
use crate::frame::{FrameContext, FrameLayouts, group};
use crate::gpu::Gpu;
use crate::params::{ParamSet, ParamSpec, Params};
use crate::pass::{GrowBuffer, UniformRing, colour_pass, render_pass};
use crate::shared::SharedStruct;
use crate::silhouette::LightSource;
use crate::silhouette::gpu::{WORKGROUP, adjacency_source};
use crate::technique::{
    Reference, Scored, TeachingView, Technique, TechniqueInfo, ViewSection, ViewSet,
};
use crate::techniques::shadow_volumes::geometry::{near_clip_may_be_shadowed, near_rectangle};
use crate::techniques::shadow_volumes::volumes::{
    HardVolumes, LightVolume, Overdraw, check_storage_size,
};
use crate::wedges::{WEDGE_STRUCT, WedgeGpu, WedgeLight, build_wedges};
use pipelines::Pipelines;

crate::choice! {
    /// `extrusion` of SoftShadowVolumesParams.
    pub enum SoftShadowVolumesExtrusion {
        /// `gpu`.
        Gpu = "gpu",
        /// `cpu`.
        Cpu = "cpu",
    }
}

crate::choice! {
    /// `debug` of SoftShadowVolumesParams.
    pub enum SoftShadowVolumesDebug {
        /// `none`.
        None = "none",
        /// `wedges`.
        Wedges = "wedges",
    }
}

crate::param_set! {
    /// The technique's parameters.
    pub struct SoftShadowVolumesParams {
        extrusion: SoftShadowVolumesExtrusion = "gpu", Choice, "where the hard volumes and the wedges are built: compute shaders over triangle adjacency, or the CPU reference";
        debug: SoftShadowVolumesDebug = "none", Choice, "wedges: the wedges' overdraw over the image as a heat map (blue 1 layer ... red 16 and more)";
    }
}

/// Its declarations.
pub const PARAMS: &[ParamSpec] = SoftShadowVolumesParams::SPECS;

/// `soft-shadow-volumes`' registry entry: scored against the area reference, with the wedges'
/// overdraw and the method's two known artifacts (one silhouette, summed penumbrae) as
/// teaching views.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "soft-shadow-volumes",
    description: "penumbra wedges on the silhouette edges of the hard volumes, each adding or taking its closed-form part of the emitter in fixed-point atomics: umbra, inner and outer penumbra",
    reference: Reference::Area,
    scored: Scored::Surfaces,
    samples_choose_reference: false,
    zone_note: None,
    params: PARAMS,
    create,
    shaders,
    structs: &[WEDGE_PARAMS_STRUCT, WEDGE_STRUCT],
    views: &[
        TeachingView {
            slug: "wedge-overdraw",
            caption: "soft-shadow-volumes with debug=wedges: how many wedge faces cover each pixel (blue 1, red 16 and more); every covered surface point computes its edge's coverage",
            section: ViewSection::Inside,
            from_tuned: false,
            scene: None,
            sets: &[ViewSet::Value("debug=wedges")],
        },
        TeachingView {
            slug: "one-silhouette",
            caption: "one silhouette for the whole light, the centre's: a wide light right over a tall pillar sees only its top from the centre, so the long shadows its sides cast round the pillar's foot from the rest of the light are missing (too light there)",
            section: ViewSection::Artifact,
            from_tuned: false,
            scene: Some("wide-light"),
            sets: &[],
        },
        TeachingView {
            slug: "summed-penumbrae",
            caption: "penumbrae summed, not united: two slats half over each other hide the same part of the light from the ground beside their shadows, and the method counts it twice (too dark there)",
            section: ViewSection::Artifact,
            from_tuned: false,
            scene: Some("overlap"),
            sets: &[],
        },
    ],
};

const WEDGE: &str = include_str!("../../shaders/soft_shadow_volumes/wedge.wgsl");
const BUILD: &str = include_str!("../../shaders/soft_shadow_volumes/build.wgsl");
const COVERAGE: &str = include_str!("../../shaders/soft_shadow_volumes/coverage.wgsl");

fn build_source() -> String {
    crate::shaders::compose(&[&adjacency_source(1), WEDGE, BUILD])
}

fn coverage_source() -> String {
    crate::shaders::compose(&[
        crate::shaders::VIEW,
        crate::shaders::FRAME_GROUP,
        crate::shaders::GBUFFER_READ,
        &crate::shaders::facet(0, 2),
        WEDGE,
        COVERAGE,
    ])
}

fn shaders() -> Vec<(&'static str, String)> {
    vec![
        ("wedge build", build_source()),
        ("wedge coverage", coverage_source()),
    ]
}

/// Matches `WedgeParams` in `wedge.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct WedgeParamsGpu {
    /// The light: its position (w = 1) or the direction its light travels (w = 0).
    pub light: [f32; 4],
    /// The camera's position (xyz); w the emitter's radius (point, spot; world units) or
    /// angular radius (sun; radians).
    pub eye: [f32; 4],
    /// Triangles of the scene's adjacency mesh, one build invocation each.
    pub triangle_count: u32,
    /// Invocations per row of the dispatch grid (x groups × 64).
    pub row_threads: u32,
    /// Where this light's per-object `cast` bits start (light index × objects).
    pub cast_offset: u32,
    /// Padding to 16 bytes; 0.
    pub _pad: u32,
}

/// [`WedgeParamsGpu`]'s layout, checked against `WedgeParams` in `wedge.wgsl`.
pub const WEDGE_PARAMS_STRUCT: SharedStruct = crate::shared::shared_struct!(WedgeParamsGpu as "WedgeParams" {
    light, eye, triangle_count, row_threads, cast_offset, _pad
});

/// Stencil counts the resolve tells apart (0 ... 3); 4 and more resolve as 4.
const RESOLVED_COUNTS: u32 = 4;

const WEDGE_BYTES: u64 = size_of::<WedgeGpu>() as u64;

/// One set of wedge buffers: the GPU path's (shared by the lights, rebuilt per light in order)
/// or one light's on the CPU path.
#[derive(Default)]
struct WedgeSet {
    wedges: Option<GrowBuffer>,
    counts: Option<GrowBuffer>,
    inside: Option<GrowBuffer>,
}

/// The per-frame bind groups, made again only when a buffer under them is new.
struct Groups {
    build: Option<wgpu::BindGroup>,
    coverage: Vec<wgpu::BindGroup>,
}

/// What a light's camera passes draw from.
struct Draw<'a> {
    l: usize,
    counts: &'a wgpu::Buffer,
    group: &'a wgpu::BindGroup,
}

struct LightPlan {
    zfail: bool,
    /// Has an extent: wedges to build.
    soft: bool,
}

/// The technique: the hard volumes (the umbra) and per light the wedges on their silhouette
/// edges, whose coverage is added up per pixel.
struct SoftShadowVolumes {
    debug: bool,
    volumes: HardVolumes,
    p: Pipelines,
    params: UniformRing<WedgeParamsGpu>,
    sets: Vec<WedgeSet>,
    /// The scene generation the GPU path's set was sized for.
    sized_for: Option<u64>,
    coverage: Option<GrowBuffer>,
    groups: Option<Groups>,
    plans: Vec<LightPlan>,
    overdraw: Option<Overdraw>,
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    HardVolumes::check_gpu(gpu, INFO.name)?;
    let own = SoftShadowVolumesParams::from_params(params)?;
    let volumes = HardVolumes::new(
        gpu,
        layouts,
        own.extrusion == SoftShadowVolumesExtrusion::Gpu,
    );
    let p = Pipelines::new(gpu, layouts, &volumes.p.adjacency_layout);
    Ok(Box::new(SoftShadowVolumes {
        debug: own.debug == SoftShadowVolumesDebug::Wedges,
        volumes,
        p,
        params: UniformRing::new(gpu, "wedge params", 1),
        sets: Vec::new(),
        sized_for: None,
        coverage: None,
        groups: None,
        plans: Vec::new(),
        overdraw: None,
    }))
}

impl SoftShadowVolumes {
    /// The GPU path's buffers, sized for the worst case (every edge of every triangle a
    /// silhouette) once per scene generation. Returns whether they are new.
    fn size_gpu_set(
        &mut self,
        gpu: &Gpu,
        generation: u64,
        triangles: u32,
    ) -> Result<bool, RenderError> {
        if self.sized_for == Some(generation) {
            return Ok(false);
        }
        let edges = 3 * triangles.max(1) as u64;
        check_storage_size(
            gpu,
            "soft-shadow-volumes",
            "wedge",
            triangles,
            edges * WEDGE_BYTES,
            "extrusion=cpu needs none",
        )?;
        let st = wgpu::BufferUsages::STORAGE;
        let indirect = st | wgpu::BufferUsages::INDIRECT;
        let set = WedgeSet {
            wedges: Some(GrowBuffer::new(gpu, "wedges", st, edges * WEDGE_BYTES)),
            inside: Some(GrowBuffer::new(
                gpu,
                "wedges holding the camera",
                st,
                edges * 4,
            )),
            counts: Some(GrowBuffer::new(gpu, "wedge draw counts", indirect, 32)),
        };
        self.sets = vec![set];
        self.sized_for = Some(generation);
        Ok(true)
    }

    /// The CPU path: light `l`'s wedges (built by [`build_wedges`]) uploaded into its own set.
    fn upload_cpu_wedges(
        &mut self,
        gpu: &Gpu,
        l: usize,
        wedges: &[WedgeGpu],
        inside: &[u32],
    ) -> bool {
        self.sets
            .resize_with(self.sets.len().max(l + 1), Default::default);
        let set = &mut self.sets[l];
        let st = wgpu::BufferUsages::STORAGE;
        let counts = [
            18 * wedges.len() as u32,
            1,
            0,
            0,
            3,
            inside.len() as u32,
            0,
            0,
        ];
        let mut grew = GrowBuffer::write(&mut set.wedges, gpu, "cpu wedges", st, wedges);
        grew |= GrowBuffer::write(
            &mut set.inside,
            gpu,
            "cpu wedges holding the camera",
            st,
            inside,
        );
        grew |= GrowBuffer::write(
            &mut set.counts,
            gpu,
            "cpu wedge draw counts",
            st | wgpu::BufferUsages::INDIRECT,
            &counts,
        );
        grew
    }

    fn make_groups(&self, gpu: &Gpu) -> Option<Groups> {
        let (cast, coverage) = (self.volumes.cast_bits()?, self.coverage.as_ref()?);
        let mut coverage_groups = Vec::new();
        for set in &self.sets {
            let (w, i) = (set.wedges.as_ref()?, set.inside.as_ref()?);
            coverage_groups.push(gpu.bind_group(
                "wedge coverage",
                &self.p.coverage_layout,
                &[
                    self.params.binding(),
                    w.buffer.as_entire_binding(),
                    i.buffer.as_entire_binding(),
                    coverage.buffer.as_entire_binding(),
                ],
            ));
        }
        let build = match (self.volumes.gpu_extrusion, self.sets.first()) {
            (true, Some(set)) => Some(gpu.bind_group(
                "wedge build",
                &self.p.build_layout,
                &[
                    self.params.binding(),
                    set.wedges.as_ref()?.buffer.as_entire_binding(),
                    set.counts.as_ref()?.buffer.as_entire_binding(),
                    set.inside.as_ref()?.buffer.as_entire_binding(),
                    cast.as_entire_binding(),
                ],
            )),
            _ => None,
        };
        Some(Groups {
            build,
            coverage: coverage_groups,
        })
    }

    /// The GPU path's wedge build for light `l` (the silhouette search is part of it).
    fn record_build(
        &self,
        ctx: &FrameContext,
        enc: &mut wgpu::CommandEncoder,
        l: usize,
        build: &wgpu::BindGroup,
    ) {
        let Some(adj) = self.volumes.adjacency() else {
            return;
        };
        let s = ctx.profiler.begin(
            enc,
            format!("light {l}: silhouettes + wedges (gpu compute)"),
        );
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("wedge build"),
                timestamp_writes: None,
            });
            pass.set_bind_group(0, build, &[self.params.offset(l)]);
            pass.set_bind_group(1, &adj.bind_group, &[]);
            pass.set_pipeline(&self.p.reset);
            pass.dispatch_workgroups(1, 1, 1);
            if adj.triangle_count() > 0 {
                pass.set_pipeline(&self.p.build);
                pass.dispatch_workgroups(adj.groups.0, adj.groups.1, 1);
            }
        }
        ctx.profiler.end(enc, s);
    }

    /// The wedges' hulls (and the full-screen triangles of those holding the camera) against
    /// the scene's depth, summing each edge's coverage.
    fn record_coverage(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder, d: &Draw) {
        let s = ctx
            .profiler
            .begin(enc, format!("light {}: wedge coverage", d.l));
        {
            let ds = Some(keep_depth_stencil(ctx.depth_stencil));
            let mut pass = render_pass(enc, "wedge coverage", &[], ds);
            self.bind_camera(ctx, &mut pass, d);
            pass.set_pipeline(&self.p.hull);
            pass.draw_indirect(d.counts, 0);
            pass.set_pipeline(&self.p.inside);
            pass.draw_indirect(d.counts, 16);
        }
        ctx.profiler.end(enc, s);
    }

    /// V = 1 − clamp(H + Σ, 0, 1) into the light's layer, once per stencil count H.
    fn record_resolve(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder, d: &Draw) {
        let s = ctx.profiler.begin(enc, format!("light {}: resolve", d.l));
        {
            let colour = [crate::pass::colour_attachment(ctx.layer(d.l), None)];
            let ds = Some(keep_depth_stencil(ctx.depth_stencil));
            let mut pass = render_pass(enc, "soft shadow volumes resolve", &colour, ds);
            self.bind_camera(ctx, &mut pass, d);
            pass.set_pipeline(&self.p.resolve_equal);
            for k in 0..RESOLVED_COUNTS {
                pass.set_stencil_reference(k);
                pass.draw(0..3, k..k + 1);
            }
            pass.set_pipeline(&self.p.resolve_more);
            pass.set_stencil_reference(RESOLVED_COUNTS);
            pass.draw(0..3, RESOLVED_COUNTS..RESOLVED_COUNTS + 1);
        }
        ctx.profiler.end(enc, s);
    }

    /// `debug=wedges`: every hull face counted into the overdraw target.
    fn record_overdraw(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder, d: &Draw) {
        let Some(o) = self.overdraw.as_ref().filter(|_| self.debug) else {
            return;
        };
        let clear = (d.l == 0).then_some(wgpu::Color::TRANSPARENT);
        let mut pass = colour_pass(enc, "wedge overdraw", &o.view, clear);
        self.bind_camera(ctx, &mut pass, d);
        pass.set_pipeline(&self.p.overdraw);
        pass.draw_indirect(d.counts, 0);
    }

    fn bind_camera(&self, ctx: &FrameContext, pass: &mut wgpu::RenderPass, d: &Draw) {
        pass.set_bind_group(group::FRAME, ctx.bindings.frame, &[]);
        pass.set_bind_group(group::GBUFFER, ctx.bindings.gbuffer, &[]);
        pass.set_bind_group(2, d.group, &[self.params.offset(d.l)]);
    }

    /// The set light `l` draws from.
    fn set_of(&self, l: usize) -> usize {
        if self.volumes.gpu_extrusion { 0 } else { l }
    }
}

impl Technique for SoftShadowVolumes {
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        let gpu = ctx.gpu;
        self.volumes.prepare_scene(ctx)?;
        let Some(adj) = self.volumes.adjacency() else {
            return Ok(());
        };
        let mesh = &adj.mesh;
        let (triangles, groups, generation) = (adj.triangle_count(), adj.groups, adj.generation);
        let eye = ctx.camera.position_ws;
        let near = near_rectangle((ctx.view.proj * ctx.view.view).inverse());
        // The hard volumes lay the cast bits out per light, `objects` apart.
        let objects = mesh.objects.len().max(1);
        let cpu = !self.volumes.gpu_extrusion;
        let (mut lights, mut uniforms, mut plans, mut built) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for (l, light) in ctx.lights.iter().enumerate() {
            let source = LightSource::of(light);
            let wl = WedgeLight::of(light);
            let cast = mesh.one_sided_cast(source);
            uniforms.push(WedgeParamsGpu {
                light: source.to_vec4().to_array(),
                eye: eye.extend(wl.map_or(0.0, |w| w.size())).to_array(),
                triangle_count: triangles,
                row_threads: groups.0 * WORKGROUP,
                cast_offset: (l * objects) as u32,
                _pad: 0,
            });
            if cpu {
                built.push(match wl {
                    Some(wl) => ctx
                        .profiler
                        .time_cpu(format!("light {l}: silhouettes + wedges (cpu)"), || {
                            build_wedges(mesh, wl, &cast, eye)
                        }),
                    None => (Vec::new(), Vec::new()),
                });
            }
            plans.push(LightPlan {
                zfail: near_clip_may_be_shadowed(mesh, source, eye, near),
                soft: wl.is_some(),
            });
            lights.push(LightVolume { source, cast });
        }
        self.plans = plans;
        let mut dirty = self.groups.is_none();
        if !cpu {
            dirty |= self.size_gpu_set(gpu, generation, triangles)?;
        }
        for (l, (wedges, inside)) in built.iter().enumerate() {
            dirty |= self.upload_cpu_wedges(gpu, l, wedges, inside);
        }
        dirty |= self.volumes.prepare(ctx, &lights);
        dirty |= self.params.write(gpu, &uniforms);
        let bytes = 4 * (ctx.view.width * ctx.view.height) as u64;
        if self
            .coverage
            .as_ref()
            .is_none_or(|c| c.buffer.size() < bytes)
        {
            let st = wgpu::BufferUsages::STORAGE;
            self.coverage = Some(GrowBuffer::new(gpu, "wedge coverage sums", st, bytes));
            dirty = true;
        }
        if dirty {
            self.groups = self.make_groups(gpu);
        }
        if self.debug {
            let size = (ctx.view.width, ctx.view.height);
            Overdraw::ensure(&mut self.overdraw, gpu, &self.volumes.p, size);
        }
        Ok(())
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        let (Some(g), Some(cov)) = (&self.groups, &self.coverage) else {
            return;
        };
        let prof = ctx.profiler;
        let hard = &self.volumes.p;
        for (l, plan) in self.plans.iter().enumerate() {
            let set = &self.sets[self.set_of(l)];
            let (Some(counts), Some(coverage_bg)) = (&set.counts, g.coverage.get(self.set_of(l)))
            else {
                continue;
            };
            self.volumes.record_extrusion(ctx, enc, l);
            if let Some(build) = &g.build
                && plan.soft
            {
                self.record_build(ctx, enc, l, build);
            }
            enc.clear_buffer(&cov.buffer, 0, None);
            let method = if plan.zfail { "z-fail" } else { "z-pass" };
            let s = prof.begin(enc, format!("light {l}: hard volume stencil ({method})"));
            {
                let mut pass = crate::pass::stencil_pass(
                    enc,
                    "soft shadow volumes: hard volume",
                    ctx.layer(l),
                    ctx.depth_stencil,
                    0,
                );
                pass.set_bind_group(group::FRAME, ctx.bindings.frame, &[]);
                pass.set_pipeline(if plan.zfail { &hard.zfail } else { &hard.zpass });
                pass.set_stencil_reference(0);
                self.volumes.draw(&mut pass, l);
            }
            prof.end(enc, s);
            let draw = Draw {
                l,
                counts: &counts.buffer,
                group: coverage_bg,
            };
            if plan.soft {
                self.record_coverage(ctx, enc, &draw);
            }
            self.record_resolve(ctx, enc, &draw);
            if plan.soft {
                self.record_overdraw(ctx, enc, &draw);
            }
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
        o.draw_heat(ctx, enc, color, &self.volumes.p);
    }
}

/// The camera's depth-stencil as it is (the scene's depth, the hard volume's stencil).
fn keep_depth_stencil(view: &wgpu::TextureView) -> wgpu::RenderPassDepthStencilAttachment<'_> {
    wgpu::RenderPassDepthStencilAttachment {
        view,
        depth_ops: Some(wgpu::Operations {
            load: wgpu::LoadOp::Load,
            store: wgpu::StoreOp::Store,
        }),
        stencil_ops: Some(wgpu::Operations {
            load: wgpu::LoadOp::Load,
            store: wgpu::StoreOp::Store,
        }),
    }
}
