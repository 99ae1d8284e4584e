//! The scene on the GPU: one vertex buffer of world-space vertices for the whole scene
//! (one draw per pass), the index buffer, and the lights. Vertices and indices are also
//! storage buffers (compute passes read the scene's triangles without copying it again).
//!
//! A `SceneGpu` is made once per scene and never for a camera move (the camera is the
//! frame's `View`); its `generation` tells techniques when their scene-derived buffers must
//! be built again.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};

use bytemuck::{Pod, Zeroable};
use penumbra_scene::{Aabb, HalfEdgeMesh, Light, Object, Scene};

use crate::error::RenderError;
use crate::gpu::Gpu;
use crate::shared::SharedStruct;
use crate::uniforms::LightGpu;

/// Matches `SceneVertex` in `shaders/common/vertex_format.wgsl` (as vertex attributes) and
/// `SceneVertexData` in `shaders/common/scene_storage.wgsl` (as storage).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct Vertex {
    /// Position, world space.
    pub position_ws: [f32; 3],
    /// Unit normal, world space (the object's inverse transpose applied).
    pub normal_ws: [f32; 3],
    /// The object's linear RGB albedo.
    pub color: [f32; 3],
    /// The object's index in `Scene::objects`.
    pub object_id: u32,
}

pub(crate) const VERTEX_STRUCT: SharedStruct = crate::shared::shared_struct!(Vertex as "SceneVertexData" {
    position_ws, normal_ws, color, object_id
});

/// The layout of [`SceneGpu::vertices`] as a vertex buffer: position, normal and colour
/// (`Float32x3`, locations 0–2), then the object index (`Uint32`, location 3); 40 bytes each.
pub const VERTEX_LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
    array_stride: size_of::<Vertex>() as u64,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x3, 3 => Uint32],
};

/// An object's vertices in world space, as the scene's vertex buffer holds them: positions by
/// its transform, normals by the inverse transpose, normalised.
pub fn object_vertices(
    o: &penumbra_scene::Object,
) -> impl Iterator<Item = (glam::Vec3, glam::Vec3)> + '_ {
    let nm = o.transform.inverse().transpose();
    o.mesh
        .positions
        .iter()
        .zip(&o.mesh.normals)
        .map(move |(p, n)| {
            (
                o.transform.transform_point3(*p),
                nm.transform_vector3(*n).normalize_or_zero(),
            )
        })
}

/// An object's vertices as the scene's vertex buffer holds them ([`object_vertices`], its
/// colour and index).
fn vertex_data(id: usize, o: &penumbra_scene::Object) -> impl Iterator<Item = Vertex> + '_ {
    object_vertices(o).map(move |(p, n)| Vertex {
        position_ws: p.to_array(),
        normal_ws: n.to_array(),
        color: o.color.to_array(),
        object_id: id as u32,
    })
}

/// Every `SceneGpu` gets a new one.
static GENERATION: AtomicU64 = AtomicU64::new(1);

/// One scene on the GPU: its vertex, index, light and facet buffers, with the scene itself and
/// its bounds on the CPU.
pub struct SceneGpu {
    /// The scene as uploaded, its lights as last given to [`SceneGpu::set_lights`].
    pub scene: Scene,
    /// The scene's world-space bounding box (clip planes and light frusta are fitted to it).
    pub bounds_ws: Aabb,
    /// Every object's world-space vertices, object after object ([`VERTEX_LAYOUT`]; also a
    /// read-only storage buffer of `SceneVertexData`).
    pub vertices: wgpu::Buffer,
    /// `u32` indices into `vertices`, three per triangle in `Scene::triangles_ws()` order: one
    /// indexed draw is the whole scene.
    pub indices: wgpu::Buffer,
    /// How many indices to draw (`indices` holds a single padding index when this is 0).
    pub index_count: u32,
    /// The lights as a storage array of WGSL's `Light` (one zeroed entry where there are none).
    pub lights: wgpu::Buffer,
    /// Per triangle (in `Scene::triangles_ws()` order, the G-buffer's triangle ids): its plane
    /// `[n, d]` (`penumbra_reference::geometric::facet_plane`, the truth's own), read by
    /// `shaders/common/facet.wgsl`.
    pub facets: wgpu::Buffer,
    /// Per object: its index range and world bounds, for culled draws.
    pub objects: Vec<(std::ops::Range<u32>, Aabb)>,
    /// Unique to this scene's geometry: techniques rebuild what they derived from the scene
    /// (adjacency, volumes) when it changes, never for a camera move.
    pub generation: u64,
    /// Unique to this upload, kept when objects move ([`SceneGpu::set_object_transform`]):
    /// what a technique's caches that can follow a move (the virtual shadow map's pages) are
    /// keyed on, where `generation` makes everything else rebuild.
    pub upload: u64,
    /// Every object move since the upload, in order: the object and its world bounds before
    /// and after (a technique remembers how many it has seen).
    pub moves: Vec<ObjectMove>,
    /// Per object, the first vertex of its range in `vertices`.
    first_vertex: Vec<u32>,
    /// Per object, whether it is closed ([`closed_outward`]); found on first use.
    closed: OnceLock<Vec<bool>>,
}

