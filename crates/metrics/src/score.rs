//! Scoring a technique's visibility against the ray-traced reference, per light, over the
//! surface pixels that face that light (N·L > 0: attached shadow is lighting's business).

use glam::Vec3;
use penumbra_scene::Light;

/// |V − V_ref| above this counts a pixel as wrong (a hard misclassification).
pub const WRONG_THRESHOLD: f32 = 0.5;

/// How one technique's visibility of one light compares with the reference's, over the
/// surface pixels facing that light (NaN reference pixels skipped). Percentages are 0 to 100;
/// errors are differences of visibility, V ∈ [0, 1].
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct VisibilityScore {
    /// Pixels scored (surface, facing the light).
    pub pixels: usize,
    /// % of them with |V − V_ref| > 0.5 (= false_shadow_pct + false_light_pct).
    pub wrong_pct: f64,
    /// Technique dark, truth lit (acne, over-darkening).
    pub false_shadow_pct: f64,
    /// Technique lit, truth dark (leaks, peter-panning, missed occluders).
    pub false_light_pct: f64,
    /// Mean |V − V_ref|.
    pub mae: f64,
    /// Mean V − V_ref: positive is too bright (too much light, too little occlusion).
    pub mean_signed_error: f64,
    /// Mean |V − V_ref| where 0 < V_ref < 1; None when the reference has no penumbra.
    pub penumbra_mae: Option<f64>,
    /// Pixels in the reference's penumbra (0 < V_ref < 1).
    pub penumbra_pixels: usize,
    /// Soft techniques (scored with the hard reference beside the area one): the penumbra
    /// split by what a point light would give. Inner: the hard reference says shadow; outer:
    /// it says lit. None without the hard reference or without such pixels.
    pub inner_penumbra_mae: Option<f64>,
    /// Penumbra pixels the hard reference puts in shadow (0 without it).
    pub inner_penumbra_pixels: usize,
    /// Mean |V − V_ref| over the outer penumbra, where the hard reference says lit.
    pub outer_penumbra_mae: Option<f64>,
    /// Penumbra pixels the hard reference says are lit (0 without it).
    pub outer_penumbra_pixels: usize,
    /// % of the umbra (V_ref = 0) the technique lights above 0.5; None without an umbra or
    /// without the hard reference.
    pub umbra_false_light_pct: Option<f64>,
    /// Pixels in the umbra (V_ref = 0), counted only with the hard reference.
    pub umbra_pixels: usize,
}

/// The mean of one score over a technique's lights (0 for a scene without lights).
pub fn mean_over_lights(scores: &[VisibilityScore], f: impl Fn(&VisibilityScore) -> f64) -> f64 {
    if scores.is_empty() {
        return 0.0;
    }
    scores.iter().map(f).sum::<f64>() / scores.len() as f64
}

/// Which pixels face `light`: N·L > 0 at a surface point.
pub fn facing_mask(positions: &[[f32; 3]], normals: &[[f32; 3]], light: &Light) -> Vec<bool> {
    positions
        .iter()
        .zip(normals)
        .map(|(p, n)| {
            let (p, n) = (Vec3::from_array(*p), Vec3::from_array(*n));
            p.is_finite() && n.is_finite() && n.dot(light.dir_to_light(p)) > 0.0
        })
        .collect()
}

/// Scores light `l` of `lights` (pixel-major arrays with `lights` values per pixel).
pub fn score(
    vis: &[f32],
    reference: &[f32],
    mask: &[bool],
    lights: usize,
    l: usize,
) -> VisibilityScore {
    score_zones(vis, reference, None, mask, lights, l)
}

