//! `penumbra view`: the interactive viewer (a window; see `penumbra-viewer`).

use std::path::PathBuf;

use anyhow::{Result, bail};
use penumbra_render::registry::DEFAULT_TECHNIQUE;
use penumbra_viewer::state::Overlay;
use penumbra_viewer::{ViewOptions, ViewerState};

use crate::common::{check_dims, check_frames, check_output_file, load_scene_verbose};

#[derive(clap::Args)]
pub struct ViewArgs {
    /// A built-in scene name (see `penumbra scenes`) or a .toml/.gltf/.glb file.
    #[arg(long, default_value = "default")]
    pub scene: String,
    /// The technique shown first (see `penumbra list`; the panel switches it).
    #[arg(long, default_value = DEFAULT_TECHNIQUE)]
    pub technique: String,
    /// An ambient-occlusion technique beside it.
    #[arg(long, value_name = "AO_TECHNIQUE")]
    pub ao: Option<String>,
    /// Set a parameter of the technique, as `render --set` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Start with the A/B split on, side B showing this technique.
    #[arg(long, value_name = "TECHNIQUE")]
    pub split: Option<String>,
    /// A parameter of side B (repeatable; needs --split).
    #[arg(long = "set-b", value_name = "KEY=VALUE")]
    pub sets_b: Vec<String>,
    /// Start with "Compare with ray-traced truth" on and this overlay: none, error (the
    /// false-shadow/false-light heat map) or taxonomy.
    #[arg(long, value_name = "OVERLAY")]
    pub compare: Option<String>,
    /// Window width in pixels (the panel takes the left 330 of them).
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    /// Window height in pixels.
    #[arg(long, default_value_t = 720)]
    pub height: u32,
    /// Render this many frames, save the last one (--screenshot) and exit. With --compare,
    /// the last frame waits for the truth.
    #[arg(long)]
    pub frames: Option<u32>,
    /// Where --frames saves its last frame (PNG, and FILE.png.json: where the 3D view is).
    #[arg(long, value_name = "FILE.png")]
    pub screenshot: Option<PathBuf>,
}

pub fn view(a: &ViewArgs, verbose: bool) -> Result<()> {
    check_dims(a.width, a.height)?;
    if a.width < 400 || a.height < 200 {
        bail!(
            "--width {} --height {}: the window needs at least 400 × 200 pixels (the panel is 330 wide)",
            a.width,
            a.height
        );
    }
    if let Some(n) = a.frames {
        check_frames(n, 1)?;
    }
    if a.screenshot.is_some() && a.frames.is_none() {
        bail!("--screenshot needs --frames N (F12 saves screenshots while the viewer runs)");
    }
    if let Some(p) = &a.screenshot {
        check_output_file(p, "png")?;
    }
    if !a.sets_b.is_empty() && a.split.is_none() {
        bail!("--set-b needs --split TECHNIQUE");
    }
    let overlay = a.compare.as_deref().map(Overlay::parse).transpose()?;
    if let Some(why) = penumbra_viewer::window::missing_display() {
        bail!(why);
    }
    let scene = load_scene_verbose(&a.scene, verbose)?;
    let mut state = ViewerState::new(scene, &a.technique, a.ao.as_deref())?;
    state.a.params = state.a.technique.params_from(&a.sets)?;
    if let Some(b) = &a.split {
        state.set_split(true);
        if let Some(side) = &mut state.b {
            side.set_technique(penumbra_render::find_technique(b)?);
            side.params = side.technique.params_from(&a.sets_b)?;
            side.revision = penumbra_viewer::state::next_revision();
        }
    }
    if let Some(o) = overlay {
        state.compare = true;
        state.overlay = o;
    }
    penumbra_viewer::run(
        state,
        ViewOptions {
            width: a.width,
            height: a.height,
            frames: a.frames,
            screenshot: a.screenshot.clone(),
            wait_for_truth: overlay.is_some(),
        },
    )
}
