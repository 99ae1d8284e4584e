//! `penumbra`: every classic real-time shadow technique, measured against ray-traced truth.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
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
}

#[derive(clap::Args)]
struct RenderArgs {
    /// A built-in scene name (see `penumbra scenes`) or a .toml/.gltf/.glb file.
    #[arg(long, default_value = "default")]
    scene: String,
    /// Technique name (see `penumbra list`).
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

fn check_size(name: &str, v: u32) -> Result<()> {
    if v == 0 {
        bail!("--{name} 0: must be at least 1 pixel");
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

fn adapter_json(gpu: &Gpu) -> serde_json::Value {
    json!({
        "backend": gpu.summary.backend,
        "adapter": gpu.summary.name,
        "driver": gpu.summary.driver,
        "device_type": gpu.summary.device_type,
    })
}

fn params_json(p: &Params) -> serde_json::Value {
    let mut m = serde_json::Map::new();
    for (k, v) in &p.0 {
        let val = match v {
            penumbra_render::ParamValue::Float(x) => json!(x),
            penumbra_render::ParamValue::Int(x) => json!(x),
            penumbra_render::ParamValue::Choice(s) => json!(s),
        };
        m.insert(k.clone(), val);
    }
    serde_json::Value::Object(m)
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
    check_size("width", a.width)?;
    check_size("height", a.height)?;
    let info = find_technique(&a.technique)?;
    let params = Params::from_sets(info.name, info.params, &a.sets)?;
    let scene = load_scene_verbose(&a.scene, verbose)?;
    check_output_file(&a.out, "png")?;

    let gpu = open_gpu(verbose)?;
    gpu.check_texture_size("--width/--height", a.width, a.height)?;
    let renderer = Renderer::new(&gpu);
    let scene_gpu = SceneGpu::new(&gpu, &scene);
    let mut technique = (info.create)(&gpu, &renderer.layouts, &params)?;
    let frame = renderer.render(&gpu, &scene_gpu, technique.as_mut(), a.width, a.height)?;
    if verbose {
        eprintln!("frame: {:.1} ms wall", frame.wall_ms);
    }

    if let Some(dir) = &a.dump {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create directory", dir.display()))?;
        let (h, w, l) = (a.height as u64, a.width as u64, frame.lights as u64);
        let flat = |v: &[[f32; 3]]| v.iter().flatten().copied().collect::<Vec<f32>>();
        penumbra_metrics::write_npy_f32(
            &dir.join("position.npy"),
            &[h, w, 3],
            &flat(&frame.position),
        )?;
        penumbra_metrics::write_npy_f32(&dir.join("normal.npy"), &[h, w, 3], &flat(&frame.normal))?;
        penumbra_metrics::write_npy_f32(
            &dir.join("visibility.npy"),
            &[h, w, l],
            &frame.visibility,
        )?;
        penumbra_metrics::write_png_rgba8(&dir.join("image.png"), a.width, a.height, &frame.color)?;
        let meta = json!({
            "scene": scene.name,
            "technique": info.name,
            "kind": info.kind.name(),
            "params": params_json(&params),
            "width": a.width,
            "height": a.height,
            "lights": frame.lights,
            "backend": gpu.summary.backend,
            "adapter": gpu.summary.name,
            "gpu": adapter_json(&gpu),
            "wall_ms": frame.wall_ms,
        });
        let text = serde_json::to_string_pretty(&meta)?;
        penumbra_metrics::write_atomic(&dir.join("frame.json"), |w| {
            use std::io::Write;
            w.write_all(text.as_bytes())?;
            Ok(())
        })?;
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
