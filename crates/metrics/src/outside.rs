//! What `penumbra score` reads from an outside renderer: per-pixel layers (light visibility or
//! ambient occlusion) from NPY or PNG, and where its surface is, as world positions (NPY) or
//! a depth buffer (NPY, 16-bit grey PNG, or an RGBA8 PNG holding float32 bits) turned back
//! into world positions with the scene's camera.
//!
//! Every reader takes the file's bytes (the fuzz targets feed them directly) and the image
//! size it must have; every error is one line naming the file (the caller prefixes it).
//! Rows are top first, as penumbra writes them; pixel centres at (x + ½, y + ½).

use anyhow::{Result, bail};
use glam::{Mat4, Vec3, Vec4};

/// A third-party parser's message on one line (npyz's header errors draw a caret diagram over
/// several lines; the fuzzer found them).
fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Values per pixel, pixel-major: `channels` per pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct Layers {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Values per pixel (lights, or 1 for ambient occlusion or depth).
    pub channels: usize,
    /// `width × height × channels` values, rows top first, each pixel's channels together.
    pub values: Vec<f32>,
}

/// The most values a reader will allocate for (8192² × 4: the largest frame penumbra renders,
/// four channels): a header that claims more is refused before any allocation.
const MAX_VALUES: u64 = 8192 * 8192 * 4;

/// The header of an NPY file, checked before npyz parses it: its parser of Python literals
/// backtracks exponentially on nested brackets (the fuzzer found a one-second header of 50
/// `[`). A plain float array's header has none: a dict of `descr`, `fortran_order` and a
/// `shape` tuple, so more than one `{`, any `[`, or more than one `(` is refused here.
///
/// And the shape is read here, each size a `u64` and their product checked: npyz multiplies
/// the sizes unchecked (the element count, the strides), which panics under overflow checks
/// and wraps without them (the fuzzer found `(2, 2, 444444444442, 444444444444444)`). Returns
/// the shape; an `Err` is one line saying what overflowed or was malformed.
pub(crate) fn check_npy_header(bytes: &[u8]) -> Result<Vec<u64>> {
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        bail!("not an npy file (no \\x93NUMPY magic)");
    }
    let (len, start): (usize, usize) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        v => bail!("not an npy file (format version {v})"),
    };
    let Some(header) = bytes.get(start..start.saturating_add(len)) else {
        bail!("npy header truncated: it says {len} bytes");
    };
    let count = |c: u8| header.iter().filter(|&&b| b == c).count();
    if count(b'[') > 0 || count(b'{') > 1 || count(b'(') > 1 {
        bail!(
            "npy header: only plain float arrays are read (no structured dtype, one shape tuple)"
        );
    }
    let shape = npy_header_shape(header)?;
    element_count(&shape)?;
    Ok(shape)
}

/// The sizes of the header's `'shape': (…)` tuple.
fn npy_header_shape(header: &[u8]) -> Result<Vec<u64>> {
    let text = String::from_utf8_lossy(header);
    let key = ["'shape'", "\"shape\""]
        .iter()
        .find_map(|k| text.find(k).map(|i| i + k.len()));
    let Some(after) = key.map(|i| &text[i..]) else {
        bail!("npy header: no 'shape' key");
    };
    let tuple = after
        .trim_start()
        .strip_prefix(':')
        .map(str::trim_start)
        .and_then(|t| t.strip_prefix('('))
        .and_then(|t| t.split_once(')'))
        .map(|(inside, _)| inside);
    let Some(tuple) = tuple else {
        bail!("npy header: 'shape' is not a tuple");
    };
    let items: Vec<&str> = tuple.split(',').map(str::trim).collect();
    // `(5,)` ends in an empty item; `()` is a scalar.
    let items = match items.split_last() {
        Some((&"", rest)) => rest,
        _ => &items[..],
    };
    items
        .iter()
        .map(|item| {
            item.parse::<u64>().map_err(|_| {
                let shown: String = item.chars().take(24).collect();
                // Debug-quoted: the item may hold a line break (the fuzzer's next find).
                anyhow::anyhow!("npy header: shape size {shown:?} is not a whole number below 2^64")
            })
        })
        .collect()
}

