//! The 3D part of the window: the view's image (or the two sides of the split, or the truth's
//! pictures), the mouse and keyboard camera, the split's divider and the light gizmos. All
//! input arrives through egui (the window's events converted by egui-winit), so a test drives
//! it with the same synthetic events.

use egui::{Color32, Pos2, Rect, Sense, Stroke, Vec2, pos2, vec2};
use glam::{Mat4, Vec3, Vec4Swizzles};
use penumbra_scene::LightKind;

use crate::state::{Grab, ViewerState};

/// Points per line for wheels that report lines (egui's own convention is 50 points per
/// line for scroll areas; the same feel here).
const POINTS_PER_LINE: f32 = 50.0;
/// Half the width of the divider's grab zone (points).
const DIVIDER_GRAB: f32 = 6.0;
/// The light gizmo's radius (points).
pub const GIZMO_RADIUS: f32 = 7.0;

/// What the viewport needs besides the state: its textures and the camera's matrices.
pub(crate) struct ViewportInfo {
    /// The texture of each side's picture (lit image, layer, heat map or taxonomy).
    pub images: [Option<egui::TextureId>; 2],
    /// World to clip space of the current camera at the viewport's aspect.
    pub view_proj: Mat4,
    /// Fly speed (world units per second).
    pub fly_speed: f32,
    /// The scene's world-space bounds (`F` frames them).
    pub bounds: penumbra_scene::Aabb,
    /// Taxonomy: the truth left of the divider, the technique right of it.
    pub labels: [Option<String>; 2],
    /// Two pictures side by side (the A/B split, or the taxonomy's two once it is there).
    pub split: bool,
}

/// The viewport's rectangle, snapped to whole pixels (the 3D image is drawn 1:1).
pub fn snapped(rect: Rect, ppp: f32) -> Rect {
    let min = (rect.min.to_vec2() * ppp).round() / ppp;
    let max = (rect.max.to_vec2() * ppp).round() / ppp;
    Rect::from_min_max(min.to_pos2(), max.to_pos2())
}

/// Draws the viewport into `rect` and applies its input to `state`.
pub(crate) fn viewport(
    ui: &mut egui::Ui,
    rect: Rect,
    state: &mut ViewerState,
    info: &ViewportInfo,
) {
    let resp = ui.interact(
        rect,
        ui.scope_id().with("viewport"),
        Sense::click_and_drag(),
    );
    let divider_x = rect.left() + rect.width() * state.divider;
    let handles = light_handles(state, info, rect);
    // The light handles and the divider are grabbed by hand, not as egui widgets: egui gives
    // a press over the viewport to the viewport's own response.
    let (pressed, down, pos, delta) = ui.input(|i| {
        (
            i.pointer.primary_pressed(),
            i.pointer.primary_down(),
            i.pointer.interact_pos(),
            i.pointer.delta(),
        )
    });
    let near_divider = |p: Pos2| {
        info.split && (p.x - divider_x).abs() <= DIVIDER_GRAB && rect.y_range().contains(p.y)
    };
    if pressed && let Some(p) = pos.filter(|p| rect.contains(*p)) {
        state.grab = handles
            .iter()
            .rev()
            .find(|(_, at)| (p - *at).length() <= GIZMO_RADIUS + 3.0)
            .map(|(i, _)| Grab::Light(*i))
            .or_else(|| near_divider(p).then_some(Grab::Divider));
    } else if !down {
        state.grab = None;
    }
    if pos.is_some_and(near_divider) || state.grab == Some(Grab::Divider) {
        ui.ctx().set_cursor_icon(egui::CursorIcon::ResizeHorizontal);
    }
    match state.grab {
        Some(Grab::Divider) => {
            if let Some(p) = pos {
                state.divider = ((p.x - rect.left()) / rect.width()).clamp(0.02, 0.98);
            }
        }
        // The press frame's delta is the pointer's way there: only later frames move it.
        Some(Grab::Light(i)) => {
            if !pressed
                && delta != Vec2::ZERO
                && let Some((_, at)) = handles.iter().find(|(k, _)| *k == i)
            {
                move_light(state, info, rect, i, *at + delta);
            }
        }
        None => camera_input(ui, &resp, rect, state, info),
    }
    paint(ui, rect, state, info, info.split);
    draw_handles(ui, state, &handles, pos);
}

fn camera_input(
    ui: &egui::Ui,
    resp: &egui::Response,
    rect: Rect,
    state: &mut ViewerState,
    info: &ViewportInfo,
) {
    let shift = ui.input(|i| i.modifiers.shift);
    let delta = resp.drag_delta();
    if resp.dragged_by(egui::PointerButton::Middle)
        || (resp.dragged_by(egui::PointerButton::Primary) && shift)
    {
        state.orbit.pan(delta.x, delta.y, rect.height());
    } else if resp.dragged_by(egui::PointerButton::Primary) {
        state.orbit.rotate(delta.x, delta.y);
    }
    if resp.hovered() {
        let scroll: f32 = ui.input(|i| {
            i.events
                .iter()
                .map(|e| match e {
                    egui::Event::MouseWheel { unit, delta, .. } => match unit {
                        egui::MouseWheelUnit::Point => delta.y,
                        egui::MouseWheelUnit::Line => delta.y * POINTS_PER_LINE,
                        egui::MouseWheelUnit::Page => delta.y * rect.height(),
                    },
                    _ => 0.0,
                })
                .sum()
        });
        if scroll != 0.0 {
            state.orbit.zoom(scroll);
        }
    }
    // Keys fly the camera unless a text field has the keyboard.
    if ui.ctx().memory(|m| m.focused().is_some()) {
        return;
    }
    let (fly, dt, frame, print, shot) = ui.input(|i| {
        let axis = |pos: egui::Key, neg: egui::Key| {
            i.key_down(pos) as i32 as f32 - i.key_down(neg) as i32 as f32
        };
        let fly = Vec3::new(
            axis(egui::Key::D, egui::Key::A),
            axis(egui::Key::E, egui::Key::Q),
            axis(egui::Key::W, egui::Key::S),
        );
        (
            fly,
            i.stable_dt.min(0.1),
            i.key_pressed(egui::Key::F),
            i.key_pressed(egui::Key::P),
            i.key_pressed(egui::Key::F12),
        )
    });
    if fly != Vec3::ZERO {
        state.orbit.fly(fly, info.fly_speed * dt);
    }
    if frame {
        state.orbit.frame(&info.bounds);
    }
    if print {
        println!("{}", state.orbit.toml());
        state.status = "camera printed to stdout as a [camera] block".into();
    }
    if shot {
        state.screenshot_requested = true;
    }
}

