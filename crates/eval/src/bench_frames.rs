//! `penumbra bench frames`: what each technique costs per frame in a steady state (no
//! read-back, targets and maps kept), beside `none` measured in the same run, and how that cost
//! grows along a sweep (output resolution, shadow-map size, triangle count, number of lights),
//! with the growth exponent k of cost ∝ size^k fitted over the sweep.

use std::sync::Arc;

use anyhow::Result;
use penumbra_render::{FrameRequest, Gpu, Params, Renderer, SceneGpu, TechniqueInfo, View};
use penumbra_scene::{Mesh, Object, Scene};
use serde::{Deserialize, Serialize};

/// The median and the 10th and 90th percentiles of a series.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Spread {
    /// The median (the middle value; the upper of the two middle ones for an even count).
    pub median: f64,
    /// The 10th percentile (nearest rank).
    pub p10: f64,
    /// The 90th percentile (nearest rank).
    pub p90: f64,
}

impl Spread {
    /// The spread of `v`'s values (nearest-rank order statistics); None for an empty series.
    fn of(mut v: Vec<f64>) -> Option<Spread> {
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
        Some(Spread {
            median: at(0.5),
            p10: at(0.1),
            p90: at(0.9),
        })
    }
}

/// One technique's steady-state frames (also what the report reads back from a `bench frames`
/// JSON).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FrameCost {
    /// The technique's registered name.
    pub technique: String,
    /// Timed frames the figures are over (the warm-up frames not counted).
    pub frames: u32,
    /// Wall time per frame (start to the end of its GPU work).
    pub wall_ms: Spread,
    /// GPU time of the whole frame (timestamps, first pass to last); None without them.
    pub gpu_ms: Option<Spread>,
    /// Median GPU ms of every timed scope (the renderer's and the technique's).
    pub stages: Vec<(String, f64)>,
    /// Medians over `none`'s in the same run (`none`'s own: 1): the wall time's ratio.
    pub wall_ratio: f64,
    /// The GPU time's ratio to `none`'s; None without timestamps.
    pub gpu_ratio: Option<f64>,
}

impl FrameCost {
    /// The cost sweeps, plots and the report use: median GPU ms, wall ms without timestamps.
    pub fn cost_ms(&self) -> f64 {
        self.gpu_ms.map_or(self.wall_ms.median, |g| g.median)
    }
}

/// `frames` timed frames of `info` after `warmup` untimed ones.
pub fn measure(
    gpu: &Gpu,
    renderer: &mut Renderer,
    sg: &SceneGpu,
    view: &View,
    info: &'static TechniqueInfo,
    params: &Params,
    (frames, warmup): (u32, u32),
) -> Result<FrameCost> {
    let mut t = info.build(gpu, &renderer.layouts, params)?;
    for _ in 0..warmup.max(1) {
        renderer.render(gpu, sg, view, t.as_mut(), &FrameRequest::TIMED)?;
    }
    let (mut wall, mut frame_gpu) = (Vec::new(), Vec::new());
    let mut stages: Vec<(String, Vec<f64>)> = Vec::new();
    for _ in 0..frames.max(1) {
        let f = renderer.render(gpu, sg, view, t.as_mut(), &FrameRequest::TIMED)?;
        wall.push(f.wall_ms);
        frame_gpu.extend(f.frame_gpu_ms);
        for s in &f.stages {
            let Some(ms) = s.gpu_ms else { continue };
            match stages.iter_mut().find(|(n, _)| *n == s.name) {
                Some((_, v)) => v.push(ms),
                None => stages.push((s.name.clone(), vec![ms])),
            }
        }
    }
    Ok(FrameCost {
        technique: info.name.to_string(),
        frames: frames.max(1),
        wall_ms: Spread::of(wall).unwrap_or(Spread {
            median: 0.0,
            p10: 0.0,
            p90: 0.0,
        }),
        gpu_ms: Spread::of(frame_gpu),
        stages: stages
            .into_iter()
            .filter_map(|(n, v)| Spread::of(v).map(|s| (n, s.median)))
            .collect(),
        wall_ratio: 1.0,
        gpu_ratio: None,
    })
}

/// What a technique that cannot run at some point of a sweep does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OnFailure {
    /// The error ends the bench (the main table: every technique asked for must run).
    Stop,
    /// Reported on stderr and left out of this point (a sweep: e.g. a GPU limit exceeded at
    /// a million triangles), so the point shows no value for it.
    Skip,
}

