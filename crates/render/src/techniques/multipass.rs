//! `multipass`: the area light as the average of many hard shadows (Heckbert & Herf 1997;
//! TECHNIQUES.md §5), the brute-force reference on the GPU. Each light becomes `samples` hard
//! lights on its emitter (a sphere light: points on the disc facing the scene's centre,
//! stratified by area; the sun: directions in its cone, stratified by solid angle), all drawn
//! by the `base` hard technique (`shadow-volumes`: exact; `shadow-map`), which counts the
//! samples that light each point into one layer per light (additive blending: counts up to
//! 2048 are exact in the layers' f16); a resolve pass divides by `samples`.
//!
//! Models umbra, inner and outer penumbra, converging to the area reference as `samples`
//! grows; N samples give at most N + 1 levels (bands where copies of a shadow lie more than a
//! pixel apart). Cost: `samples` times the base technique's per light.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use penumbra_reference::{Cone, concentric_disc, stratified_with};
use penumbra_scene::{Light, LightKind};

use crate::error::RenderError;
use crate::frame::{FrameContext, FrameLayouts, VISIBILITY_FORMAT, VisibilityTargets};
use crate::gpu::Gpu;
use crate::params::{ParamSet, ParamSpec, Params};
use crate::pass::{
    PipelineDesc, UniformRing, bind_group_layout, colour_pass, dynamic_uniform_entry,
    pipeline_layout, read_back_target, target, texture_entry,
};
use crate::profiler::Profiler;
use crate::shared::SharedStruct;
use crate::technique::{
    Reference, Scored, TeachingView, Technique, TechniqueInfo, ViewSection, ViewSet,
};
use crate::techniques::{shadow_map, shadow_volumes};

crate::choice! {
    /// `base` of MultipassParams.
    pub enum MultipassBase {
        /// `shadow-volumes`.
        ShadowVolumes = "shadow-volumes",
        /// `shadow-map`.
        ShadowMap = "shadow-map",
    }
}

crate::param_set! {
    /// The technique's parameters.
    pub struct MultipassParams {
        samples: u32 = "64", Int(1, 1024), "hard shadows per light, from points stratified over the emitter";
        base: MultipassBase = "shadow-volumes", Choice, "the hard technique drawn per sample: shadow-volumes (exact) or shadow-map";
        map_size: u32 = "1024", Int(16, 16384), "base=shadow-map: the map's width and height in texels";
    }
}

/// Its declarations.
pub const PARAMS: &[ParamSpec] = MultipassParams::SPECS;

/// `multipass`'s registry entry: soft, converging to the area reference it is scored against,
/// with the convergence over `samples` as its teaching view.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "multipass",
    description: "multi-pass area light: the average of N hard shadows from points on the emitter (soft, converges to the truth)",
    reference: Reference::Area,
    scored: Scored::Surfaces,
    samples_choose_reference: false,
    zone_note: None,
    params: PARAMS,
    create,
    shaders,
    structs: &[RESOLVE_STRUCT],
    views: &[TeachingView {
        slug: "convergence",
        caption: "multipass (base shadow-volumes) with N = 1, 4, 16, 64, 256 samples per light: penumbra MAE against the area reference, and the cost",
        section: ViewSection::Convergence {
            param: "samples",
            values: &[1, 4, 16, 64, 256],
        },
        from_tuned: false,
        scene: None,
        sets: &[ViewSet::Value("base=shadow-volumes")],
    }],
};

fn source() -> String {
    crate::shaders::compose(&[
        crate::shaders::VIEW,
        include_str!("../shaders/multipass/resolve.wgsl"),
    ])
}

fn shaders() -> Vec<(&'static str, String)> {
    vec![("resolve", source())]
}

/// Matches `Resolve` in `shaders/multipass/resolve.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct ResolveGpu {
    /// The light's layer of the count array (and of the visibility array it resolves into).
    pub layer: u32,
    /// 1 / the samples per light: turns the count of lit samples into a visibility in [0, 1].
    pub inv_samples: f32,
    /// Padding to 16 bytes; 0.
    pub _pad0: u32,
    /// Padding to 16 bytes; 0.
    pub _pad1: u32,
}

