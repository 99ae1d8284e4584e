//! `partitioned-shadow-volumes`: exact hard shadows from triangle soup by a BSP of shadow
//! planes built on the GPU every frame and walked per pixel (Gerhards, Mora, Aveneau,
//! Ghazanfarpour, "Partitioned Shadow Volumes", Computer Graphics Forum 34(2), Eurographics
//! 2015; the depth test and stackless walk of Mora et al., "Deep Partitioned Shadow Volumes
//! using Stackless and Hybrid Traversals", EGSR 2016).
//!
//! Per light, a compute pass inserts every triangle, one invocation each, into a *TOP tree*
//! (`shaders/psv/build.wgsl`): four nodes per triangle (its three shadow planes through the
//! light and its capping plane), each plane with a positive child, an intersection child (the
//! triangles it cuts) and, implicitly, a negative one (the triangle's next plane; past the
//! capping plane: inside its volume). Links are made lock-free with
//! `atomicCompareExchangeWeak`. A second pass (`shaders/psv/walk.wgsl`) walks the tree from
//! each G-buffer point — the truth's geometric ray origin, so the answer is the reference's —
//! with a stack (`walk = stack`, PSV's) or without one (`stackless`, Deep PSV's, with the
//! per-node light distances skipping subtrees beyond the point). No adjacency, no closed
//! meshes, no silhouettes: open meshes and overlapping soup cast as they are; memory is fixed
//! (32 bytes × 4 per triangle, one tree reused light after light); no fill rate.
//!
//! The insertion order is the GPU's; the answers do not depend on it: triangles are put on a
//! side of a plane only with a margin (so their volumes are strictly on that side), and the
//! triangles go in a seeded random order (PSV's advice against a degenerate tree from meshes
//! stored in spatial order).

use bytemuck::{Pod, Zeroable};
use penumbra_scene::LightKind;

use crate::error::RenderError;
use crate::frame::{FrameContext, FrameLayouts, group};
use crate::gpu::Gpu;
use crate::params::{ParamSet, ParamSpec, Params};
use crate::pass::{
    UniformRing, bind_group_layout, compute_pipeline, dynamic_uniform_entry, pipeline_layout,
    storage_entry,
};
use crate::shared::SharedStruct;
use crate::silhouette::gpu::dispatch_grid;
use crate::technique::{
    Reference, Scored, TeachingView, Technique, TechniqueInfo, ViewSection, ViewSet,
};
use crate::techniques::shadow_volumes::volumes::check_storage_size;

const TREE: &str = include_str!("../shaders/psv/tree.wgsl");
const BUILD: &str = include_str!("../shaders/psv/build.wgsl");
const WALK: &str = include_str!("../shaders/psv/walk.wgsl");

/// Bytes of one TOP-tree node: a plane and four links.
pub const NODE_BYTES: u64 = 32;
/// Nodes a triangle books: three shadow planes and its capping plane.
pub const NODES_PER_TRIANGLE: u64 = 4;
/// The margin of the build's classification, relative to a vertex's distance from the light
/// (or the scene's scale): some 100 times the rounding of a plane's distance in f32, so a
/// triangle put on one side of a plane is there with its whole volume.
const MARGIN: f32 = 1e-5;
/// How far inside its planes a point must be to count as in a triangle's volume, relative as
/// [`MARGIN`] (see `inside_margin` in `walk.wgsl`).
const INSIDE_MARGIN: f32 = 1e-6;
/// The seed of the insertion order.
const ORDER_SEED: u64 = 0x5053_5600;

fn build_source() -> String {
    crate::shaders::compose(&[
        &TREE.replace("PSV_GROUP", "0"),
        &crate::shaders::scene_storage(1),
        BUILD,
    ])
}

fn walk_source() -> String {
    crate::shaders::compose(&[
        crate::shaders::VIEW,
        crate::shaders::FRAME_GROUP,
        crate::shaders::GBUFFER_READ,
        &crate::shaders::facet(0, 2),
        &TREE.replace("PSV_GROUP", "2"),
        WALK,
    ])
}

fn shaders() -> Vec<(&'static str, String)> {
    vec![("psv build", build_source()), ("psv walk", walk_source())]
}

