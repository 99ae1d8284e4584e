//! `penumbra score`: another renderer's shadows scored against the ray-traced truth, as
//! `compare` scores penumbra's own (the work in `penumbra_eval::outside`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use penumbra_eval::compare::json_of_rows;
use penumbra_eval::outside::{
    Alignment, Layer, MIN_ALIGNED_PCT, Outside, TOLERANCE, align, score_outside,
};
use penumbra_eval::{Session, SessionOptions};
use penumbra_metrics::outside::{
    DepthCamera, DepthConvention, Layers, check_size, depth_to_positions, depth_values, layers,
};
use penumbra_metrics::write_png_rgba8;
use penumbra_render::Reference;

use crate::common::{
    AoArgs, check_dims, check_output_file, check_samples, load_scene_verbose, open_gpu,
};

#[derive(clap::Args)]
#[command(verbatim_doc_comment)]
pub struct ScoreArgs {
    /// The scene the outside renderer drew (built-in name or .toml/.gltf/.glb; for another
    /// engine, the file `penumbra export` wrote).
    #[arg(long, default_value = "default")]
    pub scene: String,
    /// Its image size (the camera's aspect ratio is width / height).
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    #[arg(long, default_value_t = 360)]
    pub height: u32,
    /// Per-pixel visibility, 1 = lit: NPY (float32/64, H×W or H×W×L) or PNG (8- or 16-bit,
    /// one channel per light). One file with a channel per light, or one file per light in
    /// the scene's order (repeat the flag). NaN: no value. Rows top first.
    #[arg(long, value_name = "FILE", required = true)]
    pub visibility: Vec<PathBuf>,
    /// What the visibility is: `light` (one layer per light) or `ambient` (AO, 1 = open).
    #[arg(long, default_value = "light", value_parser = ["light", "ambient"])]
    pub layer: String,
    /// Where its surface is: world positions, NPY H×W×3 (NaN: no surface).
    #[arg(long, value_name = "FILE.npy", conflicts_with = "depth")]
    pub positions: Option<PathBuf>,
    /// Or its depth buffer: NPY (float), 16-bit grey PNG, or RGBA8 PNG holding float32 bits;
    /// read with --depth-convention and the scene's camera.
    #[arg(long, value_name = "FILE")]
    pub depth: Option<PathBuf>,
    /// ndc01: window depth in [0, 1] (WebGPU/Vulkan/D3D, a GL depth buffer read back);
    /// ndc11: OpenGL NDC z in [-1, 1]; linear: view-space distance along the view axis.
    #[arg(long, default_value = "ndc01", value_parser = ["ndc01", "ndc11", "linear"])]
    pub depth_convention: String,
    /// The depth is reversed (1 at the near plane, 0 at the far).
    #[arg(long)]
    pub reversed_z: bool,
    /// The truth: hard or area (default: per light, hard for a zero-size light, else area).
    #[arg(long, value_parser = ["hard", "area"])]
    pub reference: Option<String>,
    /// Alignment: a pixel is scored where the outside point is within this fraction of its
    /// distance from the camera of penumbra's own point there.
    #[arg(long, default_value_t = TOLERANCE)]
    pub tolerance: f32,
    /// The outside renderer's name: rows say technique = "outside:NAME".
    #[arg(long, default_value = "renderer")]
    pub name: String,
    /// The outside renderer's settings, key=value (repeatable), copied into each row's `meta`.
    #[arg(long = "meta", value_name = "KEY=VALUE")]
    pub meta: Vec<String>,
    /// Stratified samples per light for the area reference.
    #[arg(long, default_value_t = 64)]
    pub samples: u32,
    #[command(flatten)]
    pub ao: AoArgs,
    /// Where to write the scores (compare's JSON: header and rows).
    #[arg(long, value_name = "FILE.json")]
    pub json: PathBuf,
    /// Also write heatmap.png, image.png (penumbra's lighting with the outside visibility)
    /// and aligned.png (white: scored pixels) into DIR.
    #[arg(long, value_name = "DIR")]
    pub out_dir: Option<PathBuf>,
}

fn read(path: &Path) -> Result<Vec<u8>> {
    if !path.exists() {
        bail!("{}: file not found", path.display());
    }
    std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))
}

