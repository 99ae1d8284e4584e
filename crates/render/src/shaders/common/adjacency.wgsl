// The scene's triangle adjacency as compute shaders read it (`crate::silhouette`): welded
// world-space vertices, triangles `[a, b, c, flags]` over them and, per triangle, the triangle
// across each edge (`[n0, n1, n2, 0]`, NONE where there is none). Edge k runs from corner k to
// corner k + 1. Bound at the group the pass chooses: `ADJ_GROUP` is replaced when composed.

const NONE: u32 = 0xffffffffu;
// Flag in a triangle's fourth word: its object is open (two-sided), every triangle casts.
const TWO_SIDED: u32 = 1u;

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
