//! penumbra's ground truth: a CPU ray tracer over every scene triangle (an eight-wide
//! compressed BVH from `obvhs` for single rays, a binary one walked by 8 × 8-tile packets of
//! hard shadow rays ([`packet`]), rayon across cores) that answers, for the rasteriser's own
//! surface points, how much of each light they see and how open their surroundings are.
//!
//! Three parts, as pbrt keeps them apart:
//! * the **aggregate** ([`Tracer`]): the BVH, occlusion and nearest-hit queries, and the
//!   counting handle [`Rays`] every estimator casts through;
//! * **light sampling** ([`lights`]): one ray to the emitter's centre, or stratified
//!   directions uniform in solid angle over the cone the emitter subtends;
//! * **estimators** ([`Estimator`]): [`Hard`] and [`Area`] visibility, one value per light,
//!   and [`AmbientOcclusion`] (Zhukov obscurance with the falloff ρ of TECHNIQUES.md §6 and
//!   a radius), one value per pixel. [`trace_frame`] is generic over them and hands them
//!   whole tiles ([`Estimator::estimate_tile`]).
//!
//! The origin is **geometric** ([`geometric`]): a surface point is the rasterised point
//! snapped onto the facet drawn there, its normal that facet's geometric normal turned toward
//! the camera; a direction below the facet's plane is blocked by the facet itself, and rays
//! start on its lit side, offset by Wächter & Binder's integer-ULP bound (Ray Tracing Gems
//! ch. 6; pbrt-v4's `OffsetRayOrigin` is the same idea). Everything is deterministic: the
//! sample pattern depends only on the pixel, the light and the seed.
//!
//! The truth for points you give it, without a renderer: a 1 m square 1 m above a ground
//! point shadows it from a point light straight above, and a sphere light of radius 1 m
//! is partly hidden from a point under the square's edge.
//!
//! ```
//! use glam::Vec3;
//! use penumbra_reference::Tracer;
//! use penumbra_scene::{Light, LightKind};
//!
//! // The occluder: a 1 m square at y = 1, two triangles.
//! let (a, b, c, d) = (
//!     Vec3::new(-0.5, 1.0, -0.5),
//!     Vec3::new(0.5, 1.0, -0.5),
//!     Vec3::new(0.5, 1.0, 0.5),
//!     Vec3::new(-0.5, 1.0, 0.5),
//! );
//! let tracer = Tracer::new(&[[a, b, c], [a, c, d]]);
//! let light = Light {
//!     kind: LightKind::Point,
//!     position_ws: Vec3::new(0.0, 4.0, 0.0),
//!     direction_ws: Vec3::NEG_Y,
//!     radius: 0.0,
//!     angular_radius_deg: 0.0,
//!     cone_angle_deg: 0.0,
//!     intensity: 1.0,
//!     color: Vec3::ONE,
//! };
//! // Under the square: shadowed; 2 m aside: lit.
//! assert_eq!(tracer.hard_visibility(&light, Vec3::ZERO, Vec3::Y), 0.0);
//! assert_eq!(tracer.hard_visibility(&light, Vec3::new(2.0, 0.0, 0.0), Vec3::Y), 1.0);
//! // A sphere light of radius 1 m from under the square's edge: part of it, by solid angle.
//! let sphere = Light { radius: 1.0, ..light };
//! let v = tracer.area_visibility(&sphere, Vec3::new(0.5, 0.0, 0.0), Vec3::Y, 256, 7);
//! assert!(v > 0.0 && v < 1.0, "partly visible: {v}");
//! ```

#![deny(missing_docs)]
pub mod aggregate;
pub mod estimator;
pub mod extents;
pub mod flat;
pub mod frame;
pub mod geometric;
pub mod lights;
pub mod packet;
pub mod sampling;

use glam::Vec3;
use penumbra_scene::Light;

