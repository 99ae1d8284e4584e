//! `penumbra`: every classic real-time shadow technique, measured against ray-traced truth.
//! The command line only: one module per command, the work in `penumbra-eval` and below.

mod bench;
mod bench_frames;
mod common;
mod compare;
mod export;
mod list;
mod render;
mod report;
mod score;
mod shimmer;
mod tune;
mod view;

use std::process::ExitCode;

use anyhow::Result;
use clap::{Parser, Subcommand};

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
    /// List the shadow techniques, their kind (hard/soft/ambient) and parameters.
    List,
    /// List the built-in scenes, or print one as a TOML scene file.
    Scenes {
        /// Print the named built-in scene as TOML (load it back with --scene FILE.toml).
        #[arg(long, value_name = "NAME")]
        export: Option<String>,
    },
    /// Render a scene with a technique (or several); optionally dump per-pixel data as NPY,
    /// or measure a steady-state frame loop first (--frames).
    Render(render::RenderArgs),
    /// Score techniques against the ray-traced reference on one scene (JSON, images, NPY).
    ///
    /// The truth is geometric (pbrt-v4's OffsetRayOrigin, Mitsuba 3, Cycles): each pixel's
    /// point is snapped onto the triangle drawn there, rays leave along that facet's normal
    /// (turned toward the camera) from Wächter & Binder's integer-ULP offset (Ray Tracing
    /// Gems ch. 6), and where the light is below the facet's plane the facet shadows itself
    /// (the terminator band of smooth-shaded meshes: `terminator_px` in the JSON). The JSON
    /// header says `"origin": "geometric"`.
    #[command(verbatim_doc_comment)]
    Compare(compare::CompareArgs),
    /// Write a scene as glTF 2.0 (.glb or .gltf + .bin) for another renderer: meshes with
    /// penumbra's normals, base colours, the camera, KHR_lights_punctual lights, and in the
    /// scene's extras what glTF cannot say (light sizes, ambient, AO, the exact camera).
    /// Loading the export back gives the same scene, bit for bit.
    Export(export::ExportArgs),
    /// Score another renderer's shadows for a scene and camera: its per-pixel visibility (or
    /// AO) and where its surface is (positions, or depth with its convention), aligned with
    /// penumbra's G-buffer, snapped onto penumbra's facets and judged against the ray-traced
    /// truth as `compare` judges penumbra's techniques. Rows: technique = "outside:NAME".
    Score(score::ScoreArgs),
    /// Score every technique on each scene, with what each teaches, as an offline HTML report.
    Report(report::ReportArgs),
    /// Search a shadow-map technique's bias, slope_bias and normal_offset for the lowest
    /// wrong_pct against the hard reference; print the best values and the error curves.
    Tune(tune::TuneArgs),
    /// Move and turn the camera in small steps and measure flicker_pct: surface pixels whose
    /// hard visibility flips between consecutive frames where the reference's does not.
    Shimmer(shimmer::ShimmerArgs),
    /// Every technique live in a window: camera, lights and parameters in a panel, the A/B
    /// split, debug views, and the error against the ray-traced truth on screen.
    View(view::ViewArgs),
    /// Benchmarks (`penumbra bench reference`, `penumbra bench volumes`).
    Bench {
        #[command(subcommand)]
        what: bench::BenchWhat,
    },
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
    let v = cli.verbose;
    match cli.command {
        Command::List => {
            list::list();
            Ok(())
        }
        Command::Scenes { export } => list::scenes(export.as_deref()),
        Command::Render(a) => render::render(&a, v),
        Command::Compare(a) => compare::compare(&a, v),
        Command::Export(a) => export::export(&a, v),
        Command::Score(a) => score::score_cmd(&a, v),
        Command::Report(a) => report::report(&a, v),
        Command::Tune(a) => tune::tune_cmd(&a, v),
        Command::Shimmer(a) => shimmer::shimmer_cmd(&a, v),
        Command::View(a) => view::view(&a, v),
        Command::Bench { what } => bench::bench(&what, v),
    }
}
