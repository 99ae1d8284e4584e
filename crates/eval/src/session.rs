//! One evaluation session per scene and view: the renderer and the scene on the GPU, the
//! G-buffer drawn once, the BVH built once, and each reference traced once, the first time a
//! technique needs it (hard, area, ambient occlusion), then any number of technique runs
//! scored against them.

use std::collections::HashMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Instant;

use anyhow::{Result, bail};
use penumbra_metrics::score::{
    VisibilityScore, ambient_only_image, facing_mask, score, score_zones,
};
use penumbra_reference::{
    AmbientOcclusion, Area, Falloff, GeometricSurfaces, Hard, Surfaces, Tracer, facet_planes,
    in_terminator_band, trace_frame_until,
};
use penumbra_render::{
    FrameOutput, FrameRequest, Gpu, Params, Reference, Renderer, SceneGpu, Scored, Technique,
    TechniqueInfo, View,
};
use penumbra_scene::Scene;

use crate::given::GivenVisibility;
use crate::progress::bar;

/// Seed of the reference's sample patterns (fixed: the same command gives the same numbers).
pub const SEED: u64 = 0x5EED_5EED_0F5A_D0D0;

pub use penumbra_scene::AO_RADIUS_FRACTION;

/// How the truth's rays start, as every JSON header states it (`"origin"`): the rasterised
/// point snapped onto the facet drawn there, the facet's normal turned toward the camera, the
/// facet's own shadow where the light is below its plane, Wächter & Binder's offset
/// (`penumbra_reference::geometric`).
pub const ORIGIN: &str = "geometric";

/// The origin's offset as the JSON header states it.
pub const RAY_OFFSET: &str = "Wachter & Binder (Ray Tracing Gems ch. 6): 256 ULPs x the facet normal per coordinate, 1/65536 x normal where |coordinate| < 1/32";

/// A frame's surfaces as the truth traces them ([`GeometricSurfaces`]): its points snapped onto
/// the facets drawn there (`tris`: the scene's `triangles_ws()`, the G-buffer's triangle ids
/// index it), seen from the view's camera.
pub fn geometric_surfaces(
    tris: &[[glam::Vec3; 3]],
    view: &View,
    frame: &FrameOutput,
) -> GeometricSurfaces {
    GeometricSurfaces::new(
        &facet_planes(tris),
        view.camera.position_ws,
        &frame.position,
        &frame.triangle,
    )
}

/// How ambient occlusion is defined for a session (TECHNIQUES.md §6): the reference and every
/// AO technique use the same radius and falloff. What the command line gives wins over the
/// scene's `[ambient_occlusion]`; what neither gives is the default.
#[derive(Clone, Debug, PartialEq)]
pub struct AoSettings {
    /// World units; None: the scene's, else [`AO_RADIUS_FRACTION`] of its diagonal.
    pub radius: Option<f32>,
    /// `step`, `linear`, `sqrt` or `exp` ([`Falloff::NAMES`]); None: the scene's, else linear.
    pub falloff: Option<String>,
    /// Cosine-weighted rays per pixel.
    pub samples: u32,
}

impl Default for AoSettings {
    fn default() -> AoSettings {
        AoSettings {
            radius: None,
            falloff: None,
            samples: 64,
        }
    }
}

impl AoSettings {
    /// The scene's AO definition with these settings over it, every part resolved.
    pub fn resolve(&self, scene: &Scene) -> (f32, String) {
        let radius = self.radius.unwrap_or_else(|| scene.ao_radius());
        let falloff = self
            .falloff
            .clone()
            .unwrap_or_else(|| scene.ao_falloff().to_string());
        (radius, falloff)
    }

    /// The falloff for a scene: the radius resolved, the name checked.
    pub fn falloff_for(&self, scene: &Scene) -> Result<Falloff> {
        let (radius, name) = self.resolve(scene);
        if !(radius.is_finite() && radius > 0.0) {
            bail!("--ao-radius {radius}: must be a positive, finite distance");
        }
        Falloff::named(&name, radius).ok_or_else(|| {
            anyhow::anyhow!(
                "--ao-falloff {name}: valid falloffs are {}",
                Falloff::NAMES.join(", ")
            )
        })
    }
}

/// What a [`Session`] is made with: the view's size, the references' sampling, the AO
/// definition, and how it reports progress.
#[derive(Clone, Debug)]
pub struct SessionOptions {
    /// The view's width in pixels (every frame, reference and image of the session).
    pub width: u32,
    /// The view's height in pixels.
    pub height: u32,
    /// Stratified samples per light for the area reference.
    pub samples: u32,
    /// How ambient occlusion is defined for the reference and every AO technique.
    pub ao: AoSettings,
    /// Details on stderr: the BVH's build time, each reference's rays and time, each run's
    /// time and the technique's notes.
    pub verbose: bool,
    /// A live session's progress and cancel (the viewer's truth on a background thread);
    /// None: a terminal progress bar, never cancelled.
    pub live: Option<Live>,
}

