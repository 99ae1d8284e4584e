//! Ground-truth-based ambient occlusion (Jimenez et al. 2016), in the structure of Intel's
//! XeGTAO (TECHNIQUES.md §6), into the ambient layer.
//!
//! 1. **Depth MIP chain** (compute): the camera's depth buffer linearised with the camera's own
//!    projection (distance −z = P₃₂ / (d + P₂₂) for wgpu's [0, 1] depth) into mip 0 of an
//!    `R32Float` storage texture, then four halvings, each texel the mean of its 2 × 2 weighted
//!    towards the nearest (XeGTAO's filter, so that an edge does not average into a surface
//!    between the two).
//! 2. **Horizons** (fragment): per pixel `slices` directions in the image plane turned by a
//!    per-pixel noise, `steps` samples on each side along each, spread quadratically within the
//!    scene's AO radius projected at the pixel's depth, read from the MIP level their distance
//!    allows. Each side keeps its largest horizon cosine; a sample counts by 1 − ρ(its distance)
//!    with the scene's own falloff ρ (so a hit at the radius counts nothing, as in the
//!    reference's obscurance). Per slice the cosine-weighted visibility between the two horizons
//!    has the closed form â(h) = (cos n + 2h sin n − cos(2h − n)) / 4, summed for both and
//!    weighted by the length of the normal projected into the slice; the normal is the
//!    G-buffer's exact one.
//! 3. **Denoise** (fragment): `denoise` passes of a 5 × 5 binomial kernel that leaves out
//!    neighbours off the centre's tangent plane or facing another way (edge-aware).
//!
//! Presets (`quality`): low 1 × 2, medium 2 × 2, high 3 × 3 slices × steps per side.

use bytemuck::{Pod, Zeroable};

use crate::error::RenderError;
use crate::frame::{FrameContext, FrameLayouts, VISIBILITY_FORMAT, group};
use crate::gpu::Gpu;
use crate::params::{Choice, ParamSet, ParamSpec, Params};
use crate::pass::{
    PipelineDesc, bind_group_layout, colour_pass, compute_pipeline, pipeline_layout,
    read_back_target, storage_texture_entry, target, texture_entry, uniform_entry,
};
use crate::shared::SharedStruct;
use crate::technique::{
    Reference, Scored, TeachingView, Technique, TechniqueInfo, ViewSection, ViewSet,
};

/// Levels of the view-depth MIP chain (mip 0 at the image's size).
pub const DEPTH_MIPS: u32 = 5;

/// (slices, steps per side) of each `quality`.
pub const PRESETS: &[(&str, u32, u32)] = &[("low", 1, 2), ("medium", 2, 2), ("high", 3, 3)];

crate::choice! {
    /// `quality` of GtaoParams.
    pub enum GtaoQuality {
        /// `low`.
        Low = "low",
        /// `medium`.
        Medium = "medium",
        /// `high`.
        High = "high",
    }
}

crate::choice! {
    /// `falloff` of GtaoParams.
    pub enum GtaoFalloff {
        /// `rises`.
        Rises = "rises",
        /// `horizon`.
        Horizon = "horizon",
    }
}

crate::choice! {
    /// `debug` of GtaoParams.
    pub enum GtaoDebug {
        /// `none`.
        None = "none",
        /// `ao`.
        Ao = "ao",
        /// `depth-mip`.
        DepthMip = "depth-mip",
        /// `horizons`.
        Horizons = "horizons",
    }
}

crate::param_set! {
    /// The technique's parameters.
    pub struct GtaoParams {
        quality: GtaoQuality = "medium", Choice, "slices x steps per side: low 1x2, medium 2x2, high 3x3";
        slices: u32 = "0", Int(0, 16), "directions per pixel (0: the quality's)";
        steps: u32 = "0", Int(0, 16), "depth samples on each side of a direction (0: the quality's)";
        radius_scale: f32 = "1", Float(0.05, 8.0), "the horizon search radius as a multiple of the scene's AO radius";
        power: f32 = "1", Float(0.1, 4.0), "the visibility's exponent (XeGTAO's final value power): above 1 darkens";
        falloff: GtaoFalloff = "rises", Choice, "how the scene's falloff counts: rises (each rise of the horizon by 1 - rho at the distance where it rises: obscurance's integral along the slice) or horizon (XeGTAO's: the highest horizon, scaled by 1 - rho at its distance)";
        denoise: u32 = "1", Int(0, 3), "passes of the 5x5 edge-aware denoise";
        debug: GtaoDebug = "none", Choice, "ao: the ambient layer, grey; depth-mip: the view-depth MIP chain, mip 0 to 4 in bands left to right; horizons: slice 0's two horizon angles (red +, green -) and its visibility (blue)";
    }
}

