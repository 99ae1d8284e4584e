//! `penumbra report`: every technique on each scene, one session per scene, as an offline
//! HTML page (`OUT/index.html`) with `results.json` and one folder of files per scene.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use penumbra_eval::output::write_json;
use penumbra_eval::report::{
    BenchFile, SceneReport, Teach, cost_section, peers_section, scene_dir, scene_report,
    view_scenes, write_index,
};
use penumbra_eval::{Session, SessionOptions, Spent};
use penumbra_scene::Scene;

use crate::common::{AoArgs, check_dims, check_samples, load_scene_verbose, open_gpu};

#[derive(clap::Args)]
pub struct ReportArgs {
    /// Scenes to report on (repeatable; built-in names or files). Default: default. The
    /// built-in scenes some teaching views are about (wide-light, overlap: soft shadow
    /// volumes' known errors) are added after them, scored, with those views only.
    #[arg(long)]
    pub scene: Vec<String>,
    /// Output directory (index.html, results.json and one folder per scene).
    #[arg(long, default_value = "report")]
    pub out: PathBuf,
    /// Stratified samples per light for the area-light reference.
    #[arg(long, default_value_t = 64)]
    pub samples: u32,
    #[command(flatten)]
    pub ao: AoArgs,
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    #[arg(long, default_value_t = 360)]
    pub height: u32,
    /// A `penumbra bench frames --json` file (repeatable): its table and sweep plots go in a
    /// Cost section, and a scene it measured plots quality against its steady-state costs.
    #[arg(long, value_name = "FILE.json")]
    pub bench: Vec<PathBuf>,
    /// Other renderers' committed scores (`scripts/peers.sh` writes docs/peers/threejs-*.json
    /// and heat maps): the section "Other renderers on the same scene" (no browser needed).
    #[arg(long, value_name = "DIR", default_value = "docs/peers")]
    pub peers: PathBuf,
}

pub fn report(a: &ReportArgs, verbose: bool) -> Result<()> {
    check_dims(a.width, a.height)?;
    check_samples("--samples", a.samples)?;
    let ao = a.ao.settings()?;
    let specs = if a.scene.is_empty() {
        vec!["default".to_string()]
    } else {
        a.scene.clone()
    };
    let mut scenes: Vec<(Scene, Teach)> = specs
        .iter()
        .map(|s| Ok((load_scene_verbose(s, verbose)?, Teach::All)))
        .collect::<Result<_>>()?;
    for name in view_scenes() {
        if !scenes.iter().any(|(s, _)| s.name == name) {
            scenes.push((load_scene_verbose(name, verbose)?, Teach::AboutOnly));
        }
    }
    let benches: Vec<BenchFile> = a
        .bench
        .iter()
        .map(|p| BenchFile::read(p))
        .collect::<Result<_>>()?;
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("{}: cannot create directory", a.out.display()))?;
    let gpu = open_gpu(verbose)?;
    let started = Instant::now();
    let (mut stages, mut kinds) = (Spent::default(), Spent::default());
    let mut done: Vec<SceneReport> = Vec::new();
    let mut all_json = Vec::new();
    for (scene, teach) in &scenes {
        eprintln!("report: scene {}", scene.name);
        let mut opts = SessionOptions::new(a.width, a.height, a.samples);
        opts.ao = ao.clone();
        opts.verbose = verbose;
        let start = Instant::now();
        let mut session = Session::new(&gpu, scene, opts)?;
        stages.add("sessions (G-buffer, BVH)", start);
        let mut dir = scene_dir(&scene.name);
        while done.iter().any(|r| r.dir == dir) {
            dir.push('_');
        }
        let (mut r, j) = scene_report(&mut session, &a.out, dir.clone(), *teach)?;
        if let Some(b) = benches.iter().find(|b| b.scene == scene.name) {
            for run in &mut r.runs {
                run.steady_ms = b.cost_of(run.info.name);
            }
        }
        write_json(&a.out.join(&dir).join("results.json"), &j)?;
        all_json.push(j);
        stages.merge(&r.stages);
        kinds.merge(&session.spent);
        done.push(r);
    }
    let start = Instant::now();
    write_json(&a.out.join("results.json"), &all_json)?;
    let mut cost = String::new();
    for (n, b) in benches.iter().enumerate() {
        cost.push_str(&cost_section(&a.out, n, b)?);
    }
    let peers = peers_section(&a.peers, &a.out)?;
    write_index(&a.out, &done, &peers, &cost)?;
    stages.add("the page", start);
    eprintln!("wrote {}", a.out.join("index.html").display());
    if verbose {
        let total = started.elapsed().as_secs_f64();
        eprintln!("report: {total:.1} s after the GPU opened; by stage:");
        for (p, s) in &stages.0 {
            eprintln!("  {p:<28} {s:6.1} s");
        }
        eprintln!("by kind of work (over every stage):");
        for (p, s) in &kinds.0 {
            eprintln!("  {p:<28} {s:6.1} s");
        }
    }
    Ok(())
}
