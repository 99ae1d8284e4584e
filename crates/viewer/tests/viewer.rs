//! The viewer without a window: frames driven by synthetic egui input (the events egui-winit
//! makes of a window's), the picture against `render`'s, and the truth against `compare`'s.

use std::sync::{Arc, OnceLock};
use std::time::Duration;

use egui::{Event, Modifiers, PointerButton, Pos2, RawInput, pos2, vec2};
use penumbra_eval::{Session, SessionOptions};
use penumbra_metrics::score::flip_mean;
use penumbra_render::{FrameRequest, Gpu, Renderer, SceneGpu, View, find_technique};
use penumbra_scene::load_scene;
use penumbra_viewer::orbit::{ORBIT_RAD_PER_POINT, ZOOM_PER_POINT};
use penumbra_viewer::truth::TRUTH_SAMPLES;
use penumbra_viewer::viewer::PANEL_WIDTH;
use penumbra_viewer::{Viewer, ViewerState};

/// The 3D view's size in these tests (the canvas is the panel's width more).
const W: u32 = 320;
const H: u32 = 240;

fn gpu() -> Arc<Gpu> {
    static GPU: OnceLock<Arc<Gpu>> = OnceLock::new();
    GPU.get_or_init(|| Arc::new(Gpu::new().expect("a GPU adapter (lavapipe or llvmpipe)")))
        .clone()
}

fn viewer(technique: &str) -> Viewer {
    let scene = load_scene("default").expect("built-in scene");
    let state = ViewerState::new(scene, technique, None).expect("technique");
    Viewer::new(gpu(), state).expect("viewer")
}

fn canvas() -> (u32, u32) {
    (PANEL_WIDTH as u32 + W, H)
}

/// One frame at 1 pixel per point, `t` seconds into the session.
fn frame(v: &mut Viewer, t: f64, events: Vec<Event>) {
    frame_with(v, t, events, Modifiers::NONE);
}

/// A frame with `modifiers` held (as egui-winit reports them: a change event first).
fn frame_with(v: &mut Viewer, t: f64, mut events: Vec<Event>, modifiers: Modifiers) {
    events.insert(0, Event::ModifiersChanged(modifiers));
    let input = RawInput {
        time: Some(t),
        predicted_dt: 1.0 / 60.0,
        events,
        ..Default::default()
    };
    v.frame(input, canvas(), 1.0).expect("frame");
}

fn button(pos: Pos2, pressed: bool, modifiers: Modifiers) -> Event {
    Event::PointerButton {
        pos,
        button: PointerButton::Primary,
        pressed,
        modifiers,
    }
}

fn key(key: egui::Key, pressed: bool) -> Event {
    Event::Key {
        key,
        physical_key: None,
        pressed,
        repeat: false,
        modifiers: Modifiers::NONE,
    }
}

/// The middle of the 3D view, in points.
fn centre() -> Pos2 {
    pos2(PANEL_WIDTH + W as f32 / 2.0, H as f32 / 2.0)
}

/// A wheel of `points` (positive: away from the user).
fn wheel(points: f32) -> Event {
    Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: vec2(0.0, points),
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Wheel,
        modifiers: Modifiers::NONE,
    }
}

/// Presses at `from`, moves right by `dx` points in `steps` frames 0.05 s apart, releases.
fn drag_from(v: &mut Viewer, t: &mut f64, from: Pos2, dx: f32, steps: u32, m: Modifiers) {
    frame_with(
        v,
        *t,
        vec![Event::PointerMoved(from), button(from, true, m)],
        m,
    );
    for i in 1..=steps {
        *t += 0.05;
        let p = from + vec2(dx * i as f32 / steps as f32, 0.0);
        frame_with(v, *t, vec![Event::PointerMoved(p)], m);
    }
    *t += 0.05;
    frame_with(v, *t, vec![button(from + vec2(dx, 0.0), false, m)], m);
}

/// Drags from the view's centre by `dx` points over ten frames.
fn drag(v: &mut Viewer, t: &mut f64, dx: f32, modifiers: Modifiers) {
    drag_from(v, t, centre(), dx, 10, modifiers);
}

