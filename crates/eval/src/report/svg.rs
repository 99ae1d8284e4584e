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

/// Mean absolute error (of visibility, or of the ambient layer: `y_label` says) against cost
/// on a log axis (costs span three decades: `none` at a tenth of a millisecond, the
/// multi-pass techniques at a second), one dot per technique and light, each label placed
/// where it overlaps no other label or dot ([`place_labels`]).
pub fn scatter_svg(runs: &[&RunSummary], y_label: &str) -> String {
    let (w, h, pad) = (720.0, 380.0, 60.0);
    let pts: Vec<(String, f64, f64)> = runs
        .iter()
        .flat_map(|r| {
            r.scores.iter().enumerate().map(move |(l, s)| {
                let label = if r.scores.len() > 1 {
                    format!("{} (light {l})", r.info.name)
                } else {
                    r.info.name.to_string()
                };
                (label, r.cost_ms().max(1e-3), s.mae)
            })
        })
        .collect();
    let (lo, hi) = decades(pts.iter().map(|p| p.1)).unwrap_or((-1.0, 1.0));
    let ymax = pts.iter().map(|p| p.2).fold(0.0f64, f64::max).max(1e-3) * 1.15;
    let sx = |x: f64| pad + (x.log10() - lo) / (hi - lo) * (w - 2.0 * pad);
    let sy = |y: f64| h - pad - y / ymax * (h - 2.0 * pad);
    let mut s = scatter_frame((w, h, pad), (lo, hi), &sx);
    for k in 0..=4 {
        let fy = ymax * k as f64 / 4.0;
        let _ = write!(
            s,
            r##"<text x="{}" y="{}" text-anchor="end">{}</text>"##,
            pad - 6.0,
            sy(fy) + 4.0,
            num(fy, 3)
        );
    }
    let _ = write!(
        s,
        r##"<text x="{}" y="{}" text-anchor="middle">{} (log scale)</text>"##,
        w / 2.0,
        h - 10.0,
        if runs.iter().all(|r| r.steady_ms.is_some()) {
            "cost: steady-state GPU ms per frame (bench frames)"
        } else {
            "cost: technique GPU time (ms), wall time where no timestamps"
        }
    );
    let _ = write!(
        s,
        r##"<text x="14" y="{}" transform="rotate(-90 14 {})" text-anchor="middle">{}</text>"##,
        h / 2.0,
        h / 2.0,
        esc(y_label)
    );
    let dots: Vec<(f64, f64)> = pts.iter().map(|(_, x, y)| (sx(*x), sy(*y))).collect();
    let labels: Vec<&str> = pts.iter().map(|p| p.0.as_str()).collect();
    let placed = place_labels(&dots, &labels, (w, h, pad));
    for (((label, x, y), (cx, cy)), (lx, ly, anchor)) in pts.iter().zip(&dots).zip(&placed) {
        let _ = write!(
            s,
            r##"<circle cx="{cx}" cy="{cy}" r="4" fill="#c33"><title>{}: {} ms, MAE {}</title></circle>"##,
            esc(label),
            num(*x, 2),
            num(*y, 4),
        );
        // A leader line when the label had to move away from its dot.
        let far = (lx - cx).abs() > 16.0 || (ly - cy).abs() > 16.0;
        if far {
            let _ = write!(
                s,
                r##"<line x1="{cx}" y1="{cy}" x2="{lx}" y2="{}" stroke="#bbb"/>"##,
                ly - 4.0
            );
        }
        let _ = write!(
            s,
            r##"<text x="{lx}" y="{ly}" text-anchor="{anchor}">{}</text>"##,
            esc(label)
        );
    }
    s.push_str("</svg>");
    s
}

/// The chart's frame, axes and decade grid of the log cost axis `lo..hi` (log10).
fn scatter_frame(
    (w, h, pad): (f64, f64, f64),
    (lo, hi): (f64, f64),
    sx: &dyn Fn(f64) -> f64,
) -> String {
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
    for d in (lo as i32)..=(hi as i32) {
        let v = 10f64.powi(d);
        let _ = write!(
            s,
            r##"<line x1="{x}" y1="{pad}" x2="{x}" y2="{y0}" stroke="#eee"/><text x="{x}" y="{}" text-anchor="middle">{}</text>"##,
            h - pad + 16.0,
            num(v, if d < 0 { (-d) as usize } else { 0 }),
            x = sx(v),
            y0 = h - pad,
        );
    }
    s
}

