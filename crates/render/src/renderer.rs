//! The forward renderer. A frame is three steps:
//!
//! 1. **G-buffer / depth pre-pass** (camera): depth-stencil, exact world position and normal.
//! 2. **Visibility** (the active technique): one layer per light and the ambient layer, 1 = lit.
//! 3. **Lighting** (camera, depth test `Equal` against step 1): Lambert + Blinn-Phong per light
//!    times its visibility, plus ambient times the ambient layer.
//!
//! The frame's targets, uniforms and bind groups are kept while the image size and the light
//! count stay the same; the camera is the [`View`]'s, so moving it rebuilds nothing. What is
//! read back is the [`FrameRequest`]'s choice: a real-time loop reads nothing.

mod from_depth;
mod targets;

use std::time::Instant;

use glam::{Vec3, Vec4};

use crate::error::RenderError;
use crate::frame::{
    BACKGROUND, COLOR_FORMAT, FrameBindings, FrameContext, FrameLayouts, GBUFFER_FORMAT, View,
    ViewInfo, VisibilityTargets,
};
use crate::gpu::{Gpu, Readback};
use crate::pass::{
    PipelineDesc, bind_group_layout, colour_attachment, colour_pass, pipeline_layout, render_pass,
    storage_entry, storage_texture_entry, target, texture_entry, uniform_entry,
};
use crate::profiler::{Profiler, StageTime};
use crate::scene_gpu::{SceneGpu, VERTEX_LAYOUT, Vertex};
use crate::technique::Technique;
use crate::uniforms::{LightGpu, ViewUniform};

use targets::Targets;

pub use from_depth::{DepthSource, FROM_DEPTH_STRUCT, FromDepthGpu, from_depth_source};

/// What a frame reads back to the CPU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Read {
    /// Nothing: a real-time frame.
    Nothing,
    /// The lights' visibility layers only; the lighting pass is skipped.
    Visibility,
    /// The G-buffer (positions, normals, object ids) and the lights' layers; no lighting pass.
    Surfaces,
    /// The lit image, the G-buffer, the lights' layers and the ambient layer.
    Everything,
    /// What scoring a frame needs: the lit image, the lights' layers and the ambient layer,
    /// not the G-buffer (the caller has it: the same view's).
    Scored,
}

impl Read {
    /// Whether the frame draws the lit image (frames that read only the layers or the
    /// surfaces need none).
    pub fn shades(self) -> bool {
        matches!(self, Read::Nothing | Read::Everything | Read::Scored)
    }

    /// Whether the G-buffer (positions, normals, ids) is read back.
    pub fn surfaces(self) -> bool {
        matches!(self, Read::Surfaces | Read::Everything)
    }

    /// Whether the lit image and the ambient layer are read back.
    pub fn image(self) -> bool {
        matches!(self, Read::Everything | Read::Scored)
    }
}

/// What the caller wants from a frame besides the drawing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameRequest {
    /// What is read back to the CPU (and whether the lit image is drawn at all).
    pub read: Read,
    /// Wait for the GPU and read the profiler's timestamps (`gpu_ms`, `stages`).
    pub timings: bool,
    /// Keep the last frame's G-buffer (and its surface points) when the camera, the scene and
    /// the image size are unchanged: frames that only vary the technique (tuning, a viewer
    /// with a still camera) skip the pre-pass. Off, every frame draws it.
    pub reuse_gbuffer: bool,
}

impl FrameRequest {
    /// A real-time frame: submitted, not waited for, nothing read back.
    pub const REALTIME: FrameRequest = FrameRequest {
        read: Read::Nothing,
        timings: false,
        reuse_gbuffer: false,
    };
    /// A timed frame without read-back.
    pub const TIMED: FrameRequest = FrameRequest {
        read: Read::Nothing,
        timings: true,
        reuse_gbuffer: false,
    };
    /// Everything read back, with timings.
    pub const EVERYTHING: FrameRequest = FrameRequest {
        read: Read::Everything,
        timings: true,
        reuse_gbuffer: false,
    };

