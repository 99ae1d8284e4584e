//! `penumbra bench frames`: every technique's steady-state frame cost beside `none`'s, and how
//! it grows along a sweep.

use std::path::PathBuf;

use anyhow::{Result, bail};
use penumbra_eval::bench_frames::{
    FrameCost, OnFailure, Sweep, TRIANGLE_TARGETS, bench_frames, with_lights, with_triangles,
};
use penumbra_eval::output::write_json;
use penumbra_eval::progress::bar;
use penumbra_render::{Gpu, TechniqueInfo, parse_techniques};
use penumbra_scene::Scene;
use serde_json::json;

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
    /// Also sweep the triangle count (10 k to 1 M: instanced copies of a 4,096-triangle sphere
    /// on a grid over the floor); cost ∝ triangles^k.
    #[arg(long)]
    pub sweep_triangles: bool,
    /// Also sweep the number of lights (1, 2, 4, 8, 16: the first light turned about the
    /// scene's centre); cost ∝ lights^k.
    #[arg(long)]
    pub sweep_lights: bool,
    /// Write everything as JSON (the adapter, backend, driver, CPU and git revision with it).
    #[arg(long, value_name = "FILE.json")]
    pub json: Option<PathBuf>,
    /// Write each sweep's plot (cost against the variable, one line per technique, log–log)
    /// as `DIR/<variable>.svg`. `penumbra report --bench FILE.json` draws the same plots.
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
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
    (label, on_failure): (&str, OnFailure),
) -> Result<Vec<FrameCost>> {
    let pb = bar(techniques.len() as u64 + 1, label);
    let out = bench_frames(
        gpu,
        scene,
        size,
        techniques,
        sets,
        (a.frames, a.warmup),
        (
            &|name| {
                pb.set_message(format!("{label}: {name}"));
                pb.inc(1);
            },
            on_failure,
        ),
    )?;
    pb.finish_and_clear();
    Ok(out)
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
    let costs = run(
        &gpu,
        &scene,
        size,
        &techniques,
        &a.sets,
        a,
        ("frames", OnFailure::Stop),
    )?;
    println!(
        "{} at {}x{}, {} frames after {} ({}, {})",
        scene.name, a.width, a.height, a.frames, a.warmup, gpu.summary.name, gpu.summary.backend
    );
    print_costs(&costs);
    let sweeps = sweeps(&gpu, &scene, &techniques, a)?;
    for s in &sweeps {
        let ks: Vec<String> = s
            .series
            .iter()
            .map(|t| match t.exponent {
                Some(k) => format!("{} {k:.2}", t.technique),
                None => format!("{} -", t.technique),
            })
            .collect();
        println!(
            "sweep {v}: exponent k (cost ∝ {v}^k): {}",
            ks.join(", "),
            v = s.variable
        );
    }
    if let Some(dir) = &a.plots {
        let title = format!(
            "{} on {} ({})",
            scene.name, gpu.summary.name, gpu.summary.backend
        );
        for s in &sweeps {
            let path = dir.join(format!("{}.svg", s.variable));
            penumbra_eval::report::write_sweep_svg(&path, s, &title)?;
            println!("wrote {}", path.display());
        }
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
) -> Result<Vec<Sweep>> {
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
                (&format!("{w}x{h}"), OnFailure::Skip),
            )?);
        }
        let px: Vec<f64> = heights.iter().map(|&h| (h * 16 / 9 * h) as f64).collect();
        sweeps.push(Sweep::of_runs("pixels", &px, &runs));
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
                (&format!("map {m}"), OnFailure::Skip),
            )?);
        }
        let texels: Vec<f64> = sizes.iter().map(|&m| (m as f64).powi(2)).collect();
        sweeps.push(Sweep::of_runs("map_texels", &texels, &runs));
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
                (&format!("{n} lights"), OnFailure::Skip),
            )?);
        }
        let ns: Vec<f64> = counts.iter().map(|&n| n as f64).collect();
        sweeps.push(Sweep::of_runs("lights", &ns, &runs));
    }
    if a.sweep_triangles {
        let (mut runs, mut counts) = (Vec::new(), Vec::new());
        for target in TRIANGLE_TARGETS {
            let (big, n) = with_triangles(scene, target);
            if counts.last().is_some_and(|&c| c >= n as f64) {
                continue; // the scene alone is past this target
            }
            counts.push(n as f64);
            runs.push(run(
                gpu,
                &big,
                size,
                techniques,
                &a.sets,
                a,
                (&format!("{n} triangles"), OnFailure::Skip),
            )?);
        }
        sweeps.push(Sweep::of_runs("triangles", &counts, &runs));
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
