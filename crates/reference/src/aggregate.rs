//! The aggregate: every scene triangle in one binary BVH (obvhs's PLOC builder, the same tree
//! the GPU walks), answering "is anything on this segment?" and "where is the nearest hit?"
//! for packets of up to [`crate::LANES`] rays ([`crate::packet`]); a single ray is a packet of one.
//! [`Rays`] is the handle an estimator casts through: it counts every ray where it is cast.

use glam::Vec3;
use penumbra_scene::Aabb;

use crate::extents::ray_extents;
use crate::flat::FlatBvh;
use crate::packet::{Nearest, Packet, PacketBvh};

/// The ground truth's ray-tracing aggregate: a BVH over a fixed set of world-space triangles,
/// answering occlusion and nearest-hit queries for single rays and packets. Immutable once
/// built, so one tracer serves every thread.
pub struct Tracer {
    /// The binary BVH every query walks ([`crate::packet`]).
    packets: PacketBvh,
    /// World-space box around every triangle it was built from (empty for none).
    pub bounds: Aabb,
    /// Farther than anything in the scene (for directional lights).
    pub far: f32,
}

impl Tracer {
    /// Builds the BVH over `triangles_ws` (world space; a scene's `triangles_ws()`), whose
    /// order is the one [`Tracer::closest_hit_triangle`] reports indices in. An empty slice
    /// gives a tracer that hits nothing.
    pub fn new(triangles_ws: &[[Vec3; 3]]) -> Tracer {
        let bounds = Aabb::from_points(triangles_ws.iter().flatten().copied());
        Tracer {
            packets: PacketBvh::new(FlatBvh::new(triangles_ws)),
            bounds,
            far: ray_extents(&bounds),
        }
    }

    /// Bytes held by the BVH and its triangles.
    pub fn memory_bytes(&self) -> usize {
        self.packets.memory_bytes()
    }

    /// Which of the packet's rays are occluded (bit k: lane k), as [`Tracer::occluded`]
    /// answers for each.
    pub fn occluded_packet(&self, packet: &Packet) -> u64 {
        self.packets.occluded(packet)
    }

    /// The nearest hit of each of the packet's rays, as [`Tracer::closest_hit_triangle`]
    /// answers for each.
    pub fn closest_packet(&self, packet: &Packet) -> Nearest {
        self.packets.closest(packet)
    }

    /// True if anything lies on the ray within (0, tmax).
    pub fn occluded(&self, origin: Vec3, dir: Vec3, tmax: f32) -> bool {
        let mut p = Packet::default();
        p.push(origin, dir, tmax);
        self.occluded_packet(&p) & 1 == 1
    }

    /// Distance to the nearest hit within (0, tmax), if any.
    pub fn closest_hit(&self, origin: Vec3, dir: Vec3, tmax: f32) -> Option<f32> {
        self.closest_hit_triangle(origin, dir, tmax).map(|h| h.0)
    }

    /// The nearest hit within (0, tmax), if any: its distance and the index of the triangle
    /// hit, in the order of the triangles the tracer was built from (so a scene's
    /// `triangles_ws()` order, where each object's triangles follow the previous object's).
    pub fn closest_hit_triangle(&self, origin: Vec3, dir: Vec3, tmax: f32) -> Option<(f32, usize)> {
        let mut p = Packet::default();
        p.push(origin, dir, tmax);
        self.closest_packet(&p)
            .hit(0)
            .map(|(t, tri)| (t, tri as usize))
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
    /// The aggregate the rays are cast into.
    pub(crate) tracer: &'t Tracer,
    /// Rays cast so far through this handle.
    pub cast: u64,
}

impl Rays<'_> {
    /// [`Tracer::occluded`], counted: is anything on the ray within (0, tmax)?
    pub fn occluded(&mut self, origin: Vec3, dir: Vec3, tmax: f32) -> bool {
        self.cast += 1;
        self.tracer.occluded(origin, dir, tmax)
    }

    /// The packet's occluded rays ([`Tracer::occluded_packet`]), each counted.
    pub fn occluded_packet(&mut self, packet: &Packet) -> u64 {
        self.cast += packet.len() as u64;
        self.tracer.occluded_packet(packet)
    }

    /// The packet's nearest hits ([`Tracer::closest_packet`]), each ray counted.
    pub fn closest_packet(&mut self, packet: &Packet) -> Nearest {
        self.cast += packet.len() as u64;
        self.tracer.closest_packet(packet)
    }

    /// [`Tracer::closest_hit`], counted: the distance to the nearest hit within (0, tmax).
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