/// [`score`], and with `hard` (the hard reference beside an area one) the penumbra zones:
/// inner (hard shadow) and outer (hard lit) penumbra MAE, and the umbra's false light.
pub fn score_zones(
    vis: &[f32],
    reference: &[f32],
    hard: Option<&[f32]>,
    mask: &[bool],
    lights: usize,
    l: usize,
) -> VisibilityScore {
    let mut s = VisibilityScore::default();
    let (mut abs_sum, mut pen_sum, mut signed_sum) = (0.0f64, 0.0f64, 0.0f64);
    let (mut inner_sum, mut outer_sum) = (0.0f64, 0.0f64);
    let (mut false_shadow, mut false_light, mut umbra_lit) = (0usize, 0usize, 0usize);
    for (i, &m) in mask.iter().enumerate() {
        if !m {
            continue;
        }
        let k = i * lights + l;
        let (v, r) = (vis[k], reference[k]);
        if r.is_nan() {
            continue;
        }
        s.pixels += 1;
        let d = (v - r).abs();
        abs_sum += d as f64;
        signed_sum += (v - r) as f64;
        if d > WRONG_THRESHOLD {
            if v < r {
                false_shadow += 1;
            } else {
                false_light += 1;
            }
        }
        let h = hard.map(|h| h[k]).filter(|h| !h.is_nan());
        if r > 0.0 && r < 1.0 {
            s.penumbra_pixels += 1;
            pen_sum += d as f64;
            match h {
                Some(h) if h < 0.5 => {
                    s.inner_penumbra_pixels += 1;
                    inner_sum += d as f64;
                }
                Some(_) => {
                    s.outer_penumbra_pixels += 1;
                    outer_sum += d as f64;
                }
                None => {}
            }
        } else if r == 0.0 && h.is_some() {
            s.umbra_pixels += 1;
            umbra_lit += (v > WRONG_THRESHOLD) as usize;
        }
    }
    if s.pixels > 0 {
        let n = s.pixels as f64;
        s.false_shadow_pct = 100.0 * false_shadow as f64 / n;
        s.false_light_pct = 100.0 * false_light as f64 / n;
        s.wrong_pct = 100.0 * (false_shadow + false_light) as f64 / n;
        s.mae = abs_sum / n;
        s.mean_signed_error = signed_sum / n;
    }
    let mean = |sum: f64, n: usize| (n > 0).then(|| sum / n as f64);
    s.penumbra_mae = mean(pen_sum, s.penumbra_pixels);
    s.inner_penumbra_mae = mean(inner_sum, s.inner_penumbra_pixels);
    s.outer_penumbra_mae = mean(outer_sum, s.outer_penumbra_pixels);
    s.umbra_false_light_pct = mean(100.0 * umbra_lit as f64, s.umbra_pixels);
    s
}

/// The error heat map's colour for false shadow (sRGB magenta): dark where the truth is lit.
pub const FALSE_SHADOW_RGB: [u8; 3] = [230, 30, 160];
/// The error heat map's colour for false light (sRGB cyan): lit where the truth is dark.
pub const FALSE_LIGHT_RGB: [u8; 3] = [20, 200, 240];

/// An RGBA8 heat map: the lit image in dim grey, pixels wrong by more than 0.5 in full
/// magenta (false shadow) or cyan (false light), smaller errors as proportionally faint tints.
pub fn heat_map(
    image_rgba: &[u8],
    vis: &[f32],
    reference: &[f32],
    masks: &[Vec<bool>],
    lights: usize,
) -> Vec<u8> {
    let n = image_rgba.len() / 4;
    let mut out = Vec::with_capacity(n * 4);
    for i in 0..n {
        let px = &image_rgba[4 * i..4 * i + 4];
        let grey = (0.3 * px[0] as f32 + 0.59 * px[1] as f32 + 0.11 * px[2] as f32) * 0.45;
        let mut rgb = [grey; 3];
        // The worst light at this pixel decides the colour.
        let mut worst = 0.0f32;
        for l in 0..lights {
            if !masks[l][i] {
                continue;
            }
            let (v, r) = (vis[i * lights + l], reference[i * lights + l]);
            if r.is_nan() {
                continue;
            }
            let d = v - r;
            if d.abs() > worst.abs() {
                worst = d;
            }
        }
        if worst.abs() > 0.02 {
            let c = if worst < 0.0 {
                FALSE_SHADOW_RGB
            } else {
                FALSE_LIGHT_RGB
            };
            let a = if worst.abs() > WRONG_THRESHOLD {
                1.0
            } else {
                0.25 + worst.abs()
            };
            for k in 0..3 {
                rgb[k] = rgb[k] * (1.0 - a) + c[k] as f32 * a;
            }
        }
        out.extend([rgb[0] as u8, rgb[1] as u8, rgb[2] as u8, 255]);
    }
    out
}

/// The ambient-only image (issue 12's FLIP of the ambient term): each surface pixel's linear
/// colour `albedo` times its ambient value (the ambient light at unit strength, no direct
/// light), sRGB-encoded RGBA8; black where there is no surface (`albedo` None or the value NaN).
pub fn ambient_only_image(albedo: &[Option<[f32; 3]>], ambient: &[f32]) -> Vec<u8> {
    let encode = |c: f32| {
        let c = c.clamp(0.0, 1.0);
        let s = if c <= 0.003_130_8 {
            12.92 * c
        } else {
            1.055 * c.powf(1.0 / 2.4) - 0.055
        };
        (s * 255.0).round() as u8
    };
    albedo
        .iter()
        .zip(ambient)
        .flat_map(|(a, v)| match a {
            Some(a) if !v.is_nan() => {
                let v = v.clamp(0.0, 1.0);
                [encode(a[0] * v), encode(a[1] * v), encode(a[2] * v), 255]
            }
            _ => [0, 0, 0, 255],
        })
        .collect()
}

