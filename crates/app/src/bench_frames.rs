//! `penumbra bench frames`: every technique's steady-state frame cost beside `none`'s, and how
//! it grows along a sweep.

use std::path::PathBuf;

use anyhow::{Result, bail};
use penumbra_eval::bench_frames::{FrameCost, bench_frames, growth_exponent, with_lights};
use penumbra_eval::output::write_json;
use penumbra_eval::progress::bar;
use penumbra_render::{Gpu, TechniqueInfo, parse_techniques};
use penumbra_scene::Scene;
use serde_json::{Value, json};

use crate::common::{check_dims, check_frames, check_output_file, load_scene_verbose, open_gpu};

#[derive(clap::Args)]
pub struct FramesArgs {
    /// A built-in scene name or a .toml/.gltf/.glb file.
    #[arg(long, default_value = "default")]
    pub scene: String,
    /// Technique name, comma list or `all` (`none` is always measured first, for the ratios).
    #[arg(long, default_value = "all")]
    pub technique: String,
    /// Set a technique parameter (repeatable); it goes to every technique that has it.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    #[arg(long, default_value_t = 720)]
    pub height: u32,
    /// Timed frames per technique (medians and 10th/90th percentiles over them).
    #[arg(long, default_value_t = 30)]
    pub frames: u32,
    /// Untimed frames first (pipelines compiled, maps and bakes made).
    #[arg(long, default_value_t = 3)]
    pub warmup: u32,
    /// Also sweep the output height (360, 540, 720, 1080 at 16:9) and fit cost ∝ pixels^k.
    #[arg(long)]
    pub sweep_resolution: bool,
    /// Also sweep `map_size` (512 to 4096) for the techniques that have it; cost ∝ texels^k.
    #[arg(long)]
    pub sweep_map_size: bool,
    /// Also sweep the number of lights (1, 2, 4, 8, 16: the first light turned about the
    /// scene's centre); cost ∝ lights^k.
    #[arg(long)]
    pub sweep_lights: bool,
    /// Write everything as JSON (the adapter, backend, driver, CPU and git revision with it).
    #[arg(long, value_name = "FILE.json")]
    pub json: Option<PathBuf>,
}

fn cpu_name() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}

fn git_revision() -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into())
}

