// Partitioned shadow volumes (Gerhards, Mora, Aveneau, Ghazanfarpour, Eurographics 2015; the
// depth test and stackless walk of Deep PSV, Mora et al., EGSR 2016): what the build and the
// walk share. The Rust side is `techniques::psv`.
//
// The TOP tree: every triangle facing the light (both sides of open meshes cast) books four
// consecutive nodes, its three shadow planes (through the light and one edge) then its capping
// plane (its own plane), each oriented so that the shadow volume lies on the negative side.
// A node's negative child is the next node of its triangle, the capping plane's is "inside a
// volume"; `link` holds the positive child (0: none), the intersection child (triangles the
// plane cuts), on the first node the smallest depth key of every triangle that passed it (the
// depth test), on the third node where the stackless walk goes back to (the parent of the last
// intersection subtree its triangle entered; 1 at the top), and on the shadow planes the wedge
// bound (the largest |distance| of a triangle in the intersection subtree to the plane: per unit
// of distance from the light for a point light, in world units for a directional one).
// Node 0 is "no child", and its first link holds the root; triangles start at node 4, so a
// node's place in its four is index % 4.

struct Psv {
    // the light: its position (w = 1) or the unit direction its light travels (w = 0)
    light: vec4<f32>,
    // triangles, invocations per row of the build's grid, the layer written, the walk (0 stack,
    // 1 stackless)
    counts: vec4<u32>,
    // the classification margin (relative to a point's distance from the light, or to the
    // scene's scale), the scene's scale for a directional light (|centre| + radius, 0 for a
    // point light), debug (1: nodes visited as a heat map), the walk's inside margin
    // (relative, as the first)
    tol: vec4<f32>,
};

const FIRST_NODE: u32 = 4u;
// link[2] of a third node where the walk ends (no intersection subtree above).
const TOP: u32 = 1u;

@group(PSV_GROUP) @binding(0) var<uniform> psv: Psv;

fn point_light() -> bool {
    return psv.light.w != 0.0;
}

// The margin a point `q` (relative to a point light) is given against a plane: rounding in
// the planes and the distances is far below it, so a triangle classified on one side of a
// plane by it has its whole volume strictly on that side.
fn margin(q: vec3<f32>) -> f32 {
    return psv.tol.x * (length(q) + psv.tol.y);
}

// An order-preserving encoding of a float as a u32 (atomicMin on depth keys of any sign).
fn key_bits(f: f32) -> u32 {
    let b = bitcast<u32>(f);
    return select(b | 0x80000000u, ~b, (b & 0x80000000u) != 0u);
}

// The depth key of a point: what a triangle must be below to lie between it and the light
// (its distance from a point light, its depth along a directional light's travel).
fn depth_key(q: vec3<f32>) -> f32 {
    if point_light() {
        return length(q);
    }
    return dot(q, psv.light.xyz);
}
