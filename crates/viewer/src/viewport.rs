//! The 3D part of the window: the view's image (or the two sides of the split, or the truth's
//! pictures), the mouse and keyboard camera, the split's divider and the light gizmos. All
//! input arrives through egui (the window's events converted by egui-winit), so a test drives
//! it with the same synthetic events.

use egui::{Color32, Pos2, Rect, Sense, Stroke, Vec2, pos2, vec2};
use glam::{Mat4, Vec3, Vec4Swizzles};
use penumbra_scene::LightKind;

use crate::state::ViewerState;

/// Points per line for wheels that report lines (egui's own convention is 50 points per
/// line for scroll areas; the same feel here).
const POINTS_PER_LINE: f32 = 50.0;
/// Half the width of the divider's grab zone (points).
const DIVIDER_GRAB: f32 = 6.0;
/// The light gizmo's radius (points).
pub const GIZMO_RADIUS: f32 = 7.0;

/// What the viewport needs besides the state: its textures and the camera's matrices.
pub struct ViewportInfo {
    /// The texture of each side's picture (lit image, layer, heat map or taxonomy).
    pub images: [Option<egui::TextureId>; 2],
    /// World to clip space of the current camera at the viewport's aspect.
    pub view_proj: Mat4,
    /// Fly speed (world units per second).
    pub fly_speed: f32,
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
pub fn viewport(ui: &mut egui::Ui, rect: Rect, state: &mut ViewerState, info: &ViewportInfo) {
    let resp = ui.interact(
        rect,
        ui.scope_id().with("viewport"),
        Sense::click_and_drag(),
    );
    let split = info.split;
    let divider_x = rect.left() + rect.width() * state.divider;
    if split {
        let grab = Rect::from_x_y_ranges(
            divider_x - DIVIDER_GRAB..=divider_x + DIVIDER_GRAB,
            rect.y_range(),
        );
        let d = ui.interact(grab, ui.scope_id().with("divider"), Sense::drag());
        if d.dragged() {
            let x = d.interact_pointer_pos().map_or(divider_x, |p| p.x);
            state.divider = ((x - rect.left()) / rect.width()).clamp(0.02, 0.98);
        }
        if d.hovered() || d.dragged() {
            ui.ctx().set_cursor_icon(egui::CursorIcon::ResizeHorizontal);
        }
    }
    let gizmo_dragged = gizmo(ui, rect, state, info);
    if !gizmo_dragged {
        camera_input(ui, &resp, rect, state, info);
    }
    paint(ui, rect, state, info, split);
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

/// The lights' handles: a disc at each point or spot light; dragging one moves the light in
/// the plane facing the camera at its depth. Returns whether a handle is being dragged.
fn gizmo(ui: &mut egui::Ui, rect: Rect, state: &mut ViewerState, info: &ViewportInfo) -> bool {
    let mut dragged = false;
    let inv = info.view_proj.inverse();
    for (i, light) in state.scene.lights.iter_mut().enumerate() {
        if light.kind == LightKind::Directional {
            continue;
        }
        let Some(at) = project(&info.view_proj, rect, light.position_ws) else {
            continue;
        };
        let handle = Rect::from_center_size(at, Vec2::splat(2.0 * GIZMO_RADIUS + 4.0));
        let r = ui.interact(handle, ui.scope_id().with(("light", i)), Sense::drag());
        if r.dragged() && r.drag_delta() != Vec2::ZERO {
            let c = info.view_proj * light.position_ws.extend(1.0);
            let to = at + r.drag_delta();
            let ndc = Vec3::new(
                (to.x - rect.left()) / rect.width() * 2.0 - 1.0,
                1.0 - (to.y - rect.top()) / rect.height() * 2.0,
                c.z / c.w,
            );
            let w = inv * ndc.extend(1.0);
            light.position_ws = w.xyz() / w.w;
            state.light = i;
            state.lights_revision += 1;
        }
        dragged |= r.dragged();
        let fill = Color32::from_rgb(
            (light.color.x.clamp(0.0, 1.0) * 255.0) as u8,
            (light.color.y.clamp(0.0, 1.0) * 255.0) as u8,
            (light.color.z.clamp(0.0, 1.0) * 255.0) as u8,
        );
        let stroke = if r.hovered() || r.dragged() || state.light == i {
            Stroke::new(2.0, Color32::WHITE)
        } else {
            Stroke::new(1.0, Color32::BLACK)
        };
        ui.painter().circle(at, GIZMO_RADIUS, fill, stroke);
    }
    dragged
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
