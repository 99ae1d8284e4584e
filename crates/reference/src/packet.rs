//! Packet traversal for coherent shadow rays: up to [`LANES`] rays (an 8 × 8 tile of pixels
//! towards one light) walk the binary BVH ([`FlatBvh`]) together. Each node's box is tested
//! against every live ray of the packet at once (structure-of-arrays lanes, vectorised by the
//! compiler; AVX2 where the CPU has it, chosen at run time), so a node shared by the tile's rays
//! is fetched and decoded once instead of once per ray, and a ray leaves the packet as soon as
//! it is found occluded. This is the reference's hard-shadow path; single rays (area samples,
//! AO) keep the eight-wide compressed BVH of [`crate::Tracer`].
//!
//! The triangle test is obvhs's `RtTriangle::intersect` (Möller–Trumbore in madmann91's layout)
//! written out per lane with the same operations in the same order, so a packet's distances
//! equal obvhs's single-ray query's bit for bit (a test holds it to that), with one difference:
//! a hit counts at 0 < t (obvhs takes t = 0, and −0: a ray starting on a triangle's plane
//! would be stopped by it, as the GPU's watertight test, strict too, is not).

use glam::Vec3;
use obvhs::ray::safe_inverse;
use obvhs::rt_triangle::RtTriangle;

use crate::extents::a;
use crate::flat::{FlatBvh, FlatNode};

/// Rays per packet: one 8 × 8 tile.
pub const LANES: usize = 64;

/// Up to [`LANES`] rays in structure-of-arrays form.
#[derive(Clone)]
pub struct Packet {
    o: [[f32; LANES]; 3],
    d: [[f32; LANES]; 3],
    inv: [[f32; LANES]; 3],
    tmax: [f32; LANES],
    len: usize,
}

impl Default for Packet {
    fn default() -> Packet {
        Packet {
            o: [[0.0; LANES]; 3],
            d: [[0.0; LANES]; 3],
            inv: [[0.0; LANES]; 3],
            tmax: [0.0; LANES],
            len: 0,
        }
    }
}

impl Packet {
    /// Rays pushed so far (lanes 0 to `len() − 1`).
    pub fn len(&self) -> usize {
        self.len
    }

    /// True before the first [`Packet::push`] (a query on it casts nothing).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Drops every ray, for the packet to be filled again from lane 0.
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Adds the ray `o + t d`, 0 < t < `tmax`; returns its lane. Panics past [`LANES`] rays.
    pub fn push(&mut self, o: Vec3, d: Vec3, tmax: f32) -> usize {
        let k = self.len;
        assert!(k < LANES, "a packet holds {LANES} rays");
        for a in 0..3 {
            self.o[a][k] = o[a];
            self.d[a][k] = d[a];
            // obvhs's reciprocal: never infinite, so box tests never meet 0 × ∞.
            self.inv[a][k] = safe_inverse(d[a]);
        }
        self.tmax[k] = tmax;
        self.len += 1;
        k
    }

    fn lanes(&self) -> u64 {
        if self.len == LANES {
            u64::MAX
        } else {
            (1u64 << self.len) - 1
        }
    }
}

/// A triangle as obvhs's `RtTriangle` keeps it: `v0`, `e1 = v0 − v1`, `e2 = v2 − v0`,
/// `ng = e1 × e2`.
#[derive(Clone, Copy, Debug)]
struct Tri {
    v0: [f32; 3],
    e1: [f32; 3],
    e2: [f32; 3],
    ng: [f32; 3],
}

/// glam's cross product, component for component.
fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - b[1] * a[2],
        a[2] * b[0] - b[2] * a[0],
        a[0] * b[1] - b[0] * a[1],
    ]
}

/// The binary BVH and its triangles, laid out for [`PacketBvh::occluded`] and
/// [`PacketBvh::closest`].
pub struct PacketBvh {
    nodes: Vec<FlatNode>,
    tris: Vec<Tri>,
    /// Per triangle (leaf order), its index in the triangles the BVH was built from.
    prims: Vec<u32>,
    depth: usize,
}

/// The nearest hits of a packet's rays: per lane the distance and the hit triangle's index in
/// the input order (`f32::INFINITY` and `u32::MAX` where a ray hits nothing before its t_max).
#[derive(Clone, Copy)]
pub struct Nearest {
    /// Per lane, the distance along the ray to its nearest hit.
    t: [f32; LANES],
    /// Per lane, the index of the triangle hit, in input order.
    triangle: [u32; LANES],
}

