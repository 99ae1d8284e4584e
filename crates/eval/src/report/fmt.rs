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

/// A run's parameters as `key=value` words.
pub fn params_text(params: &penumbra_render::Params) -> String {
    let p: Vec<String> = params.0.iter().map(|(k, v)| format!("{k}={v}")).collect();
    p.join(" ")
}
