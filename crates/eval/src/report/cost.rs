//! What techniques cost, drawn: each `bench frames` sweep as a log–log plot (cost against the
//! swept variable, one line per technique, its exponent k in the legend), and the report's
//! "Cost" section from a `bench frames --json` file (`penumbra report --bench FILE`).

use std::fmt::Write;
use std::path::Path;

use anyhow::{Context, Result};
use serde::Deserialize;

use super::fmt::{esc, num};
use super::svg::{LogChart, decades, dotted_line};
use crate::bench_frames::{FrameCost, Sweep};

/// Colours of the lines, in turn.
const PALETTE: [&str; 10] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2",
    "#7f7f7f", "#bcbd22",
];

/// What the swept variable is called on an axis.
fn axis_name(variable: &str) -> &str {
    match variable {
        "pixels" => "output pixels",
        "map_texels" => "shadow-map texels",
        "triangles" => "scene triangles",
        "lights" => "lights",
        other => other,
    }
}

/// A sweep's values as axis labels (1.2M, 230k, 16).
fn short(v: f64) -> String {
    if v >= 1e6 {
        format!("{}M", num(v / 1e6, 1))
    } else if v >= 1e4 {
        format!("{}k", num(v / 1e3, 0))
    } else {
        num(v, 0)
    }
}

/// Cost (ms per frame, log) against the swept variable (log), one line per technique.
pub fn sweep_svg(sweep: &Sweep, title: &str) -> String {
    let legend_w = 190.0;
    let chart = LogChart {
        w: 560.0,
        h: 320.0,
        pad: 50.0,
        xs: sweep.values.iter().map(|v| v.max(1.0).log2()).collect(),
    };
    let (w, h, pad) = (chart.w + legend_w, chart.h, chart.pad);
    let mut s = String::new();
    let _ = write!(
        s,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-size="11"><rect width="{w}" height="{h}" fill="#fff" stroke="#ccc"/>"##
    );
    for (i, v) in sweep.values.iter().enumerate() {
        let _ = write!(
            s,
            r##"<line x1="{x}" y1="{pad}" x2="{x}" y2="{y1}" stroke="#eee"/><text x="{x}" y="{ty}" text-anchor="middle">{}</text>"##,
            short(*v),
            x = chart.sx(i),
            y1 = h - pad,
            ty = h - pad + 14.0
        );
    }
    let all = sweep
        .series
        .iter()
        .flat_map(|t| t.ms.iter().flatten().copied());
    if let Some(r) = decades(all) {
        chart.axis(&mut s, r, "#333", true);
        for (i, t) in sweep.series.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            dotted_line(&mut s, &chart.points(&t.ms, r), colour);
            let k = t.exponent.map_or("-".to_string(), |k| num(k, 2));
            let _ = write!(
                s,
                r##"<rect x="{lx}" y="{ly}" width="12" height="3" fill="{colour}"/><text x="{tx}" y="{ty}">{} (k {k})</text>"##,
                esc(&t.technique),
                lx = chart.w,
                ly = pad + 14.0 * i as f64 - 4.0,
                tx = chart.w + 16.0,
                ty = pad + 14.0 * i as f64
            );
        }
    }
    let _ = write!(
        s,
        r##"<text x="6" y="16">ms per frame (log)</text><text x="{cx}" y="16" text-anchor="middle">{}</text><text x="{cx}" y="{by}" text-anchor="middle">{} (log scale); cost ∝ {}^k</text></svg>"##,
        esc(title),
        axis_name(&sweep.variable),
        esc(&sweep.variable),
        cx = chart.w / 2.0,
        by = h - 12.0
    );
    s
}

/// [`sweep_svg`] written to `path` (its folder made; a temporary file renamed).
pub fn write_sweep_svg(path: &Path, sweep: &Sweep, title: &str) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create directory", dir.display()))?;
    }
    let svg = sweep_svg(sweep, title);
    penumbra_metrics::write_atomic(path, |w| {
        std::io::Write::write_all(w, svg.as_bytes())?;
        Ok(())
    })
}

