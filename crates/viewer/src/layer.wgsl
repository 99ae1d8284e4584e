// A visibility layer drawn grey: the "visibility layer" and "ambient layer" debug views.
// After common.wgsl.

struct LayerUniform {
    layer: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
};

@group(0) @binding(0) var layers: texture_2d_array<f32>;
@group(0) @binding(1) var<uniform> u: LayerUniform;

// The picture is plain Rgba8Unorm holding sRGB-encoded bytes (as the lit image's).
@fragment
fn fs_layer(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let v = srgb_encode(textureLoad(layers, vec2<i32>(p.xy), i32(u.layer), 0).r);
    return vec4<f32>(v, v, v, 1.0);
}
