//! The taxonomy on screen: the truth's zones for the chosen light (left of the divider), the
//! zones the technique's own visibility falls into (right), and a legend that counts both and
//! says how many of the truth's pixels of each zone the technique puts there too.

use anyhow::Result;
use egui::{Color32, RichText, Ui};
use penumbra_eval::Session;
use penumbra_eval::taxonomy::{
    Zone, ZoneCounts, ZoneGeometry, agreement, area_truth, classify, counts, zone_image,
};
use penumbra_render::FrameOutput;

/// One light's taxonomy of the view, truth and technique, at the view's size.
pub struct TaxonomyResult {
    /// The light classified (the one asked for, clamped to the scene's lights).
    pub light: usize,
    /// The truth's zones as colours (RGBA8, row-major, top row first, the view's size).
    pub truth_rgba: Vec<u8>,
    /// The zones of the technique's own visibility, in the same layout.
    pub technique_rgba: Vec<u8>,
    /// Pixels per zone in the truth.
    pub truth: ZoneCounts,
    /// Pixels per zone in the technique's classification.
    pub technique: ZoneCounts,
    /// Per zone: the truth's pixels, and of those, the ones the technique classes the same.
    pub agreement: Vec<(Zone, usize, usize)>,
}

/// The zones of `frame` (a run of the session's view) for `light`, truth and technique. The
/// geometry is traced once per session and kept in `geometry`.
pub fn taxonomy_of(
    session: &mut Session,
    geometry: &mut Option<ZoneGeometry>,
    frame: &FrameOutput,
    light: usize,
) -> Result<TaxonomyResult> {
    let g = match geometry {
        Some(g) => g,
        None => geometry.insert(ZoneGeometry::of_session(session)),
    };
    let lights = session.scene.lights.len();
    let light = light.min(lights.saturating_sub(1));
    let truth = area_truth(session, g, light)?;
    let technique = classify(g, &frame.visibility, lights, light);
    Ok(TaxonomyResult {
        light,
        truth_rgba: zone_image(&truth),
        technique_rgba: zone_image(&technique),
        truth: counts(&truth),
        technique: counts(&technique),
        agreement: agreement(&truth, &technique),
    })
}

/// The legend: each zone's colour, its pixels in the truth and in the technique, and the share
/// of the truth's that the technique models as that zone.
pub fn legend(ui: &mut Ui, t: &TaxonomyResult) {
    egui::Grid::new("taxonomy legend")
        .num_columns(4)
        .striped(true)
        .show(ui, |ui| {
            ui.label(RichText::new("zone").strong());
            ui.label(RichText::new("truth").strong())
                .on_hover_text("pixels the truth puts in the zone");
            ui.label(RichText::new("tech.").strong())
                .on_hover_text("pixels the technique's visibility puts in it");
            ui.label(RichText::new("same").strong())
                .on_hover_text("of the truth's pixels, the share the technique puts there too");
            ui.end_row();
            for &(zone, truth_px, same) in &t.agreement {
                if zone == Zone::NoSurface {
                    continue;
                }
                let [r, g, b, _] = zone.color();
                ui.horizontal(|ui| {
                    let (rect, _) =
                        ui.allocate_exact_size(egui::vec2(12.0, 12.0), egui::Sense::hover());
                    ui.painter()
                        .rect_filled(rect, 2.0, Color32::from_rgb(r, g, b));
                    ui.label(zone.label());
                });
                ui.monospace(truth_px.to_string());
                ui.monospace(t.technique.get(zone).to_string());
                if truth_px > 0 {
                    ui.monospace(format!("{:.0}%", 100.0 * same as f64 / truth_px as f64));
                } else {
                    ui.monospace("-");
                }
                ui.end_row();
            }
        });
}
