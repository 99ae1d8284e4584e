//! The aggregate: every scene triangle in an eight-wide compressed BVH (obvhs), answering
//! "is anything on this segment?" and "where is the nearest hit?". [`Rays`] is the handle an
//! estimator casts through: it counts every ray where it is cast.

use std::time::Duration;

use glam::Vec3;
use glam_bvh::Vec3A;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::Ray;
use obvhs::rt_triangle::RtTriangle;
use obvhs::triangle::Triangle;
use penumbra_scene::Aabb;

use crate::flat::FlatBvh;
use crate::packet::{Packet, PacketBvh};

/// Ray origins are offset by this fraction of the scene's bounding-box diagonal.
pub const EPSILON_FRACTION: f32 = 1e-4;

/// The workspace's Vec3 as obvhs's Vec3A.
fn a(v: Vec3) -> Vec3A {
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

/// The ray origin offset (ε, [`EPSILON_FRACTION`] of the bounding-box diagonal) and a
/// distance farther than anything in the scene, for triangles within `bounds`: the GPU's rays
/// (`FlatBvh`) use the same two.
pub fn ray_extents(bounds: &Aabb) -> (f32, f32) {
    let diag = if bounds.is_empty() {
        1.0
    } else {
        bounds.extent().length().max(1e-6)
    };
    (
        diag * EPSILON_FRACTION,
        diag * 4.0 + bounds.max.abs().max_element() * 2.0,
    )
}

pub struct Tracer {
    bvh: Option<CwBvh>,
    /// The binary BVH the hard-shadow packets walk ([`crate::packet`]).
    packets: PacketBvh,
    /// Triangles in BVH primitive order.
    tris: Vec<RtTriangle>,
    pub bounds: Aabb,
    /// Ray origin offset along the normal, world units.
    pub epsilon: f32,
    /// Farther than anything in the scene (for directional lights).
    pub far: f32,
}

impl Tracer {
    pub fn new(triangles_ws: &[[Vec3; 3]]) -> Tracer {
        let bounds = Aabb::from_points(triangles_ws.iter().flatten().copied());
        let (epsilon, far) = ray_extents(&bounds);
        let tris = obvhs_triangles(triangles_ws);
        let (bvh, ordered) = if tris.is_empty() {
            (None, Vec::new())
        } else {
            let bvh = obvhs::cwbvh::builder::build_cwbvh_from_tris(
                &tris,
                obvhs::BvhBuildParams::medium_build(),
                &mut Duration::default(),
            );
            let ordered = bvh
                .primitive_indices
                .iter()
                .map(|&i| RtTriangle::from(&tris[i as usize]))
                .collect();
            (Some(bvh), ordered)
        };
        Tracer {
            bvh,
            packets: PacketBvh::new(&FlatBvh::new(triangles_ws)),
            tris: ordered,
            bounds,
            epsilon,
            far,
        }
    }

    /// Bytes held by the BVH and its triangles.
    pub fn memory_bytes(&self) -> usize {
        let nodes = self.bvh.as_ref().map_or(0, |b| {
            b.nodes.len() * size_of::<obvhs::cwbvh::node::CwBvhNode>()
                + b.primitive_indices.len() * 4
        });
        nodes + self.tris.len() * size_of::<RtTriangle>() + self.packets.memory_bytes()
    }

    /// Which of the packet's rays are occluded (bit k: lane k), as [`Tracer::occluded`]
    /// answers for each.
    pub fn occluded_packet(&self, packet: &Packet) -> u64 {
        self.packets.occluded(packet)
    }

    /// True if anything lies on the ray within (0, tmax).
    pub fn occluded(&self, origin: Vec3, dir: Vec3, tmax: f32) -> bool {
        let Some(bvh) = &self.bvh else { return false };
        let ray = Ray::new(a(origin), a(dir), 0.0, tmax);
        !bvh.ray_traverse_miss(ray, |r, id| self.tris[id].intersect(r))
    }

    /// Distance to the nearest hit within (0, tmax), if any.
    pub fn closest_hit(&self, origin: Vec3, dir: Vec3, tmax: f32) -> Option<f32> {
        let bvh = self.bvh.as_ref()?;
        let ray = Ray::new(a(origin), a(dir), 0.0, tmax);
        let mut hit = obvhs::ray::RayHit::none();
        bvh.ray_traverse(ray, &mut hit, |r, id| self.tris[id].intersect(r))
            .then_some(hit.t)
    }

    /// Where rays from surface point `p` with normal `n` start: `p + n · epsilon`.
    pub fn origin(&self, p: Vec3, n: Vec3) -> Vec3 {
        p + n * self.epsilon
    }

    /// A counting handle for one thread's rays.
    pub fn rays(&self) -> Rays<'_> {
        Rays {
            tracer: self,
            cast: 0,
        }
    }
}

/// Rays cast through a [`Tracer`], counted as they are cast.
pub struct Rays<'t> {
    pub tracer: &'t Tracer,
    /// Rays cast so far through this handle.
    pub cast: u64,
}

impl Rays<'_> {
    pub fn occluded(&mut self, origin: Vec3, dir: Vec3, tmax: f32) -> bool {
        self.cast += 1;
        self.tracer.occluded(origin, dir, tmax)
    }

    /// The packet's occluded rays ([`Tracer::occluded_packet`]), each counted.
    pub fn occluded_packet(&mut self, packet: &Packet) -> u64 {
        self.cast += packet.len() as u64;
        self.tracer.occluded_packet(packet)
    }

    pub fn closest_hit(&mut self, origin: Vec3, dir: Vec3, tmax: f32) -> Option<f32> {
        self.cast += 1;
        self.tracer.closest_hit(origin, dir, tmax)
    }
}
