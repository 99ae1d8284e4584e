// Depth pre-pass that also writes the G-buffer: exact world-space position and normal.

struct GBufferOut {
    @location(0) position: vec4<u32>,
    @location(1) normal: vec4<u32>,
};

@fragment
fn fs_gbuffer(in: SceneVarying, @builtin(front_facing) front: bool) -> GBufferOut {
    let n = facing_normal(in.normal_ws, front);
    var out: GBufferOut;
    out.position = vec4<u32>(bitcast<vec3<u32>>(in.position_ws), in.object_id + 1u);
    out.normal = vec4<u32>(bitcast<vec3<u32>>(n), 0u);
    return out;
}
