//! `penumbra bench reference`, `penumbra bench volumes` (and `bench frames`, in `bench_frames`).

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use penumbra_eval::bench::{RaysOut, bench_scene, bench_volumes as volumes_rows, bunny_scene_path};
use penumbra_eval::output::write_json;
use penumbra_render::techniques::shadow_volumes;
use serde_json::json;

use crate::common::{
    check_dims, check_frames, check_output_file, check_samples, load_scene_verbose, open_gpu,
};

#[derive(clap::Subcommand)]
pub enum BenchWhat {
    /// Every technique's steady-state frame cost (no read-back; median and spread of wall and
    /// GPU ms, GPU ms per stage) beside `none` measured in the same run, optionally swept over
    /// resolution, map size or light count with the growth exponent fitted.
    Frames(crate::bench_frames::FramesArgs),
    /// Shadow rays per second of the CPU reference (hard and area visibility) and BVH size,
    /// beside the same rays on the GPU (`ray-traced`'s compute BVH walk, timestamps of its
    /// trace pass), on the default scene and the Stanford bunny (examples/bunny.toml, when
    /// ../shared/models is there).
    Reference {
        /// Scenes to measure (default: default and the bunny).
        #[arg(long)]
        scene: Vec<String>,
        #[arg(long, default_value_t = 640)]
        width: u32,
        #[arg(long, default_value_t = 360)]
        height: u32,
        /// Samples per light for area visibility.
        #[arg(long, default_value_t = 64)]
        samples: u32,
        /// Also write the figures as JSON.
        #[arg(long, value_name = "FILE.json")]
        json: Option<PathBuf>,
        /// Write every hard shadow ray traced (7 f32 each: origin, direction, t_max) to FILE,
        /// in groups of one 4x4 pixel block and light (sizes in FILE.groups), the triangles to
        /// FILE.triangles and a header to FILE.json, for timing another tracer on exactly these
        /// rays (one scene only; scripts/embree/run.sh times Embree on them).
        #[arg(long, value_name = "FILE.f32")]
        rays_out: Option<PathBuf>,
        /// The same for the area reference's sample rays (--samples per light; a group is a
        /// 4x4 block's rays for one light and sample index).
        #[arg(long, value_name = "FILE.f32")]
        area_rays_out: Option<PathBuf>,
    },
    /// Cost of shadow-volumes per light: the CPU silhouette search, the CPU and GPU (compute)
    /// extrusions and the stencil pass (GPU timestamps), medians over --frames. Default scene:
    /// the Stanford bunny (examples/bunny.toml, when ../shared/models is there), else `default`.
    Volumes {
        #[arg(long)]
        scene: Option<String>,
        #[arg(long, default_value_t = 640)]
        width: u32,
        #[arg(long, default_value_t = 360)]
        height: u32,
        /// Frames (and CPU runs) to take the medians over.
        #[arg(long, default_value_t = 10)]
        frames: u32,
        /// Set a shadow-volumes parameter, e.g. --set method=zfail (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Also write the figures as JSON.
        #[arg(long, value_name = "FILE.json")]
        json: Option<PathBuf>,
    },
}

pub fn bench(what: &BenchWhat, verbose: bool) -> Result<()> {
    match what {
        BenchWhat::Frames(a) => crate::bench_frames::bench_frames_cmd(a, verbose),
        BenchWhat::Reference {
            scene,
            width,
            height,
            samples,
            json,
            rays_out,
            area_rays_out,
        } => bench_reference(
            scene,
            (*width, *height),
            *samples,
            (
                json.as_deref(),
                RaysOut {
                    hard: rays_out.as_deref(),
                    area: area_rays_out.as_deref(),
                },
            ),
            verbose,
        ),
        BenchWhat::Volumes {
            scene,
            width,
            height,
            frames,
            sets,
            json,
        } => bench_volumes(
            scene.as_deref(),
            (*width, *height),
            *frames,
            sets,
            json.as_deref(),
            verbose,
        ),
    }
}

