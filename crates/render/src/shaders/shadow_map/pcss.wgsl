// Percentage-closer soft shadows (Fernando 2005): (1) blocker search, the mean depth of the
// map texels nearer than the receiver within the region the light's disc can see through;
// (2) penumbra width from the light's size by similar triangles; (3) PCF with that width.
// filter.x: blocker taps; filter.y: PCF taps; filter.z: light radius (world units) for a
// perspective map, tan of the angular radius for a directional one; filter.w: the largest
// kernel radius in texels (the search window caps the widest penumbra).

fn filter_visibility(lk: Lookup, pixel: vec2<f32>) -> f32 {
    let texel_uv = 1.0 / shadow_light.texel.x;
    let max_texels = shadow_light.kernel.w;
    let angle = 6.2831853 * interleaved_gradient_noise(pixel);
    // (1) Search the region through which the receiver sees the light.
    let search = blocker_search_texels(lk);
    let blocker_taps = u32(shadow_light.kernel.x);
    var sum = 0.0;
    var count = 0.0;
    let dims = vec2<f32>(textureDimensions(shadow_depth_bits).xy);
    // Tap 0 is the lookup itself: a blocker thinner than the tap spacing (the thin pole)
    // is still found where it matters most.
    for (var i = 0u; i <= blocker_taps; i++) {
        var o = vec2<f32>(0.0);
        if i > 0u {
            o = poisson_tap(i - 1u, blocker_taps, angle) * search;
        }
        let uv = lk.uv + o * texel_uv;
        let texel = vec2<i32>(clamp(uv * dims, vec2<f32>(0.0), dims - 1.0));
        let z = bitcast<f32>(textureLoad(shadow_depth_bits, texel, lk.layer, 0).r);
        if z < reference_depth_plane(lk, o) {
            sum += linear_depth(z);
            count += 1.0;
        }
    }
    if count == 0.0 {
        return 1.0; // no blocker: fully lit
    }
    let db = sum / count;
    // (2) Penumbra half-width on the receiver, in texels at its depth.
    let radius = clamp(penumbra_world(lk.d, db) / lk.texel_ws, 0.5, max_texels);
    // (3) PCF over that radius.
    let taps = u32(shadow_light.kernel.y);
    var lit = 0.0;
    for (var i = 0u; i < taps; i++) {
        let o = poisson_tap(i, taps, -angle) * radius;
        lit += compare_tap(lk.uv + o * texel_uv, lk.layer, reference_depth_plane(lk, o));
    }
    return lit / f32(max(taps, 1u));
}
