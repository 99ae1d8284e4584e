//! The side panel: technique and parameters (from the same declarations `--set` reads), the
//! split screen, debug views, the lights, the truth and its scores, and the timings.

use std::collections::VecDeque;

use egui::{Color32, RichText, Ui};
use penumbra_metrics::score::{VisibilityScore, mean_over_lights};
use penumbra_render::params::ParamKind;
use penumbra_render::{ParamSpec, ParamValue, Params, REGISTRY, StageTime};
use penumbra_scene::LightKind;

use crate::state::{Layer, Overlay, Side, ViewerState, ao_techniques, next_revision};
use crate::taxonomy_view::legend;
use crate::truth::{Scored, TruthWorker, references_needed};

/// How many frames the frame-time graph keeps.
pub const HISTORY: usize = 240;

/// The timings the panel shows: the CPU time of recent frames (for the graph) and the GPU
/// time of each stage of each side's last frame.
#[derive(Default)]
pub(crate) struct Timings {
    /// CPU time of the last frames (ms), oldest first.
    pub cpu_ms: VecDeque<f32>,
    /// The last timed frame's stages, per side.
    pub stages: [Vec<StageTime>; 2],
}

impl Timings {
    /// Records a frame's CPU time (ms), dropping the oldest beyond [`HISTORY`] frames.
    pub(crate) fn push(&mut self, ms: f32) {
        if self.cpu_ms.len() == HISTORY {
            self.cpu_ms.pop_front();
        }
        self.cpu_ms.push_back(ms);
    }
}

/// Where the truth stands.
pub(crate) enum TruthView<'a> {
    /// "Compare with ray-traced truth" is off.
    Off,
    /// Tracing: the fraction done.
    Tracing(f32),
    /// The worker failed: its message.
    Failed(&'a str),
    /// Scores of side A and B where they are current.
    Ready([Option<&'a Scored>; 2]),
}

impl<'a> TruthView<'a> {
    /// Where the truth stands, from the viewer's state, its worker and which sides' answers
    /// are current (an answer to an older revision is not shown as this one's).
    pub(crate) fn of(
        state: &ViewerState,
        truth: Option<&TruthWorker>,
        scored: &'a [Option<Scored>; 2],
        current: [bool; 2],
        error: Option<&'a str>,
    ) -> TruthView<'a> {
        if !state.compare {
            return TruthView::Off;
        }
        if let Some(e) = error {
            return TruthView::Failed(e);
        }
        if current[0] {
            let pick = |k: usize| scored[k].as_ref().filter(|_| current[k]);
            return TruthView::Ready([pick(0), pick(1)]);
        }
        let Some(w) = truth else {
            return TruthView::Tracing(0.0);
        };
        let taxonomy = state.overlay == Overlay::Taxonomy;
        let passes = references_needed(state.a.technique, &state.a.params, taxonomy);
        let rows = (w.key.size.1 as u64 * passes).max(1);
        TruthView::Tracing((w.rows() as f32 / rows as f32).min(0.99))
    }
}

/// What the panel shows besides the state it edits.
pub(crate) struct PanelInfo<'a> {
    /// The GPU adapter's name, under the heading.
    pub(crate) adapter: &'a str,
    /// Where the truth stands, for the comparison's section.
    pub(crate) truth: TruthView<'a>,
    /// The frame times and stage times.
    pub(crate) timings: &'a Timings,
}

