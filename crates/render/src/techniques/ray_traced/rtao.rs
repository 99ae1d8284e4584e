//! `rtao`: ambient occlusion by rays on the GPU, the reference's estimator (Zhukov obscurance:
//! the mean of ρ over `samples` stratified cosine-weighted directions, the scene's AO radius
//! and falloff) through the same BVH walk as `ray-traced`, into the ambient layer.

use super::{Mode, RtCore, RtSettings, RtShared, shaders};
use crate::error::RenderError;
use crate::frame::{FrameContext, FrameLayouts};
use crate::gpu::Gpu;
use crate::params::{ParamSet, ParamSpec, Params};
use crate::technique::{Reference, Scored, Technique, TechniqueInfo};
use crate::techniques::screen_ao::{AoDebug, ao_debug_help};

crate::param_set! {
    /// rtao's parameters.
    pub struct RtaoParams {
        @base rt: RtShared {};
        samples: u32 = "64", Int(1, 4096), "cosine-weighted rays per pixel within the scene's AO radius";
        debug: AoDebug = "none", Choice, ao_debug_help!();
    }
}

/// Its declarations.
pub const PARAMS: &[ParamSpec] = RtaoParams::SPECS;

/// `rtao`'s registry entry: the reference's own estimator on the GPU, scored against the AO
/// reference.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "rtao",
    description: "ray-traced AO on the GPU: the reference's obscurance estimator (cosine-weighted rays, the scene's radius and falloff) through the compute BVH walk",
    reference: Reference::Ao,
    scored: Scored::Surfaces,
    samples_choose_reference: false,
    zone_note: None,
    params: PARAMS,
    create,
    shaders: rtao_shaders,
    structs: &[super::RAY_TRACED_STRUCT, super::BVH_NODE_STRUCT],
    views: &[],
};

fn rtao_shaders() -> Vec<(&'static str, String)> {
    let mut v = shaders();
    v.push(("ao debug", super::super::screen_ao::debug_source()));
    v
}

/// `rtao`: the shared core tracing the ambient layer, and the `debug=ao` view.
pub struct Rtao {
    core: RtCore,
    debug: Option<wgpu::RenderPipeline>,
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    let p = RtaoParams::from_params(params)?;
    let settings = RtSettings::of(p.samples, &p.rt);
    Ok(Box::new(Rtao {
        core: RtCore::new(gpu, layouts, settings, Mode::Ambient, INFO.name)?,
        debug: (p.debug == AoDebug::Ao)
            .then(|| super::super::screen_ao::debug_pipeline(gpu, layouts)),
    }))
}

impl Technique for Rtao {
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        self.core.prepare(ctx)
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        self.core.record(ctx, enc, "rtao");
    }

    fn overlay(
        &self,
        ctx: &FrameContext,
        enc: &mut wgpu::CommandEncoder,
        color: &wgpu::TextureView,
    ) {
        if let Some(p) = &self.debug {
            super::super::screen_ao::draw_ao_debug(p, ctx, enc, color);
        }
    }

    fn notes(&self) -> Vec<String> {
        self.core.notes()
    }
}
