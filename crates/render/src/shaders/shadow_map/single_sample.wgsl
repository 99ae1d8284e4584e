// Single-sample soft shadows (Brabec & Seidel 2002): one depth map plus an object-ID map. The
// lookup's hard test says on which side of the hard shadow's edge the receiver lies; a search
// outwards, ring by ring, finds the distance to that edge in the map:
// - lit: the nearest texel that blocks (nearer than the receiver, and another object: the
//   receiver's own surface never darkens it) → the outer penumbra, V = 0.5 + 0.5 min(r / e, 1);
// - in hard shadow: the nearest texel that does not block → the inner penumbra,
//   V = 0.5 − 0.5 min(r / e, 1);
// with e the penumbra's half-width from the blocker depth z_b by similar triangles, R (z − z_b)
// / z_b, in texels at the receiver (pcss's formula). Nothing found within the search radius:
// fully lit or umbra. Plausible, not physical: the nearest edge is not always the one whose
// penumbra reaches the receiver (a high occluder's wide penumbra is cut short by a low one's
// hard edge), and a light seen past two edges is only ever half covered by one.
// kernel.x: rings; kernel.y: taps on the outermost ring; kernel.z: the light's size (radius,
// or tan of a sun's angular radius); kernel.w: the widest search in texels.

struct MapTexel {
    z: f32,
    id: u32,
};

fn map_texel(uv: vec2<f32>, layer: u32) -> MapTexel {
    let dims = vec2<f32>(textureDimensions(shadow_depth_bits).xy);
    let texel = vec2<i32>(clamp(uv * dims, vec2<f32>(0.0), dims - 1.0));
    let t = textureLoad(shadow_depth_bits, texel, layer, 0);
    return MapTexel(bitcast<f32>(t.r), t.g);
}

// A debug colour per object id (0: nothing found).
fn id_colour(id: u32) -> vec3<f32> {
    if id == 0u {
        return vec3<f32>(1.0);
    }
    let h = fract(f32(id) * 0.618034);
    return clamp(abs(fract(vec3<f32>(h) + vec3<f32>(0.0, 0.667, 0.333)) * 6.0 - 3.0) - 1.0,
        vec3<f32>(0.0), vec3<f32>(1.0)) * 0.6 + 0.4;
}

fn filter_visibility(lk: Lookup, pixel: vec2<f32>) -> f32 {
    let texel_uv = 1.0 / shadow_light.texel.x;
    let centre = map_texel(lk.uv, lk.layer);
    let lit = centre.z >= reference_depth(lk, 0.0);
    let search = blocker_search_texels(lk);
    let rings = max(u32(shadow_light.kernel.x), 1u);
    let outer_taps = max(u32(shadow_light.kernel.y), 4u);
    // Per-pixel rotation and ring jitter: the distance is found to within a ring's width,
    // and jittering the rings turns that quantisation into noise instead of bands.
    let noise = interleaved_gradient_noise(pixel);
    let angle = 6.2831853 * noise;
    let jitter = fract(noise * 7.31 + 0.5);
    for (var r = 0u; r < rings; r++) {
        // Quadratic spacing: fine near the lookup, where a small penumbra needs it.
        let f = (f32(r) + jitter) / f32(rings);
        let radius = search * f * f;
        let taps = max(outer_taps * (r + 1u) / rings, 4u);
        for (var i = 0u; i < taps; i++) {
            let a = angle + 6.2831853 * (f32(i) + 0.5 * f32(r % 2u)) / f32(taps);
            let o = vec2<f32>(cos(a), sin(a)) * radius;
            let t = map_texel(lk.uv + o * texel_uv, lk.layer);
            let blocks = t.z < reference_depth(lk, radius);
            if lit && blocks && t.id != lk.object_id {
                // Outer penumbra of this blocker.
                let e = max(penumbra_world(lk.d, linear_depth(t.z)) / lk.texel_ws, 0.5);
                if radius < e {
                    filter_tint = id_colour(t.id);
                }
                return 0.5 + 0.5 * min(radius / e, 1.0);
            }
            if !lit && !blocks {
                // Inner penumbra of the blocker above the receiver.
                let e = max(penumbra_world(lk.d, linear_depth(centre.z)) / lk.texel_ws, 0.5);
                if radius < e {
                    filter_tint = id_colour(centre.id);
                }
                return 0.5 - 0.5 * min(radius / e, 1.0);
            }
        }
    }
    return select(0.0, 1.0, lit);
}