/// Label positions `(x, baseline y, text-anchor)` for dots, greedily: each label (in order of
/// its dot from top to bottom) takes the first candidate spot, beside its dot and then
/// farther out (up, down and diagonally up), whose box overlaps no label placed before, no dot and stays inside the plot's
/// frame (`pad` from the left and bottom edges, where the axes' labels are).
/// Boxes are estimated at 6.2 px per character, 12 px high (11 px type).
pub(super) fn place_labels(
    dots: &[(f64, f64)],
    labels: &[&str],
    (w, h, pad): (f64, f64, f64),
) -> Vec<(f64, f64, &'static str)> {
    type Box = (f64, f64, f64, f64);
    let overlaps = |a: &Box, b: &Box| a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3;
    let dot_boxes: Vec<Box> = dots
        .iter()
        .map(|&(x, y)| (x - 5.0, y - 5.0, x + 5.0, y + 5.0))
        .collect();
    let mut order: Vec<usize> = (0..dots.len()).collect();
    order.sort_by(|&a, &b| dots[a].1.total_cmp(&dots[b].1));
    let mut taken: Vec<Box> = Vec::new();
    let mut out = vec![(0.0, 0.0, "start"); dots.len()];
    for i in order {
        let (x, y) = dots[i];
        let tw = labels[i].chars().count() as f64 * 6.2;
        let mut best = None;
        'search: for ring in 0..16 {
            let r = ring as f64 * 13.0;
            for (dx, dy, anchor) in [
                (7.0, -6.0 - r, "start"),
                (7.0, 14.0 + r, "start"),
                (-7.0, -6.0 - r, "end"),
                (-7.0, 14.0 + r, "end"),
                (7.0 + r, -6.0 - r, "start"),
                (-7.0 - r, -6.0 - r, "end"),
            ] {
                let (lx, ly) = (x + dx, y + dy);
                let bx = if anchor == "start" {
                    (lx, ly - 10.0, lx + tw, ly + 2.0)
                } else {
                    (lx - tw, ly - 10.0, lx, ly + 2.0)
                };
                // Inside the plot's frame: clear of the axes' tick labels and titles.
                let inside =
                    bx.0 >= pad + 2.0 && bx.2 <= w - 2.0 && bx.1 >= 2.0 && bx.3 <= h - pad - 2.0;
                if inside
                    && !taken.iter().any(|t| overlaps(t, &bx))
                    && !dot_boxes.iter().any(|d| overlaps(d, &bx))
                {
                    best = Some((lx, ly, anchor, bx));
                    break 'search;
                }
            }
        }
        // Nowhere free within sixteen rings: beside the dot all the same.
        let (lx, ly, anchor, bx) = best.unwrap_or((
            x + 7.0,
            y - 6.0,
            "start",
            (x + 7.0, y - 16.0, x + 7.0 + tw, y - 4.0),
        ));
        taken.push(bx);
        out[i] = (lx, ly, anchor);
    }
    out
}

/// Visibility against position along the profile's row: the area reference (black), the hard
/// reference (grey, dashed) and each soft technique in its own colour, with a legend.
pub fn profile_svg(p: &super::Profile) -> String {
    let (w, h, pad) = (560.0, 260.0, 40.0);
    let n = p.area.len().max(2) as f64;
    let sx = |i: usize| pad + i as f64 / (n - 1.0) * (w - pad - 130.0);
    let sy = |v: f32| h - pad - v.clamp(0.0, 1.0) as f64 * (h - 1.6 * pad);
    let line = |v: &[f32], colour: &str, width: f64, dash: &str| {
        let pts: Vec<String> = v
            .iter()
            .enumerate()
            .map(|(i, y)| format!("{:.1},{:.1}", sx(i), sy(*y)))
            .collect();
        format!(
            r#"<polyline fill="none" stroke="{colour}" stroke-width="{width}" stroke-dasharray="{dash}" points="{}"/>"#,
            pts.join(" ")
        )
    };
    const COLOURS: [&str; 8] = [
        "#c33", "#27a", "#1a7", "#a5c", "#e80", "#088", "#864", "#555",
    ];
    let mut s = String::new();
    let _ = write!(
        s,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-size="11"><rect width="{w}" height="{h}" fill="#fff" stroke="#ccc"/>"##
    );
    for v in [0.0f32, 0.5, 1.0] {
        let _ = write!(
            s,
            r##"<line x1="{pad}" y1="{y}" x2="{x2}" y2="{y}" stroke="#eee"/><text x="{tx}" y="{ty}" text-anchor="end">{v}</text>"##,
            y = sy(v),
            x2 = w - 130.0,
            tx = pad - 4.0,
            ty = sy(v) + 4.0
        );
    }
    s.push_str(&line(&p.hard, "#999", 1.5, "4 3"));
    s.push_str(&line(&p.area, "#000", 2.5, ""));
    let mut legend = vec![("area reference", "#000"), ("hard reference", "#999")];
    for (k, (name, v)) in p.techniques.iter().enumerate() {
        let c = COLOURS[k % COLOURS.len()];
        s.push_str(&line(v, c, 1.5, ""));
        legend.push((name, c));
    }
    for (k, (name, c)) in legend.iter().enumerate() {
        let y = pad + 16.0 * k as f64;
        let _ = write!(
            s,
            r##"<line x1="{x}" y1="{y}" x2="{x2}" y2="{y}" stroke="{c}" stroke-width="2.5"/><text x="{tx}" y="{ty}">{}</text>"##,
            esc(name),
            x = w - 120.0,
            x2 = w - 100.0,
            tx = w - 95.0,
            ty = y + 4.0
        );
    }
    let _ = write!(
        s,
        r##"<text x="{}" y="{}" text-anchor="middle">pixels {}–{} of row {} (light {})</text><text x="6" y="14">visibility</text></svg>"##,
        (w - 130.0) / 2.0,
        h - 10.0,
        p.x0,
        p.x0 + p.area.len(),
        p.row,
        p.light
    );
    s
}

