//! `smoothies`: fake soft shadows from a shadow map and silhouette quads (TECHNIQUES.md §5;
//! Chan & Durand 2003).
//!
//! Per light: a linear-depth map of the scene from the light (aimed at the objects that can
//! cast: `crate::light_space::fit_to_casters`, which leaves out a ground plane everything
//! stands on); the silhouette edges as the light's centre sees
//! them (the half-edge adjacency's, one-sided as soft shadow volumes take them) become
//! smoothies (`crate::smoothies`: quads leaning outwards across the light's rays, `width` wide
//! at the occluder, α 0 on the edge to 1 outside, corner quads at convex vertices), drawn from
//! the light into a smoothie buffer keeping per texel the least α' = clamp(α / (1 − b/r), 0, 1)
//! (b the smoothie's depth, r the receiver's from the map: the outer penumbra widens with the
//! receiver's distance behind the occluder) and the smoothie's depth. The camera pass: behind
//! the map's surface → 0; behind a smoothie → the falloff of α'; else 1.
//!
//! `width` is a multiple of the light's size: at 1 the outer penumbra is as wide as the light
//! makes it (point and spot lights: the emitter's radius R at the occluder, so that the
//! paper's α' spans R (r − b)/b at the receiver; the sun: α' = α t / (tan θ (r − b)) with
//! t = tan θ × the map's depth range). `falloff=linear` is the paper's ramp (visibility α'),
//! `disc` (the default) maps α' to the visible part of a disc whose occluder's edge lies α'
//! radii past its centre: 1/2 at the hard shadow's edge, as the truth is there.
//!
//! The method models the umbra (the hard shadow, whatever the light's size) and the **outer**
//! penumbra only: the inner penumbra stays dark, which is its error by design, not a bug.

use bytemuck::{Pod, Zeroable};

use crate::error::RenderError;
use crate::frame::{FrameContext, FrameLayouts, VISIBILITY_FORMAT, group};
use crate::gpu::Gpu;
use crate::light_space::{casters, fit_to_casters};
use crate::params::{ParamSet, ParamSpec, Params};
use crate::pass::{
    GrowBuffer, PipelineDesc, UniformRing, bind_group_layout, colour_attachment, colour_pass,
    dynamic_uniform_entry, pipeline_layout, render_pass, target, texture_entry,
};
use crate::scene_gpu::VERTEX_LAYOUT;
use crate::shared::SharedStruct;
use crate::silhouette::{AdjacencyMesh, LightSource, casting_edges};
use crate::smoothies::smoothies_cut;
use crate::technique::{
    Reference, Scored, TeachingView, Technique, TechniqueInfo, ViewSection, ViewSet,
};
use crate::techniques::map_family::debug::{corner_rect, set_corner_viewport};

crate::choice! {
    /// `falloff` of SmoothiesParams.
    pub enum SmoothiesFalloff {
        /// `disc`.
        Disc = "disc",
        /// `linear`.
        Linear = "linear",
    }
}

crate::choice! {
    /// `debug` of SmoothiesParams.
    pub enum SmoothiesDebug {
        /// `none`.
        None = "none",
        /// `smoothies`.
        Smoothies = "smoothies",
    }
}

crate::param_set! {
    /// The technique's parameters.
    pub struct SmoothiesParams {
        width: f32 = "1", Float(0.0, 16.0), "the smoothies' width as a multiple of the light's size (1: the outer penumbra the light makes; more fakes a larger light)";
        falloff: SmoothiesFalloff = "disc", Choice, "visibility from α': disc (the outer half of a disc's penumbra, 1/2 at the hard edge) or linear (the paper's ramp from 0)";
        map_size: u32 = "2048", Int(16, 16384), "depth map and smoothie buffer width and height in texels";
        bias: f32 = "0.002", Float(0.0, 0.5), "depth bias as a fraction of the depth from the light";
        normal_offset: f32 = "1.5", Float(0.0, 16.0), "the receiver point moved along its normal by this many texels before the lookup";
        debug: SmoothiesDebug = "none", Choice, "smoothies: the smoothie buffer's α' in a corner of the image (black 0 ... white 1, blue: no smoothie)";
    }
}