/// Mean FLIP error between two sRGB RGBA8 images (reference first).
pub fn flip_mean(reference_rgba: &[u8], test_rgba: &[u8], width: u32, height: u32) -> f64 {
    let err = flip_error(reference_rgba, test_rgba, width, height);
    let image = nv_flip::FlipImageFloat::with_data(width, height, &err);
    nv_flip::FlipPool::from_image(&image).mean() as f64
}

/// Rows of context each band of [`flip_error`] takes beyond its own on either side: more than
/// the reach of FLIP's filters at the default pixels per degree (the feature detector's
/// Gaussian, σ ≈ 2.8 px, is cut at 3σ; the colour pipeline's CSF is narrower), so a band's
/// own rows come out as in the whole image (a test holds them equal, bit for bit).
const FLIP_MARGIN: u32 = 32;

/// FLIP's per-pixel error of `test` against `reference` (RGBA8, row-major), computed in
/// horizontal bands in parallel, each with `FLIP_MARGIN` rows of context: the same values
/// as one FLIP over the whole image.
pub fn flip_error(reference_rgba: &[u8], test_rgba: &[u8], width: u32, height: u32) -> Vec<f32> {
    use rayon::prelude::*;
    let bands = (rayon::current_num_threads() as u32)
        .min(height / (4 * FLIP_MARGIN))
        .max(1);
    let rows_per = height.div_ceil(bands);
    let rgb = |img: &[u8], y0: u32, y1: u32| -> Vec<u8> {
        let (a, b) = ((y0 * width * 4) as usize, (y1 * width * 4) as usize);
        img[a..b]
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect()
    };
    let parts: Vec<Vec<f32>> = (0..bands)
        .into_par_iter()
        .map(|k| {
            let (y0, y1) = (k * rows_per, ((k + 1) * rows_per).min(height));
            let (c0, c1) = (
                y0.saturating_sub(FLIP_MARGIN),
                (y1 + FLIP_MARGIN).min(height),
            );
            let h = c1 - c0;
            let r = nv_flip::FlipImageRgb8::with_data(width, h, &rgb(reference_rgba, c0, c1));
            let t = nv_flip::FlipImageRgb8::with_data(width, h, &rgb(test_rgba, c0, c1));
            let err = nv_flip::flip(r, t, nv_flip::DEFAULT_PIXELS_PER_DEGREE).to_vec();
            let skip = ((y0 - c0) * width) as usize;
            err[skip..skip + ((y1 - y0) * width) as usize].to_vec()
        })
        .collect();
    parts.concat()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The banded FLIP equals one FLIP over the whole image, bit for bit, on an image with
    /// hard edges, gradients and noise everywhere (bands of a few threads' worth).
    #[test]
    fn banded_flip_equals_whole_image_flip() {
        let (w, h) = (97u32, 301u32);
        let mut seed = 12345u32;
        let mut next = || {
            seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
            (seed >> 24) as u8
        };
        let mut a = Vec::new();
        let mut b = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let edge = if (x / 9 + y / 13) % 2 == 0 { 200 } else { 30 };
                a.extend([edge, (x * 2) as u8, (y % 256) as u8, 255]);
                b.extend([edge.wrapping_add(next() % 40), (x * 2) as u8, next(), 255]);
            }
        }
        let whole = {
            let rgb = |img: &[u8]| -> Vec<u8> {
                img.chunks_exact(4)
                    .flat_map(|p| [p[0], p[1], p[2]])
                    .collect()
            };
            let r = nv_flip::FlipImageRgb8::with_data(w, h, &rgb(&a));
            let t = nv_flip::FlipImageRgb8::with_data(w, h, &rgb(&b));
            nv_flip::flip(r, t, nv_flip::DEFAULT_PIXELS_PER_DEGREE).to_vec()
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .expect("pool");
        let banded = pool.install(|| flip_error(&a, &b, w, h));
        assert_eq!(banded.len(), whole.len());
        let differ = banded
            .iter()
            .zip(&whole)
            .filter(|(x, y)| x.to_bits() != y.to_bits())
            .count();
        assert_eq!(differ, 0, "pixels whose banded FLIP differs");
        assert!(whole.iter().any(|&e| e > 0.1), "the images differ visibly");
    }

    #[test]
    fn counts_split_into_false_shadow_and_false_light() {
        // 5 scored pixels (one masked out): exact, dark-wrong, light-wrong, penumbra, penumbra.
        let vis = [1.0, 0.0, 1.0, 0.5, 0.0, 0.0];
        let rf = [1.0, 1.0, 0.0, 0.25, 0.75, 1.0];
        let mask = [true, true, true, true, true, false];
        let s = score(&vis, &rf, &mask, 1, 0);
        assert_eq!(s.pixels, 5);
        assert!((s.false_shadow_pct - 40.0).abs() < 1e-9); // pixels 1 and 4 (0 vs 0.75)
        assert!((s.false_light_pct - 20.0).abs() < 1e-9);
        assert!((s.wrong_pct - (s.false_shadow_pct + s.false_light_pct)).abs() < 1e-12);
        assert!((s.mae - (0.0 + 1.0 + 1.0 + 0.25 + 0.75) / 5.0).abs() < 1e-6);
        assert_eq!(s.penumbra_pixels, 2);
        assert!((s.penumbra_mae.expect("penumbra") - 0.5).abs() < 1e-6);
    }

    /// The penumbra split by the hard reference: inner where it says shadow, outer where it
    /// says lit; the umbra's false light counts technique values above 0.5 where V_ref = 0.
    #[test]
    fn penumbra_zones_split_by_the_hard_reference() {
        // area ref: umbra, umbra, inner pen, inner pen, outer pen, lit
        let rf = [0.0, 0.0, 0.3, 0.4, 0.8, 1.0];
        let hard = [0.0, 0.0, 0.0, 0.0, 1.0, 1.0];
        let vis = [0.0, 0.9, 0.5, 0.4, 0.4, 1.0];
        let mask = [true; 6];
        let s = score_zones(&vis, &rf, Some(&hard), &mask, 1, 0);
        assert_eq!(
            (
                s.inner_penumbra_pixels,
                s.outer_penumbra_pixels,
                s.umbra_pixels
            ),
            (2, 1, 2)
        );
        assert!((s.inner_penumbra_mae.expect("inner") - 0.1).abs() < 1e-6);
        assert!((s.outer_penumbra_mae.expect("outer") - 0.4).abs() < 1e-6);
        assert!((s.umbra_false_light_pct.expect("umbra") - 50.0).abs() < 1e-9);
        assert_eq!(s.penumbra_pixels, 3);
        // Without the hard reference there are no zones.
        let plain = score(&vis, &rf, &mask, 1, 0);
        assert!(plain.inner_penumbra_mae.is_none() && plain.umbra_false_light_pct.is_none());
        assert_eq!(plain.penumbra_mae, s.penumbra_mae);
    }

    #[test]
    fn means_over_lights() {
        let a = VisibilityScore {
            wrong_pct: 1.0,
            ..Default::default()
        };
        let b = VisibilityScore {
            wrong_pct: 3.0,
            ..Default::default()
        };
        assert_eq!(mean_over_lights(&[a, b], |s| s.wrong_pct), 2.0);
        assert_eq!(mean_over_lights(&[], |s| s.wrong_pct), 0.0);
    }

    #[test]
    fn identical_images_have_zero_flip_and_different_ones_do_not() {
        let a: Vec<u8> = (0..64 * 64)
            .flat_map(|i| [(i % 251) as u8, 100, 50, 255])
            .collect();
        assert_eq!(flip_mean(&a, &a, 64, 64), 0.0);
        let mut b = a.clone();
        for p in b.chunks_exact_mut(4).take(2048) {
            p[0] = 0;
            p[1] = 0;
        }
        assert!(flip_mean(&a, &b, 64, 64) > 0.05);
    }

    /// Unit ambient on white is white, half on white is sRGB 188 (0.5 encoded), and no surface
    /// or a NaN value is black.
    #[test]
    fn the_ambient_only_image_is_colour_times_ambient_encoded() {
        let albedo = [Some([1.0; 3]), Some([1.0, 0.0, 0.0]), None, Some([1.0; 3])];
        let img = ambient_only_image(&albedo, &[1.0, 0.5, 1.0, f32::NAN]);
        assert_eq!(&img[0..4], &[255, 255, 255, 255]);
        assert_eq!(&img[4..8], &[188, 0, 0, 255]);
        assert_eq!(&img[8..16], &[0, 0, 0, 255, 0, 0, 0, 255]);
    }
}