/// Its declarations.
pub const PARAMS: &[ParamSpec] = GtaoParams::SPECS;

/// `gtao`'s registry entry: scored against the AO reference, with teaching views of the
/// ambient layer, the depth MIP chain and the horizons.
pub const GTAO: TechniqueInfo = TechniqueInfo {
    name: "gtao",
    description: "ground-truth-based AO (Jimenez 2016, XeGTAO's structure): view-depth MIP chain, horizon cosines per slice with the scene's falloff, closed-form cosine-weighted integral, 5x5 edge-aware denoise",
    reference: Reference::Ao,
    scored: Scored::Surfaces,
    samples_choose_reference: false,
    zone_note: None,
    params: PARAMS,
    create,
    shaders,
    structs: &[GTAO_STRUCT],
    views: &[
        TeachingView {
            slug: "ambient-layer",
            caption: "debug=ao: the ambient layer GTAO writes, grey (black occluded, white open); compare it with the reference's AO map",
            section: ViewSection::Inside,
            from_tuned: false,
            scene: None,
            sets: &[ViewSet::Value("debug=ao")],
        },
        TeachingView {
            slug: "depth-mip",
            caption: "debug=depth-mip: the view-space depth MIP chain the far samples read, mip 0 to 4 in bands from left to right (near white, far black)",
            section: ViewSection::Inside,
            from_tuned: false,
            scene: None,
            sets: &[ViewSet::Value("debug=depth-mip")],
        },
        TeachingView {
            slug: "horizons",
            caption: "debug=horizons: slice 0's horizon angles on its two sides (red, green: bright = high horizon) and that slice's visibility (blue)",
            section: ViewSection::Inside,
            from_tuned: false,
            scene: None,
            sets: &[ViewSet::Value("debug=horizons")],
        },
    ],
};

const SOURCE: &str = include_str!("../shaders/gtao/gtao.wgsl");
const PREFILTER: &str = include_str!("../shaders/gtao/prefilter.wgsl");
const COMMON: &str = include_str!("../shaders/gtao/common.wgsl");

fn source() -> String {
    crate::shaders::compose(&[
        crate::shaders::VIEW,
        crate::shaders::FRAME_GROUP,
        crate::shaders::GBUFFER_READ,
        COMMON,
        SOURCE,
    ])
}

fn prefilter_source() -> String {
    crate::shaders::compose(&[COMMON, PREFILTER])
}

fn shaders() -> Vec<(&'static str, String)> {
    vec![
        ("gtao", source()),
        ("gtao depth prefilter", prefilter_source()),
        ("ao debug", super::screen_ao::debug_source()),
    ]
}

/// Matches `Gtao` in `gtao.wgsl` and `prefilter.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct GtaoGpu {
    /// The camera's world-to-view matrix, column-major.
    pub view: [[f32; 4]; 4],
    /// The camera's projection (wgpu's [0, 1] depth), column-major: linearises the depth
    /// buffer and projects the AO radius to pixels.
    pub proj: [[f32; 4]; 4],
    /// slices, steps per side, radius (world units), power
    pub shape: [f32; 4],
    /// falloff kind (0 step, 1 linear, 2 sqrt, 3 exp), its τ, MIP levels, the far distance
    /// the depth debug view maps to black
    pub falloff: [f32; 4],
    /// the mip a prefilter pass writes, the falloff's form (0 rises, 1 horizon), 0, 0
    pub stage: [u32; 4],
}

/// [`GtaoGpu`]'s layout, checked against `Gtao` in the WGSL.
pub const GTAO_STRUCT: SharedStruct =
    crate::shared::shared_struct!(GtaoGpu as "Gtao" { view, proj, shape, falloff, stage });