fn run(
    gpu: &Gpu,
    scene: &Scene,
    size: (u32, u32),
    techniques: &[&'static TechniqueInfo],
    sets: &[String],
    a: &FramesArgs,
    label: &str,
) -> Result<Vec<FrameCost>> {
    let pb = bar(techniques.len() as u64 + 1, label);
    let out = bench_frames(
        gpu,
        scene,
        size,
        techniques,
        sets,
        (a.frames, a.warmup),
        &|name| {
            pb.set_message(format!("{label}: {name}"));
            pb.inc(1);
        },
    )?;
    pb.finish_and_clear();
    Ok(out)
}

/// One sweep: per technique its median GPU (else wall) ms at each value, and the exponent.
fn sweep_json(variable: &str, values: &[f64], runs: &[Vec<FrameCost>]) -> Value {
    let mut series = serde_json::Map::new();
    let mut exponents = serde_json::Map::new();
    let Some(first) = runs.first() else {
        return json!({ "variable": variable });
    };
    for c in first {
        let ms: Vec<Option<f64>> = runs
            .iter()
            .map(|r| {
                r.iter()
                    .find(|x| x.technique == c.technique)
                    .map(|x| x.gpu_ms.map_or(x.wall_ms.median, |g| g.median))
            })
            .collect();
        let pts: Vec<(f64, f64)> = values
            .iter()
            .zip(&ms)
            .filter_map(|(v, m)| m.map(|m| (*v, m)))
            .collect();
        exponents.insert(c.technique.into(), json!(growth_exponent(&pts)));
        series.insert(c.technique.into(), json!(ms));
    }
    json!({ "variable": variable, "values": values, "ms": series, "exponent": exponents })
}

pub fn bench_frames_cmd(a: &FramesArgs, verbose: bool) -> Result<()> {
    check_dims(a.width, a.height)?;
    check_frames(a.frames, 1)?;
    let techniques = parse_techniques(&a.technique)?;
    penumbra_eval::compare::split_sets(&techniques, &a.sets)?;
    let scene = load_scene_verbose(&a.scene, verbose)?;
    if let Some(j) = &a.json {
        check_output_file(j, "json")?;
    }
    let gpu = open_gpu(verbose)?;
    gpu.check_texture_size("--width/--height", a.width, a.height)?;
    let size = (a.width, a.height);
    let costs = run(&gpu, &scene, size, &techniques, &a.sets, a, "frames")?;
    println!(
        "{} at {}x{}, {} frames after {} ({}, {})",
        scene.name, a.width, a.height, a.frames, a.warmup, gpu.summary.name, gpu.summary.backend
    );
    print_costs(&costs);
    let sweeps = sweeps(&gpu, &scene, &techniques, a)?;
    for s in &sweeps {
        println!(
            "sweep {}: exponents k (cost ∝ {}^k): {}",
            s["variable"], s["variable"], s["exponent"]
        );
    }
    if let Some(j) = &a.json {
        write_json(
            j,
            &json!({
                "scene": scene.name,
                "width": a.width,
                "height": a.height,
                "frames": a.frames,
                "warmup": a.warmup,
                "adapter": gpu.summary.name,
                "backend": gpu.summary.backend,
                "driver": gpu.summary.driver,
                "cpu": cpu_name(),
                "git_revision": git_revision(),
                "techniques": costs,
                "sweeps": sweeps,
            }),
        )?;
    }
    Ok(())
}

/// The sweeps `a` asks for, each run over its values.
fn sweeps(
    gpu: &Gpu,
    scene: &Scene,
    techniques: &[&'static TechniqueInfo],
    a: &FramesArgs,
) -> Result<Vec<Value>> {
    let size = (a.width, a.height);
    let mut sweeps = Vec::new();
    if a.sweep_resolution {
        let heights = [360u32, 540, 720, 1080];
        let mut runs = Vec::new();
        for h in heights {
            let w = h * 16 / 9;
            runs.push(run(
                gpu,
                scene,
                (w, h),
                techniques,
                &a.sets,
                a,
                &format!("{w}x{h}"),
            )?);
        }
        let px: Vec<f64> = heights.iter().map(|&h| (h * 16 / 9 * h) as f64).collect();
        sweeps.push(sweep_json("pixels", &px, &runs));
    }
    if a.sweep_map_size {
        let mapped: Vec<&'static TechniqueInfo> = techniques
            .iter()
            .copied()
            .filter(|t| t.has_param("map_size"))
            .collect();
        if mapped.is_empty() {
            bail!("--sweep-map-size: none of the techniques has a map_size parameter");
        }
        let sizes = [512u32, 1024, 2048, 4096];
        let mut runs = Vec::new();
        for m in sizes {
            let mut sets = a.sets.clone();
            sets.retain(|s| !s.trim_start().starts_with("map_size="));
            sets.push(format!("map_size={m}"));
            runs.push(run(
                gpu,
                scene,
                size,
                &mapped,
                &sets,
                a,
                &format!("map {m}"),
            )?);
        }
        let texels: Vec<f64> = sizes.iter().map(|&m| (m as f64).powi(2)).collect();
        sweeps.push(sweep_json("map_texels", &texels, &runs));
    }
    if a.sweep_lights {
        if scene.lights.is_empty() {
            bail!("--sweep-lights: scene {} has no light to copy", scene.name);
        }
        let counts = [1usize, 2, 4, 8, 16];
        let mut runs = Vec::new();
        for n in counts {
            let lit = with_lights(scene, n);
            runs.push(run(
                gpu,
                &lit,
                size,
                techniques,
                &a.sets,
                a,
                &format!("{n} lights"),
            )?);
        }
        let ns: Vec<f64> = counts.iter().map(|&n| n as f64).collect();
        sweeps.push(sweep_json("lights", &ns, &runs));
    }
    Ok(sweeps)
}

fn print_costs(costs: &[FrameCost]) {
    println!(
        "{:<20} {:>10} {:>10} {:>10} {:>8} {:>8}",
        "technique", "wall ms", "GPU ms", "GPU p90", "x none", "x wall"
    );
    for c in costs {
        let g = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2}"));
        println!(
            "{:<20} {:>10.2} {:>10} {:>10} {:>8} {:>8.2}",
            c.technique,
            c.wall_ms.median,
            g(c.gpu_ms.map(|s| s.median)),
            g(c.gpu_ms.map(|s| s.p90)),
            g(c.gpu_ratio),
            c.wall_ratio
        );
    }
}