/// Its declarations.
pub const PARAMS: &[ParamSpec] = SmoothiesParams::SPECS;

/// `smoothies`' registry entry: scored against the area reference, with a note that its inner
/// penumbra error is by design.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "smoothies",
    description: "a shadow map plus quads on the silhouette edges drawn from the light into a smoothie buffer (alpha over depth ratio): umbra and outer penumbra only",
    reference: Reference::Area,
    scored: Scored::Surfaces,
    samples_choose_reference: false,
    zone_note: Some(
        "smoothies model the umbra and the outer penumbra only: the inner penumbra (lit by part of the light, dark for its centre) stays as dark as the umbra, so the inner score is the method's error by design",
    ),
    params: PARAMS,
    create,
    shaders,
    structs: &[SMOOTHIE_LIGHT_STRUCT],
    views: &[
        TeachingView {
            slug: "smoothie-buffer",
            caption: "smoothies with debug=smoothies: the smoothie buffer's α' from the light (black 0 to white 1 across each smoothie, blue where there is none)",
            section: ViewSection::Inside,
            from_tuned: false,
            scene: None,
            sets: &[ViewSet::Value("debug=smoothies")],
        },
        TeachingView {
            slug: "umbra-never-shrinks",
            caption: "smoothies with width=4, faking a light four times as large: the shadow grows outwards, but its umbra is still the point light's hard shadow, where a larger light would shrink it (the inner penumbra is never modelled)",
            section: ViewSection::Artifact,
            from_tuned: false,
            scene: None,
            sets: &[ViewSet::Value("width=4")],
        },
        TeachingView {
            slug: "linear-falloff",
            caption: "smoothies with falloff=linear, the paper's ramp: visibility rises from 0 at the hard shadow's edge, where the truth is already 1/2",
            section: ViewSection::Artifact,
            from_tuned: false,
            scene: None,
            sets: &[ViewSet::Value("falloff=linear")],
        },
    ],
};

const SOURCE: &str = include_str!("../shaders/smoothies/smoothies.wgsl");

fn source() -> String {
    crate::shaders::fullscreen(&crate::shaders::compose(&[
        crate::shaders::FRAME_GROUP,
        &crate::shaders::facet(0, 2),
        SOURCE,
    ]))
}

fn shaders() -> Vec<(&'static str, String)> {
    vec![("smoothies", source())]
}

/// Matches `SmoothieLight` in `smoothies.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct SmoothieLightGpu {
    /// The light's world-to-clip matrix (its depth map's frustum), column-major.
    pub view_proj: [[f32; 4]; 4],
    /// The light's world-to-view matrix, column-major (for linear depths).
    pub view: [[f32; 4]; 4],
    /// Near and far (linear depths, world units), 1 for a perspective map (0 orthographic),
    /// the map's size in texels.
    pub depth: [f32; 4],
    /// The sun's tan θ (0 for a point light), the smoothie's width at the occluder (world
    /// units), the depth bias (a fraction of the depth), the normal offset (texels).
    pub shape: [f32; 4],
    /// Falloff (0 linear, 1 disc), the projection's `[1][1]` (one texel's footprint), the
    /// emitter's size for `emitter_above`, unused.
    pub falloff: [f32; 4],
    /// `debug=smoothies`: the corner rectangle the buffer is shown in (x, y, width, height in
    /// pixels).
    pub corner: [f32; 4],
    /// The light, homogeneous: its centre (w = 1) or the direction it travels (w = 0).
    pub light_ws: [f32; 4],
}

