//! `penumbra shimmer`: how much a technique's shadows flicker when the camera moves and turns
//! in small steps along a fixed path.
//!
//! Two numbers, both "surface pixels facing the light whose hard visibility flips between
//! consecutive frames where the reference's does not":
//! * `flicker_pct`: the surface points are held still (the session's G-buffer) while the
//!   technique's maps follow the moving camera: every flip is the technique's own (a cascade
//!   grid crawling over the world), as the reference at fixed points never changes. Techniques
//!   with shadow maps (`Technique::shares_maps`) are read at the still points in exactly the
//!   maps the moving camera's frame drew; the others run a frame of their own, fitted to the
//!   moving camera, over the still points. Only still points the moving camera also sees
//!   count (a point that leaves its view leaves the maps fitted to it, and reads lit);
//! * `screen_flicker_pct`: the image itself moves too. It adds the flips of pixels sliding
//!   across a technique's slightly misplaced shadow edges, which even a shadow map fixed in the
//!   world shows, so it measures edge error as much as shimmer.
//!
//! The moving image has a renderer of its own; the still points are the session's (its
//! G-buffer drawn once, reused by every frame). The camera moves in the view: nothing is
//! rebuilt.

use anyhow::{Result, bail};
use glam::{Quat, Vec3};
use penumbra_metrics::score::facing_mask;
use penumbra_reference::Tracer;
use penumbra_render::{FrameOutput, FrameRequest, Params, Read, Renderer, TechniqueInfo, View};
use penumbra_scene::{Camera, Light, Scene};
use serde_json::{Value, json};

use crate::output::params_json;
use crate::progress::bar;
use crate::session::Session;

/// Per frame the camera moves this fraction of the scene's diagonal sideways and forwards…
pub const STEP_FRACTION: f32 = 3e-4;
/// …and turns by this many degrees about the vertical.
pub const TURN_DEG: f32 = 0.05;

/// One technique's flicker along the camera path (see the module's text for the two numbers).
pub struct ShimmerResult {
    pub(crate) technique: &'static str,
    pub(crate) params: Params,
    /// Frames of the camera path (at least 2; flips are counted between consecutive ones).
    pub frames: u32,
    /// % of (pixel, light) pairs facing the light in two consecutive frames, at the still
    /// points, whose hard visibility (v > 0.5) flips where the reference's does not.
    pub flicker_pct: f64,
    /// The same with the image moving too: shimmer plus pixels sliding across a technique's
    /// misplaced shadow edges.
    pub screen_flicker_pct: f64,
    pub(crate) wall_ms: f64,
}

impl ShimmerResult {
    /// The result as the JSON `shimmer --json` and the report write: both percentages, the
    /// parameters, and the path's step and turn per frame.
    pub fn to_json(&self) -> Value {
        json!({
            "technique": self.technique,
            "params": params_json(&self.params),
            "frames": self.frames,
            "flicker_pct": self.flicker_pct,
            "screen_flicker_pct": self.screen_flicker_pct,
            "step_fraction": STEP_FRACTION,
            "turn_deg": TURN_DEG,
            "wall_ms": self.wall_ms,
        })
    }
}

/// The camera of frame `k` on the fixed path.
pub fn camera_at(scene: &Scene, k: u32) -> Camera {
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

/// A frame's surface points: positions and normals per pixel.
struct Points {
    position: Vec<[f32; 3]>,
    normal: Vec<[f32; 3]>,
}

/// Counts technique flips that the reference does not make, between consecutive frames.
/// The reference is traced only where the technique flips (one hard ray per light, from the
/// very points the full traced frame would use, so the count is the same as tracing every
/// pixel): a flip is rare, and at fixed points the reference cannot flip at all.
struct FlipCounter<'a> {
    tracer: &'a Tracer,
    lights: &'a [Light],
    prev: Option<(Vec<f32>, Vec<bool>, Option<Points>)>,
    flips: u64,
    pixels: u64,
}

impl<'a> FlipCounter<'a> {
    fn new(tracer: &'a Tracer, lights: &'a [Light]) -> FlipCounter<'a> {
        FlipCounter {
            tracer,
            lights,
            prev: None,
            flips: 0,
            pixels: 0,
        }
    }

    /// The hard reference of light `l` at pixel `px` of `points`.
    fn reference(&self, points: &Points, px: usize, l: usize) -> f32 {
        let p = Vec3::from_array(points.position[px]);
        let n = Vec3::from_array(points.normal[px]);
        self.tracer.hard_visibility(&self.lights[l], p, n)
    }

    /// A frame's visibility and facing mask (pixel-major, one value per light), and its
    /// surface points where they moved (None: the session's own, held still).
    fn add(&mut self, vis: Vec<f32>, mask: Vec<bool>, points: Option<Points>) {
        let lights = self.lights.len();
        if let Some((pv, pm, pp)) = &self.prev {
            for i in 0..mask.len() {
                if !(mask[i] && pm[i]) {
                    continue;
                }
                self.pixels += 1;
                if (vis[i] > 0.5) == (pv[i] > 0.5) {
                    continue;
                }
                let (px, l) = (i / lights, i % lights);
                let ref_flip = match (&points, pp) {
                    (Some(now), Some(before)) => {
                        (self.reference(now, px, l) > 0.5) != (self.reference(before, px, l) > 0.5)
                    }
                    _ => false,
                };
                if !ref_flip {
                    self.flips += 1;
                }
            }
        }
        self.prev = Some((vis, mask, points));
    }

    fn pct(&self) -> f64 {
        if self.pixels > 0 {
            100.0 * self.flips as f64 / self.pixels as f64
        } else {
            0.0
        }
    }
}

