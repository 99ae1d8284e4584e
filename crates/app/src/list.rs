//! `penumbra list` and `penumbra scenes`: what there is to run.

use anyhow::{Result, bail};
use penumbra_render::all_techniques;
use penumbra_scene::BUILTIN_SCENES;

pub fn list() {
    for t in all_techniques() {
        println!("{:<16} [{}] {}", t.name, t.kind(), t.description);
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

pub fn scenes(export: Option<&str>) -> Result<()> {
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