/// [`SmoothieLightGpu`]'s layout, checked against `SmoothieLight` in `smoothies.wgsl`.
pub const SMOOTHIE_LIGHT_STRUCT: SharedStruct = crate::shared::shared_struct!(SmoothieLightGpu as "SmoothieLight" {
    view_proj, view, depth, shape, falloff, corner, light_ws
});

/// The linear depth map's bits, and the smoothie buffer (α', depth over far).
const BITS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
const SMOOTHIE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

struct Pipelines {
    light_layout: wgpu::BindGroupLayout,
    map_layout: wgpu::BindGroupLayout,
    read_layout: wgpu::BindGroupLayout,
    depth: wgpu::RenderPipeline,
    smoothie: wgpu::RenderPipeline,
    visibility: wgpu::RenderPipeline,
    debug: wgpu::RenderPipeline,
}

/// Per texel the least α' and the least depth.
const MIN_BLEND: wgpu::BlendComponent = wgpu::BlendComponent {
    src_factor: wgpu::BlendFactor::One,
    dst_factor: wgpu::BlendFactor::One,
    operation: wgpu::BlendOperation::Min,
};

const MIN_TARGET: wgpu::ColorTargetState = wgpu::ColorTargetState {
    format: SMOOTHIE_FORMAT,
    blend: Some(wgpu::BlendState {
        color: MIN_BLEND,
        alpha: MIN_BLEND,
    }),
    write_mask: wgpu::ColorWrites::ALL,
};

/// The three group layouts: the light's uniform; the map; the map and the smoothie buffer.
fn group_layouts(gpu: &Gpu) -> [wgpu::BindGroupLayout; 3] {
    let vf = wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT;
    let light_layout = bind_group_layout(
        gpu,
        "smoothie light",
        &[dynamic_uniform_entry::<SmoothieLightGpu>(0, vf)],
    );
    let uint = texture_entry(
        0,
        wgpu::TextureSampleType::Uint,
        wgpu::TextureViewDimension::D2,
    );
    let float = texture_entry(
        1,
        wgpu::TextureSampleType::Float { filterable: false },
        wgpu::TextureViewDimension::D2,
    );
    let map_layout = bind_group_layout(gpu, "smoothie map", &[uint]);
    let read_layout = bind_group_layout(gpu, "smoothie map and buffer", &[uint, float]);
    [light_layout, map_layout, read_layout]
}

impl Pipelines {
    fn new(gpu: &Gpu, layouts: &FrameLayouts) -> Pipelines {
        let [light_layout, map_layout, read_layout] = group_layouts(gpu);
        let module = gpu.shader("smoothies", &source());
        let layout =
            |label, groups: &[Option<&wgpu::BindGroupLayout>]| pipeline_layout(gpu, label, groups);
        let depth_layout = layout("smoothie depth", &[None, None, Some(&light_layout)]);
        let smoothie_layout = layout(
            "smoothie buffer",
            &[None, None, Some(&light_layout), Some(&map_layout)],
        );
        let camera_layout = layout(
            "smoothie visibility",
            &[
                Some(&layouts.frame),
                Some(&layouts.gbuffer),
                Some(&light_layout),
                Some(&read_layout),
            ],
        );
        let smoothie_vertex = [Some(wgpu::VertexBufferLayout {
            array_stride: 16,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x4],
        })];
        let scene_vertex = [Some(VERTEX_LAYOUT)];
        let bits_target = [target(BITS_FORMAT)];
        let vis_target = [target(VISIBILITY_FORMAT)];
        let colour_target = [target(crate::frame::COLOR_FORMAT)];
        let min_target = [Some(MIN_TARGET)];
        let desc = |label, layout, vertex, buffers, depth_stencil, fragment, targets| {
            PipelineDesc {
                label,
                layout,
                module: &module,
                vertex,
                buffers,
                primitive: Default::default(),
                depth_stencil,
                fragment: Some(fragment),
                targets,
            }
            .build(gpu)
        };
        let depth = desc(
            "smoothie depth map",
            &depth_layout,
            "vs_light_depth",
            &scene_vertex,
            Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            "fs_light_depth",
            &bits_target,
        );
        let smoothie = desc(
            "smoothie buffer",
            &smoothie_layout,
            "vs_smoothie",
            &smoothie_vertex,
            None,
            "fs_smoothie",
            &min_target,
        );
        let visibility = desc(
            "smoothie visibility",
            &camera_layout,
            "vs_fullscreen",
            &[],
            None,
            "fs_visibility",
            &vis_target,
        );
        let debug = desc(
            "smoothie buffer view",
            &camera_layout,
            "vs_fullscreen",
            &[],
            None,
            "fs_debug",
            &colour_target,
        );
        Pipelines {
            light_layout,
            map_layout,
            read_layout,
            depth,
            smoothie,
            visibility,
            debug,
        }
    }
}