/// Draws the side panel into `ui` and applies its widgets' changes to `state` (each bumping
/// the revision it concerns).
pub(crate) fn panel(ui: &mut Ui, state: &mut ViewerState, info: &PanelInfo) {
    ui.heading("penumbra view");
    ui.label(
        RichText::new(format!("{} · {}", state.scene.name, info.adapter))
            .small()
            .weak(),
    );
    ui.separator();
    side_ui(ui, "A", &mut state.a);
    ui.separator();
    truth_ui(ui, state, &info.truth);
    ui.separator();
    let mut split = state.b.is_some();
    if ui
        .checkbox(&mut split, "A/B split (drag the divider)")
        .changed()
    {
        state.set_split(split);
    }
    if let Some(b) = &mut state.b {
        egui::CollapsingHeader::new(format!("Side B: {}", b.technique.name))
            .default_open(false)
            .show(ui, |ui| side_ui(ui, "B", b));
    }
    ui.separator();
    debug_ui(ui, state);
    ui.separator();
    egui::CollapsingHeader::new("Lights")
        .default_open(false)
        .show(ui, |ui| lights_ui(ui, state));
    egui::CollapsingHeader::new("Objects")
        .default_open(false)
        .show(ui, |ui| objects_ui(ui, state));
    ui.separator();
    timings_ui(ui, info.timings);
    ui.separator();
    ui.horizontal(|ui| {
        if ui.button("Screenshot (F12)").clicked() {
            state.screenshot_requested = true;
        }
        if ui.button("Print camera (P)").clicked() {
            println!("{}", state.orbit.toml());
        }
    });
    if !state.status.is_empty() {
        ui.label(RichText::new(&state.status).small());
    }
}

fn side_ui(ui: &mut Ui, id: &str, side: &mut Side) {
    let mut chosen = side.technique.name;
    egui::ComboBox::from_id_salt(("technique", id))
        .selected_text(chosen)
        .width(200.0)
        .show_ui(ui, |ui| {
            for t in REGISTRY {
                ui.selectable_value(&mut chosen, t.name, format!("{} ({})", t.name, t.kind()))
                    .on_hover_text(t.description);
            }
        });
    if let Some(t) = REGISTRY.iter().find(|t| t.name == chosen) {
        side.set_technique(t);
    }
    ui.label(RichText::new(side.technique.description).small().weak());
    params_ui(ui, id, side);
    if !side.technique.reference.is_ambient() {
        let mut ao = side.ao.as_ref().map(|(t, _)| t.name);
        egui::ComboBox::from_id_salt(("ao", id))
            .selected_text(ao.unwrap_or("no AO technique"))
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut ao, None, "no AO technique");
                for t in ao_techniques() {
                    ui.selectable_value(&mut ao, Some(t.name), t.name);
                }
            });
        side.set_ao(ao.and_then(|n| ao_techniques().find(|t| t.name == n)));
        let ao_id = format!("{id} ao");
        if let Some((t, p)) = &mut side.ao {
            let specs = t.params;
            let changed = egui::CollapsingHeader::new(format!("{} parameters", t.name))
                .id_salt(&ao_id)
                .show(ui, |ui| params_grid(ui, &ao_id, specs, p))
                .body_returned
                .unwrap_or(false);
            if changed {
                side.revision = next_revision();
            }
        }
    }
}

/// A widget per declared parameter, with its range; `debug` is the debug-view drop-down's.
fn params_ui(ui: &mut Ui, id: &str, side: &mut Side) {
    if params_grid(ui, id, side.technique.params, &mut side.params) {
        side.revision = next_revision();
    }
    if ui.button("Reset parameters").clicked() {
        side.reset();
    }
}

