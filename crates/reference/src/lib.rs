//! penumbra's ground truth: a CPU ray tracer over every scene triangle (an eight-wide
//! compressed BVH from `obvhs`, rayon across cores) that answers, for the rasteriser's own
//! surface points, how much of each light they see.
//!
//! * **hard visibility**: one ray to the emitter's centre;
//! * **area visibility**: the fraction of the emitter, by solid angle, that is unoccluded, from
//!   stratified samples (jittered `k × k` grid over the cone the emitter subtends);
//! * **ambient occlusion**: Zhukov obscurance, cosine-weighted hemisphere rays, with the
//!   falloff ρ of TECHNIQUES.md §6.
//!
//! Rays start at `p + n · epsilon`, with `epsilon` = 1e-4 × the scene's bounding-box diagonal
//! (1.4 mm in the 14 m default scene): far below any modelled feature (the default scene's
//! thinnest gap is 4 cm), far above f32 position noise. Everything is deterministic: the
//! sample pattern depends only on the pixel, the light and the seed.

use std::time::Duration;

use glam::Vec3;
use glam_bvh::Vec3A;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::Ray;
use obvhs::rt_triangle::RtTriangle;
use obvhs::triangle::Triangle;
use penumbra_scene::{Aabb, Light, LightKind};
use rayon::prelude::*;

/// The workspace's Vec3 as obvhs's Vec3A.
fn a(v: Vec3) -> Vec3A {
    Vec3A::new(v.x, v.y, v.z)
}

/// Ray origins are offset by this fraction of the scene's bounding-box diagonal.
pub const EPSILON_FRACTION: f32 = 1e-4;

pub struct Tracer {
    bvh: Option<CwBvh>,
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
        let diag = if bounds.is_empty() {
            1.0
        } else {
            bounds.extent().length().max(1e-6)
        };
        let tris: Vec<Triangle> = triangles_ws
            .iter()
            .map(|t| Triangle {
                v0: a(t[0]),
                v1: a(t[1]),
                v2: a(t[2]),
            })
            .collect();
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
            tris: ordered,
            bounds,
            epsilon: diag * EPSILON_FRACTION,
            far: diag * 4.0 + bounds.max.abs().max_element() * 2.0,
        }
    }

    /// Bytes held by the BVH and its triangles.
    pub fn memory_bytes(&self) -> usize {
        let nodes = self.bvh.as_ref().map_or(0, |b| {
            b.nodes.len() * size_of::<obvhs::cwbvh::node::CwBvhNode>()
                + b.primitive_indices.len() * 4
        });
        nodes + self.tris.len() * size_of::<RtTriangle>()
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

    fn origin(&self, p: Vec3, n: Vec3) -> Vec3 {
        p + n * self.epsilon
    }

    /// One ray to the light's centre: 1 lit, 0 shadowed.
    pub fn hard_visibility(&self, light: &Light, p: Vec3, n: Vec3) -> f32 {
        let o = self.origin(p, n);
        let (dir, tmax) = match light.kind {
            LightKind::Directional => (-light.direction_ws, self.far),
            _ => {
                let d = light.position_ws - o;
                let len = d.length();
                if len <= 0.0 {
                    return 1.0;
                }
                (d / len, len)
            }
        };
        if self.occluded(o, dir, tmax) {
            0.0
        } else {
            1.0
        }
    }

    /// The fraction of the emitter, by solid angle, that `p` sees, from `samples` stratified
    /// directions within the cone the emitter subtends. Emitters without extent give the hard
    /// visibility.
    pub fn area_visibility(&self, light: &Light, p: Vec3, n: Vec3, samples: u32, seed: u64) -> f32 {
        let o = self.origin(p, n);
        let (axis, sin_max, sphere) = match light.kind {
            LightKind::Directional => {
                let a = light.angular_radius_deg.to_radians();
                (-light.direction_ws, a.sin(), None)
            }
            _ => {
                let d = light.position_ws - o;
                let dist = d.length();
                if light.radius <= 0.0 || dist <= light.radius {
                    return self.hard_visibility(light, p, n);
                }
                (
                    d / dist,
                    light.radius / dist,
                    Some((light.position_ws, light.radius)),
                )
            }
        };
        if sin_max <= 0.0 || samples <= 1 {
            return self.hard_visibility(light, p, n);
        }
        let cos_max = (1.0 - sin_max * sin_max).max(0.0).sqrt();
        let (t, b) = axis.any_orthonormal_pair();
        let mut rng = Rng::new(seed);
        let mut lit = 0u32;
        for i in 0..samples {
            let (u, v) = stratified(i, samples, &mut rng);
            // Uniform in solid angle over the cone: cos θ uniform in [cos_max, 1].
            let cos_t = 1.0 - u * (1.0 - cos_max);
            let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
            let phi = std::f32::consts::TAU * v;
            let dir =
                (t * (sin_t * phi.cos()) + b * (sin_t * phi.sin()) + axis * cos_t).normalize();
            let tmax = match sphere {
                Some((c, r)) => ray_sphere_near(o, dir, c, r).unwrap_or_else(|| (c - o).dot(dir)),
                None => self.far,
            };
            if !self.occluded(o, dir, tmax) {
                lit += 1;
            }
        }
        lit as f32 / samples as f32
    }

    /// Obscurance W(p) = (1/π) ∫ ρ(d(p, ω)) cos θ dω over the hemisphere around `n`, estimated
    /// with `samples` cosine-weighted stratified rays (so W is the mean of ρ over them).
    pub fn ambient_occlusion(
        &self,
        p: Vec3,
        n: Vec3,
        falloff: Falloff,
        samples: u32,
        seed: u64,
    ) -> f32 {
        let o = self.origin(p, n);
        let (t, b) = n.any_orthonormal_pair();
        let mut rng = Rng::new(seed);
        let mut sum = 0.0;
        let samples = samples.max(1);
        for i in 0..samples {
            let (u, v) = stratified(i, samples, &mut rng);
            // Cosine-weighted: r = sqrt(u) on the disk, lifted to the hemisphere.
            let r = u.sqrt();
            let phi = std::f32::consts::TAU * v;
            let z = (1.0 - u).max(0.0).sqrt();
            let dir = (t * (r * phi.cos()) + b * (r * phi.sin()) + n * z).normalize();
            let d = self.closest_hit(o, dir, falloff.max_distance());
            sum += falloff.rho(d);
        }
        sum / samples as f32
    }
}

