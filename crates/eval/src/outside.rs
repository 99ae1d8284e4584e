//! Another renderer's shadows scored as penumbra's own are (`penumbra score`): its per-pixel
//! visibility (or AO) and where its surface is, on penumbra's scene and camera.
//!
//! **Alignment.** A pixel is scored where the outside renderer's point lies within
//! `tolerance` × (its distance from the camera) of penumbra's G-buffer point at that pixel:
//! silhouettes, coverage and sub-pixel differences drop out, and `aligned_px`/`aligned_pct`
//! say how much is left. **Snapping.** The outside point, on that pixel's camera ray, is then
//! moved along the ray onto penumbra's facet there, which is exactly penumbra's own geometric
//! surface point ([`penumbra_reference::geometric`]): its depth quantisation cannot shadow it
//! by its own surface, and it is traced with the truth's rules. So the truth at an aligned
//! pixel *is* the session's reference there, and the outside visibility is scored against it
//! with the same masks, zones and metrics as `compare` scores penumbra's techniques.

use std::collections::BTreeMap;

use anyhow::{Result, bail};
use glam::Vec3;
use penumbra_metrics::score::{VisibilityScore, flip_mean, heat_map, score, score_zones};
use penumbra_render::Reference;
use serde_json::Value;

use crate::compare::ResultRow;
use crate::given::GivenVisibility;
use crate::session::Session;

/// The default alignment tolerance: 0.5 % of the distance from the camera (a float depth
/// buffer or position target is within 1e-5 of it; a 24-bit depth buffer within 1e-4).
pub const TOLERANCE: f32 = 0.005;

/// Below this share of penumbra's surface pixels aligned, `score` refuses and says what is
/// likely wrong instead.
pub const MIN_ALIGNED_PCT: f64 = 90.0;

/// What is scored: the lights' layers, or the ambient (AO) layer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layer {
    /// One visibility per pixel and light, each light's layer scored against its hard or area
    /// reference.
    Lights,
    /// One ambient-occlusion value per pixel, scored against the AO reference.
    Ambient,
}

/// The outside renderer's output, read and checked for size.
pub struct Outside {
    /// `outside:<name>`.
    pub name: String,
    /// Which layer `values` holds.
    pub layer: Layer,
    /// Pixel-major, one value per light (`Layer::Lights`) or one per pixel (`Ambient`); NaN
    /// where the renderer gives no value.
    pub values: Vec<f32>,
    /// World positions, NaN where it has no surface.
    pub positions: Vec<[f32; 3]>,
    /// Forced reference for every light, or per light: hard for a zero-size light, else area.
    pub reference: Option<Reference>,
    /// Alignment tolerance, as a fraction of the distance from the camera ([`TOLERANCE`] by
    /// default; in (0, 1]).
    pub tolerance: f32,
    /// The outside renderer's settings (`score --meta key=value`), copied into every row.
    pub meta: BTreeMap<String, String>,
}

/// Which of penumbra's surface pixels the outside points align with.
pub struct Alignment {
    /// Per pixel (row-major, the session's size): true where penumbra has a surface and the
    /// outside point lies within the tolerance of it.
    pub mask: Vec<bool>,
    pub(crate) aligned_px: usize,
    /// Of penumbra's surface pixels.
    pub aligned_pct: f64,
}

/// Aligns `positions` with the session's G-buffer (see the module's text).
pub fn align(session: &Session, positions: &[[f32; 3]], tolerance: f32) -> Alignment {
    let eye = session.scene.camera.position_ws;
    let mut surface = 0usize;
    let mask: Vec<bool> = session
        .base
        .position
        .iter()
        .zip(positions)
        .map(|(p, q)| {
            if p[0].is_nan() {
                return false;
            }
            surface += 1;
            let (p, q) = (Vec3::from(*p), Vec3::from(*q));
            q.is_finite() && p.distance(q) <= tolerance * p.distance(eye)
        })
        .collect();
    let aligned_px = mask.iter().filter(|&&m| m).count();
    Alignment {
        aligned_px,
        aligned_pct: 100.0 * aligned_px as f64 / surface.max(1) as f64,
        mask,
    }
}

