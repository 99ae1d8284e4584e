//! The checks the fuzz targets (`fuzz/`) run on what `penumbra score` reads: a reader either
//! gives whole layers (as many values as its shape says, PNG values in [0, 1]) or one error
//! line; a depth buffer turned into positions gives one per pixel, each finite or NaN.

use glam::{Mat4, Vec3};

use crate::outside::{
    DepthCamera, DepthConvention, Layers, depth_to_positions, depth_values, npy_layers, png_layers,
};

fn assert_one_line(e: &anyhow::Error) {
    let s = format!("{e:#}");
    assert!(!s.is_empty(), "empty error message");
    assert!(!s.contains('\n'), "error of more than one line: {s:?}");
}

fn assert_whole(l: &Layers) {
    assert_eq!(
        l.values.len(),
        l.width as usize * l.height as usize * l.channels,
        "values per shape"
    );
}

/// The NPY reader on arbitrary bytes.
pub fn npy(data: &[u8]) {
    match npy_layers(data) {
        Ok(l) => assert_whole(&l),
        Err(e) => assert_one_line(&e),
    }
}

/// The PNG reader on arbitrary bytes.
pub fn png(data: &[u8]) {
    match png_layers(data) {
        Ok(l) => {
            assert_whole(&l);
            assert!(
                l.values.iter().all(|v| (0.0..=1.0).contains(v)),
                "PNG value out of [0, 1]"
            );
        }
        Err(e) => assert_one_line(&e),
    }
}

/// The depth reader and the reconstruction: byte 0 picks the file type (bit 0: PNG, else NPY),
/// the convention (bits 1–2) and reversed-z (bit 3); the rest is the file.
pub fn depth(data: &[u8]) {
    let Some((&mode, file)) = data.split_first() else {
        return;
    };
    let name = if mode & 1 == 1 { "d.png" } else { "d.npy" };
    let convention = match (mode >> 1) & 3 {
        0 => DepthConvention::Ndc01,
        1 => DepthConvention::Ndc11,
        _ => DepthConvention::Linear,
    };
    let l = match depth_values(name, file) {
        Ok(l) => l,
        Err(e) => return assert_one_line(&e),
    };
    assert_whole(&l);
    if l.values.len() > 1 << 16 {
        return; // the reconstruction is per pixel: large frames add time, not paths
    }
    let camera = DepthCamera {
        view: Mat4::look_at_rh(Vec3::new(0.0, 2.0, 5.0), Vec3::ZERO, Vec3::Y),
        fov_y_deg: 45.0,
        near: 0.01,
        far: 20.0,
    };
    match depth_to_positions(&l, &camera, convention, mode & 8 != 0, false) {
        Ok(p) => {
            assert_eq!(p.len(), l.values.len(), "a position per pixel");
            assert!(
                p.iter()
                    .all(|q| q.iter().all(|v| v.is_finite()) || q.iter().all(|v| v.is_nan())),
                "a position is finite or no surface"
            );
        }
        Err(e) => assert_one_line(&e),
    }
}