pub use aggregate::{Rays, Tracer};
pub use estimator::{AmbientOcclusion, Area, Estimator, Falloff, Hard, TilePixel};
pub use extents::ray_extents;
pub use flat::{FlatBvh, FlatNode};
pub use frame::{Surfaces, TILE, trace_frame, trace_frame_until};
pub use geometric::{GeometricSurfaces, NO_TRIANGLE, facet_planes, in_terminator_band};
pub use lights::has_extent;
pub use packet::{LANES, Packet, PacketBvh};
pub use sampling::{Cone, Rng, concentric_disc, pixel_seed, stratified_with};

impl Tracer {
    /// One ray from surface point `p` on a facet (normal `n`, its seen side) to the light's
    /// centre: 1 lit, 0 shadowed (0 too where the light is below the facet's plane).
    pub fn hard_visibility(&self, light: &Light, p: Vec3, n: Vec3) -> f32 {
        lights::hard_from(&mut self.rays(), light, p, n)
    }

    /// The fraction of the emitter, by solid angle, that `p` sees (see [`Area`]).
    pub fn area_visibility(&self, light: &Light, p: Vec3, n: Vec3, samples: u32, seed: u64) -> f32 {
        lights::area_from(&mut self.rays(), light, p, n, samples, seed)
    }

    /// Obscurance at `p` (see [`AmbientOcclusion`]).
    pub fn ambient_occlusion(
        &self,
        p: Vec3,
        n: Vec3,
        falloff: Falloff,
        samples: u32,
        seed: u64,
    ) -> f32 {
        let ao = AmbientOcclusion {
            falloff,
            samples,
            seed,
        };
        ao.obscurance(&mut self.rays(), p, n, seed)
    }
}

/// Möller–Trumbore against every triangle, no acceleration structure: the test oracle the
/// BVH's answers are checked against (slow: O(triangles) per ray).
pub fn brute_force_occluded(tris: &[[Vec3; 3]], o: Vec3, d: Vec3, tmax: f32) -> bool {
    tris.iter()
        .any(|t| penumbra_scene::mesh::ray_triangle(o, d, *t).is_some_and(|t| t < tmax))
}

#[cfg(test)]
mod tests {
    use super::*;
    use penumbra_scene::{LightKind, Mesh};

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

    /// The nearest hit's triangle index is the input order's (not the BVH's), and it is the
    /// triangle brute force finds nearest, at the same distance.
    #[test]
    fn closest_hit_triangle_agrees_with_brute_force() {
        let tris = tris_of(&[
            (
                Mesh::torus(0.8, 0.2, 24, 12),
                glam::Mat4::from_translation(Vec3::new(-0.5, 0.4, 0.5)),
            ),
            (
                Mesh::sphere(0.7, 24, 12),
                glam::Mat4::from_translation(Vec3::new(0.3, 1.0, 0.0)),
            ),
            (Mesh::plane(6.0, 6.0, 1), glam::Mat4::IDENTITY),
        ]);
        let tracer = Tracer::new(&tris);
        let mut rng = Rng::new(11);
        let (mut hits, mut torus_hits) = (0, 0);
        for _ in 0..3000 {
            let r = |rng: &mut Rng| rng.next_f32() * 4.0 - 2.0;
            let o = Vec3::new(r(&mut rng), r(&mut rng).abs() + 0.05, r(&mut rng));
            let target = Vec3::new(r(&mut rng), r(&mut rng) + 1.0, r(&mut rng));
            let d = (target - o).normalize();
            let tmax = o.distance(target);
            let brute = tris
                .iter()
                .enumerate()
                .filter_map(|(i, t)| {
                    penumbra_scene::mesh::ray_triangle(o, d, *t)
                        .filter(|&t| t < tmax)
                        .map(|t| (t, i))
                })
                .min_by(|a, b| a.0.total_cmp(&b.0));
            let got = tracer.closest_hit_triangle(o, d, tmax);
            assert_eq!(got.is_some(), brute.is_some(), "ray {o} -> {target}");
            let (Some((t, i)), Some((bt, _))) = (got, brute) else {
                continue;
            };
            // Two triangles may share the nearest distance (an edge): the one reported must
            // itself be hit there. 1e-4: f32 noise of two intersection routines at ~4 m.
            assert!((t - bt).abs() < 1e-4, "t {t} vs brute force {bt}");
            let own = penumbra_scene::mesh::ray_triangle(o, d, tris[i]).expect("reported hit");
            assert!(
                (own - bt).abs() < 1e-4,
                "triangle {i} at {own}, nearest {bt}"
            );
            assert_eq!(tracer.closest_hit(o, d, tmax), Some(t));
            hits += 1;
            torus_hits += (i < 24 * 12 * 2) as u32;
        }
        assert!(
            hits > 300 && torus_hits > 30,
            "{hits} hits, {torus_hits} on the torus"
        );
    }

