//! The report's convergence views: a soft technique's penumbra error and its cost as one
//! integer parameter grows (`ViewSection::Convergence`, e.g. multipass's `samples`).

use anyhow::Result;
use penumbra_metrics::score::VisibilityScore;
use penumbra_render::{TeachingView, TechniqueInfo, ViewSection, ViewSet};
use serde_json::{Value, json};

use crate::session::Session;

/// One value of the swept parameter, scored.
pub struct ConvergencePoint {
    pub(crate) value: u32,
    /// Mean over the lights that have a penumbra (None where none has).
    pub penumbra_mae: Option<f64>,
    pub(crate) mae: f64,
    /// GPU time of the technique's passes in one frame, where the adapter times them.
    pub gpu_ms: Option<f64>,
    /// Wall time of that frame (includes building the technique).
    pub wall_ms: f64,
}

/// A convergence view as run.
pub struct ConvergenceRun {
    pub(crate) technique: &'static str,
    pub(crate) view: &'static TeachingView,
    pub(crate) param: &'static str,
    pub(crate) points: Vec<ConvergencePoint>,
}

impl ConvergenceRun {
    pub(crate) fn to_json(&self) -> Value {
        json!({
            "technique": self.technique,
            "view": self.view.slug,
            "param": self.param,
            "points": self.points.iter().map(|p| json!({
                self.param: p.value,
                "penumbra_mae": p.penumbra_mae,
                "mae": p.mae,
                "gpu_ms": p.gpu_ms,
                "wall_ms": p.wall_ms,
            })).collect::<Vec<_>>(),
        })
    }
}

/// The mean penumbra MAE over the lights that have a penumbra.
fn mean_penumbra(scores: &[VisibilityScore]) -> Option<f64> {
    let v: Vec<f64> = scores.iter().filter_map(|s| s.penumbra_mae).collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// Runs one convergence view: the view's own sets, then `param=value` for each value, one
/// timed frame each, scored against the technique's reference.
pub fn run_convergence(
    session: &mut Session,
    info: &'static TechniqueInfo,
    view: &'static TeachingView,
) -> Result<Option<ConvergenceRun>> {
    let ViewSection::Convergence { param, values } = view.section else {
        return Ok(None);
    };
    let mut base: Vec<String> = Vec::new();
    for s in view.sets {
        if let ViewSet::Value(kv) = s {
            base.push(kv.to_string());
        }
    }
    let mut points = Vec::new();
    for &value in values {
        let mut sets = base.clone();
        sets.push(format!("{param}={value}"));
        let params = info.params_from(&sets)?;
        let frame = session.visibility_frame_timed(info, &params, true)?;
        let scores = session.scores(info, &frame)?;
        points.push(ConvergencePoint {
            value,
            penumbra_mae: mean_penumbra(&scores),
            mae: penumbra_metrics::score::mean_over_lights(&scores, |s| s.mae),
            gpu_ms: frame.gpu_ms,
            wall_ms: frame.wall_ms,
        });
    }
    Ok(Some(ConvergenceRun {
        technique: info.name,
        view,
        param,
        points,
    }))
}
