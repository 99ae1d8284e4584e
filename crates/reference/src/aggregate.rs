//! The aggregate: every scene triangle in an eight-wide compressed BVH (obvhs), answering
//! "is anything on this segment?" and "where is the nearest hit?". [`Rays`] is the handle an
//! estimator casts through: it counts every ray where it is cast.

use std::time::Duration;

use glam::Vec3;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::Ray;
use obvhs::rt_triangle::RtTriangle;
use penumbra_scene::Aabb;

use crate::extents::{a, obvhs_triangles, ray_extents};
use crate::flat::FlatBvh;
use crate::packet::{Packet, PacketBvh};

pub struct Tracer {
    bvh: Option<CwBvh>,
    /// The binary BVH the hard-shadow packets walk ([`crate::packet`]).
    packets: PacketBvh,
    /// Triangles in BVH primitive order.
    tris: Vec<RtTriangle>,
    pub bounds: Aabb,
    /// Farther than anything in the scene (for directional lights).
    pub far: f32,
}

impl Tracer {
    pub fn new(triangles_ws: &[[Vec3; 3]]) -> Tracer {
        let bounds = Aabb::from_points(triangles_ws.iter().flatten().copied());
        let far = ray_extents(&bounds);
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
            packets: PacketBvh::new(FlatBvh::new(triangles_ws)),
            tris: ordered,
            bounds,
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

    /// The nearest hit within (0, tmax), if any: its distance and the index of the triangle
    /// hit, in the order of the triangles the tracer was built from (so a scene's
    /// `triangles_ws()` order, where each object's triangles follow the previous object's).
    pub fn closest_hit_triangle(&self, origin: Vec3, dir: Vec3, tmax: f32) -> Option<(f32, usize)> {
        let bvh = self.bvh.as_ref()?;
        let ray = Ray::new(a(origin), a(dir), 0.0, tmax);
        let mut hit = obvhs::ray::RayHit::none();
        if !bvh.ray_traverse(ray, &mut hit, |r, id| self.tris[id].intersect(r)) {
            return None;
        }
        // `primitive_id` indexes `tris` (BVH order); `primitive_indices` maps it back to the
        // input order.
        let input = *bvh.primitive_indices.get(hit.primitive_id as usize)?;
        Some((hit.t, input as usize))
    }

    /// Where rays from surface point `p` on a facet with normal `n` (turned to the side the
    /// rays leave) start: Wächter & Binder's offset ([`crate::geometric::offset_origin`]).
    pub fn origin(&self, p: Vec3, n: Vec3) -> Vec3 {
        crate::geometric::offset_origin(p, n)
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

    /// [`Tracer::closest_hit_triangle`], counted.
    pub fn closest_hit_triangle(
        &mut self,
        origin: Vec3,
        dir: Vec3,
        tmax: f32,
    ) -> Option<(f32, usize)> {
        self.cast += 1;
        self.tracer.closest_hit_triangle(origin, dir, tmax)
    }
}