/// Matches `Psv` in `shaders/psv/tree.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct PsvGpu {
    /// The light's position (w = 1) or the unit direction its light travels (w = 0).
    pub light: [f32; 4],
    /// Triangles, invocations per row of the build's grid, the layer written, the walk
    /// (0 stack, 1 stackless).
    pub counts: [u32; 4],
    /// The build's margin, the scene's scale for a directional light (0 for a point light),
    /// debug (1: nodes visited), the walk's inside margin.
    pub tol: [f32; 4],
}

/// [`PsvGpu`]'s layout, checked against `Psv` in `tree.wgsl`.
pub const PSV_STRUCT: SharedStruct =
    crate::shared::shared_struct!(PsvGpu as "Psv" { light, counts, tol });

crate::choice! {
    /// How the tree is walked.
    pub enum Walk {
        /// PSV's: intersection subtrees wait on a stack.
        Stack = "stack",
        /// Deep PSV's: no stack, subtrees beyond the point skipped by their light distances.
        Stackless = "stackless",
    }
}

crate::choice! {
    /// `debug` of PsvParams.
    pub enum PsvDebug {
        /// `none`.
        None = "none",
        /// `nodes`.
        Nodes = "nodes",
    }
}

crate::param_set! {
    /// The technique's parameters.
    pub struct PsvParams {
        walk: Walk = "stack", Choice, "stack: PSV's walk (48 entries; a pixel that would overflow is walked stackless); stackless: Deep PSV's, with per-node light distances";
        debug: PsvDebug = "none", Choice, "nodes: the tree nodes each pixel visits, as a heat map (blue 1 ... red 256 and more)";
    }
}

/// Its declarations.
pub const PARAMS: &[ParamSpec] = PsvParams::SPECS;

/// `partitioned-shadow-volumes`' registry entry.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "partitioned-shadow-volumes",
    description: "exact hard shadows from triangle soup: a BSP of every triangle's shadow planes (the TOP tree) built lock-free by a compute shader each frame, walked per pixel with a stack or stackless (Deep PSV); no adjacency, open meshes cast",
    reference: Reference::Hard,
    scored: Scored::Surfaces,
    samples_choose_reference: false,
    zone_note: None,
    params: PARAMS,
    create,
    shaders,
    structs: &[PSV_STRUCT],
    views: &[TeachingView {
        slug: "nodes-visited",
        caption: "partitioned-shadow-volumes with debug=nodes: the TOP-tree nodes each pixel visits (blue 1, red 256 and more): the walk's cost, high where many volumes' planes pass near the point",
        section: ViewSection::Inside,
        from_tuned: false,
        scene: None,
        sets: &[ViewSet::Value("debug=nodes")],
    }],
};

/// What is made per scene: the insertion order, the nodes, and the bind group over them.
struct Tree {
    generation: u64,
    triangles: u32,
    grid: (u32, u32),
    /// The nodes; node 0's first link is the root.
    nodes: wgpu::Buffer,
    order: wgpu::Buffer,
    /// The build's group (the nodes written) and the walk's (read).
    group: (wgpu::BindGroup, wgpu::BindGroup),
}

struct Psv {
    stackless: bool,
    debug: bool,
    layout: wgpu::BindGroupLayout,
    read_layout: wgpu::BindGroupLayout,
    /// The build's two passes: every triangle's nodes, then their insertion.
    build: (wgpu::ComputePipeline, wgpu::ComputePipeline),
    walk: wgpu::ComputePipeline,
    uniforms: UniformRing<PsvGpu>,
    tree: Option<Tree>,
    lights: usize,
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    let p = PsvParams::from_params(params)?;
    let storage = layouts.layer_storage(gpu, INFO.name)?;
    let c = wgpu::ShaderStages::COMPUTE;
    let layout = bind_group_layout(
        gpu,
        "psv build",
        &[
            dynamic_uniform_entry::<PsvGpu>(0, c),
            storage_entry::<[u32; 8]>(1, c, false),
            storage_entry::<u32>(2, c, true),
        ],
    );
    let read_layout = bind_group_layout(
        gpu,
        "psv walk",
        &[
            dynamic_uniform_entry::<PsvGpu>(0, c),
            storage_entry::<[u32; 8]>(1, c, true),
        ],
    );
    let build_layout = pipeline_layout(
        gpu,
        "psv build",
        &[Some(&layout), Some(&layouts.scene_geometry)],
    );
    let walk_layout = pipeline_layout(
        gpu,
        "psv walk",
        &[
            Some(&layouts.frame),
            Some(&layouts.gbuffer),
            Some(&read_layout),
            Some(storage),
        ],
    );
    let build = gpu.shader("psv build", &build_source());
    let walk = gpu.shader("psv walk", &walk_source());
    Ok(Box::new(Psv {
        stackless: p.walk == Walk::Stackless,
        debug: p.debug == PsvDebug::Nodes,
        build: (
            compute_pipeline(gpu, &build_layout, &build, "nodes_pass"),
            compute_pipeline(gpu, &build_layout, &build, "insert_pass"),
        ),
        walk: compute_pipeline(gpu, &walk_layout, &walk, "walk_pass"),
        layout,
        read_layout,
        uniforms: UniformRing::new(gpu, "psv", 4),
        tree: None,
        lights: 0,
    }))
}

