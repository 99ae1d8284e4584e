//! `penumbra report`: every technique scored on each scene, with what each technique declares
//! it can teach (its `TeachingView`s: artifacts provoked on purpose, views from inside, shimmer
//! on a camera path), as one offline HTML page with its images beside it. No technique is
//! named here: the registry's declarations decide what is shown.

mod ambient;
mod convergence;
mod cost;
mod fmt;
mod html;
mod peers;
mod svg;

use std::path::Path;
use std::time::Instant;

use anyhow::{Result, anyhow};
use penumbra_metrics::score::{VisibilityScore, mean_over_lights};
use penumbra_metrics::write_png_rgba8;
use penumbra_render::{
    Params, REGISTRY, Reference, TeachingView, TechniqueInfo, ViewSection, ViewSet,
};
use penumbra_scene::LightKind;
use serde_json::{Value, json};

use crate::compare::{Arrays, CompareJson, compare_json, run_all, write_dir};
use crate::output::{create_dir, params_json};
use crate::session::{Session, Spent, TechniqueRun};
use crate::shimmer::{ShimmerResult, shimmer};
use crate::tune::{TuneResult, tune};

pub use convergence::{ConvergencePoint, ConvergenceRun};
pub use cost::{BenchFile, cost_section, sweep_svg, write_sweep_svg};
pub use html::write_index;
pub use peers::peers_section;

/// Frames of the camera path of the shimmer views.
pub const SHIMMER_FRAMES: u32 = 60;

/// What the page shows of one technique run (the frames themselves are written to files).
pub struct RunSummary {
    /// The technique run.
    pub info: &'static TechniqueInfo,
    pub(crate) params: Params,
    pub(crate) scores: Vec<VisibilityScore>,
    pub(crate) flip_mean: f64,
    /// AO techniques: FLIP of the ambient-only image.
    pub ao_flip: Option<f64>,
    pub(crate) wall_ms: f64,
    pub(crate) gpu_ms: Option<f64>,
    /// Its steady-state cost (median GPU ms of `bench frames`, given to the report with
    /// `--bench`): what the quality-against-cost plots use where there is one.
    pub steady_ms: Option<f64>,
}

impl RunSummary {
    fn of(run: &TechniqueRun) -> RunSummary {
        RunSummary {
            info: run.info,
            params: run.params.clone(),
            scores: run.scores.clone(),
            flip_mean: run.flip_mean,
            ao_flip: run.ao_flip,
            wall_ms: run.wall_ms,
            gpu_ms: run.gpu_ms,
            steady_ms: None,
        }
    }

    /// The cost the quality-against-cost plots use: steady-state where known, else this
    /// run's GPU (or wall) time.
    pub fn cost_ms(&self) -> f64 {
        self.steady_ms.or(self.gpu_ms).unwrap_or(self.wall_ms)
    }
}

