//! A traced frame: an estimator evaluated at every surface point the rasteriser drew, rows in
//! parallel on all cores.

use std::sync::atomic::{AtomicBool, Ordering};

use glam::Vec3;
use rayon::prelude::*;

use crate::aggregate::Tracer;
use crate::estimator::{Estimator, TilePixel};

/// The rasteriser's surface points of a frame: one position and normal per pixel (NaN where
/// no surface), rows of `width` pixels.
#[derive(Clone, Copy)]
pub struct Surfaces<'a> {
    /// Pixels per row.
    pub width: usize,
    /// World-space point per pixel (NaN where no surface).
    pub positions: &'a [[f32; 3]],
    /// Unit normal per pixel, turned to the side the camera sees (NaN where no surface); the
    /// facet's geometric normal for the truth ([`crate::GeometricSurfaces`]).
    pub normals: &'a [[f32; 3]],
}

/// Pixels are traced in tiles of `TILE` × `TILE` (one packet of [`crate::packet::LANES`]
/// shadow rays per light for [`crate::Hard`]).
pub const TILE: usize = 8;

/// `estimator` at every surface pixel: `channels()` values per pixel (pixel-major), NaN where
/// there is no surface. Bands of [`TILE`] rows are traced in parallel, each in tiles of
/// [`TILE`] × [`TILE`] pixels ([`Estimator::estimate_tile`]); `progress` is called once per row
/// finished (from several threads). Returns the values and the number of rays cast.
pub fn trace_frame<E: Estimator>(
    tracer: &Tracer,
    surfaces: Surfaces,
    estimator: &E,
    progress: &(dyn Fn() + Sync),
) -> (Vec<f32>, u64) {
    let never = AtomicBool::new(false);
    trace_frame_until(tracer, surfaces, estimator, progress, &never)
        .unwrap_or_else(|| unreachable!("nothing cancels it"))
}

/// [`trace_frame`] that stops early when `cancel` is set (a viewer whose view moved on):
/// bands not yet started are skipped and the answer is None. Values are those of
/// [`trace_frame`] when it runs to the end.
pub fn trace_frame_until<E: Estimator>(
    tracer: &Tracer,
    surfaces: Surfaces,
    estimator: &E,
    progress: &(dyn Fn() + Sync),
    cancel: &AtomicBool,
) -> Option<(Vec<f32>, u64)> {
    let Surfaces {
        width,
        positions,
        normals,
    } = surfaces;
    let c = estimator.channels();
    let mut out = vec![f32::NAN; positions.len() * c];
    if c == 0 || width == 0 {
        return Some((out, 0));
    }
    let rays: u64 = out
        .par_chunks_mut(width * c * TILE)
        .enumerate()
        .map(|(band, out_band)| {
            if cancel.load(Ordering::Relaxed) {
                return 0;
            }
            let mut rays = tracer.rays();
            let rows = out_band.len() / (width * c);
            let mut tile = Vec::with_capacity(TILE * TILE);
            for x0 in (0..width).step_by(TILE) {
                tile.clear();
                for y in 0..rows {
                    for x in x0..(x0 + TILE).min(width) {
                        let slot = y * width + x;
                        let pixel = band * TILE * width + slot;
                        let (p, n) = (
                            Vec3::from_array(positions[pixel]),
                            Vec3::from_array(normals[pixel]),
                        );
                        if p.is_finite() && n.is_finite() {
                            tile.push(TilePixel { p, n, pixel, slot });
                        }
                    }
                }
                if !tile.is_empty() {
                    estimator.estimate_tile(&mut rays, &tile, out_band);
                }
            }
            for _ in 0..rows {
                progress();
            }
            rays.cast
        })
        .sum();
    (!cancel.load(Ordering::Relaxed)).then_some((out, rays))
}
