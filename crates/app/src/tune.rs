//! `penumbra tune`: a grid search of a shadow-map technique's biases (lowest wrong % against
//! the hard reference), or of an AO technique's radius scale, bias and intensity (lowest
//! ao_mae against the traced obscurance).

use std::path::PathBuf;

use anyhow::{Result, bail};
use penumbra_eval::tune::{TUNED, TuneResult, TuneSet, tune};
use penumbra_eval::tune_ao::{AoTuneResult, tune_ao};
use penumbra_eval::{Session, SessionOptions};
use penumbra_render::parse_techniques;
use penumbra_render::registry::DEFAULT_TECHNIQUE;

use crate::common::{
    AoArgs, check_dims, check_output_file, load_scene_verbose, open_gpu, tagged, write_results,
};

#[derive(clap::Args)]
pub struct TuneArgs {
    /// A built-in scene name (see `penumbra scenes`) or a .toml/.gltf/.glb file. Repeat it to
    /// tune one default for several scenes (shadow-map techniques): the grid on each, the
    /// point with the lowest mean wrong % chosen, the worst scene's beside it.
    #[arg(long = "scene", default_value = "default")]
    pub scenes: Vec<String>,
    /// A technique with bias, slope_bias and normal_offset (shadow-map, pcf, pcss, …), or an
    /// AO technique (its radius_scale, bias, intensity or power, whichever it has, against the
    /// traced obscurance: ssao, ssao-height, gtao, ao-self), or a comma list of them (tuned
    /// one after the other).
    #[arg(long, default_value = DEFAULT_TECHNIQUE)]
    pub technique: String,
    /// Fix other parameters (repeatable), e.g. --set map_size=1024.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    #[command(flatten)]
    pub ao: AoArgs,
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    #[arg(long, default_value_t = 360)]
    pub height: u32,
    /// Also write the grid, the best values and the curves as JSON (a list for several
    /// techniques).
    #[arg(long, value_name = "FILE.json")]
    pub json: Option<PathBuf>,
}

pub fn tune_cmd(a: &TuneArgs, verbose: bool) -> Result<()> {
    check_dims(a.width, a.height)?;
    let ao = a.ao.settings()?;
    let techniques = parse_techniques(&a.technique)?;
    for info in &techniques {
        info.params_from(&a.sets)?; // bad keys fail before any work
        if a.scenes.len() > 1 && info.reference.is_ambient() {
            bail!(
                "--technique {}: tuning over several scenes is for the shadow-map biases; an AO technique takes one --scene",
                info.name
            );
        }
    }
    let scenes = a
        .scenes
        .iter()
        .map(|s| load_scene_verbose(s, verbose))
        .collect::<Result<Vec<_>>>()?;
    if let Some(j) = &a.json {
        check_output_file(j, "json")?;
    }
    let gpu = open_gpu(verbose)?;
    // Only the hard reference (and the AO one) matter here: one sample per light.
    let mut opts = SessionOptions::new(a.width, a.height, 1);
    opts.ao = ao;
    opts.verbose = verbose;
    // Per technique, its grid on each scene (one session per scene at a time).
    let mut grids: Vec<Vec<(String, TuneResult)>> = techniques.iter().map(|_| Vec::new()).collect();
    let mut out = Vec::new();
    for scene in &scenes {
        let mut session = Session::new(&gpu, scene, opts.clone())?;
        for (info, grids) in techniques.iter().zip(&mut grids) {
            if info.reference.is_ambient() {
                let t = tune_ao(&mut session, info, &a.sets)?;
                print_ao(&t, &scene.name);
                out.push(tagged(t.to_json(), scene, &gpu));
                continue;
            }
            let t = tune(&mut session, info, &a.sets)?;
            print_tune(&t, info.name, &scene.name);
            if scenes.len() == 1 {
                out.push(tagged(t.to_json(), scene, &gpu));
            }
            grids.push((scene.name.clone(), t));
        }
    }
    if scenes.len() > 1 {
        for (info, grids) in techniques.iter().zip(grids) {
            let set = TuneSet::of(grids)?;
            print_set(&set, info.name);
            let mut j = set.to_json();
            j["backend"] = serde_json::json!(gpu.summary.backend);
            j["adapter"] = serde_json::json!(gpu.summary.name);
            out.push(j);
        }
    }
    if let Some(j) = &a.json {
        write_results(j, &out)?;
    }
    Ok(())
}

fn print_tune(t: &TuneResult, technique: &str, scene: &str) {
    println!(
        "{technique} on {scene}: best bias={} slope_bias={} normal_offset={} -> wrong_pct {:.3} %",
        t.best[0], t.best[1], t.best[2], t.best_wrong_pct
    );
    for (axis, name) in TUNED.iter().enumerate() {
        let curve: Vec<String> = t
            .curve(axis)
            .iter()
            .map(|(v, w)| format!("{v}: {w:.2}%"))
            .collect();
        println!("  {name:<14} {}", curve.join("  "));
    }
}

fn print_set(set: &TuneSet, technique: &str) {
    let (worst, at) = set.best_worst;
    println!(
        "{technique} over {} scenes: best bias={} slope_bias={} normal_offset={} -> mean wrong_pct {:.3} %, worst {:.3} % ({})",
        set.scenes.len(),
        set.best[0],
        set.best[1],
        set.best[2],
        set.best_mean,
        worst,
        set.scenes[at].0
    );
    for ((scene, t), (_, w)) in set.scenes.iter().zip(set.at_best()) {
        println!(
            "  {scene:<24} {w:.3} % here, {:.3} % at its own best",
            t.best_wrong_pct
        );
    }
}

fn print_ao(t: &AoTuneResult, scene: &str) {
    let best: Vec<String> = t
        .axes
        .iter()
        .zip(&t.best)
        .map(|((n, _), v)| format!("{n}={v}"))
        .collect();
    println!(
        "{} on {scene}: best {} -> ao_mae {:.4} (defaults: {:.4})",
        t.technique,
        best.join(" "),
        t.best_ao_mae,
        t.default_ao_mae
    );
    for (axis, (name, _)) in t.axes.iter().enumerate() {
        let curve: Vec<String> = t
            .curve(axis)
            .iter()
            .map(|(v, m)| format!("{v}: {m:.4}"))
            .collect();
        println!("  {name:<14} {}", curve.join("  "));
    }
}
