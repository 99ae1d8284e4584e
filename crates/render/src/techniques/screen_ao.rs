//! Screen-space ambient occlusion from the camera's depth buffer (TECHNIQUES.md §6), into the
//! ambient layer: two techniques sharing the passes, the 4 × 4 rotation tile and blur.
//!
//! `ssao`, the normal-oriented hemisphere form (LearnOpenGL's, after Crytek's). Per pixel: `samples` kernel points in the hemisphere about the G-buffer's normal, scaled
//! towards the centre (lerp(0.1, 1, (i/N)²)) and `radius_scale` × the scene's AO radius long,
//! turned by a 4 × 4 tile of rotation vectors; each is projected into the camera's **depth
//! buffer**, whose depth is linearised with the camera's own projection matrix (view z =
//! −P₃₂ / (d + P₂₂) for wgpu's [0, 1] depth), and counts as occluded where the scene there lies in
//! front of it by more than `bias` × the radius — and the scene's point there lies that far above
//! the tangent plane, so that a flat receiver at a grazing angle, whose depth changes a lot
//! across a pixel, does not occlude itself (LearnOpenGL's form does) —, weighted by the range check
//! smoothstep(0, 1, radius / |Δz|). AO = 1 − `intensity` × the occluded share, then a 4 × 4 box
//! blur matching the tile. Hidden geometry cannot occlude (the method's limit), and the range
//! check, not the scene's falloff, shapes how distance counts.
//!
//! `ssao-height`, the lecture author's method: `pairs` of depth samples on opposite sides of the
//! centre, within the AO radius projected at its depth; per pair the centre's height h (its
//! distance from the camera less the pair's mean) gives no obscurance when h ≤ `min_height`
//! (a ridge, or a plane: 1/z, not z, is linear across one, so h < 0 there), none beyond
//! `separation` (another object in front), and between them the quadratic weight
//! 4 (h/s)(1 − h/s), greatest at half the separation.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

use crate::error::RenderError;
use crate::frame::{FrameContext, FrameLayouts, VISIBILITY_FORMAT, group};
use crate::gpu::Gpu;
use crate::params::{ParamSet, ParamSpec, Params};
use crate::pass::{
    PipelineDesc, bind_group_layout, colour_pass, pipeline_layout, read_back_target, target,
    texture_entry, uniform_entry,
};
use crate::shared::SharedStruct;
use crate::technique::{
    Reference, Scored, TeachingView, Technique, TechniqueInfo, ViewSection, ViewSet,
};

crate::choice! {
    /// The AO techniques' debug view.
    pub enum AoDebug {
        /// None.
        None = "none",
        /// The raw ambient layer over the image, grey.
        Ao = "ao",
    }
}

/// The help of every AO technique's `debug`.
macro_rules! ao_debug_help {
    () => {
        "ao: the raw ambient layer over the image, grey (black occluded, white open)"
    };
}
pub(crate) use ao_debug_help;

crate::param_set! {
    /// The technique's parameters.
    pub struct SsaoParams {
        samples: u32 = "32", Int(1, 64), "kernel points per pixel in the normal's hemisphere";
        radius_scale: f32 = "1", Float(0.05, 8.0), "the kernel's radius as a multiple of the scene's AO radius";
        bias: f32 = "0.025", Float(0.0, 0.5), "depth a surface must lie in front of a kernel point to occlude it, as a fraction of the radius";
        intensity: f32 = "1", Float(0.0, 4.0), "the occluded share's weight: AO = 1 − intensity × share";
        debug: AoDebug = "none", Choice, ao_debug_help!();
    }
}

/// Its declarations.
pub const SSAO_PARAMS: &[ParamSpec] = SsaoParams::SPECS;

crate::param_set! {
    /// The technique's parameters.
    pub struct HeightParams {
        pairs: u32 = "16", Int(1, 64), "sample pairs per pixel, each on opposite sides of the centre";
        radius_scale: f32 = "1", Float(0.05, 8.0), "the sampling radius (projected at the centre's depth) as a multiple of the scene's AO radius";
        min_height: f32 = "0.02", Float(0.0, 0.5), "how much deeper than its pair's mean the centre must lie to be obscured, as a fraction of the radius";
        separation: f32 = "0.5", Float(0.05, 8.0), "height differences above this (a fraction of the radius) are another object in front: no obscurance";
        intensity: f32 = "0.6", Float(0.0, 4.0), "the mean weight's factor: AO = 1 − intensity × mean weight";
        debug: AoDebug = "none", Choice, ao_debug_help!();
    }
}

