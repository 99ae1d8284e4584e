// The scene's vertex format. Vertices are pre-transformed to world space (see `crate::scene_gpu`).

struct SceneVertex {
    @location(0) position_ws: vec3<f32>,
    @location(1) normal_ws: vec3<f32>,
    @location(2) color: vec3<f32>,
    @location(3) object_id: u32,
};
