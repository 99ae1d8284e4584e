//! What a traced frame estimates per surface point: the integrators of pbrt's vocabulary.
//! The loop over pixels ([`crate::trace_frame`]) is one; a new quantity is a new
//! [`Estimator`], not a new copy of the loop.

use glam::Vec3;
use penumbra_scene::Light;

use crate::aggregate::Rays;
use crate::geometric::offset_origin;
use crate::lights::{EmitterCone, area_from, hard_from, hard_ray};
use crate::packet::{LANES, Packet};
use crate::sampling::{Rng, pixel_seed, stratified};

/// One surface pixel of a tile: its point, normal, index in the frame, and where its values go
/// in the band being traced by [`crate::trace_frame`] (`slot × channels`).
#[derive(Clone, Copy, Debug)]
pub struct TilePixel {
    /// The surface point, world space.
    pub p: Vec3,
    /// The facet's unit geometric normal, turned to its seen side.
    pub n: Vec3,
    /// Index of the pixel in the frame (`y × width + x`): what its samples are seeded by.
    pub pixel: usize,
    /// Index of the pixel within the band being traced: its values start at
    /// `slot × channels` of the band's output.
    pub slot: usize,
}

/// A per-pixel quantity traced from the rasteriser's surface points.
pub trait Estimator: Sync {
    /// Values per pixel: one per light for visibility, one for ambient occlusion.
    fn channels(&self) -> usize;
    /// Fills `out` (`channels()` values) for the surface point `p` on a facet whose unit
    /// geometric normal, turned to its seen side, is `n` ([`crate::GeometricSurfaces`]);
    /// `pixel` seeds its samples.
    fn estimate(&self, rays: &mut Rays, p: Vec3, n: Vec3, pixel: usize, out: &mut [f32]);
    /// Fills the values of a tile's pixels (`out[slot × channels ..]` for each); by default
    /// one [`Estimator::estimate`] per pixel.
    fn estimate_tile(&self, rays: &mut Rays, tile: &[TilePixel], out: &mut [f32]) {
        let c = self.channels();
        for t in tile {
            self.estimate(
                rays,
                t.p,
                t.n,
                t.pixel,
                &mut out[t.slot * c..(t.slot + 1) * c],
            );
        }
    }
}

/// Hard visibility: one ray to each light's centre (1 lit, 0 shadowed).
pub struct Hard<'a> {
    /// The lights, in channel order.
    pub lights: &'a [Light],
}

impl Estimator for Hard<'_> {
    fn channels(&self) -> usize {
        self.lights.len()
    }
    fn estimate(&self, rays: &mut Rays, p: Vec3, n: Vec3, _pixel: usize, out: &mut [f32]) {
        for (v, light) in out.iter_mut().zip(self.lights) {
            *v = hard_from(rays, light, p, n);
        }
    }
    /// One packet per light: the tile's rays to its centre traced together.
    fn estimate_tile(&self, rays: &mut Rays, tile: &[TilePixel], out: &mut [f32]) {
        let c = self.lights.len();
        for chunk in tile.chunks(LANES) {
            for (l, light) in self.lights.iter().enumerate() {
                hard_packet(rays, light, chunk, |slot, v| out[slot * c + l] = v);
            }
        }
    }
}

/// The hard visibility of up to [`LANES`] pixels to one light, their rays traced as one packet;
/// `put(slot, v)` receives each pixel's value.
fn hard_packet<'a>(
    rays: &mut Rays,
    light: &Light,
    pixels: impl IntoIterator<Item = &'a TilePixel>,
    mut put: impl FnMut(usize, f32),
) {
    let mut packet = Packet::default();
    let mut slots = [0usize; LANES];
    for t in pixels {
        match hard_ray(light, t.p, t.n, rays.tracer.far) {
            Ok((o, d, tmax)) => slots[packet.push(o, d, tmax)] = t.slot,
            Err(v) => put(t.slot, v),
        }
    }
    if packet.is_empty() {
        return;
    }
    let occluded = rays.occluded_packet(&packet);
    for (k, &slot) in slots[..packet.len()].iter().enumerate() {
        put(slot, if occluded >> k & 1 == 1 { 0.0 } else { 1.0 });
    }
}

/// Area-light visibility: the unoccluded fraction of each emitter by solid angle, from
/// `samples` stratified directions (seeded per pixel and light).
pub struct Area<'a> {
    /// The lights, in channel order; one without an extent (or with one sample) is traced
    /// as [`Hard`].
    pub lights: &'a [Light],
    /// Shadow rays per pixel and light (a jittered k × k grid when a perfect square).
    pub samples: u32,
    /// The frame's seed, mixed with each pixel and light index ([`pixel_seed`]).
    pub seed: u64,
}

