//! `cascaded`: cascaded shadow maps for directional lights (TECHNIQUES.md §2b): the camera's
//! view depth split into `cascades` slices by the practical scheme (`lambda` between uniform
//! and logarithmic), one orthographic map of `map_size`² per slice, so shadow texels stay about
//! the same size on screen from a metre away to the horizon. `fit=samples` (the default,
//! sample distribution shadow maps) reads the G-buffer's surface points before the passes:
//! the splits span their depth range and each cascade covers its slice's points in light
//! space; `fit=scene` fits each cascade to the part of its slice inside the scene's bounds;
//! `slice`, to the whole slice, sky included.
//! `stabilize` keeps each cascade's size fixed under small camera moves (`slice`: the slice's
//! bounding sphere; `scene`, `samples`: rectangles whose sides are rounded up to 1/16 steps,
//! kept from frame to frame while they still fit) and snaps it to
//! whole texels: the shadow does not shimmer when the camera moves or turns. `blend` cross-fades into the next cascade over that fraction of
//! a cascade's depth range. `debug=cascades` tints each cascade. Point and spot lights get the
//! single fitted frustum. Hard.

use glam::Vec4;

use super::map_family::fit::{CascadeSettings, Projection};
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
    /// Whether cascades are stabilised.
    pub enum Stabilize {
        /// Sizes held still, snapped to whole texels.
        True = "true",
        /// Refitted every frame.
        False = "false",
    }
}

crate::choice! {
    /// What each cascade is fitted to.
    pub enum Fit {
        /// The surface points the camera sees (SDSM).
        Samples = "samples",
        /// The part of each view slice inside the scene.
        Scene = "scene",
        /// The whole slice.
        Slice = "slice",
    }
}

crate::choice! {
    /// cascaded's debug views.
    pub enum Debug {
        /// None.
        None = "none",
        /// Each cascade tinted in the image.
        Cascades = "cascades",
        /// The cascades' depth maps in a corner.
        ShadowMap = "shadow-map",
    }
}

crate::param_set! {
    /// cascaded's parameters (`map_size` per cascade).
    pub struct CascadedParams {
        @base map: MapParams { map_size = "1024", bias = "0.5" };
        cascades: u32 = "4", Int(1, 8), "number of cascades";
        lambda: f32 = "0.75", Float(0.0, 1.0), "split scheme: 0 uniform, 1 logarithmic";
        stabilize: Stabilize = "true", Choice, "cascade sizes held still (fit=slice: the slice's bounding sphere; scene, samples: sides rounded up to 1/16 steps, kept while they fit), snapped to whole texels (no shimmering)";
        fit: Fit = "samples", Choice, "fit the cascades to the surface points the camera sees (SDSM: splits over their depth range, each cascade around its slice's points), to the part of each view slice inside the scene, or to the whole slice (stabilized: its bounding sphere)";
        blend: f32 = "0.1", Float(0.0, 0.5), "cross-fade width into the next cascade, as a fraction of a cascade's depth range";
        debug: Debug = "none", Choice, "cascades: tint each cascade in the image; shadow-map: show the cascades' depth maps in a corner";
    }
}

/// Its declarations.
pub const PARAMS: &[ParamSpec] = CascadedParams::SPECS;

/// `cascaded`'s registry entry: hard, scored against the hard reference, with teaching views
/// of stabilisation and of the cascades.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "cascaded",
    description: "cascaded shadow maps: view-depth slices with their own maps, stabilised (hard, directional lights)",
    reference: Reference::Hard,
    scored: Scored::Surfaces,
    samples_choose_reference: false,
    zone_note: None,
    params: PARAMS,
    create,
    shaders,
    structs: STRUCTS,
    views: &[
        TeachingView {
            slug: "stabilize-true",
            caption: "stabilised cascades: sizes held still and snapped to whole texels",
            section: ViewSection::Shimmer,
            from_tuned: false,
            scene: None,
            sets: &[ViewSet::Value("stabilize=true")],
        },
        TeachingView {
            slug: "stabilize-false",
            caption: "unstabilised cascades: refitted to every camera move",
            section: ViewSection::Shimmer,
            from_tuned: false,
            scene: None,
            sets: &[ViewSet::Value("stabilize=false")],
        },
    ],
};

const OWN: &str = include_str!("../shaders/shadow_map/shadow_map.wgsl");

fn shaders() -> Vec<(&'static str, String)> {
    shaders_of("cascaded", OWN)
}

fn member(params: &Params) -> Result<Member, RenderError> {
    let p = CascadedParams::from_params(params)?;
    let projection = Projection::Cascaded(CascadeSettings {
        count: p.cascades,
        lambda: p.lambda,
        stabilize: p.stabilize == Stabilize::True,
        to_scene: p.fit != Fit::Slice,
        to_samples: p.fit == Fit::Samples,
        blend: p.blend,
    });
    Ok(Member {
        map: p.map,
        module_src: source(OWN),
        filter: Box::new(|_| Vec4::ZERO),
        access: MapAccess::Compare,
        projection,
        // The tint of the layers: 1 (the shared shader's).
        debug: match p.debug {
            Debug::None => MapDebug::None,
            Debug::Cascades => MapDebug::Tint(1.0),
            Debug::ShadowMap => MapDebug::ShadowMap,
        },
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
