// Debug view of a light's maps (`debug=shadow-map`): the depths, linearised (near white, far
// dark, nothing drawn black), one tile per layer (cube faces, cascades) in a corner of the
// image. Reads the R32Uint copy of the depths (GL cannot load a depth texture).

struct DebugView {
    // x, y, width, height of the overlay in pixels
    rect: vec4<f32>,
    // x: columns; y: layers; z: perspective (1) or not; w: unused
    grid: vec4<f32>,
    // near, far of the maps (world units along the light's axis)
    range: vec4<f32>,
};

@group(0) @binding(0) var<uniform> dbg: DebugView;
@group(0) @binding(1) var depth_bits: texture_2d_array<u32>;

@vertex
fn vs_debug(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

@fragment
fn fs_debug(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let cols = u32(dbg.grid.x);
    let layers = u32(dbg.grid.y);
    let rows = (layers + cols - 1u) / cols;
    let local = (frag.xy - dbg.rect.xy) / dbg.rect.zw; // 0..1 over the overlay
    let cell = vec2<f32>(local.x * f32(cols), local.y * f32(rows));
    let tile = vec2<u32>(cell);
    let layer = tile.y * cols + tile.x;
    if layer >= layers {
        return vec4<f32>(0.1, 0.1, 0.1, 1.0);
    }
    let f = fract(cell);
    if any(f < vec2<f32>(0.01)) {
        return vec4<f32>(0.9, 0.3, 0.1, 1.0); // tile border
    }
    let dims = vec2<f32>(textureDimensions(depth_bits));
    let texel = vec2<i32>(clamp(f * dims, vec2<f32>(0.0), dims - 1.0));
    let z = bitcast<f32>(textureLoad(depth_bits, texel, i32(layer), 0).r);
    if z >= 1.0 {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let n = dbg.range.x;
    let fa = dbg.range.y;
    var d = n + z * (fa - n);
    if dbg.grid.z > 0.5 {
        d = fa * n / (fa - z * (fa - n));
    }
    let g = 1.0 - clamp((d - n) / (fa - n), 0.0, 1.0);
    return vec4<f32>(vec3<f32>(g * g), 1.0);
}
