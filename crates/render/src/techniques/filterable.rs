//! The filterable maps, the family PCF cannot pre-filter (TECHNIQUES.md §5): `vsm` (two
//! moments, Chebyshev's bound; Donnelly & Lauritzen 2006), `evsm` (both signs of an
//! exponential warp, as Filament ships it; Lauritzen & McCool 2008) and `msm` (four moments,
//! Hamburger 4MSM; Peters & Klein 2015). Each light's depth pass is followed by two passes that
//! turn its depths into the technique's moments and blur them separably over `blur` texels
//! (`map_family::moments`; 16-bit floats on both backends); the visibility pass reads them
//! through one bilinear lookup and reduces light bleeding by `light_bleeding`.
//!
//! Their maps store both sides of every object by default (`cull = none`, as three.js draws
//! front faces for its VSM): a closed caster's back faces (`cull = auto`, the hard members'
//! default) would put the mean occluder depth at the caster's far side, next to the receiver
//! it stands on, and Chebyshev's bound lights the contact (vsm at 2048² on `pillars`: 1.18 %
//! wrong with `auto`, 0.28 % with `none`).
//!
//! They model soft edges of a fixed width in the map (like PCF, the blur does not grow with
//! the blocker's distance) and bleed light where a receiver's filter region holds depths far
//! apart (two occluders overlapping far apart in depth): vsm the most, evsm and msm less. The
//! report's `light-bleeding` view shows it with the reduction off.

use glam::Vec4;

use super::map_family::{
    MapAccess, MapDebug, MapParams, MapTechnique, Member, STRUCTS, shaders_of, source,
};
use crate::error::RenderError;

use crate::params::{ParamSet, ParamSpec, Params};
use crate::technique::{Reference, Scored, TeachingView, TechniqueInfo, ViewSection, ViewSet};

crate::choice! {
    /// The filterable maps' debug views.
    pub enum Debug {
        /// None.
        None = "none",
        /// The first light's depth maps in a corner.
        ShadowMap = "shadow-map",
        /// Its blurred moments there.
        Moments = "moments",
    }
}

impl Debug {
    fn map_debug(self) -> MapDebug {
        match self {
            Debug::None => MapDebug::None,
            Debug::ShadowMap => MapDebug::ShadowMap,
            Debug::Moments => MapDebug::Moments,
        }
    }
}

crate::param_set! {
    /// vsm's parameters (`map_size`: the moments' too).
    pub struct VsmParams {
        @base map: MapParams { map_size = "1024", cull = "none", bias = "0.5", slope_bias = "0.5", normal_offset = "0.25" };
        debug: Debug = "none", Choice, "shadow-map: the first light's depth maps in a corner; moments: its blurred moments there (grey the mean depth, near white; red the spread, where light can bleed)";
        blur: f32 = "2", Float(0.0, 32.0), "radius of the separable Gaussian blur of the moments, texels (0: bilinear only)";
        light_bleeding: f32 = "0.2", Float(0.0, 0.95), "light-bleeding reduction: visibilities below this become 0, the rest are stretched to [0, 1] (0: off)";
    }
}

crate::param_set! {
    /// evsm's parameters.
    pub struct EvsmParams {
        @base map: MapParams { map_size = "1024", cull = "none", bias = "0.5", slope_bias = "0.5", normal_offset = "0.25" };
        debug: Debug = "none", Choice, "shadow-map: the first light's depth maps in a corner; moments: its blurred moments there (grey the mean depth, near white; red the spread, where light can bleed)";
        blur: f32 = "2", Float(0.0, 32.0), "radius of the separable Gaussian blur of the moments, texels (0: bilinear only)";
        light_bleeding: f32 = "0", Float(0.0, 0.95), "light-bleeding reduction: visibilities below this become 0, the rest are stretched to [0, 1] (0: off)";
        exponent: f32 = "5.54", Float(0.5, 5.54), "the warp's exponent c (both signs); 5.54 is the largest 16-bit floats hold (e^2c < 65504)";
    }
}

crate::param_set! {
    /// msm's parameters.
    pub struct MsmParams {
        @base map: MapParams { map_size = "1024", cull = "none", bias = "0.5", slope_bias = "0.5", normal_offset = "0.25" };
        debug: Debug = "none", Choice, "shadow-map: the first light's depth maps in a corner; moments: its blurred moments there (grey the mean depth, near white; red the spread, where light can bleed)";
        blur: f32 = "2", Float(0.0, 32.0), "radius of the separable Gaussian blur of the moments, texels (0: bilinear only)";
        light_bleeding: f32 = "0", Float(0.0, 0.95), "light-bleeding reduction: visibilities below this become 0, the rest are stretched to [0, 1] (0: off)";
    }
}