    /// Only `read` read back, untimed, the G-buffer reused where it can be.
    pub const fn reading(read: Read) -> FrameRequest {
        FrameRequest {
            read,
            timings: false,
            reuse_gbuffer: true,
        }
    }
}

/// What a frame produced, on the CPU. Row 0 is the top of the image. Fields the request did
/// not read back are empty.
pub struct FrameOutput {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// How many lights the frame shadowed (the values per pixel of `visibility`).
    pub lights: usize,
    /// sRGB-encoded RGBA8.
    pub color: Vec<u8>,
    /// World-space position per pixel, NaN where no surface.
    pub position: Vec<[f32; 3]>,
    /// Unit world-space normal (facing the camera), NaN where no surface.
    pub normal: Vec<[f32; 3]>,
    /// Per pixel, the index of the scene object seen there, or [`NO_OBJECT`].
    pub object_id: Vec<u32>,
    /// Per pixel, the index of the triangle drawn there in `Scene::triangles_ws()` (the
    /// G-buffer's primitive index), or [`NO_TRIANGLE`].
    pub triangle: Vec<u32>,
    /// Visibility in [0, 1], `lights` values per pixel (pixel-major).
    pub visibility: Vec<f32>,
    /// The ambient layer in [0, 1], one value per pixel.
    pub ambient: Vec<f32>,
    /// Wall-clock time from the start of the frame until its GPU work finished (timings or
    /// read-back requested; read-back included), or until it was submitted, in ms.
    pub wall_ms: f64,
    /// GPU time of the technique's passes (timestamps), where the adapter has them.
    pub gpu_ms: Option<f64>,
    /// GPU time of the whole frame, first pass to last.
    pub frame_gpu_ms: Option<f64>,
    /// Every timed scope of the frame: the renderer's and the technique's own.
    pub stages: Vec<StageTime>,
    /// What the technique reports for `--verbose` (a bake's time and size).
    pub notes: Vec<String>,
    /// Figures of the technique's own for the JSON (`Technique::measures`).
    pub measures: Vec<(&'static str, f64)>,
}

/// `object_id` of a pixel no surface covers.
pub const NO_OBJECT: u32 = u32::MAX;
pub use penumbra_reference::NO_TRIANGLE;

impl FrameOutput {
    /// Whether a surface covers pixel `i` (row-major from the top); needs the G-buffer read.
    pub fn is_surface(&self, i: usize) -> bool {
        !self.position[i][0].is_nan()
    }
}

/// The technique of a frame: run in full, or only reading the maps it drew for another view.
enum Run<'a> {
    Own(&'a mut dyn Technique),
    Shared(&'a dyn Technique),
}

impl Run<'_> {
    /// Prepares and records the technique (or only its visibility passes, over maps it drew
    /// for another view) in a "technique" scope.
    fn run(
        &mut self,
        ctx: &FrameContext,
        enc: &mut wgpu::CommandEncoder,
    ) -> Result<(), RenderError> {
        let s = match self {
            Run::Own(t) => {
                t.prepare(ctx)?;
                ctx.gpu.check("preparing the technique")?;
                let s = ctx.profiler.begin(enc, "technique");
                t.record(ctx, enc);
                s
            }
            Run::Shared(t) => {
                let s = ctx.profiler.begin(enc, "technique");
                t.record_visibility(ctx, enc);
                s
            }
        };
        ctx.profiler.end(enc, s);
        Ok(())
    }

    fn get(&self) -> &dyn Technique {
        match self {
            Run::Own(t) => &**t,
            Run::Shared(t) => *t,
        }
    }
}

/// What the G-buffer in the targets was drawn from.
#[derive(Clone, Debug, PartialEq)]
struct GBufferKey {
    generation: u64,
    camera: penumbra_scene::Camera,
    size: (u32, u32),
}

/// Per-scene bindings: the frame's uniforms with the scene's lights, its geometry for compute.
struct SceneBindings {
    generation: u64,
    frame: wgpu::BindGroup,
    geometry: wgpu::BindGroup,
}

/// Draws frames of a [`SceneGpu`] with a [`Technique`]: the G-buffer (or surfaces from the
/// caller's depth, [`Renderer::use_depth`]), the technique's passes, the lighting, and the
/// read-back a [`FrameRequest`] asks for. Keeps its targets while the size and light count do.
pub struct Renderer {
    /// The layouts of the frame's bind groups: build techniques against these.
    pub layouts: FrameLayouts,
    gbuffer_pipeline: wgpu::RenderPipeline,
    lighting_pipeline: wgpu::RenderPipeline,
    view_buffer: wgpu::Buffer,
    targets: Option<Targets>,
    bindings: Option<SceneBindings>,
    profiler: Profiler,
    /// What the targets' G-buffer shows, and its surface points once read.
    gbuffer_of: Option<GBufferKey>,
    points: Option<SurfacePoints>,
    /// Surfaces from another renderer's depth (`use_depth`) instead of the G-buffer pass.
    from_depth: Option<from_depth::FromDepth>,
}

/// The renderer's own WGSL modules (validated with every technique's by the unit tests).
pub fn shaders() -> Vec<(&'static str, String)> {
    vec![
        (
            "gbuffer",
            crate::shaders::compose(&[
                "enable primitive_index;",
                &crate::shaders::scene_pass(include_str!("shaders/gbuffer.wgsl")),
            ]),
        ),
        (
            "lighting",
            crate::shaders::scene_pass(include_str!("shaders/lighting.wgsl")),
        ),
    ]
}

fn frame_layouts(gpu: &Gpu) -> FrameLayouts {
    let all =
        wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE;
    let frame = bind_group_layout(
        gpu,
        "frame",
        &[
            uniform_entry::<ViewUniform>(0, all),
            storage_entry::<LightGpu>(1, all, true),
            // The scene's facet planes (`shaders::facet(0, 2)`).
            storage_entry::<[f32; 4]>(2, all, true),
        ],
    );
    let uint = wgpu::TextureSampleType::Uint;
    let d2 = wgpu::TextureViewDimension::D2;
    let gbuffer = bind_group_layout(
        gpu,
        "gbuffer",
        &[texture_entry(0, uint, d2), texture_entry(1, uint, d2)],
    );
    // Bound as an unfilterable float texture (WebGPU allows it for depth formats): naga's
    // GLSL turns a `texture_depth_2d` into a shadow sampler, which has no plain read.
    let visibility = bind_group_layout(
        gpu,
        "visibility",
        &[texture_entry(
            0,
            wgpu::TextureSampleType::Float { filterable: false },
            wgpu::TextureViewDimension::D2Array,
        )],
    );
    let depth = bind_group_layout(
        gpu,
        "scene depth",
        &[texture_entry(
            0,
            wgpu::TextureSampleType::Float { filterable: false },
            d2,
        )],
    );
    let visibility_storage = gpu.storage_visibility.then(|| {
        bind_group_layout(
            gpu,
            "visibility storage",
            &[storage_texture_entry(
                0,
                crate::frame::VISIBILITY_FORMAT,
                wgpu::TextureViewDimension::D2Array,
            )],
        )
    });
    let cs = wgpu::ShaderStages::COMPUTE;
    let scene_geometry = bind_group_layout(
        gpu,
        "scene geometry",
        &[
            storage_entry::<Vertex>(0, cs, true),
            storage_entry::<u32>(1, cs, true),
        ],
    );
    FrameLayouts {
        frame,
        gbuffer,
        depth,
        visibility,
        visibility_storage,
        scene_geometry,
    }
}

impl Renderer {
    /// The renderer's layouts and pipelines on `gpu`; targets are made by the first frame.
    pub fn new(gpu: &Gpu) -> Renderer {
        let layouts = frame_layouts(gpu);
        let vis_layout = &layouts.visibility;
        let [gbuffer_src, lighting_src] = [0, 1].map(|i| shaders()[i].1.clone());
        let gb_mod = gpu.shader("gbuffer", &gbuffer_src);
        let gb_layout = pipeline_layout(gpu, "gbuffer", &[Some(&layouts.frame)]);
        let gbuffer_pipeline = PipelineDesc {
            label: "gbuffer",
            layout: &gb_layout,
            module: &gb_mod,
            vertex: "vs_scene",
            buffers: &[Some(VERTEX_LAYOUT)],
            primitive: wgpu::PrimitiveState::default(), // two-sided: no culling
            depth_stencil: Some(wgpu::DepthStencilState {
                format: gpu.depth_stencil_format,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            fragment: Some("fs_gbuffer"),
            targets: &[target(GBUFFER_FORMAT), target(GBUFFER_FORMAT)],
        }
        .build(gpu);
        let li_mod = gpu.shader("lighting", &lighting_src);
        let li_layout = pipeline_layout(gpu, "lighting", &[Some(&layouts.frame), Some(vis_layout)]);
        let lighting_pipeline = PipelineDesc {
            label: "lighting",
            layout: &li_layout,
            module: &li_mod,
            vertex: "vs_scene",
            buffers: &[Some(VERTEX_LAYOUT)],
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: gpu.depth_stencil_format,
                depth_write_enabled: Some(false),
                // Same vertex shader as the pre-pass: identical depths, so only the visible
                // surface is shaded, once.
                depth_compare: Some(wgpu::CompareFunction::Equal),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            fragment: Some("fs_lighting"),
            targets: &[target(COLOR_FORMAT)],
        }
        .build(gpu);
        let view_buffer = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("view"),
            size: size_of::<ViewUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Renderer {
            layouts,
            gbuffer_pipeline,
            lighting_pipeline,
            view_buffer,
            targets: None,
            bindings: None,
            profiler: Profiler::new(gpu),
            gbuffer_of: None,
            points: None,
            from_depth: None,
        }
    }

    /// The last frame's lit image and its visibility layers (one per light, then the ambient
    /// layer) on the GPU, for a viewer to draw or copy without a read-back; None before the
    /// first frame. Remade when the image size or the light count changes.
    pub fn frame_textures(&self) -> Option<(&wgpu::Texture, &wgpu::Texture)> {
        self.targets.as_ref().map(|t| (&t.color, &t.visibility))
    }

    /// The frame's uniforms and the scene's bindings, made again only for a new scene.
    fn prepare_frame(&mut self, gpu: &Gpu, scene: &SceneGpu, view: &View, info: &ViewInfo) {
        let view_proj = info.proj * info.view;
        let (w, h) = (view.width as f32, view.height as f32);
        let u = ViewUniform {
            view_proj,
            inv_view_proj: view_proj.inverse(),
            camera_ws: view.camera.position_ws.extend(1.0),
            viewport: Vec4::new(w, h, 1.0 / w, 1.0 / h),
            ambient: scene.scene.ambient,
            light_count: scene.light_count() as u32,
            _pad0: 0,
            _pad1: 0,
        };
        gpu.queue
            .write_buffer(&self.view_buffer, 0, bytemuck::bytes_of(&u));
        if self
            .bindings
            .as_ref()
            .is_none_or(|b| b.generation != scene.generation)
        {
            let frame = gpu.bind_group(
                "frame",
                &self.layouts.frame,
                &[
                    self.view_buffer.as_entire_binding(),
                    scene.lights.as_entire_binding(),
                    scene.facets.as_entire_binding(),
                ],
            );
            self.bindings = Some(SceneBindings {
                generation: scene.generation,
                frame,
                geometry: scene.geometry_bind_group(gpu, &self.layouts.scene_geometry),
            });
        }
        let lights = scene.light_count();
        let fits = self
            .targets
            .as_ref()
            .is_some_and(|t| t.fits(view.width, view.height, lights));
        if !fits {
            self.gbuffer_of = None;
            self.targets = Some(Targets::new(
                gpu,
                &self.layouts,
                view.width,
                view.height,
                lights,
            ));
        }
    }

    /// Renders one frame of `scene` seen through `view` with `technique`, reading back what
    /// `request` asks for.
    pub fn render(
        &mut self,
        gpu: &Gpu,
        scene: &SceneGpu,
        view: &View,
        technique: &mut dyn Technique,
        request: &FrameRequest,
    ) -> Result<FrameOutput, RenderError> {
        self.submit(gpu, scene, view, technique, request)?
            .finish(gpu)
    }

    /// Records and submits a frame without waiting for it: [`PendingFrame::finish`] waits and
    /// reads back. Two renderers can have a frame each in flight (the CPU reads one while the
    /// GPU draws the other).
    pub fn submit(
        &mut self,
        gpu: &Gpu,
        scene: &SceneGpu,
        view: &View,
        technique: &mut dyn Technique,
        request: &FrameRequest,
    ) -> Result<PendingFrame<'_>, RenderError> {
        self.frame(gpu, scene, view, Run::Own(technique), request)
    }

    /// A frame of `view` whose visibility reads the maps `technique` drew in its last frame
    /// (of another view, through another renderer): its own G-buffer, the technique's
    /// visibility passes only ([`Technique::record_visibility`]), no `prepare`. None where the
    /// technique cannot share its maps ([`Technique::shares_maps`]).
    pub fn render_with_maps_of(
        &mut self,
        gpu: &Gpu,
        scene: &SceneGpu,
        view: &View,
        technique: &dyn Technique,
        request: &FrameRequest,
    ) -> Result<Option<FrameOutput>, RenderError> {
        self.submit_with_maps_of(gpu, scene, view, technique, request)?
            .map(|p| p.finish(gpu))
            .transpose()
    }

    /// [`Renderer::render_with_maps_of`], submitted without waiting (see [`Renderer::submit`]).
    pub fn submit_with_maps_of(
        &mut self,
        gpu: &Gpu,
        scene: &SceneGpu,
        view: &View,
        technique: &dyn Technique,
        request: &FrameRequest,
    ) -> Result<Option<PendingFrame<'_>>, RenderError> {
        if !technique.shares_maps() {
            return Ok(None);
        }
        self.frame(gpu, scene, view, Run::Shared(technique), request)
            .map(Some)
    }

