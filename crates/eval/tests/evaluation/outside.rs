//! `score` proven on penumbra itself: `shadow-map` and `pcss` frames written out as an outside
//! renderer would (8-bit PNG visibility, NDC depth computed from the frame's positions and
//! the camera), read back through `score`'s readers and scored: the same wrong % as
//! `compare` within 0.02 pp, the same penumbra MAE within 0.005 (8-bit quantisation moves a
//! soft value by at most 1/510; the depth round trip moves a point by ~1e-5 of its distance,
//! far inside the alignment tolerance).

use glam::{Vec3, Vec4};
use penumbra_eval::outside::{Layer, Outside, TOLERANCE, score_outside};
use penumbra_metrics::outside::{
    DepthCamera, DepthConvention, depth_to_positions, depth_values, png_layers,
};
use penumbra_render::Reference;

use crate::common::{models_example, run, with_session};

fn png_grey8(w: u32, h: u32, v: impl Iterator<Item = f32>) -> Vec<u8> {
    let bytes: Vec<u8> = v
        .map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8)
        .collect();
    let img = image::GrayImage::from_raw(w, h, bytes).expect("size");
    let mut out = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png)
        .expect("png");
    out
}

fn npy_f32(shape: &[u64], data: &[f32]) -> Vec<u8> {
    penumbra_metrics::npy_f32_bytes(shape, data).expect("npy")
}

fn round_trip(scene: &str) {
    with_session(scene, |s| {
        let (w, h) = (s.opts.width, s.opts.height);
        let lights = s.scene.lights.len();
        let bounds = s.scene.bounds_ws();
        let (near, far) = s.scene.camera.clip_planes(&bounds);
        let view = s.scene.camera.view();
        let proj = s.scene.camera.projection(w as f32 / h as f32, &bounds);
        for technique in ["shadow-map", "pcss"] {
            let (r, rows) = run(s, technique, &[]);
            // Window depth from the frame's positions, as a renderer's depth buffer holds it.
            let depth: Vec<f32> = r
                .frame
                .position
                .iter()
                .map(|p| {
                    if p[0].is_nan() {
                        return 1.0;
                    }
                    let c = proj * view * Vec4::from((Vec3::from(*p), 1.0));
                    c.z / c.w
                })
                .collect();
            let d = depth_values("depth.npy", &npy_f32(&[h as u64, w as u64], &depth))
                .expect("depth reads");
            let cam = DepthCamera {
                view,
                fov_y_deg: s.scene.camera.fov_y_deg,
                near,
                far,
            };
            let positions = depth_to_positions(&d, &cam, DepthConvention::Ndc01, false, false)
                .expect("positions");
            let mut values = vec![0.0f32; (w * h) as usize * lights];
            for l in 0..lights {
                let png = png_grey8(
                    w,
                    h,
                    r.frame.visibility.iter().skip(l).step_by(lights).copied(),
                );
                let layer = png_layers(&png).expect("png reads");
                for (i, v) in layer.values.iter().enumerate() {
                    values[i * lights + l] = *v;
                }
            }
            for (l, row) in rows.iter().enumerate() {
                let reference = match row.reference {
                    "area" => Reference::Area,
                    _ => Reference::Hard,
                };
                let o = Outside {
                    name: format!("outside:{technique}"),
                    layer: Layer::Lights,
                    values: values.clone(),
                    positions: positions.clone(),
                    reference: Some(reference),
                    tolerance: TOLERANCE,
                    meta: Default::default(),
                };
                let out = score_outside(s, &o).expect("scores");
                assert!(
                    out.alignment.aligned_pct > 99.0,
                    "{scene}: {}",
                    out.alignment.aligned_pct
                );
                let got = &out.rows[l];
                let dw = (got.score.wrong_pct - row.score.wrong_pct).abs();
                assert!(
                    dw <= 0.02,
                    "{scene}/{technique} light {l}: wrong {} vs compare {}",
                    got.score.wrong_pct,
                    row.score.wrong_pct
                );
                if let (Some(a), Some(b)) = (got.score.penumbra_mae, row.score.penumbra_mae) {
                    assert!(
                        (a - b).abs() <= 0.005,
                        "{scene}/{technique} light {l}: penumbra MAE {a} vs compare {b}"
                    );
                }
                assert_eq!(
                    got.score.penumbra_mae.is_some(),
                    row.score.penumbra_mae.is_some()
                );
                eprintln!(
                    "{scene}/{technique} light {l}: wrong {:.4} vs {:.4}, pen.mae {:?} vs {:?}, aligned {:.2} %",
                    got.score.wrong_pct,
                    row.score.wrong_pct,
                    got.score.penumbra_mae,
                    row.score.penumbra_mae,
                    out.alignment.aligned_pct
                );
            }
        }
    });
}

#[test]
fn score_of_penumbras_own_frames_matches_compare_on_default() {
    round_trip("default");
}

#[test]
fn score_of_penumbras_own_frames_matches_compare_on_models() {
    if let Some(s) = models_example("examples/models.toml") {
        round_trip(&s);
    }
}

/// `--layer ambient`: an AO technique's ambient layer, given as an outside renderer's (a
/// 16-bit PNG, positions as penumbra's own), scores as `compare` scores it (AO MAE within
/// 1/65535 of quantisation, far inside 0.001).
#[test]
fn an_ambient_layer_scores_as_compare_scores_it() {
    with_session("default", |s| {
        let (w, h) = (s.opts.width, s.opts.height);
        let (r, rows) = run(s, "ssao", &[]);
        let bytes: Vec<u16> = r
            .frame
            .ambient
            .iter()
            .map(|v| (v.clamp(0.0, 1.0) * 65535.0).round() as u16)
            .collect();
        let img = image::ImageBuffer::<image::Luma<u16>, _>::from_raw(w, h, bytes).expect("size");
        let mut png = Vec::new();
        img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .expect("png");
        let values = png_layers(&png).expect("reads").values;
        let o = Outside {
            name: "outside:ssao".into(),
            layer: Layer::Ambient,
            values,
            positions: r.frame.position.clone(),
            reference: None,
            tolerance: TOLERANCE,
            meta: Default::default(),
        };
        let out = score_outside(s, &o).expect("scores");
        let (got, want) = (&out.rows[0], &rows[0]);
        assert_eq!((got.layer, got.reference), ("ambient", "ao"));
        let d = (got.score.mae - want.score.mae).abs();
        assert!(
            d < 1e-3,
            "AO MAE {} vs compare {}",
            got.score.mae,
            want.score.mae
        );
    });
}