impl Nearest {
    /// No lane hits anything.
    pub const NONE: Nearest = Nearest {
        t: [f32::INFINITY; LANES],
        triangle: [u32::MAX; LANES],
    };

    /// Lane `k`'s nearest hit: its distance and input-order triangle, None where it hit nothing.
    pub fn hit(&self, k: usize) -> Option<(f32, u32)> {
        (self.triangle[k] != u32::MAX).then_some((self.t[k], self.triangle[k]))
    }
}

impl PacketBvh {
    /// Takes over `bvh`'s nodes; each triangle is obvhs's `RtTriangle` of its corners.
    pub fn new(bvh: FlatBvh) -> PacketBvh {
        let tris = bvh
            .triangles
            .iter()
            .map(|t| {
                let [v0, v1, v2] = t.map(|v| a(Vec3::new(v[0], v[1], v[2])));
                let r = RtTriangle::new(v0, v1, v2);
                Tri {
                    v0: r.v0.to_array(),
                    e1: r.e1.to_array(),
                    e2: r.e2.to_array(),
                    ng: r.ng.to_array(),
                }
            })
            .collect();
        PacketBvh {
            depth: bvh.depth as usize,
            nodes: bvh.nodes,
            tris,
            prims: bvh.primitive_indices,
        }
    }

    /// Bytes held by the nodes, triangles and their input indices.
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * size_of::<FlatNode>()
            + self.tris.len() * size_of::<Tri>()
            + self.prims.len() * 4
    }

    /// The nearest hit of each of the packet's rays at 0 < t < t_max (obvhs's closest-hit
    /// query, lane by lane: the same distance to the bit, as the minimum over the same
    /// triangles' same arithmetic).
    pub fn closest(&self, p: &Packet) -> Nearest {
        if p.is_empty() || self.nodes.is_empty() {
            return Nearest::NONE;
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.closest_avx2(p) };
        }
        self.walk_closest(p)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn closest_avx2(&self, p: &Packet) -> Nearest {
        self.walk_closest(p)
    }

    /// An inner node's two children, each with the rays `hits` says enter it, the nearer along
    /// `d0` (the packet's first ray) first: both walks visit them in that order.
    #[inline(always)]
    fn children(
        &self,
        n: &FlatNode,
        d0: [f32; 3],
        hits: impl Fn(&FlatNode) -> u64,
    ) -> [(u32, u64); 2] {
        let (a, b) = (n.first, n.first + 1);
        let (na, nb) = (&self.nodes[a as usize], &self.nodes[b as usize]);
        let toward_b: f32 = (0..3)
            .map(|k| d0[k] * ((nb.min[k] + nb.max[k]) - (na.min[k] + na.max[k])))
            .sum();
        let (ma, mb) = (hits(na), hits(nb));
        if toward_b >= 0.0 {
            [(a, ma), (b, mb)]
        } else {
            [(b, mb), (a, ma)]
        }
    }

    /// The nearest-hit traversal: as [`PacketBvh::walk`], with each lane's t_max shrinking to
    /// its nearest hit so far, and a popped node's box tested again against those.
    #[inline(always)]
    fn walk_closest(&self, p: &Packet) -> Nearest {
        let mut near = Nearest::NONE;
        let mut tmax = p.tmax;
        let root = box_hits_within(&self.nodes[0], p, &tmax, p.lanes());
        let mut stack: Vec<(u32, u64)> = Vec::with_capacity(self.depth + 2);
        stack.push((0, root));
        let d0 = [p.d[0][0], p.d[1][0], p.d[2][0]];
        while let Some((i, mask)) = stack.pop() {
            let n = &self.nodes[i as usize];
            let mask = box_hits_within(n, p, &tmax, mask);
            if mask == 0 {
                continue;
            }
            if n.count > 0 {
                let first = n.first as usize;
                for (j, t) in self.tris[first..first + n.count as usize]
                    .iter()
                    .enumerate()
                {
                    nearest_hits(t, p, mask, &mut tmax, &mut near, self.prims[first + j]);
                }
                continue;
            }
            let [near, far] = self.children(n, d0, |c| box_hits_within(c, p, &tmax, mask));
            for child in [far, near] {
                if child.1 != 0 {
                    stack.push(child);
                }
            }
        }
        near
    }

    /// Which of the packet's rays meet a triangle at 0 < t < t_max (bit k: lane k).
    pub fn occluded(&self, p: &Packet) -> u64 {
        if p.is_empty() || self.nodes.is_empty() {
            return 0;
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.occluded_avx2(p) };
        }
        self.walk(p)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn occluded_avx2(&self, p: &Packet) -> u64 {
        self.walk(p)
    }

    /// The traversal: children's boxes are tested when their parent is visited, so the stack
    /// holds each pending node with the rays known to enter it.
    #[inline(always)]
    fn walk(&self, p: &Packet) -> u64 {
        let mut alive = box_hits(&self.nodes[0], p, p.lanes());
        let mut occluded = 0u64;
        let mut stack: Vec<(u32, u64)> = Vec::with_capacity(self.depth + 2);
        stack.push((0, alive));
        // The first ray's direction orders the children: nearer along it first.
        let d0 = [p.d[0][0], p.d[1][0], p.d[2][0]];
        while let Some((i, mask)) = stack.pop() {
            let mut mask = mask & alive;
            if mask == 0 {
                continue;
            }
            let n = &self.nodes[i as usize];
            if n.count > 0 {
                for t in &self.tris[n.first as usize..(n.first + n.count) as usize] {
                    let hit = tri_hits(t, p, mask);
                    occluded |= hit;
                    alive &= !hit;
                    mask &= !hit;
                    if mask == 0 {
                        break;
                    }
                }
                if alive == 0 {
                    break;
                }
                continue;
            }
            let [near, far] = self.children(n, d0, |c| box_hits(c, p, mask));
            for child in [far, near] {
                if child.1 != 0 {
                    stack.push(child);
                }
            }
        }
        occluded
    }
}