    /// This frame's surfaces (the G-buffer drawn again unless the last frame's is this view's
    /// and the request lets it be kept; always from another renderer's depth), and the surface
    /// points when the technique wants them. Returns the G-buffer's key.
    #[allow(clippy::too_many_arguments)]
    fn draw_surfaces(
        &mut self,
        gpu: &Gpu,
        enc: &mut wgpu::CommandEncoder,
        scene: &SceneGpu,
        view: &View,
        info: &ViewInfo,
        request: &FrameRequest,
        wants_points: bool,
    ) -> Result<GBufferKey, RenderError> {
        let (Some(t), Some(b)) = (&self.targets, &self.bindings) else {
            unreachable!("prepare_frame makes both");
        };
        let key = GBufferKey {
            generation: scene.generation,
            camera: view.camera.clone(),
            size: (view.width, view.height),
        };
        // Another renderer's depth changes without penumbra's camera moving: every frame.
        if self.from_depth.is_some()
            || !(request.reuse_gbuffer && self.gbuffer_of.as_ref() == Some(&key))
        {
            // Claimed again only once this frame is submitted: a frame that fails on the way
            // leaves no G-buffer for a later frame to take as this camera's.
            self.gbuffer_of = None;
            self.points = None;
            let surfaces = Surfaces {
                t,
                b,
                scene,
                view,
                info,
            };
            let fd = self.from_depth.as_ref();
            surfaces.draw(gpu, enc, &self.profiler, fd, &self.gbuffer_pipeline);
        }
        // Techniques that fit themselves to what the camera sees (sample-distribution
        // cascades) get the G-buffer's surface points before they prepare.
        if wants_points && self.points.is_none() {
            let pixels = t.surface_points(gpu, enc)?;
            let surfaces = pixels.iter().copied().filter(|p| p.is_finite()).collect();
            self.points = Some(SurfacePoints { pixels, surfaces });
        }
        Ok(key)
    }

