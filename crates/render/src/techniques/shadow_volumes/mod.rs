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
pub mod pipelines;
pub mod volumes;

use bytemuck::{Pod, Zeroable};

use crate::error::RenderError;
use crate::frame::{FrameContext, FrameLayouts, group};
use crate::gpu::Gpu;
use crate::params::{ParamSet, ParamSpec, Params};
use crate::pass::{colour_pass, stencil_pass};
use crate::shared::SharedStruct;
use crate::silhouette::LightSource;
use crate::silhouette::gpu::adjacency_source;
use crate::technique::{
    Reference, Scored, TeachingView, Technique, TechniqueInfo, ViewSection, ViewSet,
};
use geometry::{camera_count_cast, near_clip_may_be_shadowed, near_rectangle};
use volumes::{HardVolumes, LightVolume, Overdraw};

crate::choice! {
    /// `method` of ShadowVolumesParams.
    pub enum ShadowVolumesMethod {
        /// `auto`.
        Auto = "auto",
        /// `zpass`.
        Zpass = "zpass",
        /// `zfail`.
        Zfail = "zfail",
    }
}

crate::choice! {
    /// `extrusion` of ShadowVolumesParams.
    pub enum ShadowVolumesExtrusion {
        /// `gpu`.
        Gpu = "gpu",
        /// `cpu`.
        Cpu = "cpu",
    }
}

crate::choice! {
    /// `camera_count` of ShadowVolumesParams.
    pub enum ShadowVolumesCameraCount {
        /// `on`.
        On = "on",
        /// `off`.
        Off = "off",
    }
}

crate::choice! {
    /// `debug` of ShadowVolumesParams.
    pub enum ShadowVolumesDebug {
        /// `none`.
        None = "none",
        /// `volumes`.
        Volumes = "volumes",
    }
}

crate::param_set! {
    /// The technique's parameters.
    pub struct ShadowVolumesParams {
        method: ShadowVolumesMethod = "auto", Choice, "stencil counting: z-pass (in front of the surface), z-fail (behind it, with caps), or auto per light";
        extrusion: ShadowVolumesExtrusion = "gpu", Choice, "where the volumes are built: a compute shader over triangle adjacency, or the CPU reference";
        camera_count: ShadowVolumesCameraCount = "on", Choice, "z-pass: start the stencil at the number of volumes containing the camera (off shows why it is needed)";
        debug: ShadowVolumesDebug = "none", Choice, "volumes: the volumes' overdraw over the image as a heat map (blue 1 layer ... red 16 and more)";
    }
}

/// Its declarations.
pub const PARAMS: &[ParamSpec] = ShadowVolumesParams::SPECS;

/// `shadow-volumes`' registry entry: exact hard shadows, scored against the hard reference,
/// with the volumes' overdraw as its teaching view.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "shadow-volumes",
    description: "exact hard shadows by stencil counting: silhouettes from half-edge adjacency extruded to infinity on the GPU (compute) or CPU; z-pass, z-fail, auto",
    reference: Reference::Hard,
    scored: Scored::Surfaces,
    samples_choose_reference: false,
    zone_note: None,
    params: PARAMS,
    create,
    shaders,
    structs: &[EXTRUDE_PARAMS_STRUCT],
    views: &[TeachingView {
        slug: "volume-overdraw",
        caption: "shadow-volumes with debug=volumes: how many volume faces cover each pixel (blue 1, red 16 and more)",
        section: ViewSection::Inside,
        from_tuned: false,
        scene: None,
        sets: &[ViewSet::Value("debug=volumes")],
    }],
};

const EXTRUDE: &str = include_str!("../../shaders/shadow_volumes/extrude.wgsl");
const STENCIL: &str = include_str!("../../shaders/shadow_volumes/stencil.wgsl");
const FACET_SHADOW: &str = include_str!("../../shaders/shadow_volumes/facet_shadow.wgsl");

fn extrude_source() -> String {
    crate::shaders::compose(&[&adjacency_source(1), EXTRUDE])
}

fn stencil_source() -> String {
    crate::shaders::compose(&[crate::shaders::VIEW, crate::shaders::FRAME_GROUP, STENCIL])
}

/// The facet's own shadow (`facet_shadow.wgsl`): full-screen passes over the G-buffer.
fn facet_shadow_source() -> String {
    crate::shaders::compose(&[
        &crate::shaders::fullscreen(&crate::shaders::facet(0, 2)),
        crate::shaders::FRAME_GROUP,
        FACET_SHADOW,
    ])
}

fn shaders() -> Vec<(&'static str, String)> {
    vec![
        ("extrude", extrude_source()),
        ("stencil", stencil_source()),
        ("facet shadow", facet_shadow_source()),
    ]
}

