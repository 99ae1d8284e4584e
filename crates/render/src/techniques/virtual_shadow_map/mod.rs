//! `virtual-shadow-map`: Unreal 5's virtual shadow maps. Each light gets a clipmap of 16
//! virtual maps of 16,384² texels (128 × 128 pages of 128²), the texel doubling from level to
//! level; each surface point the camera sees needs the page of the level whose texel is
//! closest below its own footprint (and the next coarser one). Only those pages hold a page of
//! the physical pool (an atlas, `pool_size`² texels), found through a page table; only the
//! requested pages not already held are drawn (per-page viewports, casters culled per page),
//! and a held page stays valid while the light and the scene do not change, frame after frame:
//! texel density follows the screen, with no cascade split to tune.
//!
//! Requests, allocation and drawing happen in the frame that is scored: the requests come
//! from the G-buffer's surface points (read back before the technique's passes, as
//! `cascaded`'s `fit = samples` has them), the allocation on the CPU (`pages`), then the
//! pages are drawn and looked up in the same frame. A sun's pages are orthographic, x and y in
//! world units across it; a point or spot light's perspective, one virtual map over the
//! map family's frustum fit to the scene.

mod light;
pub mod pages;

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec4};
use penumbra_scene::LightKind;

use crate::error::RenderError;
use crate::frame::{FrameContext, FrameLayouts, VISIBILITY_FORMAT, group};
use crate::gpu::Gpu;
use crate::params::{ParamSet, ParamSpec, Params};
use crate::pass::{
    PipelineDesc, UniformRing, bind_group_layout, colour_pass, comparison_sampler_entry,
    dynamic_uniform_entry, pipeline_layout, render_pass, texture_entry,
};
use crate::scene_gpu::VERTEX_LAYOUT;
use crate::shared::SharedStruct;
use crate::technique::{
    Reference, Scored, TeachingView, Technique, TechniqueInfo, ViewSection, ViewSet,
};
use crate::techniques::map_family::Cull;
use light::{LightPages, Look};
use pages::{MAX_LEVELS, PAGE, PAGES};

crate::choice! {
    /// The lookup's filter.
    pub enum Filter {
        /// One comparison with the nearest texel.
        Hard = "hard",
        /// `samples` comparisons in a rotated Poisson disk of `radius` texels.
        Pcf = "pcf",
    }
}

crate::choice! {
    /// virtual-shadow-map's debug views.
    pub enum Debug {
        /// None.
        None = "none",
        /// Each pixel tinted by its clipmap level (texel density).
        Levels = "levels",
        /// Each pixel tinted by its page's state: drawn this frame red, kept green, none blue.
        Pages = "pages",
    }
}

crate::param_set! {
    /// virtual-shadow-map's parameters.
    pub struct VsmParams {
        pool_size: u32 = "3968", Int(256, 16384), "the physical pool, an atlas of this many texels square per light, in pages of 128² (3968: 961 pages, 63 MB, with the 1 MB page table less than cascaded's 4 x 2048², 67 MB)";
        level_bias: f32 = "-2", Float(-4.0, 4.0), "added to the level a pixel's footprint chooses (-2: texels a quarter to a half of the footprint; each step down about 4 x the pages); raised for a frame whose pages the pool cannot hold";
        filter: Filter = "pcf", Choice, "the lookup: one comparison (hard) or pcf's rotated Poisson disk (its 0.75-texel disk puts a hard edge within the texel: fewer wrong pixels where the result is thresholded)";
        samples: u32 = "16", Int(2, 16), "pcf: comparisons per pixel";
        radius: f32 = "0.75", Float(0.0, 16.0), "pcf: kernel radius in texels of the pixel's level";
        bias: f32 = "0.25", Float(0.0, 100.0), "constant depth bias in texels of the pixel's level (each tap also follows the receiver's plane to the centre of the texel it reads)";
        slope_bias: f32 = "0", Float(0.0, 100.0), "slope-scaled bias: texels x tan(angle between normal and light)";
        normal_offset: f32 = "0.5", Float(0.0, 100.0), "move the lookup this many texels along the normal (x sin of the angle to the light)";
        cull: Cull = "auto", Choice, "faces culled drawing the pages: auto stores a closed object's back faces and both sides of an open one";
        debug: Debug = "none", Choice, "levels: tint by clipmap level (texel density); pages: tint by page state (drawn this frame, kept, none)";
    }
}

