//! `pcss`: percentage-closer soft shadows (Fernando 2005; TECHNIQUES.md §5): a blocker search
//! over the part of the map through which the receiver sees the light, the penumbra width from
//! the light's size by similar triangles, then PCF with that width: shadows harden where objects
//! touch the ground. Models umbra, inner and outer penumbra, from one averaged blocker depth
//! (wrong where blockers at different depths overlap); the search window (`max_radius`) caps
//! the widest penumbra. Uses the light's `radius` (point, spot) or `angular_radius_deg` (sun).
//! Every tap compares against the receiver's plane as the map sees it (a receiver-plane depth
//! bias from the surface normal), not against one depth: wide kernels on tilted receivers
//! neither self-shadow nor need a bias that lights whole penumbrae.

use glam::Vec4;
use penumbra_scene::LightKind;

use super::map_family::{
    COMMON_PARAMS, MapAccess, MapTechnique, Member, STRUCTS, shaders_of, source,
};
use crate::error::RenderError;
use crate::frame::FrameLayouts;
use crate::gpu::Gpu;
use crate::params::{ParamKind, ParamSpec, Params};
use crate::technique::{Reference, Scored, Technique, TechniqueInfo};

/// pcss's own bias defaults: its taps follow the receiver's plane (`reference_depth_plane`),
/// so it needs less constant and slope-scaled bias than a single comparison, and no normal
/// offset (which moves the lookup off the surface the plane is fitted to). Measured on
/// `default`, `examples/soft-cow.toml`, pillars, room, two-lights and the models: with the
/// family's defaults (2 cm, 1, 0.5) the self-shadowed terminator bands of curved meshes come
/// out lit.
const fn with_default(p: ParamSpec, default: &'static str) -> ParamSpec {
    ParamSpec { default, ..p }
}

pub const PARAMS: &[ParamSpec] = &[
    COMMON_PARAMS[0],
    with_default(COMMON_PARAMS[1], "0.005"),
    with_default(COMMON_PARAMS[2], "0.3"),
    COMMON_PARAMS[3],
    with_default(COMMON_PARAMS[4], "0"),
    COMMON_PARAMS[5],
    COMMON_PARAMS[6],
    ParamSpec {
        name: "blocker_samples",
        kind: ParamKind::Int { min: 1, max: 64 },
        default: "32",
        help: "taps of the blocker search (rotated per pixel)",
    },
    ParamSpec {
        name: "samples",
        kind: ParamKind::Int { min: 1, max: 64 },
        default: "64",
        help: "PCF taps of the filtering step (rotated per pixel; 16 leave visible noise in wide penumbrae)",
    },
    ParamSpec {
        name: "max_radius",
        kind: ParamKind::Float {
            min: 1.0,
            max: 256.0,
        },
        default: "48",
        help: "largest search and filter radius, texels",
    },
    ParamSpec {
        name: "denoise",
        kind: ParamKind::Int { min: 0, max: 4 },
        default: "0",
        help: "edge-aware blur of the visibility over (2r+1)² pixels of the same surface, against tap noise (0: off)",
    },
];

pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "pcss",
    description: "percentage-closer soft shadows: blocker search, penumbra width by similar triangles, PCF (soft, contact hardening)",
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

const OWN: &str = include_str!("../shaders/shadow_map/pcss.wgsl");

fn shaders() -> Vec<(&'static str, String)> {
    shaders_of("pcss", OWN)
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
                    p.int("blocker_samples") as f32,
                    p.int("samples") as f32,
                    size,
                    p.float("max_radius"),
                )
            },
            access: MapAccess::CompareAndDepths,
            projection: super::map_family::fit::Projection::Fitted,
            scored_against: crate::technique::Reference::Area,
        },
    )
}