/// What a session traced on another thread shares with the thread that waits for it.
#[derive(Clone, Debug, Default)]
pub struct Live {
    /// Rows traced so far, over every reference the session traced.
    pub rows: Arc<AtomicU64>,
    /// Set to stop: the trace under way ends early and its reference is an error.
    pub cancel: Arc<AtomicBool>,
}

impl SessionOptions {
    /// Options for a `width` × `height` view with `samples` per light for the area reference,
    /// the default AO definition, quiet, with a terminal progress bar.
    pub fn new(width: u32, height: u32, samples: u32) -> SessionOptions {
        SessionOptions {
            width,
            height,
            samples,
            ao: AoSettings::default(),
            verbose: false,
            live: None,
        }
    }
}

/// A traced reference quantity and the image lit with it.
pub struct Traced {
    /// Pixel-major: one value per light (hard, area) or one per pixel (AO); NaN off surfaces.
    pub values: Vec<f32>,
    pub(crate) image: Vec<u8>,
    pub(crate) ms: f64,
    pub(crate) rays: u64,
}

/// One technique's run: a frame read back and scored, and its cost.
pub struct TechniqueRun {
    /// The technique run.
    pub info: &'static TechniqueInfo,
    pub(crate) params: Params,
    /// The scored frame as read back: its visibility layers (and ambient layer), lit image and
    /// timings; the G-buffer is the session's.
    pub frame: FrameOutput,
    /// Best of the timed frames (the first frame, which compiles pipelines, is not timed).
    pub wall_ms: f64,
    pub(crate) gpu_ms: Option<f64>,
    /// One per light, or one for the ambient layer.
    pub scores: Vec<VisibilityScore>,
    pub(crate) flip_mean: f64,
    /// AO techniques: mean FLIP of the ambient-only image (colour × ambient layer, no direct
    /// light) against the same image with the reference's obscurance.
    pub ao_flip: Option<f64>,
    /// RGBA8 error heat map against the reference on the scored pixels (false shadow magenta,
    /// false light cyan, smaller errors as faint tints over the lit image in grey).
    pub heat_map: Vec<u8>,
}

/// One evaluation session on a scene and view (see the module's text): what every technique
/// run shares and the references scored against, traced once each when first needed.
pub struct Session<'g> {
    pub(crate) gpu: &'g Gpu,
    pub(crate) renderer: Renderer,
    pub(crate) scene_gpu: SceneGpu,
    /// The scene, its AO definition resolved to the session's (as the techniques read it).
    pub scene: Scene,
    pub(crate) view: View,
    /// The options the session was made with.
    pub opts: SessionOptions,
    pub(crate) tracer: Tracer,
    /// The session's AO falloff and radius (world units), resolved from `opts.ao` and the
    /// scene: the AO reference and every AO technique use it.
    pub falloff: Falloff,
    /// The G-buffer every technique shares (same pre-pass): positions, normals, object ids,
    /// triangle ids.
    pub base: FrameOutput,
    /// The surfaces the truth traces from: `base`'s points on their facets, facet normals.
    pub geometric: GeometricSurfaces,
    /// Per light, the surface pixels facing it (shading N·L > 0): the pixels scored.
    pub masks: Vec<Vec<bool>>,
    /// Per light, how many of those are in the terminator band (their facet turned away).
    pub terminator_px: Vec<usize>,
    pub(crate) references: HashMap<Reference, Traced>,
    /// Where this session's time went (seconds by phase: references, builds, frames, scoring,
    /// images), for the report's split.
    pub spent: Spent,
}

