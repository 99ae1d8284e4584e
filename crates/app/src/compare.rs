//! `penumbra compare`: render a scene with techniques, trace the reference for the very same
//! surface points, and score each technique per light.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use penumbra_metrics::score::{VisibilityScore, facing_mask, flip_mean, heat_map, score};
use penumbra_metrics::{write_atomic, write_npy_f32, write_png_rgba8};
use penumbra_reference::{Quantity, Surfaces, Tracer, trace_frame};
use penumbra_render::techniques::given::GivenVisibility;
use penumbra_render::{
    FrameOutput, Gpu, Params, Renderer, SceneGpu, Scored, ShadowKind, TechniqueInfo,
};
use penumbra_scene::Scene;
use serde_json::{Value, json};

/// Seed of the reference's sample patterns (fixed: the same command gives the same numbers).
pub const SEED: u64 = 0x5EED_5EED_0F5A_D0D0;

pub struct CompareOptions<'a> {
    pub techniques: Vec<&'static TechniqueInfo>,
    pub sets: &'a [String],
    pub samples: u32,
    pub width: u32,
    pub height: u32,
    pub verbose: bool,
}

pub struct TechniqueRun {
    pub info: &'static TechniqueInfo,
    pub params: Params,
    pub frame: FrameOutput,
    /// Best of the timed frames (the first, untimed, frame compiles pipelines).
    pub wall_ms: f64,
    pub gpu_ms: Option<f64>,
    pub scores: Vec<VisibilityScore>,
    pub flip_mean: f64,
    pub heat_map: Vec<u8>,
}

pub struct Comparison {
    pub scene: Scene,
    pub width: u32,
    pub height: u32,
    pub samples: u32,
    pub backend: String,
    pub adapter: String,
    pub epsilon: f32,
    pub reference_hard: Vec<f32>,
    pub reference_area: Vec<f32>,
    pub image_hard: Vec<u8>,
    pub image_area: Vec<u8>,
    pub reference_ms: f64,
    pub rays: u64,
    pub runs: Vec<TechniqueRun>,
}