/// The obscurance falloff ρ(L): 0 at L = 0, rising to 1 at `l_max`, 1 beyond it and for no hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Falloff {
    Step {
        l_max: f32,
    },
    Linear {
        l_max: f32,
    },
    Sqrt {
        l_max: f32,
    },
    /// 1 − e^(−τ L), cut to 1 at `l_max`.
    Exp {
        l_max: f32,
        tau: f32,
    },
}

impl Falloff {
    pub fn max_distance(&self) -> f32 {
        match *self {
            Falloff::Step { l_max }
            | Falloff::Linear { l_max }
            | Falloff::Sqrt { l_max }
            | Falloff::Exp { l_max, .. } => l_max,
        }
    }
    pub fn rho(&self, hit: Option<f32>) -> f32 {
        let Some(l) = hit else { return 1.0 };
        let l_max = self.max_distance();
        if l >= l_max {
            return 1.0;
        }
        match *self {
            Falloff::Step { .. } => 0.0,
            Falloff::Linear { .. } => l / l_max,
            Falloff::Sqrt { .. } => (l / l_max).sqrt(),
            Falloff::Exp { tau, .. } => 1.0 - (-tau * l).exp(),
        }
    }
}

fn ray_sphere_near(o: Vec3, d: Vec3, c: Vec3, r: f32) -> Option<f32> {
    let oc = o - c;
    let b = oc.dot(d);
    let cc = oc.length_squared() - r * r;
    let disc = b * b - cc;
    if disc < 0.0 {
        return None;
    }
    let t = -b - disc.sqrt();
    (t > 0.0).then_some(t)
}

/// Sample `i` of `n` in the unit square: a jittered k × k grid when n = k², otherwise n
/// strata along u with v uniformly random.
fn stratified(i: u32, n: u32, rng: &mut Rng) -> (f32, f32) {
    let k = (n as f32).sqrt().round() as u32;
    if k * k == n {
        let (a, b) = (i % k, i / k);
        (
            (a as f32 + rng.next_f32()) / k as f32,
            (b as f32 + rng.next_f32()) / k as f32,
        )
    } else {
        ((i as f32 + rng.next_f32()) / n as f32, rng.next_f32())
    }
}

