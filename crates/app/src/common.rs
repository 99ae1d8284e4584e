//! What every command shares: the checks of sizes and counts before any work, loading a scene
//! (with its mesh report on `--verbose`), opening the GPU, output-file checks, the ambient
//! occlusion options and the score table printed after `compare`.

use std::path::Path;

use anyhow::{Result, bail};
use penumbra_eval::{AoSettings, Session, TechniqueRun};
use penumbra_render::Gpu;
use penumbra_scene::{HalfEdgeMesh, Scene, load_scene};

/// The most pixels one frame may have: each pixel holds ~60 bytes of targets and read-backs
/// per light, so 8192 × 8192 is already gigabytes.
pub const MAX_PIXELS: u64 = 8192 * 8192;

/// The most samples per light the area reference takes (64 is the default; 1024 is the
/// literature's ground truth).
pub const MAX_SAMPLES: u32 = 16384;

/// Image size checks before any work: not zero, not absurd (the device limit per dimension is
/// checked once the GPU is open).
pub fn check_dims(width: u32, height: u32) -> Result<()> {
    for (name, v) in [("width", width), ("height", height)] {
        if v == 0 {
            bail!("--{name} 0: must be at least 1 pixel");
        }
    }
    if width as u64 * height as u64 > MAX_PIXELS {
        bail!(
            "--width {width} --height {height}: {} pixels is more than the {MAX_PIXELS} a frame may have",
            width as u64 * height as u64
        );
    }
    Ok(())
}

pub fn check_samples(flag: &str, samples: u32) -> Result<()> {
    if samples == 0 || samples > MAX_SAMPLES {
        bail!("{flag} {samples}: must be in 1..={MAX_SAMPLES}");
    }
    Ok(())
}

/// `--frames` within `lo..=10000`.
pub fn check_frames(frames: u32, lo: u32) -> Result<()> {
    if !(lo..=10_000).contains(&frames) {
        bail!("--frames {frames}: must be in {lo}..=10000");
    }
    Ok(())
}

/// The ambient-occlusion reference's definition (`compare`, `report`).
#[derive(clap::Args, Clone, Debug)]
pub struct AoArgs {
    /// AO radius L_max in world units (default: the scene's `[ambient_occlusion] radius`, else
    /// 5% of its bounding-box diagonal).
    #[arg(long, value_name = "DISTANCE", allow_negative_numbers = true)]
    pub ao_radius: Option<f32>,
    /// Obscurance falloff ρ(L): step, linear, sqrt or exp (1 − e^(−3L/L_max)) (default: the
    /// scene's `[ambient_occlusion] falloff`, else linear).
    #[arg(long)]
    pub ao_falloff: Option<String>,
    /// Cosine-weighted rays per pixel for the AO reference.
    #[arg(long, default_value_t = 64)]
    pub ao_samples: u32,
}

impl AoArgs {
    /// The settings, checked (the radius against the scene when the session opens).
    pub fn settings(&self) -> Result<AoSettings> {
        check_samples("--ao-samples", self.ao_samples)?;
        if let Some(r) = self.ao_radius
            && !(r.is_finite() && r > 0.0)
        {
            bail!("--ao-radius {r}: must be a positive, finite distance");
        }
        if let Some(f) = &self.ao_falloff
            && !penumbra_reference::Falloff::NAMES.contains(&f.as_str())
        {
            bail!(
                "--ao-falloff {f}: valid falloffs are {}",
                penumbra_reference::Falloff::NAMES.join(", ")
            );
        }
        Ok(AoSettings {
            radius: self.ao_radius,
            falloff: self.ao_falloff.clone(),
            samples: self.ao_samples,
        })
    }
}

/// Loads the scene and reports mesh problems on --verbose (open or non-manifold meshes are
/// rendered as they are; they are not errors).
pub fn load_scene_verbose(spec: &str, verbose: bool) -> Result<Scene> {
    let scene = load_scene(spec)?;
    if verbose {
        eprintln!(
            "scene {}: {} objects, {} triangles, {} lights",
            scene.name,
            scene.objects.len(),
            scene.triangle_count(),
            scene.lights.len()
        );
        let mut seen = std::collections::HashSet::new();
        for o in &scene.objects {
            if !seen.insert(std::sync::Arc::as_ptr(&o.mesh)) {
                continue;
            }
            let r = HalfEdgeMesh::from_mesh(&o.mesh).report;
            if !r.is_closed_manifold() {
                eprintln!(
                    "  mesh {}: {} boundary edges, {} non-manifold edges (open mesh: two-sided)",
                    o.name, r.boundary_edges, r.non_manifold_edges
                );
            }
        }
    }
    Ok(scene)
}

