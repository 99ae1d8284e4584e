//! A traced frame: an estimator evaluated at every surface point the rasteriser drew, rows in
//! parallel on all cores.

use glam::Vec3;
use rayon::prelude::*;

use crate::aggregate::Tracer;
use crate::estimator::Estimator;

/// The rasteriser's surface points of a frame: one position and normal per pixel (NaN where
/// no surface), rows of `width` pixels.
#[derive(Clone, Copy)]
pub struct Surfaces<'a> {
    pub width: usize,
    pub positions: &'a [[f32; 3]],
    pub normals: &'a [[f32; 3]],
}

/// `estimator` at every surface pixel: `channels()` values per pixel (pixel-major), NaN where
/// there is no surface. Rows are traced in parallel; `progress` is called once per row
/// finished (from several threads). Returns the values and the number of rays cast.
pub fn trace_frame<E: Estimator>(
    tracer: &Tracer,
    surfaces: Surfaces,
    estimator: &E,
    progress: &(dyn Fn() + Sync),
) -> (Vec<f32>, u64) {
    let Surfaces {
        width,
        positions,
        normals,
    } = surfaces;
    let c = estimator.channels();
    let mut out = vec![f32::NAN; positions.len() * c];
    if c == 0 || width == 0 {
        return (out, 0);
    }
    let rays: u64 = out
        .par_chunks_mut(width * c)
        .enumerate()
        .map(|(row, out_row)| {
            let mut rays = tracer.rays();
            for x in 0..width {
                let i = row * width + x;
                let (p, n) = (Vec3::from_array(positions[i]), Vec3::from_array(normals[i]));
                if !p.is_finite() || !n.is_finite() {
                    continue;
                }
                estimator.estimate(&mut rays, p, n, i, &mut out_row[x * c..(x + 1) * c]);
            }
            progress();
            rays.cast
        })
        .sum();
    (out, rays)
}
