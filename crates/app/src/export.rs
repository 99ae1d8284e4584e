//! `penumbra export`: a scene as glTF 2.0 for another renderer, with its camera as numbers.

use std::path::PathBuf;

use anyhow::{Result, bail};
use penumbra_scene::export::{camera_json, export_gltf};

use crate::common::{check_dims, check_output_file, load_scene_verbose};

#[derive(clap::Args)]
pub struct ExportArgs {
    /// A built-in scene name (see `penumbra scenes`) or a .toml/.gltf/.glb file.
    #[arg(long, default_value = "default")]
    pub scene: String,
    /// Where to write: FILE.glb (one binary file) or FILE.gltf (JSON, with FILE.bin beside it).
    #[arg(long, value_name = "FILE.glb|FILE.gltf")]
    pub out: PathBuf,
    /// The image the scene will be rendered and scored at: the camera's aspect ratio.
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    #[arg(long, default_value_t = 360)]
    pub height: u32,
    /// Also write the view as numbers: image size, look-at, fitted near/far, the view and
    /// projection matrices (column-major; depth [0, 1] and OpenGL's [-1, 1]), the scene bounds.
    #[arg(long, value_name = "FILE.json")]
    pub camera_json: Option<PathBuf>,
}

pub fn export(a: &ExportArgs, verbose: bool) -> Result<()> {
    check_dims(a.width, a.height)?;
    let ext = a
        .out
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if ext != "glb" && ext != "gltf" {
        bail!("{}: the export must end in .glb or .gltf", a.out.display());
    }
    check_output_file(&a.out, &ext)?;
    if let Some(p) = &a.camera_json {
        check_output_file(p, "json")?;
    }
    let scene = load_scene_verbose(&a.scene, verbose)?;
    let gltf = export_gltf(&scene, a.width as f32 / a.height as f32);
    gltf.write(&a.out)?;
    if let Some(p) = &a.camera_json {
        penumbra_eval::output::write_json(p, &camera_json(&scene, a.width, a.height))?;
    }
    if verbose {
        eprintln!(
            "exported {}: {} objects, {} lights, {} triangles -> {}",
            scene.name,
            scene.objects.len(),
            scene.lights.len(),
            scene.triangle_count(),
            a.out.display()
        );
    }
    Ok(())
}
