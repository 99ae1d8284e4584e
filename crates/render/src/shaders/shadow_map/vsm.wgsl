// Variance shadow maps (Donnelly & Lauritzen 2006): two moments (z, z²), Chebyshev's bound.

// The smallest variance: 16-bit moments of z² hold about 11 bits, so a texel's own rounding
// is a variance of ~(2⁻¹¹)² · z²; below it the bound would be acne.
const VSM_MIN_VARIANCE: f32 = 2e-6;

fn moments_of(z: f32) -> vec4<f32> {
    return vec4<f32>(z, z * z, 0.0, 0.0);
}

fn moment_visibility(m: vec4<f32>, z: f32) -> f32 {
    return chebyshev(m.xy, z, VSM_MIN_VARIANCE);
}

// Mean and standard deviation of the filtered depths (the `debug=moments` view).
fn moments_mean_spread(m: vec4<f32>) -> vec2<f32> {
    return vec2<f32>(m.x, sqrt(max(m.y - m.x * m.x, 0.0)));
}
