//! Output files for penumbra: NPY arrays and PNG images, always written atomically (to a
//! temporary file beside the target, then renamed), so a failure never leaves half a file.
//!
//! And the scores ([`score`]): a technique's visibility against the truth's at the same
//! pixels. Here one of four scored pixels is wrong (dark where the truth is lit):
//!
//! ```
//! use penumbra_metrics::score::score;
//!
//! let technique = [1.0, 0.0, 0.0, 0.25];
//! let truth = [1.0, 1.0, 0.0, 0.5];
//! let scored = [true; 4];
//! let s = score(&technique, &truth, &scored, 1, 0);
//! assert_eq!(s.pixels, 4);
//! assert_eq!(s.wrong_pct, 25.0);
//! assert_eq!(s.false_shadow_pct, 25.0);
//! assert!((s.mae - 1.25 / 4.0).abs() < 1e-12);
//! ```

#![deny(missing_docs)]
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use npyz::WriterBuilder;

pub mod fuzzing;
pub mod outside;
pub mod score;

/// Writes through `f` into `path.tmp`, then renames it to `path`.
pub fn write_atomic(path: &Path, f: impl FnOnce(&mut BufWriter<File>) -> Result<()>) -> Result<()> {
    let tmp: PathBuf = {
        let mut s = path.as_os_str().to_owned();
        s.push(".tmp");
        s.into()
    };
    let result = (|| {
        let file =
            File::create(&tmp).with_context(|| format!("{}: cannot create", tmp.display()))?;
        let mut w = BufWriter::new(file);
        f(&mut w)?;
        w.flush()?;
        drop(w);
        std::fs::rename(&tmp, path).with_context(|| format!("{}: cannot write", path.display()))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// A float32 NumPy array of the given shape (row-major, C order).
pub fn write_npy_f32(path: &Path, shape: &[u64], data: &[f32]) -> Result<()> {
    let n = outside::element_count(shape)?;
    anyhow::ensure!(
        n == data.len() as u64,
        "npy shape {shape:?} does not match {} values",
        data.len()
    );
    write_atomic(path, |w| {
        let mut npy = npyz::WriteOptions::<f32>::new()
            .default_dtype()
            .shape(shape)
            .writer(w)
            .begin_nd()?;
        npy.extend(data.iter().copied())?;
        npy.finish()?;
        Ok(())
    })
    .with_context(|| format!("{}: writing npy", path.display()))
}

/// A float32 NumPy array of the given shape as the bytes of an `.npy` file.
pub fn npy_f32_bytes(shape: &[u64], data: &[f32]) -> Result<Vec<u8>> {
    let n = outside::element_count(shape)?;
    anyhow::ensure!(
        n == data.len() as u64,
        "npy shape {shape:?} does not match {} values",
        data.len()
    );
    let mut out = Vec::new();
    let mut npy = npyz::WriteOptions::<f32>::new()
        .default_dtype()
        .shape(shape)
        .writer(&mut out)
        .begin_nd()?;
    npy.extend(data.iter().copied())?;
    npy.finish()?;
    Ok(out)
}

/// Reads a float32 NumPy array: (shape, data).
pub fn read_npy_f32(path: &Path) -> Result<(Vec<u64>, Vec<f32>)> {
    let bytes = std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))?;
    // The header and its shape checked first: npyz multiplies the sizes unchecked.
    outside::check_npy_header(&bytes).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let npy = npyz::NpyFile::new(&bytes[..])
        .with_context(|| format!("{}: not an npy file", path.display()))?;
    let shape = npy.shape().to_vec();
    let data = npy
        .into_vec::<f32>()
        .with_context(|| format!("{}: not float32", path.display()))?;
    Ok((shape, data))
}

/// An sRGB RGBA8 image as PNG.
pub fn write_png_rgba8(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<()> {
    let img = image::RgbaImage::from_raw(width, height, rgba.to_vec())
        .context("image buffer has the wrong size")?;
    write_atomic(path, |w| {
        img.write_to(w, image::ImageFormat::Png)?;
        Ok(())
    })
    .with_context(|| format!("{}: writing png", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_round_trip_keeps_shape_order_and_nan() {
        let dir = std::env::temp_dir().join(format!("penumbra-npy-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("tmp dir");
        let p = dir.join("a.npy");
        let data = [1.0, 2.0, f32::NAN, 4.0, 5.0, 6.0];
        write_npy_f32(&p, &[2, 1, 3], &data).expect("write");
        let (shape, back) = read_npy_f32(&p).expect("read");
        assert_eq!(shape, vec![2, 1, 3]);
        assert_eq!(back[..2], data[..2]);
        assert!(back[2].is_nan());
        assert!(write_npy_f32(&p, &[2, 2], &data).is_err());
        assert!(!dir.join("a.npy.tmp").exists());
        std::fs::remove_dir_all(&dir).ok();
    }
}