/// A small PCG-style generator (O'Neill's PCG32): deterministic, seeded per pixel and light.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        let mut r = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03);
        r.next_u32();
        r
    }
    pub fn next_u32(&mut self) -> u32 {
        let old = self.0;
        self.0 = old
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }
    /// Uniform in [0, 1).
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
    }
}

/// The seed of one pixel's samples for one light.
pub fn pixel_seed(seed: u64, pixel: usize, light: usize) -> u64 {
    seed ^ ((pixel as u64) << 8) ^ (light as u64).wrapping_mul(0x1000_0000_01B3)
}

/// What to trace per pixel and light.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// One ray to the emitter's centre.
    Hard,
    /// Stratified samples over the emitter (this many).
    Area { samples: u32 },
}

/// The rasteriser's surface points of a frame: one position and normal per pixel (NaN where
/// no surface), rows of `width` pixels.
#[derive(Clone, Copy)]
pub struct Surfaces<'a> {
    pub width: usize,
    pub positions: &'a [[f32; 3]],
    pub normals: &'a [[f32; 3]],
}

/// Per-pixel reference visibility for a frame: `lights` values per pixel (pixel-major), NaN
/// where there is no surface. Rows are traced in parallel; `progress` is called once per row
/// finished (from several threads). Returns the values and the number of rays traced.
pub fn trace_frame(
    tracer: &Tracer,
    lights: &[Light],
    surfaces: Surfaces,
    quantity: Quantity,
    seed: u64,
    progress: &(dyn Fn() + Sync),
) -> (Vec<f32>, u64) {
    let Surfaces {
        width,
        positions,
        normals,
    } = surfaces;
    let l = lights.len();
    let mut out = vec![f32::NAN; positions.len() * l];
    if l == 0 || width == 0 {
        return (out, 0);
    }
    let rays: u64 = out
        .par_chunks_mut(width * l)
        .enumerate()
        .map(|(row, out_row)| {
            let mut rays = 0u64;
            for x in 0..width {
                let i = row * width + x;
                let (p, n) = (Vec3::from_array(positions[i]), Vec3::from_array(normals[i]));
                if !p.is_finite() || !n.is_finite() {
                    continue;
                }
                for (li, light) in lights.iter().enumerate() {
                    out_row[x * l + li] = match quantity {
                        Quantity::Hard => {
                            rays += 1;
                            tracer.hard_visibility(light, p, n)
                        }
                        Quantity::Area { samples } => {
                            rays += if has_extent(light) && samples > 1 {
                                samples as u64
                            } else {
                                1
                            };
                            tracer.area_visibility(light, p, n, samples, pixel_seed(seed, i, li))
                        }
                    };
                }
            }
            progress();
            rays
        })
        .sum();
    (out, rays)
}

/// Möller–Trumbore against every triangle, no acceleration structure: the test oracle the
/// BVH's answers are checked against (slow: O(triangles) per ray).
pub fn brute_force_occluded(tris: &[[Vec3; 3]], o: Vec3, d: Vec3, tmax: f32) -> bool {
    tris.iter()
        .any(|t| penumbra_scene::mesh::ray_triangle(o, d, *t).is_some_and(|t| t < tmax))
}

