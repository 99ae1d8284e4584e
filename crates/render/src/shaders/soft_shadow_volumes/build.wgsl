// Penumbra wedges built on the GPU: one invocation per triangle of the scene's adjacency
// (`shaders/common/adjacency.wgsl`, composed before this with `wedge.wgsl`), finding its
// silhouette edges by the hard volumes' rule (`casting`) and appending one wedge per edge.
// The CPU twin is `crate::wedges::wedge_record`.

struct WedgeCounts {
    // draw_indirect of the wedges' hulls: 18 vertices a wedge
    hull_vertices: atomic<u32>,
    hull_instances: u32,
    hull_first_vertex: u32,
    hull_first_instance: u32,
    // draw_indirect of a full-screen triangle per wedge that holds the camera
    inside_vertices: u32,
    inside_instances: atomic<u32>,
    inside_first_vertex: u32,
    inside_first_instance: u32,
};

@group(0) @binding(0) var<uniform> params: WedgeParams;
@group(0) @binding(1) var<storage, read_write> wedges: array<Wedge>;
@group(0) @binding(2) var<storage, read_write> counts: WedgeCounts;
@group(0) @binding(3) var<storage, read_write> inside: array<u32>;
@group(0) @binding(4) var<storage, read> cast_bits: array<u32>;

struct Plane {
    n: vec3<f32>,
    d: f32,
};

fn plane_through(n: vec3<f32>, p: vec3<f32>) -> Plane {
    return Plane(n, -dot(n, p));
}

// The plane through end e tangent to the emitter, leaning outwards along `along`; n = 0 when
// there is none.
fn side_plane(e: vec3<f32>, along: vec3<f32>) -> Plane {
    var g: vec3<f32>;
    var s: f32;
    if light_is_directional(params) {
        g = -normalize(params.light.xyz);
        s = sin(params.eye.w);
    } else {
        let to_c = params.light.xyz - e;
        let dist = length(to_c);
        if dist <= params.eye.w {
            return Plane(vec3<f32>(0.0), 0.0);
        }
        g = to_c / dist;
        s = params.eye.w / dist;
    }
    let o = along - g * dot(along, g);
    if dot(o, o) <= 1e-20 {
        return Plane(vec3<f32>(0.0), 0.0);
    }
    let out = normalize(o);
    return plane_through(-out * sqrt(max(1.0 - s * s, 0.0)) + g * s, e);
}

fn away_from_light(p: vec3<f32>) -> vec3<f32> {
    if light_is_directional(params) {
        return params.light.xyz;
    }
    return p - params.light.xyz;
}

// The line where two planes through `e` meet, pointing away from the light.
fn lateral(a: Plane, b: Plane, e: vec3<f32>) -> vec4<f32> {
    var d = normalize(cross(a.n, b.n));
    if dot(d, away_from_light(e)) < 0.0 {
        d = -d;
    }
    return vec4<f32>(d, 0.0);
}

// The wedge of edge e0 → e1: planes through the edge tangent to the emitter (front and back)
// and at each end; e0.w = 2 when there is none (the edge's line meets the light).
fn build_wedge(e0: vec3<f32>, e1: vec3<f32>) -> Wedge {
    var w: Wedge;
    w.e0 = vec4<f32>(e0, 2.0);
    w.e1 = vec4<f32>(e1, 1.0);
    let len = length(e1 - e0);
    if len <= 0.0 {
        return w;
    }
    let u = (e1 - e0) / len;
    var a: vec3<f32>;
    var sa: f32;
    if light_is_directional(params) {
        let s = -normalize(params.light.xyz);
        let sp = s - u * dot(u, s);
        let l = length(sp);
        let sin_a = sin(params.eye.w);
        if l <= sin_a {
            return w;
        }
        a = sp / l;
        sa = sin_a / l;
    } else {
        let c = params.light.xyz;
        let foot = e0 + u * dot(u, c - e0);
        let to_c = c - foot;
        let h = length(to_c);
        if h <= params.eye.w {
            return w;
        }
        a = to_c / h;
        sa = params.eye.w / h;
    }
    let b = cross(u, a);
    let sb = sqrt(max(1.0 - sa * sa, 0.0));
    let front = plane_through(a * sa + b * sb, e0);
    let back = plane_through(a * sa - b * sb, e0);
    let s0 = side_plane(e0, u);
    let s1 = side_plane(e1, -u);
    if dot(s0.n, s0.n) == 0.0 || dot(s1.n, s1.n) == 0.0 {
        return w;
    }
    let eye = params.eye.xyz;
    var camera_inside = true;
    for (var i = 0; i < 4; i++) {
        var pl = front;
        if i == 1 { pl = back; }
        if i == 2 { pl = s0; }
        if i == 3 { pl = s1; }
        camera_inside = camera_inside && dot(pl.n, eye) + pl.d <= 0.0;
    }
    w.e0 = vec4<f32>(e0, select(0.0, 1.0, camera_inside));
    w.f0 = lateral(front, s0, e0);
    w.b0 = lateral(back, s0, e0);
    w.f1 = lateral(front, s1, e1);
    w.b1 = lateral(back, s1, e1);
    return w;
}

@compute @workgroup_size(1)
fn reset() {
    atomicStore(&counts.hull_vertices, 0u);
    counts.hull_instances = 1u;
    counts.hull_first_vertex = 0u;
    counts.hull_first_instance = 0u;
    counts.inside_vertices = 3u;
    atomicStore(&counts.inside_instances, 0u);
    counts.inside_first_vertex = 0u;
    counts.inside_first_instance = 0u;
}

@compute @workgroup_size(64)
fn build(@builtin(global_invocation_id) gid: vec3<u32>) {
    let t = gid.x + gid.y * params.row_threads;
    if t >= params.triangle_count {
        return;
    }
    let c = casting(t, params.light, cast_bits[params.cast_offset + triangle_object(t)]);
    if !c.casts {
        return;
    }
    for (var k = 0u; k < 3u; k++) {
        if !c.emit[k] {
            continue;
        }
        let w = build_wedge(c.p[k], c.p[(k + 1u) % 3u]);
        if w.e0.w > 1.5 {
            continue;
        }
        let slot = atomicAdd(&counts.hull_vertices, 18u) / 18u;
        wedges[slot] = w;
        if w.e0.w > 0.5 {
            inside[atomicAdd(&counts.inside_instances, 1u)] = slot;
        }
    }
}
