//! Ray-traced shadows and AO on the GPU (TECHNIQUES.md §7): the scene's BVH
//! ([`penumbra_reference::FlatBvh`], the same crate as the reference) uploaded to storage
//! buffers when the scene changes, in depth-first order with skip links ([`threaded`]), walked
//! by a compute shader (`shaders/ray_traced/bvh.wgsl`: shadow rays without a stack, nearest
//! hits near child first with a stack of [`BVH_STACK`] entries, Woop et al.'s watertight
//! triangle test)
//! from the G-buffer's surface points with the truth's geometric origins
//! (`shaders/common/facet.wgsl`, the reference's `geometric` module line for line: the point
//! snapped onto the facet drawn there, the facet's normal, Wächter & Binder's offset).
//!
//! A trace pass writes one estimate per pixel and layer into a storage buffer (the running
//! mean over frames with `accumulate` while nothing moves); a resolve pass writes the layers,
//! through a 5 × 5 edge-aware filter with `denoise = bilateral`. `ray-traced` writes the
//! lights' layers (`samples` = 1: one ray to the emitter's centre, scored against the hard
//! reference; more: stratified over the cone the emitter subtends, as the reference samples
//! it, scored against the area reference); `rtao` writes the ambient layer.
//!
//! `backend`: `compute` (this traversal), `ray-query` (hardware ray queries: refused where the
//! adapter lacks wgpu's experimental ray-query feature, as lavapipe and llvmpipe do), `auto`.

mod bvh;
pub mod hybrid;
pub mod rtao;

use bytemuck::{Pod, Zeroable};
use penumbra_reference::FlatBvh;

use crate::error::RenderError;
use crate::frame::{FrameContext, FrameLayouts, group};
use crate::gpu::Gpu;
use crate::params::{ParamSet, ParamSpec, Params};
use crate::pass::{
    bind_group_layout, compute_pipeline, pipeline_layout, storage_entry, uniform_entry,
};
use crate::shared::SharedStruct;
use crate::technique::{Reference, Scored, Technique, TechniqueInfo};

pub use bvh::{BVH_NODE_STRUCT, BvhNodeGpu, INNER, threaded};

/// Entries of the traversal's stack (`BVH_STACK` in `bvh.wgsl`): a BVH deeper than this is
/// refused when the scene loads, naming both numbers.
pub const BVH_STACK: u32 = 64;

const BVH: &str = include_str!("../../shaders/ray_traced/bvh.wgsl");
const SOURCE: &str = include_str!("../../shaders/ray_traced/ray_traced.wgsl");

pub(crate) fn source() -> String {
    crate::shaders::compose(&[
        crate::shaders::VIEW,
        crate::shaders::FRAME_GROUP,
        crate::shaders::GBUFFER_READ,
        &crate::shaders::facet(0, 2),
        crate::shaders::EMITTER,
        BVH,
        SOURCE,
    ])
}

pub(crate) fn shaders() -> Vec<(&'static str, String)> {
    vec![("ray traced", source())]
}

/// Matches `RayTraced` in `ray_traced.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct RayTracedGpu {
    /// width, height, samples, layers traced
    pub counts: [u32; 4],
    /// seed, frames accumulated before this one, denoise (0 none, 1 bilateral), mode (0 lights, 1 ao)
    pub frame: [u32; 4],
    /// ray origin offset, far distance, AO radius, falloff τ
    pub dist: [f32; 4],
    /// falloff kind, first layer written, 0, 0
    pub ao: [u32; 4],
    /// the angle one pixel spans (2 tan(fov / 2) / height), hybrid's grazing N·L, 0, 0
    pub pixel: [f32; 4],
}

/// [`RayTracedGpu`]'s layout, checked against `RayTraced` in `ray_traced.wgsl`.
pub const RAY_TRACED_STRUCT: SharedStruct =
    crate::shared::shared_struct!(RayTracedGpu as "RayTraced" { counts, frame, dist, ao, pixel });

crate::choice! {
    /// How the BVH is walked.
    pub enum Backend {
        /// Ray queries where present, else compute.
        Auto = "auto",
        /// A compute shader walks the BVH.
        Compute = "compute",
        /// Hardware ray queries.
        RayQuery = "ray-query",
    }
}

crate::choice! {
    /// The ray-traced layers' filter.
    pub enum Denoise {
        /// None.
        None = "none",
        /// A 5x5 edge-aware filter.
        Bilateral = "bilateral",
    }
}