/// The map and the smoothie buffer (shared by the lights, drawn one after another), kept while
/// the size stays.
struct Targets {
    size: u32,
    bits: wgpu::TextureView,
    depth: wgpu::TextureView,
    buffer: wgpu::TextureView,
    map_group: wgpu::BindGroup,
    read_group: wgpu::BindGroup,
}

impl Targets {
    fn new(gpu: &Gpu, p: &Pipelines, size: u32) -> Targets {
        let texture = |label: &str, format, sampled: bool| {
            let mut usage = wgpu::TextureUsages::RENDER_ATTACHMENT;
            if sampled {
                usage |= wgpu::TextureUsages::TEXTURE_BINDING;
            }
            gpu.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: size,
                    height: size,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
            .create_view(&Default::default())
        };
        let bits = texture("smoothie depth map", BITS_FORMAT, true);
        let depth = texture("smoothie depth test", DEPTH_FORMAT, false);
        let buffer = texture("smoothie buffer", SMOOTHIE_FORMAT, true);
        let tv = wgpu::BindingResource::TextureView;
        let map_group = gpu.bind_group("smoothie map", &p.map_layout, &[tv(&bits)]);
        let read_group = gpu.bind_group(
            "smoothie map and buffer",
            &p.read_layout,
            &[tv(&bits), tv(&buffer)],
        );
        Targets {
            size,
            bits,
            depth,
            buffer,
            map_group,
            read_group,
        }
    }
}

/// The technique: its settings from [`SmoothiesParams`], pipelines, the per-light uniforms,
/// targets and smoothie geometry.
struct Smoothies {
    width: f32,
    linear: bool,
    map_size: u32,
    bias: f32,
    normal_offset: f32,
    debug: bool,
    p: Pipelines,
    params: UniformRing<SmoothieLightGpu>,
    light_group: wgpu::BindGroup,
    targets: Option<Targets>,
    /// The scene's adjacency, per scene generation.
    mesh: Option<(u64, AdjacencyMesh)>,
    /// Per light: the smoothies (xyz, α) and their vertex count.
    geometry: Vec<(Option<GrowBuffer>, u32)>,
    /// Per light: its light-space view-projection (for culling the depth pass).
    view_projs: Vec<glam::Mat4>,
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    let sp = SmoothiesParams::from_params(params)?;
    let map_size = sp.map_size;
    gpu.check_texture_size("smoothies map_size", map_size, map_size)?;
    let p = Pipelines::new(gpu, layouts);
    let params_ring = UniformRing::new(gpu, "smoothie lights", 1);
    let light_group = light_group(gpu, &p, &params_ring);
    Ok(Box::new(Smoothies {
        width: sp.width,
        linear: sp.falloff == SmoothiesFalloff::Linear,
        map_size,
        bias: sp.bias,
        normal_offset: sp.normal_offset,
        debug: sp.debug == SmoothiesDebug::Smoothies,
        p,
        params: params_ring,
        light_group,
        targets: None,
        mesh: None,
        geometry: Vec::new(),
        view_projs: Vec::new(),
    }))
}