/// Every technique of `techniques` (and `none` first and again last, for the ratios: the faster
/// of its two runs) on `scene` at the view's size; `tick` before each.
pub fn bench_frames(
    gpu: &Gpu,
    scene: &Scene,
    (width, height): (u32, u32),
    techniques: &[&'static TechniqueInfo],
    sets: &[String],
    (frames, warmup): (u32, u32),
    (tick, on_failure): (&dyn Fn(&str), OnFailure),
) -> Result<Vec<FrameCost>> {
    let mut renderer = Renderer::new(gpu);
    let sg = SceneGpu::new(gpu, scene);
    let view = View::of_scene(scene, width, height);
    let none = penumbra_render::find_technique("none")?;
    let mut list: Vec<&'static TechniqueInfo> = vec![none];
    list.extend(techniques.iter().filter(|t| t.name != "none"));
    let split = crate::compare::split_sets(&list, sets)?;
    let mut out: Vec<FrameCost> = Vec::new();
    for (info, params) in list.iter().zip(split) {
        tick(info.name);
        match measure(
            gpu,
            &mut renderer,
            &sg,
            &view,
            info,
            &params,
            (frames, warmup),
        ) {
            Ok(c) => out.push(c),
            Err(e) if on_failure == OnFailure::Skip && info.name != "none" => {
                eprintln!("bench: {} left out of this point: {e:#}", info.name)
            }
            Err(e) => return Err(e),
        }
    }
    // `none` again at the end: the first frames of a process run slower (threads and caches
    // warming), and the ratios are only as good as their denominator; the faster of the two.
    let again = measure(
        gpu,
        &mut renderer,
        &sg,
        &view,
        none,
        &none.params_from(&[])?,
        (frames, warmup),
    )?;
    if again.cost_ms() < out[0].cost_ms() {
        out[0] = again;
    }
    let (w0, g0) = (out[0].wall_ms.median, out[0].gpu_ms.map(|g| g.median));
    for c in &mut out {
        c.wall_ratio = c.wall_ms.median / w0.max(1e-9);
        c.gpu_ratio = match (c.gpu_ms, g0) {
            (Some(g), Some(n)) if n > 0.0 => Some(g.median / n),
            _ => None,
        };
    }
    Ok(out)
}

/// The least-squares slope k of log(cost) against log(size): cost ∝ size^k. None with fewer
/// than two usable points.
pub fn growth_exponent(points: &[(f64, f64)]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// One technique along a sweep: its median GPU ms (wall ms without timestamps) at each of the
/// sweep's values (None where it was not measured) and the fitted exponent.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepSeries {
    /// The technique's registered name.
    pub technique: String,
    /// Its cost in ms at each of the sweep's values, in the order of [`Sweep::values`].
    pub ms: Vec<Option<f64>>,
    /// The fitted growth exponent k of cost ∝ size^k ([`growth_exponent`]); None with fewer
    /// than two measured points.
    pub exponent: Option<f64>,
}

/// A sweep: the variable (`pixels`, `map_texels`, `triangles`, `lights`), its values, and a
/// series per technique.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Sweep {
    /// What was swept: `pixels`, `map_texels`, `triangles` or `lights`.
    pub variable: String,
    /// The variable's value at each point of the sweep (pixels of the output, texels of a
    /// shadow map, triangles of the scene, or lights), in the order measured.
    pub values: Vec<f64>,
    /// One series per technique, in the order of the first point's run.
    pub series: Vec<SweepSeries>,
}

impl Sweep {
    /// The sweep from one run of [`bench_frames`] per value (the techniques of the first run).
    pub fn of_runs(variable: &str, values: &[f64], runs: &[Vec<FrameCost>]) -> Sweep {
        let series = runs
            .first()
            .map(|first| {
                first
                    .iter()
                    .map(|c| {
                        let ms: Vec<Option<f64>> = runs
                            .iter()
                            .map(|r| {
                                r.iter()
                                    .find(|x| x.technique == c.technique)
                                    .map(FrameCost::cost_ms)
                            })
                            .collect();
                        let pts: Vec<(f64, f64)> = values
                            .iter()
                            .zip(&ms)
                            .filter_map(|(v, m)| m.map(|m| (*v, m)))
                            .collect();
                        SweepSeries {
                            technique: c.technique.clone(),
                            exponent: growth_exponent(&pts),
                            ms,
                        }
                    })
                    .collect()
            })
            .unwrap_or_default();
        Sweep {
            variable: variable.to_string(),
            values: values.to_vec(),
            series,
        }
    }
}

