// Depth pre-pass that also writes the G-buffer: exact world-space position and normal, the
// object seen and the triangle drawn (the scene is one draw, so the primitive index is the
// triangle's index in `Scene::triangles_ws()`; `primitive_index` is Vulkan's PrimitiveId,
// GL's gl_PrimitiveID: core since GLSL 1.50, so both backends here have it).

struct GBufferOut {
    @location(0) position: vec4<u32>,
    @location(1) normal: vec4<u32>,
};

@fragment
fn fs_gbuffer(
    in: SceneVarying,
    @builtin(front_facing) front: bool,
    @builtin(primitive_index) triangle: u32,
) -> GBufferOut {
    let n = facing_normal(in.normal_ws, front);
    var out: GBufferOut;
    out.position = vec4<u32>(bitcast<vec3<u32>>(in.position_ws), in.object_id + 1u);
    out.normal = vec4<u32>(bitcast<vec3<u32>>(n), triangle + 1u);
    return out;
}
