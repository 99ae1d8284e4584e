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

/// The grid's `bias` values: texels of the map at the receiver.
const BIAS: &[f32] = &[0.0, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0];
/// The grid's `slope_bias` values: texels × tan θ.
const SLOPE_BIAS: &[f32] = &[0.0, 0.5, 1.0, 2.0, 4.0];
/// The grid's `normal_offset` values: texels along the normal, × sin θ.
const NORMAL_OFFSET: &[f32] = &[0.0, 0.25, 0.5, 1.0, 2.0];
/// The scenes the shadow-map family's shipped defaults were tuned on together (`tune --scene`
/// repeated: every built-in scene and every `examples/*.toml`); `examples/held-out/` is not in
/// it, by design: the defaults are judged there.
pub const TUNING_SET: &[&str] = &[
    "default",
    "pillars",
    "room",
    "wide-light",
    "overlap",
    "examples/bunny.toml",
    "examples/camera-in-penumbra.toml",
    "examples/camera-in-shadow.toml",
    "examples/lone-spot.toml",
    "examples/models.toml",
    "examples/planes.toml",
    "examples/soft-bunny.toml",
    "examples/soft-cow.toml",
    "examples/soft-sun.toml",
    "examples/two-lights.toml",
];
/// Built-in scenes outside [`TUNING_SET`]: made after the map family's defaults were tuned,
/// for other techniques (`many-occluders`: thousands of open casters for the exact hard
/// members), so they score those defaults as held-out scenes do.
pub const HELD_OUT_BUILTIN: &[&str] = &["many-occluders"];
/// `examples/*.toml` outside [`TUNING_SET`] for the same reason (`long-view.toml`: a 200 m view
/// for virtual shadow maps against cascades, committed before anything was tuned on it).
pub const HELD_OUT_EXAMPLES: &[&str] = &["examples/long-view.toml"];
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

/// One bias grid over several scenes (`tune --scene a --scene b …`): one default for all of
/// them, chosen by the mean wrong % over the scenes, the worst beside it.
pub struct TuneSet {
    pub(crate) technique: &'static str,
    /// Each scene's name and its own grid, in the order given.
    pub scenes: Vec<(String, TuneResult)>,
    /// Per grid point: (bias, slope_bias, normal_offset), the mean wrong % over the scenes,
    /// the worst, and the index in [`TuneSet::scenes`] of the scene that is worst.
    pub grid: Vec<([f32; 3], f64, f64, usize)>,
    /// The point with the lowest mean (ties to the smaller biases, as [`tune`]).
    pub best: [f32; 3],
    /// Its mean wrong % over the scenes.
    pub best_mean: f64,
    /// Its worst wrong % over the scenes, and that scene's index.
    pub best_worst: (f64, usize),
    /// The best point's index in [`TuneSet::grid`] (and in every scene's own grid).
    best_at: usize,
}

impl TuneSet {
    /// Joins per-scene grids of one technique (the same grid on each, as [`tune`] makes it).
    pub fn of(scenes: Vec<(String, TuneResult)>) -> Result<TuneSet> {
        let Some((_, first)) = scenes.first() else {
            bail!("no scenes to tune over");
        };
        let technique = first.technique;
        let points: Vec<[f32; 3]> = first.grid.iter().map(|(p, _)| *p).collect();
        for (name, t) in &scenes {
            if t.technique != technique || t.grid.iter().map(|(p, _)| *p).ne(points.iter().copied())
            {
                bail!("scene {name}: its grid is not {technique}'s grid on the other scenes");
            }
        }
        let n = scenes.len() as f64;
        let grid: Vec<([f32; 3], f64, f64, usize)> = points
            .iter()
            .enumerate()
            .map(|(i, &p)| {
                let wrong = scenes.iter().map(|(_, t)| t.grid[i].1);
                let mean = wrong.clone().sum::<f64>() / n;
                let (worst_at, worst) =
                    wrong.enumerate().fold((0, f64::NEG_INFINITY), |a, (k, w)| {
                        if w > a.1 { (k, w) } else { a }
                    });
                (p, mean, worst, worst_at)
            })
            .collect();
        // Ties go to the earlier point (the smaller biases).
        let mut best = 0;
        for (i, g) in grid.iter().enumerate() {
            if g.1 < grid[best].1 {
                best = i;
            }
        }
        let (p, mean, worst, worst_at) = grid[best];
        Ok(TuneSet {
            technique,
            scenes,
            grid,
            best: p,
            best_mean: mean,
            best_worst: (worst, worst_at),
            best_at: best,
        })
    }