crate::choice! {
    /// Whether still frames are averaged.
    pub enum Accumulate {
        /// Each frame alone.
        False = "false",
        /// Averaged while nothing moves.
        True = "true",
    }
}

/// The help of every `backend` parameter.
macro_rules! backend_help {
    () => {
        "compute: the BVH walked by a compute shader; ray-query: hardware ray queries (where the adapter has them); auto: ray queries where present, else compute"
    };
}
pub(crate) use backend_help;

crate::param_set! {
    /// What `ray-traced` and `rtao` share: the filter, the accumulation and the walk.
    pub struct RtShared {
        denoise: Denoise = "none", Choice, "bilateral: a 5x5 edge-aware filter (depth and normal guided) for low sample counts";
        accumulate: Accumulate = "false", Choice, "average the frames while the view, the scene and the lights stay still (new samples each frame)";
        backend: Backend = "auto", Choice, backend_help!();
    }
}

crate::param_set! {
    /// ray-traced's parameters.
    pub struct RayTracedParams {
        @base rt: RtShared {};
        samples: u32 = "1", Int(1, 4096), "rays per pixel and light: 1 to the emitter's centre (hard), more stratified over the emitter (soft)";
    }
}

/// Its declarations.
pub const PARAMS: &[ParamSpec] = RayTracedParams::SPECS;

/// What a trace takes from its technique's parameters.
#[derive(Clone, Copy, Debug)]
pub struct RtSettings {
    /// Rays per pixel and light (or ambient rays).
    pub samples: u32,
    /// `hybrid`: pixels below this N·L are traced too.
    pub grazing: f32,
    /// The bilateral filter.
    pub denoise: bool,
    /// Still frames averaged.
    pub accumulate: bool,
    /// How the BVH is walked.
    pub backend: Backend,
}

impl RtSettings {
    /// `samples` rays with `shared`'s filter, accumulation and walk.
    pub fn of(samples: u32, shared: &RtShared) -> RtSettings {
        RtSettings {
            samples,
            grazing: 0.0,
            denoise: shared.denoise == Denoise::Bilateral,
            accumulate: shared.accumulate == Accumulate::True,
            backend: shared.backend,
        }
    }
}

/// `ray-traced`'s registry entry: scored against the area reference, or the hard one at one
/// sample (`samples_choose_reference`).
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "ray-traced",
    description: "ray-traced shadows on the GPU: the scene's BVH walked by a compute shader from the G-buffer's points, one ray per light (hard) or samples stratified over the emitter (soft)",
    reference: Reference::Area,
    scored: Scored::Surfaces,
    samples_choose_reference: true,
    zone_note: None,
    params: PARAMS,
    create,
    shaders,
    structs: &[RAY_TRACED_STRUCT, BVH_NODE_STRUCT],
    views: &[],
};

/// The backend `backend` names, on this GPU: compute, or an error for ray queries where the
/// adapter has none (and, where it has them, until that path is built).
pub fn check_backend(gpu: &Gpu, technique: &str, backend: Backend) -> Result<(), RenderError> {
    let has = gpu
        .device
        .features()
        .contains(wgpu::Features::EXPERIMENTAL_RAY_QUERY);
    match (backend, has) {
        (Backend::RayQuery, false) => Err(RenderError::Input(format!(
            "{technique}: backend=ray-query needs hardware ray queries (wgpu feature EXPERIMENTAL_RAY_QUERY), which adapter \"{}\" lacks; use backend=compute or auto",
            gpu.summary.name
        ))),
        (Backend::RayQuery, true) => Err(RenderError::Input(format!(
            "{technique}: backend=ray-query is not built yet; use backend=compute or auto"
        ))),
        _ => Ok(()),
    }
}

/// What the trace is for.
#[derive(Clone, Copy, PartialEq)]
pub enum Mode {
    /// Each light's visibility layer, from rays towards (samples on) the light.
    Lights,
    /// The ambient layer: cosine-weighted obscurance rays within the scene's AO radius.
    Ambient,
    /// The lights' layers, a ray only where the class copied from a shadow-map technique's
    /// layers is neither 0 nor 1 (`hybrid`).
    Hybrid,
}

impl Mode {
    fn code(self) -> u32 {
        match self {
            Mode::Lights => 0,
            Mode::Ambient => 1,
            Mode::Hybrid => 2,
        }
    }
}

