// The scene's triangle adjacency as compute shaders read it (`crate::silhouette`): welded
// world-space vertices, triangles `[a, b, c, flags]` over them and, per triangle, the triangle
// across each edge (`[n0, n1, n2, 0]`, NONE where there is none). Edge k runs from corner k to
// corner k + 1. Bound at the group the pass chooses: `ADJ_GROUP` is replaced when composed.

const NONE: u32 = 0xffffffffu;
// Flag in a triangle's fourth word: its object is open (two-sided), every triangle casts.
const TWO_SIDED: u32 = 1u;
// The object's index sits above this bit of the fourth word.
const OBJECT_SHIFT: u32 = 8u;
// Which of an object's triangles cast (`crate::silhouette::CAST_*`).
const CAST_LIT: u32 = 1u;
const CAST_UNLIT: u32 = 2u;

@group(ADJ_GROUP) @binding(0) var<storage, read> positions: array<vec4<f32>>;
@group(ADJ_GROUP) @binding(1) var<storage, read> triangles: array<vec4<u32>>;
@group(ADJ_GROUP) @binding(2) var<storage, read> adjacency: array<vec4<u32>>;

// Does triangle t (counter-clockwise from its front) face the light? `light`: xyz a position
// (w = 1) or the direction the light travels (w = 0).
fn triangle_faces(t: u32, light: vec4<f32>) -> bool {
    let v = triangles[t];
    let a = positions[v.x].xyz;
    let b = positions[v.y].xyz;
    let c = positions[v.z].xyz;
    let n = cross(b - a, c - a);
    var to_light = -light.xyz;
    if light.w > 0.5 {
        to_light = light.xyz - a;
    }
    return dot(n, to_light) > 0.0;
}

fn triangle_object(t: u32) -> u32 {
    return triangles[t].w >> OBJECT_SHIFT;
}

// A triangle as the volumes see it: whether it casts (its object's `cast` bits for the side it
// faces), its corners turned to face the light, and which of its edges (corner k to k + 1 in
// the turned order) are silhouettes: no neighbour, or a neighbour facing the other way.
struct Casting {
    casts: bool,
    p: array<vec3<f32>, 3>,
    emit: array<bool, 3>,
    edges: u32,
};

fn casting(t: u32, light: vec4<f32>, bits: u32) -> Casting {
    var c: Casting;
    let tri = triangles[t];
    let lit = triangle_faces(t, light);
    c.casts = (bits & select(CAST_UNLIT, CAST_LIT, lit)) != 0u;
    if !c.casts {
        return c;
    }
    let adj = adjacency[t];
    // Oriented to face the light (a back-facing triangle is flipped).
    var v = array<u32, 3>(tri.x, tri.y, tri.z);
    var nb = array<u32, 3>(adj.x, adj.y, adj.z);
    if !lit {
        v = array<u32, 3>(tri.x, tri.z, tri.y);
        nb = array<u32, 3>(adj.z, adj.y, adj.x);
    }
    c.p = array<vec3<f32>, 3>(positions[v[0]].xyz, positions[v[1]].xyz, positions[v[2]].xyz);
    c.edges = 0u;
    for (var k = 0u; k < 3u; k++) {
        let m = nb[k];
        c.emit[k] = m == NONE || triangle_faces(m, light) != lit;
        c.edges += select(0u, 1u, c.emit[k]);
    }
    return c;
}
