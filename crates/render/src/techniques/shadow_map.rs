//! `shadow-map`: the classic two-pass shadow map (Williams 1978; TECHNIQUES.md §2): one depth
//! comparison with the nearest texel, a hard shadow. The biases and the depth pass are the
//! family's (`map_family`): zero `bias`, `slope_bias` and `normal_offset` to see acne; raise
//! `bias` to see peter-panning (the thin pole's shadow leaves it).

use glam::Vec4;

use super::map_family::{
    BIAS_ARTIFACTS, MapAccess, MapDebug, MapParams, MapTechnique, Member, STRUCTS, shaders_of,
    source,
};
use crate::error::RenderError;
use crate::frame::FrameLayouts;
use crate::gpu::Gpu;
use crate::params::{ParamSet, ParamSpec, Params};
use crate::technique::{Reference, Scored, Technique, TechniqueInfo};

crate::choice! {
    /// shadow-map's debug views.
    pub enum Debug {
        /// None.
        None = "none",
        /// The first light's depth maps in a corner.
        ShadowMap = "shadow-map",
    }
}

impl Debug {
    /// The family's view of it.
    pub fn map_debug(self) -> MapDebug {
        match self {
            Debug::None => MapDebug::None,
            Debug::ShadowMap => MapDebug::ShadowMap,
        }
    }
}

crate::param_set! {
    /// shadow-map's parameters: the family's, and its debug view.
    pub struct ShadowMapParams {
        @base map: MapParams {};
        debug: Debug = "none", Choice, "shadow-map: show the first light's depth maps (all faces or cascades) in a corner of the image";
    }
}

/// Its declarations.
pub const PARAMS: &[ParamSpec] = ShadowMapParams::SPECS;

/// `shadow-map`'s registry entry (the default technique): hard, scored against the hard
/// reference, with the bias artifacts as teaching views.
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

fn member(params: &Params) -> Result<Member, RenderError> {
    let p = ShadowMapParams::from_params(params)?;
    Ok(Member {
        map: p.map,
        module_src: source(OWN),
        filter: Box::new(|_| Vec4::ZERO),
        access: MapAccess::Compare,
        projection: super::map_family::fit::Projection::Fitted,
        debug: p.debug.map_debug(),
        denoise: 0,
        scored_against: crate::technique::Reference::Hard,
    })
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    MapTechnique::create(gpu, layouts, params, member)
}