pub fn has_extent(light: &Light) -> bool {
    match light.kind {
        LightKind::Directional => light.angular_radius_deg > 0.0,
        _ => light.radius > 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use penumbra_scene::Mesh;

    fn tris_of(meshes: &[(Mesh, glam::Mat4)]) -> Vec<[Vec3; 3]> {
        let mut out = Vec::new();
        for (m, t) in meshes {
            out.extend(m.triangles().map(|tri| tri.map(|p| t.transform_point3(p))));
        }
        out
    }

    fn point_light(pos: Vec3, radius: f32) -> Light {
        Light {
            kind: LightKind::Point,
            position_ws: pos,
            direction_ws: Vec3::NEG_Y,
            radius,
            angular_radius_deg: 0.0,
            cone_angle_deg: 30.0,
            intensity: 1.0,
            color: Vec3::ONE,
        }
    }

    #[test]
    fn bvh_agrees_with_brute_force_on_random_rays() {
        let scene = [
            (
                Mesh::sphere(0.7, 24, 12),
                glam::Mat4::from_translation(Vec3::new(0.3, 1.0, 0.0)),
            ),
            (
                Mesh::torus(0.8, 0.2, 24, 12),
                glam::Mat4::from_translation(Vec3::new(-0.5, 0.4, 0.5)),
            ),
            (
                Mesh::cuboid(Vec3::splat(0.6), 1),
                glam::Mat4::from_translation(Vec3::new(0.8, 0.3, -0.8)),
            ),
            (Mesh::plane(6.0, 6.0, 1), glam::Mat4::IDENTITY),
        ];
        let tris = tris_of(&scene);
        let tracer = Tracer::new(&tris);
        let mut rng = Rng::new(7);
        let mut hits = 0;
        for _ in 0..4000 {
            let r = |rng: &mut Rng| rng.next_f32() * 4.0 - 2.0;
            let o = Vec3::new(r(&mut rng), r(&mut rng).abs() + 0.05, r(&mut rng));
            let target = Vec3::new(r(&mut rng), r(&mut rng) + 1.0, r(&mut rng));
            let d = (target - o).normalize();
            let tmax = o.distance(target);
            let a = tracer.occluded(o, d, tmax);
            let b = brute_force_occluded(&tris, o, d, tmax);
            // Rays that graze an edge within float noise may legitimately differ; none here
            // should, as the endpoints are random: demand exact agreement.
            assert_eq!(a, b, "ray {o} -> {target}");
            hits += a as u32;
        }
        assert!(
            hits > 400 && hits < 3600,
            "a mix of hits and misses: {hits}"
        );
    }

    #[test]
    fn ao_of_a_point_on_an_open_plane_is_one() {
        let tracer = Tracer::new(&tris_of(&[(
            Mesh::plane(4.0, 4.0, 1),
            glam::Mat4::IDENTITY,
        )]));
        for f in [
            Falloff::Step { l_max: 1.0 },
            Falloff::Linear { l_max: 1.0 },
            Falloff::Sqrt { l_max: 10.0 },
            Falloff::Exp {
                l_max: 2.0,
                tau: 1.0,
            },
        ] {
            let w = tracer.ambient_occlusion(Vec3::new(0.3, 0.0, -0.2), Vec3::Y, f, 256, 1);
            assert_eq!(w, 1.0, "{f:?}");
        }
        // A point on the floor of a box-shaped pit is not: walls within l_max occlude.
        let pit = tris_of(&[
            (Mesh::plane(4.0, 4.0, 1), glam::Mat4::IDENTITY),
            (
                Mesh::cuboid(Vec3::new(0.1, 2.0, 4.0), 1),
                glam::Mat4::from_translation(Vec3::new(0.3, 1.0, 0.0)),
            ),
        ]);
        let w = Tracer::new(&pit).ambient_occlusion(
            Vec3::ZERO,
            Vec3::Y,
            Falloff::Step { l_max: 5.0 },
            256,
            1,
        );
        assert!(w < 0.9, "{w}");
    }

    /// A sphere light of radius `rl` at height `hl`, a sphere occluder of radius `ro` at height
    /// `ho` on the same vertical axis, over the plane y = 0 (D = hl − ho). In the vertical
    /// section, a line tangent to the occluder on its +x side with unit normal
    /// (cos φ, sin φ) meets the ground at x = (ro + ho sin φ) / cos φ. The umbra is bounded by
    /// the external tangents (both circles on one side: sin φ = (ro − rl) / D), the outer
    /// penumbra by the internal ones (sin φ = (rl + ro) / D), the point-light shadow by the
    /// tangents from the centre (sin φ = ro / D).
    #[test]
    fn umbra_and_penumbra_radii_of_a_sphere_light_behind_a_sphere() {
        let (rl, hl, ro, ho) = (0.5f32, 6.0f32, 0.6f32, 2.0f32);
        let d = hl - ho;
        let ground = |sin_phi: f32| (ro + ho * sin_phi) / (1.0 - sin_phi * sin_phi).sqrt();
        let r_umbra = ground((ro - rl) / d);
        let r_pen = ground((rl + ro) / d);
        let hard_edge = ground(ro / d);
        assert!(
            r_umbra < hard_edge && hard_edge < r_pen,
            "{r_umbra} {hard_edge} {r_pen}"
        );

        let tracer = Tracer::new(&tris_of(&[
            (
                Mesh::sphere(ro, 128, 64),
                glam::Mat4::from_translation(Vec3::new(0.0, ho, 0.0)),
            ),
            (Mesh::plane(20.0, 20.0, 1), glam::Mat4::IDENTITY),
        ]));
        let light = point_light(Vec3::new(0.0, hl, 0.0), rl);
        let vis = |r: f32| tracer.area_visibility(&light, Vec3::new(r, 0.0, 0.0), Vec3::Y, 256, 3);
        // The tessellated occluder is up to 0.03% smaller than the sphere (128 segments);
        // margins of 2 cm on the ground cover that and the 1.4 mm ray offset.
        for r in [0.0, r_umbra * 0.5, r_umbra - 0.02] {
            assert_eq!(vis(r), 0.0, "umbra at r = {r} (umbra radius {r_umbra})");
        }
        for r in [r_pen + 0.02, r_pen + 0.5] {
            assert_eq!(vis(r), 1.0, "lit at r = {r} (penumbra radius {r_pen})");
        }
        let mid = vis(0.5 * (r_umbra + r_pen));
        assert!(
            mid > 0.2 && mid < 0.8,
            "half-way across the penumbra: {mid}"
        );
        // Monotone across the penumbra (within the estimator's noise of a few samples).
        let mut last = 0.0;
        for k in 0..=10 {
            let v = vis(r_umbra + (r_pen - r_umbra) * k as f32 / 10.0);
            assert!(
                v >= last - 0.02,
                "not monotone at step {k}: {v} after {last}"
            );
            last = v;
        }
        // The hard reference sees only the centre: lit exactly outside the point-light shadow.
        assert_eq!(
            tracer.hard_visibility(&light, Vec3::new(hard_edge - 0.02, 0.0, 0.0), Vec3::Y),
            0.0
        );
        assert_eq!(
            tracer.hard_visibility(&light, Vec3::new(hard_edge + 0.02, 0.0, 0.0), Vec3::Y),
            1.0
        );
    }

    /// A sun of angular radius θ behind the straight edge of a large plane: the visible part of
    /// its disc is a circular segment. With the edge at angular offset x·θ from the sun's
    /// centre (x in units of its radius, positive = centre visible), the visible part is the
    /// disc beyond −x: (acos(−x) + x √(1 − x²)) / π (small-angle: the cone's section is a flat
    /// disc).
    #[test]
    fn visible_fraction_of_a_sun_behind_a_plane_edge() {
        let theta = 0.5f32.to_radians();
        let h = 1.0; // occluding half-plane at height 1, covering x < edge
        let sun = Light {
            kind: LightKind::Directional,
            position_ws: Vec3::ZERO,
            direction_ws: Vec3::NEG_Y,
            radius: 0.0,
            angular_radius_deg: theta.to_degrees(),
            cone_angle_deg: 30.0,
            intensity: 1.0,
            color: Vec3::ONE,
        };
        for x in [-0.6f32, 0.0, 0.3, 0.8] {
            // edge at horizontal offset e = −x·θ·h from the point: x > 0 means the centre
            // direction passes beside the edge (visible).
            let e = -x * theta.tan() * h;
            let occluder = Mesh::cuboid(Vec3::new(10.0, 0.001, 10.0), 1);
            let tracer = Tracer::new(&tris_of(&[(
                occluder,
                glam::Mat4::from_translation(Vec3::new(e - 5.0, h, 0.0)),
            )]));
            let v = tracer.area_visibility(&sun, Vec3::ZERO, Vec3::Y, 4096, 11);
            let expect = ((-x).acos() + x * (1.0 - x * x).sqrt()) / std::f32::consts::PI;
            // 4096 stratified samples: the segment's boundary crosses ~64 strata, each off
            // by at most one sample: error < 64/4096 ≈ 0.016.
            assert!(
                (v - expect).abs() < 0.02,
                "x = {x}: traced {v}, closed form {expect}"
            );
        }
    }

    #[test]
    fn the_same_seed_gives_the_same_numbers() {
        let tracer = Tracer::new(&tris_of(&[(
            Mesh::sphere(0.5, 32, 16),
            glam::Mat4::from_translation(Vec3::new(0.0, 1.0, 0.0)),
        )]));
        let l = point_light(Vec3::new(0.0, 3.0, 0.0), 0.4);
        let a = tracer.area_visibility(&l, Vec3::new(0.3, 0.0, 0.0), Vec3::Y, 64, 5);
        let b = tracer.area_visibility(&l, Vec3::new(0.3, 0.0, 0.0), Vec3::Y, 64, 5);
        assert_eq!(a, b);
    }
}
