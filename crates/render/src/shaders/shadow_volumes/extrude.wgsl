// Shadow-volume extrusion in a compute shader: the work the lecture gives to a geometry shader
// fed "triangles with adjacency". One invocation per triangle; the rules are those of
// `techniques::shadow_volumes::geometry::extrude_cpu` (the CPU reference), line for line.

struct ExtrudeParams {
    // xyz: light position (w = 1) or direction of travel (w = 0)
    light: vec4<f32>,
    // xyz: the camera; w: the least distance a near vertex moves away from the light
    eye: vec4<f32>,
    // ... and otherwise this times its squared distance to the camera (depth resolution)
    nudge_per_dist2: f32,
    triangle_count: u32,
    // invocations per row of the dispatch grid (x groups × 64)
    row_threads: u32,
    // where this light's per-object `cast` bits start
    cast_offset: u32,
};

// Two `draw_indirect` argument blocks, filled by appending.
struct DrawCounts {
    side_vertices: atomic<u32>,
    side_instances: u32,
    side_first_vertex: u32,
    side_first_instance: u32,
    cap_vertices: atomic<u32>,
    cap_instances: u32,
    cap_first_vertex: u32,
    cap_first_instance: u32,
};

// Group 1 is the scene's adjacency (`shaders/common/adjacency.wgsl`, composed before this).
@group(0) @binding(0) var<uniform> params: ExtrudeParams;
@group(0) @binding(1) var<storage, read_write> sides: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> caps: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> counts: DrawCounts;
// Per light and object: which triangles cast (CAST_LIT, CAST_UNLIT).
@group(0) @binding(4) var<storage, read> cast_bits: array<u32>;

fn is_directional() -> bool {
    return params.light.w < 0.5;
}

fn away(p: vec3<f32>) -> vec3<f32> {
    if is_directional() {
        return params.light.xyz;
    }
    return p - params.light.xyz;
}

fn near_vertex(p: vec3<f32>) -> vec4<f32> {
    let d = away(p);
    var u = vec3<f32>(0.0);
    if dot(d, d) > 0.0 {
        u = normalize(d);
    }
    let e = p - params.eye.xyz;
    let nudge = max(params.eye.w, params.nudge_per_dist2 * dot(e, e));
    return vec4<f32>(p + u * nudge, 1.0);
}

fn far_vertex(p: vec3<f32>) -> vec4<f32> {
    return vec4<f32>(away(p), 0.0);
}

@compute @workgroup_size(1)
fn reset() {
    atomicStore(&counts.side_vertices, 0u);
    counts.side_instances = 1u;
    counts.side_first_vertex = 0u;
    counts.side_first_instance = 0u;
    atomicStore(&counts.cap_vertices, 0u);
    counts.cap_instances = 1u;
    counts.cap_first_vertex = 0u;
    counts.cap_first_instance = 0u;
}

@compute @workgroup_size(64)
fn extrude(@builtin(global_invocation_id) gid: vec3<u32>) {
    let t = gid.x + gid.y * params.row_threads;
    if t >= params.triangle_count {
        return;
    }
    let c = casting(t, params.light, cast_bits[params.cast_offset + triangle_object(t)]);
    if !c.casts {
        return;
    }
    let p = c.p;
    let emit = c.emit;
    let n_edges = c.edges;
    let per_side = select(6u, 3u, is_directional());
    var s = atomicAdd(&counts.side_vertices, n_edges * per_side);
    for (var k = 0u; k < 3u; k++) {
        if !emit[k] {
            continue;
        }
        let a = p[k];
        let b = p[(k + 1u) % 3u];
        let an = near_vertex(a);
        let bn = near_vertex(b);
        sides[s] = bn;
        sides[s + 1u] = an;
        sides[s + 2u] = far_vertex(a);
        if !is_directional() {
            sides[s + 3u] = bn;
            sides[s + 4u] = far_vertex(a);
            sides[s + 5u] = far_vertex(b);
        }
        s += per_side;
    }

    let per_cap = select(6u, 3u, is_directional());
    let q = atomicAdd(&counts.cap_vertices, per_cap);
    caps[q] = near_vertex(p[0]);
    caps[q + 1u] = near_vertex(p[1]);
    caps[q + 2u] = near_vertex(p[2]);
    if !is_directional() {
        caps[q + 3u] = far_vertex(p[0]);
        caps[q + 4u] = far_vertex(p[2]);
        caps[q + 5u] = far_vertex(p[1]);
    }
}