/// The scored rows, with what `--out-dir` writes.
pub struct OutsideRun {
    /// One row per light, or one for the ambient layer, as `compare` writes them.
    pub rows: Vec<ResultRow>,
    /// Which pixels aligned, and how many.
    pub alignment: Alignment,
    /// penumbra's lighting with the outside visibility on aligned pixels (the reference's
    /// elsewhere), and its heat map against the reference.
    pub image: Vec<u8>,
    /// RGBA8 error heat map of `image` against the reference (false shadow magenta, false light
    /// cyan), over the scored pixels.
    pub heat_map: Vec<u8>,
}

/// The reference a light is judged against by default: hard for a zero-size light (as
/// `compare` judges pcf under a point light), else area.
pub fn default_reference(light: &penumbra_scene::Light) -> Reference {
    if light.has_extent() {
        Reference::Area
    } else {
        Reference::Hard
    }
}

/// Scores the outside output; fails (one line) when fewer than [`MIN_ALIGNED_PCT`] of the
/// surface pixels align, or when its values are not visibilities.
pub fn score_outside(session: &mut Session, o: &Outside) -> Result<OutsideRun> {
    let alignment = align(session, &o.positions, o.tolerance);
    if alignment.aligned_pct < MIN_ALIGNED_PCT {
        bail!(
            "only {:.1} % of penumbra's surface pixels align with the outside positions (need {MIN_ALIGNED_PCT} %)",
            alignment.aligned_pct
        );
    }
    let lights = session.scene.lights.len();
    let per_px = if o.layer == Layer::Ambient { 1 } else { lights };
    check_values(&o.values, per_px, session.opts.width as usize)?;
    // The outside values where they are aligned; NaN (not scored) elsewhere.
    let values: Vec<f32> = o
        .values
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            if alignment.mask[i / per_px] {
                v.clamp(0.0, 1.0)
            } else {
                f32::NAN
            }
        })
        .collect();
    session.reference(Reference::Hard)?;
    let (rows, image, heat_map) = if o.layer == Layer::Ambient {
        score_ambient(session, o, &alignment, &values)?
    } else {
        score_lights(session, o, &alignment, &values)?
    };
    Ok(OutsideRun {
        rows,
        alignment,
        image,
        heat_map,
    })
}

/// Every value a visibility (in [0, 1], a thousandth of slack) or NaN.
fn check_values(values: &[f32], per_px: usize, width: usize) -> Result<()> {
    for (i, v) in values.iter().enumerate() {
        if v.is_infinite() || (v.is_finite() && !(-1e-3..=1.0 + 1e-3).contains(v)) {
            let px = i / per_px;
            bail!(
                "value {v} at pixel ({}, {}){}: a visibility is in [0, 1] (NaN: no value)",
                px % width,
                px / width,
                if per_px > 1 {
                    format!(", light {}", i % per_px)
                } else {
                    String::new()
                }
            );
        }
    }
    Ok(())
}

type Scored = (Vec<ResultRow>, Vec<u8>, Vec<u8>);

/// The ambient layer against the AO reference on the aligned surface pixels.
fn score_ambient(
    session: &mut Session,
    o: &Outside,
    alignment: &Alignment,
    values: &[f32],
) -> Result<Scored> {
    let (w, h) = (session.opts.width, session.opts.height);
    let lights = session.scene.lights.len();
    let ao = session.reference(Reference::Ao)?.values.clone();
    let mask = scored_mask(&session.masks_ambient(), &alignment.mask, values, 0, 1)?;
    let s = score(values, &ao, &mask, 1, 0);
    let filled = fill(values, &ao);
    let mut given = GivenVisibility::new(
        vec![1.0; w as usize * h as usize * lights],
        Some(filled.clone()),
    );
    let image = session.image_with(&mut given)?;
    let reference_image = session.reference(Reference::Ao)?.image.clone();
    let heat = heat_map(&image, &filled, &ao, &[mask], 1);
    let flip = flip_mean(&reference_image, &image, w, h);
    let row = row(session, o, alignment, None, Reference::Ao, s, flip);
    Ok((vec![row], image, heat))
}