#[test]
fn synthetic_input_moves_the_camera() {
    let mut v = viewer("shadow-map");
    let mut t = 0.0;
    frame(&mut v, t, vec![]);
    assert_eq!(v.viewport_px, [PANEL_WIDTH as u32, 0, W, H]);

    // A drag to the right by 100 points turns the orbit by -100 × ORBIT_RAD_PER_POINT; egui
    // starts a drag once the pointer has moved a few points, which may not all count.
    let before = v.state.orbit.clone();
    drag(&mut v, &mut t, 100.0, Modifiers::NONE);
    let turned = v.state.orbit.yaw - before.yaw;
    let expected = -100.0 * ORBIT_RAD_PER_POINT;
    assert!(
        turned < 0.9 * expected && turned > 1.05 * expected,
        "yaw turned {turned}, expected about {expected}"
    );
    assert!((v.state.orbit.distance - before.distance).abs() < 1e-5);
    assert_eq!(v.state.orbit.target, before.target, "a plain drag orbits");

    // Shift-drag pans: the target moves, the angles stay.
    let before = v.state.orbit.clone();
    t += 0.1;
    drag(&mut v, &mut t, 60.0, Modifiers::SHIFT);
    assert_ne!(v.state.orbit.target, before.target, "a shift-drag pans");
    assert_eq!(v.state.orbit.yaw, before.yaw);

    // A wheel of 120 points over the view zooms in by exp(-ZOOM_PER_POINT × 120).
    let d0 = v.state.orbit.distance;
    t += 0.1;
    frame(&mut v, t, vec![Event::PointerMoved(centre()), wheel(120.0)]);
    let want = d0 * (-ZOOM_PER_POINT * 120.0).exp();
    assert!((v.state.orbit.distance - want).abs() < 1e-4 * d0);

    // W held flies forward (along the view direction); F frames the scene's bounds.
    let (target0, fwd) = (v.state.orbit.target, -v.state.orbit.offset_dir());
    t += 0.1;
    frame(&mut v, t, vec![key(egui::Key::W, true)]);
    for _ in 0..3 {
        t += 0.05;
        frame(&mut v, t, vec![]);
    }
    frame(&mut v, t + 0.05, vec![key(egui::Key::W, false)]);
    let moved = v.state.orbit.target - target0;
    assert!(
        moved.dot(fwd) > 0.0 && moved.length() > 1e-3,
        "W flew {moved}"
    );
    frame(
        &mut v,
        t + 0.1,
        vec![key(egui::Key::F, true), key(egui::Key::F, false)],
    );
    let b = load_scene("default").expect("scene").bounds_ws();
    assert!((v.state.orbit.target - (b.min + b.max) * 0.5).length() < 1e-5);
}

/// The viewer's 3D part is `render`'s image of the same view: its pixels, cropped out of the
/// canvas at the viewport rectangle, against the renderer's own lit image.
#[test]
fn the_canvas_shows_the_renderers_image() {
    let mut v = viewer("shadow-map");
    for i in 0..3 {
        frame(&mut v, i as f64 * 0.1, vec![]);
    }
    let canvas = v.canvas().read(&v.gpu).expect("read back");
    let [x0, y0, w, h] = v.viewport_px;
    let cw = v.canvas().size.0;
    let mut crop = Vec::with_capacity((w * h * 4) as usize);
    for y in y0..y0 + h {
        let row = ((y * cw + x0) * 4) as usize;
        crop.extend_from_slice(&canvas[row..row + (w * 4) as usize]);
    }
    let gpu = gpu();
    let scene = load_scene("default").expect("scene");
    let mut renderer = Renderer::new(&gpu);
    let sg = SceneGpu::new(&gpu, &scene);
    let info = find_technique("shadow-map").expect("technique");
    let params = info.params_from(&[]).expect("defaults");
    let mut t = info.build(&gpu, &renderer.layouts, &params).expect("build");
    let view = View::of_scene(&scene, w, h);
    let out = renderer
        .render(&gpu, &sg, &view, t.as_mut(), &FrameRequest::EVERYTHING)
        .expect("render");
    // The same renderer, camera (through the orbit's round trip) and size: only the camera's
    // float round trip may differ, far below FLIP's visible threshold; 0.02 is the issue's.
    let flip = flip_mean(&out.color, &crop, w, h);
    if flip > 0.02 {
        let dir = std::env::temp_dir();
        let _ = penumbra_metrics::write_png_rgba8(&dir.join("viewer-crop.png"), w, h, &crop);
        let _ = penumbra_metrics::write_png_rgba8(&dir.join("viewer-render.png"), w, h, &out.color);
    }
    assert!(flip <= 0.02, "FLIP {flip} between the viewer and render");
}