/// Splits `--set` values among the selected techniques: each key goes to the techniques that
/// declare it; a key none of them declares is an error that lists the valid keys.
pub fn split_sets(techniques: &[&'static TechniqueInfo], sets: &[String]) -> Result<Vec<Params>> {
    let key_of = |s: &str| s.split_once('=').map(|(k, _)| k.trim().to_string());
    for s in sets {
        let Some(key) = key_of(s) else {
            bail!("--set {s}: expected key=value");
        };
        if !techniques
            .iter()
            .any(|t| t.params.iter().any(|p| p.name == key))
        {
            let mut valid: Vec<&str> = techniques
                .iter()
                .flat_map(|t| t.params.iter().map(|p| p.name))
                .collect();
            valid.sort();
            valid.dedup();
            let names: Vec<&str> = techniques.iter().map(|t| t.name).collect();
            bail!(
                "--set {s}: technique {} has no parameter \"{key}\"; valid: {}",
                names.join(", "),
                if valid.is_empty() {
                    "(none)".to_string()
                } else {
                    valid.join(", ")
                }
            );
        }
    }
    techniques
        .iter()
        .map(|t| {
            let mine: Vec<String> = sets
                .iter()
                .filter(|s| key_of(s).is_some_and(|k| t.params.iter().any(|p| p.name == k)))
                .cloned()
                .collect();
            Ok(Params::from_sets(t.name, t.params, &mine)?)
        })
        .collect()
}

fn bar(len: u64, msg: &str) -> ProgressBar {
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template("{msg:>22} [{bar:30}] {pos}/{len} {elapsed_precise}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    pb.set_message(msg.to_string());
    pb
}

/// Everything every technique is scored against, prepared once per scene and view: the
/// renderer, the G-buffer's surface points, both references, their lit images and the masks of
/// pixels that face each light.
pub struct Session<'g> {
    pub gpu: &'g Gpu,
    pub renderer: Renderer,
    pub scene_gpu: SceneGpu,
    pub scene: Scene,
    pub width: u32,
    pub height: u32,
    pub samples: u32,
    pub epsilon: f32,
    pub reference_hard: Vec<f32>,
    pub reference_area: Vec<f32>,
    pub image_hard: Vec<u8>,
    pub image_area: Vec<u8>,
    pub masks: Vec<Vec<bool>>,
    pub reference_ms: f64,
    pub rays: u64,
}

impl<'g> Session<'g> {
    pub fn new(
        gpu: &'g Gpu,
        scene: &Scene,
        width: u32,
        height: u32,
        samples: u32,
        verbose: bool,
    ) -> Result<Session<'g>> {
        if samples == 0 {
            bail!("--samples 0: need at least 1 sample per light");
        }
        gpu.check_texture_size("--width/--height", width, height)?;
        let renderer = Renderer::new(gpu);
        gpu.check("creating the renderer")?;
        let scene_gpu = SceneGpu::new(gpu, scene);
        // The G-buffer is the same for every technique (same pre-pass): take it from a plain
        // frame and trace the references from exactly those points.
        let mut given = GivenVisibility::new(Vec::new());
        let lights = scene.lights.len();
        given.visibility = vec![1.0; (width * height) as usize * lights];
        let base = renderer.render(gpu, &scene_gpu, &mut given, width, height)?;

        let start = Instant::now();
        let tracer = Tracer::new(&scene.triangles_ws());
        let pb = bar(2 * height as u64, "tracing reference");
        let tick = || pb.inc(1);
        let surfaces = Surfaces {
            width: width as usize,
            positions: &base.position,
            normals: &base.normal,
        };
        let (reference_hard, rays_h) = trace_frame(
            &tracer,
            &scene.lights,
            surfaces,
            Quantity::Hard,
            SEED,
            &tick,
        );
        let area = Quantity::Area { samples };
        let (reference_area, rays_a) =
            trace_frame(&tracer, &scene.lights, surfaces, area, SEED, &tick);
        pb.finish_and_clear();
        let reference_ms = start.elapsed().as_secs_f64() * 1e3;
        let rays = rays_h + rays_a;
        if verbose {
            eprintln!(
                "reference: {} triangles, {:.1} Mrays in {:.0} ms ({:.1} Mrays/s), epsilon {:.2e}",
                scene.triangle_count(),
                rays as f64 * 1e-6,
                reference_ms,
                rays as f64 / reference_ms * 1e-3,
                tracer.epsilon
            );
        }
        let relight = |vis: &[f32]| -> Result<Vec<u8>> {
            let mut given = GivenVisibility::new(vis.to_vec());
            Ok(renderer
                .render(gpu, &scene_gpu, &mut given, width, height)?
                .color)
        };
        let image_hard = relight(&reference_hard)?;
        let image_area = relight(&reference_area)?;
        let masks = scene
            .lights
            .iter()
            .map(|l| facing_mask(&base.position, &base.normal, l))
            .collect();
        Ok(Session {
            gpu,
            renderer,
            scene_gpu,
            scene: scene.clone(),
            width,
            height,
            samples,
            epsilon: tracer.epsilon,
            reference_hard,
            reference_area,
            image_hard,
            image_area,
            masks,
            reference_ms,
            rays,
        })
    }

    /// The reference a technique is scored against, and its lit image.
    pub fn reference_for(&self, kind: ShadowKind) -> (&[f32], &[u8]) {
        match kind {
            ShadowKind::Hard => (&self.reference_hard, &self.image_hard),
            ShadowKind::Soft => (&self.reference_area, &self.image_area),
        }
    }

    /// One frame of a technique, untimed.
    pub fn frame(&self, info: &TechniqueInfo, params: &Params) -> Result<FrameOutput> {
        let mut t = info.build(self.gpu, &self.renderer.layouts, params)?;
        Ok(self.renderer.render(
            self.gpu,
            &self.scene_gpu,
            t.as_mut(),
            self.width,
            self.height,
        )?)
    }

    /// The pixels a technique is scored on, per light: those facing the light, and for a
    /// technique defined on plane receivers only (`planar`), those of the scene's flat objects.
    pub fn masks_for(&self, info: &TechniqueInfo, frame: &FrameOutput) -> Vec<Vec<bool>> {
        match info.scored {
            Scored::Surfaces => self.masks.clone(),
            Scored::PlaneReceivers => {
                let flat: Vec<bool> = self
                    .scene
                    .objects
                    .iter()
                    .map(|o| o.flat_plane().is_some())
                    .collect();
                self.masks
                    .iter()
                    .map(|m| {
                        m.iter()
                            .zip(&frame.object_id)
                            .map(|(&m, &id)| m && flat.get(id as usize).copied().unwrap_or(false))
                            .collect()
                    })
                    .collect()
            }
        }
    }

    /// Per-light scores of a frame against the technique's reference, on its scored pixels.
    pub fn scores(&self, info: &TechniqueInfo, frame: &FrameOutput) -> Vec<VisibilityScore> {
        self.scores_on(info, frame, &self.masks_for(info, frame))
    }

    /// [`Session::scores`] on masks already made by [`Session::masks_for`].
    fn scores_on(
        &self,
        info: &TechniqueInfo,
        frame: &FrameOutput,
        masks: &[Vec<bool>],
    ) -> Vec<VisibilityScore> {
        let (reference, _) = self.reference_for(info.kind);
        let lights = self.scene.lights.len();
        (0..lights)
            .map(|l| score(&frame.visibility, reference, &masks[l], lights, l))
            .collect()
    }

    /// A technique's full run: a warm-up frame (pipelines compile), two timed frames (best
    /// kept), scores, FLIP and the heat map.
    pub fn run(&self, info: &'static TechniqueInfo, params: Params) -> Result<TechniqueRun> {
        if info.scored == Scored::PlaneReceivers
            && self.scene.objects.iter().all(|o| o.flat_plane().is_none())
        {
            eprintln!(
                "note: {}: scene {} has no flat receiver (a `plane` mesh): its visibility is 1 everywhere and no pixel is scored",
                info.name, self.scene.name
            );
        }
        let (gpu, w, h) = (self.gpu, self.width, self.height);
        let mut t = info.build(gpu, &self.renderer.layouts, &params)?;
        let mut frame = self
            .renderer
            .render(gpu, &self.scene_gpu, t.as_mut(), w, h)?;
        let (mut wall_ms, mut gpu_ms) = (f64::INFINITY, None::<f64>);
        for _ in 0..2 {
            frame = self
                .renderer
                .render(gpu, &self.scene_gpu, t.as_mut(), w, h)?;
            wall_ms = wall_ms.min(frame.wall_ms);
            gpu_ms = match (gpu_ms, frame.gpu_ms) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            };
        }
        let masks = self.masks_for(info, &frame);
        let scores = self.scores_on(info, &frame, &masks);
        let (reference, ref_image) = self.reference_for(info.kind);
        let flip = flip_mean(ref_image, &frame.color, w, h);
        let heat = heat_map(
            &frame.color,
            &frame.visibility,
            reference,
            &masks,
            self.scene.lights.len(),
        );
        Ok(TechniqueRun {
            info,
            params,
            frame,
            wall_ms,
            gpu_ms,
            scores,
            flip_mean: flip,
            heat_map: heat,
        })
    }

    pub fn into_comparison(self, runs: Vec<TechniqueRun>) -> Comparison {
        Comparison {
            backend: self.gpu.summary.backend.clone(),
            adapter: self.gpu.summary.name.clone(),
            scene: self.scene,
            width: self.width,
            height: self.height,
            samples: self.samples,
            epsilon: self.epsilon,
            reference_hard: self.reference_hard,
            reference_area: self.reference_area,
            image_hard: self.image_hard,
            image_area: self.image_area,
            reference_ms: self.reference_ms,
            rays: self.rays,
            runs,
        }
    }
}