/// The widgets of `specs` over `params`; whether a value changed.
fn params_grid(ui: &mut Ui, id: &str, specs: &[ParamSpec], params: &mut Params) -> bool {
    let mut changed = false;
    egui::Grid::new(("params", id))
        .num_columns(2)
        .show(ui, |ui| {
            for spec in specs {
                if spec.name == "debug" {
                    continue;
                }
                ui.label(spec.name).on_hover_text(format!(
                    "{} (default {}, range {})",
                    spec.help,
                    spec.default,
                    spec.domain()
                ));
                let current = params.0.get(spec.name).cloned();
                let new = match (spec.kind, current) {
                    (ParamKind::Float { min, max }, Some(ParamValue::Float(mut x))) => {
                        let log = min > 0.0 && max / min > 100.0;
                        ui.add(egui::Slider::new(&mut x, min..=max).logarithmic(log));
                        ParamValue::Float(x)
                    }
                    (ParamKind::Int { min, max }, Some(ParamValue::Int(mut x))) => {
                        let log = min > 0 && max / min.max(1) > 100;
                        ui.add(egui::Slider::new(&mut x, min..=max).logarithmic(log));
                        ParamValue::Int(x)
                    }
                    (ParamKind::Choice(options), Some(ParamValue::Choice(mut c))) => {
                        if options == ["off", "on"] || options == ["on", "off"] {
                            let mut on = c == "on";
                            ui.checkbox(&mut on, "");
                            c = if on { "on" } else { "off" }.to_string();
                        } else {
                            egui::ComboBox::from_id_salt((spec.name, id))
                                .selected_text(c.clone())
                                .show_ui(ui, |ui| {
                                    for o in options {
                                        ui.selectable_value(&mut c, o.to_string(), *o);
                                    }
                                });
                        }
                        ParamValue::Choice(c)
                    }
                    _ => continue,
                };
                if params.0.get(spec.name) != Some(&new) {
                    params.0.insert(spec.name.to_string(), new);
                    changed = true;
                }
                ui.end_row();
            }
        });
    changed
}

fn debug_ui(ui: &mut Ui, state: &mut ViewerState) {
    let choices = state.a.debug_choices();
    let current_debug = match state.a.params.0.get("debug") {
        Some(ParamValue::Choice(c)) => c.clone(),
        _ => String::new(),
    };
    let text = match state.layer {
        Layer::Lit if choices.first().is_some_and(|c| *c != current_debug) => current_debug.clone(),
        Layer::Lit => "lit image".to_string(),
        Layer::Visibility(l) => format!("visibility layer, light {l}"),
        Layer::Ambient => "ambient layer".to_string(),
    };
    let mut pick: Option<(Layer, Option<&str>)> = None;
    egui::ComboBox::from_label("Debug view")
        .selected_text(text)
        .show_ui(ui, |ui| {
            if ui.selectable_label(false, "lit image").clicked() {
                pick = Some((Layer::Lit, choices.first().copied()));
            }
            for c in choices.iter().skip(1) {
                if ui.selectable_label(current_debug == *c, *c).clicked() {
                    pick = Some((Layer::Lit, Some(c)));
                }
            }
            for l in 0..state.scene.lights.len() {
                if ui
                    .selectable_label(false, format!("visibility layer, light {l}"))
                    .clicked()
                {
                    pick = Some((Layer::Visibility(l), choices.first().copied()));
                }
            }
            if ui.selectable_label(false, "ambient layer").clicked() {
                pick = Some((Layer::Ambient, choices.first().copied()));
            }
        });
    if let Some((layer, debug)) = pick {
        state.layer = layer;
        if let Some(d) = debug {
            state
                .a
                .set_value("debug", ParamValue::Choice(d.to_string()));
            // Side B shows the same debug view where its technique has it.
            if let Some(b) = &mut state.b
                && b.debug_choices().contains(&d)
            {
                b.set_value("debug", ParamValue::Choice(d.to_string()));
            }
        }
    }
}

/// Moves one object between frames (its offset from where the scene put it). The truth is
/// the scene as loaded: the error shown is against that.
fn objects_ui(ui: &mut Ui, state: &mut ViewerState) {
    let n = state.scene.objects.len();
    if n == 0 {
        return;
    }
    state.object = state.object.min(n - 1);
    egui::ComboBox::from_label("object")
        .selected_text(state.scene.objects[state.object].name.clone())
        .show_ui(ui, |ui| {
            for i in 0..n {
                let name = state.scene.objects[i].name.clone();
                ui.selectable_value(&mut state.object, i, name);
            }
        });
    let mut changed = false;
    ui.horizontal(|ui| {
        ui.label("offset");
        for c in 0..3 {
            let v = &mut state.object_offsets[state.object][c];
            changed |= ui.add(egui::DragValue::new(v).speed(0.02)).changed();
        }
    });
    ui.label(
        RichText::new("the truth stays the scene as loaded")
            .small()
            .weak(),
    );
    if changed {
        state.objects_revision += 1;
    }
}

