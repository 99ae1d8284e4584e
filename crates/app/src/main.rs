//! `penumbra`: every classic real-time shadow technique, measured against ray-traced truth.

mod bench;
mod compare;
mod report;
mod shimmer;
mod tune;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use penumbra_metrics::score::mean_over_lights;
use penumbra_render::{Gpu, Params, Renderer, SceneGpu, find_technique};
use penumbra_scene::{BUILTIN_SCENES, HalfEdgeMesh, Scene, load_scene};
use serde_json::json;

#[derive(Parser)]
#[command(
    name = "penumbra",
    version,
    about = "Real-time shadow techniques on wgpu, measured against ray-traced ground truth",
    long_about = "Real-time shadow techniques on wgpu, measured against ray-traced ground truth.\n\n\
        Runs headless on any wgpu adapter. Set WGPU_BACKEND=vulkan or WGPU_BACKEND=gl to choose \
        the backend (default: Vulkan, falling back to GL). On a machine without a GPU, Mesa's \
        lavapipe (`apt-get install mesa-vulkan-drivers`) gives Vulkan; OpenGL via llvmpipe works \
        without it."
)]
struct Cli {
    /// Print the chosen adapter and backend, scene statistics and timings.
    #[arg(short, long, global = true)]
    verbose: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the shadow techniques, their kind (hard/soft) and parameters.
    List,
    /// List the built-in scenes, or print one as a TOML scene file.
    Scenes {
        /// Print the named built-in scene as TOML (load it back with --scene FILE.toml).
        #[arg(long, value_name = "NAME")]
        export: Option<String>,
    },
    /// Render one frame of a scene with one technique; optionally dump per-pixel data as NPY.
    Render(RenderArgs),
    /// Score techniques against the ray-traced reference on one scene (JSON, images, NPY).
    Compare(CompareArgs),
    /// Run `compare` for every technique on each scene and write an offline HTML report.
    Report(ReportArgs),
    /// Search a shadow-map technique's bias, slope_bias and normal_offset for the lowest
    /// wrong_pct against the hard reference; print the best values and the error curves.
    Tune(TuneArgs),
    /// Move and turn the camera in small steps and measure flicker_pct: surface pixels whose
    /// hard visibility flips between consecutive frames where the reference's does not.
    Shimmer(ShimmerArgs),
    /// Benchmarks (`penumbra bench reference`, `penumbra bench volumes`).
    Bench {
        #[command(subcommand)]
        what: BenchWhat,
    },
}

