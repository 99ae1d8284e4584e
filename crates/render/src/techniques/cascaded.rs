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
    ParamSpec {
        name: "map_size",
        kind: ParamKind::Int {
            min: 16,
            max: 16384,
        },
        default: "1024",
        help: "width and height of each cascade's map in texels",
    },
    COMMON_PARAMS[1],
    COMMON_PARAMS[2],
    COMMON_PARAMS[3],
    COMMON_PARAMS[4],
    COMMON_PARAMS[5],
    ParamSpec {
        name: "cascades",
        kind: ParamKind::Int { min: 1, max: 8 },
        default: "4",
        help: "number of cascades",
    },
    ParamSpec {
        name: "lambda",
        kind: ParamKind::Float { min: 0.0, max: 1.0 },
        default: "0.75",
        help: "split scheme: 0 uniform, 1 logarithmic",
    },
    ParamSpec {
        name: "stabilize",
        kind: ParamKind::Choice(&["true", "false"]),
        default: "true",
        help: "cascade sizes held still (fit=slice: the slice's bounding sphere; scene, samples: sides rounded up to 1/16 steps, kept while they fit), snapped to whole texels (no shimmering)",
    },
    ParamSpec {
        name: "fit",
        kind: ParamKind::Choice(&["samples", "scene", "slice"]),
        default: "samples",
        help: "fit the cascades to the surface points the camera sees (SDSM: splits over their depth range, each cascade around its slice's points), to the part of each view slice inside the scene, or to the whole slice (stabilized: its bounding sphere)",
    },
    ParamSpec {
        name: "blend",
        kind: ParamKind::Float { min: 0.0, max: 0.5 },
        default: "0.1",
        help: "cross-fade width into the next cascade, as a fraction of a cascade's depth range",
    },
    ParamSpec {
        name: "debug",
        kind: ParamKind::Choice(&["none", "cascades", "shadow-map"]),
        default: "none",
        help: "cascades: tint each cascade in the image; shadow-map: show the cascades' depth maps in a corner",
    },
];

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

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    let projection = Projection::Cascaded(CascadeSettings {
        count: params.int("cascades"),
        lambda: params.float("lambda"),
        stabilize: params.choice("stabilize") == "true",
        to_scene: params.choice("fit") != "slice",
        to_samples: params.choice("fit") == "samples",
        blend: params.float("blend"),
    });
    MapTechnique::create(
        gpu,
        layouts,
        params,
        Member {
            module_src: &source(OWN),
            filter: |_, _| Vec4::ZERO,
            access: MapAccess::Compare,
            projection,
            scored_against: crate::technique::Reference::Hard,
        },
    )
}