/// Its declarations.
pub const PARAMS: &[ParamSpec] = VsmParams::SPECS;

/// Matches `Vsm` in `shaders/virtual_shadow_map/vsm.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct VsmGpu {
    /// World to the light's view.
    pub light_view: Mat4,
    /// Level 0's texel, levels, the pixel angle, pool pages per side.
    pub clip: Vec4,
    /// Near, far, bias, slope bias.
    pub depth: Vec4,
    /// Taps, radius, normal offset, the emitter's size.
    pub kernel: Vec4,
    /// The light's position (w 1) or travel direction (w 0).
    pub light_ws: Vec4,
    /// Perspective, debug view, level bias, unused.
    pub mode: Vec4,
    /// Window origins, two levels per entry.
    pub origins: [[i32; 4]; 8],
}

/// Matches `PageDraw`: one page's projection.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct PageDrawGpu {
    /// World to the page's clip space.
    pub view_proj: Mat4,
}

const STRUCTS: &[SharedStruct] = &[
    crate::shared::shared_struct!(VsmGpu as "Vsm" {
        light_view, clip, depth, kernel, light_ws, mode, origins
    }),
    crate::shared::shared_struct!(PageDrawGpu as "PageDraw" { view_proj }),
];

/// The registry entry.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "virtual-shadow-map",
    description: "virtual shadow maps: a clipmap of 16k² virtual maps in 128² pages; only the pages visible pixels need are drawn into a physical pool and cached across frames",
    reference: Reference::Hard,
    scored: Scored::Surfaces,
    samples_choose_reference: false,
    zone_note: None,
    params: PARAMS,
    create,
    shaders,
    structs: STRUCTS,
    views: &[
        TeachingView {
            slug: "texel-density",
            caption: "debug=levels: each pixel tinted by its clipmap level, the texel doubling from band to band with the distance",
            section: ViewSection::Inside,
            from_tuned: false,
            scene: Some("pillars"),
            sets: &[ViewSet::Value("debug=levels")],
        },
        TeachingView {
            slug: "page-state",
            caption: "debug=pages: red the pages drawn this frame, green those kept from an earlier one (a still camera: all green from its second frame)",
            section: ViewSection::Inside,
            from_tuned: false,
            scene: Some("pillars"),
            sets: &[ViewSet::Value("debug=pages")],
        },
    ],
};

fn source() -> String {
    crate::shaders::fullscreen(&crate::shaders::compose(&[
        crate::shaders::FRAME_GROUP,
        &crate::shaders::facet(0, 2),
        include_str!("../../shaders/virtual_shadow_map/vsm.wgsl"),
    ]))
}

fn shaders() -> Vec<(&'static str, String)> {
    vec![("virtual_shadow_map", source())]
}

struct Pipelines {
    light_layout: wgpu::BindGroupLayout,
    map_layout: wgpu::BindGroupLayout,
    clear: wgpu::RenderPipeline,
    depth: wgpu::RenderPipeline,
    depth_closed: Option<wgpu::RenderPipeline>,
    visibility: wgpu::RenderPipeline,
    cmp: wgpu::Sampler,
}

fn depth_desc<'a>(
    layout: &'a wgpu::PipelineLayout,
    module: &'a wgpu::ShaderModule,
    clear: bool,
    cull_mode: Option<wgpu::Face>,
) -> PipelineDesc<'a> {
    PipelineDesc {
        label: if clear {
            "vsm page clear"
        } else {
            "vsm page depth"
        },
        layout,
        module,
        vertex: if clear { "vs_clear" } else { "vs_page" },
        buffers: if clear { &[] } else { &[Some(VERTEX_LAYOUT)] },
        primitive: wgpu::PrimitiveState {
            cull_mode,
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: wgpu::TextureFormat::Depth32Float,
            depth_write_enabled: Some(true),
            depth_compare: Some(if clear {
                wgpu::CompareFunction::Always
            } else {
                wgpu::CompareFunction::Less
            }),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        fragment: None,
        targets: &[],
    }
}

