//! `pcf`: percentage-closer filtering (Reeves, Salesin and Cook 1987; TECHNIQUES.md §5): `samples`
//! comparisons within `radius` texels of the lookup, visibility = lit / n. The comparison
//! results are averaged, never the depths. Patterns: a grid, a Poisson disk rotated per pixel by
//! interleaved gradient noise, or the sampler's own 2×2 bilinear comparison (`hardware`).
//! A soft technique, but a fake one: its penumbra has the same width in the map everywhere,
//! whatever the distance between occluder and receiver. Models both inner and outer penumbra
//! (about the hard edge), umbra elsewhere.

use glam::Vec4;

use super::map_family::{MapAccess, MapParams, MapTechnique, Member, STRUCTS, shaders_of, source};
use super::shadow_map::Debug;
use crate::error::RenderError;
use crate::frame::FrameLayouts;
use crate::gpu::Gpu;
use crate::params::{ParamSet, ParamSpec, Params};
use crate::technique::{Reference, Scored, Technique, TechniqueInfo};

crate::choice! {
    /// pcf's tap patterns.
    pub enum Pattern {
        /// A Poisson disk rotated per pixel.
        Poisson = "poisson",
        /// A regular grid.
        Grid = "grid",
        /// The sampler's own 2x2 bilinear comparison.
        Hardware = "hardware",
    }
}

crate::param_set! {
    /// pcf's parameters.
    pub struct PcfParams {
        @base map: MapParams { bias = "0.5", slope_bias = "0.5", normal_offset = "0.25" };
        debug: Debug = "none", Choice, "shadow-map: show the first light's depth maps (all faces or cascades) in a corner of the image";
        samples: u32 = "16", Int(1, 64), "comparison taps per pixel (grid: rounded to a square)";
        radius: f32 = "2", Float(0.0, 64.0), "kernel radius in shadow-map texels";
        pattern: Pattern = "poisson", Choice, "tap pattern: rotated Poisson disk, regular grid, or the hardware 2x2 comparison filter";
    }
}

/// Its declarations.
pub const PARAMS: &[ParamSpec] = PcfParams::SPECS;

/// `pcf`'s registry entry: a fixed-width soft filter, scored against the area reference.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "pcf",
    description: "percentage-closer filtering: n depth comparisons around the lookup, averaged (soft, fixed width)",
    reference: Reference::Area,
    scored: Scored::Surfaces,
    samples_choose_reference: false,
    zone_note: None,
    params: PARAMS,
    create,
    shaders,
    structs: STRUCTS,
    views: &super::map_family::CONTACT_VIEWS,
};

const OWN: &str = include_str!("../shaders/shadow_map/pcf.wgsl");

fn shaders() -> Vec<(&'static str, String)> {
    shaders_of("pcf", OWN)
}

fn member(params: &Params) -> Result<Member, RenderError> {
    let p = PcfParams::from_params(params)?;
    let pattern = match p.pattern {
        Pattern::Grid => 0.0,
        Pattern::Poisson => 1.0,
        Pattern::Hardware => 2.0,
    };
    let kernel = Vec4::new(p.samples as f32, p.radius, pattern, 0.0);
    Ok(Member {
        map: p.map,
        module_src: source(OWN),
        filter: Box::new(move |_| kernel),
        access: if p.pattern == Pattern::Hardware {
            MapAccess::CompareBilinear
        } else {
            MapAccess::Compare
        },
        projection: super::map_family::fit::Projection::Fitted,
        debug: p.debug.map_debug(),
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
