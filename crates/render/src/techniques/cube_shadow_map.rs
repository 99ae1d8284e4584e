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

use super::map_family::{MapAccess, MapParams, MapTechnique, Member, STRUCTS, shaders_of, source};
use super::shadow_map::Debug;
use crate::error::RenderError;
use crate::frame::FrameLayouts;
use crate::gpu::Gpu;
use crate::params::{ParamSet, ParamSpec, Params};
use crate::technique::{Reference, Scored, Technique, TechniqueInfo};

crate::choice! {
    /// cube-shadow-map's filters.
    pub enum Filter {
        /// One comparison (hard).
        None = "none",
        /// Poisson taps within `radius` texels.
        Pcf = "pcf",
    }
}

crate::param_set! {
    /// cube-shadow-map's parameters (`map_size` per face).
    pub struct CubeParams {
        @base map: MapParams { map_size = "1024" };
        debug: Debug = "none", Choice, "shadow-map: show the first light's depth maps (all faces or cascades) in a corner of the image";
        filter: Filter = "none", Choice, "none: one comparison (hard); pcf: Poisson taps within radius texels";
        samples: u32 = "16", Int(1, 64), "PCF taps (filter=pcf)";
        radius: f32 = "1.5", Float(0.0, 64.0), "PCF radius in texels (filter=pcf)";
    }
}

/// Its declarations.
pub const PARAMS: &[ParamSpec] = CubeParams::SPECS;

/// `cube-shadow-map`'s registry entry: hard, scored against the hard reference.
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

fn member(params: &Params) -> Result<Member, RenderError> {
    let p = CubeParams::from_params(params)?;
    let kernel = match p.filter {
        Filter::Pcf => Vec4::new(p.samples as f32, p.radius, 1.0, 0.0),
        Filter::None => Vec4::new(1.0, 0.0, 1.0, 0.0),
    };
    Ok(Member {
        map: p.map,
        module_src: source(OWN),
        filter: Box::new(move |_| kernel),
        access: MapAccess::Compare,
        projection: super::map_family::fit::Projection::Cube,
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