/// Where world point `p` lands in `rect` (None behind the camera).
pub fn project(view_proj: &Mat4, rect: Rect, p: Vec3) -> Option<Pos2> {
    let c = *view_proj * p.extend(1.0);
    if c.w <= 1e-6 {
        return None;
    }
    let ndc = c.xy() / c.w;
    Some(pos2(
        rect.left() + (ndc.x * 0.5 + 0.5) * rect.width(),
        rect.top() + (0.5 - ndc.y * 0.5) * rect.height(),
    ))
}

/// Where each point or spot light's handle is (directional lights have none).
fn light_handles(state: &ViewerState, info: &ViewportInfo, rect: Rect) -> Vec<(usize, Pos2)> {
    state
        .scene
        .lights
        .iter()
        .enumerate()
        .filter(|(_, l)| l.kind != LightKind::Directional)
        .filter_map(|(i, l)| project(&info.view_proj, rect, l.position_ws).map(|at| (i, at)))
        .filter(|(_, at)| rect.expand(GIZMO_RADIUS).contains(*at))
        .collect()
}

/// Moves light `i` so that it projects to `to`, at the depth it had (the plane facing the
/// camera through it).
fn move_light(state: &mut ViewerState, info: &ViewportInfo, rect: Rect, i: usize, to: Pos2) {
    let light = &mut state.scene.lights[i];
    let c = info.view_proj * light.position_ws.extend(1.0);
    let ndc = Vec3::new(
        (to.x - rect.left()) / rect.width() * 2.0 - 1.0,
        1.0 - (to.y - rect.top()) / rect.height() * 2.0,
        c.z / c.w,
    );
    let w = info.view_proj.inverse() * ndc.extend(1.0);
    light.position_ws = w.xyz() / w.w;
    state.light = i;
    state.lights_changed();
}

/// The handles: a disc in the light's colour, outlined white when hovered, grabbed or chosen.
fn draw_handles(
    ui: &egui::Ui,
    state: &ViewerState,
    handles: &[(usize, Pos2)],
    pointer: Option<Pos2>,
) {
    let painter = ui.painter();
    for &(i, at) in handles {
        let c = state.scene.lights[i].color;
        let byte = |x: f32| (x.clamp(0.0, 1.0) * 255.0) as u8;
        let fill = Color32::from_rgb(byte(c.x), byte(c.y), byte(c.z));
        let hot = pointer.is_some_and(|p| (p - at).length() <= GIZMO_RADIUS + 3.0)
            || state.grab == Some(Grab::Light(i))
            || state.light == i;
        let stroke = if hot {
            Stroke::new(2.0, Color32::WHITE)
        } else {
            Stroke::new(1.0, Color32::BLACK)
        };
        painter.circle(at, GIZMO_RADIUS, fill, stroke);
    }
}

fn paint(ui: &egui::Ui, rect: Rect, state: &ViewerState, info: &ViewportInfo, split: bool) {
    let painter = ui.painter_at(rect);
    let full = Rect::from_min_max(pos2(0.0, 0.0), pos2(1.0, 1.0));
    match (split, info.images) {
        (false, [Some(a), _]) => {
            painter.image(a, rect, full, Color32::WHITE);
        }
        (true, [a, b]) => {
            let d = state.divider;
            let left = Rect::from_min_max(
                rect.min,
                pos2(rect.left() + rect.width() * d, rect.bottom()),
            );
            let right = Rect::from_min_max(pos2(left.right(), rect.top()), rect.max);
            if let Some(a) = a {
                painter.image(
                    a,
                    left,
                    Rect::from_min_max(pos2(0.0, 0.0), pos2(d, 1.0)),
                    Color32::WHITE,
                );
            }
            if let Some(b) = b {
                painter.image(
                    b,
                    right,
                    Rect::from_min_max(pos2(d, 0.0), pos2(1.0, 1.0)),
                    Color32::WHITE,
                );
            }
            painter.line_segment(
                [
                    pos2(left.right(), rect.top()),
                    pos2(left.right(), rect.bottom()),
                ],
                Stroke::new(2.0, Color32::WHITE),
            );
            for (k, label) in info.labels.iter().enumerate() {
                if let Some(text) = label {
                    let at = if k == 0 {
                        pos2(left.left() + 8.0, rect.top() + 8.0)
                    } else {
                        pos2(right.left() + 8.0, rect.top() + 8.0)
                    };
                    let galley = painter.layout_no_wrap(
                        text.clone(),
                        egui::FontId::proportional(14.0),
                        Color32::WHITE,
                    );
                    let bg =
                        Rect::from_min_size(at - vec2(4.0, 2.0), galley.size() + vec2(8.0, 4.0));
                    painter.rect_filled(bg, 3.0, Color32::from_black_alpha(170));
                    painter.galley(at, galley, Color32::WHITE);
                }
            }
        }
        _ => {}
    }
}
