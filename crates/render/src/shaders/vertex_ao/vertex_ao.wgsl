// Per-vertex ambient occlusion drawn into the ambient layer: the scene drawn again with the
// camera's own vertex shader (`vs_scene`, so its depths equal the pre-pass's and the depth test
// `Equal` keeps exactly the visible surface), each vertex carrying its baked AO, interpolated
// across the triangle. Composed after the scene pass's parts.

struct AoVarying {
    @builtin(position) clip: vec4<f32>,
    @location(0) ao: f32,
};

@vertex
fn vs_vertex_ao(v: SceneVertex, @location(4) ao: f32) -> AoVarying {
    var out: AoVarying;
    // vs_scene's own expression.
    out.clip = view.view_proj * vec4<f32>(v.position_ws, 1.0);
    out.ao = ao;
    return out;
}

@fragment
fn fs_vertex_ao(in: AoVarying) -> @location(0) vec4<f32> {
    return vec4<f32>(clamp(in.ao, 0.0, 1.0), 1.0, 1.0, 1.0);
}