/// The falloff's index in the shader and its τ, for the scene's named falloff.
pub(crate) fn falloff_code(name: &str, radius: f32) -> (f32, f32) {
    match name {
        "step" => (0.0, 0.0),
        "sqrt" => (2.0, 0.0),
        "exp" => (3.0, 3.0 / radius),
        _ => (1.0, 0.0),
    }
}

struct Pipelines {
    prefilter_layout: wgpu::BindGroupLayout,
    pass_layout: wgpu::BindGroupLayout,
    linearise: wgpu::ComputePipeline,
    downsample: wgpu::ComputePipeline,
    horizons: wgpu::RenderPipeline,
    denoise: wgpu::RenderPipeline,
    denoise_final: wgpu::RenderPipeline,
    copy: wgpu::RenderPipeline,
    /// `debug=ao`, or the depth-mip and horizon views.
    debug: Option<wgpu::RenderPipeline>,
}

impl Pipelines {
    fn new(gpu: &Gpu, layouts: &FrameLayouts, debug: &str) -> Pipelines {
        let unfilterable = wgpu::TextureSampleType::Float { filterable: false };
        let d2 = wgpu::TextureViewDimension::D2;
        let all = wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE;
        let prefilter_layout = bind_group_layout(
            gpu,
            "gtao prefilter",
            &[
                uniform_entry::<GtaoGpu>(0, all),
                texture_entry(1, unfilterable, d2),
                storage_texture_entry(2, wgpu::TextureFormat::R32Float, d2),
            ],
        );
        let mut entries = vec![
            uniform_entry::<GtaoGpu>(0, all),
            texture_entry(1, unfilterable, d2),
        ];
        entries.extend((0..DEPTH_MIPS).map(|m| texture_entry(2 + m, unfilterable, d2)));
        let pass_layout = bind_group_layout(gpu, "gtao pass", &entries);
        let module = gpu.shader("gtao depth prefilter", &prefilter_source());
        let layout = pipeline_layout(
            gpu,
            "gtao prefilter",
            &[Some(&prefilter_layout), Some(&layouts.depth)],
        );
        let linearise = compute_pipeline(gpu, &layout, &module, "linearise");
        let downsample = compute_pipeline(gpu, &layout, &module, "downsample");
        let module = gpu.shader("gtao", &source());
        let layout = pipeline_layout(
            gpu,
            "gtao",
            &[
                Some(&layouts.frame),
                Some(&layouts.gbuffer),
                Some(&pass_layout),
            ],
        );
        let targets = [target(VISIBILITY_FORMAT)];
        let build = |label, fragment, targets: &[Option<wgpu::ColorTargetState>]| {
            PipelineDesc::fullscreen(label, &layout, &module, fragment, targets).build(gpu)
        };
        let colour = [target(crate::frame::COLOR_FORMAT)];
        let debug = match debug {
            "ao" => Some(super::screen_ao::debug_pipeline(gpu, layouts)),
            "depth-mip" => Some(build("gtao depth-mip", "fs_debug_depth", &colour)),
            "horizons" => Some(build("gtao horizons", "fs_debug_horizons", &colour)),
            _ => None,
        };
        Pipelines {
            linearise,
            downsample,
            horizons: build("gtao horizons", "fs_gtao", &targets),
            denoise: build("gtao denoise", "fs_denoise", &targets),
            denoise_final: build("gtao denoise", "fs_denoise_final", &targets),
            copy: build("gtao copy", "fs_copy", &targets),
            debug,
            prefilter_layout,
            pass_layout,
        }
    }
}

/// Everything sized by the image: the depth chain, the two raw targets and their groups.
struct Targets {
    size: (u32, u32),
    /// One group per prefilter pass (mip 0 from the depth buffer, then each halving).
    prefilter: Vec<wgpu::BindGroup>,
    mip_sizes: Vec<(u32, u32)>,
    /// The horizon pass's group (the depth chain; raw B fills the raw binding, unread).
    horizons: wgpu::BindGroup,
    /// Raw A and B, and the denoise groups reading A and B.
    raw: [wgpu::TextureView; 2],
    read: [wgpu::BindGroup; 2],
}

