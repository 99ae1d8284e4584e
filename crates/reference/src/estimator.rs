//! What a traced frame estimates per surface point: the integrators of pbrt's vocabulary.
//! The loop over pixels ([`crate::trace_frame`]) is one; a new quantity is a new
//! [`Estimator`], not a new copy of the loop.

use glam::Vec3;
use penumbra_scene::Light;

use crate::aggregate::Rays;
use crate::lights::{area_from, hard_from, hard_ray};
use crate::packet::{LANES, Packet};
use crate::sampling::{Rng, pixel_seed, stratified};

/// One surface pixel of a tile: its point, normal, index in the frame, and where its values go
/// in the band being traced by [`crate::trace_frame`] (`slot × channels`).
#[derive(Clone, Copy, Debug)]
pub struct TilePixel {
    pub p: Vec3,
    pub n: Vec3,
    pub pixel: usize,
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
        let mut packet = Packet::default();
        let mut slots = [0usize; LANES];
        for chunk in tile.chunks(LANES) {
            for (l, light) in self.lights.iter().enumerate() {
                packet.clear();
                for t in chunk {
                    match hard_ray(light, t.p, t.n, rays.tracer.far) {
                        Ok((o, d, tmax)) => slots[packet.push(o, d, tmax)] = t.slot,
                        Err(v) => out[t.slot * c + l] = v,
                    }
                }
                let occluded = rays.occluded_packet(&packet);
                for (k, &slot) in slots[..packet.len()].iter().enumerate() {
                    out[slot * c + l] = if occluded >> k & 1 == 1 { 0.0 } else { 1.0 };
                }
            }
        }
    }
}

/// Area-light visibility: the unoccluded fraction of each emitter by solid angle, from
/// `samples` stratified directions (seeded per pixel and light).
pub struct Area<'a> {
    pub lights: &'a [Light],
    pub samples: u32,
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
}

/// The obscurance falloff ρ(L) of TECHNIQUES.md §6: 0 at L = 0, rising to 1 at `l_max`, 1
/// beyond it and for no hit.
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

    pub fn name(&self) -> &'static str {
        match self {
            Falloff::Step { .. } => "step",
            Falloff::Linear { .. } => "linear",
            Falloff::Sqrt { .. } => "sqrt",
            Falloff::Exp { .. } => "exp",
        }
    }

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

/// Ambient occlusion as Zhukov obscurance: W(p) = (1/π) ∫ ρ(d(p, ω)) cos θ dω over the
/// hemisphere around the facet's normal n (its seen side), from the same offset origin as the
/// shadow rays, from `samples` cosine-weighted stratified rays (so W is the mean of ρ
/// over them). 1 = unoccluded.
pub struct AmbientOcclusion {
    pub falloff: Falloff,
    pub samples: u32,
    pub seed: u64,
}

impl AmbientOcclusion {
    /// Obscurance at `p` (normal `n`) from rays seeded with `seed`.
    pub fn obscurance(&self, rays: &mut Rays, p: Vec3, n: Vec3, seed: u64) -> f32 {
        let o = rays.tracer.origin(p, n);
        let (t, b) = n.any_orthonormal_pair();
        let mut rng = Rng::new(seed);
        let samples = self.samples.max(1);
        let mut sum = 0.0;
        for i in 0..samples {
            let (u, v) = stratified(i, samples, &mut rng);
            // Cosine-weighted: r = sqrt(u) on the disk, lifted to the hemisphere.
            let r = u.sqrt();
            let phi = std::f32::consts::TAU * v;
            let z = (1.0 - u).max(0.0).sqrt();
            let dir = (t * (r * phi.cos()) + b * (r * phi.sin()) + n * z).normalize();
            let d = rays.closest_hit(o, dir, self.falloff.max_distance());
            sum += self.falloff.rho(d);
        }
        sum / samples as f32
    }
}

impl Estimator for AmbientOcclusion {
    fn channels(&self) -> usize {
        1
    }
    fn estimate(&self, rays: &mut Rays, p: Vec3, n: Vec3, pixel: usize, out: &mut [f32]) {
        // Channel index past any light's: AO samples never repeat a light's pattern.
        out[0] = self.obscurance(rays, p, n, pixel_seed(self.seed, pixel, usize::MAX >> 1));
    }
}
