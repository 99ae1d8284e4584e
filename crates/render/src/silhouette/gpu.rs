//! The adjacency on the GPU, built once per scene generation: the storage buffers of
//! `shaders/common/adjacency.wgsl` (vertices, triangles, neighbours), and a compute pass that
//! finds one light's silhouette edges there (`shaders/silhouette.wgsl`), as
//! [`super::silhouette_edges`] does on the CPU.

use bytemuck::{Pod, Zeroable};

use super::{AdjacencyMesh, SilhouetteEdge};
use crate::error::RenderError;
use crate::gpu::Gpu;
use crate::pass::{
    UniformRing, bind_group_layout, compute_pipeline, dynamic_uniform_entry, pipeline_layout,
    storage_entry,
};
use crate::scene_gpu::SceneGpu;
use crate::shared::SharedStruct;

/// Invocations per workgroup of the per-triangle passes.
pub const WORKGROUP: u32 = 64;

/// `shaders/common/adjacency.wgsl` bound at `group`.
pub fn adjacency_source(group: u32) -> String {
    include_str!("../shaders/common/adjacency.wgsl").replace("ADJ_GROUP", &group.to_string())
}

/// The silhouette pass's module: the adjacency at group 1, then its own source.
pub fn silhouette_source() -> String {
    crate::shaders::compose(&[
        &adjacency_source(1),
        include_str!("../shaders/silhouette.wgsl"),
    ])
}

/// The layout of the adjacency's bind group: three read-only storage buffers for compute.
pub fn adjacency_layout(gpu: &Gpu) -> wgpu::BindGroupLayout {
    let cs = wgpu::ShaderStages::COMPUTE;
    bind_group_layout(
        gpu,
        "adjacency",
        &[
            storage_entry::<[f32; 4]>(0, cs, true),
            storage_entry::<[u32; 4]>(1, cs, true),
            storage_entry::<[u32; 4]>(2, cs, true),
        ],
    )
}

/// A dispatch grid of one invocation per item, `WORKGROUP` per group: (x groups, y rows), x
/// within the device's limit; an error naming the limit when even its square is too small.
pub fn dispatch_grid(gpu: &Gpu, items: usize, what: &str) -> Result<(u32, u32), RenderError> {
    let groups = (items.max(1) as u64).div_ceil(WORKGROUP as u64);
    let max = gpu
        .device
        .limits()
        .max_compute_workgroups_per_dimension
        .max(1) as u64;
    let gx = groups.min(max);
    let gy = groups.div_ceil(gx);
    if gy > max {
        return Err(RenderError::Input(format!(
            "{what}: {items} triangles exceed max_compute_workgroups_per_dimension ({max}) squared"
        )));
    }
    Ok((gx as u32, gy as u32))
}

/// The adjacency of one scene on the GPU.
pub struct AdjacencyGpu {
    /// The scene generation it was built from.
    pub generation: u64,
    /// The mesh the buffers hold, on the CPU.
    pub mesh: AdjacencyMesh,
    /// Positions, triangles and neighbours at bindings 0, 1, 2 ([`adjacency_layout`]).
    pub bind_group: wgpu::BindGroup,
    /// The dispatch grid of one invocation per triangle.
    pub groups: (u32, u32),
}

impl AdjacencyGpu {
    /// The adjacency of `scene` uploaded into storage buffers bound through `layout`
    /// ([`adjacency_layout`]); an error when its triangles exceed the dispatch limits.
    pub fn build(
        gpu: &Gpu,
        scene: &SceneGpu,
        layout: &wgpu::BindGroupLayout,
    ) -> Result<AdjacencyGpu, RenderError> {
        let mesh = AdjacencyMesh::build(&scene.scene);
        let groups = dispatch_grid(gpu, mesh.triangle_count(), "adjacency")?;
        // Storage buffers may not be empty: pad a scene without triangles.
        fn nonempty<T: Pod>(v: &[T]) -> Vec<T> {
            if v.is_empty() {
                vec![T::zeroed()]
            } else {
                v.to_vec()
            }
        }
        let st = wgpu::BufferUsages::STORAGE;
        let buf = |label: &str, bytes: &[u8]| gpu.create_buffer_init(label, bytes, st);
        let positions = buf(
            "adjacency positions",
            bytemuck::cast_slice(&nonempty(&mesh.positions)),
        );
        let triangles = buf(
            "adjacency triangles",
            bytemuck::cast_slice(&nonempty(&mesh.triangles)),
        );
        let adjacency = buf(
            "adjacency neighbours",
            bytemuck::cast_slice(&nonempty(&mesh.adjacency)),
        );
        let bind_group = gpu.bind_group(
            "adjacency",
            layout,
            &[
                positions.as_entire_binding(),
                triangles.as_entire_binding(),
                adjacency.as_entire_binding(),
            ],
        );
        Ok(AdjacencyGpu {
            generation: scene.generation,
            mesh,
            bind_group,
            groups,
        })
    }

