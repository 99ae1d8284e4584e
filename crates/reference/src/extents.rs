//! What the reference's two BVHs (the eight-wide one of [`crate::Tracer`], the binary
//! [`crate::FlatBvh`]) are built from and share: the triangles as obvhs takes them, and the
//! rays' far distance for a scene's bounds.

use glam::Vec3;
use glam_bvh::Vec3A;
use obvhs::triangle::Triangle;
use penumbra_scene::Aabb;

/// The workspace's Vec3 as obvhs's Vec3A.
pub(crate) fn a(v: Vec3) -> Vec3A {
    Vec3A::new(v.x, v.y, v.z)
}

/// The triangles as obvhs builds over them (the reference's BVH and the GPU's).
pub(crate) fn obvhs_triangles(triangles_ws: &[[Vec3; 3]]) -> Vec<Triangle> {
    triangles_ws
        .iter()
        .map(|t| Triangle {
            v0: a(t[0]),
            v1: a(t[1]),
            v2: a(t[2]),
        })
        .collect()
}

/// A distance farther than anything in the scene (the length of a ray toward a directional
/// light), for triangles within `bounds`: the GPU's rays (`FlatBvh`) use the same.
pub fn ray_extents(bounds: &Aabb) -> f32 {
    let diag = if bounds.is_empty() {
        1.0
    } else {
        bounds.extent().length().max(1e-6)
    };
    diag * 4.0 + bounds.max.abs().max_element() * 2.0
}