impl Estimator for Area<'_> {
    fn channels(&self) -> usize {
        self.lights.len()
    }
    fn estimate(&self, rays: &mut Rays, p: Vec3, n: Vec3, pixel: usize, out: &mut [f32]) {
        for (l, (v, light)) in out.iter_mut().zip(self.lights).enumerate() {
            *v = area_from(
                rays,
                light,
                p,
                n,
                self.samples,
                pixel_seed(self.seed, pixel, l),
            );
        }
    }

    /// Per light and sample index, one packet of the tile's rays (each pixel's sample i, drawn
    /// from its own generator as [`area_from`] draws it): the same values as
    /// [`Estimator::estimate`] pixel by pixel, bit for bit.
    fn estimate_tile(&self, rays: &mut Rays, tile: &[TilePixel], out: &mut [f32]) {
        let c = self.lights.len();
        let far = rays.tracer.far;
        let mut packet = Packet::default();
        let mut lanes = [0usize; LANES];
        for chunk in tile.chunks(LANES) {
            for (l, light) in self.lights.iter().enumerate() {
                let mut cones = Vec::with_capacity(chunk.len());
                let mut hard = Vec::new();
                for t in chunk {
                    let seed = pixel_seed(self.seed, t.pixel, l);
                    match EmitterCone::new(light, t.p, t.n, self.samples, seed) {
                        Some(cone) => cones.push((t.slot, cone, 0u32)),
                        None => hard.push(*t),
                    }
                }
                hard_packet(rays, light, &hard, |slot, v| out[slot * c + l] = v);
                for i in 0..self.samples {
                    packet.clear();
                    for (j, (_, cone, _)) in cones.iter_mut().enumerate() {
                        if let Some((dir, tmax)) = cone.sample(i, self.samples, far) {
                            lanes[packet.push(cone.origin, dir, tmax)] = j;
                        }
                    }
                    if packet.is_empty() {
                        continue;
                    }
                    let occluded = rays.occluded_packet(&packet);
                    for (k, &j) in lanes[..packet.len()].iter().enumerate() {
                        cones[j].2 += (occluded >> k & 1 == 0) as u32;
                    }
                }
                for (slot, _, lit) in &cones {
                    out[slot * c + l] = *lit as f32 / self.samples as f32;
                }
            }
        }
    }
}

/// The obscurance falloff ρ(L) of TECHNIQUES.md §6: 0 at L = 0, rising to 1 at `l_max`, 1
/// beyond it and for no hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Falloff {
    /// 0 for any hit nearer than `l_max`: plain ambient occlusion within a radius.
    Step {
        /// The radius, world units.
        l_max: f32,
    },
    /// L / `l_max`.
    Linear {
        /// The radius, world units.
        l_max: f32,
    },
    /// √(L / `l_max`).
    Sqrt {
        /// The radius, world units.
        l_max: f32,
    },
    /// 1 − e^(−τ L), cut to 1 at `l_max`.
    Exp {
        /// The radius, world units.
        l_max: f32,
        /// The decay rate τ, per world unit.
        tau: f32,
    },
}

impl Falloff {
    /// The names `--ao-falloff` and a scene's `[ambient_occlusion] falloff` take.
    pub const NAMES: &'static [&'static str] = penumbra_scene::AO_FALLOFFS;

    /// The falloff called `name` with radius `l_max`; `exp` takes τ = 3 / l_max (ρ(l_max) ≈
    /// 0.95 before the cut). None for an unknown name.
    pub fn named(name: &str, l_max: f32) -> Option<Falloff> {
        Some(match name {
            "step" => Falloff::Step { l_max },
            "linear" => Falloff::Linear { l_max },
            "sqrt" => Falloff::Sqrt { l_max },
            "exp" => Falloff::Exp {
                l_max,
                tau: 3.0 / l_max,
            },
            _ => return None,
        })
    }

    /// The falloff a scene's `[ambient_occlusion]` defines, over its AO radius (`linear`
    /// where the name is unknown; a loaded scene's has been checked).
    pub fn of_scene(scene: &penumbra_scene::Scene) -> Falloff {
        let radius = scene.ao_radius();
        Falloff::named(scene.ao_falloff(), radius).unwrap_or(Falloff::Linear { l_max: radius })
    }

    /// Its name in [`Falloff::NAMES`] (what [`Falloff::named`] takes back).
    pub fn name(&self) -> &'static str {
        match self {
            Falloff::Step { .. } => "step",
            Falloff::Linear { .. } => "linear",
            Falloff::Sqrt { .. } => "sqrt",
            Falloff::Exp { .. } => "exp",
        }
    }

    /// The radius `l_max`, world units: the length of an AO ray, beyond which ρ is 1.
    pub fn max_distance(&self) -> f32 {
        match *self {
            Falloff::Step { l_max }
            | Falloff::Linear { l_max }
            | Falloff::Sqrt { l_max }
            | Falloff::Exp { l_max, .. } => l_max,
        }
    }

    /// ρ for a ray whose nearest hit is at distance `hit` (world units; None for no hit), in
    /// [0, 1]: 0 fully occluding, 1 open.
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

