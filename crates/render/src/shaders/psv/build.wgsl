// The TOP tree's build: one invocation per triangle (in a seeded random order, `order`) in
// two passes (its nodes, then its insertion), inserted lock-free (`atomicCompareExchangeWeak` on the links, as PSV's `atomicCompSwap`).
// The tree depends on the order the invocations run in; what the walk answers does not: a
// triangle goes to one side of a plane only when all three vertices are beyond it by the
// margin, so every point of its volume is strictly on that side too, and a point is found
// inside a triangle's volume exactly when its four planes say so, whatever the tree's shape.

struct Node {
    plane: vec4<f32>,
    link: array<atomic<u32>, 4>,
};

@group(0) @binding(1) var<storage, read_write> nodes: array<Node>;
// the triangles in the order they are inserted (a seeded shuffle, uploaded with the scene)
@group(0) @binding(2) var<storage, read> order: array<u32>;

// -1: all three vertices below the plane by their margins, 1: all above, 0: otherwise.
fn side_of(plane: vec4<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>, m: vec3<f32>) -> i32 {
    let d = vec3<f32>(dot(plane.xyz, a), dot(plane.xyz, b), dot(plane.xyz, c)) + plane.w;
    if all(d > m) {
        return 1;
    }
    if all(d < -m) {
        return -1;
    }
    return 0;
}

// a before b, lexicographically: both triangles of an edge build its plane from the same
// ordered pair, so their planes are the same bits up to the sign.
fn before(a: vec3<f32>, b: vec3<f32>) -> bool {
    if a.x != b.x {
        return a.x < b.x;
    }
    if a.y != b.y {
        return a.y < b.y;
    }
    return a.z < b.z;
}

// The shadow plane through the light and the edge a b, the third vertex c on its negative
// side; zero where it is degenerate (the edge points at the light, or c lies within the
// margin of the plane).
fn shadow_plane(a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> vec4<f32> {
    var u = a;
    var v = b;
    if before(b, a) {
        u = b;
        v = a;
    }
    // u × (v − u), not u × v: two long, nearly parallel vectors cancel in u × v, and the
    // plane would miss its own vertices by far more than the margin.
    var n = cross(u, v - u);
    if !point_light() {
        n = cross(v - u, psv.light.xyz);
    }
    let len = length(n);
    if len == 0.0 {
        return vec4<f32>(0.0);
    }
    n = n / len;
    var p = vec4<f32>(n, select(-dot(n, u), 0.0, point_light()));
    // c within the margin of the plane: the triangle is edge-on to the light, and the sign
    // that orients the plane is rounding's.
    let s = dot(n, c) + p.w;
    if abs(s) <= margin(c) {
        return vec4<f32>(0.0);
    }
    return select(p, -p, s > 0.0);
}

// The largest |n·x| / |x| over the triangle a b c (x relative to a point light): at a vertex,
// inside an edge (where the ratio's derivative along it vanishes), or 1 where the triangle's
// cone from the light holds ±n. A directional light's: the largest |distance| at a vertex
// (the distance is linear over the prism).
fn wedge(plane: vec4<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> f32 {
    let n = plane.xyz;
    if !point_light() {
        let d = abs(vec3<f32>(dot(n, a), dot(n, b), dot(n, c)) + plane.w);
        return max(d.x, max(d.y, d.z));
    }
    let s = vec3<f32>(dot(n, cross(b, c)), dot(a, cross(n, c)), dot(a, cross(b, n)));
    if all(s >= vec3<f32>(0.0)) || all(s <= vec3<f32>(0.0)) {
        return 1.0;
    }
    var best = 0.0;
    let vs = array<vec3<f32>, 3>(a, b, c);
    for (var i = 0u; i < 3u; i++) {
        let p = vs[i];
        let q = vs[(i + 1u) % 3u];
        best = max(best, dot(n, p) * dot(n, p) / dot(p, p));
        let e = q - p;
        let al = dot(n, p);
        let be = dot(n, e);
        let aa = dot(p, p);
        let bb = dot(p, e);
        let cc = dot(e, e);
        let den = be * bb - al * cc;
        if den != 0.0 {
            let t = (al * bb - be * aa) / den;
            if t > 0.0 && t < 1.0 {
                let x = al + be * t;
                best = max(best, x * x / (aa + 2.0 * bb * t + cc * t * t));
            }
        }
    }
    return sqrt(best);
}

// The distance from the origin (the light) to the triangle a b c (Ericson, Real-Time
// Collision Detection 5.1.5).
fn distance_to_triangle(a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> f32 {
    let ab = b - a;
    let ac = c - a;
    let d1 = dot(ab, -a);
    let d2 = dot(ac, -a);
    if d1 <= 0.0 && d2 <= 0.0 {
        return length(a);
    }
    let d3 = dot(ab, -b);
    let d4 = dot(ac, -b);
    if d3 >= 0.0 && d4 <= d3 {
        return length(b);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return length(a + ab * (d1 / (d1 - d3)));
    }
    let d5 = dot(ab, -c);
    let d6 = dot(ac, -c);
    if d6 >= 0.0 && d5 <= d6 {
        return length(c);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return length(a + ac * (d2 / (d2 - d6)));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return length(b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))));
    }
    let inv = 1.0 / (va + vb + vc);
    return length(a + ab * (vb * inv) + ac * (vc * inv));
}