/// "Compare with ray-traced truth" scores the view as `compare` does: the same wrong_pct.
#[test]
fn the_truth_overlay_gives_compares_numbers() {
    let mut v = viewer("shadow-map");
    v.state.compare = true;
    v.state.overlay = penumbra_viewer::state::Overlay::Error;
    let mut t = 0.0;
    // The worker starts once the view has held still for STILL.
    for _ in 0..2 {
        frame(&mut v, t, vec![]);
        t += 0.1;
    }
    std::thread::sleep(penumbra_viewer::viewer_truth::STILL);
    frame(&mut v, t, vec![]);
    v.wait_for_truth(Duration::from_secs(300))
        .expect("the truth finished");
    let viewer_scores = v.scored(0).expect("scored").scores.clone();

    let gpu = gpu();
    let scene = load_scene("default").expect("scene");
    let mut session =
        Session::new(&gpu, &scene, SessionOptions::new(W, H, TRUTH_SAMPLES)).expect("session");
    let info = find_technique("shadow-map").expect("technique");
    let run = session
        .run(info, info.params_from(&[]).expect("defaults"))
        .expect("compare's run");
    assert_eq!(viewer_scores.len(), run.scores.len());
    for (a, b) in viewer_scores.iter().zip(&run.scores) {
        assert_eq!(a.pixels, b.pixels);
        assert_eq!(a.wrong_pct, b.wrong_pct);
        assert_eq!(a.false_shadow_pct, b.false_shadow_pct);
    }

    // Setting bias to 0 through the panel's state provokes acne: more false shadow; with the
    // slope bias and normal offset at 0 too, much more.
    let acne_free = viewer_scores[0].false_shadow_pct;
    v.state.a.set("bias", "0").expect("bias is a parameter");
    frame(&mut v, t, vec![]);
    v.wait_for_truth(Duration::from_secs(300))
        .expect("rescored");
    let some_acne = v.scored(0).expect("scored").scores[0].false_shadow_pct;
    assert!(
        some_acne > acne_free,
        "false_shadow_pct {acne_free} → {some_acne} with bias 0"
    );
    eprintln!("false_shadow_pct: defaults {acne_free}, bias 0 {some_acne}");
    v.state
        .a
        .set("slope_bias", "0")
        .expect("slope_bias is a parameter");
    v.state
        .a
        .set("normal_offset", "0")
        .expect("normal_offset is a parameter");
    frame(&mut v, t, vec![]);
    v.wait_for_truth(Duration::from_secs(300))
        .expect("rescored");
    let acne = v.scored(0).expect("scored").scores[0].false_shadow_pct;
    eprintln!("false_shadow_pct: every bias 0 {acne}");
    assert!(
        acne > acne_free + 1.0,
        "false_shadow_pct {acne_free} → {acne} with every bias at 0"
    );
}

/// The viewer's own WGSL (the layer view and the surface copy) passes wgpu's validation (naga)
/// and the driver's, for the formats a window's surface offers.
#[test]
fn the_viewers_passes_compile() {
    let gpu = gpu();
    let _layer = penumbra_viewer::paint::LayerPass::new(&gpu);
    for format in [
        wgpu::TextureFormat::Bgra8UnormSrgb,
        wgpu::TextureFormat::Rgba8UnormSrgb,
        wgpu::TextureFormat::Bgra8Unorm,
    ] {
        let _blit = penumbra_viewer::paint::Blit::new(&gpu, format);
    }
    gpu.check("creating the viewer's passes")
        .expect("valid shaders and pipelines");
}

/// The "visibility layer" debug view draws light 0's layer grey: every pixel of the view is
/// grey, shadowed pixels black and lit ones white, in the proportion the layer has them.
#[test]
fn the_visibility_layer_view_is_the_layer_in_grey() {
    let mut v = viewer("shadow-map");
    v.state.layer = penumbra_viewer::state::Layer::Visibility(0);
    for i in 0..2 {
        frame(&mut v, i as f64 * 0.1, vec![]);
    }
    let canvas = v.canvas().read(&v.gpu).expect("read back");
    let [x0, y0, w, h] = v.viewport_px;
    let cw = v.canvas().size.0;
    let (mut black, mut white) = (0usize, 0usize);
    for y in y0..y0 + h {
        for x in x0..x0 + w {
            let i = ((y * cw + x) * 4) as usize;
            let [r, g, b] = [canvas[i], canvas[i + 1], canvas[i + 2]];
            assert!(r == g && g == b, "grey at ({x}, {y}): {r} {g} {b}");
            black += (r == 0) as usize;
            white += (r == 255) as usize;
        }
    }
    let px = (w * h) as usize;
    // The default scene's view is mostly lit ground with shadows under the objects; a shadow
    // map's layer is 0 or 1 (hard), so nearly every pixel is one of the two.
    assert!(
        black > px / 50 && white > px / 2,
        "black {black}, white {white} of {px}"
    );
    assert!(
        black + white > px * 95 / 100,
        "hard: {} of {px} in between",
        px - black - white
    );
}

