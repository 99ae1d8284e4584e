//! The report's page: one section per scene (references, scores table, what each technique
//! teaches, every technique's image and heat map), sortable tables, inline SVG plots; it opens
//! offline.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use penumbra_metrics::score::{
    FALSE_LIGHT_RGB, FALSE_SHADOW_RGB, VisibilityScore, mean_over_lights,
};
use penumbra_render::{Reference, Scored, ViewSection};

use super::fmt::{esc, num, params_text};
use super::svg::{scatter_svg, tune_svg};
use super::{RunSummary, SceneReport};

fn opt(x: Option<f64>, d: usize) -> (String, String) {
    match x {
        Some(v) => (num(v, d), v.to_string()),
        None => ("–".into(), "".into()),
    }
}

const STYLE: &str = r#"
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1400px; color: #222; background: #fafafa; }
h1 { margin-bottom: 0.2em; } h2 { margin-top: 2em; border-bottom: 2px solid #ccc; }
.meta { color: #666; font-size: 0.9em; }
.row { display: flex; flex-wrap: wrap; gap: 1em; align-items: flex-start; margin: 1em 0; }
figure { margin: 0; } figure img { width: 420px; max-width: 100%; image-rendering: pixelated; border: 1px solid #bbb; }
figcaption { font-size: 0.85em; color: #444; }
table { border-collapse: collapse; font-size: 0.9em; margin: 1em 0; }
th, td { border: 1px solid #ccc; padding: 0.3em 0.6em; text-align: right; }
th { background: #eee; cursor: pointer; user-select: none; } th:hover { background: #ddd; }
td.name, th.name { text-align: left; }
.numbers td { text-align: left; border: none; padding: 0.1em 0.6em; }
.key span { display: inline-block; width: 1em; height: 1em; vertical-align: middle; margin: 0 0.3em; }
"#;

const SORT_JS: &str = r#"
document.querySelectorAll('table.sortable').forEach(function (table) {
  table.querySelectorAll('th').forEach(function (th, col) {
    th.addEventListener('click', function () {
      var body = table.tBodies[0];
      var rows = Array.prototype.slice.call(body.rows);
      var asc = th.dataset.asc !== '1';
      th.dataset.asc = asc ? '1' : '0';
      rows.sort(function (a, b) {
        var x = a.cells[col].dataset.v || a.cells[col].textContent;
        var y = b.cells[col].dataset.v || b.cells[col].textContent;
        var fx = parseFloat(x), fy = parseFloat(y);
        var c = (!isNaN(fx) && !isNaN(fy)) ? fx - fy : x.localeCompare(y);
        return asc ? c : -c;
      });
      rows.forEach(function (r) { body.appendChild(r); });
    });
  });
});
"#;

/// "light 0" or "ambient" for score `i` of a run.
fn layer_label(run: &RunSummary, i: usize) -> String {
    if run.info.reference.is_ambient() {
        "ambient".into()
    } else {
        i.to_string()
    }
}

fn reference_label(run: &RunSummary) -> &'static str {
    match (run.info.reference_for(&run.params), run.info.scored) {
        (_, Scored::PlaneReceivers) => "hard, planes only",
        (r, _) => r.name(),
    }
}

fn header(r: &SceneReport, html: &mut String) {
    let c = &r.json;
    let traced: Vec<String> = c
        .references
        .iter()
        .map(|t| {
            format!(
                "{} {:.1} Mrays in {:.0} ms",
                t.reference,
                t.rays as f64 * 1e-6,
                t.ms
            )
        })
        .collect();
    let _ = write!(
        html,
        "<h2 id=\"{d}\">Scene <code>{n}</code></h2><p class=\"meta\">{w}×{h}, {l} light(s), {t} triangles; \
         references: area {s} samples per light, ambient occlusion {aos} rays within {aor:.3} ({aof}); traced: {tr}</p>",
        d = esc(&r.dir),
        n = esc(&c.scene),
        w = c.width,
        h = c.height,
        l = c.lights,
        t = r.triangles,
        s = c.samples,
        aos = c.ao.samples,
        aor = c.ao.radius,
        aof = c.ao.falloff,
        tr = esc(&traced.join(", ")),
    );
    let _ = write!(html, "<div class=\"row\">");
    for (file, caption) in [
        (
            "hard",
            "Ray-traced reference, hard (one ray to each light's centre)".to_string(),
        ),
        (
            "area",
            format!(
                "Ray-traced reference, area light ({} stratified samples)",
                c.samples
            ),
        ),
        (
            "ao",
            "Ray-traced ambient occlusion (obscurance), lighting the ambient term".to_string(),
        ),
    ] {
        let _ = write!(
            html,
            "<figure><img src=\"{d}/reference_{file}.png\" alt=\"{file} reference\"><figcaption>{}</figcaption></figure>",
            esc(&caption),
            d = esc(&r.dir)
        );
    }
    let _ = write!(
        html,
        "<figure>{}<figcaption>Quality against cost, one dot per shadow technique and light (AO techniques: their own section)</figcaption></figure></div>",
        scatter_svg(
            &r.runs
                .iter()
                .filter(|run| !run.info.reference.is_ambient())
                .collect::<Vec<_>>(),
            "error: mean |V − V_ref|"
        )
    );
}

fn scores_table(r: &SceneReport, html: &mut String) {
    html.push_str(
        "<table class=\"sortable\"><thead><tr><th class=\"name\">technique</th><th class=\"name\">kind</th><th>light</th><th title=\"scored pixels whose shading normal faces the light and whose facet does not: the truth is the facet's own shadow there\">terminator px</th><th>wrong %</th><th>false shadow %</th><th>false light %</th><th>MAE</th><th>penumbra MAE</th><th>inner</th><th>outer</th><th>umbra lit %</th><th>FLIP</th><th>wall ms</th><th>GPU ms</th></tr></thead><tbody>",
    );
    for run in &r.runs {
        for (l, s) in run.scores.iter().enumerate() {
            let (pm, pmv) = opt(s.penumbra_mae, 4);
            let (mut im, imv) = opt(s.inner_penumbra_mae, 4);
            if run.info.zone_note.is_some() && s.inner_penumbra_mae.is_some() {
                im.push_str(" †");
            }
            let (om, omv) = opt(s.outer_penumbra_mae, 4);
            let (ul, ulv) = opt(s.umbra_false_light_pct, 2);
            let (g, gv) = opt(run.gpu_ms, 2);
            let band = if run.info.reference.is_ambient() {
                String::new()
            } else {
                r.json
                    .terminator_px
                    .get(l)
                    .map_or(String::new(), |n| n.to_string())
            };
            let _ = write!(
                html,
                "<tr><td class=\"name\">{}</td><td class=\"name\">{} (vs {})</td><td>{}</td><td>{band}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td data-v=\"{pmv}\">{pm}</td><td data-v=\"{imv}\">{im}</td><td data-v=\"{omv}\">{om}</td><td data-v=\"{ulv}\">{ul}</td><td>{}</td><td>{}</td><td data-v=\"{gv}\">{g}</td></tr>",
                esc(run.info.name),
                run.info.reference_for(&run.params).kind(),
                reference_label(run),
                layer_label(run, l),
                num(s.wrong_pct, 2),
                num(s.false_shadow_pct, 2),
                num(s.false_light_pct, 2),
                num(s.mae, 4),
                num(run.flip_mean, 4),
                num(run.wall_ms, 1),
            );
        }
    }
    html.push_str("</tbody></table>");
    let mut noted: Vec<&str> = Vec::new();
    for run in &r.runs {
        if let Some(note) = run.info.zone_note
            && !noted.contains(&run.info.name)
        {
            noted.push(run.info.name);
            let _ = write!(
                html,
                "<p class=\"meta\">† <code>{}</code>: {}</p>",
                esc(run.info.name),
                esc(note)
            );
        }
    }
}

fn tunes(r: &SceneReport, html: &mut String) {
    for t in &r.tunes {
        let _ = write!(
            html,
            "<h3>Bias tuning: <code>{}</code></h3><p class=\"meta\">`penumbra tune` searched {} combinations of bias × slope_bias × normal_offset for the lowest wrong % against the hard reference: \
             best <code>bias={} slope_bias={} normal_offset={}</code> at {} % on this scene. The shipped defaults are not this scene's best: they come from one `tune` over the whole tuning set at once ({}), the lowest mean wrong %. Each curve varies one parameter with the other two at their best (green).</p><div class=\"row\">{}</div>",
            esc(t.technique),
            t.grid.len(),
            t.best[0],
            t.best[1],
            t.best[2],
            num(t.best_wrong_pct, 3),
            esc(&crate::tune::TUNING_SET.join(", ")),
            tune_svg(t)
        );
    }
}

fn views(r: &SceneReport, html: &mut String) {
    let avg =
        |s: &[VisibilityScore], f: fn(&VisibilityScore) -> f64| num(mean_over_lights(s, f), 2);
    for (section, title, folder, image) in [
        (
            ViewSection::Artifact,
            "Artifacts on purpose: a cure removed",
            "artifacts",
            "heatmap.png",
        ),
        (
            ViewSection::Inside,
            "Seen from inside",
            "views",
            "image.png",
        ),
    ] {
        let these: Vec<_> = r
            .views
            .iter()
            .filter(|v| v.view.section == section)
            .collect();
        if these.is_empty() {
            continue;
        }
        let _ = write!(html, "<h3>{title}</h3><div class=\"row\">");
        for v in these {
            let scores = &v.run.scores;
            let numbers = if section == ViewSection::Artifact {
                format!(
                    "<br>wrong {} % (false shadow {} %, false light {} %)",
                    avg(scores, |s| s.wrong_pct),
                    avg(scores, |s| s.false_shadow_pct),
                    avg(scores, |s| s.false_light_pct)
                )
            } else {
                String::new()
            };
            let scope = if v.run.info.scored == Scored::PlaneReceivers {
                " (defined on the plane receivers only: visibility 1 elsewhere)"
            } else {
                ""
            };
            let _ = write!(
                html,
                "<figure><img src=\"{d}/{folder}/{s}/{image}\" alt=\"{s}\"><figcaption><b>{s}</b> (<code>{t}</code>): {cap}{scope}<br><code>{p}</code>{numbers}</figcaption></figure>",
                d = esc(&r.dir),
                s = esc(v.view.slug),
                t = esc(v.run.info.name),
                cap = esc(v.view.caption),
                p = esc(&params_text(&v.run.params)),
            );
        }
        html.push_str("</div>");
    }
}

fn shimmer(r: &SceneReport, html: &mut String) {
    let Some((_, first)) = r.shimmer.first() else {
        return;
    };
    let _ = write!(
        html,
        "<h3>Shimmer</h3><p class=\"meta\">The camera moves and turns in small steps over {} frames. \
         flicker: surface pixels whose hard visibility flips between frames where the reference's does not, with the surface points held still \
         (only the maps follow the camera); screen flicker: the image moving too (adds pixels sliding over slightly misplaced edges).</p>\
         <table><thead><tr><th class=\"name\">technique</th><th class=\"name\">view</th><th>flicker %</th><th>screen flicker %</th></tr></thead><tbody>",
        first.frames
    );
    for (view, s) in &r.shimmer {
        let _ = write!(
            html,
            "<tr><td class=\"name\">{}</td><td class=\"name\" title=\"{}\">{}</td><td>{}</td><td>{}</td></tr>",
            esc(s.technique),
            esc(view.caption),
            esc(view.slug),
            num(s.flicker_pct, 4),
            num(s.screen_flicker_pct, 4)
        );
    }
    html.push_str("</tbody></table>");
}

fn technique_sections(r: &SceneReport, html: &mut String) {
    for run in r.runs.iter().filter(|run| !run.info.reference.is_ambient()) {
        let _ = write!(
            html,
            "<h3><code>{n}</code> <small>[{k}] {desc}</small></h3><div class=\"row\">\
             <figure><img src=\"{d}/{n}/image.png\" alt=\"{n}\"><figcaption>{n}: lit image</figcaption></figure>\
             <figure><img src=\"{d}/{n}/heatmap.png\" alt=\"{n} errors\"><figcaption>errors against the {rk} reference{scope}</figcaption></figure>\
             <table class=\"numbers\"><tbody><tr><td>parameters</td><td><code>{p}</code></td></tr>",
            n = esc(run.info.name),
            k = run.info.reference_for(&run.params).kind(),
            desc = esc(run.info.description),
            d = esc(&r.dir),
            rk = run.info.reference_for(&run.params).name(),
            p = esc(&params_text(&run.params)),
            scope = if run.info.scored == Scored::PlaneReceivers {
                " (scored on plane receivers only)"
            } else {
                ""
            },
        );
        for (l, s) in run.scores.iter().enumerate() {
            let layer = if run.info.reference == Reference::Ao {
                "ambient".to_string()
            } else {
                format!("light {l}")
            };
            let _ = write!(
                html,
                "<tr><td>{layer}</td><td>wrong {} % (false shadow {} %, false light {} %), MAE {}, penumbra MAE {}</td></tr>",
                num(s.wrong_pct, 2),
                num(s.false_shadow_pct, 2),
                num(s.false_light_pct, 2),
                num(s.mae, 4),
                opt(s.penumbra_mae, 4).0
            );
        }
        let _ = write!(
            html,
            "<tr><td>FLIP</td><td>{}</td></tr><tr><td>cost</td><td>{} ms GPU (technique passes, in the scored frame)</td></tr></tbody></table></div>",
            num(run.flip_mean, 4),
            opt(run.gpu_ms, 2).0
        );
    }
}

fn profile(r: &SceneReport, html: &mut String) {
    let Some(p) = &r.profile else { return };
    let _ = write!(
        html,
        "<h3>A penumbra's shape</h3><p class=\"meta\">Visibility along one image row across the widest penumbra of light {}: \
         the area reference, the hard one, and every soft technique. The inner penumbra lies where the hard reference is 0, the outer where it is 1.</p>\
         <div class=\"row\">{}</div>",
        p.light,
        super::svg::profile_svg(p)
    );
}

fn convergence(r: &SceneReport, html: &mut String) {
    for c in &r.convergence {
        let _ = write!(
            html,
            "<h3>Convergence: <code>{}</code></h3><p class=\"meta\">{}; the area reference at {} samples (its own noise is the floor). One frame per value; the cost is the technique's passes on the GPU.</p><div class=\"row\">{}</div>",
            esc(c.technique),
            esc(c.view.caption),
            r.json.samples,
            super::svg::convergence_svg(c)
        );
    }
}

fn scene_section(r: &SceneReport, html: &mut String) {
    header(r, html);
    scores_table(r, html);
    profile(r, html);
    convergence(r, html);
    tunes(r, html);
    views(r, html);
    shimmer(r, html);
    technique_sections(r, html);
    super::ambient::ambient_section(r, html);
}

/// Writes `out/index.html` for scene reports whose files are in `out/<dir>/`.
/// The page, with `peers` (other renderers' scores, HTML) and `cost` (the sections of
/// `--bench` files, HTML) after the scenes.
pub fn write_index(out: &Path, reports: &[SceneReport], peers: &str, cost: &str) -> Result<()> {
    let mut html = String::new();
    let _ = write!(
        html,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>penumbra report</title><style>{STYLE}</style></head><body>\
         <h1>penumbra report</h1><p class=\"meta\">Every technique's per-pixel light visibility scored against a CPU ray tracer from the very same surface points. \
         Hard techniques are scored against the hard reference (one ray to the light's centre), soft ones against the area-light reference, ambient-occlusion ones against traced obscurance. \
         Pixels facing away from a light (attached shadow) are not scored.</p>\
         <p class=\"key\">Heat maps: <span style=\"background: rgb({},{},{})\"></span>false shadow (dark where the truth is lit: acne, over-darkening) \
         <span style=\"background: rgb({},{},{})\"></span>false light (lit where the truth is dark: leaks, peter-panning); faint tints: errors below 0.5.</p>",
        FALSE_SHADOW_RGB[0],
        FALSE_SHADOW_RGB[1],
        FALSE_SHADOW_RGB[2],
        FALSE_LIGHT_RGB[0],
        FALSE_LIGHT_RGB[1],
        FALSE_LIGHT_RGB[2]
    );
    if let Some(c) = reports.first().map(|r| &r.json) {
        let _ = write!(
            html,
            "<p class=\"meta\">Rendered on {} ({}). Click a column heading to sort.</p>",
            esc(&c.adapter),
            esc(&c.backend)
        );
    }
    for r in reports {
        scene_section(r, &mut html);
    }
    html.push_str(peers);
    if !cost.is_empty() {
        let _ = write!(html, "<h2>Cost</h2>{cost}");
    }
    let _ = writeln!(html, "<script>{SORT_JS}</script></body></html>");
    penumbra_metrics::write_atomic(&out.join("index.html"), |w| {
        use std::io::Write;
        w.write_all(html.as_bytes())?;
        Ok(())
    })
}
