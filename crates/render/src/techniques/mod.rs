//! The techniques, one module each (and the shadow-map family's shared machinery). The list
//! of them is the registry (`registry.rs`, above this folder).

pub mod cascaded;
pub mod cube_shadow_map;
pub mod filterable;
pub mod gtao;
pub mod map_family;
pub mod multipass;
pub mod none;
pub mod pcf;
pub mod pcss;
pub mod planar;
pub mod psv;
pub mod ray_traced;
pub mod screen_ao;
pub mod shadow_map;
pub mod shadow_volumes;
pub mod single_sample;
pub mod smoothies;
pub mod soft_shadow_volumes;
pub mod svbsp;
pub mod vertex_ao;
pub mod virtual_shadow_map;