/// The triangle counts `--sweep-triangles` asks for (a scene already larger starts there).
pub const TRIANGLE_TARGETS: [usize; 5] = [10_000, 30_000, 100_000, 300_000, 1_000_000];

/// `scene` with instanced copies of one sphere (4,096 triangles, one shared mesh) standing on
/// a square grid over its floor (the bottom of its bounds), as many as bring it to at least
/// `target` triangles; returns the scene and its triangle count. A scene already that large
/// is returned as it is.
pub fn with_triangles(scene: &Scene, target: usize) -> (Scene, usize) {
    let mut out = scene.clone();
    let base = scene.triangle_count();
    let mesh = Arc::new(Mesh::sphere(1.0, 64, 32));
    let per = mesh.triangle_count().max(1);
    let copies = target.saturating_sub(base).div_ceil(per);
    if copies == 0 {
        return (out, base);
    }
    let b = scene.bounds_ws();
    let ext = b.extent();
    let side = (copies as f64).sqrt().ceil() as usize;
    // A flat or thin scene still gets a square grid: each axis at least a tenth of the largest.
    let span = |e: f32| e.max(ext.max_element() * 0.1).max(1e-3) / side as f32;
    let (cx, cz) = (span(ext.x), span(ext.z));
    let r = 0.3 * cx.min(cz);
    for i in 0..copies {
        let (gx, gz) = ((i % side) as f32, (i / side) as f32);
        let at = glam::Vec3::new(
            b.min.x + (gx + 0.5) * cx,
            b.min.y + r,
            b.min.z + (gz + 0.5) * cz,
        );
        out.objects.push(Object {
            name: format!("sweep copy {i}"),
            mesh: mesh.clone(),
            transform: glam::Mat4::from_scale_rotation_translation(
                glam::Vec3::splat(r),
                glam::Quat::IDENTITY,
                at,
            ),
            color: glam::Vec3::splat(0.7),
        });
    }
    (out, base + copies * per)
}

/// `scene` with `n` lights: its first light and copies of it turned about the vertical axis
/// through the scene's centre by equal angles (directional lights: their directions turned).
pub fn with_lights(scene: &Scene, n: usize) -> Scene {
    let mut out = scene.clone();
    let Some(first) = scene.lights.first().cloned() else {
        return out;
    };
    let centre = scene.bounds_ws().center();
    out.lights = (0..n.max(1))
        .map(|i| {
            let turn =
                glam::Quat::from_rotation_y(std::f32::consts::TAU * i as f32 / n.max(1) as f32);
            let mut l = first.clone();
            l.position_ws = centre + turn * (first.position_ws - centre);
            l.direction_ws = turn * first.direction_ws;
            l
        })
        .collect();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// cost = 3 size² gives k = 2 exactly; a constant gives 0.
    #[test]
    fn the_growth_exponent_is_the_log_log_slope() {
        let sq: Vec<(f64, f64)> = [1.0, 2.0, 4.0, 8.0]
            .iter()
            .map(|&s| (s, 3.0 * s * s))
            .collect();
        assert!((growth_exponent(&sq).expect("k") - 2.0).abs() < 1e-12);
        let flat = [(1.0, 5.0), (10.0, 5.0)];
        assert!(growth_exponent(&flat).expect("k").abs() < 1e-12);
        assert!(growth_exponent(&[(1.0, 1.0)]).is_none());
    }

    /// The copies bring the scene to at least the target, by less than one copy more, and
    /// share one mesh; a scene already larger is left as it is.
    #[test]
    fn triangle_sweeps_add_shared_copies_up_to_the_target() {
        let scene = penumbra_scene::load_scene("default").expect("default scene");
        let base = scene.triangle_count();
        let (big, n) = with_triangles(&scene, 100_000);
        assert_eq!(big.triangle_count(), n);
        assert!((100_000..100_000 + 4096).contains(&n), "{n}");
        let copies = &big.objects[scene.objects.len()..];
        assert!(copies.iter().all(|o| Arc::ptr_eq(&o.mesh, &copies[0].mesh)));
        let (same, m) = with_triangles(&scene, base / 2);
        assert_eq!((same.objects.len(), m), (scene.objects.len(), base));
    }

    #[test]
    fn spreads_are_order_statistics() {
        let s = Spread::of((1..=11).map(f64::from).collect()).expect("spread");
        assert_eq!((s.median, s.p10, s.p90), (6.0, 2.0, 10.0));
        assert!(Spread::of(Vec::new()).is_none());
    }
}
