//! The report's plots, as inline SVG (no network, no script): bias-tuning curves and error
//! against cost.

use std::fmt::Write as _;

use super::RunSummary;
use super::fmt::{esc, num};
use crate::tune::{TUNED, TuneResult};

/// One line chart per tuned parameter: wrong_pct along it, the other two at their best.
pub fn tune_svg(t: &TuneResult) -> String {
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

/// Mean absolute visibility error against wall time, one dot per technique and light.
pub fn scatter_svg(runs: &[RunSummary]) -> String {
    let (w, h, pad) = (540.0, 300.0, 60.0);
    let pts: Vec<(String, f64, f64)> = runs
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