    pub(crate) fn triangle_count(&self) -> u32 {
        self.mesh.triangle_count() as u32
    }

    /// One compute pass over the triangles: `reset` once (a single invocation clearing the
    /// append counters), then `per_triangle` over the dispatch grid, with `group0` (and its
    /// dynamic offset) at group 0 and the adjacency at group 1.
    pub fn dispatch(
        &self,
        enc: &mut wgpu::CommandEncoder,
        label: &str,
        group0: (&wgpu::BindGroup, u32),
        (reset, per_triangle): (&wgpu::ComputePipeline, &wgpu::ComputePipeline),
    ) {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(label),
            timestamp_writes: None,
        });
        pass.set_bind_group(0, group0.0, &[group0.1]);
        pass.set_bind_group(1, &self.bind_group, &[]);
        pass.set_pipeline(reset);
        pass.dispatch_workgroups(1, 1, 1);
        if self.triangle_count() > 0 {
            pass.set_pipeline(per_triangle);
            pass.dispatch_workgroups(self.groups.0, self.groups.1, 1);
        }
    }
}

/// Matches `SilhouetteParams` in `shaders/silhouette.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(crate) struct SilhouetteParamsGpu {
    pub light: [f32; 4],
    pub triangle_count: u32,
    pub row_threads: u32,
    pub capacity: u32,
    pub _pad: u32,
}

pub(crate) const SILHOUETTE_PARAMS_STRUCT: SharedStruct = crate::shared::shared_struct!(SilhouetteParamsGpu as "SilhouetteParams" {
    light, triangle_count, row_threads, capacity, _pad
});

/// Finds silhouette edges on the GPU. `run` is synchronous (it reads the edges back): the
/// tests hold it against the CPU, and techniques that draw edges record its dispatch into
/// their frame instead.
pub struct SilhouettePass {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    params: UniformRing<SilhouetteParamsGpu>,
}

impl SilhouettePass {
    /// The pass's pipeline, against the adjacency's bind-group layout `adjacency`
    /// ([`adjacency_layout`]).
    pub fn new(gpu: &Gpu, adjacency: &wgpu::BindGroupLayout) -> SilhouettePass {
        let cs = wgpu::ShaderStages::COMPUTE;
        let layout = bind_group_layout(
            gpu,
            "silhouette",
            &[
                dynamic_uniform_entry::<SilhouetteParamsGpu>(0, cs),
                // The count (padded to 16 bytes), then at least one edge.
                storage_entry::<[u32; 8]>(1, cs, false),
            ],
        );
        let module = gpu.shader("silhouette", &silhouette_source());
        let pl = pipeline_layout(gpu, "silhouette", &[Some(&layout), Some(adjacency)]);
        SilhouettePass {
            pipeline: compute_pipeline(gpu, &pl, &module, "silhouettes"),
            layout,
            params: UniformRing::new(gpu, "silhouette params", 1),
        }
    }

    /// The silhouette edges of `light` (homogeneous: xyz position and w = 1, or direction and
    /// w = 0), in no particular order.
    pub fn run(
        &mut self,
        gpu: &Gpu,
        adj: &AdjacencyGpu,
        light: [f32; 4],
    ) -> Result<Vec<SilhouetteEdge>, RenderError> {
        // Each triangle emits at most its three edges.
        let capacity = 3 * adj.triangle_count().max(1);
        let bytes = 16 + 16 * capacity as u64;
        let edges = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("silhouette edges"),
            size: bytes,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let read = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("silhouette read-back"),
            size: bytes,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        self.params.write(
            gpu,
            &[SilhouetteParamsGpu {
                light,
                triangle_count: adj.triangle_count(),
                row_threads: adj.groups.0 * WORKGROUP,
                capacity,
                _pad: 0,
            }],
        );
        let bg = gpu.bind_group(
            "silhouette",
            &self.layout,
            &[self.params.binding(), edges.as_entire_binding()],
        );
        let mut enc = gpu.device.create_command_encoder(&Default::default());
        enc.clear_buffer(&edges, 0, Some(16));
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bg, &[self.params.offset(0)]);
            pass.set_bind_group(1, &adj.bind_group, &[]);
            pass.dispatch_workgroups(adj.groups.0, adj.groups.1, 1);
        }
        enc.copy_buffer_to_buffer(&edges, 0, &read, 0, bytes);
        gpu.queue.submit([enc.finish()]);
        let data = gpu.read_buffer(&read)?;
        let words: &[u32] = bytemuck::cast_slice(&data);
        let n = (words[0] as usize).min(capacity as usize);
        Ok((0..n)
            .map(|i| {
                let e = &words[4 + 4 * i..8 + 4 * i];
                SilhouetteEdge {
                    a: e[0],
                    b: e[1],
                    triangle: e[2],
                    boundary: e[3] != 0,
                }
            })
            .collect())
    }
}