/// Light bleeding on purpose and its cure. On the default scene the high torus and the lower
/// sphere overlap as seen from the light: where a filter region holds both depths (the
/// sphere's shadow on the ground inside the torus's), the bound lets light through. Both views
/// fit the map to the whole scene (`frustum=scene`), whose coarse texels hold both depths in
/// one region: fitted to the casters (the default) the texels are ten times finer and vsm's
/// false light there falls from 0.67 % to 0.057 % (evsm 0.43 → 0.005 %, msm 0.46 → 0.094 %).
const BLEEDING_VIEWS: &[TeachingView] = &[
    TeachingView {
        slug: "light-bleeding",
        caption: "blur=4 light_bleeding=0 frustum=scene: where a filter region holds two occluders far apart in depth (the torus's shadow over the sphere's), the bound lets light through (false light)",
        section: ViewSection::Artifact,
        from_tuned: false,
        scene: None,
        sets: &[
            ViewSet::Value("blur=4"),
            ViewSet::Value("light_bleeding=0"),
            ViewSet::Value("frustum=scene"),
        ],
    },
    TeachingView {
        slug: "bleeding-reduced",
        caption: "blur=4 light_bleeding=0.3 frustum=scene: the cure, visibilities below 0.3 cut to 0 (less false light, harder and darker penumbrae)",
        section: ViewSection::Artifact,
        from_tuned: false,
        scene: None,
        sets: &[
            ViewSet::Value("blur=4"),
            ViewSet::Value("light_bleeding=0.3"),
            ViewSet::Value("frustum=scene"),
        ],
    },
    TeachingView {
        slug: "moments",
        caption: "debug=moments: the light's blurred moments in the corner, grey the mean depth of each filter region (near white), red its spread: the occluders' outlines, where a region holds several depths and the bound can let light through. The default point light's cone is fitted to the casters, so the ground beyond them is not in it",
        section: ViewSection::Inside,
        from_tuned: false,
        scene: None,
        sets: &[ViewSet::Value("debug=moments")],
    },
    super::map_family::CONTACT_VIEWS[0],
    super::map_family::CONTACT_VIEWS[1],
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

/// `vsm`'s registry entry: scored against the area reference, with the light-bleeding
/// teaching views.
pub const VSM: TechniqueInfo = info(
    "vsm",
    "variance shadow maps: two blurred moments, Chebyshev's bound (soft, fixed width; light bleeding)",
    VsmParams::SPECS,
    |g, l, p| MapTechnique::create(g, l, p, vsm),
    || shaders_of("vsm", &own(VSM_WGSL)),
);

/// `evsm`'s registry entry: scored against the area reference, with the light-bleeding
/// teaching views.
pub const EVSM: TechniqueInfo = info(
    "evsm",
    "exponential variance shadow maps: both signs of an exponential warp, four moments (soft, fixed width; less bleeding)",
    EvsmParams::SPECS,
    |g, l, p| MapTechnique::create(g, l, p, evsm),
    || shaders_of("evsm", &own(EVSM_WGSL)),
);

/// `msm`'s registry entry: scored against the area reference, with the light-bleeding
/// teaching views.
pub const MSM: TechniqueInfo = info(
    "msm",
    "moment shadow maps: four quantised moments, Hamburger 4MSM bound (soft, fixed width; little bleeding)",
    MsmParams::SPECS,
    |g, l, p| MapTechnique::create(g, l, p, msm),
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

/// A filterable member: `moments` its WGSL, `kernel` (blur, light bleeding, exponent).
fn member(map: MapParams, debug: Debug, moments: &str, kernel: Vec4) -> Member {
    Member {
        map,
        module_src: source(&own(moments)),
        filter: Box::new(move |_| kernel),
        access: MapAccess::Moments,
        projection: super::map_family::fit::Projection::Fitted,
        debug: debug.map_debug(),
        denoise: 0,
        scored_against: crate::technique::Reference::Area,
    }
}

fn vsm(params: &Params) -> Result<Member, RenderError> {
    let p = VsmParams::from_params(params)?;
    let kernel = Vec4::new(p.blur, p.light_bleeding, 0.0, 0.0);
    Ok(member(p.map, p.debug, VSM_WGSL, kernel))
}

fn evsm(params: &Params) -> Result<Member, RenderError> {
    let p = EvsmParams::from_params(params)?;
    let kernel = Vec4::new(p.blur, p.light_bleeding, p.exponent, 0.0);
    Ok(member(p.map, p.debug, EVSM_WGSL, kernel))
}

fn msm(params: &Params) -> Result<Member, RenderError> {
    let p = MsmParams::from_params(params)?;
    let kernel = Vec4::new(p.blur, p.light_bleeding, 0.0, 0.0);
    Ok(member(p.map, p.debug, MSM_WGSL, kernel))
}