#[derive(Subcommand)]
enum BenchWhat {
    /// Shadow rays per second of the CPU reference (hard and area visibility) and BVH size,
    /// on the default scene and the Stanford bunny (examples/bunny.toml, when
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

#[derive(clap::Args)]
struct CompareArgs {
    /// A built-in scene name (see `penumbra scenes`) or a .toml/.gltf/.glb file.
    #[arg(long, default_value = "default")]
    scene: String,
    /// Technique name (see `penumbra list`), or `all`. `planar` is defined on plane receivers
    /// only (visibility 1 elsewhere) and scored on their pixels alone.
    #[arg(long, default_value = "all")]
    technique: String,
    /// Set a technique parameter (repeatable); with `all`, it goes to the techniques that
    /// have that parameter.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Stratified samples per light for the area-light reference.
    #[arg(long, default_value_t = 64)]
    samples: u32,
    #[arg(long, default_value_t = 640)]
    width: u32,
    #[arg(long, default_value_t = 360)]
    height: u32,
    /// Where to write the scores (JSON).
    #[arg(long, value_name = "FILE.json")]
    json: PathBuf,
    /// Also write each technique's image, heat map and dump (DIR/<technique>/), and
    /// reference_hard/area .npy and .png.
    #[arg(long, value_name = "DIR")]
    out_dir: Option<PathBuf>,
}

#[derive(clap::Args)]
struct TuneArgs {
    /// A built-in scene name (see `penumbra scenes`) or a .toml/.gltf/.glb file.
    #[arg(long, default_value = "default")]
    scene: String,
    /// A technique with bias, slope_bias and normal_offset (shadow-map, pcf, pcss).
    #[arg(long, default_value = "shadow-map")]
    technique: String,
    /// Fix other parameters (repeatable), e.g. --set map_size=1024.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    #[arg(long, default_value_t = 640)]
    width: u32,
    #[arg(long, default_value_t = 360)]
    height: u32,
    /// Also write the grid, the best values and the curves as JSON.
    #[arg(long, value_name = "FILE.json")]
    json: Option<PathBuf>,
}

#[derive(clap::Args)]
struct ShimmerArgs {
    /// A built-in scene name (see `penumbra scenes`) or a .toml/.gltf/.glb file.
    #[arg(long, default_value = "pillars")]
    scene: String,
    /// Technique name (see `penumbra list`).
    #[arg(long, default_value = "cascaded")]
    technique: String,
    /// Set a technique parameter (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Frames along the camera path.
    #[arg(long, default_value_t = 60)]
    frames: u32,
    #[arg(long, default_value_t = 640)]
    width: u32,
    #[arg(long, default_value_t = 360)]
    height: u32,
    /// Also write the result as JSON.
    #[arg(long, value_name = "FILE.json")]
    json: Option<PathBuf>,
}

#[derive(clap::Args)]
struct ReportArgs {
    /// Scenes to report on (repeatable; built-in names or files). Default: default.
    #[arg(long)]
    scene: Vec<String>,
    /// Output directory (index.html, results.json and one folder per scene).
    #[arg(long, default_value = "report")]
    out: PathBuf,
    /// Stratified samples per light for the area-light reference.
    #[arg(long, default_value_t = 64)]
    samples: u32,
    #[arg(long, default_value_t = 640)]
    width: u32,
    #[arg(long, default_value_t = 360)]
    height: u32,
}

#[derive(clap::Args)]
struct RenderArgs {
    /// A built-in scene name (see `penumbra scenes`) or a .toml/.gltf/.glb file.
    #[arg(long, default_value = "default")]
    scene: String,
    /// Technique name (see `penumbra list`). `planar` shadows plane receivers only
    /// (visibility 1 elsewhere).
    #[arg(long, default_value = "shadow-map")]
    technique: String,
    /// Set a technique parameter, e.g. --set bias=0 --set map_size=1024 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Image width in pixels.
    #[arg(long, default_value_t = 640)]
    width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 360)]
    height: u32,
    /// Output PNG of the lit image.
    #[arg(long, value_name = "FILE.png")]
    out: PathBuf,
    /// Write position.npy, normal.npy (H×W×3, world space, NaN where no surface),
    /// visibility.npy (H×W×L), image.png and frame.json into DIR.
    #[arg(long, value_name = "DIR")]
    dump: Option<PathBuf>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One line: the chain of causes joined by ": ".
            eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::List => {
            list();
            Ok(())
        }
        Command::Scenes { export } => scenes(export.as_deref()),
        Command::Render(args) => render(&args, cli.verbose),
        Command::Compare(args) => compare_cmd(&args, cli.verbose),
        Command::Report(args) => report_cmd(&args, cli.verbose),
        Command::Tune(args) => tune_cmd(&args, cli.verbose),
        Command::Shimmer(args) => shimmer_cmd(&args, cli.verbose),
        Command::Bench {
            what:
                BenchWhat::Reference {
                    scene,
                    width,
                    height,
                    samples,
                    json,
                },
        } => bench_cmd(&scene, width, height, samples, json.as_deref(), cli.verbose),
        Command::Bench {
            what:
                BenchWhat::Volumes {
                    scene,
                    width,
                    height,
                    frames,
                    sets,
                    json,
                },
        } => bench_volumes_cmd(
            scene.as_deref(),
            (width, height),
            frames,
            &sets,
            json.as_deref(),
            cli.verbose,
        ),
    }
}

fn list() {
    for t in penumbra_render::REGISTRY {
        println!("{:<16} [{}] {}", t.name, t.kind.name(), t.description);
        for p in t.params {
            println!(
                "    {:<12} = {:<8} ({})  {}",
                p.name,
                p.default,
                p.domain(),
                p.help
            );
        }
    }
}

fn scenes(export: Option<&str>) -> Result<()> {
    match export {
        None => {
            for s in BUILTIN_SCENES {
                println!("{:<10} {}", s.name, s.description);
            }
        }
        Some(name) => {
            let Some(s) = penumbra_scene::builtin::builtin_scene(name) else {
                bail!(
                    "unknown scene \"{name}\": valid built-in scenes are {}",
                    penumbra_scene::builtin::builtin_names().join(", ")
                );
            };
            print!("{}", s.toml);
        }
    }
    Ok(())
}

/// The most pixels one frame may have: each pixel holds ~60 bytes of targets and read-backs
/// per light, so 8192 × 8192 is already gigabytes.
const MAX_PIXELS: u64 = 8192 * 8192;

