//! `svbsp`: shadow-volume BSP trees (Chin & Feiner, SIGGRAPH 1989) — the lecture's method for
//! scenes with many shadowing objects. Per light, on the CPU ([`tree`]): the scene's polygons
//! nearest the light first, each filtered down the tree of the volumes before it; the parts
//! inside an earlier volume are shadowed, the lit parts add their shadow planes. Every
//! polygon ends split into lit and shadowed fragments, which are drawn as geometry into the
//! light's layer where the G-buffer shows their own triangle (`shaders/svbsp/fragments.wgsl`):
//! exact and resolution-free. The trees are rebuilt only when the scene or a light changes;
//! their build time is reported apart from the frame (`notes`, `measures`).

pub mod tree;

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use penumbra_scene::{Light, LightKind};

use crate::error::RenderError;
use crate::frame::{FrameContext, FrameLayouts, VISIBILITY_FORMAT, group};
use crate::gpu::Gpu;
use crate::params::{ParamSet, ParamSpec, Params};
use crate::pass::{
    PipelineDesc, UniformRing, bind_group_layout, colour_pass, dynamic_uniform_entry,
    pipeline_layout, storage_entry,
};
use crate::shared::SharedStruct;
use crate::technique::{
    Reference, Scored, TeachingView, Technique, TechniqueInfo, ViewSection, ViewSet,
};
use tree::{LightAt, Svbsp};

const SOURCE: &str = include_str!("../../shaders/svbsp/fragments.wgsl");

/// Triangles past which `svbsp` refuses a scene: the CPU tree's fragments and nodes grow
/// faster than the polygons (measured: see the README), and a build of minutes per light is
/// no longer a renderer's.
pub const MAX_TRIANGLES: usize = 100_000;

fn source() -> String {
    crate::shaders::compose(&[
        &crate::shaders::fullscreen(&crate::shaders::facet(0, 2)),
        crate::shaders::FRAME_GROUP,
        SOURCE,
    ])
}

fn shaders() -> Vec<(&'static str, String)> {
    vec![("svbsp fragments", source())]
}

/// Matches `SvbspLight` in `fragments.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct SvbspLightGpu {
    /// The light's position (w = 1) or the direction its light travels (w = 0).
    pub light: [f32; 4],
    /// Debug (1: fragments tinted and outlined), 0, 0, 0.
    pub mode: [u32; 4],
    /// The angle one pixel spans (2 tan(fov / 2) / height), 0, 0, 0.
    pub pixel: [f32; 4],
}

/// [`SvbspLightGpu`]'s layout, checked against `SvbspLight` in `fragments.wgsl`.
pub const SVBSP_LIGHT_STRUCT: SharedStruct =
    crate::shared::shared_struct!(SvbspLightGpu as "SvbspLight" { light, mode, pixel });

/// One vertex of a fragment: its position, its triangle, (fragment index << 1) | lit, and
/// the fragment's centre (the vertex shader pushes it out from there).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct FragmentVertex {
    position: [f32; 3],
    info: [u32; 2],
    centre: [f32; 3],
}

const FRAGMENT_LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
    array_stride: size_of::<FragmentVertex>() as u64,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Uint32x2, 2 => Float32x3],
};

/// Every fragment's polygon for the shader's exact test: (first, count) per fragment into
/// the vertices (xyz, 1), each polygon's followed by its unit normal (xyz, 0).
struct Polygons {
    spans: Vec<[u32; 2]>,
    vertices: Vec<[f32; 4]>,
}

crate::choice! {
    /// `debug` of SvbspParams.
    pub enum SvbspDebug {
        /// `none`.
        None = "none",
        /// `fragments`.
        Fragments = "fragments",
    }
}

crate::param_set! {
    /// The technique's parameters.
    pub struct SvbspParams {
        debug: SvbspDebug = "none", Choice, "fragments: the lit (green) and shadowed (red) fragments the tree split each polygon into, outlined, alternate ones darker";
    }
}

/// Its declarations.
pub const PARAMS: &[ParamSpec] = SvbspParams::SPECS;

/// `svbsp`'s registry entry.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "svbsp",
    description: "shadow-volume BSP trees (Chin & Feiner 1989) on the CPU: polygons nearest the light first filtered down the tree of earlier volumes, split into lit and shadowed fragments drawn as geometry; exact, rebuilt only when the scene or a light changes",
    reference: Reference::Hard,
    scored: Scored::Surfaces,
    samples_choose_reference: false,
    zone_note: None,
    params: PARAMS,
    create,
    shaders,
    structs: &[SVBSP_LIGHT_STRUCT],
    views: &[TeachingView {
        slug: "svbsp-fragments",
        caption: "svbsp with debug=fragments: the pieces the shadow-volume BSP tree cut each polygon into, outlined, lit green and shadowed red (alternate pieces darker); the notes give the tree's size against the polygon count",
        section: ViewSection::Inside,
        from_tuned: false,
        scene: None,
        sets: &[ViewSet::Value("debug=fragments")],
    }],
};

