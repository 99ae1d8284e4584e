// `debug=ao`: the raw ambient layer over the whole image, grey (black fully occluded, white
// open), its bytes the AO values as the reference's AO map stores them. Composed after view.

// The visibility layers; the ambient one comes after the lights'.
@group(1) @binding(0) var layers: texture_2d_array<f32>;

@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_clip(i);
}

@fragment
fn fs_ao(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let a = clamp(textureLoad(layers, vec2<i32>(frag.xy), i32(view.light_count), 0).x, 0.0, 1.0);
    // The target is sRGB: decode, so that the stored byte is the AO itself (as in the
    // reference's AO map).
    let lin = select(pow((a + 0.055) / 1.055, 2.4), a / 12.92, a <= 0.04045);
    return vec4<f32>(vec3<f32>(lin), 1.0);
}
