// Read access to the G-buffer for full-screen passes (group 1 by convention).
// Positions and normals are stored as the bits of f32 in Rgba32Uint targets: exact, and a
// render target format both Vulkan and GL accept (GL cannot render to R32Float/Rgba32Float).

@group(1) @binding(0) var gbuf_position: texture_2d<u32>;
@group(1) @binding(1) var gbuf_normal: texture_2d<u32>;

struct Surface {
    valid: bool,
    position_ws: vec3<f32>,
    normal_ws: vec3<f32>,
    // 0 for background, object index + 1 otherwise
    object_id: u32,
    // the triangle drawn (its index in the scene's triangles, `facet.wgsl`'s planes);
    // 0xffffffff for background
    triangle: u32,
};

fn load_surface(pixel: vec2<i32>) -> Surface {
    let p = textureLoad(gbuf_position, pixel, 0);
    let n = textureLoad(gbuf_normal, pixel, 0);
    var s: Surface;
    s.object_id = p.w;
    s.valid = p.w != 0u;
    s.position_ws = bitcast<vec3<f32>>(p.xyz);
    s.normal_ws = bitcast<vec3<f32>>(n.xyz);
    s.triangle = n.w - 1u;
    return s;
}

@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_clip(i);
}
