//! The frame's GPU-side structs shared with WGSL (`shaders/common/view.wgsl`); techniques
//! declare their own. The registry's tests hold each against naga's layout (`crate::shared`).

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec4};
use penumbra_scene::{Light, LightKind};

use crate::shared::SharedStruct;

/// The frame's camera as every pass reads it (`View` in WGSL, group 0 binding 0).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(crate) struct ViewUniform {
    pub view_proj: Mat4,
    pub inv_view_proj: Mat4,
    pub camera_ws: Vec4,
    pub viewport: Vec4,
    pub ambient: f32,
    pub light_count: u32,
    pub _pad0: u32,
    pub _pad1: u32,
}

pub(crate) const VIEW_STRUCT: SharedStruct = crate::shared::shared_struct!(ViewUniform as "View" {
    view_proj, inv_view_proj, camera_ws, viewport, ambient, light_count, _pad0, _pad1
});

pub(crate) const LIGHT_STRUCT: SharedStruct = crate::shared::shared_struct!(LightGpu as "Light" {
    position_ws, direction_ws, radiance, size
});

/// One light as the shaders read it (`Light` in WGSL, an element of the lights' storage
/// array), packed into four `vec4`s.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(crate) struct LightGpu {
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
    /// `l` packed for the GPU.
    pub(crate) fn new(l: &Light) -> LightGpu {
        let cos_outer = l.cone_angle_deg.to_radians().cos();
        let cos_inner = (l.cone_angle_deg * 0.8).to_radians().cos();
        LightGpu {
            position_ws: l.position_ws.extend(light_kind_code(l.kind)),
            direction_ws: l.direction_ws.extend(cos_outer),
            radiance: (l.color * l.intensity).extend(cos_inner),
            size: Vec4::new(
                l.radius,
                l.angular_radius_deg.to_radians().tan(),
                l.angular_radius_deg.to_radians().sin(),
                0.0,
            ),
        }
    }
}
