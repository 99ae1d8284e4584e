//! The filterable maps, the family PCF cannot pre-filter (TECHNIQUES.md §5): `vsm` (two
//! moments, Chebyshev's bound; Donnelly & Lauritzen 2006), `evsm` (both signs of an
//! exponential warp, as Filament ships it; Lauritzen & McCool 2008) and `msm` (four moments,
//! Hamburger 4MSM; Peters & Klein 2015). Each light's depth pass is followed by two passes that
//! turn its depths into the technique's moments and blur them separably over `blur` texels
//! (`map_family::moments`; 16-bit floats on both backends); the visibility pass reads them
//! through one bilinear lookup and reduces light bleeding by `light_bleeding`.
//!
//! They model soft edges of a fixed width in the map (like PCF, the blur does not grow with
//! the blocker's distance) and bleed light where a receiver's filter region holds depths far
//! apart (two occluders overlapping far apart in depth): vsm the most, evsm and msm less. The
//! report's `light-bleeding` view shows it with the reduction off.

use glam::Vec4;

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

const MAP_SIZE: ParamSpec = ParamSpec {
    name: "map_size",
    kind: ParamKind::Int {
        min: 16,
        max: 16384,
    },
    default: "1024",
    help: "shadow map width and height in texels (the moments too)",
};

const BLUR: ParamSpec = ParamSpec {
    name: "blur",
    kind: ParamKind::Float {
        min: 0.0,
        max: 32.0,
    },
    default: "2",
    help: "radius of the separable Gaussian blur of the moments, texels (0: bilinear only)",
};

const fn bleeding(default: &'static str) -> ParamSpec {
    ParamSpec {
        name: "light_bleeding",
        kind: ParamKind::Float {
            min: 0.0,
            max: 0.95,
        },
        default,
        help: "light-bleeding reduction: visibilities below this become 0, the rest are stretched to [0, 1] (0: off)",
    }
}

/// The family's `debug`, and the moments' own view.
const MOMENTS_DEBUG: ParamSpec = ParamSpec {
    name: "debug",
    kind: ParamKind::Choice(&["none", "shadow-map", "moments"]),
    default: "none",
    help: "shadow-map: the first light's depth maps in a corner; moments: its blurred moments there (grey the mean depth, near white; red the spread, where light can bleed)",
};

pub const VSM_PARAMS: &[ParamSpec] = &[
    MAP_SIZE,
    COMMON_PARAMS[1],
    COMMON_PARAMS[2],
    COMMON_PARAMS[3],
    COMMON_PARAMS[4],
    COMMON_PARAMS[5],
    MOMENTS_DEBUG,
    BLUR,
    bleeding("0.2"),
];

pub const EVSM_PARAMS: &[ParamSpec] = &[
    MAP_SIZE,
    COMMON_PARAMS[1],
    COMMON_PARAMS[2],
    COMMON_PARAMS[3],
    COMMON_PARAMS[4],
    COMMON_PARAMS[5],
    MOMENTS_DEBUG,
    BLUR,
    bleeding("0"),
    ParamSpec {
        name: "exponent",
        kind: ParamKind::Float {
            min: 0.5,
            max: 5.54,
        },
        default: "5.54",
        help: "the warp's exponent c (both signs); 5.54 is the largest 16-bit floats hold (e^2c < 65504)",
    },
];

pub const MSM_PARAMS: &[ParamSpec] = &[
    MAP_SIZE,
    COMMON_PARAMS[1],
    COMMON_PARAMS[2],
    COMMON_PARAMS[3],
    COMMON_PARAMS[4],
    COMMON_PARAMS[5],
    MOMENTS_DEBUG,
    BLUR,
    bleeding("0"),
];