fn name_of(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The visibility files as one pixel-major array, `expect` values per pixel.
fn read_visibility(a: &ScoreArgs, expect: usize) -> Result<Vec<f32>> {
    let mut files = Vec::new();
    for p in &a.visibility {
        let l = layers(&name_of(p), &read(p)?).with_context(|| p.display().to_string())?;
        check_size(&l, a.width, a.height).with_context(|| p.display().to_string())?;
        files.push((p, l));
    }
    let total: usize = files.iter().map(|(_, l)| l.channels).sum();
    if files.len() > 1
        && let Some((p, l)) = files.iter().find(|(_, l)| l.channels != 1)
    {
        bail!(
            "{}: has {} channels; with one file per light each has one",
            p.display(),
            l.channels
        );
    }
    if total != expect {
        let (p, l) = &files[0];
        bail!(
            "{}: {} {} in all, the scene needs {expect} ({})",
            p.display(),
            total,
            if files.len() > 1 { "files" } else { "channels" },
            if a.layer == "ambient" {
                "one ambient layer".to_string()
            } else {
                format!("one per light; this one has {}", l.channels)
            }
        );
    }
    let px = (a.width * a.height) as usize;
    let mut out = vec![0.0f32; px * expect];
    let mut c0 = 0;
    for (_, l) in &files {
        for i in 0..px {
            for c in 0..l.channels {
                out[i * expect + c0 + c] = l.values[i * l.channels + c];
            }
        }
        c0 += l.channels;
    }
    Ok(out)
}

fn positions_of(l: &Layers, path: &Path) -> Result<Vec<[f32; 3]>> {
    if l.channels != 3 {
        bail!(
            "{}: positions are H×W×3, this has {} channel(s)",
            path.display(),
            l.channels
        );
    }
    if let Some(i) = l.values.iter().position(|v| v.is_infinite()) {
        let px = i / 3;
        bail!(
            "{}: position at pixel ({}, {}) is infinite (NaN marks no surface)",
            path.display(),
            px % l.width as usize,
            px / l.width as usize
        );
    }
    Ok(l.values
        .chunks_exact(3)
        .map(|c| {
            if c.iter().any(|v| v.is_nan()) {
                [f32::NAN; 3]
            } else {
                [c[0], c[1], c[2]]
            }
        })
        .collect())
}

fn flipped_rows(p: &[[f32; 3]], w: usize) -> Vec<[f32; 3]> {
    p.chunks_exact(w).rev().flatten().copied().collect()
}

fn flipped_cols(p: &[[f32; 3]], w: usize) -> Vec<[f32; 3]> {
    p.chunks_exact(w)
        .flat_map(|r| r.iter().rev().copied())
        .collect()
}

/// When too few pixels align: which simple mistake would explain it (rows flipped, a mirrored
/// camera, another depth convention), else the camera.
fn diagnose(
    session: &Session,
    a: &ScoreArgs,
    positions: &[[f32; 3]],
    depth: Option<(&Layers, DepthCamera)>,
    got: &Alignment,
) -> String {
    let w = a.width as usize;
    let mut tries: Vec<(String, f64)> = vec![
        (
            "rows look flipped (row 0 must be the top of the image)".into(),
            align(session, &flipped_rows(positions, w), a.tolerance).aligned_pct,
        ),
        (
            "the image looks mirrored left to right (a left-handed camera or flipped columns)"
                .into(),
            align(session, &flipped_cols(positions, w), a.tolerance).aligned_pct,
        ),
    ];
    if let Some((d, cam)) = depth {
        for conv in [
            DepthConvention::Ndc01,
            DepthConvention::Ndc11,
            DepthConvention::Linear,
        ] {
            for rev in [false, true] {
                if conv == DepthConvention::Linear && rev {
                    continue;
                }
                if let Ok(p) = depth_to_positions(d, &cam, conv, rev, false) {
                    tries.push((
                        format!(
                            "the depth looks like --depth-convention {}{}",
                            conv.name(),
                            if rev { " --reversed-z" } else { "" }
                        ),
                        align(session, &p, a.tolerance).aligned_pct,
                    ));
                }
            }
        }
    }
    tries.sort_by(|x, y| y.1.total_cmp(&x.1));
    match tries.first() {
        Some((why, pct)) if *pct >= MIN_ALIGNED_PCT => {
            format!("{why}: then {pct:.1} % align")
        }
        _ => format!(
            "{:.1} % align: the camera likely differs (render with the camera `penumbra export --camera-json` writes, at --width {} --height {}), or --tolerance {} is too tight for this depth's precision",
            got.aligned_pct, a.width, a.height, a.tolerance
        ),
    }
}

/// Where the outside surface is: its positions, or its depth turned into positions with the
/// scene's camera (the depth kept, for the diagnosis); every position NaN is refused.
fn read_surface(
    a: &ScoreArgs,
    scene: &penumbra_scene::Scene,
) -> Result<(Vec<[f32; 3]>, Option<Layers>, DepthCamera)> {
    let bounds = scene.bounds_ws();
    let (near, far) = scene.camera.clip_planes(&bounds);
    let cam = DepthCamera {
        view: scene.camera.view(),
        fov_y_deg: scene.camera.fov_y_deg,
        near,
        far,
    };
    let mut depth_layers = None;
    let positions = match (&a.positions, &a.depth) {
        (Some(p), _) => {
            let l = layers(&name_of(p), &read(p)?).with_context(|| p.display().to_string())?;
            check_size(&l, a.width, a.height).with_context(|| p.display().to_string())?;
            positions_of(&l, p)?
        }
        (None, Some(d)) => {
            let l =
                depth_values(&name_of(d), &read(d)?).with_context(|| d.display().to_string())?;
            check_size(&l, a.width, a.height).with_context(|| d.display().to_string())?;
            let conv = DepthConvention::parse(&a.depth_convention)
                .context("--depth-convention: ndc01, ndc11 or linear")?;
            let p = depth_to_positions(&l, &cam, conv, a.reversed_z, false)
                .with_context(|| d.display().to_string())?;
            depth_layers = Some(l);
            p
        }
        (None, None) => bail!("give where the surface is: --positions FILE.npy or --depth FILE"),
    };
    if positions.iter().all(|p| p[0].is_nan()) {
        bail!(
            "{}: no pixel has a surface (every position is NaN / every depth the clear value)",
            a.positions
                .as_ref()
                .or(a.depth.as_ref())
                .map(|p| p.display().to_string())
                .unwrap_or_default()
        );
    }
    Ok((positions, depth_layers, cam))
}

pub fn score_cmd(a: &ScoreArgs, verbose: bool) -> Result<()> {
    check_dims(a.width, a.height)?;
    check_samples("--samples", a.samples)?;
    let ao = a.ao.settings()?;
    if !(a.tolerance.is_finite() && a.tolerance > 0.0 && a.tolerance <= 1.0) {
        bail!("--tolerance {}: must be in (0, 1]", a.tolerance);
    }
    let mut meta = BTreeMap::new();
    for m in &a.meta {
        let Some((k, v)) = m.split_once('=') else {
            bail!("--meta {m}: expected key=value");
        };
        if k.trim().is_empty() {
            bail!("--meta {m}: the key is empty");
        }
        meta.insert(k.trim().to_string(), v.trim().to_string());
    }
    if a.name.trim().is_empty() {
        bail!("--name: must not be empty");
    }
    check_output_file(&a.json, "json")?;
    let scene = load_scene_verbose(&a.scene, verbose)?;
    let layer = if a.layer == "ambient" {
        Layer::Ambient
    } else {
        Layer::Lights
    };
    let per_px = match layer {
        Layer::Ambient => 1,
        Layer::Lights => scene.lights.len(),
    };
    // Every input read and checked before the GPU opens.
    let values = read_visibility(a, per_px)?;
    let (positions, depth_layers, cam) = read_surface(a, &scene)?;
    let gpu = open_gpu(verbose)?;
    let mut opts = SessionOptions::new(a.width, a.height, a.samples);
    opts.ao = ao;
    opts.verbose = verbose;
    let mut session = Session::new(&gpu, &scene, opts)?;
    let got = align(&session, &positions, a.tolerance);
    if got.aligned_pct < MIN_ALIGNED_PCT {
        let why = diagnose(
            &session,
            a,
            &positions,
            depth_layers.as_ref().map(|l| (l, cam)),
            &got,
        );
        bail!(
            "only {:.1} % of penumbra's surface pixels align with the outside surface (need {MIN_ALIGNED_PCT} %): {why}",
            got.aligned_pct
        );
    }
    let outside = Outside {
        name: format!("outside:{}", a.name.trim()),
        layer,
        values,
        positions,
        reference: a.reference.as_deref().map(|r| match r {
            "area" => Reference::Area,
            _ => Reference::Hard,
        }),
        tolerance: a.tolerance,
        meta,
    };
    let run = score_outside(&mut session, &outside)?;
    if let Some(dir) = &a.out_dir {
        penumbra_eval::output::create_dir(dir)?;
        let (w, h) = (a.width, a.height);
        write_png_rgba8(&dir.join("heatmap.png"), w, h, &run.heat_map)?;
        write_png_rgba8(&dir.join("image.png"), w, h, &run.image)?;
        let mask: Vec<u8> = run
            .alignment
            .mask
            .iter()
            .flat_map(|&m| {
                if m {
                    [255, 255, 255, 255]
                } else {
                    [0, 0, 0, 255]
                }
            })
            .collect();
        write_png_rgba8(&dir.join("aligned.png"), w, h, &mask)?;
    }
    let json = json_of_rows(&session, run.rows.clone());
    penumbra_eval::output::write_json(&a.json, &json)?;
    print_rows(&run);
    Ok(())
}

/// The scores as a table on stdout.
fn print_rows(run: &penumbra_eval::outside::OutsideRun) {
    println!(
        "{:<24} {:>7} {:>9} {:>8} {:>8} {:>8} {:>8} {:>7}",
        "renderer", "layer", "reference", "wrong%", "mae", "pen.mae", "aligned%", "flip"
    );
    for r in &run.rows {
        println!(
            "{:<24} {:>7} {:>9} {:>8.2} {:>8.4} {:>8} {:>8.1} {:>7.4}",
            r.technique,
            r.light.map_or("ambient".to_string(), |l| l.to_string()),
            r.reference,
            r.score.wrong_pct,
            r.score.mae,
            r.score
                .penumbra_mae
                .map_or("-".into(), |v| format!("{v:.4}")),
            run.alignment.aligned_pct,
            r.flip_mean
        );
    }
}