fn lights_ui(ui: &mut Ui, state: &mut ViewerState) {
    let n = state.scene.lights.len();
    if n == 0 {
        ui.label("the scene has no lights");
        return;
    }
    state.light = state.light.min(n - 1);
    ui.horizontal(|ui| {
        for i in 0..n {
            ui.selectable_value(&mut state.light, i, format!("light {i}"));
        }
    });
    let before = state.scene.lights[state.light].clone();
    let l = &mut state.scene.lights[state.light];
    ui.label(format!(
        "{} light (drag its handle in the view)",
        l.kind.name()
    ));
    egui::Grid::new("light").num_columns(2).show(ui, |ui| {
        if l.kind != LightKind::Directional {
            ui.label("position");
            ui.horizontal(|ui| {
                for c in 0..3 {
                    ui.add(egui::DragValue::new(&mut l.position_ws[c]).speed(0.05));
                }
            });
            ui.end_row();
            ui.label("radius");
            ui.add(egui::Slider::new(&mut l.radius, 0.0..=2.0));
            ui.end_row();
        }
        if l.kind != LightKind::Point {
            ui.label("direction");
            ui.horizontal(|ui| {
                for c in 0..3 {
                    ui.add(egui::DragValue::new(&mut l.direction_ws[c]).speed(0.01));
                }
            });
            ui.end_row();
        }
        if l.kind == LightKind::Directional {
            ui.label("angular radius°");
            ui.add(egui::Slider::new(&mut l.angular_radius_deg, 0.0..=10.0));
            ui.end_row();
        }
        ui.label("intensity");
        ui.add(egui::Slider::new(&mut l.intensity, 0.0..=20.0));
        ui.end_row();
        ui.label("colour");
        let mut rgb = l.color.to_array();
        ui.color_edit_button_rgb(&mut rgb);
        l.color = rgb.into();
        ui.end_row();
    });
    // Normalised only when edited: a scene's own direction is left exactly as it was read.
    if l.kind != LightKind::Point && l.direction_ws != before.direction_ws {
        l.direction_ws = l.direction_ws.normalize_or(before.direction_ws);
    }
    let changed = {
        let a = &state.scene.lights[state.light];
        a.position_ws != before.position_ws
            || a.direction_ws != before.direction_ws
            || a.radius != before.radius
            || a.angular_radius_deg != before.angular_radius_deg
            || a.intensity != before.intensity
            || a.color != before.color
    };
    if changed {
        state.lights_changed();
    }
}

fn truth_ui(ui: &mut Ui, state: &mut ViewerState, truth: &TruthView) {
    ui.checkbox(&mut state.compare, "Compare with ray-traced truth");
    if !state.compare {
        return;
    }
    ui.horizontal(|ui| {
        ui.radio_value(&mut state.overlay, Overlay::None, "image");
        ui.radio_value(&mut state.overlay, Overlay::Error, "error heat map");
        ui.radio_value(&mut state.overlay, Overlay::Taxonomy, "taxonomy");
    });
    match truth {
        TruthView::Off => {}
        TruthView::Tracing(f) => {
            ui.add(
                egui::ProgressBar::new(*f)
                    .show_percentage()
                    .text("tracing the truth"),
            );
        }
        TruthView::Failed(e) => {
            ui.colored_label(Color32::LIGHT_RED, *e);
        }
        TruthView::Ready(sides) => {
            for (k, s) in sides.iter().enumerate() {
                if let Some(s) = s {
                    scores_ui(ui, if k == 0 { "A" } else { "B" }, s);
                }
            }
            if state.overlay == Overlay::Error {
                ui.label(
                    RichText::new("magenta: false shadow · cyan: false light (AO: signed error)")
                        .small(),
                );
            }
            if state.overlay == Overlay::Taxonomy {
                taxonomy_ui(ui, state, sides[0]);
            }
        }
    }
}

