//! `penumbra tune`: a grid search of a shadow-map technique's biases (lowest wrong % against
//! the hard reference), or of an AO technique's radius scale, bias and intensity (lowest
//! ao_mae against the traced obscurance).

use std::path::PathBuf;

use anyhow::Result;
use penumbra_eval::tune::{TUNED, tune};
use penumbra_eval::tune_ao::{AoTuneResult, tune_ao};
use penumbra_eval::{Session, SessionOptions};
use penumbra_render::parse_techniques;
use penumbra_render::registry::DEFAULT_TECHNIQUE;

use crate::common::{
    AoArgs, check_dims, check_output_file, load_scene_verbose, open_gpu, tagged, write_results,
};

#[derive(clap::Args)]
pub struct TuneArgs {
    /// A built-in scene name (see `penumbra scenes`) or a .toml/.gltf/.glb file.
    #[arg(long, default_value = "default")]
    pub scene: String,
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
    }
    let scene = load_scene_verbose(&a.scene, verbose)?;
    if let Some(j) = &a.json {
        check_output_file(j, "json")?;
    }
    let gpu = open_gpu(verbose)?;
    // Only the hard reference (and the AO one) matter here: one sample per light.
    let mut opts = SessionOptions::new(a.width, a.height, 1);
    opts.ao = ao;
    opts.verbose = verbose;
    let mut session = Session::new(&gpu, &scene, opts)?;
    let mut out = Vec::new();
    for info in techniques {
        if info.reference.is_ambient() {
            let t = tune_ao(&mut session, info, &a.sets)?;
            print_ao(&t, &scene.name);
            out.push(tagged(t.to_json(), &scene, &gpu));
            continue;
        }
        let t = tune(&mut session, info, &a.sets)?;
        println!(
            "{} on {}: best bias={} slope_bias={} normal_offset={} -> wrong_pct {:.3} %",
            info.name, scene.name, t.best[0], t.best[1], t.best[2], t.best_wrong_pct
        );
        for (axis, name) in TUNED.iter().enumerate() {
            let curve: Vec<String> = t
                .curve(axis)
                .iter()
                .map(|(v, w)| format!("{v}: {w:.2}%"))
                .collect();
            println!("  {name:<14} {}", curve.join("  "));
        }
        out.push(tagged(t.to_json(), &scene, &gpu));
    }
    if let Some(j) = &a.json {
        write_results(j, &out)?;
    }
    Ok(())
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
