// Percentage-closer filtering (Reeves, Salesin and Cook 1987): n comparisons around the
// lookup, visibility = lit taps / n. The comparison results are filtered, never the depths.
// filter.x: taps; filter.y: radius in texels; filter.z: pattern (0 grid, 1 poisson, 2 hardware).

fn filter_visibility(lk: Lookup, pixel: vec2<f32>) -> f32 {
    let n = u32(shadow_light.kernel.x);
    let radius = shadow_light.kernel.y;
    let pattern = u32(shadow_light.kernel.z + 0.5);
    let texel_uv = 1.0 / shadow_light.texel.x;
    if pattern == 2u {
        // The sampler (bilinear in this mode) does its own 2×2 comparison filter.
        return compare_tap(lk.uv, lk.layer, reference_depth(lk, 1.0));
    }
    var lit = 0.0;
    if pattern == 0u {
        // A k × k grid spanning [-radius, radius] (k = round(sqrt(n))).
        let k = max(u32(round(sqrt(f32(n)))), 1u);
        for (var j = 0u; j < k; j++) {
            for (var i = 0u; i < k; i++) {
                let g = (vec2<f32>(f32(i), f32(j)) + 0.5) / f32(k) * 2.0 - 1.0;
                let o = g * radius;
                lit += compare_tap(lk.uv + o * texel_uv, lk.layer, reference_depth(lk, length(o)));
            }
        }
        return lit / f32(k * k);
    }
    // Poisson disk, rotated per pixel by interleaved gradient noise; beyond 32 taps the disk
    // is reused at a second rotation.
    let angle = 6.2831853 * interleaved_gradient_noise(pixel);
    for (var i = 0u; i < n; i++) {
        let o = poisson_tap(i, n, angle) * radius;
        lit += compare_tap(lk.uv + o * texel_uv, lk.layer, reference_depth(lk, length(o)));
    }
    return lit / f32(max(n, 1u));
}