#[inline(always)]
fn mn(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

#[inline(always)]
fn mx(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

/// The lanes of `mask` for which `hit` holds (bit k: lane k), evaluated eight lanes at a time
/// (a chunk without a live lane is skipped; within one, every lane is computed, so the loop
/// vectorises).
#[inline(always)]
fn lanes_where(mask: u64, hit: impl Fn(usize) -> bool) -> u64 {
    let mut bits = 0u64;
    for chunk in 0..LANES / 8 {
        if (mask >> (chunk * 8)) & 0xff == 0 {
            continue;
        }
        let mut byte = 0u8;
        for j in 0..8 {
            byte |= (hit(chunk * 8 + j) as u8) << j;
        }
        bits |= (byte as u64) << (chunk * 8);
    }
    bits & mask
}

/// Slab test of every lane against the node's box (bit k: lane k's segment meets it). The far
/// distance is widened by 2γ₃ (Ize, "Robust BVH ray traversal") so rounding never culls a box
/// a ray grazes.
#[inline(always)]
fn box_hits(n: &FlatNode, p: &Packet, mask: u64) -> u64 {
    box_hits_within(n, p, &p.tmax, mask)
}

/// [`box_hits`] with each lane's segment ending at `tmax` (the nearest-hit walk's).
#[inline(always)]
fn box_hits_within(n: &FlatNode, p: &Packet, tmax: &[f32; LANES], mask: u64) -> u64 {
    lanes_where(mask, |k| {
        let mut tn = 0.0f32;
        let mut tf = tmax[k];
        for a in 0..3 {
            let t0 = (n.min[a] - p.o[a][k]) * p.inv[a][k];
            let t1 = (n.max[a] - p.o[a][k]) * p.inv[a][k];
            tn = mx(tn, mn(t0, t1));
            tf = mn(tf, mx(t0, t1));
        }
        tn <= tf * 1.000_000_4
    })
}

/// obvhs's `RtTriangle::intersect` for every lane, then the occlusion query's `t < t_max`.
/// The test is written out here rather than through [`tri_test`]: measured on
/// `examples/models.toml`, the call (returning a pair) vectorised worse, 21 against 32 Mrays/s.
#[inline(always)]
fn tri_hits(t: &Tri, p: &Packet, mask: u64) -> u64 {
    lanes_where(mask, |k| {
        let d = [p.d[0][k], p.d[1][k], p.d[2][k]];
        let c = [
            t.v0[0] - p.o[0][k],
            t.v0[1] - p.o[1][k],
            t.v0[2] - p.o[2][k],
        ];
        let r = cross(d, c);
        let inv_det = 1.0 / (t.ng[0] * d[0] + t.ng[1] * d[1] + t.ng[2] * d[2]);
        let u = (r[0] * t.e2[0] + r[1] * t.e2[1] + r[2] * t.e2[2]) * inv_det;
        let v = (r[0] * t.e1[0] + r[1] * t.e1[1] + r[2] * t.e1[2]) * inv_det;
        let w = 1.0 - u - v;
        let signs = (u.to_bits() | v.to_bits() | w.to_bits()) & 0x8000_0000;
        let tt = (t.ng[0] * c[0] + t.ng[1] * c[1] + t.ng[2] * c[2]) * inv_det;
        inv_det != 0.0 && signs == 0 && tt > 0.0 && tt < p.tmax[k]
    })
}

/// The nearest-hit walk's triangle test: each live lane that meets triangle `t` (input index
/// `id`) nearer than its `tmax` takes it as its nearest hit so far (strictly nearer, as obvhs's
/// traversal takes a hit).
#[inline(always)]
fn nearest_hits(
    t: &Tri,
    p: &Packet,
    mask: u64,
    tmax: &mut [f32; LANES],
    near: &mut Nearest,
    id: u32,
) {
    for chunk in 0..LANES / 8 {
        if (mask >> (chunk * 8)) & 0xff == 0 {
            continue;
        }
        let mut tt = [0.0f32; 8];
        for (j, x) in tt.iter_mut().enumerate() {
            *x = tri_distance(t, p, chunk * 8 + j);
        }
        for (j, &x) in tt.iter().enumerate() {
            let k = chunk * 8 + j;
            if mask >> k & 1 == 1 && x > 0.0 && x < tmax[k] {
                tmax[k] = x;
                near.t[k] = x;
                near.triangle[k] = id;
            }
        }
    }
}

/// The distance along lane `k` to triangle `t` (obvhs's `RtTriangle::intersect`, operation for
/// operation), or −1 where the ray misses it.
#[inline(always)]
fn tri_distance(t: &Tri, p: &Packet, k: usize) -> f32 {
    let (tt, valid) = tri_test(t, p, k);
    if valid && tt > 0.0 { tt } else { -1.0 }
}

/// obvhs's `RtTriangle::intersect` on lane `k` without its branch: the plane distance, and
/// whether the ray meets the triangle (inside all three edges, not parallel).
#[inline(always)]
fn tri_test(t: &Tri, p: &Packet, k: usize) -> (f32, bool) {
    let d = [p.d[0][k], p.d[1][k], p.d[2][k]];
    let c = [
        t.v0[0] - p.o[0][k],
        t.v0[1] - p.o[1][k],
        t.v0[2] - p.o[2][k],
    ];
    let r = cross(d, c);
    let inv_det = 1.0 / (t.ng[0] * d[0] + t.ng[1] * d[1] + t.ng[2] * d[2]);
    let u = (r[0] * t.e2[0] + r[1] * t.e2[1] + r[2] * t.e2[2]) * inv_det;
    let v = (r[0] * t.e1[0] + r[1] * t.e1[1] + r[2] * t.e1[2]) * inv_det;
    let w = 1.0 - u - v;
    let signs = (u.to_bits() | v.to_bits() | w.to_bits()) & 0x8000_0000;
    let tt = (t.ng[0] * c[0] + t.ng[1] * c[1] + t.ng[2] * c[2]) * inv_det;
    (tt, inv_det != 0.0 && signs == 0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Rng, Tracer};
    use penumbra_scene::Mesh;

    fn scene() -> Vec<[Vec3; 3]> {
        let parts = [
            (Mesh::sphere(0.7, 24, 12), Vec3::new(0.3, 1.0, 0.0)),
            (Mesh::torus(0.8, 0.2, 24, 12), Vec3::new(-0.5, 0.4, 0.5)),
            (Mesh::cuboid(Vec3::splat(0.6), 1), Vec3::new(0.8, 0.3, -0.8)),
            (Mesh::plane(6.0, 6.0, 4), Vec3::ZERO),
        ];
        let mut out = Vec::new();
        for (m, at) in parts {
            out.extend(m.triangles().map(|t| t.map(|p| p + at)));
        }
        out
    }

    /// obvhs's own eight-wide BVH and single-ray queries, built here as the oracle the packets
    /// are held to (the reference itself keeps one BVH, the binary one).
    struct Oracle {
        bvh: obvhs::cwbvh::CwBvh,
        tris: Vec<RtTriangle>,
    }

    impl Oracle {
        fn new(triangles: &[[Vec3; 3]]) -> Oracle {
            let tris = crate::extents::obvhs_triangles(triangles);
            let bvh = obvhs::cwbvh::builder::build_cwbvh_from_tris(
                &tris,
                obvhs::BvhBuildParams::medium_build(),
                &mut std::time::Duration::default(),
            );
            let ordered = bvh
                .primitive_indices
                .iter()
                .map(|&i| RtTriangle::from(&tris[i as usize]))
                .collect();
            Oracle { bvh, tris: ordered }
        }

        fn occluded(&self, o: Vec3, d: Vec3, tmax: f32) -> bool {
            let ray = obvhs::ray::Ray::new(a(o), a(d), 0.0, tmax);
            !self
                .bvh
                .ray_traverse_miss(ray, |r, id| self.tris[id].intersect(r))
        }

        /// The nearest hit's distance and input-order triangle.
        fn closest(&self, o: Vec3, d: Vec3, tmax: f32) -> Option<(f32, u32)> {
            let ray = obvhs::ray::Ray::new(a(o), a(d), 0.0, tmax);
            let mut hit = obvhs::ray::RayHit::none();
            self.bvh
                .ray_traverse(ray, &mut hit, |r, id| self.tris[id].intersect(r))
                .then(|| (hit.t, self.bvh.primitive_indices[hit.primitive_id as usize]))
        }
    }

    /// Packets answer exactly as obvhs's single rays do: coherent packets (a tile of floor
    /// points towards one light, the reference's case), incoherent ones (random segments), and
    /// partly filled ones. Exact, not approximate: the per-lane triangle test is obvhs's. The
    /// nearest hits too: the same distance to the bit (the same triangle, or one at exactly
    /// the same distance: an edge shared by two).
    #[test]
    fn packets_agree_with_single_rays() {
        let tris = scene();
        let tracer = Tracer::new(&tris);
        let oracle = Oracle::new(&tris);
        // The portable walks (what a CPU without AVX2 runs), beside the dispatching ones.
        let portable = PacketBvh::new(FlatBvh::new(&tris));
        let mut rng = Rng::new(3);
        let mut r = |s: f32| (rng.next_f32() * 2.0 - 1.0) * s;
        let (mut hits, mut rays) = (0u32, 0u32);
        for case in 0..600 {
            let mut p = Packet::default();
            let mut want = 0u64;
            let mut want_near = Vec::new();
            let light = Vec3::new(r(2.0), 3.0 + r(1.0), r(2.0));
            let centre = Vec3::new(r(2.5), 0.001, r(2.5));
            let n = match case % 3 {
                0 => LANES,
                1 => 1 + (case % LANES),
                _ => LANES,
            };
            for _ in 0..n {
                let (o, target) = if case % 3 == 2 {
                    let o = Vec3::new(r(2.0), r(2.0).abs() + 0.05, r(2.0));
                    (o, Vec3::new(r(2.0), r(2.0) + 1.0, r(2.0)))
                } else {
                    (centre + Vec3::new(r(0.3), 0.0, r(0.3)), light)
                };
                let d = (target - o).normalize();
                let tmax = o.distance(target);
                let k = p.push(o, d, tmax);
                want |= (oracle.occluded(o, d, tmax) as u64) << k;
                want_near.push(oracle.closest(o, d, tmax));
            }
            let got = tracer.occluded_packet(&p);
            assert_eq!(got, want, "case {case}: {got:#x} vs {want:#x}");
            assert_eq!(portable.walk(&p), want, "case {case}, portable walk");
            for (near, name) in [
                (tracer.closest_packet(&p), "dispatching"),
                (portable.walk_closest(&p), "portable"),
            ] {
                for (k, w) in want_near.iter().enumerate() {
                    let got = near.hit(k).map(|h| h.0);
                    assert_eq!(got, w.map(|w| w.0), "case {case}, lane {k}, {name} walk");
                    if let Some((t, id)) = w
                        && near.triangle[k] != *id
                    {
                        let other = RtTriangle::from(
                            &crate::extents::obvhs_triangles(&[tris[near.triangle[k] as usize]])[0],
                        );
                        let ray = obvhs::ray::Ray::new(
                            a(Vec3::new(p.o[0][k], p.o[1][k], p.o[2][k])),
                            a(Vec3::new(p.d[0][k], p.d[1][k], p.d[2][k])),
                            0.0,
                            p.tmax[k],
                        );
                        assert_eq!(other.intersect(&ray), *t, "case {case}, lane {k}");
                    }
                }
            }
            hits += want.count_ones();
            rays += n as u32;
        }
        assert!(
            hits > rays / 10 && hits < rays * 9 / 10,
            "a mix of hits and misses: {hits} of {rays}"
        );
        assert_eq!(tracer.occluded_packet(&Packet::default()), 0);
    }
}
