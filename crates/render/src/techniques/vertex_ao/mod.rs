//! Ambient occlusion stored per vertex (TECHNIQUES.md §6); `ao-object` bakes it by casting
//! rays with the reference's BVH. Drawn by `VertexAoDraw`: a copy of the scene with the
//! camera's vertex shader, tested against the camera's depth (less-equal, nudged a few units
//! towards the camera: the copy lies on the scene's own surfaces), each vertex's AO
//! interpolated into the ambient layer. A per-vertex value is only as fine as the mesh: a large
//! flat triangle would carry only its corners' AO, so the copy splits every triangle whose
//! longest edge exceeds half the scene's AO radius into an even grid (`refined`); the
//! built-in scenes keep their planes as they are (the ground one quad, the room's walls
//! `tiles = 4`).

pub mod concavity;
pub mod object;

use crate::error::RenderError;
use crate::frame::{FrameContext, FrameLayouts, VISIBILITY_FORMAT, group};
use crate::gpu::Gpu;

use crate::pass::{PipelineDesc, colour_attachment, keep, pipeline_layout, render_pass, target};
use crate::scene_gpu::{VERTEX_LAYOUT, Vertex, object_vertices};
use crate::technique::{TeachingView, Technique, ViewSection, ViewSet};
use glam::Vec3;
use penumbra_scene::Scene;

const SOURCE: &str = include_str!("../../shaders/vertex_ao/vertex_ao.wgsl");

pub(crate) fn source() -> String {
    crate::shaders::scene_pass(SOURCE)
}

pub(crate) fn shaders() -> Vec<(&'static str, String)> {
    vec![
        ("vertex ao", source()),
        ("ao debug", super::screen_ao::debug_source()),
    ]
}

pub(crate) const VIEWS: &[TeachingView] = &[TeachingView {
    slug: "ambient-layer",
    caption: "debug=ao: the per-vertex ambient layer, grey (black occluded, white open): it is as fine as the mesh's vertices",
    section: ViewSection::Inside,
    from_tuned: false,
    scene: None,
    sets: &[ViewSet::Value("debug=ao")],
}];

/// The scene's triangles in world space as the vertex buffer holds them, every triangle whose
/// longest edge exceeds `max_edge` split into an n × n grid of triangles (n the edge over
/// `max_edge`, rounded up; two triangles sharing an edge of one length split it alike). Each
/// object's own vertices come first, in its order, and unsplit triangles use them: with
/// `max_edge` 0 the result is the scene's vertex and index buffers themselves. Grid points
/// inside split triangles and on their edges are the triangle's own.
pub(crate) fn refined(scene: &Scene, max_edge: f32) -> (Vec<Vertex>, Vec<u32>) {
    let mut verts = Vec::new();
    let mut idx = Vec::new();
    for (id, o) in scene.objects.iter().enumerate() {
        let world: Vec<(Vec3, Vec3)> = object_vertices(o).collect();
        let vertex = |p: Vec3, n: Vec3| Vertex {
            position_ws: p.to_array(),
            normal_ws: n.normalize_or_zero().to_array(),
            color: o.color.to_array(),
            object_id: id as u32,
        };
        let base = verts.len() as u32;
        verts.extend(world.iter().map(|&(p, n)| vertex(p, n)));
        for t in o.mesh.indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| world[t[k] as usize]);
            let longest = (b.0 - a.0)
                .length()
                .max((c.0 - b.0).length())
                .max((a.0 - c.0).length());
            let n = if max_edge > 0.0 && longest.is_finite() {
                ((longest / max_edge).ceil() as u32).clamp(1, 256)
            } else {
                1
            };
            if n == 1 {
                idx.extend(t.iter().map(|&k| base + k));
                continue;
            }
            // Grid points (i, j) with i + j <= n: a + (b - a) i/n + (c - a) j/n; the three
            // corners are the object's own vertices.
            let mut index = vec![vec![0u32; (n + 1) as usize]; (n + 1) as usize];
            for i in 0..=n {
                for j in 0..=(n - i) {
                    index[i as usize][j as usize] = match (i, j) {
                        (0, 0) => base + t[0],
                        (i, 0) if i == n => base + t[1],
                        (0, j) if j == n => base + t[2],
                        _ => {
                            let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
                            let p = a.0 + (b.0 - a.0) * u + (c.0 - a.0) * v;
                            let nn = a.1 * (1.0 - u - v) + b.1 * u + c.1 * v;
                            verts.push(vertex(p, nn));
                            verts.len() as u32 - 1
                        }
                    };
                }
            }
            for i in 0..n as usize {
                for j in 0..(n as usize - i) {
                    idx.extend([index[i][j], index[i + 1][j], index[i][j + 1]]);
                    if i + j + 1 < n as usize {
                        idx.extend([index[i + 1][j], index[i + 1][j + 1], index[i][j + 1]]);
                    }
                }
            }
        }
    }
    (verts, idx)
}