/// [`ResolveGpu`]'s layout, checked against `Resolve` in `resolve.wgsl`.
pub const RESOLVE_STRUCT: SharedStruct = crate::shared::shared_struct!(ResolveGpu as "Resolve" {
    layer, inv_samples, _pad0, _pad1
});

/// A small deterministic generator (SplitMix64) for the samples' jitter.
struct Jitter(u64);

impl Jitter {
    fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// `n` hard lights on the emitter of `light` (light number `index`, for the jitter's seed):
/// points on the disc through its centre facing `centre` (point and spot lights, which cast
/// as point lights), or directions in the sun's cone.
pub fn sample_lights(light: &Light, index: usize, n: u32, centre: Vec3) -> Vec<Light> {
    let mut rng = Jitter(0x5EED_0000 ^ (index as u64).wrapping_mul(0x1000_0000_01B3));
    let hard = |kind, position_ws, direction_ws| Light {
        kind,
        position_ws,
        direction_ws,
        radius: 0.0,
        angular_radius_deg: 0.0,
        ..light.clone()
    };
    // The sun's cone, or the disc's frame (facing the scene's centre): the same for every sample.
    let sun = Cone::of_sun(light);
    let (t, b) = (centre - light.position_ws)
        .normalize_or(Vec3::NEG_Y)
        .any_orthonormal_pair();
    (0..n)
        .map(|i| {
            let (u, v) = stratified_with(i, n, (rng.next(), rng.next()));
            match light.kind {
                LightKind::Directional => hard(
                    LightKind::Directional,
                    light.position_ws,
                    -sun.direction((u, v)),
                ),
                _ => {
                    let (x, y) = concentric_disc(u, v);
                    let p = light.position_ws + (t * x + b * y) * light.radius;
                    hard(LightKind::Point, p, light.direction_ws)
                }
            }
        })
        .collect()
}

/// The count layers (one per light, and a spare: GL takes a one-layer array for a 2-D
/// texture), kept while the image size and light count stay.
struct Counts {
    key: (u32, u32, usize),
    texture: wgpu::Texture,
    views: Vec<wgpu::TextureView>,
    array: wgpu::TextureView,
}

impl Counts {
    fn new(gpu: &Gpu, width: u32, height: u32, lights: usize) -> Counts {
        let layers = (lights as u32 + 1).max(2);
        let texture = read_back_target(
            gpu,
            "multipass counts",
            (width, height),
            layers,
            VISIBILITY_FORMAT,
        );
        let views = (0..=lights as u32)
            .map(|i| {
                texture.create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: i,
                    array_layer_count: Some(1),
                    ..Default::default()
                })
            })
            .collect();
        let array = texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        Counts {
            key: (width, height, lights),
            texture,
            views,
            array,
        }
    }
}