pub fn compare(gpu: &Gpu, scene: &Scene, opts: &CompareOptions) -> Result<Comparison> {
    let params = split_sets(&opts.techniques, opts.sets)?;
    let session = Session::new(
        gpu,
        scene,
        opts.width,
        opts.height,
        opts.samples,
        opts.verbose,
    )?;
    let pb = bar(opts.techniques.len() as u64, "rendering techniques");
    let mut runs = Vec::new();
    for (info, p) in opts.techniques.iter().zip(params) {
        pb.set_message(format!("rendering {}", info.name));
        runs.push(session.run(info, p)?);
        pb.inc(1);
    }
    pb.finish_and_clear();
    Ok(session.into_comparison(runs))
}

pub fn params_json(p: &Params) -> Value {
    let mut m = serde_json::Map::new();
    for (k, v) in &p.0 {
        let val = match v {
            penumbra_render::ParamValue::Float(x) => json!(x),
            penumbra_render::ParamValue::Int(x) => json!(x),
            penumbra_render::ParamValue::Choice(s) => json!(s),
        };
        m.insert(k.clone(), val);
    }
    Value::Object(m)
}

/// A technique's own stages (per light) with their GPU or CPU times, as JSON.
pub fn stages_json(stages: &[penumbra_render::StageTime]) -> Value {
    Value::Array(
        stages
            .iter()
            .map(|s| json!({ "stage": s.name, "gpu_ms": opt(s.gpu_ms), "cpu_ms": opt(s.cpu_ms) }))
            .collect(),
    )
}

