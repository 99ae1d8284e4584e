//! `compare`: techniques run in one session and scored per layer, as result rows (JSON) and
//! files (each technique's image, heat map and dump; the references beside them).

use std::path::Path;

use anyhow::{Result, bail};
use penumbra_metrics::score::VisibilityScore;
use penumbra_metrics::{write_npy_f32, write_png_rgba8};
use penumbra_render::{Params, Reference, TechniqueInfo};
use serde::Serialize;
use serde_json::Value;

use crate::output::{StageRow, create_dir, params_json, stage_rows, write_dump};
use crate::progress::bar;
use crate::session::{SEED, Session, TechniqueRun};

/// Splits `--set` values among the selected techniques: each key goes to the techniques that
/// declare it; a key none of them declares is an error that lists the valid keys.
pub fn split_sets(techniques: &[&'static TechniqueInfo], sets: &[String]) -> Result<Vec<Params>> {
    let key_of = |s: &str| s.split_once('=').map(|(k, _)| k.trim().to_string());
    for s in sets {
        let Some(key) = key_of(s) else {
            bail!("--set {s}: expected key=value");
        };
        if !techniques.iter().any(|t| t.has_param(&key)) {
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
                .filter(|s| key_of(s).is_some_and(|k| t.has_param(&k)))
                .cloned()
                .collect();
            Ok(t.params_from(&mine)?)
        })
        .collect()
}

/// Runs every technique (with its share of `sets`) in the session, with a progress bar.
pub fn run_all(
    session: &mut Session,
    techniques: &[&'static TechniqueInfo],
    sets: &[String],
) -> Result<Vec<TechniqueRun>> {
    let params = split_sets(techniques, sets)?;
    let pb = bar(techniques.len() as u64, "rendering techniques");
    let mut runs = Vec::new();
    for (info, p) in techniques.iter().zip(params) {
        pb.set_message(format!("rendering {}", info.name));
        let start = std::time::Instant::now();
        runs.push(session.run(info, p)?);
        if session.opts.verbose {
            pb.suspend(|| {
                eprintln!(
                    "{}: run in {:.2} s",
                    info.name,
                    start.elapsed().as_secs_f64()
                )
            });
        }
        pb.inc(1);
    }
    pb.finish_and_clear();
    Ok(runs)
}

/// One result: a technique's scores on one layer (a light's, or the ambient layer).
#[derive(Clone, Debug, Serialize)]
pub struct ResultRow {
    /// The technique's name, or `outside:<name>` for another renderer's output (`score`).
    pub technique: String,
    /// hard, soft or ambient.
    pub kind: &'static str,
    /// The reference scored against: hard, area or ao.
    pub reference: &'static str,
    /// `light` or `ambient`.
    pub layer: &'static str,
    /// The light's index (light layers only).
    pub light: Option<usize>,
    /// The light's kind by name (`point`, `spot`, `directional`; light layers only).
    pub light_kind: Option<&'static str>,
    /// Which pixels were scored, in words (`surface pixels facing the light`, or the plane
    /// receivers' for a technique defined on them only).
    pub scored_pixels: &'static str,
    /// Light layers: scored pixels in the terminator band (their shading normal faces the
    /// light, their facet does not: the truth's facet shadow).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub terminator_px: Option<usize>,
    /// Every parameter of the run, as a JSON object (empty for an outside renderer).
    pub params: Value,
    /// The layer's scores against its reference on the scored pixels; its fields are the
    /// row's in the JSON.
    #[serde(flatten)]
    pub score: VisibilityScore,
    /// The ambient layer's row only: its MAE and mean signed error against `reference_ao`
    /// (positive: too bright, too little occlusion).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ao_mae: Option<f64>,
    /// The ambient layer's mean signed error against `reference_ao` (the second of the two
    /// above); None on light rows.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ao_bias: Option<f64>,
    /// Mean FLIP of the run's lit image against the reference's (the same for every row of
    /// the run: the image has every light).
    pub flip_mean: f64,
    /// AO techniques: mean FLIP of the ambient-only image (colour × ambient layer, no direct
    /// light) against the reference's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ao_flip: Option<f64>,
    /// Wall time of the run's timed frame, in ms (NaN where none was timed: an outside
    /// renderer, a teaching view).
    pub wall_ms: f64,
    pub(crate) gpu_ms: Option<f64>,
    /// The frame's timed stages (the renderer's and the technique's scopes).
    pub stages: Vec<StageRow>,
    /// What the technique reported (a bake's time and size); printed on `--verbose`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// The technique's own figures (`hybrid`: `traced_pct`; an outside renderer's
    /// `aligned_px`, `aligned_pct`), as fields of the row.
    #[serde(flatten)]
    pub measures: std::collections::BTreeMap<&'static str, f64>,
    /// An outside renderer's settings (`score --meta key=value`).
    #[serde(skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub meta: std::collections::BTreeMap<String, String>,
}

/// The result rows of one run: one per light, or one for the ambient layer.
pub fn rows(session: &Session, run: &TechniqueRun) -> Vec<ResultRow> {
    let ambient = run.info.reference.is_ambient();
    run.scores
        .iter()
        .enumerate()
        .map(|(l, s)| ResultRow {
            technique: run.info.name.to_string(),
            kind: run.info.reference_for(&run.params).kind(),
            reference: run.info.reference_for(&run.params).name(),
            layer: if ambient { "ambient" } else { "light" },
            light: (!ambient).then_some(l),
            light_kind: (!ambient).then(|| session.scene.lights[l].kind.name()),
            scored_pixels: run.info.scored.describe(),
            terminator_px: (!ambient).then(|| session.terminator_px.get(l).copied().unwrap_or(0)),
            params: params_json(&run.params),
            score: *s,
            ao_mae: ambient.then_some(s.mae),
            ao_bias: ambient.then_some(s.mean_signed_error),
            flip_mean: run.flip_mean,
            ao_flip: run.ao_flip,
            wall_ms: run.wall_ms,
            gpu_ms: run.gpu_ms,
            stages: stage_rows(&run.frame.stages),
            notes: run.frame.notes.clone(),
            measures: run.frame.measures.iter().copied().collect(),
            meta: Default::default(),
        })
        .collect()
}

/// How the session defined ambient occlusion.
#[derive(Clone, Debug, Serialize)]
pub struct AoJson {
    pub(crate) radius: f32,
    pub(crate) falloff: &'static str,
    pub(crate) samples: u32,
}

/// One traced reference's cost.
#[derive(Clone, Debug, Serialize)]
pub struct ReferenceJson {
    pub(crate) reference: &'static str,
    pub(crate) ms: f64,
    pub(crate) rays: u64,
}

/// The whole of `compare`'s JSON.
#[derive(Clone, Debug, Serialize)]
pub struct CompareJson {
    pub(crate) scene: String,
    pub(crate) width: u32,
    pub(crate) height: u32,
    pub(crate) backend: String,
    pub(crate) adapter: String,
    pub(crate) lights: usize,
    pub(crate) samples: u32,
    pub(crate) seed: u64,
    /// How the truth's rays start: "geometric" ([`crate::session::ORIGIN`]).
    pub origin: &'static str,
    /// The origin's offset, in words (Wächter & Binder's integer-ULP bound).
    pub ray_offset: &'static str,
    /// Per light: scored pixels in the terminator band (shading normal toward the light, facet
    /// away), where the truth is the facet's own shadow.
    pub terminator_px: Vec<usize>,
    pub(crate) ao: AoJson,
    /// Time and rays of every reference traced (sums in `reference_ms`, `reference_rays`).
    pub references: Vec<ReferenceJson>,
    pub(crate) reference_ms: f64,
    pub(crate) reference_rays: u64,
    pub(crate) results: Vec<ResultRow>,
}

/// `compare`'s JSON for the session and its runs: the header (scene, size, adapter, samples,
/// how the truth was traced and what it cost) and every run's [`rows`].
pub fn compare_json(session: &Session, runs: &[TechniqueRun]) -> CompareJson {
    json_of_rows(
        session,
        runs.iter().flat_map(|r| rows(session, r)).collect(),
    )
}

/// compare's JSON for any rows scored in the session (`score` writes an outside renderer's).
pub fn json_of_rows(session: &Session, results: Vec<ResultRow>) -> CompareJson {
    let mut references: Vec<ReferenceJson> = session
        .traced()
        .map(|(r, t)| ReferenceJson {
            reference: r.name(),
            ms: t.ms,
            rays: t.rays,
        })
        .collect();
    references.sort_by_key(|r| r.reference);
    CompareJson {
        scene: session.scene.name.clone(),
        width: session.opts.width,
        height: session.opts.height,
        backend: session.gpu.summary.backend.clone(),
        adapter: session.gpu.summary.name.clone(),
        lights: session.scene.lights.len(),
        samples: session.opts.samples,
        seed: SEED,
        origin: crate::session::ORIGIN,
        ray_offset: crate::session::RAY_OFFSET,
        terminator_px: session.terminator_px.clone(),
        ao: AoJson {
            radius: session.falloff.max_distance(),
            falloff: session.falloff.name(),
            samples: session.opts.ao.samples,
        },
        reference_ms: references.iter().map(|r| r.ms).sum(),
        reference_rays: references.iter().map(|r| r.rays).sum(),
        references,
        results,
    }
}

/// What [`write_dir`] writes per technique besides its PNGs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Arrays {
    /// Each technique's whole dump (`compare --out-dir`): position, normal, visibility (and
    /// ambient) NPY beside its image.
    PerTechnique,
    /// The report's: the G-buffer once for the scene (`position.npy`, `normal.npy`, the same
    /// for every technique), each technique's PNGs only.
    SceneOnly,
}

/// Writes every reference (`reference_<name>.npy` and `.png`: hard and area H×W×L, ao H×W)
/// and every technique's image, heat map and (with [`Arrays::PerTechnique`]) dump into
/// `dir/<technique>/`.
pub fn write_dir(
    session: &mut Session,
    runs: &[TechniqueRun],
    dir: &Path,
    arrays: Arrays,
) -> Result<()> {
    create_dir(dir)?;
    let (w, h) = (session.opts.width, session.opts.height);
    let lights = session.scene.lights.len() as u64;
    for r in [Reference::Hard, Reference::Area, Reference::Ao] {
        let shape: Vec<u64> = match r {
            Reference::Ao => vec![h as u64, w as u64],
            _ => vec![h as u64, w as u64, lights],
        };
        let t = session.reference(r)?;
        let name = r.name();
        write_npy_f32(
            &dir.join(format!("reference_{name}.npy")),
            &shape,
            &t.values,
        )?;
        write_png_rgba8(&dir.join(format!("reference_{name}.png")), w, h, &t.image)?;
        if r == Reference::Ao {
            write_png_rgba8(&dir.join("reference_ao_map.png"), w, h, &grey(&t.values))?;
        }
    }
    if arrays == Arrays::SceneOnly {
        let flat = |v: &[[f32; 3]]| v.iter().flatten().copied().collect::<Vec<f32>>();
        let shape = [h as u64, w as u64, 3];
        write_npy_f32(
            &dir.join("position.npy"),
            &shape,
            &flat(&session.base.position),
        )?;
        write_npy_f32(&dir.join("normal.npy"), &shape, &flat(&session.base.normal))?;
    }
    for r in runs {
        let sub = dir.join(r.info.name);
        match arrays {
            Arrays::PerTechnique => write_dump(&sub, &r.frame)?,
            Arrays::SceneOnly => {
                create_dir(&sub)?;
                write_png_rgba8(&sub.join("image.png"), w, h, &r.frame.color)?;
            }
        }
        write_png_rgba8(&sub.join("heatmap.png"), w, h, &r.heat_map)?;
        if r.info.reference.is_ambient() {
            let image = session.ambient_only(&r.frame, &r.frame.ambient);
            write_png_rgba8(&sub.join("ambient_only.png"), w, h, &image)?;
            write_png_rgba8(&sub.join("ambient.png"), w, h, &grey(&r.frame.ambient))?;
        }
    }
    if let Some(r) = runs.iter().find(|r| r.info.reference.is_ambient()) {
        let values = &session.reference(Reference::Ao)?.values.clone();
        let image = session.ambient_only(&r.frame, values);
        write_png_rgba8(&dir.join("reference_ao_only.png"), w, h, &image)?;
    }
    Ok(())
}

/// One value per pixel in [0, 1] as grey (1 white), pixels without a value (NaN) dark blue.
pub fn grey(values: &[f32]) -> Vec<u8> {
    values
        .iter()
        .flat_map(|v| {
            if v.is_nan() {
                [40, 50, 70, 255]
            } else {
                let g = (v.clamp(0.0, 1.0) * 255.0).round() as u8;
                [g, g, g, 255]
            }
        })
        .collect()
}