    fn frame(
        &mut self,
        gpu: &Gpu,
        scene: &SceneGpu,
        view: &View,
        mut technique: Run,
        request: &FrameRequest,
    ) -> Result<PendingFrame<'_>, RenderError> {
        gpu.check_texture_size("image", view.width, view.height)?;
        let start = Instant::now();
        let info = view.info(&scene.bounds_ws);
        self.prepare_frame(gpu, scene, view, &info);
        self.profiler.start_frame();
        let mut enc = gpu.device.create_command_encoder(&Default::default());
        let frame_scope = self.profiler.begin(&mut enc, "frame");
        let wants_points = matches!(&technique, Run::Own(t) if t.wants_surface_points());
        let key = self.draw_surfaces(gpu, &mut enc, scene, view, &info, request, wants_points)?;
        let (Some(t), Some(b)) = (&self.targets, &self.bindings) else {
            unreachable!("prepare_frame makes both");
        };
        let profiler = &self.profiler;
        let points = self.points.as_ref().filter(|_| wants_points);
        let surface_points = points.map(|p| p.surfaces.as_slice());
        let surface_pixels = points.map(|p| p.pixels.as_slice());
        let lights = scene.light_count();
        // Every layer starts at 1; the ambient layer only where the frame uses it (lighting or
        // its read-back): frames of the lights' layers alone leave it as it is.
        let uses_ambient = request.read.shades() || request.read.image();
        let cleared = if uses_ambient { lights + 1 } else { lights };
        // The clears go in a submission of their own, before the frame's. On llvmpipe (GL) a
        // pass that loads a layer right after a clear-only pass of it lost some of its tiles
        // to the clear in about one frame in ten (shadow-volumes' `extrusion=cpu` stencil
        // passes: the lower part of the image unshadowed; gone with LP_NUM_THREADS=0, or with
        // any flush between the two, as the GPU extrusion's compute barrier was).
        let mut clears = gpu.device.create_command_encoder(&Default::default());
        for v in &t.layer_views[..cleared] {
            colour_pass(&mut clears, "clear visibility", v, Some(wgpu::Color::WHITE));
        }
        gpu.queue.submit([clears.finish()]);
        let ctx = FrameContext {
            gpu,
            scene,
            lights: &scene.scene.lights,
            light_layers: None,
            accumulate: false,
            view: info,
            camera: &view.camera,
            shadow_camera: view.fit_camera.as_ref().unwrap_or(&view.camera),
            layouts: &self.layouts,
            bindings: FrameBindings {
                frame: &b.frame,
                gbuffer: &t.gbuffer_bg,
                depth: &t.depth_bg,
                scene_geometry: &b.geometry,
            },
            depth_stencil: &t.depth_view,
            targets: VisibilityTargets {
                layers: &t.layer_views[..lights],
                ambient: &t.layer_views[lights],
                texture: &t.visibility,
                storage: t.storage_bg.as_ref(),
                sampled: &t.vis_bg,
            },
            surface_points,
            surface_pixels,
            profiler,
        };
        technique.run(&ctx, &mut enc)?;
        let shade = request.read.shades();
        let s = profiler.begin(&mut enc, "lighting");
        if shade {
            lighting_pass(&mut enc, &self.lighting_pipeline, t, &b.frame, scene);
        }
        profiler.end(&mut enc, s);
        if shade {
            technique.get().overlay(&ctx, &mut enc, &t.color_view);
        }
        profiler.end(&mut enc, frame_scope);
        if request.timings {
            profiler.resolve(&mut enc);
        }
        t.record_readback(gpu, &mut enc, request.read, lights);
        gpu.check("recording the frame")?;
        let submission = gpu.queue.submit([enc.finish()]);
        self.gbuffer_of = Some(key);
        Ok(PendingFrame {
            submission,
            targets: t,
            profiler,
            request: *request,
            lights,
            start,
            notes: technique.get().notes(),
            measures: technique.get().measures(),
        })
    }
}

