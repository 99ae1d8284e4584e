// The scene's geometry as compute shaders read it: the vertex buffer (world space, 40 bytes a
// vertex: no vec3, whose storage alignment is 16) and the index buffer, three per triangle.
// The Rust side is `crate::scene_gpu::Vertex`; a unit test checks the fields' offsets.
// Bind it at the group the pass chooses: `SCENE_GROUP` is replaced when composed.

struct SceneVertexData {
    position_ws: array<f32, 3>,
    normal_ws: array<f32, 3>,
    color: array<f32, 3>,
    object_id: u32,
};

@group(SCENE_GROUP) @binding(0) var<storage, read> scene_vertices: array<SceneVertexData>;
@group(SCENE_GROUP) @binding(1) var<storage, read> scene_indices: array<u32>;

fn scene_position(i: u32) -> vec3<f32> {
    let p = scene_vertices[i].position_ws;
    return vec3<f32>(p[0], p[1], p[2]);
}