/// A light's handle in the view: zoomed out until the default scene's light is on screen, a
/// drag on its disc moves the light in the plane facing the camera (its depth kept) and
/// counts as a lights change (the truth restarts for it).
#[test]
fn dragging_a_light_handle_moves_the_light() {
    let mut v = viewer("shadow-map");
    let mut t = 0.0;
    frame(&mut v, t, vec![]);
    t += 0.1;
    frame(
        &mut v,
        t,
        vec![Event::PointerMoved(centre()), wheel(-800.0)],
    );
    let scene = load_scene("default").expect("scene");
    let [x0, y0, w, h] = v.viewport_px;
    let rect = egui::Rect::from_min_size(pos2(x0 as f32, y0 as f32), vec2(w as f32, h as f32));
    let view = View::new(v.state.orbit.camera(), w, h);
    let info = view.info(&scene.bounds_ws());
    let view_proj = info.proj * info.view;
    let before = v.state.scene.lights[0].position_ws;
    let at = penumbra_viewer::viewport::project(&view_proj, rect, before).expect("in front");
    assert!(
        rect.contains(at),
        "the light at {at:?} is in the view {rect:?}"
    );
    let (revision, yaw) = (v.state.lights_revision, v.state.orbit.yaw);
    t += 0.1;
    drag_from(&mut v, &mut t, at, 30.0, 6, Modifiers::NONE);
    let after = v.state.scene.lights[0].position_ws;
    assert!(v.state.lights_revision > revision, "a lights change");
    assert!(
        (after - before).length() > 1e-3,
        "the light moved: {before} → {after}"
    );
    let depth = |p: glam::Vec3| {
        let c = view_proj * p.extend(1.0);
        c.z / c.w
    };
    assert!(
        (depth(after) - depth(before)).abs() < 1e-4,
        "at the same depth"
    );
    // It moved right on screen, by up to the 30 points dragged (egui's drag threshold).
    let moved = penumbra_viewer::viewport::project(&view_proj, rect, after).expect("in front") - at;
    assert!(
        moved.x > 15.0 && moved.x < 31.0 && moved.y.abs() < 1.0,
        "moved {moved:?} on screen"
    );
    // The orbit did not turn: the handle took the drag.
    assert_eq!(v.state.orbit.yaw, yaw);
}

/// The split's divider follows a drag that starts on it (and the camera stays put).
#[test]
fn dragging_the_divider_moves_the_split() {
    let mut v = viewer("shadow-map");
    v.state.set_split(true);
    let mut t = 0.0;
    frame(&mut v, t, vec![]);
    let [x0, _, w, h] = v.viewport_px;
    let at = pos2(x0 as f32 + w as f32 * 0.5, h as f32 * 0.5);
    let yaw = v.state.orbit.yaw;
    t += 0.1;
    drag_from(&mut v, &mut t, at, 40.0, 4, Modifiers::NONE);
    let want = 0.5 + 40.0 / w as f32;
    assert!(
        (v.state.divider - want).abs() < 1e-4,
        "divider {} (want {want})",
        v.state.divider
    );
    assert_eq!(v.state.orbit.yaw, yaw, "the camera stayed");
}

/// The bias sliders write uniforms: moving `bias`, `slope_bias` and `normal_offset` across
/// their ranges (as the panel's sliders set them) creates no pipeline and no shader module;
/// `cull`, pipeline state, does make new ones (so the counters can fail).
#[test]
fn moving_the_bias_sliders_creates_no_pipeline() {
    // A GPU of its own: the other tests of this binary run beside it on the shared one, and
    // their creations would count here.
    let gpu = Arc::new(Gpu::new().expect("a GPU adapter (lavapipe or llvmpipe)"));
    let scene = load_scene("default").expect("built-in scene");
    let state = ViewerState::new(scene, "shadow-map", None).expect("technique");
    let mut v = Viewer::new(gpu, state).expect("viewer");
    let mut t = 0.0;
    frame(&mut v, t, Vec::new());
    let before = v.gpu.created();
    for key in ["bias", "slope_bias", "normal_offset"] {
        let spec = v
            .state
            .a
            .technique
            .params
            .iter()
            .find(|s| s.name == key)
            .copied()
            .expect("declared");
        let penumbra_render::params::ParamKind::Float { min, max } = spec.kind else {
            panic!("{key} is a real parameter");
        };
        // Across the slider's range: its ends and steps between (the panel's slider spans
        // min..max).
        for step in 0..=8 {
            let x = min + (max - min) * step as f32 / 8.0;
            v.state
                .a
                .set_value(key, penumbra_render::ParamValue::Float(x));
            t += 0.1;
            frame(&mut v, t, Vec::new());
        }
    }
    let moved = v.gpu.created().since(&before);
    assert_eq!(
        (moved.pipelines, moved.shader_modules),
        (0, 0),
        "bias sliders: {moved}"
    );
    v.state
        .a
        .set_value("cull", penumbra_render::ParamValue::Choice("front".into()));
    t += 0.1;
    frame(&mut v, t, Vec::new());
    let culled = v.gpu.created().since(&before);
    assert!(
        culled.pipelines > 0 && culled.shader_modules > 0,
        "cull: {culled}"
    );
}