/// The bytes of the TOP tree of `triangles` triangles (the four reserved nodes included).
pub fn tree_bytes(triangles: u64) -> u64 {
    NODE_BYTES * NODES_PER_TRIANGLE * (triangles + 1)
}

/// `0..n` in a seeded random order (Fisher–Yates).
fn insertion_order(n: u32) -> Vec<u32> {
    let mut order: Vec<u32> = (0..n).collect();
    let mut rng = penumbra_reference::sampling::Rng::new(ORDER_SEED);
    for i in (1..order.len()).rev() {
        let j = ((rng.next_u32() as u64 * (i as u64 + 1)) >> 32) as usize;
        order.swap(i, j);
    }
    order
}

impl Psv {
    /// The tree's buffers for the scene, made when its generation changed; an error naming
    /// the limit where the nodes do not fit one storage binding.
    fn make_tree(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        let generation = ctx.scene.generation;
        if self
            .tree
            .as_ref()
            .is_some_and(|t| t.generation == generation)
        {
            return Ok(());
        }
        let triangles = ctx.scene.index_count / 3;
        let bytes = tree_bytes(triangles as u64);
        check_storage_size(
            ctx.gpu,
            INFO.name,
            "TOP-tree node",
            triangles,
            bytes,
            "shadow-volumes extrusion=cpu needs no such buffer",
        )?;
        let grid = dispatch_grid(ctx.gpu, triangles as usize, INFO.name)?;
        let storage = wgpu::BufferUsages::STORAGE;
        let nodes = ctx.gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("psv nodes"),
            size: bytes,
            usage: storage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let order = insertion_order(triangles.max(1));
        let order = ctx
            .gpu
            .create_buffer_init("psv order", bytemuck::cast_slice(&order), storage);
        self.tree = Some(Tree {
            generation,
            triangles,
            grid,
            group: self.group(ctx.gpu, &nodes, &order),
            nodes,
            order,
        });
        Ok(())
    }

    fn group(
        &self,
        gpu: &Gpu,
        nodes: &wgpu::Buffer,
        order: &wgpu::Buffer,
    ) -> (wgpu::BindGroup, wgpu::BindGroup) {
        let build = gpu.bind_group(
            "psv build",
            &self.layout,
            &[
                self.uniforms.binding(),
                nodes.as_entire_binding(),
                order.as_entire_binding(),
            ],
        );
        let walk = gpu.bind_group(
            "psv walk",
            &self.read_layout,
            &[self.uniforms.binding(), nodes.as_entire_binding()],
        );
        (build, walk)
    }
}