/// `hybrid`'s classes (the shadow-map technique's layers, copied) and the count of pixels it
/// traced, read back a frame later.
struct Classes {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    /// Traced pixels, surface pixels (atomic counters), and the buffer they are read through.
    counter: wgpu::Buffer,
    staging: wgpu::Buffer,
}

impl Classes {
    fn new(gpu: &Gpu, width: u32, height: u32, layers: u32) -> Classes {
        let texture = gpu.create_texture(&wgpu::TextureDescriptor {
            label: Some("hybrid classes"),
            size: wgpu::Extent3d {
                width: width.max(1),
                height: height.max(1),
                // wgpu's GL takes a one-layer array for a plain 2D texture.
                depth_or_array_layers: layers.max(2),
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: crate::frame::VISIBILITY_FORMAT,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        let counter = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("hybrid counter"),
            size: 8,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let staging = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("hybrid counter read-back"),
            size: 8,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Classes {
            texture,
            view,
            counter,
            staging,
        }
    }
}

/// The machinery `ray-traced` and `rtao` share: the BVH on the GPU, the estimates, the passes.
pub struct RtCore {
    mode: Mode,
    samples: u32,
    /// `hybrid`: pixels facing the light at an N·L below this are traced too.
    grazing: f32,
    denoise: bool,
    accumulate: bool,
    layout: wgpu::BindGroupLayout,
    trace: wgpu::ComputePipeline,
    resolve: wgpu::ComputePipeline,
    uniform: wgpu::Buffer,
    /// The scene generation the BVH is for, its buffers and its ray extents.
    bvh: Option<(u64, wgpu::Buffer, wgpu::Buffer, f32)>,
    /// The estimates buffer, its length in values, and the group over it and the BVH.
    estimates: Option<(wgpu::Buffer, u64, wgpu::BindGroup)>,
    /// A hash of what the accumulated frames saw, and how many there are.
    still: Option<(u64, u32)>,
    notes: Vec<String>,
    /// The classes `hybrid` reads (a 1 x 1 stand-in otherwise).
    classes: Classes,
    /// Whether a frame recorded the counter since it was last read, and the share of the
    /// surface pixels it traced (%).
    counted: std::cell::Cell<bool>,
    traced_pct: Option<f64>,
}

impl RtCore {
    /// The pipelines and uniform for `mode`; an error naming `technique` where the backend is
    /// missing or the adapter cannot write the layers from compute (no `Rgba16Float` storage).
    pub fn new(
        gpu: &Gpu,
        layouts: &FrameLayouts,
        settings: RtSettings,
        mode: Mode,
        technique: &str,
    ) -> Result<RtCore, RenderError> {
        check_backend(gpu, technique, settings.backend)?;
        let storage = layouts.layer_storage(gpu, technique)?;
        let c = wgpu::ShaderStages::COMPUTE;
        let layout = bind_group_layout(
            gpu,
            "ray traced",
            &[
                uniform_entry::<RayTracedGpu>(0, c),
                storage_entry::<BvhNodeGpu>(1, c, true),
                storage_entry::<[[f32; 4]; 3]>(2, c, true),
                storage_entry::<f32>(3, c, false),
                crate::pass::texture_entry(
                    4,
                    wgpu::TextureSampleType::Float { filterable: false },
                    wgpu::TextureViewDimension::D2Array,
                ),
                storage_entry::<[u32; 2]>(5, c, false),
            ],
        );
        let pl = pipeline_layout(
            gpu,
            "ray traced",
            &[
                Some(&layouts.frame),
                Some(&layouts.gbuffer),
                Some(&layout),
                Some(storage),
            ],
        );
        let module = gpu.shader("ray traced", &source());
        let own = mode != Mode::Hybrid;
        Ok(RtCore {
            mode,
            samples: if own { settings.samples } else { 1 },
            grazing: if own { 0.0 } else { settings.grazing },
            denoise: own && settings.denoise,
            accumulate: own && settings.accumulate,
            trace: compute_pipeline(gpu, &pl, &module, "trace_pass"),
            resolve: compute_pipeline(gpu, &pl, &module, "resolve_pass"),
            uniform: gpu.create_buffer(&wgpu::BufferDescriptor {
                label: Some("ray traced"),
                size: size_of::<RayTracedGpu>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            layout,
            bvh: None,
            estimates: None,
            still: None,
            notes: Vec::new(),
            classes: Classes::new(gpu, 1, 1, 1),
            counted: std::cell::Cell::new(false),
            traced_pct: None,
        })
    }

    /// `hybrid`: the share of the surface pixels the last counted frame traced (%).
    pub fn traced_pct(&self) -> Option<f64> {
        self.traced_pct
    }

    /// Reads the counter of the last frame that recorded it (it has been submitted since:
    /// this waits for it).
    fn read_counter(&mut self, gpu: &Gpu) -> Result<(), RenderError> {
        if !self.counted.replace(false) {
            return Ok(());
        }
        let mut counts = [0u32; 2];
        gpu.map_read_all(&[&self.classes.staging], |_, bytes| {
            counts.copy_from_slice(bytemuck::cast_slice(&bytes[..8]));
        })?;
        self.traced_pct = Some(100.0 * counts[0] as f64 / counts[1].max(1) as f64);
        Ok(())
    }

    /// Builds and uploads the BVH when the scene changed; refuses one deeper than the stack.
    fn upload_bvh(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        let generation = ctx.scene.generation;
        if self.bvh.as_ref().is_some_and(|b| b.0 == generation) {
            return Ok(());
        }
        let start = std::time::Instant::now();
        let triangles = ctx.scene.scene.triangles_ws();
        let flat = FlatBvh::new_slow(&triangles);
        if flat.depth > BVH_STACK {
            return Err(RenderError::Input(format!(
                "scene {}: its BVH is {} levels deep, past the GPU traversal's stack of {BVH_STACK}",
                ctx.scene.scene.name, flat.depth
            )));
        }
        // An empty scene gets one empty leaf no ray enters.
        let nodes: Vec<BvhNodeGpu> = if flat.nodes.is_empty() {
            vec![BvhNodeGpu {
                min: [1e30; 3],
                count: 0,
                max: [-1e30; 3],
                first: 0,
            }]
        } else {
            threaded(&flat.nodes)
        };
        let tris = if flat.triangles.is_empty() {
            vec![[[0.0f32; 4]; 3]]
        } else {
            flat.triangles.clone()
        };
        let usage = wgpu::BufferUsages::STORAGE;
        let node_buf = ctx
            .gpu
            .create_buffer_init("bvh nodes", bytemuck::cast_slice(&nodes), usage);
        let tri_buf =
            ctx.gpu
                .create_buffer_init("bvh triangles", bytemuck::cast_slice(&tris), usage);
        self.notes = vec![format!(
            "{}: BVH of {} triangles, {} nodes, depth {} (stack {BVH_STACK}), built in {:.0} ms",
            match self.mode {
                Mode::Lights => "ray-traced",
                Mode::Ambient => "rtao",
                Mode::Hybrid => "hybrid",
            },
            triangles.len(),
            flat.nodes.len(),
            flat.depth,
            start.elapsed().as_secs_f64() * 1e3
        )];
        self.bvh = Some((generation, node_buf, tri_buf, flat.far));
        self.estimates = None;
        Ok(())
    }

    /// A hash of the frame's view, lights and scene: accumulation restarts when it changes.
    fn still_key(ctx: &FrameContext) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        let c = ctx.camera;
        (ctx.scene.generation, ctx.view.width, ctx.view.height).hash(&mut h);
        let mut put = |v: &[f32]| v.iter().for_each(|x| x.to_bits().hash(&mut h));
        put(&c.position_ws.to_array());
        put(&c.target_ws.to_array());
        put(&[c.fov_y_deg]);
        for l in ctx.lights {
            put(&l.position_ws.to_array());
            put(&l.direction_ws.to_array());
            put(&[l.radius, l.angular_radius_deg]);
        }
        h.finish()
    }

    /// The frame's uniform and buffers: the BVH (re)built when the scene changed, the
    /// estimates sized to the image, accumulation restarted when the view, lights or scene
    /// moved. An error where the BVH is deeper than the traversal's stack, or reading back
    /// `hybrid`'s counter failed.
    pub fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        self.read_counter(ctx.gpu)?;
        self.upload_bvh(ctx)?;
        let Some((_, nodes, tris, far)) = &self.bvh else {
            return Ok(());
        };
        let (w, h) = (ctx.view.width, ctx.view.height);
        let layers = match self.mode {
            Mode::Lights | Mode::Hybrid => ctx.lights.len() as u32,
            Mode::Ambient => 1,
        };
        // The estimates, then (for the filter) the penumbra widths.
        let len = (2 * w as u64 * h as u64 * layers.max(1) as u64).max(1);
        if self.estimates.as_ref().is_none_or(|e| e.1 != len) {
            let buf = ctx.gpu.create_buffer(&wgpu::BufferDescriptor {
                label: Some("ray traced estimates"),
                size: len * 4,
                usage: wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            });
            if self.mode == Mode::Hybrid {
                self.classes = Classes::new(ctx.gpu, w, h, layers);
            }
            let group = ctx.gpu.bind_group(
                "ray traced",
                &self.layout,
                &[
                    self.uniform.as_entire_binding(),
                    nodes.as_entire_binding(),
                    tris.as_entire_binding(),
                    buf.as_entire_binding(),
                    wgpu::BindingResource::TextureView(&self.classes.view),
                    self.classes.counter.as_entire_binding(),
                ],
            );
            self.estimates = Some((buf, len, group));
            self.still = None;
        }
        let key = Self::still_key(ctx);
        let frames = match self.still {
            Some((k, n)) if self.accumulate && k == key => n + 1,
            _ => 0,
        };
        self.still = Some((key, frames));
        let scene = &ctx.scene.scene;
        let radius = scene.ao_radius();
        // The same falloff codes as GTAO's shader.
        let (kind, tau) = super::gtao::falloff_code(scene.ao_falloff(), radius);
        let u = RayTracedGpu {
            counts: [w, h, self.samples, layers],
            frame: [0x9E37_79B9, frames, self.denoise as u32, self.mode.code()],
            dist: [0.0, *far, radius, tau],
            pixel: [ctx.pixel_angle(), self.grazing, 0.0, 0.0],
            ao: [
                kind as u32,
                if self.mode == Mode::Ambient {
                    ctx.lights.len() as u32
                } else {
                    0
                },
                0,
                0,
            ],
        };
        ctx.gpu
            .queue
            .write_buffer(&self.uniform, 0, bytemuck::bytes_of(&u));
        Ok(())
    }

    /// The trace and resolve compute passes (timed as `label: rays`, `label: resolve`), with
    /// `hybrid`'s classes copied in before and its counter copied out for read-back after;
    /// nothing before a prepare.
    pub fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder, label: &str) {
        let (Some((_, _, own)), Some(storage)) = (&self.estimates, ctx.targets.storage) else {
            return;
        };
        let prof = ctx.profiler;
        let (w, h) = (ctx.view.width, ctx.view.height);
        let groups = (w.div_ceil(8), h.div_ceil(8));
        let hybrid = self.mode == Mode::Hybrid && !ctx.lights.is_empty();
        if hybrid {
            // The shadow-map technique's layers become the classes; the counter starts at 0.
            enc.copy_texture_to_texture(
                ctx.targets.texture.as_image_copy(),
                self.classes.texture.as_image_copy(),
                wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: ctx.lights.len() as u32,
                },
            );
            enc.clear_buffer(&self.classes.counter, 0, None);
        }
        for (pipeline, stage) in [(&self.trace, "rays"), (&self.resolve, "resolve")] {
            let s = prof.begin(enc, format!("{label}: {stage}"));
            {
                let mut pass = enc.begin_compute_pass(&Default::default());
                pass.set_pipeline(pipeline);
                pass.set_bind_group(group::FRAME, ctx.bindings.frame, &[]);
                pass.set_bind_group(group::GBUFFER, ctx.bindings.gbuffer, &[]);
                pass.set_bind_group(2, own, &[]);
                pass.set_bind_group(3, storage, &[]);
                pass.dispatch_workgroups(groups.0, groups.1, 1);
            }
            prof.end(enc, s);
        }
        if hybrid {
            enc.copy_buffer_to_buffer(&self.classes.counter, 0, &self.classes.staging, 0, 8);
            self.counted.set(true);
        }
    }

    /// What `--verbose` says: the last BVH built (triangles, nodes, depth, build time).
    pub fn notes(&self) -> Vec<String> {
        self.notes.clone()
    }
}

/// `ray-traced`: the shared core tracing the lights' layers.
pub struct RayTraced {
    core: RtCore,
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    let p = RayTracedParams::from_params(params)?;
    let settings = RtSettings::of(p.samples, &p.rt);
    Ok(Box::new(RayTraced {
        core: RtCore::new(gpu, layouts, settings, Mode::Lights, INFO.name)?,
    }))
}

impl Technique for RayTraced {
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        self.core.prepare(ctx)
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        self.core.record(ctx, enc, "ray-traced");
    }

    fn notes(&self) -> Vec<String> {
        self.core.notes()
    }
}
