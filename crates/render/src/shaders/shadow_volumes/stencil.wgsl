// Shadow volumes in the camera: the volumes' faces count in the stencil buffer (no colour),
// then a full-screen pass writes visibility 0 where the count is not zero. With the debug
// view the same faces are also counted, without depth test, into an overdraw target, shown
// as a heat map over the image.


// Homogeneous world positions: w = 0 is a point at infinity (depth clamping keeps it).
@vertex
fn vs_volume(@location(0) p: vec4<f32>) -> @builtin(position) vec4<f32> {
    return view.view_proj * p;
}

// Stencil only: the colour target is masked off.
@fragment
fn fs_nothing() -> @location(0) vec4<f32> {
    return vec4<f32>(0.0);
}

// One per fragment, added up.
@fragment
fn fs_overdraw() -> @location(0) vec4<f32> {
    return vec4<f32>(1.0, 0.0, 0.0, 1.0);
}

@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_clip(i);
}

// Stencil test `not equal 0` passes only inside some volume: visibility 0 there.
@fragment
fn fs_shadowed() -> @location(0) vec4<f32> {
    return vec4<f32>(0.0, 1.0, 1.0, 1.0);
}

@group(1) @binding(0) var overdraw: texture_2d<f32>;

// Overdraw as a heat map: 1 layer blue, then green, yellow, red at 16 and more.
@fragment
fn fs_heat(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let n = textureLoad(overdraw, vec2<i32>(frag.xy), 0).r;
    if n < 0.5 {
        discard;
    }
    let x = clamp(log2(n) / 4.0, 0.0, 1.0);
    let c = clamp(vec3<f32>(2.0 * x - 0.5, 1.0 - abs(2.0 * x - 1.0) * 1.2, 1.0 - 2.0 * x), vec3<f32>(0.0), vec3<f32>(1.0));
    return vec4<f32>(c, 0.65);
}
