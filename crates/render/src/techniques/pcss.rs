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

use super::map_family::{MapAccess, MapParams, MapTechnique, Member, STRUCTS, shaders_of, source};
use super::shadow_map::Debug;
use crate::error::RenderError;
use crate::frame::FrameLayouts;
use crate::gpu::Gpu;
use crate::params::{ParamSet, ParamSpec, Params};
use crate::technique::{Reference, Scored, Technique, TechniqueInfo};

crate::param_set! {
    /// pcss's parameters. Its own bias defaults: its taps follow the receiver's plane
    /// (`reference_depth_plane`), so it needs less constant and slope-scaled bias than a single
    /// comparison, and no normal offset (which moves the lookup off the surface the plane is
    /// fitted to). Measured on `default`, `examples/soft-cow.toml`, pillars, room, two-lights
    /// and the models: with the family's defaults (2 cm, 1, 0.5) the self-shadowed terminator
    /// bands of curved meshes come out lit.
    pub struct PcssParams {
        @base map: MapParams { bias = "0.5", slope_bias = "0.5", normal_offset = "0.25" };
        debug: Debug = "none", Choice, "shadow-map: show the first light's depth maps (all faces or cascades) in a corner of the image";
        blocker_samples: u32 = "32", Int(1, 64), "taps of the blocker search (rotated per pixel)";
        samples: u32 = "64", Int(1, 64), "PCF taps of the filtering step (rotated per pixel; 16 leave visible noise in wide penumbrae)";
        max_radius: f32 = "48", Float(1.0, 256.0), "largest search and filter radius, texels";
        denoise: u32 = "0", Int(0, 4), "edge-aware blur of the visibility over (2r+1)² pixels of the same surface, against tap noise (0: off)";
    }
}

/// Its declarations.
pub const PARAMS: &[ParamSpec] = PcssParams::SPECS;

/// `pcss`'s registry entry: contact-hardening soft shadows, scored against the area
/// reference.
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

fn member(params: &Params) -> Result<Member, RenderError> {
    let p = PcssParams::from_params(params)?;
    Ok(Member {
        map: p.map,
        module_src: source(OWN),
        filter: Box::new(move |light| {
            let size = super::map_family::search_extent(light);
            Vec4::new(
                p.blocker_samples as f32,
                p.samples as f32,
                size,
                p.max_radius,
            )
        }),
        access: MapAccess::CompareAndDepths,
        projection: super::map_family::fit::Projection::Fitted,
        debug: p.debug.map_debug(),
        denoise: p.denoise,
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