/// Ambient occlusion as Zhukov obscurance: W(p) = (1/π) ∫ ρ(d(p, ω)) cos θ dω over the
/// hemisphere around the facet's normal n (its seen side), from the same offset origin as the
/// shadow rays, from `samples` cosine-weighted stratified rays (so W is the mean of ρ
/// over them). 1 = unoccluded.
pub struct AmbientOcclusion {
    /// ρ, and with it the rays' length ([`Falloff::max_distance`]).
    pub falloff: Falloff,
    /// Rays per pixel (0 is taken as 1).
    pub samples: u32,
    /// The frame's seed, mixed with each pixel index.
    pub seed: u64,
}

impl AmbientOcclusion {
    /// Obscurance at `p` (facet normal `n`) from rays seeded with `seed`.
    pub fn obscurance(&self, rays: &mut Rays, p: Vec3, n: Vec3, seed: u64) -> f32 {
        let mut h = Hemisphere::new(p, n, seed);
        let samples = self.samples.max(1);
        let l_max = self.falloff.max_distance();
        let mut sum = 0.0;
        for i in 0..samples {
            let dir = h.sample(i, samples);
            sum += self.falloff.rho(rays.closest_hit(h.origin, dir, l_max));
        }
        sum / samples as f32
    }

    /// The seed of pixel `pixel`'s rays: a channel index past any light's, so AO samples never
    /// repeat a light's pattern.
    fn seed_of(&self, pixel: usize) -> u64 {
        pixel_seed(self.seed, pixel, usize::MAX >> 1)
    }
}

/// One point's cosine-weighted stratified directions about its facet normal, from its offset
/// origin: what [`AmbientOcclusion::obscurance`] and its packets draw, in the same order.
pub(crate) struct Hemisphere {
    pub(crate) origin: Vec3,
    n: Vec3,
    tangent: Vec3,
    bitangent: Vec3,
    rng: Rng,
}

impl Hemisphere {
    pub(crate) fn new(p: Vec3, n: Vec3, seed: u64) -> Hemisphere {
        let (tangent, bitangent) = n.any_orthonormal_pair();
        Hemisphere {
            origin: offset_origin(p, n),
            n,
            tangent,
            bitangent,
            rng: Rng::new(seed),
        }
    }

    /// Direction `i` of `samples` (call in order, from 0).
    pub(crate) fn sample(&mut self, i: u32, samples: u32) -> Vec3 {
        let (u, v) = stratified(i, samples, &mut self.rng);
        // Cosine-weighted: r = sqrt(u) on the disk, lifted to the hemisphere.
        let r = u.sqrt();
        let phi = std::f32::consts::TAU * v;
        let z = (1.0 - u).max(0.0).sqrt();
        (self.tangent * (r * phi.cos()) + self.bitangent * (r * phi.sin()) + self.n * z).normalize()
    }
}

impl Estimator for AmbientOcclusion {
    fn channels(&self) -> usize {
        1
    }
    fn estimate(&self, rays: &mut Rays, p: Vec3, n: Vec3, pixel: usize, out: &mut [f32]) {
        out[0] = self.obscurance(rays, p, n, self.seed_of(pixel));
    }

    /// Per sample index, one packet of the tile's rays (each pixel's direction i) for their
    /// nearest hits: the same values as [`Estimator::estimate`], bit for bit.
    fn estimate_tile(&self, rays: &mut Rays, tile: &[TilePixel], out: &mut [f32]) {
        let samples = self.samples.max(1);
        let l_max = self.falloff.max_distance();
        let mut packet = Packet::default();
        for chunk in tile.chunks(LANES) {
            let mut points: Vec<(Hemisphere, f32)> = chunk
                .iter()
                .map(|t| (Hemisphere::new(t.p, t.n, self.seed_of(t.pixel)), 0.0))
                .collect();
            for i in 0..samples {
                packet.clear();
                for (h, _) in points.iter_mut() {
                    let dir = h.sample(i, samples);
                    packet.push(h.origin, dir, l_max);
                }
                let near = rays.closest_packet(&packet);
                for (k, (_, sum)) in points.iter_mut().enumerate() {
                    *sum += self.falloff.rho(near.hit(k).map(|h| h.0));
                }
            }
            for (t, (_, sum)) in chunk.iter().zip(&points) {
                out[t.slot] = sum / samples as f32;
            }
        }
    }
}
