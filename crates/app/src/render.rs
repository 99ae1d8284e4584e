//! `penumbra render`: frames of a scene with one technique or several, a PNG each, optionally
//! a dump of per-pixel data, and with `--frames N` a steady-state loop measured first.

use std::path::{Path, PathBuf};

use anyhow::Result;
use penumbra_eval::bench::{LoopStats, frame_loop};
use penumbra_eval::output::{params_json, stage_rows, write_dump, write_json};
use penumbra_render::registry::DEFAULT_TECHNIQUE;
use penumbra_render::registry::find_ao_technique;
use penumbra_render::technique::WithAo;
use penumbra_render::{
    FrameRequest, Gpu, Params, Renderer, SceneGpu, TechniqueInfo, View, parse_techniques,
};
use penumbra_scene::Scene;
use serde_json::json;

use crate::common::{check_dims, check_frames, check_output_file, load_scene_verbose, open_gpu};

#[derive(clap::Args)]
pub struct RenderArgs {
    /// A built-in scene name (see `penumbra scenes`) or a .toml/.gltf/.glb file.
    #[arg(long, default_value = "default")]
    pub scene: String,
    /// Technique name (see `penumbra list`) or a comma list (a,b,c: one image each, named
    /// `OUT-<technique>.png`). `planar` shadows plane receivers only (visibility 1 elsewhere).
    #[arg(long, default_value = DEFAULT_TECHNIQUE)]
    pub technique: String,
    /// An ambient-occlusion technique to run in the same frame as each shadow technique (e.g.
    /// --technique pcss --ao gtao): the shadow one writes the lights' layers, the AO one the
    /// ambient layer. --set keys go to whichever of them has the parameter (both, if both do).
    #[arg(long, value_name = "AO_TECHNIQUE")]
    pub ao: Option<String>,
    /// Set a technique parameter, e.g. --set bias=0 --set map_size=1024 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Image width in pixels.
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 360)]
    pub height: u32,
    /// Before the image, run this many steady-state frames (no read-back) and print the wall
    /// and GPU time per frame and what was allocated after the first frame.
    #[arg(long, default_value_t = 0)]
    pub frames: u32,
    /// Output PNG of the lit image.
    #[arg(long, value_name = "FILE.png")]
    pub out: PathBuf,
    /// Write position.npy, normal.npy (H×W×3, world space, NaN where no surface),
    /// visibility.npy (H×W×L), image.png and frame.json into DIR (`DIR/<technique>/` for
    /// several techniques).
    #[arg(long, value_name = "DIR")]
    pub dump: Option<PathBuf>,
}

/// Where technique `info`'s image goes: `out` itself for one technique, `OUT-<name>.png` for
/// several.
fn out_path(out: &Path, info: &TechniqueInfo, several: bool) -> PathBuf {
    if !several {
        return out.to_path_buf();
    }
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy())
        .unwrap_or_default();
    out.with_file_name(format!("{stem}-{}.png", info.name))
}

pub fn render(a: &RenderArgs, verbose: bool) -> Result<()> {
    check_dims(a.width, a.height)?;
    if a.frames > 0 {
        check_frames(a.frames, 1)?;
    }
    let techniques = parse_techniques(&a.technique)?;
    let ao = match &a.ao {
        Some(name) => Some(find_ao_technique(name, &techniques)?),
        None => None,
    };
    let mut all = techniques.clone();
    all.extend(ao);
    let mut params: Vec<Params> = penumbra_eval::compare::split_sets(&all, &a.sets)?;
    let ao = ao.zip(if ao.is_some() { params.pop() } else { None });
    let scene = load_scene_verbose(&a.scene, verbose)?;
    check_output_file(&a.out, "png")?;
    let gpu = open_gpu(verbose)?;
    gpu.check_texture_size("--width/--height", a.width, a.height)?;
    let mut renderer = Renderer::new(&gpu);
    let scene_gpu = SceneGpu::new(&gpu, &scene);
    let view = View::of_scene(&scene, a.width, a.height);
    let several = techniques.len() > 1;
    for (info, params) in techniques.into_iter().zip(params) {
        let mut technique = info.build(&gpu, &renderer.layouts, &params)?;
        if let Some((ao_info, ao_params)) = &ao {
            technique = Box::new(WithAo {
                shadow: technique,
                ao: ao_info.build(&gpu, &renderer.layouts, ao_params)?,
            });
        }
        let stats = if a.frames > 0 {
            let s = frame_loop(
                &gpu,
                &mut renderer,
                &scene_gpu,
                &view,
                technique.as_mut(),
                a.frames,
            )?;
            let c = s.created_after_first;
            println!(
                "{}: {} frames at {}x{}: {:.2} ms wall, {} ms GPU per frame (medians); created after the first frame: {} buffers, {} textures, {} bind groups",
                info.name,
                s.frames,
                a.width,
                a.height,
                s.wall_ms,
                s.gpu_ms.map_or("-".into(), |g| format!("{g:.2}")),
                c.buffers,
                c.textures,
                c.bind_groups
            );
            Some(s)
        } else {
            None
        };
        let frame = renderer.render(
            &gpu,
            &scene_gpu,
            &view,
            technique.as_mut(),
            &FrameRequest::EVERYTHING,
        )?;
        if verbose {
            eprintln!("{}: frame {:.1} ms wall", info.name, frame.wall_ms);
            for note in &frame.notes {
                eprintln!("{note}");
            }
        }
        if let Some(dir) = &a.dump {
            let dir = if several {
                dir.join(info.name)
            } else {
                dir.clone()
            };
            write_dump(&dir, &frame)?;
            let mut meta = frame_meta(&scene, info, &params, &gpu, &frame, stats.as_ref());
            if let Some((ao_info, ao_params)) = &ao {
                meta["ao"] = json!({"technique": ao_info.name, "params": params_json(ao_params)});
            }
            write_json(&dir.join("frame.json"), &meta)?;
        }
        let out = out_path(&a.out, info, several);
        penumbra_metrics::write_png_rgba8(&out, a.width, a.height, &frame.color)?;
        if verbose {
            eprintln!("wrote {}", out.display());
        }
    }
    Ok(())
}

fn frame_meta(
    scene: &Scene,
    info: &TechniqueInfo,
    params: &Params,
    gpu: &Gpu,
    frame: &penumbra_render::FrameOutput,
    stats: Option<&LoopStats>,
) -> serde_json::Value {
    json!({
        "scene": scene.name,
        "technique": info.name,
        "kind": info.kind(),
        "params": params_json(params),
        "width": frame.width,
        "height": frame.height,
        "lights": frame.lights,
        "backend": gpu.summary.backend,
        "adapter": gpu.summary.name,
        "driver": gpu.summary.driver,
        "wall_ms": frame.wall_ms,
        "gpu_ms": frame.gpu_ms,
        "frame_gpu_ms": frame.frame_gpu_ms,
        "stages": stage_rows(&frame.stages),
        "notes": frame.notes,
        "frame_loop": stats,
    })
}