/// Image size checks before any work: not zero, not absurd (the device limit per dimension is
/// checked once the GPU is open).
fn check_dims(width: u32, height: u32) -> Result<()> {
    for (name, v) in [("width", width), ("height", height)] {
        if v == 0 {
            bail!("--{name} 0: must be at least 1 pixel");
        }
    }
    if width as u64 * height as u64 > MAX_PIXELS {
        bail!(
            "--width {width} --height {height}: {} pixels is more than the {MAX_PIXELS} a frame may have",
            width as u64 * height as u64
        );
    }
    Ok(())
}

/// The most samples per light the area reference takes (64 is the default; 1024 is the
/// literature's ground truth).
const MAX_SAMPLES: u32 = 16384;

fn check_samples(samples: u32) -> Result<()> {
    if samples == 0 || samples > MAX_SAMPLES {
        bail!("--samples {samples}: must be in 1..={MAX_SAMPLES}");
    }
    Ok(())
}

/// Loads the scene and reports mesh problems on --verbose (open or non-manifold meshes are
/// rendered as they are; they are not errors).
fn load_scene_verbose(spec: &str, verbose: bool) -> Result<Scene> {
    let scene = load_scene(spec)?;
    if verbose {
        eprintln!(
            "scene {}: {} objects, {} triangles, {} lights",
            scene.name,
            scene.objects.len(),
            scene.triangle_count(),
            scene.lights.len()
        );
        let mut seen = std::collections::HashSet::new();
        for o in &scene.objects {
            if !seen.insert(std::sync::Arc::as_ptr(&o.mesh)) {
                continue;
            }
            let r = HalfEdgeMesh::from_mesh(&o.mesh).report;
            if !r.is_closed_manifold() {
                eprintln!(
                    "  mesh {}: {} boundary edges, {} non-manifold edges (open mesh: two-sided)",
                    o.name, r.boundary_edges, r.non_manifold_edges
                );
            }
        }
    }
    Ok(scene)
}

fn open_gpu(verbose: bool) -> Result<Gpu> {
    let gpu = Gpu::new()?;
    if verbose {
        eprintln!(
            "adapter: {} ({}, backend {}, driver {})",
            gpu.summary.name, gpu.summary.device_type, gpu.summary.backend, gpu.summary.driver
        );
    }
    Ok(gpu)
}

fn render(a: &RenderArgs, verbose: bool) -> Result<()> {
    check_dims(a.width, a.height)?;
    let info = find_technique(&a.technique)?;
    let params = Params::from_sets(info.name, info.params, &a.sets)?;
    let scene = load_scene_verbose(&a.scene, verbose)?;
    check_output_file(&a.out, "png")?;

    let gpu = open_gpu(verbose)?;
    gpu.check_texture_size("--width/--height", a.width, a.height)?;
    let renderer = Renderer::new(&gpu);
    let scene_gpu = SceneGpu::new(&gpu, &scene);
    let mut technique = info.build(&gpu, &renderer.layouts, &params)?;
    let frame = renderer.render(&gpu, &scene_gpu, technique.as_mut(), a.width, a.height)?;
    if verbose {
        eprintln!("frame: {:.1} ms wall", frame.wall_ms);
    }

    if let Some(dir) = &a.dump {
        compare::write_dump(dir, &frame)?;
        let meta = json!({
            "scene": scene.name,
            "technique": info.name,
            "kind": info.kind.name(),
            "params": compare::params_json(&params),
            "width": a.width,
            "height": a.height,
            "lights": frame.lights,
            "backend": gpu.summary.backend,
            "adapter": gpu.summary.name,
            "driver": gpu.summary.driver,
            "wall_ms": frame.wall_ms,
            "gpu_ms": frame.gpu_ms,
            "stages": compare::stages_json(&frame.stages),
        });
        compare::write_json(&dir.join("frame.json"), &meta)?;
    }
    penumbra_metrics::write_png_rgba8(&a.out, a.width, a.height, &frame.color)?;
    if verbose {
        eprintln!("wrote {}", a.out.display());
    }
    Ok(())
}

/// Fails early, before any work, when an output file cannot be written where asked.
fn check_output_file(path: &Path, ext: &str) -> Result<()> {
    if path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.eq_ignore_ascii_case(ext))
        != Some(true)
    {
        bail!("{}: output file must end in .{ext}", path.display());
    }
    if let Some(parent) = path.parent()
        && !parent.as_os_str().is_empty()
        && !parent.is_dir()
    {
        bail!(
            "{}: directory {} does not exist",
            path.display(),
            parent.display()
        );
    }
    Ok(())
}

