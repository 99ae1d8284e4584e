//! A technique defined outside penumbra's registry (`technique.rs`: the trait implemented
//! here), registered at run time, listed beside the built-in ones and scored by the
//! evaluation session against the truth, beside `shadow-map`:
//!
//! ```sh
//! cargo run --release --example own-technique -- --scene default --json own.json
//! ```

#[path = "technique.rs"]
mod technique;

use anyhow::Result;
use clap::Parser;
use penumbra::eval::compare::{compare_json, run_all};
use penumbra::eval::{Session, SessionOptions};
use penumbra::render::{Gpu, all_techniques, parse_techniques, register};

#[derive(Parser)]
struct Args {
    /// A built-in scene or a .toml/.gltf/.glb file.
    #[arg(long, default_value = "default")]
    scene: String,
    /// Where to write the scores (compare's JSON).
    #[arg(long)]
    json: Option<std::path::PathBuf>,
    #[arg(long, default_value_t = 640)]
    width: u32,
    #[arg(long, default_value_t = 360)]
    height: u32,
}

fn main() -> Result<()> {
    let args = Args::parse();
    register(&technique::CPU_RAYS)?;
    println!("techniques (the last one registered by this program):");
    for t in all_techniques() {
        println!("  {:<20} [{}]", t.name, t.kind());
    }
    let scene = penumbra::scene::load_scene(&args.scene)?;
    let gpu = Gpu::new()?;
    let opts = SessionOptions::new(args.width, args.height, 64);
    let mut session = Session::new(&gpu, &scene, opts)?;
    let runs = run_all(&mut session, &parse_techniques("shadow-map,cpu-rays")?, &[])?;
    for run in &runs {
        for (l, s) in run.scores.iter().enumerate() {
            println!(
                "{:<12} light {l}: wrong {:.3} % (false shadow {:.3} %, false light {:.3} %)",
                run.info.name, s.wrong_pct, s.false_shadow_pct, s.false_light_pct
            );
        }
    }
    if let Some(path) = &args.json {
        penumbra::eval::output::write_json(path, &compare_json(&session, &runs))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
