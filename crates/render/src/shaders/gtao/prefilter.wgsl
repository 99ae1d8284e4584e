// GTAO's view-depth MIP chain. `linearise`: mip 0, the distance in front of the camera
// (-z = P[3][2] / (d + P[2][2]) for wgpu's [0, 1] depth) of every pixel of the depth buffer.
// `downsample`: each further mip, the mean of the 2 x 2 texels below weighted towards the
// nearest (XeGTAO's filter: a texel more than 0.75 of the radius behind the nearest of the four
// counts nothing), so that an object's edge does not average into a surface between the two.
// Composed after common.wgsl.

@group(0) @binding(0) var<uniform> g: Gtao;
// The mip below the one written (downsample only).
@group(0) @binding(1) var below: texture_2d<f32>;
@group(0) @binding(2) var out: texture_storage_2d<r32float, write>;
// The camera's depth buffer: depth in x.
@group(1) @binding(0) var depth: texture_2d<f32>;

@compute @workgroup_size(8, 8, 1)
fn linearise(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(out);
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    let d = textureLoad(depth, vec2<i32>(id.xy), 0).x;
    let z = g.proj[3][2] / (d + g.proj[2][2]);
    textureStore(out, vec2<i32>(id.xy), vec4<f32>(z, 0.0, 0.0, 0.0));
}

@compute @workgroup_size(8, 8, 1)
fn downsample(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(out);
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    let last = vec2<i32>(textureDimensions(below)) - 1;
    let base = vec2<i32>(id.xy) * 2;
    var d: array<f32, 4>;
    for (var i = 0; i < 4; i++) {
        d[i] = textureLoad(below, min(base + vec2<i32>(i & 1, i >> 1), last), 0).x;
    }
    let nearest = min(min(d[0], d[1]), min(d[2], d[3]));
    let r = max(g.shape.z, 1e-6);
    var sum = 0.0;
    var weight = 0.0;
    for (var i = 0; i < 4; i++) {
        // XeGTAO's weights: 1 within 0.29 r of the nearest, none beyond 0.75 r.
        let w = saturate((0.75 * r - (d[i] - nearest)) / (0.46 * r));
        sum += w * d[i];
        weight += w;
    }
    textureStore(out, vec2<i32>(id.xy), vec4<f32>(sum / weight, 0.0, 0.0, 0.0));
}