/// Matches `ExtrudeParams` in `extrude.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct ExtrudeParamsGpu {
    /// The light: its position (w = 1) or the direction its light travels (w = 0).
    pub light: [f32; 4],
    /// The camera's position (xyz) and [`Nudge::min`](geometry::Nudge::min) (w, world units).
    pub eye: [f32; 4],
    /// [`Nudge::per_dist2`](geometry::Nudge::per_dist2): nudge per squared distance to the
    /// camera.
    pub nudge_per_dist2: f32,
    /// Triangles of the scene's adjacency mesh, one invocation each.
    pub triangle_count: u32,
    /// Invocations per row of the dispatch grid (x groups × 64).
    pub row_threads: u32,
    /// Where this light's per-object `cast` bits start (light index × objects).
    pub cast_offset: u32,
}

/// [`ExtrudeParamsGpu`]'s layout, checked against `ExtrudeParams` in `extrude.wgsl`.
pub const EXTRUDE_PARAMS_STRUCT: SharedStruct = crate::shared::shared_struct!(ExtrudeParamsGpu as "ExtrudeParams" {
    light, eye, nudge_per_dist2, triangle_count, row_threads, cast_offset
});

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Method {
    Auto,
    ZPass,
    ZFail,
}

/// One light's plan for this frame.
struct LightPlan {
    zfail: bool,
    stencil_start: u32,
}

/// The technique: the hard volumes, and per light the counting method and the camera's
/// starting count.
struct ShadowVolumes {
    method: Method,
    use_camera_count: bool,
    debug: bool,
    volumes: HardVolumes,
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
    HardVolumes::check_gpu(gpu, INFO.name)?;
    let p = ShadowVolumesParams::from_params(params)?;
    let method = match p.method {
        ShadowVolumesMethod::Zpass => Method::ZPass,
        ShadowVolumesMethod::Zfail => Method::ZFail,
        ShadowVolumesMethod::Auto => Method::Auto,
    };
    Ok(Box::new(ShadowVolumes {
        method,
        use_camera_count: p.camera_count == ShadowVolumesCameraCount::On,
        debug: p.debug == ShadowVolumesDebug::Volumes,
        volumes: HardVolumes::new(gpu, layouts, p.extrusion == ShadowVolumesExtrusion::Gpu),
        plans: Vec::new(),
        overdraw: None,
        accumulating: false,
    }))
}

impl Technique for ShadowVolumes {
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        self.volumes.prepare_scene(ctx)?;
        let Some(adj) = self.volumes.adjacency() else {
            return Ok(());
        };
        let mesh = &adj.mesh;
        let eye = ctx.camera.position_ws;
        let near = near_rectangle((ctx.view.proj * ctx.view.view).inverse());
        self.accumulating = ctx.accumulate;
        self.plans.clear();
        let mut lights = Vec::with_capacity(ctx.lights.len());
        for light in ctx.lights {
            let source = LightSource::of(light);
            let cast = mesh.volume_cast();
            let zfail = match self.method {
                Method::ZFail => true,
                Method::ZPass => false,
                Method::Auto => near_clip_may_be_shadowed(mesh, source, eye, near),
            };
            // z-fail counts behind the surface and needs no start value; auto chooses z-pass
            // only where no volume can contain the camera.
            let stencil_start = if self.method == Method::ZPass && self.use_camera_count {
                camera_count_cast(mesh, source, eye, &cast) & 0xff
            } else {
                0
            };
            self.plans.push(LightPlan {
                zfail,
                stencil_start,
            });
            lights.push(LightVolume { source, cast });
        }
        self.volumes.prepare(ctx, &lights);
        if self.debug {
            let size = (ctx.view.width, ctx.view.height);
            Overdraw::ensure(&mut self.overdraw, ctx.gpu, &self.volumes.p, size);
        }
        Ok(())
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        let prof = ctx.profiler;
        let p = &self.volumes.p;
        for (l, plan) in self.plans.iter().enumerate() {
            self.volumes.record_extrusion(ctx, enc, l);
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
                pass.set_bind_group(group::FRAME, ctx.bindings.frame, &[]);
                pass.set_pipeline(if plan.zfail { &p.zfail } else { &p.zpass });
                pass.set_stencil_reference(0);
                self.volumes.draw(&mut pass, l);
                pass.set_stencil_reference(0);
                if !self.accumulating {
                    pass.set_pipeline(&p.apply);
                    pass.draw(0..3, 0..1);
                }
                // The facet's own shadow (0 where it is turned away from the light), or the
                // lit samples counted where the facet faces the light.
                if let Some((light, offset)) = self.volumes.light_binding(l) {
                    pass.set_pipeline(if self.accumulating {
                        &p.apply_add
                    } else {
                        &p.facet
                    });
                    pass.set_bind_group(group::GBUFFER, ctx.bindings.gbuffer, &[]);
                    pass.set_bind_group(2, light, &[offset]);
                    pass.draw(0..3, 0..1);
                }
            }
            prof.end(enc, s);
            if let Some(o) = &self.overdraw
                && self.debug
            {
                let clear = (l == 0).then_some(wgpu::Color::TRANSPARENT);
                let mut pass = colour_pass(enc, "volume overdraw", &o.view, clear);
                pass.set_bind_group(group::FRAME, ctx.bindings.frame, &[]);
                pass.set_pipeline(&p.overdraw);
                self.volumes.draw(&mut pass, l);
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
        o.draw_heat(ctx, enc, color, &self.volumes.p);
    }
}
