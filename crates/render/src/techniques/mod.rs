//! The registry: one module per technique, one entry each here.

pub mod cascaded;
pub mod cube_shadow_map;
pub mod given;
pub mod map_family;
pub mod none;
pub mod pcf;
pub mod pcss;
pub mod planar;
pub mod shadow_map;
pub mod shadow_volumes;

use crate::technique::TechniqueInfo;

pub static REGISTRY: &[TechniqueInfo] = &[
    none::INFO,
    shadow_map::INFO,
    pcf::INFO,
    pcss::INFO,
    cube_shadow_map::INFO,
    cascaded::INFO,
    shadow_volumes::INFO,
    planar::INFO,
];

/// Modules outside the registry's `shaders` lists (validated by the naga test too).
pub fn extra_shaders() -> Vec<(&'static str, String)> {
    vec![("shadow_map/debug", map_family::DEBUG_WGSL.to_string())]
}

/// Structs the techniques share with their WGSL, for the layout test.
pub fn shared_structs() -> Vec<(&'static str, usize)> {
    vec![
        ("ShadowLight", size_of::<map_family::ShadowLightGpu>()),
        ("Planar", size_of::<planar::PlanarGpu>()),
        (
            "ExtrudeParams",
            size_of::<shadow_volumes::ExtrudeParamsGpu>(),
        ),
    ]
}