impl Pipelines {
    fn new(gpu: &Gpu, layouts: &FrameLayouts, cull: Cull) -> Pipelines {
        let vf = wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT;
        let light_layout = bind_group_layout(
            gpu,
            "vsm light",
            &[
                dynamic_uniform_entry::<VsmGpu>(0, vf),
                dynamic_uniform_entry::<PageDrawGpu>(1, vf),
            ],
        );
        let d2 = wgpu::TextureViewDimension::D2;
        let map_layout = bind_group_layout(
            gpu,
            "vsm pool",
            &[
                texture_entry(0, wgpu::TextureSampleType::Depth, d2),
                comparison_sampler_entry(1),
                texture_entry(2, wgpu::TextureSampleType::Uint, d2),
            ],
        );
        let module = gpu.shader("virtual shadow map", &source());
        let depth_layout = pipeline_layout(gpu, "vsm page", &[None, None, Some(&light_layout)]);
        let clear = depth_desc(&depth_layout, &module, true, None).build(gpu);
        let depth = depth_desc(&depth_layout, &module, false, cull.face()).build(gpu);
        let depth_closed = (cull == Cull::Auto)
            .then(|| depth_desc(&depth_layout, &module, false, Some(wgpu::Face::Front)).build(gpu));
        let vis_layout = pipeline_layout(
            gpu,
            "vsm visibility",
            &[
                Some(&layouts.frame),
                Some(&layouts.gbuffer),
                Some(&light_layout),
                Some(&map_layout),
            ],
        );
        let targets = [Some(wgpu::ColorTargetState {
            format: VISIBILITY_FORMAT,
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
        })];
        let visibility = PipelineDesc::fullscreen(
            "vsm visibility",
            &vis_layout,
            &module,
            "fs_visibility",
            &targets,
        )
        .build(gpu);
        let cmp = gpu.device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("vsm comparison"),
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        Pipelines {
            light_layout,
            map_layout,
            clear,
            depth,
            depth_closed,
            visibility,
            cmp,
        }
    }
}

/// One light's physical pool and page table on the GPU.
struct Pool {
    depth_view: wgpu::TextureView,
    table: wgpu::Texture,
    bind_group: wgpu::BindGroup,
}

