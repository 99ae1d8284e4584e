//! `cube-shadow-map`: omnidirectional shadows for point and spot lights (TECHNIQUES.md §2a):
//! six 90° faces around the light, rendered into the layers of one depth array, and a lookup
//! that picks the face by the major axis of the light-to-point direction, then compares depth
//! along that axis (a distance comparison). The faces are the same matrices in the depth pass
//! and in the lookup, so there are no cracks or doubled shadows along the cube's edges.
//!
//! Cost: one depth pass per face, but each face draws only the objects whose bounds reach into
//! its frustum (per-face culling; wgpu on GL has neither multiview nor geometry shaders for
//! layered rendering). A directional light gets the fitted orthographic map instead.
//! Hard; `filter=pcf` softens it with `samples` Poisson taps within `radius` texels.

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
    ParamSpec {
        name: "map_size",
        kind: ParamKind::Int {
            min: 16,
            max: 16384,
        },
        default: "1024",
        help: "width and height of each cube face in texels",
    },
    COMMON_PARAMS[1],
    COMMON_PARAMS[2],
    COMMON_PARAMS[3],
    COMMON_PARAMS[4],
    COMMON_PARAMS[5],
    COMMON_PARAMS[6],
    ParamSpec {
        name: "filter",
        kind: ParamKind::Choice(&["none", "pcf"]),
        default: "none",
        help: "none: one comparison (hard); pcf: Poisson taps within radius texels",
    },
    ParamSpec {
        name: "samples",
        kind: ParamKind::Int { min: 1, max: 64 },
        default: "16",
        help: "PCF taps (filter=pcf)",
    },
    ParamSpec {
        name: "radius",
        kind: ParamKind::Float {
            min: 0.0,
            max: 64.0,
        },
        default: "1.5",
        help: "PCF radius in texels (filter=pcf)",
    },
];

pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "cube-shadow-map",
    description: "cube shadow map: six 90-degree faces around each point light, seam-free lookup (hard)",
    reference: Reference::Hard,
    scored: Scored::Surfaces,
    samples_choose_reference: false,
    zone_note: None,
    params: PARAMS,
    create,
    shaders,
    structs: STRUCTS,
    views: &[],
};

// The filter is pcf's: one tap of radius 0 is the plain comparison.
const OWN: &str = include_str!("../shaders/shadow_map/pcf.wgsl");

fn shaders() -> Vec<(&'static str, String)> {
    shaders_of("cube_shadow_map", OWN)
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
            filter: |p, _| match p.choice("filter") {
                "pcf" => Vec4::new(p.int("samples") as f32, p.float("radius"), 1.0, 0.0),
                _ => Vec4::new(1.0, 0.0, 1.0, 0.0),
            },
            access: MapAccess::Compare,
            projection: super::map_family::fit::Projection::Cube,
            scored_against: crate::technique::Reference::Hard,
        },
    )
}