/// One object moved ([`SceneGpu::set_object_transform`]).
#[derive(Clone, Copy, Debug)]
pub struct ObjectMove {
    /// The object's index.
    pub object: usize,
    /// Its world bounds before the move.
    pub before: Aabb,
    /// And after.
    pub after: Aabb,
}

/// Whether an object is a closed surface seen from outside: every edge of its half-edge mesh
/// has two faces that agree on orientation (no boundary, nothing non-manifold), and its
/// triangles wind counter-clockwise from outside (a positive signed volume in world space, so
/// an inside-out mesh or a mirroring transform counts as open). Nothing else marks an object
/// closed: a mesh with one triangle missing is open.
pub fn closed_outward(o: &Object) -> bool {
    let he = HalfEdgeMesh::from_mesh(&o.mesh);
    if !he.report.is_closed_manifold() || he.triangles.is_empty() {
        return false;
    }
    let world: Vec<glam::DVec3> = he
        .positions
        .iter()
        .map(|p| o.transform.transform_point3(*p).as_dvec3())
        .collect();
    let volume: f64 = he
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| world[i as usize]);
            a.dot(b.cross(c))
        })
        .sum();
    volume > 0.0
}

fn light_data(lights: &[Light]) -> Vec<LightGpu> {
    let mut v: Vec<LightGpu> = lights.iter().map(LightGpu::new).collect();
    if v.is_empty() {
        v.push(bytemuck::Zeroable::zeroed()); // storage buffers may not be empty
    }
    v
}

impl SceneGpu {
    /// Uploads `scene` (keeping a copy) under a new generation: once per scene, never per frame.
    pub fn new(gpu: &Gpu, scene: &Scene) -> SceneGpu {
        let mut verts = Vec::new();
        let mut idx: Vec<u32> = Vec::new();
        let mut objects = Vec::new();
        let mut first_vertex = Vec::new();
        for (id, o) in scene.objects.iter().enumerate() {
            let base = verts.len() as u32;
            first_vertex.push(base);
            let first = idx.len() as u32;
            verts.extend(vertex_data(id, o));
            idx.extend(o.mesh.indices.iter().map(|i| i + base));
            objects.push((first..idx.len() as u32, o.bounds_ws()));
        }
        if verts.is_empty() {
            verts.push(Vertex::zeroed()); // storage buffers may not be empty
        }
        let index_count = idx.len() as u32;
        if idx.is_empty() {
            idx.push(0);
        }
        let storage = wgpu::BufferUsages::STORAGE;
        let mut planes = penumbra_reference::facet_planes(&scene.triangles_ws());
        if planes.is_empty() {
            planes.push([0.0; 4]); // storage buffers may not be empty
        }
        SceneGpu {
            scene: scene.clone(),
            bounds_ws: scene.bounds_ws(),
            vertices: gpu.create_buffer_init(
                "scene vertices",
                bytemuck::cast_slice(&verts),
                wgpu::BufferUsages::VERTEX | storage | wgpu::BufferUsages::COPY_DST,
            ),
            indices: gpu.create_buffer_init(
                "scene indices",
                bytemuck::cast_slice(&idx),
                wgpu::BufferUsages::INDEX | storage,
            ),
            index_count,
            facets: gpu.create_buffer_init(
                "scene facets",
                bytemuck::cast_slice(&planes),
                storage | wgpu::BufferUsages::COPY_DST,
            ),
            objects,
            lights: gpu.create_buffer_init(
                "lights",
                bytemuck::cast_slice(&light_data(&scene.lights)),
                storage | wgpu::BufferUsages::COPY_DST,
            ),
            generation: GENERATION.fetch_add(1, Ordering::Relaxed),
            upload: GENERATION.fetch_add(1, Ordering::Relaxed),
            moves: Vec::new(),
            first_vertex,
            closed: OnceLock::new(),
        }
    }

    /// Moves object `object` to `transform` (a rigid or scaled placement, not a mirror:
    /// closedness is kept) between frames: its world vertices and facet planes are written
    /// again, its bounds and the scene's updated, the move logged in `moves`, and `generation`
    /// renewed (whatever a technique derived from the geometry is stale; `upload` stays).
    pub fn set_object_transform(
        &mut self,
        gpu: &Gpu,
        object: usize,
        transform: glam::Mat4,
    ) -> Result<(), RenderError> {
        let n = self.scene.objects.len();
        if object >= n || !transform.is_finite() {
            return Err(RenderError::Input(format!(
                "set_object_transform: object {object} of {n}, transform finite: {}",
                transform.is_finite()
            )));
        }
        let before = self.objects[object].1;
        let o = &mut self.scene.objects[object];
        o.transform = transform;
        let verts: Vec<Vertex> = vertex_data(object, o).collect();
        let at = self.first_vertex[object] as u64 * size_of::<Vertex>() as u64;
        gpu.queue
            .write_buffer(&self.vertices, at, bytemuck::cast_slice(&verts));
        let tris: Vec<[glam::Vec3; 3]> = o
            .mesh
            .triangles()
            .map(|t| t.map(|p| transform.transform_point3(p)))
            .collect();
        let planes = penumbra_reference::facet_planes(&tris);
        let first_tri = self.objects[object].0.start as u64 / 3;
        gpu.queue.write_buffer(
            &self.facets,
            first_tri * size_of::<[f32; 4]>() as u64,
            bytemuck::cast_slice(&planes),
        );
        let after = o.bounds_ws();
        self.objects[object].1 = after;
        self.bounds_ws = self.scene.bounds_ws();
        self.moves.push(ObjectMove {
            object,
            before,
            after,
        });
        self.generation = GENERATION.fetch_add(1, Ordering::Relaxed);
        Ok(())
    }