/// Its declarations.
pub const HEIGHT_PARAMS: &[ParamSpec] = HeightParams::SPECS;

const fn info(
    name: &'static str,
    description: &'static str,
    params: &'static [ParamSpec],
    create: crate::technique::CreateFn,
) -> TechniqueInfo {
    TechniqueInfo {
        name,
        description,
        reference: Reference::Ao,
        scored: Scored::Surfaces,
        samples_choose_reference: false,
        zone_note: None,
        params,
        create,
        shaders,
        structs: &[SSAO_STRUCT],
        views: &[TeachingView {
            slug: "ambient-layer",
            caption: "debug=ao: the ambient layer the technique writes, grey (black occluded, white open); compare it with the reference's AO map",
            section: ViewSection::Inside,
            from_tuned: false,
            scene: None,
            sets: &[ViewSet::Value("debug=ao")],
        }],
    }
}

/// `ssao`'s registry entry: the hemisphere-kernel method, scored against the AO reference.
pub const SSAO: TechniqueInfo = info(
    "ssao",
    "screen-space AO, normal-oriented hemisphere kernel against the depth buffer, 4x4 rotation tile, range check, 4x4 blur",
    SSAO_PARAMS,
    create_ssao,
);

/// `ssao-height`'s registry entry: the depth-pair height method, scored against the AO
/// reference.
pub const SSAO_HEIGHT: TechniqueInfo = info(
    "ssao-height",
    "the lecture's screen-space AO: depth sample pairs on both sides of the centre, a quadratic weight of the centre's height over their mean, none for ridges or objects in front",
    HEIGHT_PARAMS,
    create_height,
);

const SOURCE: &str = include_str!("../shaders/screen_ao/screen_ao.wgsl");
const DEBUG: &str = include_str!("../shaders/screen_ao/debug.wgsl");

pub(crate) fn debug_source() -> String {
    crate::shaders::compose(&[crate::shaders::VIEW, crate::shaders::FRAME_GROUP, DEBUG])
}
const MAX_KERNEL: usize = 64;

fn source() -> String {
    crate::shaders::compose(&[
        crate::shaders::VIEW,
        crate::shaders::FRAME_GROUP,
        crate::shaders::GBUFFER_READ,
        SOURCE,
    ])
}

fn shaders() -> Vec<(&'static str, String)> {
    vec![("screen-space ao", source()), ("ao debug", debug_source())]
}

/// Matches `Ssao` in `ssao.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct SsaoGpu {
    /// The camera's world-to-view matrix, column-major.
    pub view: [[f32; 4]; 4],
    /// The camera's projection (wgpu's [0, 1] depth), column-major.
    pub proj: [[f32; 4]; 4],
    /// `ssao`: the kernel's points in tangent space (xyz, z along the normal; [`kernel`]), in
    /// units of the radius; the first `shape.x` are used.
    pub kernel: [[f32; 4]; MAX_KERNEL],
    /// Kernel points (`ssao`) or sample pairs (`ssao-height`) used, the radius, the bias
    /// (both world units), the intensity.
    pub shape: [f32; 4],
    /// `ssao-height`: x the separation (world units) beyond which a depth difference is another
    /// object; y, z, w unused.
    pub extra: [f32; 4],
}

/// [`SsaoGpu`]'s layout, checked against `Ssao` in the WGSL.
pub const SSAO_STRUCT: SharedStruct =
    crate::shared::shared_struct!(SsaoGpu as "Ssao" { view, proj, kernel, shape, extra });

/// The kernel: `n` points in the unit hemisphere (z ≥ 0), from a fixed seed, the i-th scaled
/// by lerp(0.1, 1, (i/n)²) so that they crowd the centre.
pub fn kernel(n: usize) -> Vec<Vec3> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    (0..n)
        .map(|i| {
            let v = loop {
                let v = Vec3::new(next() * 2.0 - 1.0, next() * 2.0 - 1.0, next());
                if v.length_squared() > 1e-4 && v.length_squared() <= 1.0 {
                    break v.normalize();
                }
            };
            let t = i as f32 / n as f32;
            v * next() * (0.1 + 0.9 * t * t)
        })
        .collect()
}