// The triangle's depth key: no point nearer the light than it can be shadowed by it.
fn triangle_key(a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> f32 {
    if point_light() {
        return distance_to_triangle(a, b, c);
    }
    let d = psv.light.xyz;
    return min(dot(a, d), min(dot(b, d), dot(c, d)));
}

// Links `at` in where link k of `node` is empty (node 0's first link: the root); else
// returns what is there. The weak
// exchange may fail spuriously: tried again until it links or finds a child.
fn link_or_child(node: u32, k: u32, at: u32) -> u32 {
    loop {
        let r = atomicCompareExchangeWeak(&nodes[node].link[k], 0u, at);
        if r.exchanged {
            return 0u;
        }
        if r.old_value != 0u {
            return r.old_value;
        }
    }
    return 0u;
}

// Triangle i (in the insertion order) and its four nodes' place; false past the last.
struct Tri {
    a: vec3<f32>,
    b: vec3<f32>,
    c: vec3<f32>,
    at: u32,
};

fn triangle(gid: vec3<u32>, t: ptr<function, Tri>) -> bool {
    let i = gid.y * psv.counts.y + gid.x;
    if i >= psv.counts.x {
        return false;
    }
    let k = order[i];
    (*t).at = FIRST_NODE + 4u * i;
    (*t).a = scene_position(scene_indices[3u * k]);
    (*t).b = scene_position(scene_indices[3u * k + 1u]);
    (*t).c = scene_position(scene_indices[3u * k + 2u]);
    if point_light() {
        (*t).a -= psv.light.xyz;
        (*t).b -= psv.light.xyz;
        (*t).c -= psv.light.xyz;
    }
    return true;
}

// The first pass: every triangle's four planes, written at its own place (4 + 4 i), links
// cleared; all zero where it casts nothing (degenerate, or edge-on to the light). The
// insertion is a second dispatch, so every plane a thread reads there was written before it
// began (WGSL's atomics order nothing but themselves).
@compute @workgroup_size(64)
fn nodes_pass(@builtin(global_invocation_id) gid: vec3<u32>) {
    var t: Tri;
    if !triangle(gid, &t) {
        return;
    }
    let a = t.a;
    let b = t.b;
    let c = t.c;
    var planes = array<vec4<f32>, 4>(vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0));
    let normal = cross(b - a, c - a);
    let len = length(normal);
    if len > 0.0 {
        var cap = vec4<f32>(normal / len, -dot(normal / len, a));
        // The light's side of the triangle's plane: its volume is on the other (negative)
        // side. Edge-on to the light (within the margin): a volume of no thickness, whose
        // planes rounding would turn every which way; it casts nothing.
        let light_side = select(dot(cap.xyz, -psv.light.xyz), cap.w, point_light());
        if abs(light_side) > margin(a) {
            cap = select(-cap, cap, light_side > 0.0);
            planes = array<vec4<f32>, 4>(shadow_plane(a, b, c), shadow_plane(b, c, a), shadow_plane(c, a, b), cap);
            for (var k = 0u; k < 3u; k++) {
                if all(planes[k] == vec4<f32>(0.0)) {
                    planes[3] = vec4<f32>(0.0);
                }
            }
        }
    }
    for (var k = 0u; k < 4u; k++) {
        nodes[t.at + k].plane = planes[k];
        for (var j = 0u; j < 4u; j++) {
            atomicStore(&nodes[t.at + k].link[j], 0u);
        }
    }
    atomicStore(&nodes[t.at].link[2], key_bits(triangle_key(a, b, c)));
    atomicStore(&nodes[t.at + 2u].link[2], TOP);
}

// The second pass: each casting triangle finds its place from the root and links itself in.
@compute @workgroup_size(64)
fn insert_pass(@builtin(global_invocation_id) gid: vec3<u32>) {
    var t: Tri;
    if !triangle(gid, &t) {
        return;
    }
    let at = t.at;
    if all(nodes[at + 3u].plane == vec4<f32>(0.0)) {
        return;
    }
    let a = t.a;
    let b = t.b;
    let c = t.c;
    let key = key_bits(triangle_key(a, b, c));
    let m = vec3<f32>(margin(a), margin(b), margin(c));
    var last = TOP;
    var current = link_or_child(0u, 0u, at);
    loop {
        if current == 0u {
            break;
        }
        let place = current % 4u;
        if place == 0u {
            atomicMin(&nodes[current].link[2], key);
        }
        let side = side_of(nodes[current].plane, a, b, c, m);
        if side < 0 {
            if place == 3u {
                // Inside an earlier triangle's volume: its own adds nothing.
                current = 0u;
            } else {
                current += 1u;
            }
        } else if side > 0 {
            current = link_or_child(current, 0u, at);
        } else {
            last = current;
            if place != 3u {
                atomicMax(&nodes[current].link[3], bitcast<u32>(wedge(nodes[current].plane, a, b, c)));
            }
            current = link_or_child(current, 1u, at);
        }
    }
    atomicStore(&nodes[at + 2u].link[2], last);
}