/// A `bench frames --json` file, as the report reads it.
#[derive(Clone, Debug, Deserialize)]
pub struct BenchFile {
    /// The scene's name, which the report matches to the scene it scores.
    pub scene: String,
    pub(crate) width: u32,
    pub(crate) height: u32,
    pub(crate) adapter: String,
    pub(crate) backend: String,
    /// Every technique's steady-state frame cost (`none` first).
    pub techniques: Vec<FrameCost>,
    /// The sweeps run (`--sweep-*`), if any.
    #[serde(default)]
    pub sweeps: Vec<Sweep>,
}

impl BenchFile {
    /// Reads and checks `path`: "FILE: not a bench frames JSON (…)" on anything else.
    pub fn read(path: &Path) -> Result<BenchFile> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("{}: cannot read", path.display()))?;
        let b: BenchFile = serde_json::from_str(&text).map_err(|e| {
            anyhow::anyhow!(
                "{}: not a `penumbra bench frames --json` file ({e})",
                path.display()
            )
        })?;
        Ok(b)
    }

    /// The steady-state GPU ms (wall where untimed) of `technique`, if measured.
    pub fn cost_of(&self, technique: &str) -> Option<f64> {
        self.techniques
            .iter()
            .find(|r| r.technique == technique)
            .map(FrameCost::cost_ms)
    }
}

/// The report's "Cost" section for one bench file: its table of ratios to `none` and one plot
/// per sweep, written beside the page as `dir/cost_<n>_<variable>.svg`.
pub fn cost_section(out: &Path, n: usize, b: &BenchFile) -> Result<String> {
    let title = format!("{} on {} ({})", b.scene, b.adapter, b.backend);
    let mut h = String::new();
    let _ = write!(
        h,
        "<h3>Steady-state frames: {} at {}×{} on {} ({})</h3><p>Median of each technique's \
         timed frames after a warm-up, no read-back (<code>penumbra bench frames</code>); the \
         ratio is to <code>none</code>, which draws only the G-buffer and the lighting, in the \
         same run.</p><table><tr><th>technique</th><th>frames</th><th>GPU ms</th>\
         <th>p10–p90</th><th>× none (GPU)</th><th>wall ms</th><th>× none (wall)</th></tr>",
        esc(&b.scene),
        b.width,
        b.height,
        esc(&b.adapter),
        esc(&b.backend)
    );
    let o = |v: Option<f64>, d: usize| v.map_or("–".to_string(), |v| num(v, d));
    for r in &b.techniques {
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&r.technique),
            r.frames,
            o(r.gpu_ms.map(|g| g.median), 2),
            r.gpu_ms.map_or("–".to_string(), |g| format!(
                "{}–{}",
                num(g.p10, 2),
                num(g.p90, 2)
            )),
            o(r.gpu_ratio, 2),
            num(r.wall_ms.median, 2),
            num(r.wall_ratio, 2)
        );
    }
    h.push_str("</table>");
    for s in &b.sweeps {
        let file = format!("cost_{n}_{}.svg", s.variable);
        write_sweep_svg(&out.join(&file), s, &title)?;
        let _ = write!(
            h,
            "<h4>Cost against {}</h4><p><img src=\"{file}\" alt=\"cost against {}\"></p>",
            axis_name(&s.variable),
            esc(&s.variable)
        );
    }
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench_frames::SweepSeries;

    /// One polyline per technique with a point per measured value, the exponent in the legend;
    /// a missing value leaves its point out.
    #[test]
    fn a_sweep_plot_has_a_line_per_technique() {
        let sweep = Sweep {
            variable: "lights".into(),
            values: vec![1.0, 2.0, 4.0],
            series: vec![
                SweepSeries {
                    technique: "none".into(),
                    ms: vec![Some(1.0), Some(1.1), Some(1.2)],
                    exponent: Some(0.09),
                },
                SweepSeries {
                    technique: "pcf".into(),
                    ms: vec![Some(2.0), None, Some(8.0)],
                    exponent: Some(1.0),
                },
            ],
        };
        let svg = sweep_svg(&sweep, "t");
        assert_eq!(svg.matches("<polyline").count(), 2);
        assert_eq!(svg.matches("<circle").count(), 5);
        assert!(svg.contains("pcf (k 1.00)") && svg.contains("none (k 0.09)"));
    }
}