/// What a per-vertex AO technique makes when the scene changes (never per frame): the mesh it
/// draws (in world space), one AO value per vertex of it, and what `--verbose` says of it (the
/// time is added).
pub(crate) struct PerVertexValues {
    /// The mesh drawn, world space (usually [`refined`] from the scene).
    pub vertices: Vec<Vertex>,
    /// Its triangle list, three indices into `vertices` per triangle.
    pub indices: Vec<u32>,
    /// One value per vertex: the ambient layer's visibility in [0, 1] (1 open, 0 occluded).
    pub values: Vec<f32>,
    /// One line for `--verbose` on how the values were made.
    pub note: String,
}

/// A per-vertex AO method: `ao-object` (rays) and `ao-self` (the one-ring).
pub(crate) trait PerVertexAo {
    /// The stage its draw is timed as.
    const STAGE: &'static str;
    /// The mesh and its per-vertex values for `scene` (called when the scene changes, off the
    /// GPU).
    fn compute(&self, scene: &Scene) -> PerVertexValues;
}

/// A [`PerVertexAo`] method as a technique: computed when the scene changes, drawn by
/// [`VertexAoDraw`] into the ambient layer.
pub(crate) struct VertexAoTechnique<P> {
    /// The method and its settings.
    pub method: P,
    draw: VertexAoDraw,
    notes: Vec<String>,
}

impl<P: PerVertexAo> VertexAoTechnique<P> {
    /// The technique for `method`, its draw built (with the `debug=ao` view when `debug`);
    /// nothing is computed before the first frame.
    pub fn new(gpu: &Gpu, layouts: &FrameLayouts, debug: bool, method: P) -> Self {
        VertexAoTechnique {
            method,
            draw: VertexAoDraw::new(gpu, layouts, debug),
            notes: Vec::new(),
        }
    }
}

impl<P: PerVertexAo> Technique for VertexAoTechnique<P> {
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        if !self.draw.current(ctx) {
            let start = std::time::Instant::now();
            let made = self.method.compute(&ctx.scene.scene);
            self.notes = vec![format!(
                "{} in {:.0} ms",
                made.note,
                start.elapsed().as_secs_f64() * 1e3
            )];
            self.draw.upload(
                ctx.gpu,
                ctx.scene.generation,
                (&made.vertices, &made.indices),
                &made.values,
            );
        }
        Ok(())
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        self.draw.record(ctx, enc, P::STAGE);
    }

    fn overlay(
        &self,
        ctx: &FrameContext,
        enc: &mut wgpu::CommandEncoder,
        color: &wgpu::TextureView,
    ) {
        self.draw.overlay(ctx, enc, color);
    }

    fn notes(&self) -> Vec<String> {
        self.notes.clone()
    }
}

/// A copy of the scene's triangles, one AO value per copy vertex, and the pass that draws them
/// into the ambient layer.
pub(crate) struct VertexAoDraw {
    pipeline: wgpu::RenderPipeline,
    debug: Option<wgpu::RenderPipeline>,
    /// The copy's vertices, indices (and their count) and AO values.
    mesh: Option<(wgpu::Buffer, wgpu::Buffer, u32)>,
    values: Option<wgpu::Buffer>,
    /// The scene generation the values were made for.
    pub generation: u64,
}

const AO_LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
    array_stride: 4,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &wgpu::vertex_attr_array![4 => Float32],
};

