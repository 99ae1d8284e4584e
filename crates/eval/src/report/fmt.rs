//! Text helpers of the report's page and plots.

pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

pub fn num(x: f64, digits: usize) -> String {
    format!("{x:.digits$}")
}
