// Percentage-closer soft shadows (Fernando 2005): (1) blocker search, the mean depth of the
// map texels nearer than the receiver that lie inside the cone from the receiver to the
// light's disc (tested at each texel's own depth: the paper's region on the near plane is its
// widest slice);
// (2) penumbra width from the light's size by similar triangles; (3) PCF with that width.
// filter.x: blocker taps; filter.y: PCF taps; filter.z: light radius (world units) for a
// perspective map, tan of the angular radius for a directional one; filter.w: the largest
// kernel radius in texels (the search window caps the widest penumbra).

// Where the blocker search puts a tap: the cone from the receiver to the light's disc,
// sliced at depths spread evenly from the receiver (s = 0) to the nearest depth the search
// reaches (s = 1; the near plane, or nearer the receiver where the search is capped), has
// radius R (d - z) / z, so a tap whose area fraction in the unit disk is s goes to the
// radius of the slice at z = d - s (d - n), as a fraction of the search radius:
// s n / (d - s (d - n)) for a perspective map, s for a sun. Taps crowd the centre, where
// blockers near the receiver (contact shadows, thin occluders) are relevant only.
fn depth_layer_radius(lk: Lookup, s: f32, search: f32) -> f32 {
    if !is_perspective() {
        return s;
    }
    let r = shadow_light.kernel.z;
    let n = r * lk.d / (r + search * lk.texel_ws); // where R (d - n) / n = the search radius
    return s * n / max(lk.d - s * (lk.d - n), 1e-6);
}

fn filter_visibility(lk: Lookup, pixel: vec2<f32>) -> f32 {
    let max_texels = shadow_light.kernel.w;
    let angle = 6.2831853 * interleaved_gradient_noise(pixel);
    // (1) Search the region through which the receiver sees the light.
    let search = blocker_search_texels(lk);
    let blocker_taps = u32(shadow_light.kernel.x);
    var sum = 0.0;
    var count = 0.0;
    // Tap 0 is the lookup itself: a blocker thinner than the tap spacing (the thin pole)
    // is still found where it matters most.
    for (var i = 0u; i <= blocker_taps; i++) {
        var o = vec2<f32>(0.0);
        if i > 0u {
            let pd = poisson_tap(i - 1u, blocker_taps, angle);
            o = pd * (depth_layer_radius(lk, dot(pd, pd), search) / max(length(pd), 1e-6)) * search;
        }
        let tap = snap_tap(lk, o);
        let z = bitcast<f32>(textureLoad(shadow_depth_bits, tap.texel, lk.layer, 0).r);
        // A texel nearer than the receiver blocks part of the light only if it lies inside
        // the cone from the receiver to the light's disc at its own depth: within
        // penumbra_world(d, z) of the receiver (the region on the near plane overestimates it
        // for every deeper blocker). Half a texel diagonal of slack for the snapped tap.
        let zl = linear_depth(z);
        let in_cone = length(tap.o) <= penumbra_world(lk.d, zl) / lk.texel_ws + 0.71;
        if z < reference_depth_plane(lk, tap.o) && in_cone {
            sum += zl;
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
        let tap = snap_tap(lk, poisson_tap(i, taps, -angle) * radius);
        lit += compare_tap(tap.uv, lk.layer, reference_depth_plane(lk, tap.o));
    }
    return lit / f32(max(taps, 1u));
}