fn techniques_for(name: &str) -> Result<Vec<&'static penumbra_render::TechniqueInfo>> {
    if name == "all" {
        Ok(penumbra_render::REGISTRY.iter().collect())
    } else {
        Ok(vec![find_technique(name)?])
    }
}

fn compare_cmd(a: &CompareArgs, verbose: bool) -> Result<()> {
    check_dims(a.width, a.height)?;
    check_samples(a.samples)?;
    let techniques = techniques_for(&a.technique)?;
    compare::split_sets(&techniques, &a.sets)?; // fail on bad --set before any work
    let scene = load_scene_verbose(&a.scene, verbose)?;
    check_output_file(&a.json, "json")?;
    let gpu = open_gpu(verbose)?;
    let c = compare::compare(
        &gpu,
        &scene,
        &compare::CompareOptions {
            techniques,
            sets: &a.sets,
            samples: a.samples,
            width: a.width,
            height: a.height,
            verbose,
        },
    )?;
    if let Some(dir) = &a.out_dir {
        c.write_dir(dir)?;
    }
    compare::write_json(&a.json, &c.to_json())?;
    print_summary(&c);
    Ok(())
}

fn print_summary(c: &compare::Comparison) {
    println!(
        "{:<16} {:>5} {:>8} {:>8} {:>8} {:>8} {:>8} {:>7} {:>9}",
        "technique", "light", "wrong%", "fshadow%", "flight%", "mae", "pen.mae", "flip", "wall ms"
    );
    for r in &c.runs {
        for (l, s) in r.scores.iter().enumerate() {
            println!(
                "{:<16} {:>5} {:>8.2} {:>8.2} {:>8.2} {:>8.4} {:>8} {:>7.4} {:>9.1}",
                r.info.name,
                l,
                s.wrong_pct,
                s.false_shadow_pct,
                s.false_light_pct,
                s.mae,
                s.penumbra_mae.map_or("-".into(), |v| format!("{v:.4}")),
                r.flip_mean,
                r.wall_ms
            );
        }
    }
}

