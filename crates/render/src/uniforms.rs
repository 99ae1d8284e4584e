//! GPU-side structs shared with WGSL (`shaders/common/view.wgsl` and the techniques').
//! `shaders::tests::shared_structs_match_their_rust_twins` checks their sizes against naga.

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec4};
use penumbra_scene::{Light, LightKind};

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct ViewUniform {
    pub view_proj: Mat4,
    pub inv_view_proj: Mat4,
    pub camera_ws: Vec4,
    pub viewport: Vec4,
    pub ambient: f32,
    pub light_count: u32,
    pub _pad: [u32; 2],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct LightGpu {
    pub position_ws: Vec4,
    pub direction_ws: Vec4,
    pub radiance: Vec4,
    pub size: Vec4,
}

/// Light kinds as WGSL's `LIGHT_*` constants number them.
pub fn light_kind_code(k: LightKind) -> f32 {
    match k {
        LightKind::Point => 0.0,
        LightKind::Spot => 1.0,
        LightKind::Directional => 2.0,
    }
}

impl LightGpu {
    pub fn new(l: &Light) -> LightGpu {
        let cos_outer = l.cone_angle_deg.to_radians().cos();
        let cos_inner = (l.cone_angle_deg * 0.8).to_radians().cos();
        LightGpu {
            position_ws: l.position_ws.extend(light_kind_code(l.kind)),
            direction_ws: l.direction_ws.extend(cos_outer),
            radiance: (l.color * l.intensity).extend(cos_inner),
            size: Vec4::new(l.radius, l.angular_radius_deg.to_radians().tan(), 0.0, 0.0),
        }
    }
}

/// (WGSL struct name, size of the Rust twin), for the layout test.
pub fn shared_structs() -> Vec<(&'static str, usize)> {
    let mut v = vec![
        ("View", size_of::<ViewUniform>()),
        ("Light", size_of::<LightGpu>()),
    ];
    v.extend(crate::techniques::shared_structs());
    v
}