/// What a frame's surfaces are drawn into and from.
struct Surfaces<'a> {
    t: &'a Targets,
    b: &'a SceneBindings,
    scene: &'a SceneGpu,
    view: &'a View,
    info: &'a ViewInfo,
}

impl Surfaces<'_> {
    /// The G-buffer: penumbra's own pre-pass, or the points of another renderer's depth.
    fn draw(
        &self,
        gpu: &Gpu,
        enc: &mut wgpu::CommandEncoder,
        profiler: &Profiler,
        from_depth: Option<&from_depth::FromDepth>,
        gbuffer_pipeline: &wgpu::RenderPipeline,
    ) {
        let Some(fd) = from_depth else {
            let s = profiler.begin(enc, "gbuffer");
            self.t
                .gbuffer_pass(enc, gbuffer_pipeline, &self.b.frame, self.scene);
            profiler.end(enc, s);
            return;
        };
        let (view, info) = (self.view, self.info);
        let u = from_depth::FromDepthGpu {
            inv_view_proj: fd.inv_view_proj,
            view_proj: info.proj * info.view,
            eye: view.camera.position_ws.extend(1.0),
            shape: [view.width, view.height, fd.reversed_z as u32, 0],
        };
        gpu.queue
            .write_buffer(&fd.uniform, 0, bytemuck::bytes_of(&u));
        let s = profiler.begin(enc, "gbuffer from depth");
        self.t
            .gbuffer_from_depth_pass(enc, &fd.pipeline, &fd.bind_group);
        profiler.end(enc, s);
    }
}

