//! `penumbra shimmer`: how much a technique's shadows flicker when the camera moves and turns
//! in small steps along a fixed path.
//!
//! Two numbers, both "surface pixels facing the light whose hard visibility flips between
//! consecutive frames where the reference's does not":
//! * `flicker_pct`: the surface points are held still (the first frame's G-buffer) while the
//!   technique fits its maps to the moving camera: every flip is the technique's own (a cascade
//!   grid crawling over the world), as the reference at fixed points never changes;
//! * `screen_flicker_pct`: the image itself moves too. It adds the flips of pixels sliding
//!   across a technique's slightly misplaced shadow edges, which even a shadow map fixed in the
//!   world shows, so it measures edge error as much as shimmer.

use anyhow::{Result, bail};
use glam::{Quat, Vec3};
use penumbra_reference::{Quantity, Surfaces, Tracer, trace_frame};
use penumbra_render::{Gpu, Params, Renderer, SceneGpu, TechniqueInfo};
use penumbra_scene::Scene;
use serde_json::{Value, json};

use crate::compare::{SEED, params_json};

/// Per frame the camera moves this fraction of the scene's diagonal sideways and forwards…
pub const STEP_FRACTION: f32 = 3e-4;
/// …and turns by this many degrees about the vertical.
pub const TURN_DEG: f32 = 0.05;

pub struct ShimmerResult {
    pub technique: &'static str,
    pub params: Params,
    pub frames: u32,
    pub flicker_pct: f64,
    pub screen_flicker_pct: f64,
}

impl ShimmerResult {
    pub fn to_json(&self) -> Value {
        json!({
            "technique": self.technique,
            "params": params_json(&self.params),
            "frames": self.frames,
            "flicker_pct": self.flicker_pct,
            "screen_flicker_pct": self.screen_flicker_pct,
            "step_fraction": STEP_FRACTION,
            "turn_deg": TURN_DEG,
        })
    }
}

/// The camera of frame `k` on the fixed path.
pub fn camera_at(scene: &Scene, k: u32) -> penumbra_scene::Camera {
    let mut cam = scene.camera.clone();
    let diag = scene.bounds_ws().extent().length();
    let fwd = (cam.target_ws - cam.position_ws).normalize_or(Vec3::NEG_Z);
    let right = fwd.cross(cam.up_ws).normalize_or(Vec3::X);
    let step = STEP_FRACTION * diag * k as f32;
    let offset = right * step + fwd * (0.5 * step);
    let turn = Quat::from_rotation_y((TURN_DEG * k as f32).to_radians());
    let look = turn * (cam.target_ws - cam.position_ws);
    cam.position_ws += offset;
    cam.target_ws = cam.position_ws + look;
    cam
}

/// Counts technique flips that the reference does not make, between consecutive frames.
#[derive(Default)]
struct FlipCounter {
    prev: Option<(Vec<f32>, Vec<f32>, Vec<bool>)>,
    flips: u64,
    pixels: u64,
}

impl FlipCounter {
    fn add(&mut self, vis: Vec<f32>, reference: Vec<f32>, mask: Vec<bool>) {
        if let Some((pv, pr, pm)) = &self.prev {
            for i in 0..mask.len() {
                if !(mask[i] && pm[i]) || reference[i].is_nan() || pr[i].is_nan() {
                    continue;
                }
                self.pixels += 1;
                let tech_flip = (vis[i] > 0.5) != (pv[i] > 0.5);
                let ref_flip = (reference[i] > 0.5) != (pr[i] > 0.5);
                if tech_flip && !ref_flip {
                    self.flips += 1;
                }
            }
        }
        self.prev = Some((vis, reference, mask));
    }

    fn pct(&self) -> f64 {
        if self.pixels > 0 {
            100.0 * self.flips as f64 / self.pixels as f64
        } else {
            0.0
        }
    }
}

pub fn shimmer(
    gpu: &Gpu,
    scene: &Scene,
    info: &'static TechniqueInfo,
    params: &Params,
    frames: u32,
    width: u32,
    height: u32,
) -> Result<ShimmerResult> {
    if frames < 2 {
        bail!("--frames {frames}: need at least 2 frames to see flicker");
    }
    if scene.lights.is_empty() {
        bail!(
            "scene {} has no lights: there is no shadow to flicker",
            scene.name
        );
    }
    gpu.check_texture_size("--width/--height", width, height)?;
    let renderer = Renderer::new(gpu);
    let tracer = Tracer::new(&scene.triangles_ws());
    let mut technique = info.build(gpu, &renderer.layouts, params)?;
    let fixed_scene = SceneGpu::new(gpu, scene);
    let pb = indicatif::ProgressBar::new(frames as u64);
    pb.set_message(format!("shimmer {}", info.name));
    let (mut fixed, mut screen) = (FlipCounter::default(), FlipCounter::default());
    let mut fixed_reference: Option<(Vec<f32>, Vec<bool>)> = None;
    for k in 0..frames {
        let cam = camera_at(scene, k);
        // (1) The surface points of frame 0, the maps fitted to the moving camera.
        let frame =
            renderer.render_fitting(gpu, &fixed_scene, technique.as_mut(), width, height, &cam)?;
        let (reference, mask) = match &fixed_reference {
            Some(r) => r.clone(),
            None => {
                let r = reference_and_mask(&tracer, scene, &frame, width);
                fixed_reference = Some(r.clone());
                r
            }
        };
        fixed.add(frame.visibility, reference, mask);
        // (2) The whole image moving with the camera.
        let mut moved = scene.clone();
        moved.camera = cam;
        let sg = SceneGpu::new(gpu, &moved);
        let frame = renderer.render(gpu, &sg, technique.as_mut(), width, height)?;
        let (reference, mask) = reference_and_mask(&tracer, &moved, &frame, width);
        screen.add(frame.visibility, reference, mask);
        pb.inc(1);
    }
    pb.finish_and_clear();
    Ok(ShimmerResult {
        technique: info.name,
        params: params.clone(),
        frames,
        flicker_pct: fixed.pct(),
        screen_flicker_pct: screen.pct(),
    })
}

/// The hard reference of a frame's surface points, and which (pixel, light) pairs face the
/// light, both pixel-major with one value per light.
fn reference_and_mask(
    tracer: &Tracer,
    scene: &Scene,
    frame: &penumbra_render::FrameOutput,
    width: u32,
) -> (Vec<f32>, Vec<bool>) {
    let surfaces = Surfaces {
        width: width as usize,
        positions: &frame.position,
        normals: &frame.normal,
    };
    let (hard, _) = trace_frame(
        tracer,
        &scene.lights,
        surfaces,
        Quantity::Hard,
        SEED,
        &|| {},
    );
    let lights = scene.lights.len();
    let masks: Vec<Vec<bool>> = scene
        .lights
        .iter()
        .map(|l| penumbra_metrics::score::facing_mask(&frame.position, &frame.normal, l))
        .collect();
    let mask = (0..frame.position.len() * lights)
        .map(|i| masks[i % lights][i / lights])
        .collect();
    (hard, mask)
}