/// Log–log bounds of positive values, widened to whole decades.
pub(super) fn decades(v: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = v
        .filter(|x| x.is_finite() && *x > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(x), b.max(x)));
    (hi > 0.0).then(|| {
        (
            lo.log10().floor(),
            hi.log10().ceil().max(lo.log10().floor() + 1.0),
        )
    })
}

/// A chart whose x axis is log₂ of the points' values and whose y axes are decades.
pub(super) struct LogChart {
    pub(super) w: f64,
    pub(super) h: f64,
    pub(super) pad: f64,
    /// log₂ of each point's value.
    pub(super) xs: Vec<f64>,
}

impl LogChart {
    pub(super) fn sx(&self, i: usize) -> f64 {
        let x0 = self.xs.iter().copied().fold(f64::INFINITY, f64::min);
        let x1 = self.xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        self.pad + (self.xs[i] - x0) / (x1 - x0).max(1.0) * (self.w - 2.0 * self.pad)
    }

    pub(super) fn sy(&self, v: f64, (lo, hi): (f64, f64)) -> f64 {
        self.h - self.pad - (v.log10() - lo) / (hi - lo) * (self.h - 2.0 * self.pad)
    }

    /// Decade labels on the left or right axis, in the series' colour.
    pub(super) fn axis(&self, s: &mut String, r: (f64, f64), colour: &str, left: bool) {
        for d in (r.0 as i32)..=(r.1 as i32) {
            let v = 10f64.powi(d);
            let (x, anchor) = if left {
                (self.pad - 4.0, "end")
            } else {
                (self.w - self.pad + 4.0, "start")
            };
            let _ = write!(
                s,
                r##"<text x="{x}" y="{y}" text-anchor="{anchor}" fill="{colour}">{}</text>"##,
                num(v, if d < 0 { (-d) as usize } else { 0 }),
                y = self.sy(v, r) + 4.0
            );
        }
    }

    /// The points of a series (missing or non-positive values left out).
    pub(super) fn points(&self, vals: &[Option<f64>], r: (f64, f64)) -> Vec<(f64, f64)> {
        vals.iter()
            .enumerate()
            .filter_map(|(i, v)| {
                v.filter(|v| *v > 0.0)
                    .map(|v| (self.sx(i), self.sy(v.max(10f64.powf(r.0)), r)))
            })
            .collect()
    }
}

