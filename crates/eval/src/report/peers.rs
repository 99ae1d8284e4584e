//! "Other renderers on the same scene": the committed results of `scripts/peers.sh`
//! (`docs/peers/threejs-<scene>.json` and their heat maps), read as they are (the report needs
//! no browser): per scene, three.js's shadow types beside penumbra's techniques of the same
//! family, on the same aligned pixels, with the same metrics and heat maps.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use serde_json::Value;

use super::fmt::{esc, num};

/// The section's HTML; the heat maps are copied to `out/peers/<scene>/`. Without any file in
/// `dir`, a line saying how to make them.
pub fn peers_section(dir: &Path, out: &Path) -> Result<String> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .map(|e| e.path())
                .filter(|p| {
                    let n = p.file_name().map(|n| n.to_string_lossy().into_owned());
                    n.is_some_and(|n| n.starts_with("threejs-") && n.ends_with(".json"))
                })
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    let mut html = String::from("<h2>Other renderers on the same scene</h2>");
    if files.is_empty() {
        let _ = write!(
            html,
            "<p class=\"meta\">No peer results in {} (<code>scripts/peers.sh</code> writes them).</p>",
            esc(&dir.display().to_string())
        );
        return Ok(html);
    }
    let mut first = true;
    for f in &files {
        let text =
            std::fs::read_to_string(f).with_context(|| format!("{}: cannot read", f.display()))?;
        let j: Value = serde_json::from_str(&text)
            .with_context(|| format!("{}: malformed JSON", f.display()))?;
        let three = &j["three"];
        if first {
            let _ = write!(
                html,
                "<p class=\"meta\">three.js {} (r{}) <code>WebGLRenderer</code> in {} through puppeteer-core, WebGL on <code>{}</code>: \
                 each scene exported by <code>penumbra export</code>, every shadow-map type three.js has, one light at a time, \
                 at 512² (as shipped) and 2048² (penumbra's map size); materials {} <code>{}</code>, three's biases as shipped (0), \
                 shadow cameras fitted to the scene. Visibility = the lit render with the light's shadow over the same render without it. \
                 Scored by <code>penumbra score</code> on the pixels where three's surface lies within 0.5 % of penumbra's; \
                 penumbra's own techniques are scored on the same pixels. Hard types against the hard truth, soft ones against the area truth where the light has a size.</p>",
                esc(three["version"].as_str().unwrap_or("?")),
                esc(three["revision"].as_str().unwrap_or("?")),
                esc(three["browser"].as_str().unwrap_or("?")),
                esc(three["renderer_string"].as_str().unwrap_or("?")),
                esc(three["material"]["type"].as_str().unwrap_or("?")),
                esc(three["material"]["side"].as_str().unwrap_or("?")),
            );
            first = false;
        }
        html.push_str(&scene_table(&j, dir, out)?);
    }
    Ok(html)
}

/// One scene's table (a row per renderer, technique, map size and light) and its heat maps,
/// copied to `out/peers/<scene>/`.
fn scene_table(j: &Value, dir: &Path, out: &Path) -> Result<String> {
    let mut html = String::new();
    let scene = j["scene"].as_str().unwrap_or("?");
    let rows = j["rows"].as_array().cloned().unwrap_or_default();
    let aligned = rows
        .first()
        .and_then(|r| r["aligned_pct"].as_f64())
        .unwrap_or(0.0);
    let _ = write!(
        html,
        "<h3>{}</h3><p class=\"meta\">{} % of penumbra's surface pixels aligned.</p><table class=\"sortable\"><thead><tr>\
         <th>light</th><th>renderer</th><th>type</th><th>map</th><th>truth</th><th>wrong %</th><th>false shadow %</th>\
         <th>false light %</th><th>MAE</th><th>penumbra MAE</th><th>FLIP</th></tr></thead><tbody>",
        esc(scene),
        num(aligned, 2)
    );
    let sub = out.join("peers").join(scene);
    std::fs::create_dir_all(&sub).with_context(|| format!("{}: cannot create", sub.display()))?;
    let mut figures = String::new();
    for r in &rows {
        let f = |k: &str, d: usize| r[k].as_f64().map_or("-".to_string(), |v| num(v, d));
        let s = |k: &str| {
            r[k].as_str()
                .map(str::to_string)
                .unwrap_or_else(|| r[k].to_string())
        };
        let _ = write!(
            html,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            s("light"),
            esc(&s("renderer")),
            esc(&s("technique")),
            esc(&s("map_size")),
            esc(&s("reference")),
            f("wrong_pct", 3),
            f("false_shadow_pct", 3),
            f("false_light_pct", 3),
            f("mae", 4),
            f("penumbra_mae", 4),
            f("flip_mean", 4),
        );
        if let Some(heat) = r["heat_map"].as_str() {
            let src = dir.join(heat);
            let name = Path::new(heat)
                .file_name()
                .map(|n| n.to_string_lossy().into_owned());
            if let Some(name) = name.filter(|_| src.exists()) {
                std::fs::copy(&src, sub.join(&name))
                    .with_context(|| format!("{}: cannot copy", src.display()))?;
                let _ = write!(
                    figures,
                    "<figure><img src=\"peers/{}/{}\" alt=\"{} heat map\"><figcaption>{} {} {}, light {}</figcaption></figure>",
                    esc(scene),
                    esc(&name),
                    esc(&name),
                    esc(&s("renderer")),
                    esc(&s("technique")),
                    esc(&s("map_size")),
                    s("light")
                );
            }
        }
    }
    let _ = write!(html, "</tbody></table><div class=\"row\">{figures}</div>");
    Ok(html)
}
