// The G-buffer from another renderer's depth buffer (`Renderer::use_depth`): each pixel's
// world point from its depth through that renderer's inverse view-projection, its normal from
// the nearer neighbour on each axis (the facet the pixel lies on, turned toward the eye), no
// object or triangle id (object 0, no facet: techniques skip the facet's own shadow). The
// camera's depth-stencil gets the point's depth in penumbra's own projection.

struct FromDepth {
    inv_view_proj: mat4x4<f32>,
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    // width, height, reversed (1: far at 0), unused
    shape: vec4<u32>,
};

@group(0) @binding(0) var<uniform> fd: FromDepth;
@group(0) @binding(1) var their_depth: texture_2d<f32>;

// The world point at `px` (w 1), or w 0 where the depth is the far plane (no surface).
fn world_at(px: vec2<i32>) -> vec4<f32> {
    let q = clamp(px, vec2<i32>(0), vec2<i32>(fd.shape.xy) - 1);
    let d = textureLoad(their_depth, q, 0).x;
    let far = select(1.0, 0.0, fd.shape.z != 0u);
    if d == far {
        return vec4<f32>(0.0);
    }
    let uv = (vec2<f32>(q) + 0.5) / vec2<f32>(fd.shape.xy);
    let ndc = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, d, 1.0);
    let w = fd.inv_view_proj * ndc;
    return vec4<f32>(w.xyz / w.w, 1.0);
}

// The step to the neighbour on one axis nearer in depth (the same surface, most likely).
fn tangent(c: vec3<f32>, px: vec2<i32>, axis: vec2<i32>) -> vec3<f32> {
    let a = world_at(px + axis);
    let b = world_at(px - axis);
    let da = select(1e30, length(a.xyz - c), a.w != 0.0);
    let db = select(1e30, length(b.xyz - c), b.w != 0.0);
    if da <= db {
        return a.xyz - c;
    }
    return c - b.xyz;
}

struct GBufferOut {
    @location(0) position: vec4<u32>,
    @location(1) normal: vec4<u32>,
    @builtin(frag_depth) depth: f32,
};

@vertex
fn vs_from_depth(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

@fragment
fn fs_from_depth(@builtin(position) frag: vec4<f32>) -> GBufferOut {
    let px = vec2<i32>(frag.xy);
    let c = world_at(px);
    if c.w == 0.0 {
        discard;
    }
    var n = cross(tangent(c.xyz, px, vec2<i32>(0, 1)), tangent(c.xyz, px, vec2<i32>(1, 0)));
    if dot(n, n) == 0.0 {
        n = fd.eye.xyz - c.xyz;
    }
    n = normalize(n);
    if dot(n, fd.eye.xyz - c.xyz) < 0.0 {
        n = -n;
    }
    let clip = fd.view_proj * vec4<f32>(c.xyz, 1.0);
    var out: GBufferOut;
    out.position = vec4<u32>(bitcast<vec3<u32>>(c.xyz), 1u);
    out.normal = vec4<u32>(bitcast<vec3<u32>>(n), 0u);
    out.depth = clamp(clip.z / clip.w, 0.0, 1.0);
    return out;
}