/// Each light's layer against its truth (hard, or area with the penumbra zones).
fn score_lights(
    session: &mut Session,
    o: &Outside,
    alignment: &Alignment,
    values: &[f32],
) -> Result<Scored> {
    let (w, h) = (session.opts.width, session.opts.height);
    let lights = session.scene.lights.len();
    let refs: Vec<Reference> = session
        .scene
        .lights
        .iter()
        .map(|l| o.reference.unwrap_or_else(|| default_reference(l)))
        .collect();
    let hard = session.reference(Reference::Hard)?.values.clone();
    let area = refs
        .contains(&Reference::Area)
        .then(|| session.reference(Reference::Area).map(|t| t.values.clone()))
        .transpose()?;
    // The truth each pixel and light is judged against, for the image and heat map.
    let truth: Vec<f32> = (0..hard.len())
        .map(|i| match refs[i % lights] {
            Reference::Area => area.as_ref().map_or(hard[i], |a| a[i]),
            _ => hard[i],
        })
        .collect();
    let filled = fill(values, &truth);
    let image = session.image_with(&mut GivenVisibility::new(filled.clone(), None))?;
    let truth_image = session.image_with(&mut GivenVisibility::new(truth.clone(), None))?;
    let flip = flip_mean(&truth_image, &image, w, h);
    let mut rows = Vec::new();
    let mut masks = Vec::new();
    for (l, r) in refs.iter().enumerate() {
        let mask = scored_mask(&session.masks[l], &alignment.mask, values, l, lights)?;
        let s = match r {
            Reference::Area => score_zones(values, &truth, Some(&hard), &mask, lights, l),
            _ => score_zones(values, &hard, None, &mask, lights, l),
        };
        rows.push(row(session, o, alignment, Some(l), *r, s, flip));
        masks.push(mask);
    }
    let heat = heat_map(&image, &filled, &truth, &masks, lights);
    Ok((rows, image, heat))
}

/// The pixels scored for one layer: the session's mask, aligned, with a value. A NaN value on
/// more than a tenth of them is refused (a renderer marks "no surface" by its positions).
fn scored_mask(
    session_mask: &[bool],
    aligned: &[bool],
    values: &[f32],
    layer: usize,
    layers: usize,
) -> Result<Vec<bool>> {
    let mut nan = 0usize;
    let mut total = 0usize;
    let mask: Vec<bool> = session_mask
        .iter()
        .zip(aligned)
        .enumerate()
        .map(|(i, (&m, &a))| {
            let on = m && a;
            total += on as usize;
            let has = !values[i * layers + layer].is_nan();
            nan += (on && !has) as usize;
            on && has
        })
        .collect();
    if total > 0 && nan * 10 > total {
        bail!(
            "{nan} of the {total} aligned pixels {} have no value (NaN): give a visibility at every pixel that has a position",
            if layers > 1 {
                format!("of light {layer}")
            } else {
                String::new()
            }
        );
    }
    Ok(mask)
}

/// `values` with the truth's value where they have none (for the image: only aligned pixels
/// show the outside renderer's shadows).
fn fill(values: &[f32], truth: &[f32]) -> Vec<f32> {
    values
        .iter()
        .zip(truth)
        .map(|(&v, &t)| if v.is_nan() { t } else { v })
        .collect()
}

fn row(
    session: &Session,
    o: &Outside,
    alignment: &Alignment,
    light: Option<usize>,
    reference: Reference,
    score: VisibilityScore,
    flip: f64,
) -> ResultRow {
    let ambient = light.is_none();
    let mut measures = BTreeMap::new();
    measures.insert("aligned_px", alignment.aligned_px as f64);
    measures.insert("aligned_pct", alignment.aligned_pct);
    ResultRow {
        technique: o.name.clone(),
        kind: reference.kind(),
        reference: reference.name(),
        layer: if ambient { "ambient" } else { "light" },
        light,
        light_kind: light.map(|l| session.scene.lights[l].kind.name()),
        scored_pixels: "aligned surface pixels facing the light",
        terminator_px: light.map(|l| session.terminator_px.get(l).copied().unwrap_or(0)),
        params: Value::Object(Default::default()),
        score,
        ao_mae: ambient.then_some(score.mae),
        ao_bias: ambient.then_some(score.mean_signed_error),
        flip_mean: flip,
        ao_flip: None,
        wall_ms: f64::NAN,
        gpu_ms: None,
        stages: Vec::new(),
        notes: Vec::new(),
        measures,
        meta: o.meta.clone(),
    }
}
