// Shared by every pass: the camera, the lights, the scene's vertex format.
// The Rust side of these structs is `crate::uniforms`; a unit test checks that the sizes match.

struct View {
    view_proj: mat4x4<f32>,
    inv_view_proj: mat4x4<f32>,
    camera_ws: vec4<f32>,
    // width, height, 1 / width, 1 / height
    viewport: vec4<f32>,
    ambient: f32,
    light_count: u32,
    _pad0: u32,
    _pad1: u32,
};

const LIGHT_POINT: u32 = 0u;
const LIGHT_SPOT: u32 = 1u;
const LIGHT_DIRECTIONAL: u32 = 2u;

struct Light {
    // xyz: emitter centre (point, spot); w: kind (LIGHT_*), as a float
    position_ws: vec4<f32>,
    // xyz: the unit direction the light travels (spot, directional); w: cos of the cone angle
    direction_ws: vec4<f32>,
    // rgb: colour × intensity; w: cos of the full-intensity inner cone
    radiance: vec4<f32>,
    // x: emitter radius (point, spot); y: tan and z: sin of the angular radius (directional)
    size: vec4<f32>,
};

fn light_kind(l: Light) -> u32 {
    return u32(l.position_ws.w + 0.5);
}

// Unit vector from a surface point towards the light's centre.
fn dir_to_light(l: Light, p_ws: vec3<f32>) -> vec3<f32> {
    if light_kind(l) == LIGHT_DIRECTIONAL {
        return -l.direction_ws.xyz;
    }
    return normalize(l.position_ws.xyz - p_ws);
}

// A triangle covering the screen: vertex_index 0, 1, 2 -> (-1,-1), (3,-1), (-1,3).
fn fullscreen_clip(vertex_index: u32) -> vec4<f32> {
    let uv = vec2<f32>(f32((vertex_index << 1u) & 2u), f32(vertex_index & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}