/// Which (pixel, light) pairs face their light, pixel-major like the visibility.
fn pair_mask(masks: &[Vec<bool>], pixels: usize) -> Vec<bool> {
    let lights = masks.len();
    (0..pixels * lights)
        .map(|i| masks[i % lights][i / lights])
        .collect()
}

/// The still points that `view`'s camera sees (inside its clip volume), pixel-major with one
/// value per light like `mask`, and'ed with it.
fn in_view(
    mask: &[bool],
    points: &[[f32; 3]],
    view: &View,
    bounds: &penumbra_scene::Aabb,
) -> Vec<bool> {
    let info = view.info(bounds);
    let vp = info.proj * info.view;
    let lights = mask.len() / points.len().max(1);
    let seen: Vec<bool> = points
        .iter()
        .map(|p| {
            let c = vp * Vec3::from_array(*p).extend(1.0);
            c.w > 0.0 && c.x.abs() <= c.w && c.y.abs() <= c.w && (0.0..=c.w).contains(&c.z)
        })
        .collect();
    mask.iter()
        .enumerate()
        .map(|(i, &m)| m && seen[i / lights.max(1)])
        .collect()
}

/// A moved frame's facing mask and surface points.
fn moved_points(lights: &[Light], frame: FrameOutput) -> (Vec<bool>, Points) {
    let masks: Vec<Vec<bool>> = lights
        .iter()
        .map(|l| facing_mask(&frame.position, &frame.normal, l))
        .collect();
    let mask = pair_mask(&masks, frame.position.len());
    (
        mask,
        Points {
            position: frame.position,
            normal: frame.normal,
        },
    )
}

/// Flicker of `info` over `frames` frames of the camera path, at the session's size. The
/// surface points held still are the session's G-buffer (drawn once, reused by every frame);
/// the moving image has a renderer of its own.
pub fn shimmer(
    session: &mut Session,
    info: &'static TechniqueInfo,
    params: &Params,
    frames: u32,
) -> Result<ShimmerResult> {
    if frames < 2 {
        bail!("--frames {frames}: need at least 2 frames to see flicker");
    }
    if session.scene.lights.is_empty() {
        bail!(
            "scene {} has no lights: there is no shadow to flicker",
            session.scene.name
        );
    }
    let start = std::time::Instant::now();
    let gpu = session.gpu;
    let mut moving = Renderer::new(gpu);
    let mut moved_t = info.build(gpu, &moving.layouts, params)?;
    // A technique that cannot share its maps runs a second instance over the still points.
    let mut fixed_t = if moved_t.shares_maps() {
        None
    } else {
        Some(info.build(gpu, &session.renderer.layouts, params)?)
    };
    let fixed_mask = pair_mask(&session.masks, session.base.position.len());
    let (w, h) = (session.opts.width, session.opts.height);
    let Session {
        renderer,
        scene_gpu,
        scene,
        tracer,
        base,
        ..
    } = session;
    let still_points = &base.position;
    let pb = bar(frames as u64, &format!("shimmer {}", info.name));
    let (mut fixed, mut screen) = (
        FlipCounter::new(tracer, &scene.lights),
        FlipCounter::new(tracer, &scene.lights),
    );
    let (moving_request, still_request) = (
        FrameRequest::reading(Read::Surfaces),
        FrameRequest::reading(Read::Visibility),
    );
    for k in 0..frames {
        let cam = camera_at(scene, k);
        // (1) The whole image moving with the camera.
        let moving_view = View::new(cam.clone(), w, h);
        let moved = moving.submit(
            gpu,
            scene_gpu,
            &moving_view,
            moved_t.as_mut(),
            &moving_request,
        )?;
        // (2) The session's surface points held still, under maps following the camera:
        // submitted before (1) is read, so the GPU draws it while the CPU reads (1).
        let view = View::of_scene(scene, w, h).fitting(cam);
        let still = match &mut fixed_t {
            None => renderer
                .submit_with_maps_of(gpu, scene_gpu, &view, moved_t.as_ref(), &still_request)?
                .ok_or_else(|| anyhow::anyhow!("{} shares no maps", info.name))?,
            Some(t) => renderer.submit(gpu, scene_gpu, &view, t.as_mut(), &still_request)?,
        };
        let moved_frame = moved.finish(gpu)?;
        let vis = moved_frame.visibility.clone();
        let (mask, points) = moved_points(&scene.lights, moved_frame);
        screen.add(vis, mask, Some(points));
        let seen = in_view(
            &fixed_mask,
            still_points,
            &moving_view,
            &scene_gpu.bounds_ws,
        );
        fixed.add(still.finish(gpu)?.visibility, seen, None);
        pb.inc(1);
    }
    pb.finish_and_clear();
    Ok(ShimmerResult {
        technique: info.name,
        params: params.clone(),
        frames,
        flicker_pct: fixed.pct(),
        screen_flicker_pct: screen.pct(),
        wall_ms: start.elapsed().as_secs_f64() * 1e3,
    })
}
