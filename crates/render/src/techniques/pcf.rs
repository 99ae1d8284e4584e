//! `pcf`: percentage-closer filtering (Reeves, Salesin and Cook 1987; TECHNIQUES.md §5): `samples`
//! comparisons within `radius` texels of the lookup, visibility = lit / n. The comparison
//! results are averaged, never the depths. Patterns: a grid, a Poisson disk rotated per pixel by
//! interleaved gradient noise, or the sampler's own 2×2 bilinear comparison (`hardware`).
//! A soft technique, but a fake one: its penumbra has the same width in the map everywhere,
//! whatever the distance between occluder and receiver. Models both inner and outer penumbra
//! (about the hard edge), umbra elsewhere.

use glam::Vec4;

use super::map_family::{
    COMMON_PARAMS, MapAccess, MapTechnique, Member, STRUCTS, shaders_of, source,
};
use crate::error::RenderError;
use crate::frame::FrameLayouts;
use crate::gpu::Gpu;
use crate::params::{ParamKind, ParamSpec, Params};
use crate::technique::{Reference, Scored, Technique, TechniqueInfo};

pub const PARAMS: &[ParamSpec] = &[
    COMMON_PARAMS[0],
    COMMON_PARAMS[1],
    COMMON_PARAMS[2],
    COMMON_PARAMS[3],
    COMMON_PARAMS[4],
    COMMON_PARAMS[5],
    COMMON_PARAMS[6],
    ParamSpec {
        name: "samples",
        kind: ParamKind::Int { min: 1, max: 64 },
        default: "16",
        help: "comparison taps per pixel (grid: rounded to a square)",
    },
    ParamSpec {
        name: "radius",
        kind: ParamKind::Float {
            min: 0.0,
            max: 64.0,
        },
        default: "2",
        help: "kernel radius in shadow-map texels",
    },
    ParamSpec {
        name: "pattern",
        kind: ParamKind::Choice(&["poisson", "grid", "hardware"]),
        default: "poisson",
        help: "tap pattern: rotated Poisson disk, regular grid, or the hardware 2x2 comparison filter",
    },
];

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
    views: &[],
};

const OWN: &str = include_str!("../shaders/shadow_map/pcf.wgsl");

fn shaders() -> Vec<(&'static str, String)> {
    shaders_of("pcf", OWN)
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    let access = if params.choice("pattern") == "hardware" {
        MapAccess::CompareBilinear
    } else {
        MapAccess::Compare
    };
    MapTechnique::create(
        gpu,
        layouts,
        params,
        Member {
            module_src: &source(OWN),
            filter: |p, _| {
                let pattern = match p.choice("pattern") {
                    "grid" => 0.0,
                    "poisson" => 1.0,
                    _ => 2.0,
                };
                Vec4::new(p.int("samples") as f32, p.float("radius"), pattern, 0.0)
            },
            access,
            projection: super::map_family::fit::Projection::Fitted,
            scored_against: crate::technique::Reference::Area,
        },
    )
}