/// A submitted frame (see [`Renderer::submit`]): its renderer is borrowed until it is read.
pub struct PendingFrame<'r> {
    submission: wgpu::SubmissionIndex,
    targets: &'r Targets,
    profiler: &'r Profiler,
    request: FrameRequest,
    lights: usize,
    start: Instant,
    notes: Vec<String>,
    measures: Vec<(&'static str, f64)>,
}

impl PendingFrame<'_> {
    /// Waits for the frame (when it reads anything back or is timed) and reads it.
    pub fn finish(self, gpu: &Gpu) -> Result<FrameOutput, RenderError> {
        let mut out = self
            .targets
            .read(gpu, &self.submission, self.request.read, self.lights)?;
        if self.request.timings {
            // Timed: the frame ends when its GPU work does, timestamps or not.
            gpu.wait_for(&self.submission)?;
            out.stages = self.profiler.read(gpu)?;
            let find = |name: &str| {
                out.stages
                    .iter()
                    .find(|s| s.name == name)
                    .and_then(|s| s.gpu_ms)
            };
            out.gpu_ms = find("technique");
            out.frame_gpu_ms = find("frame");
        }
        out.wall_ms = self.start.elapsed().as_secs_f64() * 1e3;
        out.notes = self.notes;
        out.measures = self.measures;
        Ok(out)
    }
}

