//! `penumbra tune`: searches a shadow-map technique's biases (`bias`, `slope_bias`,
//! `normal_offset`) for the lowest `wrong_pct` against the hard reference, the question every
//! engine's issue tracker asks by hand.
//!
//! The search is a full grid (7 × 5 × 5 = 175 frames): small enough to be exhaustive on a CPU
//! rasteriser, and it gives the error curve along each parameter through the best point.

use anyhow::{Result, bail};
use penumbra_render::{Created, ParamValue, Params, TechniqueInfo};
use serde_json::{Value, json};

use penumbra_metrics::score::mean_over_lights;

use crate::output::params_json;
use crate::progress::bar;
use crate::session::{Session, Sweep};

/// The grid's `bias` values: world units along the light's view axis.
const BIAS: &[f32] = &[0.0, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2];
/// The grid's `slope_bias` values: texels × tan θ.
const SLOPE_BIAS: &[f32] = &[0.0, 0.5, 1.0, 2.0, 4.0];
/// The grid's `normal_offset` values: texels along the normal, × sin θ.
const NORMAL_OFFSET: &[f32] = &[0.0, 0.25, 0.5, 1.0, 2.0];
/// The parameters `tune` searches, in the order of [`TuneResult::best`] and its grid points; a
/// technique must declare all three.
pub const TUNED: [&str; 3] = ["bias", "slope_bias", "normal_offset"];

/// The bias grid of one shadow-map technique, scored by `wrong_pct` against the hard reference.
pub struct TuneResult {
    pub(crate) technique: &'static str,
    /// (bias, slope_bias, normal_offset, wrong_pct averaged over lights).
    pub grid: Vec<([f32; 3], f64)>,
    /// The grid point with the lowest `wrong_pct` (bias, slope_bias, normal_offset; ties to
    /// the smaller biases).
    pub best: [f32; 3],
    /// Its `wrong_pct` (% of scored pixels wrong by more than 0.5), averaged over the lights.
    pub best_wrong_pct: f64,
    pub(crate) best_params: Params,
    /// What the GPU created over the whole grid (pipelines and shader modules once, where the
    /// technique takes the biases as uniforms).
    pub created: Created,
}

impl TuneResult {
    /// wrong_pct along parameter `axis` (0 bias, 1 slope_bias, 2 normal_offset), the other two
    /// held at their best values.
    pub fn curve(&self, axis: usize) -> Vec<(f32, f64)> {
        self.grid
            .iter()
            .filter(|(p, _)| (0..3).all(|k| k == axis || p[k] == self.best[k]))
            .map(|(p, w)| (p[axis], *w))
            .collect()
    }

    /// The result as `tune --json` and the report write it: the best point and its
    /// parameters, the three curves through it, and the whole grid.
    pub fn to_json(&self) -> Value {
        json!({
            "technique": self.technique,
            "best": { "bias": self.best[0], "slope_bias": self.best[1], "normal_offset": self.best[2] },
            "best_wrong_pct": self.best_wrong_pct,
            "params": params_json(&self.best_params),
            "curves": {
                "bias": self.curve(0),
                "slope_bias": self.curve(1),
                "normal_offset": self.curve(2),
            },
            "grid": self.grid.iter().map(|(p, w)| json!({
                "bias": p[0], "slope_bias": p[1], "normal_offset": p[2], "wrong_pct": w
            })).collect::<Vec<_>>(),
        })
    }
}

/// Runs the grid for `info` (which must have the three bias parameters), other parameters from
/// `sets`.
pub fn tune(
    session: &mut Session,
    info: &'static TechniqueInfo,
    sets: &[String],
) -> Result<TuneResult> {
    if session.scene.lights.is_empty() {
        bail!(
            "scene {} has no lights: there is no shadow to tune",
            session.scene.name
        );
    }
    for k in TUNED {
        if !info.has_param(k) {
            bail!(
                "technique {} has no parameter {k}: tune searches bias, slope_bias and normal_offset",
                info.name
            );
        }
    }
    if let Some(s) = sets.iter().find(|s| {
        TUNED
            .iter()
            .any(|k| s.trim_start().starts_with(&format!("{k}=")))
    }) {
        bail!("--set {s}: tune searches that parameter itself");
    }
    let total = BIAS.len() * SLOPE_BIAS.len() * NORMAL_OFFSET.len();
    let pb = bar(total as u64, &format!("tuning {}", info.name));
    let mut grid = Vec::with_capacity(total);
    let mut best: Option<([f32; 3], f64, Params)> = None;
    let base = info.params_from(sets)?;
    let mut sweep = Sweep::new(info);
    let before = session.gpu.created();
    for &b in BIAS {
        for &s in SLOPE_BIAS {
            for &n in NORMAL_OFFSET {
                let params = base
                    .with(info.params, "bias", ParamValue::Float(b))?
                    .with(info.params, "slope_bias", ParamValue::Float(s))?
                    .with(info.params, "normal_offset", ParamValue::Float(n))?;
                let frame = sweep.frame(session, &params, false)?;
                let scores = session.scores(info, &frame)?;
                let wrong = mean_over_lights(&scores, |s| s.wrong_pct);
                grid.push(([b, s, n], wrong));
                // Ties go to the smaller biases (earlier in the grid): less peter-panning.
                if best.as_ref().is_none_or(|(_, w, _)| wrong < *w) {
                    best = Some(([b, s, n], wrong, params));
                }
                pb.inc(1);
            }
        }
    }
    pb.finish_and_clear();
    let created = session.gpu.created().since(&before);
    if session.opts.verbose {
        eprintln!("tune {}: {total} grid points, created {created}", info.name);
    }
    let Some((best, best_wrong_pct, best_params)) = best else {
        bail!("empty tuning grid");
    };
    Ok(TuneResult {
        technique: info.name,
        grid,
        best,
        best_wrong_pct,
        best_params,
        created,
    })
}
