//! `single-sample`: single-sample soft shadows (Brabec & Seidel 2002; TECHNIQUES.md §5). One
//! depth map plus an object-ID map from the light's centre; per pixel the hard test, then a
//! search outwards (rings of taps, within pcss's blocker-search region) for the nearest texel
//! across the hard shadow's edge: a blocker of another object if the receiver is lit (outer
//! penumbra), a texel that does not block if it is in shadow (inner penumbra). The penumbra's
//! half-width comes from the blocker's depth by similar triangles; visibility ramps linearly
//! from 0.5 at the hard edge. Models umbra, inner and outer penumbra, plausibly: the nearest
//! edge is not always the one whose penumbra reaches the receiver (the report's teaching view
//! shows it), and a receiver's own object never shadows it in the outer penumbra (the ids).
//! Uses the light's `radius` (point, spot) or `angular_radius_deg` (sun), as pcss does.

use glam::Vec4;

use super::map_family::{
    MapAccess, MapDebug, MapParams, MapTechnique, Member, STRUCTS, shaders_of, source,
};
use crate::error::RenderError;
use crate::frame::FrameLayouts;
use crate::gpu::Gpu;
use crate::params::{ParamSet, ParamSpec, Params};
use crate::technique::{
    Reference, Scored, TeachingView, Technique, TechniqueInfo, ViewSection, ViewSet,
};

crate::choice! {
    /// single-sample's debug views.
    pub enum Debug {
        /// None.
        None = "none",
        /// The depth map in a corner.
        ShadowMap = "shadow-map",
        /// Each penumbra pixel tinted by the object whose shadow edge the search found.
        Blockers = "blockers",
    }
}

crate::param_set! {
    /// single-sample's parameters.
    pub struct SingleSampleParams {
        @base map: MapParams {};
        debug: Debug = "none", Choice, "shadow-map: the depth map in a corner; blockers: tint each penumbra pixel by the object whose shadow edge the search found";
        rings: u32 = "12", Int(1, 64), "rings of the search for the nearest edge, out to pcss's blocker-search radius";
        samples: u32 = "24", Int(4, 128), "taps on the outermost ring (inner rings have proportionally fewer)";
        max_radius: f32 = "48", Float(1.0, 256.0), "largest search radius, texels";
    }
}

/// Its declarations.
pub const PARAMS: &[ParamSpec] = SingleSampleParams::SPECS;

/// `single-sample`'s registry entry: plausible soft shadows, scored against the area
/// reference.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "single-sample",
    description: "single-sample soft shadows: one depth and object-ID map, the distance to the nearest shadow edge sets the penumbra (soft, plausible)",
    reference: Reference::Area,
    scored: Scored::Surfaces,
    samples_choose_reference: false,
    zone_note: None,
    params: PARAMS,
    create,
    shaders,
    structs: STRUCTS,
    views: &[TeachingView {
        slug: "nearest-edge",
        caption: "debug=blockers: each pixel tinted by the object whose shadow edge the search found. Where a high occluder's wide penumbra meets a low one's shadow (the torus's ring around the sphere's), the colour switches at once: the nearest edge wins and cuts the wide penumbra short, whichever edge really covers the light",
        section: ViewSection::Inside,
        from_tuned: false,
        scene: None,
        sets: &[ViewSet::Value("debug=blockers")],
    }],
};

const OWN: &str = include_str!("../shaders/shadow_map/single_sample.wgsl");

fn shaders() -> Vec<(&'static str, String)> {
    shaders_of("single_sample", OWN)
}

fn member(params: &Params) -> Result<Member, RenderError> {
    let p = SingleSampleParams::from_params(params)?;
    Ok(Member {
        map: p.map,
        module_src: source(OWN),
        filter: Box::new(move |light| {
            let size = super::map_family::search_extent(light);
            Vec4::new(p.rings as f32, p.samples as f32, size, p.max_radius)
        }),
        access: MapAccess::DepthsAndIds,
        projection: super::map_family::fit::Projection::Fitted,
        // The filter's own tint: 2 (single_sample.wgsl's nearest-edge colours).
        debug: match p.debug {
            Debug::None => MapDebug::None,
            Debug::ShadowMap => MapDebug::ShadowMap,
            Debug::Blockers => MapDebug::Tint(2.0),
        },
        denoise: 0,
        scored_against: crate::technique::Reference::Area,
    })
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    MapTechnique::create(gpu, layouts, params, member)
}