/// The technique: its settings from [`GtaoParams`], pipelines, uniforms and the targets sized
/// by the image.
struct Gtao {
    slices: u32,
    steps: u32,
    radius_scale: f32,
    power: f32,
    denoise: u32,
    horizon_falloff: bool,
    debug: String,
    p: Pipelines,
    /// One uniform per prefilter pass (they differ in the mip they write), the first also
    /// read by the horizon and denoise passes.
    uniforms: Vec<wgpu::Buffer>,
    t: Option<Targets>,
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    let p = GtaoParams::from_params(params)?;
    let quality = p.quality.name();
    let &(_, slices, steps) = PRESETS
        .iter()
        .find(|p| p.0 == quality)
        .unwrap_or(&PRESETS[1]);
    let or = |v: u32, d: u32| if v == 0 { d } else { v };
    let debug = p.debug.name().to_string();
    let uniforms = (0..DEPTH_MIPS)
        .map(|_| {
            gpu.create_buffer(&wgpu::BufferDescriptor {
                label: Some("gtao"),
                size: size_of::<GtaoGpu>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        })
        .collect();
    Ok(Box::new(Gtao {
        slices: or(p.slices, slices),
        steps: or(p.steps, steps),
        radius_scale: p.radius_scale,
        power: p.power,
        denoise: p.denoise,
        horizon_falloff: p.falloff == GtaoFalloff::Horizon,
        p: Pipelines::new(gpu, layouts, &debug),
        debug,
        uniforms,
        t: None,
    }))
}

impl Gtao {
    fn targets(&self, gpu: &Gpu, size: (u32, u32)) -> Targets {
        // One texture per level: GL's shaders read only the first level through a view of one.
        let mip_sizes: Vec<(u32, u32)> = (0..DEPTH_MIPS)
            .map(|m| ((size.0 >> m).max(1), (size.1 >> m).max(1)))
            .collect();
        let mips: Vec<wgpu::TextureView> = mip_sizes
            .iter()
            .map(|&(width, height)| {
                gpu.create_texture(&wgpu::TextureDescriptor {
                    label: Some("gtao depth chain"),
                    size: wgpu::Extent3d {
                        width,
                        height,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: wgpu::TextureFormat::R32Float,
                    usage: wgpu::TextureUsages::STORAGE_BINDING
                        | wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                })
                .create_view(&Default::default())
            })
            .collect();
        let raw = ["gtao raw a", "gtao raw b"].map(|l| {
            read_back_target(gpu, l, size, 1, VISIBILITY_FORMAT).create_view(&Default::default())
        });
        let prefilter = (0..DEPTH_MIPS as usize)
            .map(|m| {
                // Mip 0 reads the depth buffer (group 1); its binding 1 is a raw target, unused.
                let input = if m == 0 { &raw[0] } else { &mips[m - 1] };
                gpu.bind_group(
                    "gtao prefilter",
                    &self.p.prefilter_layout,
                    &[
                        self.uniforms[m].as_entire_binding(),
                        wgpu::BindingResource::TextureView(input),
                        wgpu::BindingResource::TextureView(&mips[m]),
                    ],
                )
            })
            .collect();
        let pass = |input: &wgpu::TextureView| {
            let mut entries = vec![
                self.uniforms[0].as_entire_binding(),
                wgpu::BindingResource::TextureView(input),
            ];
            entries.extend(mips.iter().map(wgpu::BindingResource::TextureView));
            gpu.bind_group("gtao pass", &self.p.pass_layout, &entries)
        };
        // The horizon pass reads no raw target: raw B fills the binding.
        let horizons = pass(&raw[1]);
        let read = [pass(&raw[0]), pass(&raw[1])];
        Targets {
            size,
            prefilter,
            mip_sizes,
            horizons,
            raw,
            read,
        }
    }
}

impl Technique for Gtao {
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        let gpu = ctx.gpu;
        let size = (ctx.view.width, ctx.view.height);
        if self.t.as_ref().is_none_or(|t| t.size != size) {
            self.t = Some(self.targets(gpu, size));
        }
        let scene = &ctx.scene.scene;
        let radius = self.radius_scale * scene.ao_radius();
        let (kind, tau) = falloff_code(scene.ao_falloff(), radius);
        let far = (scene.bounds_ws().extent().length() * 1.5).max(1e-3);
        for (m, u) in self.uniforms.iter().enumerate() {
            let g = GtaoGpu {
                view: ctx.view.view.to_cols_array_2d(),
                proj: ctx.view.proj.to_cols_array_2d(),
                shape: [self.slices as f32, self.steps as f32, radius, self.power],
                falloff: [kind, tau, DEPTH_MIPS as f32, far],
                stage: [m as u32, self.horizon_falloff as u32, 0, 0],
            };
            gpu.queue.write_buffer(u, 0, bytemuck::bytes_of(&g));
        }
        Ok(())
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        let Some(t) = &self.t else {
            return;
        };
        let prof = ctx.profiler;
        let s = prof.begin(enc, "gtao: depth MIP chain".to_string());
        for (m, group) in t.prefilter.iter().enumerate() {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("gtao prefilter"),
                timestamp_writes: None,
            });
            pass.set_pipeline(if m == 0 {
                &self.p.linearise
            } else {
                &self.p.downsample
            });
            pass.set_bind_group(0, group, &[]);
            pass.set_bind_group(1, ctx.bindings.depth, &[]);
            let (w, h) = t.mip_sizes[m];
            pass.dispatch_workgroups(w.div_ceil(8), h.div_ceil(8), 1);
        }
        prof.end(enc, s);
        let full = |enc: &mut wgpu::CommandEncoder,
                    label,
                    out: &wgpu::TextureView,
                    pipeline,
                    own: &wgpu::BindGroup| {
            let mut pass = colour_pass(enc, label, out, None);
            pass.set_pipeline(pipeline);
            pass.set_bind_group(group::FRAME, ctx.bindings.frame, &[]);
            pass.set_bind_group(group::GBUFFER, ctx.bindings.gbuffer, &[]);
            pass.set_bind_group(2, own, &[]);
            pass.draw(0..3, 0..1);
        };
        let s = prof.begin(enc, "gtao: horizons".to_string());
        full(
            enc,
            "gtao horizons",
            &t.raw[0],
            &self.p.horizons,
            &t.horizons,
        );
        prof.end(enc, s);
        let s = prof.begin(enc, "gtao: denoise".to_string());
        if self.denoise == 0 {
            full(
                enc,
                "gtao copy",
                ctx.targets.ambient,
                &self.p.copy,
                &t.read[0],
            );
        }
        // Raw A → B → A …, the last pass into the ambient layer.
        for k in 0..self.denoise as usize {
            let (out, pipeline) = if k + 1 == self.denoise as usize {
                (ctx.targets.ambient, &self.p.denoise_final)
            } else {
                (&t.raw[(k + 1) % 2], &self.p.denoise)
            };
            full(enc, "gtao denoise", out, pipeline, &t.read[k % 2]);
        }
        prof.end(enc, s);
    }