/// A series' line in `colour` with a dot at each point.
pub(super) fn dotted_line(s: &mut String, pts: &[(f64, f64)], colour: &str) {
    polyline(s, pts, &format!(r#"stroke="{colour}" stroke-width="2""#));
    for (x, y) in pts {
        let _ = write!(
            s,
            r##"<circle cx="{x:.1}" cy="{y:.1}" r="3" fill="{colour}"/>"##
        );
    }
}

pub(super) fn polyline(s: &mut String, pts: &[(f64, f64)], style: &str) {
    let p: Vec<String> = pts.iter().map(|(x, y)| format!("{x:.1},{y:.1}")).collect();
    let _ = write!(
        s,
        r##"<polyline fill="none" {style} points="{}"/>"##,
        p.join(" ")
    );
}

/// A convergence view: penumbra MAE (left axis, red) and GPU time per frame (right axis,
/// blue; wall time where the adapter has no timestamps) against the swept parameter, all
/// three axes logarithmic, with the Monte Carlo rate 1/√N from the first point (dashed).
pub fn convergence_svg(c: &super::convergence::ConvergenceRun) -> String {
    let pts = &c.points;
    let chart = LogChart {
        w: 520.0,
        h: 260.0,
        pad: 50.0,
        xs: pts.iter().map(|p| (p.value.max(1) as f64).log2()).collect(),
    };
    let (w, h, pad) = (chart.w, chart.h, chart.pad);
    let timed = pts.iter().all(|p| p.gpu_ms.is_some());
    let errs: Vec<Option<f64>> = pts.iter().map(|p| p.penumbra_mae).collect();
    let costs: Vec<Option<f64>> = pts
        .iter()
        .map(|p| Some(p.gpu_ms.unwrap_or(p.wall_ms)))
        .collect();
    let mut s = String::new();
    let _ = write!(
        s,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-size="11"><rect width="{w}" height="{h}" fill="#fff" stroke="#ccc"/>"##
    );
    for (i, p) in pts.iter().enumerate() {
        let _ = write!(
            s,
            r##"<line x1="{x}" y1="{pad}" x2="{x}" y2="{y1}" stroke="#eee"/><text x="{x}" y="{ty}" text-anchor="middle">{}</text>"##,
            p.value,
            x = chart.sx(i),
            y1 = h - pad,
            ty = h - pad + 14.0
        );
    }
    for (vals, colour, left) in [(&errs, "#c33", true), (&costs, "#27a", false)] {
        let Some(r) = decades(vals.iter().flatten().copied()) else {
            continue;
        };
        chart.axis(&mut s, r, colour, left);
        let line = chart.points(vals, r);
        dotted_line(&mut s, &line, colour);
        if left && let Some(first) = errs.first().copied().flatten() {
            let v0 = pts[0].value.max(1) as f64;
            let rate: Vec<Option<f64>> = pts
                .iter()
                .map(|p| Some(first / (p.value.max(1) as f64 / v0).sqrt()))
                .collect();
            let line = chart.points(&rate, r);
            polyline(
                &mut s,
                &line,
                r##"stroke="#c33" stroke-opacity="0.5" stroke-dasharray="4 3""##,
            );
            if let Some((x, y)) = line.last() {
                let _ = write!(
                    s,
                    r##"<text x="{:.1}" y="{:.1}" fill="#c33" fill-opacity="0.7">1/√N</text>"##,
                    x - 30.0,
                    y - 6.0
                );
            }
        }
    }
    let _ = write!(
        s,
        r##"<text x="6" y="16" fill="#c33">penumbra MAE</text><text x="{rx}" y="16" text-anchor="end" fill="#27a">{cost} ms per frame</text><text x="{cx}" y="{by}" text-anchor="middle">{} of {} (log scale)</text></svg>"##,
        esc(c.param),
        esc(c.technique),
        rx = w - 6.0,
        cost = if timed { "GPU" } else { "wall" },
        cx = w / 2.0,
        by = h - 12.0
    );
    s
}

#[cfg(test)]
mod tests {
    /// Twenty-three dots in a tight cluster (the report's case: most techniques cost a few
    /// milliseconds with an MAE near 0.01): no two labels' boxes overlap.
    #[test]
    fn labels_of_a_cluster_do_not_overlap() {
        // Half of them on the x axis, as zero-error techniques are (labels cannot go below).
        let dots: Vec<(f64, f64)> = (0..23)
            .map(|i| {
                let y = if i % 2 == 0 {
                    320.0
                } else {
                    200.0 + (i / 5) as f64 * 7.0
                };
                (300.0 + (i % 5) as f64 * 9.0, y)
            })
            .collect();
        let names: Vec<String> = (0..23).map(|i| format!("technique-{i}")).collect();
        let labels: Vec<&str> = names.iter().map(String::as_str).collect();
        let placed = super::place_labels(&dots, &labels, (720.0, 380.0, 60.0));
        let boxes: Vec<(f64, f64, f64, f64)> = placed
            .iter()
            .zip(&labels)
            .map(|(&(x, y, a), l)| {
                let tw = l.len() as f64 * 6.2;
                if a == "start" {
                    (x, y - 10.0, x + tw, y + 2.0)
                } else {
                    (x - tw, y - 10.0, x, y + 2.0)
                }
            })
            .collect();
        for i in 0..boxes.len() {
            for j in 0..i {
                let (a, b) = (boxes[i], boxes[j]);
                let hit = a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3;
                assert!(!hit, "labels {i} and {j} overlap: {a:?} {b:?}");
            }
        }
    }
}
