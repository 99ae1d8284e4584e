//! Deterministic sampling: a seeded generator, stratified points in the unit square, and the
//! per-pixel seeds that make the same command give the same numbers.

/// Sample `i` of `n` in the unit square: a jittered k × k grid when n = k², otherwise n
/// strata along u with v uniformly random.
pub fn stratified(i: u32, n: u32, rng: &mut Rng) -> (f32, f32) {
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
