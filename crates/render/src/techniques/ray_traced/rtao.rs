//! `rtao`: ambient occlusion by rays on the GPU, the reference's estimator (Zhukov obscurance:
//! the mean of ρ over `samples` stratified cosine-weighted directions, the scene's AO radius
//! and falloff) through the same BVH walk as `ray-traced`, into the ambient layer.

use super::{ACCUMULATE_PARAM, BACKEND_PARAM, DENOISE_PARAM, Mode, RtCore, shaders};
use crate::error::RenderError;
use crate::frame::{FrameContext, FrameLayouts};
use crate::gpu::Gpu;
use crate::params::{ParamKind, ParamSpec, Params};
use crate::technique::{Reference, Scored, Technique, TechniqueInfo};

pub const PARAMS: &[ParamSpec] = &[
    ParamSpec {
        name: "samples",
        kind: ParamKind::Int { min: 1, max: 4096 },
        default: "64",
        help: "cosine-weighted rays per pixel within the scene's AO radius",
    },
    DENOISE_PARAM,
    ACCUMULATE_PARAM,
    BACKEND_PARAM,
    super::super::vertex_ao::DEBUG_PARAM,
];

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

pub struct Rtao {
    core: RtCore,
    debug: Option<wgpu::RenderPipeline>,
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    Ok(Box::new(Rtao {
        core: RtCore::new(gpu, layouts, params, Mode::Ambient, INFO.name)?,
        debug: (params.choice("debug") == "ao")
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
