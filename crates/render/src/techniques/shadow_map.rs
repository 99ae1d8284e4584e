//! `shadow-map`: the classic two-pass shadow map (Williams 1978; TECHNIQUES.md §2): one depth
//! comparison with the nearest texel, a hard shadow. The biases and the depth pass are the
//! family's (`map_family`): zero `bias`, `slope_bias` and `normal_offset` to see acne; raise
//! `bias` to see peter-panning (the thin pole's shadow leaves it).

use glam::Vec4;

use super::map_family::{
    BIAS_ARTIFACTS, COMMON_PARAMS, MapAccess, MapTechnique, Member, STRUCTS, shaders_of, source,
};
use crate::error::RenderError;
use crate::frame::FrameLayouts;
use crate::gpu::Gpu;
use crate::params::{ParamSpec, Params};
use crate::technique::{Reference, Scored, Technique, TechniqueInfo};

pub const PARAMS: &[ParamSpec] = &COMMON_PARAMS;

pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "shadow-map",
    description: "shadow map: depth from the light, one depth comparison per pixel (hard shadows)",
    reference: Reference::Hard,
    scored: Scored::Surfaces,
    samples_choose_reference: false,
    zone_note: None,
    params: PARAMS,
    create,
    shaders,
    structs: STRUCTS,
    views: BIAS_ARTIFACTS,
};

const OWN: &str = include_str!("../shaders/shadow_map/shadow_map.wgsl");

fn shaders() -> Vec<(&'static str, String)> {
    shaders_of("shadow_map", OWN)
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    MapTechnique::create(
        gpu,
        layouts,
        params,
        Member {
            module_src: &source(OWN),
            filter: |_, _| Vec4::ZERO,
            access: MapAccess::Compare,
            projection: super::map_family::fit::Projection::Fitted,
            scored_against: crate::technique::Reference::Hard,
        },
    )
}
