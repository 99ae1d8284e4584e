// Planar projected shadows (TECHNIQUES.md §1): the occluders flattened onto a receiver plane by
// one matrix, drawn where the stencil says the receiver is visible, once per pixel.

struct Planar {
    // world -> world: flattens a point onto the plane along its ray from the light
    projection: mat4x4<f32>,
    // (n, d) with n . x + d = 0, n unit and facing the light
    plane: vec4<f32>,
    // x: what the visibility is multiplied by (1 - opacity); y: the light's height above the
    // plane (point and spot; a huge value for a directional light)
    params: vec4<f32>,
};

@group(1) @binding(0) var<uniform> planar: Planar;

// Receiver pass: the scene's own vertex shader (`vs_scene`, bit-identical depths), depth test
// `Equal`, stencil := 1 where the receiver is what the camera sees. No colour.
@fragment
fn fs_receiver(in: SceneVarying) -> @location(0) vec4<f32> {
    return vec4<f32>(1.0);
}

struct ShadowVarying {
    @builtin(position) clip: vec4<f32>,
    // height of the *original* point above the plane: the clip position is one linear map of
    // the original point (camera x projection), so this interpolates over the original triangle
    @location(0) height: f32,
};

@vertex
fn vs_shadow(v: SceneVertex) -> ShadowVarying {
    var out: ShadowVarying;
    // No division by the projection's w: a point beyond the light gets w < 0 and the
    // rasteriser's clipping (with the discard below) removes it.
    out.clip = view.view_proj * (planar.projection * vec4<f32>(v.position_ws, 1.0));
    out.height = dot(planar.plane.xyz, v.position_ws) + planar.plane.w;
    return out;
}

// Occluder parts below the plane or beyond the light cast nothing.
@fragment
fn fs_shadow(in: ShadowVarying) -> @location(0) vec4<f32> {
    if in.height <= 0.0 || in.height >= planar.params.y {
        discard;
    }
    return vec4<f32>(planar.params.x, 1.0, 1.0, 1.0);
}