/// The technique: the hard base technique run once per sample light, its counts per light,
/// and the resolve pass that divides them by the samples.
struct Multipass {
    samples: u32,
    base_name: &'static str,
    base: Box<dyn Technique>,
    /// This frame's sample lights (`samples` per light, light-major) and the layer of each.
    lights: Vec<Light>,
    layer_of: Vec<u32>,
    counts: Option<Counts>,
    layout: wgpu::BindGroupLayout,
    resolve: wgpu::RenderPipeline,
    uniforms: UniformRing<ResolveGpu>,
    /// Over `uniforms` and the counts (made again when either is).
    bind_group: Option<wgpu::BindGroup>,
    /// The base technique's own scopes are not listed: it runs once per sample.
    silent: Profiler,
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    let p = MultipassParams::from_params(params)?;
    let (base_info, base_params) = match p.base {
        MultipassBase::ShadowMap => {
            let mut sm = shadow_map::ShadowMapParams::defaults();
            sm.map.map_size = p.map_size;
            (&shadow_map::INFO, sm.to_params())
        }
        MultipassBase::ShadowVolumes => (
            &shadow_volumes::INFO,
            shadow_volumes::ShadowVolumesParams::defaults().to_params(),
        ),
    };
    let base = base_info.build(gpu, layouts, &base_params)?;
    debug_assert!(base.accumulates());
    let layout = bind_group_layout(
        gpu,
        "multipass resolve",
        &[
            dynamic_uniform_entry::<ResolveGpu>(0, wgpu::ShaderStages::FRAGMENT),
            texture_entry(
                1,
                wgpu::TextureSampleType::Float { filterable: false },
                wgpu::TextureViewDimension::D2Array,
            ),
        ],
    );
    let module = gpu.shader("multipass resolve", &source());
    let pl = pipeline_layout(gpu, "multipass resolve", &[Some(&layout)]);
    let resolve = PipelineDesc {
        label: "multipass resolve",
        layout: &pl,
        module: &module,
        vertex: "vs_fullscreen",
        buffers: &[],
        primitive: Default::default(),
        depth_stencil: None,
        fragment: Some("fs_resolve"),
        targets: &[target(VISIBILITY_FORMAT)],
    }
    .build(gpu);
    Ok(Box::new(Multipass {
        samples: p.samples,
        base_name: base_info.name,
        base,
        lights: Vec::new(),
        layer_of: Vec::new(),
        counts: None,
        layout,
        resolve,
        uniforms: UniformRing::new(gpu, "multipass resolve", 1),
        bind_group: None,
        silent: Profiler::silent(),
    }))
}

/// The frame as the base technique sees it: the sample lights, counting into the count
/// layers.
fn base_context<'a>(
    ctx: &FrameContext<'a>,
    lights: &'a [Light],
    layer_of: &'a [u32],
    counts: &'a Counts,
    silent: &'a Profiler,
) -> FrameContext<'a> {
    FrameContext {
        gpu: ctx.gpu,
        scene: ctx.scene,
        lights,
        light_layers: Some(layer_of),
        accumulate: true,
        view: ctx.view,
        camera: ctx.camera,
        shadow_camera: ctx.shadow_camera,
        layouts: ctx.layouts,
        bindings: ctx.bindings,
        depth_stencil: ctx.depth_stencil,
        targets: VisibilityTargets {
            layers: &counts.views,
            texture: &counts.texture,
            storage: None,
            ..ctx.targets
        },
        surface_points: None,
        surface_pixels: None,
        profiler: silent,
    }
}