/// The element count of an array of `shape`: Err (one line) where the product overflows `u64`.
pub fn element_count(shape: &[u64]) -> Result<u64> {
    shape.iter().try_fold(1u64, |n, &d| {
        n.checked_mul(d).ok_or_else(|| {
            anyhow::anyhow!("npy shape {shape:?}: its element count overflows 64 bits")
        })
    })
}

/// An NPY array of floats (f4 or f8, either byte order) of shape (H, W) or (H, W, C).
pub fn npy_layers(bytes: &[u8]) -> Result<Layers> {
    let shape = check_npy_header(bytes)?;
    // Refused before npyz sees it: it computes strides from the shape unchecked.
    let (h, w, c) = match shape[..] {
        [h, w] => (h, w, 1),
        [h, w, c] => (h, w, c),
        _ => bail!("npy shape {shape:?}: expected (height, width) or (height, width, channels)"),
    };
    // The product fits: `check_npy_header` counted the elements in checked arithmetic.
    let n = h * w * c;
    if n > MAX_VALUES || n == 0 {
        bail!("npy shape {shape:?}: empty or larger than {MAX_VALUES} values");
    }
    let npy = npyz::NpyFile::new(bytes)
        .map_err(|e| anyhow::anyhow!("not an npy file ({})", one_line(&e.to_string())))?;
    if npy.shape() != &shape[..] {
        bail!("npy header: shape {:?} read as {shape:?}", npy.shape());
    }
    if npy.order() == npyz::Order::Fortran {
        bail!("npy in Fortran (column-major) order: save it C-ordered (np.ascontiguousarray)");
    }
    let dtype = npy.dtype();
    // The header's claim against the bytes there are, before anything is allocated for it.
    let item = match &dtype {
        npyz::DType::Plain(t) => t.size_field(),
        _ => 0,
    };
    if item > 0 && n.saturating_mul(item) > bytes.len() as u64 {
        bail!(
            "npy data truncated: shape {shape:?} needs {} bytes, the file has {}",
            n.saturating_mul(item),
            bytes.len()
        );
    }
    let values: Vec<f32> = match &dtype {
        npyz::DType::Plain(t) if t.type_char() == npyz::TypeChar::Float && t.size_field() == 4 => {
            npy.into_vec::<f32>()
                .map_err(|e| anyhow::anyhow!("npy data: {}", one_line(&e.to_string())))?
        }
        npyz::DType::Plain(t) if t.type_char() == npyz::TypeChar::Float && t.size_field() == 8 => {
            npy.into_vec::<f64>()?
                .into_iter()
                .map(|v| v as f32)
                .collect()
        }
        _ => bail!("npy dtype {}: expected float32 or float64", dtype.descr()),
    };
    if values.len() as u64 != n {
        bail!("npy data truncated: {} of {n} values", values.len());
    }
    Ok(Layers {
        width: w as u32,
        height: h as u32,
        channels: c as usize,
        values,
    })
}

/// A PNG's channels as values in [0, 1]: 8-bit (/255) or 16-bit (/65535); grey, grey+alpha,
/// RGB or RGBA, each channel a layer (no colour conversion: the numbers as stored).
pub fn png_layers(bytes: &[u8]) -> Result<Layers> {
    let (w, h, c, raw) = png_raw(bytes)?;
    let values = match raw {
        Raw::U8(v) => v.iter().map(|&b| b as f32 / 255.0).collect(),
        Raw::U16(v) => v.iter().map(|&b| b as f32 / 65535.0).collect(),
    };
    Ok(Layers {
        width: w,
        height: h,
        channels: c,
        values,
    })
}

enum Raw {
    U8(Vec<u8>),
    U16(Vec<u16>),
}

fn png_raw(bytes: &[u8]) -> Result<(u32, u32, usize, Raw)> {
    use image::ImageDecoder;
    let mut dec = image::codecs::png::PngDecoder::new(std::io::Cursor::new(bytes))
        .map_err(|e| anyhow::anyhow!("not a PNG ({})", one_line(&e.to_string())))?;
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(MAX_VALUES * 2);
    dec.set_limits(limits)
        .map_err(|e| anyhow::anyhow!("PNG too large ({})", one_line(&e.to_string())))?;
    let (w, h) = dec.dimensions();
    let ct = dec.color_type();
    let c = ct.channel_count() as usize;
    let n = (w as u64)
        .checked_mul(h as u64)
        .and_then(|p| p.checked_mul(c as u64));
    if n.is_none_or(|n| n > MAX_VALUES) || w == 0 || h == 0 {
        bail!("PNG of {w}×{h}×{c}: empty or larger than {MAX_VALUES} values");
    }
    let mut buf = vec![0u8; dec.total_bytes() as usize];
    dec.read_image(&mut buf)
        .map_err(|e| anyhow::anyhow!("malformed PNG ({})", one_line(&e.to_string())))?;
    let raw = match ct.bytes_per_pixel() as usize / c {
        1 => Raw::U8(buf),
        2 => Raw::U16(
            buf.chunks_exact(2)
                .map(|b| u16::from_ne_bytes([b[0], b[1]]))
                .collect(),
        ),
        _ => bail!("PNG colour type {ct:?}: expected 8- or 16-bit channels"),
    };
    Ok((w, h, c, raw))
}

