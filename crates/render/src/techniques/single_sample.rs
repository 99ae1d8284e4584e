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
use penumbra_scene::LightKind;

use super::map_family::{
    COMMON_PARAMS, MapAccess, MapTechnique, Member, STRUCTS, shaders_of, source,
};
use crate::error::RenderError;
use crate::frame::FrameLayouts;
use crate::gpu::Gpu;
use crate::params::{ParamKind, ParamSpec, Params};
use crate::technique::{
    Reference, Scored, TeachingView, Technique, TechniqueInfo, ViewSection, ViewSet,
};

pub const PARAMS: &[ParamSpec] = &[
    COMMON_PARAMS[0],
    COMMON_PARAMS[1],
    COMMON_PARAMS[2],
    COMMON_PARAMS[3],
    COMMON_PARAMS[4],
    COMMON_PARAMS[5],
    ParamSpec {
        name: "debug",
        kind: ParamKind::Choice(&["none", "shadow-map", "blockers"]),
        default: "none",
        help: "shadow-map: the depth map in a corner; blockers: tint each penumbra pixel by the object whose shadow edge the search found",
    },
    ParamSpec {
        name: "rings",
        kind: ParamKind::Int { min: 1, max: 64 },
        default: "12",
        help: "rings of the search for the nearest edge, out to pcss's blocker-search radius",
    },
    ParamSpec {
        name: "samples",
        kind: ParamKind::Int { min: 4, max: 128 },
        default: "24",
        help: "taps on the outermost ring (inner rings have proportionally fewer)",
    },
    ParamSpec {
        name: "max_radius",
        kind: ParamKind::Float {
            min: 1.0,
            max: 256.0,
        },
        default: "48",
        help: "largest search radius, texels",
    },
];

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
            filter: |p, light| {
                let size = match light.kind {
                    LightKind::Directional => light.angular_radius_deg.to_radians().tan(),
                    _ => light.radius,
                };
                Vec4::new(
                    p.int("rings") as f32,
                    p.int("samples") as f32,
                    size,
                    p.float("max_radius"),
                )
            },
            access: MapAccess::DepthsAndIds,
            projection: super::map_family::fit::Projection::Fitted,
            scored_against: crate::technique::Reference::Area,
        },
    )
}
