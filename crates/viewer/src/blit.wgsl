// The viewer's canvas (3D view and panel) copied pixel for pixel onto the window's surface.
// After common.wgsl.

@group(0) @binding(0) var canvas: texture_2d<f32>;

// An sRGB surface encodes on write.
@fragment
fn fs_blit(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    return textureLoad(canvas, vec2<i32>(p.xy), 0);
}

// A surface without an sRGB format stores what it is given: encode here.
@fragment
fn fs_blit_encode(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let c = textureLoad(canvas, vec2<i32>(p.xy), 0);
    return vec4<f32>(srgb_encode(c.r), srgb_encode(c.g), srgb_encode(c.b), c.a);
}