impl VertexAoDraw {
    /// The draw's pipeline (with the `debug=ao` view when `debug`); no mesh until
    /// [`VertexAoDraw::upload`].
    pub fn new(gpu: &Gpu, layouts: &FrameLayouts, debug: bool) -> VertexAoDraw {
        let module = gpu.shader("vertex ao", &source());
        let layout = pipeline_layout(gpu, "vertex ao", &[Some(&layouts.frame)]);
        let pipeline = PipelineDesc {
            label: "vertex ao",
            layout: &layout,
            module: &module,
            vertex: "vs_vertex_ao",
            buffers: &[Some(VERTEX_LAYOUT), Some(AO_LAYOUT)],
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: gpu.depth_stencil_format,
                depth_write_enabled: Some(false),
                // The copy lies on the scene's surfaces but, split otherwise, may round its
                // depths a unit or two apart from the pre-pass's: less-equal, nudged forwards.
                depth_compare: Some(wgpu::CompareFunction::LessEqual),
                stencil: Default::default(),
                bias: wgpu::DepthBiasState {
                    constant: -16,
                    slope_scale: -1.0,
                    clamp: 0.0,
                },
            }),
            fragment: Some("fs_vertex_ao"),
            targets: &[target(VISIBILITY_FORMAT)],
        }
        .build(gpu);
        VertexAoDraw {
            pipeline,
            debug: debug.then(|| super::screen_ao::debug_pipeline(gpu, layouts)),
            mesh: None,
            values: None,
            generation: 0,
        }
    }

    /// Whether the values are for this frame's scene.
    pub fn current(&self, ctx: &FrameContext) -> bool {
        self.values.is_some() && self.generation == ctx.scene.generation
    }

    /// Uploads the copy and one AO value per vertex of it (made when the scene changed, not per
    /// frame).
    pub fn upload(
        &mut self,
        gpu: &Gpu,
        generation: u64,
        mesh: (&[Vertex], &[u32]),
        values: &[f32],
    ) {
        let (verts, idx) = mesh;
        let count = idx.len() as u32;
        let verts: &[Vertex] = if verts.is_empty() {
            &[Vertex {
                position_ws: [0.0; 3],
                normal_ws: [0.0; 3],
                color: [0.0; 3],
                object_id: 0,
            }]
        } else {
            verts
        };
        let idx: &[u32] = if idx.is_empty() { &[0] } else { idx };
        self.mesh = Some((
            gpu.create_buffer_init(
                "vertex ao mesh",
                bytemuck::cast_slice(verts),
                wgpu::BufferUsages::VERTEX,
            ),
            gpu.create_buffer_init(
                "vertex ao indices",
                bytemuck::cast_slice(idx),
                wgpu::BufferUsages::INDEX,
            ),
            count,
        ));
        let data: &[f32] = if values.is_empty() { &[1.0] } else { values };
        self.values = Some(gpu.create_buffer_init(
            "vertex ao",
            bytemuck::cast_slice(data),
            wgpu::BufferUsages::VERTEX,
        ));
        self.generation = generation;
    }

    /// Draws the copy into the ambient layer against the camera's depth, timed as `stage`;
    /// nothing before an upload.
    pub fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder, stage: &str) {
        let (Some(values), Some((verts, idx, count))) = (&self.values, &self.mesh) else {
            return;
        };
        let prof = ctx.profiler;
        let s = prof.begin(enc, stage.to_string());
        {
            let mut pass = render_pass(
                enc,
                "vertex ao",
                &[colour_attachment(ctx.targets.ambient, None)],
                Some(wgpu::RenderPassDepthStencilAttachment {
                    view: ctx.depth_stencil,
                    depth_ops: Some(keep(wgpu::LoadOp::Load)),
                    stencil_ops: Some(keep(wgpu::LoadOp::Load)),
                }),
            );
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(group::FRAME, ctx.bindings.frame, &[]);
            pass.set_vertex_buffer(0, verts.slice(..));
            pass.set_vertex_buffer(1, values.slice(..));
            pass.set_index_buffer(idx.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..*count, 0, 0..1);
        }
        prof.end(enc, s);
    }

    /// `debug=ao`: the ambient layer drawn grey over `color`; nothing without the debug view.
    pub fn overlay(
        &self,
        ctx: &FrameContext,
        enc: &mut wgpu::CommandEncoder,
        color: &wgpu::TextureView,
    ) {
        if let Some(pipeline) = &self.debug {
            super::screen_ao::draw_ao_debug(pipeline, ctx, enc, color);
        }
    }
}