/// Reads layers by the file's extension: `.npy` or `.png`.
pub fn layers(name: &str, bytes: &[u8]) -> Result<Layers> {
    let lower = name.to_ascii_lowercase();
    if lower.ends_with(".npy") {
        npy_layers(bytes)
    } else if lower.ends_with(".png") {
        png_layers(bytes)
    } else {
        bail!("unknown file type (expected .npy or .png)")
    }
}

/// Checks a layer file's size against the frame's.
pub fn check_size(l: &Layers, width: u32, height: u32) -> Result<()> {
    if l.width != width || l.height != height {
        bail!(
            "is {}×{}, the frame is {width}×{height} (--width/--height)",
            l.width,
            l.height
        );
    }
    Ok(())
}

/// How a depth buffer's numbers are to be read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DepthConvention {
    /// Window depth in [0, 1] (WebGPU, Vulkan, D3D, and OpenGL's depth buffer as read back).
    Ndc01,
    /// Normalised device z in [-1, 1] (OpenGL's clip space, written out by a shader).
    Ndc11,
    /// Distance along the view axis, world units (view-space -z).
    Linear,
}

impl DepthConvention {
    /// Every convention's name, as [`DepthConvention::parse`] takes it (`--depth-convention`).
    pub const NAMES: &'static [&'static str] = &["ndc01", "ndc11", "linear"];
    /// The convention named `s` (one of [`DepthConvention::NAMES`]); None for any other.
    pub fn parse(s: &str) -> Option<DepthConvention> {
        match s {
            "ndc01" => Some(DepthConvention::Ndc01),
            "ndc11" => Some(DepthConvention::Ndc11),
            "linear" => Some(DepthConvention::Linear),
            _ => None,
        }
    }
    /// Its name in [`DepthConvention::NAMES`].
    pub fn name(self) -> &'static str {
        match self {
            DepthConvention::Ndc01 => "ndc01",
            DepthConvention::Ndc11 => "ndc11",
            DepthConvention::Linear => "linear",
        }
    }
}

/// A depth buffer's numbers: NPY (float), a 16-bit grey PNG (/65535), or an RGBA8 PNG whose
/// four bytes per pixel are a little-endian float32 (R the lowest byte): one channel.
pub fn depth_values(name: &str, bytes: &[u8]) -> Result<Layers> {
    let lower = name.to_ascii_lowercase();
    let l = if lower.ends_with(".npy") {
        npy_layers(bytes)?
    } else if lower.ends_with(".png") {
        let (w, h, c, raw) = png_raw(bytes)?;
        let values = match (c, raw) {
            (1, Raw::U16(v)) => v.iter().map(|&d| d as f32 / 65535.0).collect(),
            (4, Raw::U8(v)) => v
                .chunks_exact(4)
                .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                .collect(),
            (c, Raw::U8(_)) => bail!(
                "a depth PNG is 16-bit grey or RGBA8 holding float32 bits; this one is 8-bit with {c} channel(s)"
            ),
            (c, Raw::U16(_)) => bail!(
                "a depth PNG is 16-bit grey or RGBA8 holding float32 bits; this one is 16-bit with {c} channels"
            ),
        };
        Layers {
            width: w,
            height: h,
            channels: 1,
            values,
        }
    } else {
        bail!("unknown file type (expected .npy or .png)")
    };
    if l.channels != 1 {
        bail!(
            "a depth buffer has one channel; this one has {}",
            l.channels
        );
    }
    Ok(l)
}

