// The camera's vertex shader and its varyings (composed after `frame_group.wgsl`).

struct SceneVarying {
    @builtin(position) clip: vec4<f32>,
    @location(0) position_ws: vec3<f32>,
    @location(1) normal_ws: vec3<f32>,
    @location(2) color: vec3<f32>,
    @location(3) @interpolate(flat) object_id: u32,
};

// The camera passes (G-buffer and lighting) share this one vertex shader, so their depths
// are bit-identical and the lighting pass can test depth with `Equal`.
@vertex
fn vs_scene(v: SceneVertex) -> SceneVarying {
    var out: SceneVarying;
    out.clip = view.view_proj * vec4<f32>(v.position_ws, 1.0);
    out.position_ws = v.position_ws;
    out.normal_ws = v.normal_ws;
    out.color = v.color;
    out.object_id = v.object_id;
    return out;
}

// Surfaces are two-sided (open meshes are seen from both sides): the shading normal faces
// the viewer.
fn facing_normal(n: vec3<f32>, front: bool) -> vec3<f32> {
    let u = normalize(n);
    return select(-u, u, front);
}