impl Technique for Psv {
    fn update(
        &mut self,
        _gpu: &Gpu,
        params: &Params,
    ) -> Result<crate::technique::Change, RenderError> {
        let p = PsvParams::from_params(params)?;
        self.stackless = p.walk == Walk::Stackless;
        self.debug = p.debug == PsvDebug::Nodes;
        Ok(crate::technique::Change::Uniforms)
    }

    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        self.make_tree(ctx)?;
        let Some(tree) = &self.tree else {
            return Ok(());
        };
        let b = &ctx.scene.bounds_ws;
        let scale = if b.is_empty() {
            1.0
        } else {
            b.center().length() + 0.5 * b.extent().length()
        };
        let values: Vec<PsvGpu> = ctx
            .lights
            .iter()
            .enumerate()
            .map(|(i, l)| {
                let point = l.kind != LightKind::Directional;
                let v = if point { l.position_ws } else { l.direction_ws };
                let layer = ctx.light_layers.map_or(i as u32, |m| m[i]);
                PsvGpu {
                    light: v.extend(point as u32 as f32).to_array(),
                    counts: [
                        tree.triangles,
                        tree.grid.0 * crate::silhouette::gpu::WORKGROUP,
                        layer,
                        self.stackless as u32,
                    ],
                    tol: [
                        MARGIN,
                        if point { 0.0 } else { scale },
                        self.debug as u32 as f32,
                        INSIDE_MARGIN,
                    ],
                }
            })
            .collect();
        if self.uniforms.write(ctx.gpu, &values)
            && let Some(mut t) = self.tree.take()
        {
            // The ring grew: the group over it is made again.
            t.group = self.group(ctx.gpu, &t.nodes, &t.order);
            self.tree = Some(t);
        }
        self.lights = values.len();
        Ok(())
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        let (Some(tree), Some(storage)) = (&self.tree, ctx.targets.storage) else {
            return;
        };
        let prof = ctx.profiler;
        let (w, h) = (ctx.view.width, ctx.view.height);
        for l in 0..self.lights {
            let offset = self.uniforms.offset(l);
            // An empty tree: the root link (node 0's first) cleared.
            enc.clear_buffer(&tree.nodes, 0, Some(NODE_BYTES));
            let s = prof.begin(enc, format!("psv: build {l}"));
            if tree.triangles > 0 {
                for pipeline in [&self.build.0, &self.build.1] {
                    let mut pass = enc.begin_compute_pass(&Default::default());
                    pass.set_pipeline(pipeline);
                    pass.set_bind_group(0, &tree.group.0, &[offset]);
                    pass.set_bind_group(1, ctx.bindings.scene_geometry, &[]);
                    pass.dispatch_workgroups(tree.grid.0, tree.grid.1, 1);
                }
            }
            prof.end(enc, s);
            let s = prof.begin(enc, format!("psv: walk {l}"));
            {
                let mut pass = enc.begin_compute_pass(&Default::default());
                pass.set_pipeline(&self.walk);
                pass.set_bind_group(group::FRAME, ctx.bindings.frame, &[]);
                pass.set_bind_group(group::GBUFFER, ctx.bindings.gbuffer, &[]);
                pass.set_bind_group(2, &tree.group.1, &[offset]);
                pass.set_bind_group(3, storage, &[]);
                pass.dispatch_workgroups(w.div_ceil(8), h.div_ceil(8), 1);
            }
            prof.end(enc, s);
        }
    }

    fn notes(&self) -> Vec<String> {
        self.tree
            .as_ref()
            .map(|t| {
                vec![format!(
                    "partitioned-shadow-volumes: {} triangles, a TOP tree of up to {} nodes ({:.1} MB), rebuilt per light each frame",
                    t.triangles,
                    NODES_PER_TRIANGLE * (t.triangles as u64 + 1),
                    tree_bytes(t.triangles as u64) as f64 / 1e6
                )]
            })
            .unwrap_or_default()
    }

    fn measures(&self) -> Vec<(&'static str, f64)> {
        self.tree
            .as_ref()
            .map(|t| vec![("tree_bytes", tree_bytes(t.triangles as u64) as f64)])
            .unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_insertion_order_is_a_seeded_permutation() {
        let a = insertion_order(1000);
        let mut sorted = a.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..1000).collect::<Vec<u32>>());
        assert_eq!(a, insertion_order(1000), "the same seed, the same order");
        // Shuffled: few triangles stay in place (a fixed point each with probability 1/n).
        assert!(
            a.iter()
                .enumerate()
                .filter(|(i, t)| *i as u32 == **t)
                .count()
                < 10
        );
    }

    #[test]
    fn a_million_triangles_fit_the_default_storage_binding() {
        // wgpu's default max_storage_buffer_binding_size (128 MiB), which lavapipe reports.
        assert!(tree_bytes(1_000_000) <= 128 << 20);
        assert!(tree_bytes(1_100_000) > 128 << 20);
    }
}