fn scores_ui(ui: &mut Ui, side: &str, s: &Scored) {
    let lights = s.scores.len();
    let of = if lights > 1 {
        format!(" (mean of {lights} lights, as compare's summary)")
    } else {
        String::new()
    };
    ui.label(
        RichText::new(format!(
            "{side}: {} vs {}{of}",
            s.technique,
            s.reference.name()
        ))
        .strong(),
    );
    egui::Grid::new(("scores", side))
        .num_columns(2)
        .show(ui, |ui| {
            let mean = |f: fn(&VisibilityScore) -> f64| mean_over_lights(&s.scores, f);
            let opt_mean = |f: fn(&VisibilityScore) -> Option<f64>| {
                let v: Vec<f64> = s.scores.iter().filter_map(f).collect();
                (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
            };
            let rows: [(&str, Option<f64>); 7] = [
                ("wrong_pct", Some(mean(|v| v.wrong_pct))),
                ("false_shadow_pct", Some(mean(|v| v.false_shadow_pct))),
                ("false_light_pct", Some(mean(|v| v.false_light_pct))),
                ("mae", Some(mean(|v| v.mae))),
                ("penumbra mae", opt_mean(|v| v.penumbra_mae)),
                ("inner penumbra mae", opt_mean(|v| v.inner_penumbra_mae)),
                ("outer penumbra mae", opt_mean(|v| v.outer_penumbra_mae)),
            ];
            for (name, v) in rows {
                if let Some(v) = v {
                    ui.label(name);
                    ui.monospace(format!("{v:.3}"));
                    ui.end_row();
                }
            }
        });
}

fn taxonomy_ui(ui: &mut Ui, state: &mut ViewerState, a: Option<&Scored>) {
    let n = state.scene.lights.len();
    if n > 1 {
        ui.horizontal(|ui| {
            ui.label("light");
            for i in 0..n {
                ui.selectable_value(&mut state.light, i, i.to_string());
            }
        });
    }
    ui.label(RichText::new("left: what the truth says · right: what the technique models").small());
    let Some(t) = a.and_then(|s| s.taxonomy.as_ref()) else {
        return;
    };
    legend(ui, t);
}

fn timings_ui(ui: &mut Ui, t: &Timings) {
    let last = t.cpu_ms.back().copied().unwrap_or(0.0);
    ui.label(format!("CPU frame {last:.1} ms"));
    for (k, stages) in t.stages.iter().enumerate() {
        if stages.is_empty() {
            continue;
        }
        egui::Grid::new(("stages", k))
            .num_columns(2)
            .show(ui, |ui| {
                for s in stages {
                    ui.label(format!("{} {}", if k == 0 { "A" } else { "B" }, s.name));
                    ui.monospace(s.gpu_ms.map_or("-".into(), |g| format!("{g:.2} ms GPU")));
                    ui.end_row();
                }
            });
    }
    frame_graph(ui, &t.cpu_ms);
}

/// The last frames' CPU times as a line, scaled to the largest.
fn frame_graph(ui: &mut Ui, ms: &VecDeque<f32>) {
    let (rect, _) =
        ui.allocate_exact_size(egui::vec2(ui.available_width(), 60.0), egui::Sense::hover());
    let p = ui.painter_at(rect);
    p.rect_filled(rect, 2.0, Color32::from_gray(30));
    let top = ms.iter().copied().fold(1.0f32, f32::max);
    let pts: Vec<egui::Pos2> = ms
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            egui::pos2(
                rect.left() + rect.width() * i as f32 / (HISTORY - 1) as f32,
                rect.bottom() - rect.height() * (v / top),
            )
        })
        .collect();
    p.add(egui::Shape::line(
        pts,
        egui::Stroke::new(1.5, Color32::LIGHT_GREEN),
    ));
    p.text(
        rect.left_top() + egui::vec2(4.0, 2.0),
        egui::Align2::LEFT_TOP,
        format!("{top:.0} ms"),
        egui::FontId::monospace(10.0),
        Color32::GRAY,
    );
}