fn opt(x: Option<f64>) -> Value {
    x.map_or(Value::Null, |v| json!(v))
}

impl Comparison {
    pub fn to_json(&self) -> Value {
        let mut results = Vec::new();
        for r in &self.runs {
            for (l, s) in r.scores.iter().enumerate() {
                results.push(json!({
                    "technique": r.info.name,
                    "kind": r.info.kind.name(),
                    "reference": match r.info.kind { ShadowKind::Hard => "hard", ShadowKind::Soft => "area" },
                    "scored_pixels": r.info.scored.describe(),
                    "params": params_json(&r.params),
                    "light": l,
                    "light_kind": self.scene.lights[l].kind.name(),
                    "pixels": s.pixels,
                    "wrong_pct": s.wrong_pct,
                    "false_shadow_pct": s.false_shadow_pct,
                    "false_light_pct": s.false_light_pct,
                    "mae": s.mae,
                    "penumbra_mae": opt(s.penumbra_mae),
                    "penumbra_pixels": s.penumbra_pixels,
                    "flip_mean": r.flip_mean,
                    "wall_ms": r.wall_ms,
                    "gpu_ms": opt(r.gpu_ms),
                    "stages": stages_json(&r.frame.stages),
                }));
            }
        }
        json!({
            "scene": self.scene.name,
            "width": self.width,
            "height": self.height,
            "backend": self.backend,
            "adapter": self.adapter,
            "lights": self.scene.lights.len(),
            "samples": self.samples,
            "seed": SEED,
            "ray_epsilon": self.epsilon,
            "reference_ms": self.reference_ms,
            "reference_rays": self.rays,
            "results": results,
        })
    }

    /// Writes every technique's image, heat map and dump into `dir/<technique>/`, and the
    /// references beside them.
    pub fn write_dir(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create directory", dir.display()))?;
        let (w, h) = (self.width, self.height);
        let shape = [h as u64, w as u64, self.scene.lights.len() as u64];
        write_npy_f32(
            &dir.join("reference_hard.npy"),
            &shape,
            &self.reference_hard,
        )?;
        write_npy_f32(
            &dir.join("reference_area.npy"),
            &shape,
            &self.reference_area,
        )?;
        write_png_rgba8(&dir.join("reference_hard.png"), w, h, &self.image_hard)?;
        write_png_rgba8(&dir.join("reference_area.png"), w, h, &self.image_area)?;
        for r in &self.runs {
            let sub = dir.join(r.info.name);
            std::fs::create_dir_all(&sub)
                .with_context(|| format!("{}: cannot create directory", sub.display()))?;
            write_dump(&sub, &r.frame)?;
            write_png_rgba8(&sub.join("heatmap.png"), w, h, &r.heat_map)?;
        }
        Ok(())
    }
}

/// The four dump files of a frame: position, normal, visibility (NPY) and image.png.
pub fn write_dump(dir: &Path, frame: &FrameOutput) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{}: cannot create directory", dir.display()))?;
    let (h, w, l) = (frame.height as u64, frame.width as u64, frame.lights as u64);
    let flat = |v: &[[f32; 3]]| v.iter().flatten().copied().collect::<Vec<f32>>();
    write_npy_f32(
        &dir.join("position.npy"),
        &[h, w, 3],
        &flat(&frame.position),
    )?;
    write_npy_f32(&dir.join("normal.npy"), &[h, w, 3], &flat(&frame.normal))?;
    write_npy_f32(&dir.join("visibility.npy"), &[h, w, l], &frame.visibility)?;
    write_png_rgba8(
        &dir.join("image.png"),
        frame.width,
        frame.height,
        &frame.color,
    )
}

pub fn write_json(path: &Path, v: &Value) -> Result<()> {
    let text = serde_json::to_string_pretty(v)?;
    write_atomic(path, |w| {
        use std::io::Write;
        w.write_all(text.as_bytes())?;
        w.write_all(b"\n")?;
        Ok(())
    })
}