fn report_cmd(a: &ReportArgs, verbose: bool) -> Result<()> {
    check_dims(a.width, a.height)?;
    check_samples(a.samples)?;
    let specs = if a.scene.is_empty() {
        vec!["default".to_string()]
    } else {
        a.scene.clone()
    };
    let scenes: Vec<Scene> = specs
        .iter()
        .map(|s| load_scene_verbose(s, verbose))
        .collect::<Result<_>>()?;
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("{}: cannot create directory", a.out.display()))?;
    let gpu = open_gpu(verbose)?;
    let mut done: Vec<report::SceneReport> = Vec::new();
    let mut all_json = Vec::new();
    for scene in &scenes {
        eprintln!("report: scene {}", scene.name);
        let c = compare::compare(
            &gpu,
            scene,
            &compare::CompareOptions {
                techniques: penumbra_render::REGISTRY.iter().collect(),
                sets: &[],
                samples: a.samples,
                width: a.width,
                height: a.height,
                verbose,
            },
        )?;
        let mut dir = report::scene_dir(&scene.name);
        while done.iter().any(|r| r.dir == dir) {
            dir.push('_');
        }
        c.write_dir(&a.out.join(&dir))?;
        let mut j = c.to_json();
        // Bias tuning of the plain shadow map, and its artifacts provoked on purpose.
        let (mut tuned, mut artifacts) = (None, Vec::new());
        let session = if scene.lights.is_empty() {
            None
        } else {
            Some(compare::Session::new(
                &gpu, scene, a.width, a.height, 1, verbose,
            )?)
        };
        if let (Ok(sm), Some(session)) = (find_technique("shadow-map"), &session) {
            let t = tune::tune(session, sm, &[])?;
            j["tune"] = t.to_json();
            let [b, sl, no] = t.best;
            let variants = [
                (
                    "acne",
                    "every cure zeroed: bias=0 slope_bias=0 normal_offset=0".to_string(),
                    vec![0.0, 0.0, 0.0],
                    "none",
                ),
                (
                    "peter-panning",
                    format!("ten times the tuned bias: bias={}", 10.0 * b),
                    vec![10.0 * b, sl, no],
                    "none",
                ),
                (
                    "front-faces",
                    "cull=front: the depth pass stores back faces".to_string(),
                    vec![b, sl, no],
                    "front",
                ),
            ];
            let mut arts = Vec::new();
            for (slug, label, v, cull) in variants {
                let sets = [
                    format!("bias={}", v[0]),
                    format!("slope_bias={}", v[1]),
                    format!("normal_offset={}", v[2]),
                    format!("cull={cull}"),
                ];
                let params = Params::from_sets(sm.name, sm.params, &sets)?;
                let run = session.run(sm, params)?;
                let sub = a.out.join(&dir).join("artifacts").join(slug);
                compare::write_dump(&sub, &run.frame)?;
                penumbra_metrics::write_png_rgba8(
                    &sub.join("heatmap.png"),
                    a.width,
                    a.height,
                    &run.heat_map,
                )?;
                arts.push(json!({
                    "artifact": slug,
                    "params": compare::params_json(&run.params),
                    "wrong_pct": mean_over_lights(&run.scores, |s| s.wrong_pct),
                    "false_shadow_pct": mean_over_lights(&run.scores, |s| s.false_shadow_pct),
                    "false_light_pct": mean_over_lights(&run.scores, |s| s.false_light_pct),
                }));
                artifacts.push((slug.to_string(), label, run));
            }
            j["artifacts"] = serde_json::Value::Array(arts);
            tuned = Some(t);
        }
        // The stencil techniques' teaching views: planar's double blending without the
        // stencil, and the shadow volumes' overdraw (their cost is fill).
        let mut stencil_views = Vec::new();
        if let Some(session) = &session {
            let views = [
                (
                    "planar",
                    "double-blending",
                    "planar with stencil=off at opacity 0.5: overlapping projected triangles darken again and again",
                    &["stencil=off", "opacity=0.5"][..],
                ),
                (
                    "planar",
                    "blend-once",
                    "planar with the stencil (equal, then increment) at opacity 0.5: every shadowed pixel darkened exactly once",
                    &["opacity=0.5"][..],
                ),
                (
                    "shadow-volumes",
                    "volume-overdraw",
                    "shadow-volumes with debug=volumes: how many volume faces cover each pixel (blue 1, red 16 and more)",
                    &["debug=volumes"][..],
                ),
            ];
            for (tech, slug, caption, sets) in views {
                let info = find_technique(tech)?;
                let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
                let run = session.run(info, Params::from_sets(info.name, info.params, &sets)?)?;
                let sub = a.out.join(&dir).join("views").join(slug);
                compare::write_dump(&sub, &run.frame)?;
                stencil_views.push((slug.to_string(), caption.to_string(), run));
            }
        }
        // Shimmer of cascades with and without stabilisation, where there is a sun.
        let mut shimmers = Vec::new();
        let sun = scene
            .lights
            .iter()
            .any(|l| l.kind == penumbra_scene::LightKind::Directional);
        if let (true, Ok(casc)) = (sun, find_technique("cascaded")) {
            for st in ["true", "false"] {
                let params =
                    Params::from_sets(casc.name, casc.params, &[format!("stabilize={st}")])?;
                shimmers.push(shimmer::shimmer(
                    &gpu, scene, casc, &params, 60, a.width, a.height,
                )?);
            }
            j["shimmer"] = serde_json::Value::Array(shimmers.iter().map(|r| r.to_json()).collect());
        }
        compare::write_json(&a.out.join(&dir).join("results.json"), &j)?;
        all_json.push(j);
        print_summary(&c);
        done.push(report::SceneReport {
            dir,
            comparison: c,
            tune: tuned,
            artifacts,
            views: stencil_views,
            shimmer: shimmers,
        });
    }
    compare::write_json(
        &a.out.join("results.json"),
        &serde_json::Value::Array(all_json),
    )?;
    report::write_index(&a.out, &done)?;
    eprintln!("wrote {}", a.out.join("index.html").display());
    Ok(())
}