struct Pipelines {
    uniform_layout: wgpu::BindGroupLayout,
    blur_layout: wgpu::BindGroupLayout,
    ssao: wgpu::RenderPipeline,
    blur: wgpu::RenderPipeline,
    /// `debug=ao`, over the lit image.
    debug: Option<wgpu::RenderPipeline>,
}

/// Draws `debug=ao` (a [`debug_pipeline`]) over the colour target: every AO technique's view.
pub(crate) fn draw_ao_debug(
    pipeline: &wgpu::RenderPipeline,
    ctx: &FrameContext,
    enc: &mut wgpu::CommandEncoder,
    color: &wgpu::TextureView,
) {
    let mut pass = colour_pass(enc, "ao debug", color, None);
    pass.set_pipeline(pipeline);
    pass.set_bind_group(group::FRAME, ctx.bindings.frame, &[]);
    pass.set_bind_group(1, ctx.targets.sampled, &[]);
    pass.draw(0..3, 0..1);
}

/// `debug=ao`: the ambient layer drawn grey over the colour target.
pub(crate) fn debug_pipeline(gpu: &Gpu, layouts: &FrameLayouts) -> wgpu::RenderPipeline {
    let module = gpu.shader("ao debug", &debug_source());
    let layout = pipeline_layout(
        gpu,
        "ao debug",
        &[Some(&layouts.frame), Some(&layouts.visibility)],
    );
    PipelineDesc::fullscreen(
        "ao debug",
        &layout,
        &module,
        "fs_ao",
        &[target(crate::frame::COLOR_FORMAT)],
    )
    .build(gpu)
}

impl Pipelines {
    fn new(gpu: &Gpu, layouts: &FrameLayouts, method: &str, debug: bool) -> Pipelines {
        let fs = wgpu::ShaderStages::FRAGMENT;
        let uniform = uniform_entry::<SsaoGpu>(0, fs);
        let raw = texture_entry(
            1,
            wgpu::TextureSampleType::Float { filterable: false },
            wgpu::TextureViewDimension::D2,
        );
        let uniform_layout = bind_group_layout(gpu, "ssao", &[uniform]);
        let blur_layout = bind_group_layout(gpu, "ssao blur", &[uniform, raw]);
        let module = gpu.shader("ssao", &source());
        let targets = [target(VISIBILITY_FORMAT)];
        let build = |label, group2: &wgpu::BindGroupLayout, fragment| {
            let layout = pipeline_layout(
                gpu,
                label,
                &[
                    Some(&layouts.frame),
                    Some(&layouts.gbuffer),
                    Some(group2),
                    Some(&layouts.depth),
                ],
            );
            PipelineDesc::fullscreen(label, &layout, &module, fragment, &targets).build(gpu)
        };
        Pipelines {
            ssao: build("screen-space ao", &uniform_layout, method),
            blur: build("ssao blur", &blur_layout, "fs_blur"),
            uniform_layout,
            blur_layout,
            debug: debug.then(|| debug_pipeline(gpu, layouts)),
        }
    }
}

/// The raw AO target and the bind groups over it, kept while the image size stays.
struct Raw {
    size: (u32, u32),
    view: wgpu::TextureView,
    blur_group: wgpu::BindGroup,
}

/// What the method's pass is given: its fragment entry point, its count (kernel points or pairs),
/// and its shape.
struct Method {
    name: &'static str,
    entry: &'static str,
    count: u32,
    radius_scale: f32,
    /// Fractions of the radius.
    bias: f32,
    separation: f32,
    intensity: f32,
    debug: bool,
}

/// Both screen-space AO techniques: the [`Method`]'s settings, the kernel, pipelines, the
/// uniform and the raw (unblurred) target.
struct ScreenAo {
    m: Method,
    kernel: Vec<Vec3>,
    p: Pipelines,
    uniform: wgpu::Buffer,
    group: wgpu::BindGroup,
    raw: Option<Raw>,
}

fn create_ssao(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    let p = SsaoParams::from_params(params)?;
    let m = Method {
        name: "ssao",
        entry: "fs_ssao",
        count: p.samples,
        radius_scale: p.radius_scale,
        bias: p.bias,
        separation: 1.0,
        intensity: p.intensity,
        debug: p.debug == AoDebug::Ao,
    };
    create(gpu, layouts, m)
}

fn create_height(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    let p = HeightParams::from_params(params)?;
    let m = Method {
        name: "ssao-height",
        entry: "fs_height",
        count: p.pairs,
        radius_scale: p.radius_scale,
        bias: p.min_height,
        separation: p.separation,
        intensity: p.intensity,
        debug: p.debug == AoDebug::Ao,
    };
    create(gpu, layouts, m)
}