pub fn bench_reference(
    scenes: &[String],
    (width, height): (u32, u32),
    samples: u32,
    (json, rays_out): (Option<&Path>, RaysOut),
    verbose: bool,
) -> Result<()> {
    check_dims(width, height)?;
    check_samples("--samples", samples)?;
    let mut specs: Vec<String> = scenes.to_vec();
    if specs.is_empty() {
        specs.push("default".into());
        match bunny_scene_path() {
            Some(p) => specs.push(p.display().to_string()),
            None => eprintln!(
                "bench: skipping the bunny (examples/bunny.toml or ../shared/models/stanford-bunny.obj not found)"
            ),
        }
    }
    if let Some(j) = json {
        check_output_file(j, "json")?;
    }
    for (flag, r) in [
        ("--rays-out", rays_out.hard),
        ("--area-rays-out", rays_out.area),
    ] {
        if let Some(r) = r {
            if specs.len() != 1 {
                bail!("{flag}: name exactly one --scene (the rays are one scene's)");
            }
            check_output_file(r, "f32")?;
        }
    }
    let gpu = open_gpu(verbose)?;
    println!(
        "{} threads; {width}x{height}; area: {samples} samples per light",
        rayon::current_num_threads()
    );
    println!(
        "{:<12} {:>10} {:>10} {:>9} {:>14} {:>14} {:>14} {:>14}",
        "scene",
        "triangles",
        "build ms",
        "BVH MB",
        "hard Mrays/s",
        "area Mrays/s",
        "GPU hard",
        "GPU area"
    );
    let mut rows = Vec::new();
    for s in &specs {
        let scene = load_scene_verbose(s, verbose)?;
        let r = bench_scene(&gpu, &scene, width, height, samples, 3, rays_out)?;
        let g = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2}"));
        println!(
            "{:<12} {:>10} {:>10.1} {:>9.2} {:>14.2} {:>14.2} {:>14} {:>14}",
            r.scene,
            r.triangles,
            r.build_ms,
            r.bvh_mb,
            r.hard_mrays,
            r.area_mrays,
            g(r.gpu_hard_mrays),
            g(r.gpu_area_mrays)
        );
        rows.push(r.to_json());
    }
    if let Some(j) = json {
        write_json(
            j,
            &json!({ "threads": rayon::current_num_threads(), "width": width, "height": height, "samples": samples, "rows": rows }),
        )?;
    }
    Ok(())
}

pub fn bench_volumes(
    scene: Option<&str>,
    (width, height): (u32, u32),
    frames: u32,
    sets: &[String],
    json: Option<&Path>,
    verbose: bool,
) -> Result<()> {
    check_dims(width, height)?;
    check_frames(frames, 1)?;
    shadow_volumes::INFO.params_from(sets)?;
    let spec = match scene {
        Some(s) => s.to_string(),
        None => match bunny_scene_path() {
            Some(p) => p.display().to_string(),
            None => {
                eprintln!(
                    "bench: the bunny is not there (examples/bunny.toml, ../shared/models/stanford-bunny.obj): using the default scene"
                );
                "default".into()
            }
        },
    };
    let scene = load_scene_verbose(&spec, verbose)?;
    if scene.lights.is_empty() {
        bail!("{spec}: the scene has no lights: nothing to cast shadows from");
    }
    if let Some(j) = json {
        check_output_file(j, "json")?;
    }
    let gpu = open_gpu(verbose)?;
    let rows = volumes_rows(&gpu, &scene, width, height, frames, sets)?;
    println!(
        "shadow-volumes on {} ({} triangles), {width}x{height}, medians of {frames}; {} ({})",
        scene.name,
        scene.triangle_count(),
        gpu.summary.name,
        gpu.summary.backend
    );
    println!(
        "{:<6} {:<12} {:<7} {:>9} {:>10} {:>9} {:>13} {:>15} {:>15} {:>11}",
        "light",
        "kind",
        "method",
        "casting",
        "silhouette",
        "vol tris",
        "cpu silh. ms",
        "cpu silh+ext ms",
        "gpu extrude ms",
        "stencil ms"
    );
    let opt = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.3}"));
    for r in &rows {
        println!(
            "{:<6} {:<12} {:<7} {:>9} {:>10} {:>9} {:>13.3} {:>15.3} {:>15} {:>11}",
            r.light,
            r.light_kind,
            r.method,
            r.casting_triangles,
            r.silhouette_edges,
            r.volume_triangles,
            r.cpu_silhouette_ms,
            r.cpu_extrusion_ms,
            opt(r.gpu_extrusion_ms),
            opt(r.stencil_ms)
        );
    }
    if let Some(j) = json {
        write_json(
            j,
            &json!({
                "scene": scene.name,
                "triangles": scene.triangle_count(),
                "width": width,
                "height": height,
                "frames": frames,
                "backend": gpu.summary.backend,
                "adapter": gpu.summary.name,
                "threads": rayon::current_num_threads(),
                "lights": rows.iter().map(|r| r.to_json()).collect::<Vec<_>>(),
            }),
        )?;
    }
    Ok(())
}