impl Pool {
    fn new(gpu: &Gpu, p: &Pipelines, size: u32) -> Pool {
        let tex = |label: &str, w: u32, h: u32, format, usage| {
            gpu.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let u = wgpu::TextureUsages::TEXTURE_BINDING;
        let depth = tex(
            "vsm pool",
            size,
            size,
            wgpu::TextureFormat::Depth32Float,
            u | wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let table = tex(
            "vsm page table",
            PAGES,
            PAGES * MAX_LEVELS,
            wgpu::TextureFormat::R32Uint,
            u | wgpu::TextureUsages::COPY_DST,
        );
        let depth_view = depth.create_view(&Default::default());
        let table_view = table.create_view(&Default::default());
        let bind_group = gpu.bind_group(
            "vsm pool",
            &p.map_layout,
            &[
                wgpu::BindingResource::TextureView(&depth_view),
                wgpu::BindingResource::Sampler(&p.cmp),
                wgpu::BindingResource::TextureView(&table_view),
            ],
        );
        Pool {
            depth_view,
            table,
            bind_group,
        }
    }
}

/// A light's pool and pages.
struct LightMap {
    pool: Pool,
    pages: LightPages,
    /// Its pages to draw this frame: slot, offset of its projection in the page ring, and the
    /// projection itself (the casters are culled by it).
    draws: Vec<(u32, u32, Mat4)>,
    /// How many of the scene's object moves it has invalidated pages for.
    moves_seen: usize,
    /// Pages this frame's moves invalidated.
    invalidated: usize,
    /// The level bias this frame's pages were requested with (`level_bias`, or coarser where
    /// the pool could not hold them).
    level_bias: f32,
}

/// The technique.
pub struct VirtualShadowMap {
    params: VsmParams,
    p: Pipelines,
    lights: Vec<LightMap>,
    uniforms: UniformRing<VsmGpu>,
    page_ring: UniformRing<PageDrawGpu>,
    light_bg: wgpu::BindGroup,
    /// Pages drawn since the technique was built (every light, every frame).
    drawn_since_built: u64,
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    let params = VsmParams::from_params(params)?;
    if params.pool_size % PAGE != 0 {
        return Err(RenderError::Input(format!(
            "virtual-shadow-map: pool_size {} is not a multiple of the page size {PAGE}",
            params.pool_size
        )));
    }
    gpu.check_texture_size(
        "virtual-shadow-map pool (pool_size)",
        params.pool_size,
        params.pool_size,
    )?;
    let p = Pipelines::new(gpu, layouts, params.cull);
    let uniforms = UniformRing::new(gpu, "vsm lights", 1);
    let page_ring = UniformRing::new(gpu, "vsm pages", 64);
    let light_bg = light_bind_group(gpu, &p, &uniforms, &page_ring);
    Ok(Box::new(VirtualShadowMap {
        params,
        p,
        lights: Vec::new(),
        uniforms,
        page_ring,
        light_bg,
        drawn_since_built: 0,
    }))
}

fn light_bind_group(
    gpu: &Gpu,
    p: &Pipelines,
    lights: &UniformRing<VsmGpu>,
    pages: &UniformRing<PageDrawGpu>,
) -> wgpu::BindGroup {
    gpu.bind_group(
        "vsm light",
        &p.light_layout,
        &[lights.binding(), pages.binding()],
    )
}

impl VirtualShadowMap {
    fn slots(&self) -> u32 {
        let n = self.params.pool_size / PAGE;
        n * n
    }

    fn uniform(&self, light: &penumbra_scene::Light, lm: &LightMap, ctx: &FrameContext) -> VsmGpu {
        let lp = &lm.pages;
        let q = &self.params;
        let mut origins = [[0i32; 4]; 8];
        for (l, o) in lp.origins.iter().enumerate() {
            origins[l / 2][(l % 2) * 2] = o.x;
            origins[l / 2][(l % 2) * 2 + 1] = o.y;
        }
        let taps = if q.filter == Filter::Pcf {
            q.samples as f32
        } else {
            1.0
        };
        VsmGpu {
            light_view: lp.view,
            clip: Vec4::new(
                lp.clip.texel0,
                lp.clip.levels as f32,
                ctx.pixel_angle(),
                (q.pool_size / PAGE) as f32,
            ),
            depth: Vec4::new(lp.near, lp.far, q.bias, q.slope_bias),
            kernel: Vec4::new(taps, q.radius, q.normal_offset, 0.0),
            light_ws: match light.kind {
                LightKind::Directional => light.direction_ws.extend(0.0),
                _ => light.position_ws.extend(1.0),
            },
            mode: Vec4::new(
                if lp.perspective { 1.0 } else { 0.0 },
                match q.debug {
                    Debug::None => 0.0,
                    Debug::Levels => 1.0,
                    Debug::Pages => 2.0,
                },
                lm.level_bias,
                0.0,
            ),
            origins,
        }
    }

    /// Light `l`'s pages this frame: fitted, requested, allocated; the table uploaded where
    /// it changed. Returns the projections of the pages to draw.
    fn prepare_light(
        &mut self,
        ctx: &FrameContext,
        l: usize,
        points: &[glam::Vec3],
    ) -> Vec<PageDrawGpu> {
        let light = &ctx.lights[l];
        let slots = self.slots();
        let q = &self.params;
        let mut look = Look {
            camera: ctx.camera.position_ws,
            pixel_angle: ctx.pixel_angle(),
            level_bias: q.level_bias,
            margin: q.radius * f32::from(q.filter == Filter::Pcf) + q.normal_offset + 1.0,
        };
        let lm = &mut self.lights[l];
        lm.pages.fit(light, &ctx.scene.bounds_ws, ctx.scene.upload);
        // Objects moved since the last frame: the pages they touched, before and after.
        lm.invalidated = 0;
        for m in ctx.scene.moves.iter().skip(lm.moves_seen) {
            lm.invalidated +=
                lm.pages.invalidate_box(&m.before) + lm.pages.invalidate_box(&m.after);
        }
        lm.moves_seen = ctx.scene.moves.len();
        lm.pages.place_windows(ctx.camera.position_ws);
        // A pool too small for the frame's pages: the whole frame a level coarser, until they
        // fit (Unreal lowers the resolution likewise); counted in `level_bias_used`.
        let mut req = lm.pages.requests(points, &look);
        let mut coarser = 0;
        while req.len() > slots as usize && coarser < 4 {
            coarser += 1;
            look.level_bias += 1.0;
            req = lm.pages.requests(points, &look);
        }
        lm.level_bias = look.level_bias;
        lm.pages.alloc = lm.pages.cache.allocate(&mut req);
        let table = lm.pages.frame_table();
        if table != lm.pages.table {
            ctx.gpu.queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &lm.pool.table,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                bytemuck::cast_slice(&table),
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(PAGES * 4),
                    rows_per_image: None,
                },
                wgpu::Extent3d {
                    width: PAGES,
                    height: PAGES * MAX_LEVELS,
                    depth_or_array_layers: 1,
                },
            );
            lm.pages.table = table;
        }
        lm.pages
            .alloc
            .draw
            .iter()
            .map(|(k, _)| PageDrawGpu {
                view_proj: lm.pages.page_view_proj(k),
            })
            .collect()
    }