fn bench_cmd(
    scenes: &[String],
    width: u32,
    height: u32,
    samples: u32,
    json: Option<&Path>,
    verbose: bool,
) -> Result<()> {
    check_dims(width, height)?;
    check_samples(samples)?;
    let mut specs: Vec<String> = scenes.to_vec();
    if specs.is_empty() {
        specs.push("default".into());
        match bench::bunny_scene_path() {
            Some(p) => specs.push(p.display().to_string()),
            None => eprintln!(
                "bench: skipping the bunny (examples/bunny.toml or ../shared/models/stanford-bunny.obj not found)"
            ),
        }
    }
    if let Some(j) = json {
        check_output_file(j, "json")?;
    }
    let gpu = open_gpu(verbose)?;
    println!(
        "{} threads; {width}x{height}; area: {samples} samples per light",
        rayon::current_num_threads()
    );
    println!(
        "{:<12} {:>10} {:>10} {:>9} {:>14} {:>14}",
        "scene", "triangles", "build ms", "BVH MB", "hard Mrays/s", "area Mrays/s"
    );
    let mut rows = Vec::new();
    for s in &specs {
        let scene = load_scene_verbose(s, verbose)?;
        let r = bench::bench_scene(&gpu, &scene, width, height, samples, 3)?;
        println!(
            "{:<12} {:>10} {:>10.1} {:>9.2} {:>14.2} {:>14.2}",
            r.scene, r.triangles, r.build_ms, r.bvh_mb, r.hard_mrays, r.area_mrays
        );
        rows.push(r.to_json());
    }
    if let Some(j) = json {
        compare::write_json(
            j,
            &json!({ "threads": rayon::current_num_threads(), "width": width, "height": height, "samples": samples, "rows": rows }),
        )?;
    }
    Ok(())
}

fn bench_volumes_cmd(
    scene: Option<&str>,
    (width, height): (u32, u32),
    frames: u32,
    sets: &[String],
    json: Option<&Path>,
    verbose: bool,
) -> Result<()> {
    check_dims(width, height)?;
    if !(1..=10_000).contains(&frames) {
        bail!("--frames {frames}: must be in 1..=10000");
    }
    let info = find_technique("shadow-volumes")?;
    Params::from_sets(info.name, info.params, sets)?;
    let spec = match scene {
        Some(s) => s.to_string(),
        None => match bench::bunny_scene_path() {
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
    let rows = bench::bench_volumes(&gpu, &scene, width, height, frames, sets)?;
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
        compare::write_json(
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

fn tune_cmd(a: &TuneArgs, verbose: bool) -> Result<()> {
    check_dims(a.width, a.height)?;
    let info = find_technique(&a.technique)?;
    Params::from_sets(info.name, info.params, &a.sets)?; // bad keys fail before any work
    let scene = load_scene_verbose(&a.scene, verbose)?;
    if let Some(j) = &a.json {
        check_output_file(j, "json")?;
    }
    let gpu = open_gpu(verbose)?;
    // Only the hard reference matters here: one sample per light.
    let session = compare::Session::new(&gpu, &scene, a.width, a.height, 1, verbose)?;
    let t = tune::tune(&session, info, &a.sets)?;
    println!(
        "{} on {}: best bias={} slope_bias={} normal_offset={} -> wrong_pct {:.3} %",
        info.name, scene.name, t.best[0], t.best[1], t.best[2], t.best_wrong_pct
    );
    for (axis, name) in tune::TUNED.iter().enumerate() {
        let curve: Vec<String> = t
            .curve(axis)
            .iter()
            .map(|(v, w)| format!("{v}: {w:.2}%"))
            .collect();
        println!("  {name:<14} {}", curve.join("  "));
    }
    if let Some(j) = &a.json {
        let mut v = t.to_json();
        v["scene"] = json!(scene.name);
        v["backend"] = json!(gpu.summary.backend);
        v["adapter"] = json!(gpu.summary.name);
        compare::write_json(j, &v)?;
    }
    Ok(())
}

fn shimmer_cmd(a: &ShimmerArgs, verbose: bool) -> Result<()> {
    check_dims(a.width, a.height)?;
    if !(2..=10_000).contains(&a.frames) {
        bail!("--frames {}: must be in 2..=10000", a.frames);
    }
    let info = find_technique(&a.technique)?;
    let params = Params::from_sets(info.name, info.params, &a.sets)?;
    let scene = load_scene_verbose(&a.scene, verbose)?;
    if let Some(j) = &a.json {
        check_output_file(j, "json")?;
    }
    let gpu = open_gpu(verbose)?;
    let r = shimmer::shimmer(&gpu, &scene, info, &params, a.frames, a.width, a.height)?;
    println!(
        "{} on {}, {} frames: flicker_pct {:.4} % (surface points held still), screen_flicker_pct {:.4} % (image moving too)",
        info.name, scene.name, r.frames, r.flicker_pct, r.screen_flicker_pct
    );
    if let Some(j) = &a.json {
        let mut v = r.to_json();
        v["scene"] = json!(scene.name);
        v["backend"] = json!(gpu.summary.backend);
        v["adapter"] = json!(gpu.summary.name);
        compare::write_json(j, &v)?;
    }
    Ok(())
}