fn light_group(gpu: &Gpu, p: &Pipelines, ring: &UniformRing<SmoothieLightGpu>) -> wgpu::BindGroup {
    gpu.bind_group("smoothie light", &p.light_layout, &[ring.binding()])
}

/// The union of the boxes of the objects that can shadow another ([`casters`]).
fn caster_box(light: &penumbra_scene::Light, mesh: &AdjacencyMesh) -> penumbra_scene::Aabb {
    let boxes: Vec<penumbra_scene::Aabb> = mesh.objects.iter().map(|o| o.bounds_ws).collect();
    let corners = casters(light, &boxes)
        .into_iter()
        .flat_map(|i| boxes[i].corners())
        .collect::<Vec<_>>();
    penumbra_scene::Aabb::from_points(corners)
}

/// The smoothies of one light: its silhouette edges (counter-clockwise as its centre sees
/// them) as quads `width` wide at the occluder, as (xyz, α) vertices, each cut where no
/// receiver up to the frustum's `far` depth could see its α' below 1 (α' ≥ α / (1 − b/far) for a
/// point light; α t / (tan θ (far − b)) for the sun, `tan_sun`): the same image for less fill.
pub fn smoothie_vertices(
    mesh: &AdjacencyMesh,
    source: LightSource,
    width: f32,
    (view, far, tan_sun): (glam::Mat4, f32, f32),
) -> Vec<[f32; 4]> {
    let edges = casting_edges(mesh, source, &mesh.one_sided_cast(source));
    let cut = |v: glam::Vec3| {
        let b = -view.transform_point3(v).z;
        if tan_sun > 0.0 {
            tan_sun * (far - b) / width
        } else {
            1.0 - b / far
        }
    };
    smoothies_cut(source, &edges, width, cut)
        .iter()
        .map(|v| v.position.extend(v.alpha).to_array())
        .collect()
}