    fn record_pages(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder, l: usize) {
        let lm = &self.lights[l];
        if lm.draws.is_empty() {
            return;
        }
        let mut pass = render_pass(
            enc,
            "vsm pages",
            &[],
            Some(wgpu::RenderPassDepthStencilAttachment {
                view: &lm.pool.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
        );
        let n = self.params.pool_size / PAGE;
        let closed = ctx.scene.closed_objects();
        for &(slot, off, vp) in &lm.draws {
            let (x, y) = ((slot % n) * PAGE, (slot / n) * PAGE);
            pass.set_viewport(x as f32, y as f32, PAGE as f32, PAGE as f32, 0.0, 1.0);
            pass.set_scissor_rect(x, y, PAGE, PAGE);
            pass.set_bind_group(2, &self.light_bg, &[self.uniforms.offset(l), off]);
            pass.set_pipeline(&self.p.clear);
            pass.draw(0..3, 0..1);
            if let Some(cp) = &self.p.depth_closed {
                pass.set_pipeline(cp);
                ctx.scene.draw_visible_of(&mut pass, &vp, |o| closed[o]);
                pass.set_pipeline(&self.p.depth);
                ctx.scene.draw_visible_of(&mut pass, &vp, |o| !closed[o]);
            } else {
                pass.set_pipeline(&self.p.depth);
                ctx.scene.draw_visible(&mut pass, &vp);
            }
        }
    }

    fn totals(&self) -> (usize, usize, usize, usize) {
        self.lights.iter().fold((0, 0, 0, 0), |t, lm| {
            let a = &lm.pages.alloc;
            (
                t.0 + a.requested,
                t.1 + a.draw.len(),
                t.2 + a.cached,
                t.3 + a.missing,
            )
        })
    }

    /// Physical memory per light: the pool's depth texels and the page table.
    fn bytes_per_light(&self) -> u64 {
        let s = self.params.pool_size as u64;
        s * s * 4 + (PAGES * PAGES * MAX_LEVELS) as u64 * 4
    }
}

impl Technique for VirtualShadowMap {
    fn wants_surface_points(&self) -> bool {
        true
    }

    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        let slots = self.slots();
        while self.lights.len() < ctx.lights.len() {
            self.lights.push(LightMap {
                pool: Pool::new(ctx.gpu, &self.p, self.params.pool_size),
                pages: LightPages::new(slots),
                draws: Vec::new(),
                moves_seen: ctx.scene.moves.len(),
                invalidated: 0,
                level_bias: self.params.level_bias,
            });
        }
        self.lights.truncate(ctx.lights.len());
        let points = ctx.surface_points.unwrap_or(&[]);
        let mut ring = Vec::new();
        let mut uniforms = Vec::new();
        for l in 0..ctx.lights.len() {
            let draws = self.prepare_light(ctx, l, points);
            let first = ring.len();
            ring.extend(draws);
            let lm = &self.lights[l];
            let draws: Vec<(u32, u32, Mat4)> = lm
                .pages
                .alloc
                .draw
                .iter()
                .zip(first..ring.len())
                .map(|(d, i)| (d.1, self.page_ring.offset(i), ring[i].view_proj))
                .collect();
            let light = &ctx.lights[l];
            uniforms.push(self.uniform(light, &self.lights[l], ctx));
            self.lights[l].draws = draws;
        }
        self.drawn_since_built += ring.len() as u64;
        let grew = self.page_ring.write(ctx.gpu, &ring);
        let grew_u = self.uniforms.write(ctx.gpu, &uniforms);
        if grew || grew_u {
            self.light_bg = light_bind_group(ctx.gpu, &self.p, &self.uniforms, &self.page_ring);
        }
        Ok(())
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        for l in 0..self.lights.len() {
            let s = ctx.profiler.begin(enc, format!("light {l}: pages"));
            self.record_pages(ctx, enc, l);
            ctx.profiler.end(enc, s);
            let s = ctx.profiler.begin(enc, format!("light {l}: visibility"));
            let mut pass = colour_pass(enc, "vsm visibility", ctx.layer(l), None);
            pass.set_pipeline(&self.p.visibility);
            pass.set_bind_group(group::FRAME, ctx.bindings.frame, &[]);
            pass.set_bind_group(group::GBUFFER, ctx.bindings.gbuffer, &[]);
            pass.set_bind_group(2, &self.light_bg, &[self.uniforms.offset(l), 0]);
            pass.set_bind_group(3, &self.lights[l].pool.bind_group, &[]);
            pass.draw(0..3, 0..1);
            drop(pass);
            ctx.profiler.end(enc, s);
        }
    }

    fn notes(&self) -> Vec<String> {
        self.lights
            .iter()
            .enumerate()
            .map(|(l, lm)| {
                let a = &lm.pages.alloc;
                format!(
                    "light {l}: level bias {}, {} pages requested, {} drawn, {} kept from earlier frames, {} without room; pool {} pages ({:.1} MB)",
                    lm.level_bias,
                    a.requested,
                    a.draw.len(),
                    a.cached,
                    a.missing,
                    self.slots(),
                    self.bytes_per_light() as f64 / 1e6
                )
            })
            .collect()
    }

    fn measures(&self) -> Vec<(&'static str, f64)> {
        let (req, drawn, cached, missing) = self.totals();
        let n = self.lights.len() as f64;
        vec![
            ("pages_requested", req as f64),
            ("pages_drawn", drawn as f64),
            ("pages_cached", cached as f64),
            ("pages_drawn_since_built", self.drawn_since_built as f64),
            (
                "pages_invalidated",
                self.lights.iter().map(|l| l.invalidated as f64).sum(),
            ),
            ("pages_missing", missing as f64),
            (
                "level_bias_used",
                self.lights
                    .iter()
                    .map(|l| l.level_bias as f64)
                    .fold(f64::MIN, f64::max),
            ),
            ("physical_bytes", self.bytes_per_light() as f64 * n),
            // cascaded at map_size=2048: 4 cascades of 2048² 32-bit depths per light
            ("cascaded_2048_bytes", 4.0 * 2048.0 * 2048.0 * 4.0 * n),
        ]
    }
}