/// Seconds spent by phase, in the order first spent.
#[derive(Clone, Debug, Default)]
pub struct Spent(pub Vec<(&'static str, f64)>);

impl Spent {
    /// Adds the time since `start` to `phase`.
    pub fn add(&mut self, phase: &'static str, start: Instant) {
        self.add_secs(phase, start.elapsed().as_secs_f64());
    }

    /// Adds `secs` to `phase`.
    pub fn add_secs(&mut self, phase: &'static str, secs: f64) {
        match self.0.iter_mut().find(|(p, _)| *p == phase) {
            Some((_, s)) => *s += secs,
            None => self.0.push((phase, secs)),
        }
    }

    /// Everything of `other` added in.
    pub fn merge(&mut self, other: &Spent) {
        for (p, s) in &other.0 {
            self.add_secs(p, *s);
        }
    }

    /// Seconds spent on `phase`.
    pub fn of(&self, phase: &str) -> f64 {
        self.0
            .iter()
            .find(|(p, _)| *p == phase)
            .map_or(0.0, |(_, s)| *s)
    }
}

/// One technique's frames over a sweep of its parameters (`tune`, convergence): the instance
/// is kept and given each point's parameters in place (a uniform write, new maps) where it can
/// take them, else built anew; either way its next frame is a new instance's first.
pub struct Sweep {
    info: &'static TechniqueInfo,
    kept: Option<Box<dyn Technique>>,
}

impl Sweep {
    /// A sweep of `info`.
    pub fn new(info: &'static TechniqueInfo) -> Sweep {
        Sweep { info, kept: None }
    }

    /// [`Session::visibility_frame_timed`] of the sweep's technique with `params`.
    pub fn frame(
        &mut self,
        session: &mut Session,
        params: &Params,
        timed: bool,
    ) -> Result<FrameOutput> {
        let start = Instant::now();
        let layouts = &session.renderer.layouts;
        let mut t = self
            .info
            .reuse_or_build(session.gpu, layouts, self.kept.take(), params)?;
        session.spent.add("technique builds", start);
        let start = Instant::now();
        let frame = session.frame_of(self.info, t.as_mut(), timed);
        session.spent.add("technique frames", start);
        self.kept = Some(t);
        frame
    }
}

impl<'g> Session<'g> {
    /// Draws the scene's G-buffer, builds the reference's BVH and the scored masks; traces
    /// nothing yet. Err: zero samples, an invalid AO radius or falloff, a view larger than the
    /// GPU allows, or a GPU error creating the renderer or drawing the G-buffer.
    pub fn new(gpu: &'g Gpu, scene: &Scene, opts: SessionOptions) -> Result<Session<'g>> {
        if opts.samples == 0 {
            bail!("--samples 0: need at least 1 sample per light");
        }
        let falloff = opts.ao.falloff_for(scene)?;
        // The techniques read the definition from the scene: resolved, as the reference uses it.
        let mut resolved = scene.clone();
        resolved.ambient_occlusion = penumbra_scene::AmbientOcclusion {
            radius: Some(falloff.max_distance()),
            falloff: Some(falloff.name().to_string()),
        };
        let scene = &resolved;
        gpu.check_texture_size("--width/--height", opts.width, opts.height)?;
        let mut renderer = Renderer::new(gpu);
        gpu.check("creating the renderer")?;
        let scene_gpu = SceneGpu::new(gpu, scene);
        let view = View::of_scene(scene, opts.width, opts.height);
        let px = (opts.width * opts.height) as usize;
        let mut lit = GivenVisibility::lit(px, scene.lights.len());
        let base = renderer.render(gpu, &scene_gpu, &view, &mut lit, &FrameRequest::EVERYTHING)?;
        let start = Instant::now();
        let tris = scene.triangles_ws();
        let tracer = Tracer::new(&tris);
        if opts.verbose {
            eprintln!(
                "reference: BVH over {} triangles in {:.0} ms, geometric ray origins",
                scene.triangle_count(),
                start.elapsed().as_secs_f64() * 1e3,
            );
        }
        let geometric = geometric_surfaces(&tris, &view, &base);
        let masks: Vec<Vec<bool>> = scene
            .lights
            .iter()
            .map(|l| facing_mask(&base.position, &base.normal, l))
            .collect();
        let terminator_px = scene
            .lights
            .iter()
            .zip(&masks)
            .map(|(l, m)| terminator_count(&base, &geometric, l, m))
            .collect();
        Ok(Session {
            gpu,
            renderer,
            scene_gpu,
            scene: resolved,
            view,
            opts,
            tracer,
            falloff,
            base,
            geometric,
            masks,
            terminator_px,
            references: HashMap::new(),
            spent: Spent::default(),
        })
    }

    /// The surfaces the truth traces from (geometric: points on facets, facet normals).
    pub fn surfaces(&self) -> Surfaces<'_> {
        self.geometric.surfaces(self.opts.width as usize)
    }

    fn trace(&self, reference: Reference) -> Result<(Vec<f32>, u64, f64)> {
        let live = self.opts.live.clone();
        let pb = match &live {
            Some(_) => indicatif::ProgressBar::hidden(),
            None => bar(
                self.opts.height as u64,
                &format!("tracing {}", reference.name()),
            ),
        };
        let tick = || {
            pb.inc(1);
            if let Some(l) = &live {
                l.rows.fetch_add(1, Ordering::Relaxed);
            }
        };
        let never = AtomicBool::new(false);
        let cancel: &AtomicBool = live.as_ref().map_or(&never, |l| &l.cancel);
        let start = Instant::now();
        let (lights, t, s) = (&self.scene.lights, &self.tracer, self.surfaces());
        let traced = match reference {
            Reference::Hard => trace_frame_until(t, s, &Hard { lights }, &tick, cancel),
            Reference::Area => {
                let e = Area {
                    lights,
                    samples: self.opts.samples,
                    seed: SEED,
                };
                trace_frame_until(t, s, &e, &tick, cancel)
            }
            Reference::Ao => {
                let e = AmbientOcclusion {
                    falloff: self.falloff,
                    samples: self.opts.ao.samples,
                    seed: SEED,
                };
                trace_frame_until(t, s, &e, &tick, cancel)
            }
        };
        pb.finish_and_clear();
        let Some((values, rays)) = traced else {
            bail!("tracing the {} reference: cancelled", reference.name());
        };
        Ok((values, rays, start.elapsed().as_secs_f64() * 1e3))
    }

    /// The reference, traced (and lit) the first time it is asked for.
    pub fn reference(&mut self, reference: Reference) -> Result<&Traced> {
        if !self.references.contains_key(&reference) {
            let start = Instant::now();
            let (values, rays, ms) = self.trace(reference)?;
            if self.opts.verbose {
                eprintln!(
                    "reference {}: {:.1} Mrays in {ms:.0} ms ({:.1} Mrays/s)",
                    reference.name(),
                    rays as f64 * 1e-6,
                    rays as f64 / ms.max(1e-9) * 1e-3
                );
            }
            let px = (self.opts.width * self.opts.height) as usize;
            let mut given = match reference {
                Reference::Ao => GivenVisibility::new(
                    vec![1.0; px * self.scene.lights.len()],
                    Some(values.clone()),
                ),
                _ => GivenVisibility::new(values.clone(), None),
            };
            let image = self
                .renderer
                .render(
                    self.gpu,
                    &self.scene_gpu,
                    &self.view,
                    &mut given,
                    &FrameRequest::EVERYTHING,
                )?
                .color;
            self.references.insert(
                reference,
                Traced {
                    values,
                    image,
                    ms,
                    rays,
                },
            );
            self.spent.add("references", start);
        }
        Ok(&self.references[&reference])
    }

    /// Every surface pixel: the pixels an ambient layer is scored on.
    pub fn masks_ambient(&self) -> Vec<bool> {
        self.base.position.iter().map(|p| !p[0].is_nan()).collect()
    }

    /// The session's image lit with given visibilities (and AO) in place of a technique's.
    pub fn image_with(&mut self, given: &mut GivenVisibility) -> Result<Vec<u8>> {
        Ok(self
            .renderer
            .render(
                self.gpu,
                &self.scene_gpu,
                &self.view,
                given,
                &FrameRequest::EVERYTHING,
            )?
            .color)
    }

    /// The references traced so far.
    pub fn traced(&self) -> impl Iterator<Item = (Reference, &Traced)> {
        self.references.iter().map(|(r, t)| (*r, t))
    }

    /// The pixels a technique is scored on, per light (or one mask for the ambient layer):
    /// those facing the light (every surface pixel for AO), and for a technique defined on
    /// plane receivers only (`planar`), those of the scene's flat objects.
    pub fn masks_for(&self, info: &TechniqueInfo) -> Vec<Vec<bool>> {
        let masks = if info.reference.is_ambient() {
            vec![self.masks_ambient()]
        } else {
            self.masks.clone()
        };
        match info.scored {
            Scored::Surfaces => masks,
            Scored::PlaneReceivers => {
                let flat: Vec<bool> = self
                    .scene
                    .objects
                    .iter()
                    .map(|o| o.flat_plane().is_some())
                    .collect();
                let on_flat: Vec<bool> = self
                    .base
                    .object_id
                    .iter()
                    .map(|&id| flat.get(id as usize).copied().unwrap_or(false))
                    .collect();
                masks
                    .iter()
                    .map(|m| m.iter().zip(&on_flat).map(|(a, b)| *a && *b).collect())
                    .collect()
            }
        }
    }

    /// Scores of a frame against the technique's reference, on its scored pixels: one per
    /// light, or one for the ambient layer. Soft techniques get the penumbra zones too (the
    /// hard reference splits the area reference's penumbra into inner and outer).
    pub fn scores(
        &mut self,
        info: &TechniqueInfo,
        frame: &FrameOutput,
    ) -> Result<Vec<VisibilityScore>> {
        self.scores_against(info, info.reference, frame)
    }

    /// [`Session::scores`] against the reference a run with `params` is scored against
    /// ([`TechniqueInfo::reference_for`]: `ray-traced` at one sample, the hard one).
    pub fn scores_for(
        &mut self,
        info: &TechniqueInfo,
        params: &Params,
        frame: &FrameOutput,
    ) -> Result<Vec<VisibilityScore>> {
        self.scores_against(info, info.reference_for(params), frame)
    }

    fn scores_against(
        &mut self,
        info: &TechniqueInfo,
        against: Reference,
        frame: &FrameOutput,
    ) -> Result<Vec<VisibilityScore>> {
        let masks = self.masks_for(info);
        let lights = self.scene.lights.len();
        let zones = against == Reference::Area;
        if zones {
            self.reference(Reference::Hard)?;
        }
        self.reference(against)?;
        let reference = &self.references[&against].values;
        let hard = zones.then(|| self.references[&Reference::Hard].values.as_slice());
        Ok(if against.is_ambient() {
            vec![score(&frame.ambient, reference, &masks[0], 1, 0)]
        } else {
            (0..lights)
                .map(|l| score_zones(&frame.visibility, reference, hard, &masks[l], lights, l))
                .collect()
        })
    }

    /// One frame of a technique, read back, untimed (a new instance of it).
    pub fn frame(&mut self, info: &TechniqueInfo, params: &Params) -> Result<FrameOutput> {
        let mut t = info.build(self.gpu, &self.renderer.layouts, params)?;
        Ok(self.renderer.render(
            self.gpu,
            &self.scene_gpu,
            &self.view,
            t.as_mut(),
            &FrameRequest::EVERYTHING,
        )?)
    }

    /// One frame of a technique with only what scoring needs read back (the lights' layers, no
    /// lighting pass, the session's G-buffer reused; everything for an AO technique, whose
    /// ambient layer is read with the lit image).
    pub fn visibility_frame(
        &mut self,
        info: &TechniqueInfo,
        params: &Params,
    ) -> Result<FrameOutput> {
        self.visibility_frame_timed(info, params, false)
    }

    /// [`Session::visibility_frame`], with the GPU's timings (`gpu_ms`, `stages`) when `timed`.
    pub fn visibility_frame_timed(
        &mut self,
        info: &TechniqueInfo,
        params: &Params,
        timed: bool,
    ) -> Result<FrameOutput> {
        let mut t = info.build(self.gpu, &self.renderer.layouts, params)?;
        self.frame_of(info, t.as_mut(), timed)
    }

    /// One frame of `t` (an instance of `info`): only what scoring needs read back, see
    /// [`Session::visibility_frame`].
    pub fn frame_of(
        &mut self,
        info: &TechniqueInfo,
        t: &mut dyn Technique,
        timed: bool,
    ) -> Result<FrameOutput> {
        let request = if info.reference.is_ambient() {
            FrameRequest::EVERYTHING
        } else {
            FrameRequest {
                timings: timed,
                ..FrameRequest::reading(penumbra_render::Read::Visibility)
            }
        };
        Ok(self
            .renderer
            .render(self.gpu, &self.scene_gpu, &self.view, t, &request)?)
    }

    /// The ambient-only image of `ambient` (a technique's layer or the AO reference's values)
    /// over `frame`'s surfaces: each pixel's object colour times it, no direct light.
    pub fn ambient_only(&self, frame: &FrameOutput, ambient: &[f32]) -> Vec<u8> {
        let albedo: Vec<Option<[f32; 3]>> = frame
            .object_id
            .iter()
            .map(|&id| {
                self.scene
                    .objects
                    .get(id as usize)
                    .map(|o| o.color.to_array())
            })
            .collect();
        ambient_only_image(&albedo, ambient)
    }
}

/// The scored pixels (`mask`) of `frame` in light's terminator band: the shading normal faces
/// the light, the facet under the pixel does not ([`in_terminator_band`]).
pub fn terminator_count(
    frame: &FrameOutput,
    geometric: &GeometricSurfaces,
    light: &penumbra_scene::Light,
    mask: &[bool],
) -> usize {
    mask.iter()
        .enumerate()
        .filter(|&(i, &m)| {
            // The direction from the G-buffer's own point, as the mask's test takes it.
            let p = glam::Vec3::from(frame.position[i]);
            m && geometric.normal(i).is_finite()
                && in_terminator_band(
                    glam::Vec3::from(frame.normal[i]),
                    geometric.normal(i),
                    light.dir_to_light(p),
                )
        })
        .count()
}