/// Light bleeding on purpose and its cure. On the default scene the high torus and the lower
/// sphere overlap as seen from the light: where a filter region holds both depths (the
/// sphere's shadow on the ground inside the torus's), the bound lets light through.
const BLEEDING_VIEWS: &[TeachingView] = &[
    TeachingView {
        slug: "light-bleeding",
        caption: "blur=4 light_bleeding=0: where a filter region holds two occluders far apart in depth (the torus's shadow over the sphere's), the bound lets light through (false light)",
        section: ViewSection::Artifact,
        from_tuned: false,
        scene: None,
        sets: &[ViewSet::Value("blur=4"), ViewSet::Value("light_bleeding=0")],
    },
    TeachingView {
        slug: "bleeding-reduced",
        caption: "blur=4 light_bleeding=0.3: the cure, visibilities below 0.3 cut to 0 (less false light, harder and darker penumbrae)",
        section: ViewSection::Artifact,
        from_tuned: false,
        scene: None,
        sets: &[
            ViewSet::Value("blur=4"),
            ViewSet::Value("light_bleeding=0.3"),
        ],
    },
    TeachingView {
        slug: "moments",
        caption: "debug=moments: the light's blurred moments in the corner, grey the mean depth of each filter region (near white), red its spread: the occluders' outlines, where a region holds several depths and the bound can let light through. The default point light's map spends most of its texels on nothing (black): its cone is fitted to the scene box's corners",
        section: ViewSection::Inside,
        from_tuned: false,
        scene: None,
        sets: &[ViewSet::Value("debug=moments")],
    },
];

const fn info(
    name: &'static str,
    description: &'static str,
    params: &'static [ParamSpec],
    create: crate::technique::CreateFn,
    shaders: fn() -> Vec<(&'static str, String)>,
) -> TechniqueInfo {
    TechniqueInfo {
        name,
        description,
        reference: Reference::Area,
        scored: Scored::Surfaces,
        samples_choose_reference: false,
        zone_note: None,
        params,
        create,
        shaders,
        structs: STRUCTS,
        views: BLEEDING_VIEWS,
    }
}

pub const VSM: TechniqueInfo = info(
    "vsm",
    "variance shadow maps: two blurred moments, Chebyshev's bound (soft, fixed width; light bleeding)",
    VSM_PARAMS,
    |g, l, p| create(g, l, p, VSM_WGSL),
    || shaders_of("vsm", &own(VSM_WGSL)),
);

pub const EVSM: TechniqueInfo = info(
    "evsm",
    "exponential variance shadow maps: both signs of an exponential warp, four moments (soft, fixed width; less bleeding)",
    EVSM_PARAMS,
    |g, l, p| create(g, l, p, EVSM_WGSL),
    || shaders_of("evsm", &own(EVSM_WGSL)),
);

pub const MSM: TechniqueInfo = info(
    "msm",
    "moment shadow maps: four quantised moments, Hamburger 4MSM bound (soft, fixed width; little bleeding)",
    MSM_PARAMS,
    |g, l, p| create(g, l, p, MSM_WGSL),
    || shaders_of("msm", &own(MSM_WGSL)),
);

const MOMENTS_WGSL: &str = include_str!("../shaders/shadow_map/moments.wgsl");
const VSM_WGSL: &str = include_str!("../shaders/shadow_map/vsm.wgsl");
const EVSM_WGSL: &str = include_str!("../shaders/shadow_map/evsm.wgsl");
const MSM_WGSL: &str = include_str!("../shaders/shadow_map/msm.wgsl");

/// A technique's own WGSL: its moments, then what the three share.
fn own(moments: &str) -> String {
    crate::shaders::compose(&[moments, MOMENTS_WGSL])
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
    moments: &str,
) -> Result<Box<dyn Technique>, RenderError> {
    MapTechnique::create(
        gpu,
        layouts,
        params,
        Member {
            module_src: &source(&own(moments)),
            filter: |p, _| {
                let exponent = p.0.get("exponent").map_or(0.0, |_| p.float("exponent"));
                Vec4::new(p.float("blur"), p.float("light_bleeding"), exponent, 0.0)
            },
            access: MapAccess::Moments,
            projection: super::map_family::fit::Projection::Fitted,
            scored_against: crate::technique::Reference::Area,
        },
    )
}
