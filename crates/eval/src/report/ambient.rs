//! The report's ambient-occlusion section: the traced obscurance (as grey and as the ambient-
//! only image), every AO technique's ambient layer, its ambient-only image and its heat map
//! (too dark, too bright), their scores, and their quality against their cost.

use std::fmt::Write as _;

use super::fmt::{esc, num, params_text};
use super::svg::scatter_svg;
use super::{RunSummary, SceneReport};

fn opt(x: Option<f64>, d: usize) -> String {
    x.map_or("–".into(), |v| num(v, d))
}

/// One AO technique: its images and numbers.
fn technique(r: &SceneReport, run: &RunSummary, html: &mut String) {
    let s = run.scores.first().copied().unwrap_or_default();
    let _ = write!(
        html,
        "<h4><code>{n}</code> <small>{desc}</small></h4><div class=\"row\">\
         <figure><img src=\"{d}/{n}/ambient.png\" alt=\"{n} ambient layer\"><figcaption>{n}: the ambient layer (white open, black occluded)</figcaption></figure>\
         <figure><img src=\"{d}/{n}/ambient_only.png\" alt=\"{n} ambient only\"><figcaption>lit by the ambient term alone</figcaption></figure>\
         <figure><img src=\"{d}/{n}/heatmap.png\" alt=\"{n} errors\"><figcaption>against the traced obscurance: magenta too dark, cyan too bright</figcaption></figure>\
         <table class=\"numbers\"><tbody>\
         <tr><td>parameters</td><td><code>{p}</code></td></tr>\
         <tr><td>ao_mae</td><td>{mae}</td></tr>\
         <tr><td>ao_bias</td><td>{bias} (positive: too bright)</td></tr>\
         <tr><td>FLIP, ambient only</td><td>{flip}</td></tr>\
         <tr><td>cost</td><td>{wall} ms wall, {gpu} ms GPU (technique passes)</td></tr>\
         </tbody></table></div>",
        n = esc(run.info.name),
        desc = esc(run.info.description),
        d = esc(&r.dir),
        p = esc(&params_text(&run.params)),
        mae = num(s.mae, 4),
        bias = num(s.mean_signed_error, 4),
        flip = opt(run.ao_flip, 4),
        wall = num(run.wall_ms, 1),
        gpu = opt(run.gpu_ms, 2),
    );
}

/// The section, when the scene's report ran any AO technique.
pub(super) fn ambient_section(r: &SceneReport, html: &mut String) {
    let runs: Vec<&RunSummary> = r
        .runs
        .iter()
        .filter(|run| run.info.reference.is_ambient())
        .collect();
    if runs.is_empty() {
        return;
    }
    let ao = &r.json.ao;
    let _ = write!(
        html,
        "<h3>Ambient occlusion</h3><p class=\"meta\">The reference is Zhukov obscurance traced from the same surface points: {} cosine-weighted rays per pixel within {:.3} of the surface, falloff <code>{}</code>; \
         every AO technique reads the same radius and falloff from the scene. Scores are over every surface pixel: <code>ao_mae</code>, <code>ao_bias</code> (mean signed error), \
         and FLIP of the image lit by the ambient term alone (surface colour × AO, no direct light) against the same with the reference.</p><div class=\"row\">\
         <figure><img src=\"{d}/reference_ao_map.png\" alt=\"reference AO\"><figcaption>Traced obscurance (white open, black occluded)</figcaption></figure>\
         <figure><img src=\"{d}/reference_ao_only.png\" alt=\"reference ambient only\"><figcaption>The reference lit by the ambient term alone</figcaption></figure>\
         <figure>{plot}<figcaption>Quality against cost, one dot per AO technique (baking at load time is not in the frame: see its notes)</figcaption></figure></div>",
        ao.samples,
        ao.radius,
        esc(ao.falloff),
        d = esc(&r.dir),
        plot = scatter_svg(&runs, "error: ao_mae, mean |AO − AO_ref|"),
    );
    for run in runs {
        technique(r, run, html);
    }
}