/// One light's tree, reduced to what is drawn and reported.
struct LightTree {
    /// The light it was built for (rebuilt when it changes).
    light: LightAt,
    vertices: wgpu::Buffer,
    /// The polygons' spans and vertices, and the group over them and the uniforms.
    polygons: (wgpu::Buffer, wgpu::Buffer),
    group: Option<wgpu::BindGroup>,
    /// Vertices of the shadowed fragments (drawn first), and of all.
    shadowed: u32,
    all: u32,
    nodes: usize,
    fragments: usize,
    reclassified: usize,
    build_ms: f64,
}

struct SvbspTechnique {
    debug: bool,
    fragments: wgpu::RenderPipeline,
    facet: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    uniforms: UniformRing<SvbspLightGpu>,
    generation: Option<u64>,
    /// The scene's polygons (its triangles), for the tree's size against them.
    polygons: usize,
    trees: Vec<LightTree>,
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    let p = SvbspParams::from_params(params)?;
    let vf = wgpu::ShaderStages::VERTEX_FRAGMENT;
    let layout = bind_group_layout(
        gpu,
        "svbsp",
        &[
            dynamic_uniform_entry::<SvbspLightGpu>(0, vf),
            storage_entry::<[u32; 2]>(1, wgpu::ShaderStages::FRAGMENT, true),
            storage_entry::<[f32; 4]>(2, wgpu::ShaderStages::FRAGMENT, true),
        ],
    );
    let pl = pipeline_layout(
        gpu,
        "svbsp",
        &[Some(&layouts.frame), Some(&layouts.gbuffer), Some(&layout)],
    );
    let module = gpu.shader("svbsp", &source());
    let write = [crate::pass::target(VISIBILITY_FORMAT)];
    let fragments = PipelineDesc {
        label: "svbsp fragments",
        layout: &pl,
        module: &module,
        vertex: "vs_fragment",
        buffers: &[Some(FRAGMENT_LAYOUT)],
        primitive: wgpu::PrimitiveState {
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: None,
        fragment: Some("fs_fragment"),
        targets: &write,
    }
    .build(gpu);
    let facet = PipelineDesc::fullscreen(
        "svbsp facet shadow",
        &pl,
        &module,
        "fs_facet_shadow",
        &write,
    )
    .build(gpu);
    Ok(Box::new(SvbspTechnique {
        debug: p.debug == SvbspDebug::Fragments,
        fragments,
        facet,
        layout,
        uniforms: UniformRing::new(gpu, "svbsp", 4),
        generation: None,
        polygons: 0,
        trees: Vec::new(),
    }))
}

/// Where `l` is, as the tree takes it.
fn light_at(l: &Light) -> LightAt {
    match l.kind {
        LightKind::Directional => LightAt::Direction(l.direction_ws.normalize()),
        _ => LightAt::Point(l.position_ws),
    }
}

/// The fragments of `t` as triangle fans (the shadowed ones first, then the lit ones), the
/// vertex count of the shadowed part, and every fragment's polygon in the same order.
fn fan_vertices(t: &Svbsp) -> (Vec<FragmentVertex>, u32, Polygons) {
    let mut out = Vec::new();
    let mut polys = Polygons {
        spans: Vec::new(),
        vertices: Vec::new(),
    };
    let mut put = |out: &mut Vec<FragmentVertex>, tri: u32, poly: &[Vec3], lit: bool| {
        let index = polys.spans.len() as u32;
        polys
            .spans
            .push([polys.vertices.len() as u32, poly.len() as u32]);
        polys
            .vertices
            .extend(poly.iter().map(|p| p.extend(1.0).to_array()));
        polys
            .vertices
            .push(tree::newell_normal(poly).extend(0.0).to_array());
        let centre = (poly.iter().copied().sum::<Vec3>() / poly.len() as f32).to_array();
        for k in 1..poly.len().saturating_sub(1) {
            for p in [poly[0], poly[k], poly[k + 1]] {
                out.push(FragmentVertex {
                    position: p.to_array(),
                    info: [tri, (index << 1) | lit as u32],
                    centre,
                });
            }
        }
    };
    for (i, f) in t.fragments.iter().enumerate() {
        for poly in &f.shadowed {
            put(&mut out, i as u32, poly, false);
        }
    }
    let shadowed = out.len() as u32;
    for (i, f) in t.fragments.iter().enumerate() {
        for poly in &f.lit {
            put(&mut out, i as u32, poly, true);
        }
    }
    if polys.spans.is_empty() {
        polys.spans.push([0, 0]);
        polys.vertices.push([0.0; 4]);
    }
    (out, shadowed, polys)
}

impl SvbspTechnique {
    /// The trees of the lights that changed (all of them when the scene did).
    fn build_trees(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        let scene = &ctx.scene.scene;
        if self.generation != Some(ctx.scene.generation) {
            self.trees.clear();
            self.generation = Some(ctx.scene.generation);
        }
        self.trees.truncate(ctx.lights.len());
        let stale = |i: usize, trees: &[LightTree]| {
            trees
                .get(i)
                .is_none_or(|t| t.light != light_at(&ctx.lights[i]))
        };
        if !(0..ctx.lights.len()).any(|i| stale(i, &self.trees)) {
            return Ok(());
        }
        let triangles = scene.triangles_ws();
        self.polygons = triangles.len();
        if triangles.len() > MAX_TRIANGLES {
            return Err(RenderError::Input(format!(
                "svbsp: scene {} has {} triangles, above the CPU tree's limit of {MAX_TRIANGLES} (its fragments grow faster than the polygons); use partitioned-shadow-volumes",
                scene.name,
                triangles.len()
            )));
        }
        let b = &ctx.scene.bounds_ws;
        let scale = b.center().length() + 0.5 * b.extent().length();
        for (i, l) in ctx.lights.iter().enumerate() {
            if !stale(i, &self.trees) {
                continue;
            }
            let start = std::time::Instant::now();
            let t = Svbsp::build(&triangles, light_at(l), scale);
            let build_ms = start.elapsed().as_secs_f64() * 1e3;
            let (verts, shadowed, polys) = fan_vertices(&t);
            let storage = wgpu::BufferUsages::STORAGE;
            let polygons = (
                ctx.gpu.create_buffer_init(
                    "svbsp polygons",
                    bytemuck::cast_slice(&polys.spans),
                    storage,
                ),
                ctx.gpu.create_buffer_init(
                    "svbsp polygon vertices",
                    bytemuck::cast_slice(&polys.vertices),
                    storage,
                ),
            );
            let data: &[u8] = if verts.is_empty() {
                &[0u8; size_of::<FragmentVertex>()]
            } else {
                bytemuck::cast_slice(&verts)
            };
            let tree = LightTree {
                light: light_at(l),
                vertices: ctx.gpu.create_buffer_init(
                    "svbsp fragments",
                    data,
                    wgpu::BufferUsages::VERTEX,
                ),
                polygons,
                group: None,
                shadowed,
                all: verts.len() as u32,
                nodes: t.node_count(),
                fragments: t
                    .fragments
                    .iter()
                    .map(|f| f.lit.len() + f.shadowed.len())
                    .sum(),
                reclassified: t.reclassified,
                build_ms,
            };
            if i < self.trees.len() {
                self.trees[i] = tree;
            } else {
                self.trees.push(tree);
            }
        }
        Ok(())
    }
}

impl Technique for SvbspTechnique {
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        self.build_trees(ctx)?;
        let pixel = ctx.pixel_angle();
        let values: Vec<SvbspLightGpu> = ctx
            .lights
            .iter()
            .map(|l| {
                let light = match light_at(l) {
                    LightAt::Point(p) => p.extend(1.0),
                    LightAt::Direction(d) => d.extend(0.0),
                };
                SvbspLightGpu {
                    light: light.to_array(),
                    mode: [self.debug as u32, 0, 0, 0],
                    pixel: [pixel, 0.0, 0.0, 0.0],
                }
            })
            .collect();
        let grew = self.uniforms.write(ctx.gpu, &values);
        for t in &mut self.trees {
            if grew || t.group.is_none() {
                t.group = Some(ctx.gpu.bind_group(
                    "svbsp",
                    &self.layout,
                    &[
                        self.uniforms.binding(),
                        t.polygons.0.as_entire_binding(),
                        t.polygons.1.as_entire_binding(),
                    ],
                ));
            }
        }
        Ok(())
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        let s = ctx.profiler.begin(enc, "svbsp: fragments");
        for (l, t) in self.trees.iter().enumerate().take(ctx.lights.len()) {
            let Some(own) = &t.group else {
                continue;
            };
            let mut pass = colour_pass(enc, "svbsp fragments", ctx.layer(l), None);
            pass.set_bind_group(group::FRAME, ctx.bindings.frame, &[]);
            pass.set_bind_group(group::GBUFFER, ctx.bindings.gbuffer, &[]);
            pass.set_bind_group(2, own, &[self.uniforms.offset(l)]);
            let count = if self.debug { t.all } else { t.shadowed };
            if count > 0 {
                pass.set_pipeline(&self.fragments);
                pass.set_vertex_buffer(0, t.vertices.slice(..));
                pass.draw(0..count, 0..1);
            }
            pass.set_pipeline(&self.facet);
            pass.draw(0..3, 0..1);
        }
        ctx.profiler.end(enc, s);
    }

    fn notes(&self) -> Vec<String> {
        self.trees
            .iter()
            .enumerate()
            .map(|(l, t)| {
                format!(
                    "svbsp light {l}: {} polygons, a tree of {} nodes, {} fragments ({} found in shadow by the second pass), built in {:.0} ms",
                    self.polygons, t.nodes, t.fragments, t.reclassified, t.build_ms
                )
            })
            .collect()
    }

    fn measures(&self) -> Vec<(&'static str, f64)> {
        let sum = |f: fn(&LightTree) -> f64| self.trees.iter().map(f).sum::<f64>();
        vec![
            ("build_ms", sum(|t| t.build_ms)),
            ("tree_nodes", sum(|t| t.nodes as f64)),
            ("fragments", sum(|t| t.fragments as f64)),
            ("polygons", self.polygons as f64),
            ("reclassified", sum(|t| t.reclassified as f64)),
        ]
    }
}