fn create(gpu: &Gpu, layouts: &FrameLayouts, m: Method) -> Result<Box<dyn Technique>, RenderError> {
    let p = Pipelines::new(gpu, layouts, m.entry, m.debug);
    let uniform = gpu.create_buffer(&wgpu::BufferDescriptor {
        label: Some("ssao"),
        size: size_of::<SsaoGpu>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let group = gpu.bind_group("ssao", &p.uniform_layout, &[uniform.as_entire_binding()]);
    Ok(Box::new(ScreenAo {
        kernel: kernel(m.count as usize),
        m,
        p,
        uniform,
        group,
        raw: None,
    }))
}

impl Technique for ScreenAo {
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        let gpu = ctx.gpu;
        let size = (ctx.view.width, ctx.view.height);
        if self.raw.as_ref().is_none_or(|r| r.size != size) {
            let tex = read_back_target(gpu, "raw ssao", size, 1, VISIBILITY_FORMAT);
            let view = tex.create_view(&Default::default());
            let blur_group = gpu.bind_group(
                "ssao blur",
                &self.p.blur_layout,
                &[
                    self.uniform.as_entire_binding(),
                    wgpu::BindingResource::TextureView(&view),
                ],
            );
            self.raw = Some(Raw {
                size,
                view,
                blur_group,
            });
        }
        let m = &self.m;
        let radius = m.radius_scale * ctx.scene.scene.ao_radius();
        let mut kernel = [[0.0f32; 4]; MAX_KERNEL];
        for (k, v) in kernel.iter_mut().zip(&self.kernel) {
            *k = v.extend(0.0).to_array();
        }
        let u = SsaoGpu {
            view: ctx.view.view.to_cols_array_2d(),
            proj: ctx.view.proj.to_cols_array_2d(),
            kernel,
            shape: [m.count as f32, radius, m.bias * radius, m.intensity],
            extra: [m.separation * radius, 0.0, 0.0, 0.0],
        };
        gpu.queue
            .write_buffer(&self.uniform, 0, bytemuck::bytes_of(&u));
        Ok(())
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        let Some(raw) = &self.raw else {
            return;
        };
        let prof = ctx.profiler;
        let s = prof.begin(enc, format!("{}: samples", self.m.name));
        {
            let mut pass = colour_pass(enc, "ssao", &raw.view, None);
            pass.set_pipeline(&self.p.ssao);
            pass.set_bind_group(group::FRAME, ctx.bindings.frame, &[]);
            pass.set_bind_group(group::GBUFFER, ctx.bindings.gbuffer, &[]);
            pass.set_bind_group(2, &self.group, &[]);
            pass.set_bind_group(3, ctx.bindings.depth, &[]);
            pass.draw(0..3, 0..1);
        }
        prof.end(enc, s);
        let s = prof.begin(enc, format!("{}: 4x4 blur", self.m.name));
        {
            let mut pass = colour_pass(enc, "ssao blur", ctx.targets.ambient, None);
            pass.set_pipeline(&self.p.blur);
            pass.set_bind_group(group::FRAME, ctx.bindings.frame, &[]);
            pass.set_bind_group(group::GBUFFER, ctx.bindings.gbuffer, &[]);
            pass.set_bind_group(2, &raw.blur_group, &[]);
            pass.set_bind_group(3, ctx.bindings.depth, &[]);
            pass.draw(0..3, 0..1);
        }
        prof.end(enc, s);
    }

    fn overlay(
        &self,
        ctx: &FrameContext,
        enc: &mut wgpu::CommandEncoder,
        color: &wgpu::TextureView,
    ) {
        if let Some(pipeline) = &self.p.debug {
            draw_ao_debug(pipeline, ctx, enc, color);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The kernel lies in the unit hemisphere above the tangent plane, crowds the centre (the
    /// first quarter of it within 0.2 of it), and is the same on every call.
    #[test]
    fn the_kernel_fills_the_hemisphere_towards_its_centre() {
        let k = kernel(32);
        assert!(k.iter().all(|v| v.z >= 0.0 && v.length() <= 1.0 + 1e-6));
        assert!(k[..8].iter().all(|v| v.length() <= 0.2), "{:?}", &k[..8]);
        assert_eq!(k, kernel(32));
    }
}
