// Shadow mapping (Williams 1978): one comparison with the nearest texel. A hard shadow.

fn filter_visibility(lk: Lookup, pixel: vec2<f32>) -> f32 {
    return compare_tap(lk.uv, lk.layer, reference_depth(lk, 0.0));
}
