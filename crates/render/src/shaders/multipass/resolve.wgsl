// multipass: a light's count of lit samples (added by its base technique, one per hard shadow
// that lights the point) divided by the number of samples: its visibility.

struct Resolve {
    layer: u32,
    inv_samples: f32,
    _pad0: u32,
    _pad1: u32,
};

@group(0) @binding(0) var<uniform> resolve: Resolve;
@group(0) @binding(1) var counts: texture_2d_array<f32>;

@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_clip(i);
}

@fragment
fn fs_resolve(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let lit = textureLoad(counts, vec2<i32>(p.xy), i32(resolve.layer), 0).r;
    return vec4<f32>(lit * resolve.inv_samples, 1.0, 1.0, 1.0);
}
