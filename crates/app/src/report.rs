//! `penumbra report`: `compare` for every technique on each scene, as one offline HTML page
//! (images beside it, no network: the sorting script and the SVG plots are inline).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use penumbra_metrics::score::{FALSE_LIGHT_RGB, FALSE_SHADOW_RGB};

use crate::compare::{Comparison, TechniqueRun};
use crate::shimmer::ShimmerResult;
use crate::tune::{TUNED, TuneResult};

/// Everything the report shows for one scene; its files are in `out/<dir>/`.
pub struct SceneReport {
    pub dir: String,
    pub comparison: Comparison,
    pub tune: Option<TuneResult>,
    /// (folder under artifacts/, caption, the run) for shadow-map with a cure removed.
    pub artifacts: Vec<(String, String, TechniqueRun)>,
    /// (folder under views/, caption, the run): the stencil techniques' teaching views.
    pub views: Vec<(String, String, TechniqueRun)>,
    /// cascaded with stabilize=true, then false.
    pub shimmer: Vec<ShimmerResult>,
}

/// One line chart per tuned parameter: wrong_pct along it, the other two at their best.
fn tune_svg(t: &TuneResult) -> String {
    let (w, h, pad) = (260.0, 180.0, 40.0);
    let mut s = String::new();
    for (axis, name) in TUNED.iter().enumerate() {
        let curve = t.curve(axis);
        let n = curve.len().max(2) as f64;
        let ymax = curve.iter().map(|c| c.1).fold(0.0f64, f64::max).max(0.1) * 1.1;
        // Evenly spaced categories: the grids are roughly geometric.
        let sx = |i: usize| pad + i as f64 / (n - 1.0) * (w - 1.5 * pad);
        let sy = |y: f64| h - pad - y / ymax * (h - 1.6 * pad);
        let _ = write!(
            s,
            r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-size="10"><rect width="{w}" height="{h}" fill="#fff" stroke="#ccc"/>"##
        );
        let pts: Vec<String> = curve
            .iter()
            .enumerate()
            .map(|(i, c)| format!("{},{}", sx(i), sy(c.1)))
            .collect();
        let _ = write!(
            s,
            r##"<polyline fill="none" stroke="#c33" stroke-width="2" points="{}"/>"##,
            pts.join(" ")
        );
        for (i, (v, wr)) in curve.iter().enumerate() {
            let best = *v == t.best[axis];
            let _ = write!(
                s,
                r##"<circle cx="{}" cy="{}" r="{}" fill="{}"><title>{name}={v}: {} %</title></circle><text x="{}" y="{}" text-anchor="middle">{v}</text>"##,
                sx(i),
                sy(*wr),
                if best { 5 } else { 3 },
                if best { "#1a7" } else { "#c33" },
                num(*wr, 2),
                sx(i),
                h - pad + 14.0
            );
        }
        let _ = write!(
            s,
            r##"<text x="{}" y="{}" text-anchor="middle">{name}</text><text x="4" y="14">wrong % (max {})</text></svg>"##,
            w / 2.0,
            h - 8.0,
            num(ymax / 1.1, 2)
        );
    }
    s
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn num(x: f64, digits: usize) -> String {
    format!("{x:.digits$}")
}

/// A folder name for a scene (its name, made safe for a path).
pub fn scene_dir(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() { "scene".into() } else { s }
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

/// Mean absolute visibility error against wall time, one dot per technique and light.
fn scatter_svg(c: &Comparison) -> String {
    let (w, h, pad) = (540.0, 300.0, 60.0);
    let pts: Vec<(String, f64, f64)> = c
        .runs
        .iter()
        .flat_map(|r| {
            r.scores.iter().enumerate().map(move |(l, s)| {
                let label = if r.scores.len() > 1 {
                    format!("{} (light {l})", r.info.name)
                } else {
                    r.info.name.to_string()
                };
                (label, r.gpu_ms.unwrap_or(r.wall_ms), s.mae)
            })
        })
        .collect();
    let xmax = pts.iter().map(|p| p.1).fold(0.0f64, f64::max).max(1e-3) * 1.15;
    let ymax = pts.iter().map(|p| p.2).fold(0.0f64, f64::max).max(1e-3) * 1.15;
    let sx = |x: f64| pad + x / xmax * (w - 2.0 * pad);
    let sy = |y: f64| h - pad - y / ymax * (h - 2.0 * pad);
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-size="11">"#
    );
    let _ = write!(
        s,
        r##"<rect x="0" y="0" width="{w}" height="{h}" fill="#fff" stroke="#ccc"/>"##
    );
    let _ = write!(
        s,
        r##"<line x1="{pad}" y1="{y0}" x2="{x1}" y2="{y0}" stroke="#333"/><line x1="{pad}" y1="{pad}" x2="{pad}" y2="{y0}" stroke="#333"/>"##,
        y0 = h - pad,
        x1 = w - pad
    );
    for k in 0..=4 {
        let fx = xmax * k as f64 / 4.0;
        let fy = ymax * k as f64 / 4.0;
        let _ = write!(
            s,
            r##"<text x="{}" y="{}" text-anchor="middle">{}</text><text x="{}" y="{}" text-anchor="end">{}</text>"##,
            sx(fx),
            h - pad + 16.0,
            num(fx, 1),
            pad - 6.0,
            sy(fy) + 4.0,
            num(fy, 3)
        );
    }
    let _ = write!(
        s,
        r##"<text x="{}" y="{}" text-anchor="middle">cost: technique GPU time (ms), wall time where no timestamps</text>"##,
        w / 2.0,
        h - 10.0
    );
    let _ = write!(
        s,
        r##"<text x="14" y="{}" transform="rotate(-90 14 {})" text-anchor="middle">error: mean |V − V_ref|</text>"##,
        h / 2.0,
        h / 2.0
    );
    for (label, x, y) in &pts {
        let _ = write!(
            s,
            r##"<circle cx="{}" cy="{}" r="5" fill="#c33"><title>{}: {} ms, MAE {}</title></circle><text x="{}" y="{}">{}</text>"##,
            sx(*x),
            sy(*y),
            esc(label),
            num(*x, 2),
            num(*y, 4),
            sx(*x) + 7.0,
            sy(*y) - 6.0,
            esc(label)
        );
    }
    s.push_str("</svg>");
    s
}

fn opt(x: Option<f64>, d: usize) -> (String, String) {
    match x {
        Some(v) => (num(v, d), v.to_string()),
        None => ("–".into(), "".into()),
    }
}

fn scene_section(r: &SceneReport, html: &mut String) {
    let (c, tuned, dir) = (&r.comparison, r.tune.as_ref(), r.dir.as_str());
    let _ = write!(
        html,
        "<h2 id=\"{d}\">Scene <code>{n}</code></h2><p class=\"meta\">{w}×{h}, {l} light(s), {t} triangles; reference: {s} samples per light, {r:.1} Mrays in {ms:.0} ms</p>",
        d = esc(dir),
        n = esc(&c.scene.name),
        w = c.width,
        h = c.height,
        l = c.scene.lights.len(),
        t = c.scene.triangle_count(),
        s = c.samples,
        r = c.rays as f64 * 1e-6,
        ms = c.reference_ms
    );
    let _ = write!(
        html,
        "<div class=\"row\"><figure><img src=\"{d}/reference_hard.png\" alt=\"hard reference\"><figcaption>Ray-traced reference, hard (one ray to each light's centre)</figcaption></figure>\
         <figure><img src=\"{d}/reference_area.png\" alt=\"area reference\"><figcaption>Ray-traced reference, area light ({s} stratified samples)</figcaption></figure>\
         <figure>{svg}<figcaption>Quality against cost, one dot per technique and light</figcaption></figure></div>",
        d = esc(dir),
        s = c.samples,
        svg = scatter_svg(c)
    );
    let _ = write!(
        html,
        "<table class=\"sortable\"><thead><tr><th class=\"name\">technique</th><th class=\"name\">kind</th><th>light</th><th>wrong %</th><th>false shadow %</th><th>false light %</th><th>MAE</th><th>penumbra MAE</th><th>FLIP</th><th>wall ms</th><th>GPU ms</th></tr></thead><tbody>"
    );
    for r in &c.runs {
        for (l, s) in r.scores.iter().enumerate() {
            let (pm, pmv) = opt(s.penumbra_mae, 4);
            let (g, gv) = opt(r.gpu_ms, 2);
            let _ = write!(
                html,
                "<tr><td class=\"name\">{}</td><td class=\"name\">{} (vs {})</td><td>{l}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td data-v=\"{pmv}\">{pm}</td><td>{}</td><td>{}</td><td data-v=\"{gv}\">{g}</td></tr>",
                esc(r.info.name),
                r.info.kind.name(),
                match (r.info.kind, r.info.scored) {
                    (_, penumbra_render::Scored::PlaneReceivers) => "hard, planes only",
                    (penumbra_render::ShadowKind::Hard, _) => "hard",
                    _ => "area",
                },
                num(s.wrong_pct, 2),
                num(s.false_shadow_pct, 2),
                num(s.false_light_pct, 2),
                num(s.mae, 4),
                num(r.flip_mean, 4),
                num(r.wall_ms, 1),
            );
        }
    }
    html.push_str("</tbody></table>");
    if let Some(t) = tuned {
        let _ = write!(
            html,
            "<h3>Bias tuning: <code>{}</code></h3><p class=\"meta\">`penumbra tune` searched {} combinations of bias × slope_bias × normal_offset for the lowest wrong % against the hard reference: \
             best <code>bias={} slope_bias={} normal_offset={}</code> at {} %. Each curve varies one parameter with the other two at their best (green).</p><div class=\"row\">{}</div>",
            esc(t.technique),
            t.grid.len(),
            t.best[0],
            t.best[1],
            t.best[2],
            num(t.best_wrong_pct, 3),
            tune_svg(t)
        );
    }
    if !r.artifacts.is_empty() {
        let _ = write!(
            html,
            "<h3>Artifacts on purpose: <code>shadow-map</code> with a cure removed</h3><div class=\"row\">"
        );
        for (slug, caption, run) in &r.artifacts {
            let avg = |f: fn(&penumbra_metrics::score::VisibilityScore) -> f64| {
                penumbra_metrics::score::mean_over_lights(&run.scores, f)
            };
            let _ = write!(
                html,
                "<figure><img src=\"{d}/artifacts/{s}/heatmap.png\" alt=\"{s}\"><figcaption><b>{s}</b>: {cap}<br>wrong {} % (false shadow {} %, false light {} %)</figcaption></figure>",
                num(avg(|s| s.wrong_pct), 2),
                num(avg(|s| s.false_shadow_pct), 2),
                num(avg(|s| s.false_light_pct), 2),
                d = esc(dir),
                s = esc(slug),
                cap = esc(caption),
            );
        }
        html.push_str("</div>");
    }
    if !r.views.is_empty() {
        html.push_str(
            "<h3>Stencil techniques, seen from inside</h3><p class=\"meta\">planar is defined on the plane receivers only \
             (visibility 1 elsewhere) and scored on their pixels alone.</p><div class=\"row\">",
        );
        for (slug, caption, _) in &r.views {
            let _ = write!(
                html,
                "<figure><img src=\"{d}/views/{s}/image.png\" alt=\"{s}\"><figcaption><b>{s}</b>: {cap}</figcaption></figure>",
                d = esc(dir),
                s = esc(slug),
                cap = esc(caption),
            );
        }
        html.push_str("</div>");
    }
    if !r.shimmer.is_empty() {
        let _ = write!(
            html,
            "<h3>Shimmer: <code>cascaded</code></h3><p class=\"meta\">The camera moves and turns in small steps over {} frames. \
             flicker: surface pixels whose hard visibility flips between frames where the reference's does not, with the surface points held still \
             (only the cascades follow the camera); screen flicker: the image moving too (adds pixels sliding over slightly misplaced edges).</p>\
             <table><thead><tr><th class=\"name\">stabilize</th><th>flicker %</th><th>screen flicker %</th></tr></thead><tbody>",
            r.shimmer[0].frames
        );
        for s in &r.shimmer {
            let _ = write!(
                html,
                "<tr><td class=\"name\">{}</td><td>{}</td><td>{}</td></tr>",
                esc(&s
                    .params
                    .0
                    .get("stabilize")
                    .map(|v| v.to_string())
                    .unwrap_or_default()),
                num(s.flicker_pct, 4),
                num(s.screen_flicker_pct, 4)
            );
        }
        html.push_str("</tbody></table>");
    }
    for r in &c.runs {
        let params: Vec<String> = r.params.0.iter().map(|(k, v)| format!("{k}={v}")).collect();
        let _ = write!(
            html,
            "<h3><code>{n}</code> <small>[{k}] {desc}</small></h3><div class=\"row\">\
             <figure><img src=\"{d}/{n}/image.png\" alt=\"{n}\"><figcaption>{n}: lit image</figcaption></figure>\
             <figure><img src=\"{d}/{n}/heatmap.png\" alt=\"{n} errors\"><figcaption>errors against the {rk} reference{scope}</figcaption></figure>\
             <table class=\"numbers\"><tbody><tr><td>parameters</td><td><code>{p}</code></td></tr>",
            n = esc(r.info.name),
            k = r.info.kind.name(),
            desc = esc(r.info.description),
            d = esc(dir),
            rk = if r.info.kind == penumbra_render::ShadowKind::Hard {
                "hard"
            } else {
                "area"
            },
            p = esc(&params.join(" ")),
            scope = if r.info.scored == penumbra_render::Scored::PlaneReceivers {
                " (scored on plane receivers only)"
            } else {
                ""
            },
        );
        for (l, s) in r.scores.iter().enumerate() {
            let _ = write!(
                html,
                "<tr><td>light {l}</td><td>wrong {} % (false shadow {} %, false light {} %), MAE {}, penumbra MAE {}</td></tr>",
                num(s.wrong_pct, 2),
                num(s.false_shadow_pct, 2),
                num(s.false_light_pct, 2),
                num(s.mae, 4),
                opt(s.penumbra_mae, 4).0
            );
        }
        let _ = write!(
            html,
            "<tr><td>FLIP</td><td>{}</td></tr><tr><td>cost</td><td>{} ms wall, {} ms GPU (technique passes)</td></tr></tbody></table></div>",
            num(r.flip_mean, 4),
            num(r.wall_ms, 1),
            opt(r.gpu_ms, 2).0
        );
    }
}

/// Writes `out/index.html` for comparisons whose files are in `out/<scene_dir>/`.
pub fn write_index(out: &Path, reports: &[SceneReport]) -> Result<()> {
    let mut html = String::new();
    let _ = write!(
        html,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>penumbra report</title><style>{STYLE}</style></head><body>\
         <h1>penumbra report</h1><p class=\"meta\">Every technique's per-pixel light visibility scored against a CPU ray tracer from the very same surface points. \
         Hard techniques are scored against the hard reference (one ray to the light's centre), soft ones against the area-light reference. \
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
    if let Some(c) = reports.first().map(|r| &r.comparison) {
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
    let _ = writeln!(html, "<script>{SORT_JS}</script></body></html>");
    penumbra_metrics::write_atomic(&out.join("index.html"), |w| {
        use std::io::Write;
        w.write_all(html.as_bytes())?;
        Ok(())
    })
}