/// The forward lighting pass over the scene, depth `Equal` against the pre-pass.
fn lighting_pass(
    enc: &mut wgpu::CommandEncoder,
    pipeline: &wgpu::RenderPipeline,
    t: &Targets,
    frame_bg: &wgpu::BindGroup,
    scene: &SceneGpu,
) {
    let mut pass = render_pass(
        enc,
        "lighting",
        &[colour_attachment(&t.color_view, Some(BACKGROUND))],
        Some(wgpu::RenderPassDepthStencilAttachment {
            view: &t.depth_view,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Load,
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        }),
    );
    pass.set_pipeline(pipeline);
    pass.set_bind_group(crate::frame::group::FRAME, frame_bg, &[]);
    pass.set_bind_group(1, &t.vis_bg, &[]);
    scene.draw(&mut pass);
}

/// The G-buffer's points as a technique that asked for them gets them.
struct SurfacePoints {
    /// Per pixel, row-major from the top; NaN where no surface.
    pixels: Vec<Vec3>,
    /// The finite ones, in the same order.
    surfaces: Vec<Vec3>,
}

/// World positions of every pixel in a position read-back row (`Rgba32Uint`, the fourth
/// word the object's index + 1, 0 where no surface: NaN there).
fn surface_points_of(bytes: &[u8]) -> impl Iterator<Item = Vec3> + '_ {
    bytemuck::cast_slice::<u8, [u32; 4]>(bytes).iter().map(|p| {
        if p[3] == 0 {
            Vec3::NAN
        } else {
            Vec3::new(
                f32::from_bits(p[0]),
                f32::from_bits(p[1]),
                f32::from_bits(p[2]),
            )
        }
    })
}

/// A read-back of every layer of `texture`.
fn layer_readbacks(gpu: &Gpu, texture: &wgpu::Texture, layers: u32) -> Vec<Readback> {
    (0..layers)
        .map(|_| Readback::for_texture(gpu, texture))
        .collect()
}