    /// Wrong % of each scene at the joint best point.
    pub fn at_best(&self) -> Vec<(&str, f64)> {
        self.scenes
            .iter()
            .map(|(name, t)| (name.as_str(), t.grid[self.best_at].1))
            .collect()
    }

    /// The result as `tune --json` writes it for several scenes: the joint best point, its
    /// mean and worst, each scene's wrong % there and its own best, and the joint grid.
    pub fn to_json(&self) -> Value {
        json!({
            "technique": self.technique,
            "scenes": self.scenes.iter().map(|(n, _)| n).collect::<Vec<_>>(),
            "best": { "bias": self.best[0], "slope_bias": self.best[1], "normal_offset": self.best[2] },
            "best_mean_wrong_pct": self.best_mean,
            "best_worst_wrong_pct": self.best_worst.0,
            "worst_scene": self.scenes[self.best_worst.1].0,
            "per_scene": self.scenes.iter().zip(self.at_best()).map(|((name, t), (_, w))| json!({
                "scene": name,
                "wrong_pct_at_best": w,
                "own_best": { "bias": t.best[0], "slope_bias": t.best[1], "normal_offset": t.best[2] },
                "own_best_wrong_pct": t.best_wrong_pct,
            })).collect::<Vec<_>>(),
            "grid": self.grid.iter().map(|(p, mean, worst, at)| json!({
                "bias": p[0], "slope_bias": p[1], "normal_offset": p[2],
                "mean_wrong_pct": mean, "worst_wrong_pct": worst, "worst_scene": self.scenes[*at].0,
            })).collect::<Vec<_>>(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The report's claim about the tuning set is true: it is every built-in scene and every
    /// `examples/*.toml` but the held-out ones ([`HELD_OUT_BUILTIN`], [`HELD_OUT_EXAMPLES`],
    /// `examples/held-out/`).
    #[test]
    fn the_tuning_set_is_every_built_in_and_example_scene() {
        let mut want: Vec<String> = penumbra_scene::BUILTIN_SCENES
            .iter()
            .map(|b| b.name.to_string())
            .filter(|n| !HELD_OUT_BUILTIN.contains(&n.as_str()))
            .collect();
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
        for e in std::fs::read_dir(&dir).expect("examples/") {
            let name = e.expect("entry").file_name().to_string_lossy().into_owned();
            let example = format!("examples/{name}");
            if name.ends_with(".toml") && !HELD_OUT_EXAMPLES.contains(&example.as_str()) {
                want.push(example);
            }
        }
        want.sort();
        let mut have: Vec<String> = TUNING_SET.iter().map(|s| s.to_string()).collect();
        have.sort();
        assert_eq!(have, want);
    }

    fn result(wrong: &[f64]) -> TuneResult {
        let points = [[0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [0.02, 1.0, 0.5]];
        let grid: Vec<([f32; 3], f64)> =
            points.iter().copied().zip(wrong.iter().copied()).collect();
        let (i, w) =
            wrong.iter().enumerate().fold(
                (0, f64::INFINITY),
                |a, (i, &w)| if w < a.1 { (i, w) } else { a },
            );
        TuneResult {
            technique: "shadow-map",
            best: grid[i].0,
            grid,
            best_wrong_pct: w,
            best_params: Params::default(),
            created: Created::default(),
        }
    }

    /// The joint best is the lowest mean, not either scene's own best; the worst and its scene
    /// are reported; an exact tie goes to the earlier (smaller) biases.
    #[test]
    fn the_joint_best_is_the_lowest_mean_over_the_scenes() {
        let a = result(&[0.10, 0.50, 0.30]); // own best: point 0
        let b = result(&[0.90, 0.20, 0.40]); // own best: point 1
        let set = TuneSet::of(vec![("a".into(), a), ("b".into(), b)]).expect("same grids");
        // Means 0.50, 0.35, 0.35: point 1 (tied with point 2, which comes later).
        assert_eq!(set.best, [0.01, 0.0, 0.0]);
        assert!((set.best_mean - 0.35).abs() < 1e-12);
        assert_eq!(set.best_worst, (0.50, 0));
        assert_eq!(set.at_best(), vec![("a", 0.50), ("b", 0.20)]);
        assert_eq!(set.grid[0].3, 1, "point 0's worst scene is b");
    }

    /// Grids that are not the same points are refused, naming the scene.
    #[test]
    fn different_grids_are_refused() {
        let a = result(&[0.1, 0.2, 0.3]);
        let mut b = result(&[0.1, 0.2, 0.3]);
        b.grid[2].0 = [0.5, 0.0, 0.0];
        let err = TuneSet::of(vec![("a".into(), a), ("b".into(), b)]).err();
        assert!(err.is_some_and(|e| e.to_string().contains("scene b")));
    }
}