    fn overlay(
        &self,
        ctx: &FrameContext,
        enc: &mut wgpu::CommandEncoder,
        color: &wgpu::TextureView,
    ) {
        let (Some(pipeline), Some(t)) = (&self.p.debug, &self.t) else {
            return;
        };
        if self.debug == "ao" {
            return super::screen_ao::draw_ao_debug(pipeline, ctx, enc, color);
        }
        let mut pass = colour_pass(enc, "gtao debug", color, None);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(group::FRAME, ctx.bindings.frame, &[]);
        pass.set_bind_group(group::GBUFFER, ctx.bindings.gbuffer, &[]);
        // The horizons view reads raw A, the horizon pass's own output.
        pass.set_bind_group(2, &t.read[0], &[]);
        pass.draw(0..3, 0..1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every preset named in the parameter's choices has its slices and steps, and they grow.
    #[test]
    fn every_quality_has_a_preset() {
        let crate::params::ParamKind::Choice(names) = PARAMS[0].kind else {
            panic!("quality is a choice");
        };
        assert_eq!(names.len(), PRESETS.len());
        for (n, p) in names.iter().zip(PRESETS) {
            assert_eq!(*n, p.0);
        }
        assert!(
            PRESETS
                .windows(2)
                .all(|w| w[0].1 * w[0].2 < w[1].1 * w[1].2)
        );
    }
}
