//! `penumbra shimmer`: flicker of a technique's shadows over a camera path.

use std::path::PathBuf;

use anyhow::Result;
use penumbra_eval::shimmer::shimmer;
use penumbra_eval::{Session, SessionOptions};
use penumbra_render::parse_techniques;
use penumbra_render::registry::DEFAULT_SHIMMER;

use crate::common::{
    check_dims, check_frames, check_output_file, load_scene_verbose, open_gpu, tagged,
    write_results,
};

#[derive(clap::Args)]
pub struct ShimmerArgs {
    /// A built-in scene name (see `penumbra scenes`) or a .toml/.gltf/.glb file.
    #[arg(long, default_value = "pillars")]
    pub scene: String,
    /// Technique name (see `penumbra list`), or a comma list measured one after the other.
    #[arg(long, default_value = DEFAULT_SHIMMER)]
    pub technique: String,
    /// Set a technique parameter (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Frames along the camera path.
    #[arg(long, default_value_t = 60)]
    pub frames: u32,
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    #[arg(long, default_value_t = 360)]
    pub height: u32,
    /// Also write the result as JSON (a list for several techniques).
    #[arg(long, value_name = "FILE.json")]
    pub json: Option<PathBuf>,
}

pub fn shimmer_cmd(a: &ShimmerArgs, verbose: bool) -> Result<()> {
    check_dims(a.width, a.height)?;
    check_frames(a.frames, 2)?;
    let techniques = parse_techniques(&a.technique)?;
    let params = penumbra_eval::compare::split_sets(&techniques, &a.sets)?;
    let scene = load_scene_verbose(&a.scene, verbose)?;
    if let Some(j) = &a.json {
        check_output_file(j, "json")?;
    }
    let gpu = open_gpu(verbose)?;
    let mut opts = SessionOptions::new(a.width, a.height, 1);
    opts.verbose = verbose;
    let mut session = Session::new(&gpu, &scene, opts)?;
    let mut out = Vec::new();
    for (info, params) in techniques.into_iter().zip(params) {
        let r = shimmer(&mut session, info, &params, a.frames)?;
        println!(
            "{} on {}, {} frames: flicker_pct {:.4} % (surface points held still), screen_flicker_pct {:.4} % (image moving too)",
            info.name, scene.name, r.frames, r.flicker_pct, r.screen_flicker_pct
        );
        out.push(tagged(r.to_json(), &scene, &gpu));
    }
    if let Some(j) = &a.json {
        write_results(j, &out)?;
    }
    Ok(())
}