/// The camera a depth buffer is turned back into positions with.
#[derive(Clone, Copy, Debug)]
pub struct DepthCamera {
    /// World to view space (right-handed, looking down −z).
    pub view: Mat4,
    /// Vertical field of view, degrees; the aspect ratio is the buffer's.
    pub fov_y_deg: f32,
    /// Near clip distance, world units (> 0).
    pub near: f32,
    /// Far clip distance, world units (> `near`).
    pub far: f32,
}

/// World positions (NaN where there is no surface: window depth ≥ 1 or ≤ 0 after the
/// convention, a linear depth not in (0, ∞), a NaN) from a depth buffer. ±∞ and finite values
/// outside the convention's range are errors (say which pixel).
pub fn depth_to_positions(
    depth: &Layers,
    camera: &DepthCamera,
    convention: DepthConvention,
    reversed: bool,
    flip_rows: bool,
) -> Result<Vec<[f32; 3]>> {
    let (w, h) = (depth.width as usize, depth.height as usize);
    let aspect = w as f32 / h as f32;
    let (n, f) = (camera.near, camera.far);
    let tan = (camera.fov_y_deg.to_radians() * 0.5).tan();
    let inv_view = camera.view.inverse();
    let mut out = vec![[f32::NAN; 3]; w * h];
    for y in 0..h {
        let src_row = if flip_rows { h - 1 - y } else { y };
        for x in 0..w {
            let v = depth.values[src_row * w + x];
            if v.is_nan() {
                continue;
            }
            if v.is_infinite() && convention != DepthConvention::Linear {
                bail!("depth at pixel ({x}, {src_row}) is {v}");
            }
            // Window depth in [0, 1], then the distance along the view axis.
            let dist = match convention {
                DepthConvention::Linear => v as f64,
                DepthConvention::Ndc01 | DepthConvention::Ndc11 => {
                    let mut z = if convention == DepthConvention::Ndc11 {
                        (v as f64 + 1.0) * 0.5
                    } else {
                        v as f64
                    };
                    if !(-1e-6..=1.0 + 1e-6).contains(&z) {
                        bail!(
                            "depth {v} at pixel ({x}, {src_row}) is outside the {} range",
                            convention.name()
                        );
                    }
                    if reversed {
                        z = 1.0 - z;
                    }
                    if z >= 1.0 || z <= 0.0 {
                        continue; // the clear value: no surface
                    }
                    let (n, f) = (n as f64, f as f64);
                    n * f / (f - z * (f - n))
                }
            };
            if !(dist.is_finite() && dist > 0.0) {
                continue;
            }
            let nx = ((x as f64 + 0.5) / w as f64) * 2.0 - 1.0;
            let ny = 1.0 - ((y as f64 + 0.5) / h as f64) * 2.0;
            let p_vs = Vec3::new(
                (nx * dist * tan as f64 * aspect as f64) as f32,
                (ny * dist * tan as f64) as f32,
                -dist as f32,
            );
            out[y * w + x] = (inv_view * Vec4::from((p_vs, 1.0))).truncate().to_array();
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn npy_bytes(shape: &[u64], data: &[f32]) -> Vec<u8> {
        crate::npy_f32_bytes(shape, data).expect("npy")
    }

    /// The fuzzer's finds: headers of nested brackets that npyz's parser took over a second on
    /// (an NPY file, and one behind the depth target's mode byte) are refused at once.
    #[test]
    fn nested_brackets_in_an_npy_header_are_refused_at_once() {
        let mut bytes = b"\x93NUMPY\x01\x00\x76\x00{'descr':".to_vec();
        bytes.extend(std::iter::repeat_n(b'[', 50));
        bytes.extend(b" '<f8', 'fortran_order': False, 'shape': (0, 2, 3,), }");
        bytes.resize(0x76 + 10, b' ');
        bytes.extend([0, 0, 0, 0, 0, 0, 0xd0, 0x3f]);
        let start = std::time::Instant::now();
        let e = npy_layers(&bytes).expect_err("refused");
        assert!(format!("{e:#}").contains("plain float arrays"), "{e:#}");
        // A refusal before parsing, not after a second of backtracking (generous for CI).
        assert!(start.elapsed().as_secs_f64() < 0.1);
    }

    /// The fuzzer's find: npyz's header error is a caret diagram over several lines.
    #[test]
    fn a_malformed_npy_header_is_one_line() {
        let mut bytes = b"\x93NUMPY\x01\x00\x76\x00{'descr'<: 'f8', 'fortran_order': False, 'shape': (2, 2,), }".to_vec();
        bytes.resize(128, b' ');
        bytes[127] = b'\n';
        let e = npy_layers(&bytes).expect_err("malformed");
        let s = format!("{e:#}");
        assert!(
            s.starts_with("not an npy file") && !s.contains('\n'),
            "{s:?}"
        );
    }

    #[test]
    fn npy_of_two_and_three_dimensions() {
        let l = npy_layers(&npy_bytes(&[2, 3], &[0.0, 0.5, 1.0, 1.0, 0.25, 0.0])).expect("2-d");
        assert_eq!((l.width, l.height, l.channels), (3, 2, 1));
        assert_eq!(l.values[4], 0.25);
        let l = npy_layers(&npy_bytes(&[1, 2, 2], &[0.0, 1.0, 0.5, 0.5])).expect("3-d");
        assert_eq!((l.width, l.height, l.channels), (2, 1, 2));
        let e = npy_layers(&npy_bytes(&[4], &[0.0; 4])).expect_err("1-d");
        assert!(e.to_string().contains("expected (height, width)"), "{e}");
    }

    #[test]
    fn png_8_and_16_bit_read_as_stored() {
        let mut out = Vec::new();
        let img = image::ImageBuffer::<image::Luma<u16>, _>::from_raw(2, 1, vec![0u16, 65535])
            .expect("img");
        img.write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png)
            .expect("png");
        let l = png_layers(&out).expect("16-bit");
        assert_eq!(l.values, vec![0.0, 1.0]);
        let d = depth_values("d.png", &out).expect("16-bit depth");
        assert_eq!(d.values, vec![0.0, 1.0]);
        let mut out = Vec::new();
        image::RgbImage::from_raw(1, 1, vec![255, 51, 0])
            .expect("img")
            .write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png)
            .expect("png");
        let l = png_layers(&out).expect("8-bit rgb");
        assert_eq!(l.channels, 3);
        assert_eq!(l.values, vec![1.0, 0.2, 0.0]);
        assert!(
            depth_values("d.png", &out).is_err(),
            "an 8-bit RGB PNG is no depth"
        );
    }

    /// Window depth computed from a known point reconstructs that point, for each convention.
    #[test]
    fn depth_conventions_reconstruct_the_point() {
        let view = Mat4::look_at_rh(Vec3::new(1.0, 2.0, 5.0), Vec3::ZERO, Vec3::Y);
        let cam = DepthCamera {
            view,
            fov_y_deg: 50.0,
            near: 0.1,
            far: 20.0,
        };
        let (w, h) = (4u32, 3u32);
        let proj = Mat4::perspective_rh(50f32.to_radians(), w as f32 / h as f32, 0.1, 20.0);
        // A point on the ray through pixel (2, 1), at distance 4 along the view axis.
        let nx = (2.5 / 4.0) * 2.0 - 1.0;
        let ny = 1.0 - (1.5 / 3.0) * 2.0;
        let tan = 25f32.to_radians().tan();
        let p_vs = Vec3::new(nx * 4.0 * tan * 4.0 / 3.0, ny * 4.0 * tan, -4.0);
        let p_ws = view.inverse().transform_point3(p_vs);
        let clip = proj * view * Vec4::from((p_ws, 1.0));
        let z01 = clip.z / clip.w;
        for (conv, v, rev) in [
            (DepthConvention::Ndc01, z01, false),
            (DepthConvention::Ndc01, 1.0 - z01, true),
            (DepthConvention::Ndc11, z01 * 2.0 - 1.0, false),
            (DepthConvention::Linear, 4.0, false),
        ] {
            let mut values = vec![1.0f32; 12];
            if conv == DepthConvention::Linear {
                values = vec![0.0; 12];
            }
            if rev {
                values = vec![0.0; 12];
            }
            values[w as usize + 2] = v;
            let l = Layers {
                width: w,
                height: h,
                channels: 1,
                values,
            };
            let p = depth_to_positions(&l, &cam, conv, rev, false).expect("positions");
            let got = Vec3::from(p[w as usize + 2]);
            assert!(got.distance(p_ws) < 1e-4, "{conv:?}: {got} vs {p_ws}");
            assert_eq!(p.iter().filter(|q| !q[0].is_nan()).count(), 1, "{conv:?}");
        }
    }
}
