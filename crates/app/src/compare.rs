//! `penumbra compare`: techniques scored against the ray-traced reference on one scene.

use std::path::PathBuf;

use anyhow::Result;
use penumbra_eval::compare::{Arrays, compare_json, run_all, split_sets, write_dir};
use penumbra_eval::output::write_json;
use penumbra_eval::{Session, SessionOptions};
use penumbra_render::parse_techniques;

use crate::common::{
    AoArgs, check_dims, check_output_file, check_samples, load_scene_verbose, open_gpu,
    print_summary,
};

#[derive(clap::Args)]
pub struct CompareArgs {
    /// A built-in scene name (see `penumbra scenes`) or a .toml/.gltf/.glb file.
    #[arg(long, default_value = "default")]
    pub scene: String,
    /// Technique name (see `penumbra list`), a comma list (a,b,c), or `all`. `planar` is
    /// defined on plane receivers only (visibility 1 elsewhere) and scored on their pixels
    /// alone.
    #[arg(long, default_value = "all")]
    pub technique: String,
    /// Set a technique parameter (repeatable); with several techniques, it goes to those that
    /// have that parameter.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Stratified samples per light for the area-light reference.
    #[arg(long, default_value_t = 64)]
    pub samples: u32,
    #[command(flatten)]
    pub ao: AoArgs,
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    #[arg(long, default_value_t = 360)]
    pub height: u32,
    /// Where to write the scores (JSON).
    #[arg(long, value_name = "FILE.json")]
    pub json: PathBuf,
    /// Also write each technique's image, heat map and dump (`DIR/<technique>/`), and
    /// reference_hard/area/ao .npy and .png (hard and area H×W×L, ao H×W; 1 = lit/open).
    #[arg(long, value_name = "DIR")]
    pub out_dir: Option<PathBuf>,
}

pub fn compare(a: &CompareArgs, verbose: bool) -> Result<()> {
    check_dims(a.width, a.height)?;
    check_samples("--samples", a.samples)?;
    let ao = a.ao.settings()?;
    let techniques = parse_techniques(&a.technique)?;
    split_sets(&techniques, &a.sets)?; // fail on bad --set before any work
    let scene = load_scene_verbose(&a.scene, verbose)?;
    check_output_file(&a.json, "json")?;
    let gpu = open_gpu(verbose)?;
    let mut opts = SessionOptions::new(a.width, a.height, a.samples);
    opts.ao = ao;
    opts.verbose = verbose;
    let mut session = Session::new(&gpu, &scene, opts)?;
    let runs = run_all(&mut session, &techniques, &a.sets)?;
    if let Some(dir) = &a.out_dir {
        write_dir(&mut session, &runs, dir, Arrays::PerTechnique)?;
    }
    write_json(&a.json, &compare_json(&session, &runs))?;
    print_summary(&session, &runs);
    Ok(())
}
