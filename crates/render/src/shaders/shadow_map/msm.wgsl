// Moment shadow maps (Peters & Klein 2015), Hamburger 4MSM: four moments (z, z², z³, z⁴)
// stored through the paper's optimised quantisation (an affine map that spreads them over the
// 16-bit range), and the sharpest lower bound on the shadowed fraction consistent with them.

// The quantisation (its rows as WGSL columns, so `Q * b`), its offset and its inverse.
const MSM_Q: mat4x4<f32> = mat4x4<f32>(
    vec4<f32>(-2.07224649, 13.7948857237, 0.105877704, 9.7924062118),
    vec4<f32>(32.23703778, -59.4683975703, -1.9077466311, -33.7652110555),
    vec4<f32>(-68.571074599, 82.0359750338, 9.3496555107, 47.9456096605),
    vec4<f32>(39.3703274134, -35.364903257, -6.6543490743, -23.9728048165)
);
const MSM_Q_OFFSET: f32 = 0.035955884801;
const MSM_Q_INV: mat4x4<f32> = mat4x4<f32>(
    vec4<f32>(0.2227744146, 0.1549679261, 0.1451988946, 0.163127443),
    vec4<f32>(0.0771972861, 0.1394629426, 0.2120202157, 0.2591432266),
    vec4<f32>(0.7926986636, 0.7963415838, 0.7258694464, 0.6539092497),
    vec4<f32>(0.0319417555, -0.1722823173, -0.2758014811, -0.3376131734)
);
// The moment bias pulls the moments towards (0.5, 0.5, 0.5, 0.5) so the Hankel matrix stays
// invertible at 16 bits (the paper: 3·10⁻⁵ at 32 bits, more at 16).
const MSM_MOMENT_BIAS: f32 = 3e-4;

fn moments_of(z: f32) -> vec4<f32> {
    let z2 = z * z;
    let q = MSM_Q * vec4<f32>(z, z2, z2 * z, z2 * z2);
    return q + vec4<f32>(MSM_Q_OFFSET, 0.0, 0.0, 0.0);
}

// Hamburger 4MSM: from the biased moments b, the Cholesky factors of the Hankel matrix, the
// two other support points z1, z2 of the three-point distribution through the receiver's z,
// and the weight of those in front of z.
fn moment_visibility(m: vec4<f32>, z: f32) -> f32 {
    let moments = MSM_Q_INV * (m - vec4<f32>(MSM_Q_OFFSET, 0.0, 0.0, 0.0));
    let b = mix(moments, vec4<f32>(0.5), MSM_MOMENT_BIAS);
    let l32_d22 = fma(-b.x, b.y, b.z);
    let d22 = fma(-b.x, b.x, b.y);
    let squared_variance = fma(-b.y, b.y, b.w);
    let d33_d22 = dot(vec2<f32>(squared_variance, -l32_d22), vec2<f32>(d22, l32_d22));
    let inv_d22 = 1.0 / d22;
    let l32 = l32_d22 * inv_d22;
    // Solve B c = (1, z, z²) by forward substitution, scaling and back substitution.
    var c = vec3<f32>(1.0, z, z * z);
    c.y -= b.x;
    c.z -= b.y + l32 * c.y;
    c.y *= inv_d22;
    c.z *= d22 / d33_d22;
    c.y -= l32 * c.z;
    c.x -= dot(c.yz, b.xy);
    // The roots of c.x + c.y t + c.z t² are the other two support points.
    let p = c.y / c.z;
    let q = c.x / c.z;
    let r = sqrt(max(p * p * 0.25 - q, 0.0));
    let z1 = -p * 0.5 - r;
    let z2 = -p * 0.5 + r;
    var sw = vec4<f32>(0.0);
    if z2 < z {
        sw = vec4<f32>(z1, z, 1.0, 1.0);
    } else if z1 < z {
        sw = vec4<f32>(z, z1, 0.0, 1.0);
    }
    let quotient = (sw.x * z2 - b.x * (sw.x + z2) + b.y) / ((z2 - sw.y) * (z - z1));
    let shadow = clamp(sw.z + sw.w * quotient, 0.0, 1.0);
    return 1.0 - shadow;
}

// Mean and standard deviation of the filtered depths (the `debug=moments` view), from the
// moments taken back through the quantisation.
fn moments_mean_spread(m: vec4<f32>) -> vec2<f32> {
    let b = MSM_Q_INV * (m - vec4<f32>(MSM_Q_OFFSET, 0.0, 0.0, 0.0));
    return vec2<f32>(b.x, sqrt(max(b.y - b.x * b.x, 0.0)));
}
