// Silhouette edges as seen from a light's centre, on the GPU: the rules of
// `crate::silhouette::silhouette_edges`, one invocation per triangle. An edge is a silhouette
// where its two triangles disagree on facing the light (emitted once, by the lit one, in its
// winding) or where it has no neighbour (a boundary or non-manifold edge, emitted by its
// triangle). Smoothies and soft shadow volumes build on these edges.

struct SilhouetteParams {
    // xyz: light position (w = 1) or direction of travel (w = 0)
    light: vec4<f32>,
    triangle_count: u32,
    // invocations per row of the dispatch grid (x groups × 64)
    row_threads: u32,
    capacity: u32,
    _pad: u32,
};

struct EdgeList {
    count: atomic<u32>,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    // a, b (vertex indices), triangle, 1 for a boundary edge
    edges: array<vec4<u32>>,
};

@group(0) @binding(0) var<uniform> params: SilhouetteParams;
@group(0) @binding(1) var<storage, read_write> out: EdgeList;

@compute @workgroup_size(64)
fn silhouettes(@builtin(global_invocation_id) gid: vec3<u32>) {
    let t = gid.x + gid.y * params.row_threads;
    if t >= params.triangle_count {
        return;
    }
    let tri = triangles[t];
    let adj = adjacency[t];
    let lit = triangle_faces(t, params.light);
    for (var k = 0u; k < 3u; k++) {
        let m = adj[k];
        let boundary = m == NONE;
        if boundary || (lit && !triangle_faces(m, params.light)) {
            let i = atomicAdd(&out.count, 1u);
            if i < params.capacity {
                out.edges[i] = vec4<u32>(tri[k], tri[(k + 1u) % 3u], t, select(0u, 1u, boundary));
            }
        }
    }
}
