//! Deterministic sampling: a seeded generator, stratified points in the unit square, and the
//! per-pixel seeds that make the same command give the same numbers; and the emitter's
//! samples (a cone of directions, a disc of points) every soft technique draws as the
//! reference does.

use glam::Vec3;
use penumbra_scene::Light;

/// Sample `i` of `n` in the unit square: a jittered k × k grid when n = k², otherwise n
/// strata along u with v uniformly random; the jitter drawn from `rng` (u's first).
pub fn stratified(i: u32, n: u32, rng: &mut Rng) -> (f32, f32) {
    let j0 = rng.next_f32();
    let j1 = rng.next_f32();
    stratified_with(i, n, (j0, j1))
}

/// [`stratified`] from the two jitters in [0, 1) given (u's first): the one definition of
/// the pattern, whatever draws the jitter (the reference's [`Rng`], `multipass`'s per-light
/// generator, the GPU's PCG in `emitter.wgsl`, whose `stratified_with` mirrors this).
pub fn stratified_with(i: u32, n: u32, (j0, j1): (f32, f32)) -> (f32, f32) {
    let k = (n as f32).sqrt().round() as u32;
    if k * k == n {
        let (a, b) = (i % k, i / k);
        ((a as f32 + j0) / k as f32, (b as f32 + j1) / k as f32)
    } else {
        ((i as f32 + j0) / n as f32, j1)
    }
}

/// The cone of directions an emitter subtends from a point, and its stratified samples
/// uniform in solid angle: the one definition the reference, `multipass` (the sun's
/// directions) and the GPU's `ray-traced` (`emitter.wgsl`'s `cone_direction`, which mirrors
/// [`Cone::direction`]) sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    /// Unit vector from the point toward the emitter's centre.
    pub axis: Vec3,
    /// The two unit vectors completing the frame (`Vec3::any_orthonormal_pair` of `axis`).
    pub tangent: Vec3,
    /// See `tangent`.
    pub bitangent: Vec3,
    /// sin of the cone's half-angle: the sun's angular radius, a sphere's radius / distance.
    pub sin_max: f32,
    /// cos of the half-angle, √(1 − sin²) (so `sin_max` alone defines the cone).
    pub cos_max: f32,
}

impl Cone {
    /// The cone about `axis` (unit) with the half-angle whose sine is `sin_max`.
    pub fn new(axis: Vec3, sin_max: f32) -> Cone {
        let (tangent, bitangent) = axis.any_orthonormal_pair();
        Cone {
            axis,
            tangent,
            bitangent,
            sin_max,
            cos_max: (1.0 - sin_max * sin_max).max(0.0).sqrt(),
        }
    }

    /// The sun's cone (the same from every point): about the direction toward it, its
    /// angular radius the half-angle. `light` must be directional.
    pub fn of_sun(light: &Light) -> Cone {
        Cone::new(
            -light.direction_ws,
            light.angular_radius_deg.to_radians().sin(),
        )
    }

    /// The cone a sphere light subtends from `p`; None where it has no radius or `p` is
    /// inside it.
    pub fn of_sphere(light: &Light, p: Vec3) -> Option<Cone> {
        let d = light.position_ws - p;
        let dist = d.length();
        if light.radius <= 0.0 || dist <= light.radius {
            return None;
        }
        Some(Cone::new(d / dist, light.radius / dist))
    }

    /// The direction (unit) of the point (u, v) of the unit square: cos θ uniform in
    /// [cos_max, 1] (uniform in solid angle), φ = 2π v about the axis.
    pub fn direction(&self, (u, v): (f32, f32)) -> Vec3 {
        let cos_t = 1.0 - u * (1.0 - self.cos_max);
        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
        let phi = std::f32::consts::TAU * v;
        (self.tangent * (sin_t * phi.cos())
            + self.bitangent * (sin_t * phi.sin())
            + self.axis * cos_t)
            .normalize()
    }
}

/// The unit square onto the unit disc, preserving area (Shirley & Chiu's concentric map):
/// `multipass`'s points on a sphere light's disc.
pub fn concentric_disc(u: f32, v: f32) -> (f32, f32) {
    let (a, b) = (2.0 * u - 1.0, 2.0 * v - 1.0);
    if a == 0.0 && b == 0.0 {
        return (0.0, 0.0);
    }
    let quarter = std::f32::consts::FRAC_PI_4;
    let (r, phi) = if a.abs() > b.abs() {
        (a, quarter * (b / a))
    } else {
        (b, 2.0 * quarter - quarter * (a / b))
    };
    (r * phi.cos(), r * phi.sin())
}

/// A small PCG-style generator (O'Neill's PCG32): deterministic, seeded per pixel and light.
pub struct Rng(u64);

impl Rng {
    /// A generator seeded with `seed` (scrambled by a multiply and xor first): the same seed
    /// always gives the same stream.
    pub fn new(seed: u64) -> Rng {
        let mut r = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03);
        r.next_u32();
        r
    }
    /// The next 32 uniformly distributed bits (PCG32's XSH-RR output of a 64-bit LCG).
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

/// The seed of one pixel's samples for one light (or channel).
pub fn pixel_seed(seed: u64, pixel: usize, light: usize) -> u64 {
    seed ^ ((pixel as u64) << 8) ^ (light as u64).wrapping_mul(0x1000_0000_01B3)
}