impl Technique for Smoothies {
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        let gpu = ctx.gpu;
        if self
            .targets
            .as_ref()
            .is_none_or(|t| t.size != self.map_size)
        {
            self.targets = Some(Targets::new(gpu, &self.p, self.map_size));
        }
        if self
            .mesh
            .as_ref()
            .is_none_or(|(g, _)| *g != ctx.scene.generation)
        {
            self.mesh = Some((ctx.scene.generation, AdjacencyMesh::build(&ctx.scene.scene)));
        }
        let Some((_, mesh)) = &self.mesh else {
            return Ok(());
        };
        let corner = corner_rect((ctx.view.width, ctx.view.height), 2, 2);
        self.geometry.resize_with(ctx.lights.len(), || (None, 0));
        self.view_projs.clear();
        let mut uniforms = Vec::with_capacity(ctx.lights.len());
        for (l, light) in ctx.lights.iter().enumerate() {
            let f = fit_to_casters(light, &caster_box(light, mesh), &ctx.scene.bounds_ws);
            let source = LightSource::of(light);
            let (tan_sun, width) = match source {
                LightSource::Directional(_) => {
                    let t = light.angular_radius_deg.to_radians().tan();
                    (t, self.width * t * (f.far - f.near))
                }
                LightSource::Point(_) => (0.0, self.width * light.radius),
            };
            let verts = if width > 0.0 {
                ctx.profiler
                    .time_cpu(format!("light {l}: silhouettes + smoothies (cpu)"), || {
                        smoothie_vertices(mesh, source, width, (f.view, f.far, tan_sun))
                    })
            } else {
                Vec::new()
            };
            let g = &mut self.geometry[l];
            GrowBuffer::write(
                &mut g.0,
                gpu,
                "smoothies",
                wgpu::BufferUsages::VERTEX,
                &verts,
            );
            g.1 = verts.len() as u32;
            self.view_projs.push(f.view_proj());
            uniforms.push(SmoothieLightGpu {
                view_proj: f.view_proj().to_cols_array_2d(),
                view: f.view.to_cols_array_2d(),
                depth: [
                    f.near,
                    f.far,
                    if f.perspective { 1.0 } else { 0.0 },
                    self.map_size as f32,
                ],
                shape: [tan_sun, width, self.bias, self.normal_offset],
                falloff: [
                    if self.linear { 0.0 } else { 1.0 },
                    f.proj.y_axis.y,
                    super::map_family::emitter_size(light, true),
                    0.0,
                ],
                corner,
                light_ws: light.homogeneous_ws().to_array(),
            });
        }
        if self.params.write(gpu, &uniforms) {
            self.light_group = light_group(gpu, &self.p, &self.params);
        }
        Ok(())
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        let Some(t) = &self.targets else {
            return;
        };
        let prof = ctx.profiler;
        for (l, (buffer, count)) in self.geometry.iter().enumerate() {
            let offset = [self.params.offset(l)];
            let s = prof.begin(enc, format!("light {l}: depth map"));
            {
                let clear = wgpu::Color {
                    r: f32::INFINITY.to_bits() as f64,
                    g: 0.0,
                    b: 0.0,
                    a: 0.0,
                };
                let mut pass = crate::pass::depth_pass(
                    enc,
                    "smoothie depth map",
                    &t.depth,
                    &[colour_attachment(&t.bits, Some(clear))],
                );
                pass.set_pipeline(&self.p.depth);
                pass.set_bind_group(2, &self.light_group, &offset);
                ctx.scene.draw_visible(&mut pass, &self.view_projs[l]);
            }
            prof.end(enc, s);
            let s = prof.begin(enc, format!("light {l}: smoothie buffer"));
            {
                let mut pass =
                    colour_pass(enc, "smoothie buffer", &t.buffer, Some(wgpu::Color::WHITE));
                if let Some(b) = buffer
                    && *count > 0
                {
                    pass.set_pipeline(&self.p.smoothie);
                    pass.set_bind_group(2, &self.light_group, &offset);
                    pass.set_bind_group(3, &t.map_group, &[]);
                    pass.set_vertex_buffer(0, b.buffer.slice(..));
                    pass.draw(0..*count, 0..1);
                }
            }
            prof.end(enc, s);
            let s = prof.begin(enc, format!("light {l}: visibility"));
            {
                let colour = [colour_attachment(ctx.layer(l), None)];
                let mut pass = render_pass(enc, "smoothie visibility", &colour, None);
                pass.set_pipeline(&self.p.visibility);
                pass.set_bind_group(group::FRAME, ctx.bindings.frame, &[]);
                pass.set_bind_group(group::GBUFFER, ctx.bindings.gbuffer, &[]);
                pass.set_bind_group(2, &self.light_group, &offset);
                pass.set_bind_group(3, &t.read_group, &[]);
                pass.draw(0..3, 0..1);
            }
            prof.end(enc, s);
        }
    }

    fn overlay(
        &self,
        ctx: &FrameContext,
        enc: &mut wgpu::CommandEncoder,
        color: &wgpu::TextureView,
    ) {
        let Some(t) = self.targets.as_ref().filter(|_| self.debug) else {
            return;
        };
        if self.geometry.is_empty() {
            return;
        }
        // The last light's buffer is the one left in the target: show light 0 only when it is
        // the last; otherwise the last light's.
        let l = self.geometry.len() - 1;
        let size = (ctx.view.width, ctx.view.height);
        let rect = corner_rect(size, 2, 2);
        let mut pass = colour_pass(enc, "smoothie buffer view", color, None);
        set_corner_viewport(&mut pass, rect, size);
        pass.set_pipeline(&self.p.debug);
        pass.set_bind_group(group::FRAME, ctx.bindings.frame, &[]);
        pass.set_bind_group(group::GBUFFER, ctx.bindings.gbuffer, &[]);
        pass.set_bind_group(2, &self.light_group, &[self.params.offset(l)]);
        pass.set_bind_group(3, &t.read_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
