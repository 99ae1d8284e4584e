// Exponential variance shadow maps (Lauritzen & McCool 2008), both signs, as Filament ships
// them: depth warped to p = e^(c z'), n = −e^(−c z') with z' = 2z − 1 in [−1, 1], the moments
// (p, p², n, n²), and the smaller of the two Chebyshev bounds. The exponent c (kernel.z) is
// capped at 5.54: e^(2c) must stay below 16-bit floats' largest value, 65504.

const EVSM_MAX_EXPONENT: f32 = 5.54;

fn evsm_warp(z: f32) -> vec2<f32> {
    let c = min(shadow_light.kernel.z, EVSM_MAX_EXPONENT);
    let zz = 2.0 * z - 1.0;
    return vec2<f32>(exp(c * zz), -exp(-c * zz));
}

fn moments_of(z: f32) -> vec4<f32> {
    let w = evsm_warp(z);
    return vec4<f32>(w.x, w.x * w.x, w.y, w.y * w.y);
}

fn moment_visibility(m: vec4<f32>, z: f32) -> f32 {
    let c = min(shadow_light.kernel.z, EVSM_MAX_EXPONENT);
    let w = evsm_warp(z);
    // The minimum variance scales with the warp's slope (dp/dz = 2c p).
    let e = 1e-3;
    let pos = chebyshev(m.xy, w.x, (e * 2.0 * c * w.x) * (e * 2.0 * c * w.x));
    let neg = chebyshev(m.zw, w.y, (e * 2.0 * c * w.y) * (e * 2.0 * c * w.y));
    return min(pos, neg);
}

// Mean and standard deviation of the filtered depths (the `debug=moments` view), from the
// positive warp: its mean unwarped, its deviation divided by the warp's slope 2c p.
fn moments_mean_spread(m: vec4<f32>) -> vec2<f32> {
    let c = min(shadow_light.kernel.z, EVSM_MAX_EXPONENT);
    let p = max(m.x, 1e-6);
    let z = 0.5 * (log(p) / c + 1.0);
    return vec2<f32>(z, sqrt(max(m.y - m.x * m.x, 0.0)) / (2.0 * c * p));
}
