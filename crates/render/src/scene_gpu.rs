//! The scene on the GPU: one vertex buffer of world-space vertices for the whole scene
//! (one draw per pass), the index buffer, and the lights.

use bytemuck::{Pod, Zeroable};
use penumbra_scene::{Aabb, Scene};
use wgpu::util::DeviceExt;

use crate::gpu::Gpu;
use crate::uniforms::LightGpu;

/// Matches `SceneVertex` in `shaders/common/vertex_format.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct Vertex {
    pub position_ws: [f32; 3],
    pub normal_ws: [f32; 3],
    pub color: [f32; 3],
    pub object_id: u32,
}

pub const VERTEX_LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
    array_stride: size_of::<Vertex>() as u64,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x3, 3 => Uint32],
};

pub struct SceneGpu {
    pub scene: Scene,
    pub bounds_ws: Aabb,
    pub vertices: wgpu::Buffer,
    pub indices: wgpu::Buffer,
    pub index_count: u32,
    pub lights: wgpu::Buffer,
    /// Per object: its index range and world bounds, for culled draws.
    pub objects: Vec<(std::ops::Range<u32>, Aabb)>,
}

impl SceneGpu {
    pub fn new(gpu: &Gpu, scene: &Scene) -> SceneGpu {
        let mut verts = Vec::new();
        let mut idx: Vec<u32> = Vec::new();
        let mut objects = Vec::new();
        for (id, o) in scene.objects.iter().enumerate() {
            let base = verts.len() as u32;
            let first = idx.len() as u32;
            let nm = o.transform.inverse().transpose();
            for (p, n) in o.mesh.positions.iter().zip(&o.mesh.normals) {
                verts.push(Vertex {
                    position_ws: o.transform.transform_point3(*p).to_array(),
                    normal_ws: nm.transform_vector3(*n).normalize_or_zero().to_array(),
                    color: o.color.to_array(),
                    object_id: id as u32,
                });
            }
            idx.extend(o.mesh.indices.iter().map(|i| i + base));
            objects.push((first..idx.len() as u32, o.bounds_ws()));
        }
        let mut lights: Vec<LightGpu> = scene.lights.iter().map(LightGpu::new).collect();
        if lights.is_empty() {
            lights.push(bytemuck::Zeroable::zeroed()); // storage buffers may not be empty
        }
        let device = &gpu.device;
        SceneGpu {
            scene: scene.clone(),
            bounds_ws: scene.bounds_ws(),
            vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("scene vertices"),
                contents: bytemuck::cast_slice(&verts),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("scene indices"),
                contents: bytemuck::cast_slice(&idx),
                usage: wgpu::BufferUsages::INDEX,
            }),
            index_count: idx.len() as u32,
            objects,
            lights: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("lights"),
                contents: bytemuck::cast_slice(&lights),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            }),
        }
    }

    pub fn light_count(&self) -> usize {
        self.scene.lights.len()
    }

    /// Draws only the objects whose bounds can touch the clip volume of `view_proj`
    /// (conservative: an object is skipped only when all its box corners lie outside one clip
    /// plane). Returns how many objects were drawn.
    pub fn draw_visible<'a>(
        &'a self,
        pass: &mut wgpu::RenderPass<'a>,
        view_proj: &glam::Mat4,
    ) -> usize {
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        let mut drawn = 0;
        for (range, bounds) in &self.objects {
            let c = bounds.corners().map(|p| *view_proj * p.extend(1.0));
            let outside = |f: &dyn Fn(&glam::Vec4) -> bool| c.iter().all(f);
            let culled = outside(&|v| v.x < -v.w)
                || outside(&|v| v.x > v.w)
                || outside(&|v| v.y < -v.w)
                || outside(&|v| v.y > v.w)
                || outside(&|v| v.z < 0.0)
                || outside(&|v| v.z > v.w);
            if !culled {
                pass.draw_indexed(range.clone(), 0, 0..1);
                drawn += 1;
            }
        }
        drawn
    }

    /// Binds the scene's buffers and draws every triangle once.
    pub fn draw<'a>(&'a self, pass: &mut wgpu::RenderPass<'a>) {
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..self.index_count, 0, 0..1);
    }
}