impl Technique for Multipass {
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        let gpu = ctx.gpu;
        let centre = ctx.scene.bounds_ws.center();
        self.lights.clear();
        self.layer_of.clear();
        for (i, light) in ctx.lights.iter().enumerate() {
            self.lights
                .extend(sample_lights(light, i, self.samples, centre));
            self.layer_of
                .extend(std::iter::repeat_n(i as u32, self.samples as usize));
        }
        let key = (ctx.view.width, ctx.view.height, ctx.lights.len());
        let mut rebind = self.bind_group.is_none();
        if self.counts.as_ref().is_none_or(|c| c.key != key) {
            self.counts = Some(Counts::new(gpu, key.0, key.1, key.2));
            rebind = true;
        }
        let inv = 1.0 / self.samples as f32;
        let uniforms: Vec<ResolveGpu> = (0..ctx.lights.len() as u32)
            .map(|layer| ResolveGpu {
                layer,
                inv_samples: inv,
                _pad0: 0,
                _pad1: 0,
            })
            .collect();
        rebind |= self.uniforms.write(gpu, &uniforms);
        let Some(counts) = &self.counts else {
            return Ok(());
        };
        if rebind {
            self.bind_group = Some(gpu.bind_group(
                "multipass resolve",
                &self.layout,
                &[
                    self.uniforms.binding(),
                    wgpu::BindingResource::TextureView(&counts.array),
                ],
            ));
        }
        let sub = base_context(ctx, &self.lights, &self.layer_of, counts, &self.silent);
        self.base.prepare(&sub)
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        let (Some(counts), Some(bg)) = (&self.counts, &self.bind_group) else {
            return;
        };
        let lights = ctx.lights.len();
        let s = ctx.profiler.begin(
            enc,
            format!(
                "{} hard shadows ({}) x {lights} lights, counted",
                self.samples, self.base_name
            ),
        );
        for v in &counts.views[..lights] {
            colour_pass(
                enc,
                "multipass clear counts",
                v,
                Some(wgpu::Color::TRANSPARENT),
            );
        }
        let sub = base_context(ctx, &self.lights, &self.layer_of, counts, &self.silent);
        self.base.record(&sub, enc);
        ctx.profiler.end(enc, s);
        let s = ctx.profiler.begin(enc, "resolve");
        for l in 0..lights {
            let mut pass = colour_pass(enc, "multipass resolve", ctx.layer(l), None);
            pass.set_pipeline(&self.resolve);
            pass.set_bind_group(0, bg, &[self.uniforms.offset(l)]);
            pass.draw(0..3, 0..1);
        }
        ctx.profiler.end(enc, s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sphere_light(radius: f32) -> Light {
        Light {
            kind: LightKind::Point,
            position_ws: Vec3::new(1.0, 5.0, -2.0),
            direction_ws: Vec3::NEG_Y,
            radius,
            angular_radius_deg: 0.0,
            cone_angle_deg: 30.0,
            intensity: 1.0,
            color: Vec3::ONE,
        }
    }

    /// A sphere light's samples lie on the disc through its centre facing the scene's centre,
    /// within its radius, spread over it (their mean near the centre, none twice), hard, and
    /// the same every time.
    #[test]
    fn sphere_samples_cover_the_disc_facing_the_scene() {
        let light = sphere_light(0.4);
        let centre = Vec3::new(0.0, 0.0, 0.0);
        let s = sample_lights(&light, 0, 64, centre);
        assert_eq!(s.len(), 64);
        let normal = (centre - light.position_ws).normalize();
        let mut mean = Vec3::ZERO;
        for l in &s {
            let d = l.position_ws - light.position_ws;
            assert!(d.dot(normal).abs() < 1e-5, "on the disc");
            assert!(d.length() <= 0.4 + 1e-5, "within the radius");
            assert_eq!((l.radius, l.kind), (0.0, LightKind::Point));
            mean += d / 64.0;
        }
        assert!(mean.length() < 0.05, "spread evenly: mean offset {mean}");
        let far = s
            .iter()
            .filter(|l| l.position_ws.distance(light.position_ws) > 0.3)
            .count();
        assert!(far > 10, "reaching the rim: {far}");
        let again = sample_lights(&light, 0, 64, centre);
        assert!(
            s.iter()
                .zip(&again)
                .all(|(a, b)| a.position_ws == b.position_ws)
        );
    }

    /// A sun's samples are directions within its angular radius of its own, hard.
    #[test]
    fn sun_samples_stay_in_its_cone() {
        let sun = Light {
            kind: LightKind::Directional,
            direction_ws: Vec3::new(0.3, -1.0, 0.2).normalize(),
            angular_radius_deg: 1.0,
            radius: 0.0,
            ..sphere_light(0.0)
        };
        let s = sample_lights(&sun, 1, 16, Vec3::ZERO);
        let cos_max = 1.0f32.to_radians().cos();
        let mut widest = 1.0f32;
        for l in &s {
            let c = l.direction_ws.dot(sun.direction_ws);
            assert!(c >= cos_max - 1e-6, "{c}");
            assert_eq!(l.angular_radius_deg, 0.0);
            widest = widest.min(c);
        }
        assert!(
            widest < 1.0 - 0.5 * (1.0 - cos_max),
            "the cone's outer half reached"
        );
    }

    /// A light without extent gives every sample at its centre: multipass is then its base.
    #[test]
    fn a_point_light_gives_identical_samples() {
        let light = sphere_light(0.0);
        let s = sample_lights(&light, 0, 4, Vec3::ZERO);
        assert!(s.iter().all(|l| l.position_ws == light.position_ws));
    }
}