    /// Per object, whether it is closed and seen from outside ([`closed_outward`]): what
    /// `cull=auto` draws back faces only.
    pub fn closed_objects(&self) -> &[bool] {
        self.closed
            .get_or_init(|| self.scene.objects.iter().map(closed_outward).collect())
    }

    pub(crate) fn light_count(&self) -> usize {
        self.scene.lights.len()
    }

    /// Moves, recolours or resizes the lights without rebuilding the scene (the same number of
    /// lights: techniques keep their per-light resources).
    pub fn set_lights(&mut self, gpu: &Gpu, lights: &[Light]) -> Result<(), RenderError> {
        if lights.len() != self.scene.lights.len() {
            return Err(RenderError::Input(format!(
                "set_lights: {} lights given, the scene has {}",
                lights.len(),
                self.scene.lights.len()
            )));
        }
        self.scene.lights = lights.to_vec();
        gpu.queue.write_buffer(
            &self.lights,
            0,
            bytemuck::cast_slice(&light_data(&self.scene.lights)),
        );
        Ok(())
    }

    /// The bind group of the scene's geometry for compute passes (`FrameLayouts::scene_geometry`).
    pub fn geometry_bind_group(
        &self,
        gpu: &Gpu,
        layout: &wgpu::BindGroupLayout,
    ) -> wgpu::BindGroup {
        gpu.bind_group(
            "scene geometry",
            layout,
            &[
                self.vertices.as_entire_binding(),
                self.indices.as_entire_binding(),
            ],
        )
    }

    /// Draws only the objects whose bounds can touch the clip volume of `view_proj`
    /// (conservative: an object is skipped only when all its box corners lie outside one clip
    /// plane). Returns how many objects were drawn.
    pub fn draw_visible<'a>(
        &'a self,
        pass: &mut wgpu::RenderPass<'a>,
        view_proj: &glam::Mat4,
    ) -> usize {
        self.draw_visible_of(pass, view_proj, |_| true)
    }

    /// [`SceneGpu::draw_visible`] of the objects `which` (by index) chooses.
    pub fn draw_visible_of<'a>(
        &'a self,
        pass: &mut wgpu::RenderPass<'a>,
        view_proj: &glam::Mat4,
        which: impl Fn(usize) -> bool,
    ) -> usize {
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        let mut drawn = 0;
        for (o, (range, bounds)) in self.objects.iter().enumerate() {
            if !which(o) {
                continue;
            }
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

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use glam::{Mat4, Vec3};
    use penumbra_scene::{Mesh, Object};

    use super::closed_outward;

    fn object(mesh: Mesh, transform: Mat4) -> Object {
        Object {
            name: "o".into(),
            mesh: Arc::new(mesh),
            transform,
            color: Vec3::ONE,
        }
    }

    /// `cull=auto`'s rule: a cuboid and a sphere are closed (moved and scaled too); the same
    /// cuboid with one triangle missing is open (nobody marks it closed), so are a plane, the
    /// cuboid turned inside out and the cuboid mirrored (their triangles wind clockwise from
    /// outside: their front faces are the ones a back-face pass would keep).
    #[test]
    fn closed_means_a_whole_surface_seen_from_outside() {
        let moved = Mat4::from_scale_rotation_translation(
            Vec3::splat(3.0),
            glam::Quat::from_rotation_y(0.7),
            Vec3::new(5.0, 1.0, -2.0),
        );
        let cuboid = Mesh::cuboid(Vec3::new(1.0, 2.0, 0.5), 2);
        assert!(closed_outward(&object(cuboid.clone(), Mat4::IDENTITY)));
        assert!(closed_outward(&object(cuboid.clone(), moved)));
        assert!(closed_outward(&object(Mesh::sphere(1.0, 16, 8), moved)));
        let mut holed = cuboid.clone();
        holed.indices.truncate(holed.indices.len() - 3);
        assert!(!closed_outward(&object(holed, Mat4::IDENTITY)));
        assert!(!closed_outward(&object(
            Mesh::plane(2.0, 2.0, 1),
            Mat4::IDENTITY
        )));
        let mut inside_out = cuboid.clone();
        for t in inside_out.indices.chunks_exact_mut(3) {
            t.swap(1, 2);
        }
        assert!(!closed_outward(&object(inside_out, Mat4::IDENTITY)));
        let mirror = Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
        assert!(!closed_outward(&object(cuboid, mirror)));
    }
}