/// Visibility along one image row across a penumbra of light `light`: the area and hard
/// references and every soft technique, pixel by pixel from `x0`.
pub struct Profile {
    pub(crate) light: usize,
    pub(crate) row: usize,
    pub(crate) x0: usize,
    pub(crate) area: Vec<f32>,
    pub(crate) hard: Vec<f32>,
    pub(crate) techniques: Vec<(&'static str, Vec<f32>)>,
}

/// The row and span of the widest penumbra of light 0 in the area reference: the row with the
/// most penumbra pixels, its longest run of them (gaps of up to 2 pixels bridged), widened by
/// its own length on each side and capped at 240 pixels.
fn profile_span(area: &[f32], lights: usize, width: usize) -> Option<(usize, usize, usize)> {
    let pen = |i: usize| {
        let v = area[i * lights];
        v > 0.0 && v < 1.0
    };
    let height = area.len() / lights / width;
    let row = (0..height).max_by_key(|&y| (0..width).filter(|&x| pen(y * width + x)).count())?;
    let (mut best, mut start, mut gap) = ((0, 0), None::<usize>, 0);
    for x in 0..=width {
        let p = x < width && pen(row * width + x);
        match (p, start) {
            (true, None) => (start, gap) = (Some(x), 0),
            (true, Some(_)) => gap = 0,
            (false, Some(s)) => {
                gap += 1;
                if gap > 2 || x == width {
                    let end = x - gap + 1;
                    if end - s > best.1 - best.0 {
                        best = (s, end);
                    }
                    start = None;
                }
            }
            (false, None) => {}
        }
    }
    let len = best.1 - best.0;
    if len == 0 {
        return None;
    }
    let x0 = best.0.saturating_sub(len);
    let x1 = (best.1 + len).min(width).min(x0 + 240);
    Some((row, x0, x1))
}

/// The teaching view of a penumbra's shape: the references and each soft technique along the
/// widest penumbra of light 0.
fn profile(session: &mut Session, runs: &[TechniqueRun]) -> Result<Option<Profile>> {
    let lights = session.scene.lights.len();
    if lights == 0
        || !runs
            .iter()
            .any(|r| r.info.reference_for(&r.params) == Reference::Area)
    {
        return Ok(None);
    }
    let width = session.opts.width as usize;
    let area = session.reference(Reference::Area)?.values.clone();
    let hard = session.reference(Reference::Hard)?.values.clone();
    let Some((row, x0, x1)) = profile_span(&area, lights, width) else {
        return Ok(None);
    };
    let take =
        |v: &[f32]| -> Vec<f32> { (x0..x1).map(|x| v[(row * width + x) * lights]).collect() };
    Ok(Some(Profile {
        light: 0,
        row,
        x0,
        area: take(&area),
        hard: take(&hard),
        techniques: runs
            .iter()
            .filter(|r| r.info.reference_for(&r.params) == Reference::Area)
            .map(|r| (r.info.name, take(&r.frame.visibility)))
            .collect(),
    }))
}

/// A teaching view as run.
pub struct ViewRun {
    pub(crate) view: &'static TeachingView,
    pub(crate) run: RunSummary,
}

/// Everything the report shows for one scene; its files are in `out/<dir>/`.
pub struct SceneReport {
    /// The scene's folder under the report's output ([`scene_dir`], made unique).
    pub dir: String,
    pub(crate) json: CompareJson,
    pub(crate) triangles: usize,
    /// Every registered technique's run on the scene, in the registry's order.
    pub runs: Vec<RunSummary>,
    pub(crate) tunes: Vec<TuneResult>,
    pub(crate) views: Vec<ViewRun>,
    pub(crate) shimmer: Vec<(&'static TeachingView, ShimmerResult)>,
    /// Soft techniques across one penumbra (None without a soft technique or a penumbra).
    pub profile: Option<Profile>,
    /// Error and cost against a swept parameter (lit scenes only).
    pub convergence: Vec<ConvergenceRun>,
    /// Seconds by stage of the scene's report (scoring every technique, tuning, views, ...).
    pub stages: Spent,
}

/// A folder name for a scene (its name, made safe for a path).
pub fn scene_dir(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() { "scene".into() } else { s }
}

/// A view's parameters: the tuned biases first where it starts from them, then its own sets.
fn view_params(
    info: &TechniqueInfo,
    view: &TeachingView,
    tuned: Option<&TuneResult>,
) -> Result<Params> {
    let mut sets = Vec::new();
    let tuned_value = |k: &str| -> Result<f32> {
        let t = tuned.ok_or_else(|| anyhow!("view {} needs tuned biases", view.slug))?;
        t.best_params
            .get_float(k)
            .ok_or_else(|| anyhow!("view {}: {k} was not tuned", view.slug))
    };
    if view.from_tuned {
        for k in crate::tune::TUNED {
            sets.push(format!("{k}={}", tuned_value(k)?));
        }
    }
    for s in view.sets {
        sets.push(match s {
            ViewSet::Value(kv) => kv.to_string(),
            ViewSet::TunedTimes(k, f) => format!("{k}={}", f * tuned_value(k)?),
        });
    }
    Ok(info.params_from(&sets)?)
}

/// Which teaching views a scene's report runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Teach {
    /// Everything: tuning, the views meant for every scene and those about this one,
    /// convergence, shimmer.
    All,
    /// Only the views about this scene (`TeachingView::scene`): a scene the report added
    /// for them.
    AboutOnly,
}

/// The built-in scenes that teaching views are about (`TeachingView::scene`), each once.
pub fn view_scenes() -> Vec<&'static str> {
    let mut out: Vec<&'static str> = Vec::new();
    for s in REGISTRY
        .iter()
        .flat_map(|i| i.views)
        .filter_map(|v| v.scene)
    {
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

/// Does `view` belong on the report of `scene` (its name)?
fn shows_on(view: &TeachingView, scene: &str, teach: Teach) -> bool {
    match view.scene {
        Some(s) => s == scene,
        None => teach == Teach::All,
    }
}

/// The artifact and inside views of one technique: run, dumped (and heat-mapped) into
/// `dir/artifacts/<slug>` or `dir/views/<slug>`.
fn run_views(
    session: &mut Session,
    info: &'static TechniqueInfo,
    tuned: Option<&TuneResult>,
    dir: &Path,
    teach: Teach,
) -> Result<Vec<ViewRun>> {
    let mut out = Vec::new();
    let scene = session.scene.name.clone();
    // One instance for the technique's views, given each view's parameters in place where
    // it can take them.
    let mut kept = None;
    for view in info.views.iter().filter(|v| shows_on(v, &scene, teach)) {
        let folder = match view.section {
            ViewSection::Artifact => "artifacts",
            ViewSection::Inside => "views",
            ViewSection::Shimmer | ViewSection::Convergence { .. } => continue,
        };
        if view.from_tuned && tuned.is_none() {
            continue;
        }
        // A view is scored, not timed again: its cost is its scored frame's GPU time.
        let run = session.run_untimed_kept(info, view_params(info, view, tuned)?, &mut kept)?;
        let sub = dir.join(folder).join(view.slug);
        // The page shows the images; the scene's G-buffer is beside them once.
        create_dir(&sub)?;
        let (w, h) = (run.frame.width, run.frame.height);
        write_png_rgba8(&sub.join("image.png"), w, h, &run.frame.color)?;
        if view.section == ViewSection::Artifact {
            write_png_rgba8(&sub.join("heatmap.png"), w, h, &run.heat_map)?;
        }
        out.push(ViewRun {
            view,
            run: RunSummary::of(&run),
        });
    }
    Ok(out)
}

/// Scores every technique on the session's scene, writes its files into `out/dir`, and runs
/// what the techniques declare they teach: tuning first where a view starts from the tuned
/// biases, then their views, then shimmer (scenes with a sun). Returns the page's data and
/// the scene's JSON (the compare JSON plus tune, artifacts and shimmer).
pub fn scene_report(
    session: &mut Session,
    out: &Path,
    dir: String,
    teach: Teach,
) -> Result<(SceneReport, Value)> {
    let mut stages = Spent::default();
    let start = Instant::now();
    let runs = run_all(session, &REGISTRY.iter().collect::<Vec<_>>(), &[])?;
    stages.add("every technique scored", start);
    let scene_out = out.join(&dir);
    let start = Instant::now();
    write_dir(session, &runs, &scene_out, Arrays::SceneOnly)?;
    stages.add("writing files", start);
    let cj = compare_json(session, &runs);
    let mut j = serde_json::to_value(&cj)?;
    let profile = profile(session, &runs)?;
    let runs: Vec<RunSummary> = runs.iter().map(RunSummary::of).collect();
    let lit = !session.scene.lights.is_empty();
    let sun = session
        .scene
        .lights
        .iter()
        .any(|l| l.kind == LightKind::Directional);
    let (mut tunes, mut views, mut shimmers) = (Vec::new(), Vec::new(), Vec::new());
    let mut convergence = Vec::new();
    let all = teach == Teach::All;
    for info in REGISTRY {
        let start = Instant::now();
        let tuned = if all && lit && info.views.iter().any(|v| v.from_tuned) {
            Some(tune(session, info, &[])?)
        } else {
            None
        };
        stages.add("tune", start);
        if lit {
            let start = Instant::now();
            views.extend(run_views(session, info, tuned.as_ref(), &scene_out, teach)?);
            stages.add("teaching views", start);
            let start = Instant::now();
            for view in info.views.iter().filter(|_| all) {
                convergence.extend(convergence::run_convergence(session, info, view)?);
            }
            stages.add("convergence", start);
        }
        for view in info
            .views
            .iter()
            .filter(|v| v.section == ViewSection::Shimmer)
        {
            if sun && all {
                let start = Instant::now();
                let params = view_params(info, view, tuned.as_ref())?;
                shimmers.push((view, shimmer(session, info, &params, SHIMMER_FRAMES)?));
                stages.add("shimmer", start);
            }
        }
        tunes.extend(tuned);
    }
    if let Some(t) = tunes.first() {
        j["tune"] = t.to_json();
    }
    j["artifacts"] = Value::Array(
        views
            .iter()
            .filter(|v| v.view.section == ViewSection::Artifact)
            .map(|v| {
                json!({
                    "technique": v.run.info.name,
                    "artifact": v.view.slug,
                    "params": params_json(&v.run.params),
                    "wrong_pct": mean_over_lights(&v.run.scores, |s| s.wrong_pct),
                    "false_shadow_pct": mean_over_lights(&v.run.scores, |s| s.false_shadow_pct),
                    "false_light_pct": mean_over_lights(&v.run.scores, |s| s.false_light_pct),
                })
            })
            .collect(),
    );
    if !convergence.is_empty() {
        j["convergence"] = Value::Array(convergence.iter().map(|c| c.to_json()).collect());
    }
    if !shimmers.is_empty() {
        j["shimmer"] = Value::Array(shimmers.iter().map(|(_, r)| r.to_json()).collect());
    }
    let report = SceneReport {
        dir,
        json: cj,
        triangles: session.scene.triangle_count(),
        runs,
        tunes,
        views,
        shimmer: shimmers,
        profile,
        convergence,
        stages,
    };
    Ok((report, j))
}
