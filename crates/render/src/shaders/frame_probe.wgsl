// A minimal compute pass over the frame contract, run by the tests on every backend: it reads
// the scene's triangles from storage (`scene_storage.wgsl`, group 1) and writes one layer of
// the visibility array through its storage binding (group 0). Each pixel gets the height (y)
// of the first corner of triangle `probe.triangle`, clamped to [0, 1].

struct Probe {
    layer: u32,
    triangle: u32,
    width: u32,
    height: u32,
};

@group(0) @binding(0) var layers: texture_storage_2d_array<rgba16float, write>;
@group(2) @binding(0) var<uniform> probe: Probe;

@compute @workgroup_size(8, 8)
fn probe_layers(@builtin(global_invocation_id) gid: vec3<u32>) {
    if gid.x >= probe.width || gid.y >= probe.height {
        return;
    }
    let p = scene_position(scene_indices[3u * probe.triangle]);
    let v = clamp(p.y, 0.0, 1.0);
    textureStore(layers, vec2<i32>(gid.xy), i32(probe.layer), vec4<f32>(v, 1.0, 1.0, 1.0));
}