    /// Nearest hits of rays that start just off a surface and run along it (the AO bake's and
    /// the obscurance reference's case: vertices of an upright cylinder, horizontal normals,
    /// cosine-weighted directions, many with a zero component) agree with brute force.
    #[test]
    fn nearest_hits_from_surface_points_agree_with_brute_force() {
        let tris = tris_of(&[
            (
                Mesh::cylinder(0.3, 2.0, 16),
                glam::Mat4::from_translation(Vec3::new(0.0, 1.0, 0.0)),
            ),
            (
                Mesh::cuboid(Vec3::new(2.0, 0.2, 2.0), 1),
                glam::Mat4::from_translation(Vec3::new(0.0, 2.1, 0.0)),
            ),
            (Mesh::plane(6.0, 6.0, 1), glam::Mat4::IDENTITY),
        ]);
        let tracer = Tracer::new(&tris);
        let cyl = Mesh::cylinder(0.3, 2.0, 16);
        let (mut checked, mut hits, mut ties) = (0, 0, 0);
        for (i, (p, n)) in cyl.positions.iter().zip(&cyl.normals).enumerate() {
            let p = *p + Vec3::new(0.0, 1.0, 0.0) + *n * 1e-4;
            let mut h = estimator::Hemisphere::new(p, *n, i as u64);
            for k in 0..16 {
                let d = h.sample(k, 16);
                let got = tracer.closest_hit(h.origin, d, 1.0);
                let want = tris
                    .iter()
                    .filter_map(|t| penumbra_scene::mesh::ray_triangle(h.origin, d, *t))
                    .filter(|&t| t < 1.0)
                    .min_by(|a, b| a.total_cmp(b));
                // A hit within 1e-5 of the origin is the surface the ray starts beside, where
                // two triangle routines may break a tie either way: not compared.
                if got.is_some_and(|t| t < 1e-5) || want.is_some_and(|t| t < 1e-5) {
                    ties += 1;
                    continue;
                }
                assert_eq!(
                    got.is_some(),
                    want.is_some(),
                    "vertex {i}, ray {k}: {got:?} vs {want:?}"
                );
                if let (Some(a), Some(b)) = (got, want) {
                    assert!((a - b).abs() < 1e-4, "vertex {i}, ray {k}: {a} vs {b}");
                    hits += 1;
                }
                checked += 1;
            }
        }
        // The ties are the top rim's rays into the slab resting on the cylinder (a contact, as
        // a pillar's capital under its architrave): most rays are compared.
        assert!(
            hits > checked / 10 && ties < checked / 4,
            "{hits} hits, {ties} ties of {checked}"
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

        // The rays to the light's centre run in the plane z = 0; the tessellation is turned by
        // half a segment so that no mesh edge lies in that plane (a ray along an edge is a tie
        // that the triangle test may break either way).
        let half_segment = glam::Mat4::from_rotation_y(std::f32::consts::PI / 128.0);
        let tracer = Tracer::new(&tris_of(&[
            (
                Mesh::sphere(ro, 128, 64),
                glam::Mat4::from_translation(Vec3::new(0.0, ho, 0.0)) * half_segment,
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

    /// The rays a traced frame reports are the rays its estimator cast: one per light for hard
    /// visibility, `samples` per light with an extent (one for a hard light) for area
    /// visibility, `samples` per pixel for AO; nothing for pixels without a surface.
    #[test]
    fn traced_frames_count_the_rays_they_cast() {
        let tracer = Tracer::new(&tris_of(&[(
            Mesh::plane(4.0, 4.0, 1),
            glam::Mat4::IDENTITY,
        )]));
        let lights = [
            point_light(Vec3::new(0.0, 3.0, 0.0), 0.3),
            point_light(Vec3::new(1.0, 3.0, 0.0), 0.0),
        ];
        let mut positions = vec![[0.1f32, 0.0, 0.2]; 12];
        positions[5] = [f32::NAN; 3]; // no surface
        let normals = vec![[0.0f32, 1.0, 0.0]; 12];
        let s = Surfaces {
            width: 4,
            positions: &positions,
            normals: &normals,
        };
        let (v, rays) = trace_frame(&tracer, s, &Hard { lights: &lights }, &|| {});
        assert_eq!((v.len(), rays), (24, 11 * 2));
        assert!(v[10].is_nan() && v[11].is_nan());
        let area = Area {
            lights: &lights,
            samples: 16,
            seed: 1,
        };
        assert_eq!(trace_frame(&tracer, s, &area, &|| {}).1, 11 * (16 + 1));
        let ao = AmbientOcclusion {
            falloff: Falloff::Linear { l_max: 1.0 },
            samples: 9,
            seed: 1,
        };
        let (w, rays) = trace_frame(&tracer, s, &ao, &|| {});
        assert_eq!((w.len(), rays), (12, 11 * 9));
    }

    /// The hard estimator traces whole tiles as packets; its values equal one ray per pixel
    /// and light (`hard_visibility`) everywhere, on a frame whose width and height are not
    /// multiples of the tile, with two lights and holes without a surface.
    #[test]
    fn tiled_hard_frames_equal_per_pixel_rays() {
        let tracer = Tracer::new(&tris_of(&[
            (
                Mesh::sphere(0.5, 24, 12),
                glam::Mat4::from_translation(Vec3::new(0.0, 0.8, 0.0)),
            ),
            (Mesh::plane(6.0, 6.0, 2), glam::Mat4::IDENTITY),
        ]));
        let lights = [
            point_light(Vec3::new(0.4, 3.0, 0.2), 0.0),
            point_light(Vec3::new(-1.0, 2.0, 0.5), 0.0),
        ];
        let (w, h) = (37, 29);
        let mut positions = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let p = [
                    x as f32 / w as f32 * 3.0 - 1.5,
                    0.0,
                    y as f32 / h as f32 * 3.0 - 1.5,
                ];
                positions.push(if (x * 7 + y) % 11 == 0 {
                    [f32::NAN; 3]
                } else {
                    p
                });
            }
        }
        let normals = vec![[0.0f32, 1.0, 0.0]; positions.len()];
        let s = Surfaces {
            width: w,
            positions: &positions,
            normals: &normals,
        };
        let (v, rays) = trace_frame(&tracer, s, &Hard { lights: &lights }, &|| {});
        let surface = positions.iter().filter(|p| !p[0].is_nan()).count();
        assert_eq!(rays, surface as u64 * 2);
        let mut shadowed = 0;
        for (i, p) in positions.iter().enumerate() {
            for (l, light) in lights.iter().enumerate() {
                let got = v[i * 2 + l];
                if p[0].is_nan() {
                    assert!(got.is_nan());
                    continue;
                }
                let want = tracer.hard_visibility(light, Vec3::from(*p), Vec3::Y);
                assert_eq!(got, want, "pixel {i}, light {l}");
                shadowed += (want == 0.0) as u32;
            }
        }
        assert!(shadowed > 20, "the sphere shadows the floor: {shadowed}");
    }

    /// The area and AO estimators trace whole tiles too (per sample index, one packet of the
    /// tile's rays); their values equal the per-pixel path (`estimate`, one ray at a time) bit
    /// for bit, on a frame whose size is not a multiple of the tile, with holes, an area
    /// light, a sun with an angular radius and a light without extent (its pixels take the
    /// hard packet), and a floor tilted so that part of each emitter is below some facets.
    #[test]
    fn tiled_area_and_ao_frames_equal_per_pixel_rays() {
        let tracer = Tracer::new(&tris_of(&[
            (
                Mesh::sphere(0.5, 24, 12),
                glam::Mat4::from_translation(Vec3::new(0.0, 0.8, 0.0)),
            ),
            (
                Mesh::torus(0.6, 0.15, 24, 12),
                glam::Mat4::from_translation(Vec3::new(0.7, 0.3, -0.4)),
            ),
            (Mesh::plane(6.0, 6.0, 2), glam::Mat4::IDENTITY),
        ]));
        let sun = Light {
            kind: LightKind::Directional,
            direction_ws: Vec3::new(0.3, -1.0, 0.2).normalize(),
            angular_radius_deg: 3.0,
            ..point_light(Vec3::ZERO, 0.0)
        };
        let lights = [
            point_light(Vec3::new(0.4, 3.0, 0.2), 0.4),
            sun,
            point_light(Vec3::new(-1.0, 2.0, 0.5), 0.0),
        ];
        let (w, h) = (21, 19);
        let (mut positions, mut normals) = (Vec::new(), Vec::new());
        for y in 0..h {
            for x in 0..w {
                let p = [
                    x as f32 / w as f32 * 3.0 - 1.5,
                    0.0,
                    y as f32 / h as f32 * 3.0 - 1.5,
                ];
                let hole = (x * 5 + y) % 13 == 0;
                positions.push(if hole { [f32::NAN; 3] } else { p });
                // Every third pixel's facet leans 80° over: part of each emitter below it.
                let n = if x % 3 == 0 {
                    Vec3::new(80f32.to_radians().sin(), 80f32.to_radians().cos(), 0.0)
                } else {
                    Vec3::Y
                };
                normals.push(n.to_array());
            }
        }
        let s = Surfaces {
            width: w,
            positions: &positions,
            normals: &normals,
        };
        let area = Area {
            lights: &lights,
            samples: 16,
            seed: 9,
        };
        let ao = AmbientOcclusion {
            falloff: Falloff::Linear { l_max: 1.5 },
            samples: 25,
            seed: 9,
        };
        let check = |e: &dyn Fn(&mut Rays, usize, &mut [f32]), tiled: &[f32], c: usize| {
            let mut partial = 0;
            for i in 0..positions.len() {
                let got = &tiled[i * c..(i + 1) * c];
                if positions[i][0].is_nan() {
                    assert!(got.iter().all(|v| v.is_nan()));
                    continue;
                }
                let mut want = vec![0.0; c];
                e(&mut tracer.rays(), i, &mut want);
                assert_eq!(got, &want[..], "pixel {i}");
                partial += want.iter().filter(|v| **v > 0.0 && **v < 1.0).count();
            }
            partial
        };
        let (v, _) = trace_frame(&tracer, s, &area, &|| {});
        let pv = |i: usize| (Vec3::from(positions[i]), Vec3::from(normals[i]));
        let partial = check(
            &|r, i, out| area.estimate(r, pv(i).0, pv(i).1, i, out),
            &v,
            3,
        );
        assert!(partial > 30, "penumbrae and clipped emitters: {partial}");
        let (v, _) = trace_frame(&tracer, s, &ao, &|| {});
        let partial = check(&|r, i, out| ao.estimate(r, pv(i).0, pv(i).1, i, out), &v, 1);
        assert!(partial > 30, "occluded surroundings: {partial}");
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