pub fn open_gpu(verbose: bool) -> Result<Gpu> {
    let gpu = Gpu::new()?;
    if verbose {
        eprintln!(
            "adapter: {} ({}, backend {}, driver {})",
            gpu.summary.name, gpu.summary.device_type, gpu.summary.backend, gpu.summary.driver
        );
        // The limits the techniques' refusals name (volume buffers, PSV's tree, the maps).
        let l = gpu.device.limits();
        eprintln!(
            "limits: max_storage_buffer_binding_size {} MiB, max_buffer_size {} MiB, {} storage buffers per stage, {} compute invocations per workgroup, max_texture_dimension_2d {}",
            l.max_storage_buffer_binding_size >> 20,
            l.max_buffer_size >> 20,
            l.max_storage_buffers_per_shader_stage,
            l.max_compute_invocations_per_workgroup,
            l.max_texture_dimension_2d
        );
    }
    Ok(gpu)
}

/// Fails early, before any work, when an output file cannot be written where asked.
pub fn check_output_file(path: &Path, ext: &str) -> Result<()> {
    if path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.eq_ignore_ascii_case(ext))
        != Some(true)
    {
        bail!("{}: output file must end in .{ext}", path.display());
    }
    if let Some(parent) = path.parent()
        && !parent.as_os_str().is_empty()
        && !parent.is_dir()
    {
        bail!(
            "{}: directory {} does not exist",
            path.display(),
            parent.display()
        );
    }
    Ok(())
}

/// The scores of every run, one line per layer.
pub fn print_summary(session: &Session, runs: &[TechniqueRun]) {
    let rows: Vec<_> = runs
        .iter()
        .flat_map(|r| penumbra_eval::compare::rows(session, r))
        .collect();
    // The technique column as wide as its longest name.
    let tw = rows
        .iter()
        .map(|r| r.technique.len())
        .max()
        .unwrap_or(0)
        .max(16);
    println!(
        "{:<tw$} {:>7} {:>8} {:>8} {:>8} {:>8} {:>8} {:>7} {:>9}",
        "technique", "layer", "wrong%", "fshadow%", "flight%", "mae", "pen.mae", "flip", "wall ms"
    );
    let mut ambient = false;
    for row in rows {
        ambient |= row.ao_flip.is_some();
        let s = row.score;
        println!(
            "{:<tw$} {:>7} {:>8.2} {:>8.2} {:>8.2} {:>8.4} {:>8} {:>7.4} {:>9.1}",
            row.technique,
            row.light.map_or("ambient".to_string(), |l| l.to_string()),
            s.wrong_pct,
            s.false_shadow_pct,
            s.false_light_pct,
            s.mae,
            s.penumbra_mae.map_or("-".into(), |v| format!("{v:.4}")),
            row.ao_flip.unwrap_or(row.flip_mean),
            row.wall_ms
        );
    }
    if ambient {
        println!(
            "(ambient rows: mae is ao_mae; flip is the ambient-only image's, colour x AO without direct light, against the reference's)"
        );
    }
}

/// A result's JSON with the scene and the adapter it came from.
pub fn tagged(mut v: serde_json::Value, scene: &Scene, gpu: &Gpu) -> serde_json::Value {
    v["scene"] = serde_json::json!(scene.name);
    v["backend"] = serde_json::json!(gpu.summary.backend);
    v["adapter"] = serde_json::json!(gpu.summary.name);
    v
}

/// Writes one result as an object, several as a list.
pub fn write_results(path: &Path, results: &[serde_json::Value]) -> Result<()> {
    match results {
        [one] => penumbra_eval::output::write_json(path, one),
        _ => penumbra_eval::output::write_json(path, &results),
    }
}
