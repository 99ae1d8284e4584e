//! `penumbra tune` for ambient-occlusion techniques: a full grid over whichever of the AO
//! knobs the technique has — `radius_scale`, `bias`, `intensity` (and `power`, GTAO's
//! intensity) — for the lowest `ao_mae` against the traced obscurance (`reference_ao`). Each
//! knob's values are its default times fixed factors (bias also 0), kept inside its range, so
//! the grid is centred on the technique's own choice whatever its scale.

use anyhow::{Result, bail};
use penumbra_render::params::ParamKind;
use penumbra_render::{Params, Reference, TechniqueInfo};
use serde_json::{Map, Value, json};

use crate::output::params_json;
use crate::progress::bar;
use crate::session::Session;

/// The knobs searched, with the factors of their defaults.
pub const AO_KNOBS: &[(&str, &[f32])] = &[
    ("radius_scale", &[0.5, 0.75, 1.0, 1.25, 1.5, 2.0]),
    ("bias", &[0.0, 0.5, 0.75, 1.0, 1.5, 2.0]),
    ("intensity", &[0.5, 0.75, 1.0, 1.25, 1.5, 2.0]),
    ("power", &[0.5, 0.75, 1.0, 1.25, 1.5, 2.0]),
];

/// The knob grid of one ambient-occlusion technique, scored by `ao_mae` against the AO reference.
pub struct AoTuneResult {
    /// The technique's registered name.
    pub technique: &'static str,
    /// The knobs searched and their values.
    pub axes: Vec<(&'static str, Vec<f32>)>,
    /// Every grid point (one value per axis) and its ao_mae.
    pub grid: Vec<(Vec<f32>, f64)>,
    /// The grid point with the lowest `ao_mae`, one value per axis (ties to the earlier point).
    pub best: Vec<f32>,
    /// Its `ao_mae`: mean absolute error of the ambient layer against the traced obscurance,
    /// in [0, 1].
    pub best_ao_mae: f64,
    /// ao_mae at the technique's defaults (a grid point: every factor list holds 1).
    pub default_ao_mae: f64,
    /// Every parameter of the best point (the searched knobs and `sets`).
    pub best_params: Params,
}

impl AoTuneResult {
    /// ao_mae along axis `axis`, the others held at their best values.
    pub fn curve(&self, axis: usize) -> Vec<(f32, f64)> {
        self.grid
            .iter()
            .filter(|(p, _)| (0..p.len()).all(|k| k == axis || p[k] == self.best[k]))
            .map(|(p, m)| (p[axis], *m))
            .collect()
    }

    /// The result as `tune --json` writes it: the best point and its parameters, the error
    /// at the defaults, a curve per axis through the best point, and the whole grid.
    pub fn to_json(&self) -> Value {
        let names = self.axes.iter().map(|(n, _)| *n);
        let point = |p: &[f32]| -> Map<String, Value> {
            names
                .clone()
                .zip(p)
                .map(|(n, v)| (n.to_string(), json!(v)))
                .collect()
        };
        let curves: Map<String, Value> = names
            .clone()
            .enumerate()
            .map(|(k, n)| (n.to_string(), json!(self.curve(k))))
            .collect();
        json!({
            "technique": self.technique,
            "metric": "ao_mae",
            "best": point(&self.best),
            "best_ao_mae": self.best_ao_mae,
            "default_ao_mae": self.default_ao_mae,
            "params": params_json(&self.best_params),
            "curves": curves,
            "grid": self.grid.iter().map(|(p, m)| {
                let mut o = point(p);
                o.insert("ao_mae".into(), json!(m));
                Value::Object(o)
            }).collect::<Vec<_>>(),
        })
    }
}

/// The grid's axes for `info`: each AO knob it has, its default times the factors, clamped
/// to its range, each value once.
fn axes(info: &TechniqueInfo) -> Vec<(&'static str, Vec<f32>)> {
    let mut out = Vec::new();
    for &(name, factors) in AO_KNOBS {
        let Some(spec) = info.params.iter().find(|p| p.name == name) else {
            continue;
        };
        let ParamKind::Float { min, max } = spec.kind else {
            continue;
        };
        let Ok(default) = spec.default.parse::<f32>() else {
            continue;
        };
        let mut values: Vec<f32> = Vec::new();
        for f in factors {
            let v = (default * f).clamp(min, max);
            if !values.contains(&v) {
                values.push(v);
            }
        }
        out.push((spec.name, values));
    }
    out
}

/// Runs the grid for AO technique `info`, other parameters from `sets`.
pub fn tune_ao(
    session: &mut Session,
    info: &'static TechniqueInfo,
    sets: &[String],
) -> Result<AoTuneResult> {
    if info.reference != Reference::Ao {
        bail!(
            "technique {} is not an ambient-occlusion technique",
            info.name
        );
    }
    let axes = axes(info);
    if axes.is_empty() {
        let knobs: Vec<&str> = AO_KNOBS.iter().map(|(n, _)| *n).collect();
        bail!(
            "technique {} has none of the AO knobs tune searches ({}): nothing to tune",
            info.name,
            knobs.join(", ")
        );
    }
    if let Some(s) = sets.iter().find(|s| {
        axes.iter()
            .any(|(k, _)| s.trim_start().starts_with(&format!("{k}=")))
    }) {
        bail!("--set {s}: tune searches that parameter itself");
    }
    let total: usize = axes.iter().map(|(_, v)| v.len()).product();
    let pb = bar(total as u64, &format!("tuning {}", info.name));
    let (mut grid, mut best) = (Vec::with_capacity(total), None::<(Vec<f32>, f64, Params)>);
    let defaults: Vec<f32> = axes
        .iter()
        .map(|(n, _)| {
            info.params_from(&[])
                .ok()
                .and_then(|p| p.get_float(n))
                .unwrap_or(f32::NAN)
        })
        .collect();
    let mut default_ao_mae = f64::NAN;
    for i in 0..total {
        // Grid point i, mixed radix over the axes (the last axis fastest).
        let mut rest = i;
        let mut point = vec![0.0; axes.len()];
        for (k, (_, values)) in axes.iter().enumerate().rev() {
            point[k] = values[rest % values.len()];
            rest /= values.len();
        }
        let mut all = sets.to_vec();
        all.extend(
            axes.iter()
                .zip(&point)
                .map(|((n, _), v)| format!("{n}={v}")),
        );
        let params = info.params_from(&all)?;
        let frame = session.visibility_frame(info, &params)?;
        let mae = session.scores(info, &frame)?[0].mae;
        if point == defaults {
            default_ao_mae = mae;
        }
        // Ties go to the earlier point.
        if best.as_ref().is_none_or(|(_, m, _)| mae < *m) {
            best = Some((point.clone(), mae, params));
        }
        grid.push((point, mae));
        pb.inc(1);
    }
    pb.finish_and_clear();
    let Some((best, best_ao_mae, best_params)) = best else {
        bail!("empty tuning grid");
    };
    Ok(AoTuneResult {
        technique: info.name,
        axes,
        grid,
        best,
        best_ao_mae,
        default_ao_mae,
        best_params,
    })
}
