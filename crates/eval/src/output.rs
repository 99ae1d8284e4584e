//! Files the evaluation writes, always atomically (a temporary file, then a rename): a frame's
//! dump (NPY and PNG), JSON documents.

use std::path::Path;

use anyhow::{Context, Result};
use penumbra_metrics::{write_atomic, write_npy_f32, write_png_rgba8};
use penumbra_render::{FrameOutput, ParamValue, Params, StageTime};
use serde::Serialize;
use serde_json::{Value, json};

/// Creates `dir` and its parents where missing; an Err names the directory.
pub fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{}: cannot create directory", dir.display()))
}

/// The four dump files of a frame: position, normal, visibility (NPY) and image.png.
pub fn write_dump(dir: &Path, frame: &FrameOutput) -> Result<()> {
    create_dir(dir)?;
    let (h, w, l) = (frame.height as u64, frame.width as u64, frame.lights as u64);
    let flat = |v: &[[f32; 3]]| v.iter().flatten().copied().collect::<Vec<f32>>();
    write_npy_f32(
        &dir.join("position.npy"),
        &[h, w, 3],
        &flat(&frame.position),
    )?;
    write_npy_f32(&dir.join("normal.npy"), &[h, w, 3], &flat(&frame.normal))?;
    write_npy_f32(&dir.join("visibility.npy"), &[h, w, l], &frame.visibility)?;
    if !frame.ambient.is_empty() {
        write_npy_f32(&dir.join("ambient.npy"), &[h, w], &frame.ambient)?;
    }
    write_png_rgba8(
        &dir.join("image.png"),
        frame.width,
        frame.height,
        &frame.color,
    )
}

/// Pretty JSON of anything serialisable, written atomically.
pub fn write_json(path: &Path, v: &impl Serialize) -> Result<()> {
    let text = serde_json::to_string_pretty(v)?;
    write_atomic(path, |w| {
        use std::io::Write;
        w.write_all(text.as_bytes())?;
        w.write_all(b"\n")?;
        Ok(())
    })
}

/// Every parameter of a technique as a JSON object (numbers as numbers).
pub fn params_json(p: &Params) -> Value {
    let mut m = serde_json::Map::new();
    for (k, v) in &p.0 {
        let val = match v {
            ParamValue::Float(x) => json!(x),
            ParamValue::Int(x) => json!(x),
            ParamValue::Choice(s) => json!(s),
        };
        m.insert(k.clone(), val);
    }
    Value::Object(m)
}

/// One timed stage of a frame.
#[derive(Clone, Debug, Serialize)]
pub struct StageRow {
    /// The stage's scope name (`light 0: stencil pass (z-fail)`, …).
    pub stage: String,
    pub(crate) gpu_ms: Option<f64>,
    pub(crate) cpu_ms: Option<f64>,
}

/// A frame's timed stages as rows for the JSON, in the frame's order.
pub fn stage_rows(stages: &[StageTime]) -> Vec<StageRow> {
    stages
        .iter()
        .map(|s| StageRow {
            stage: s.name.clone(),
            gpu_ms: s.gpu_ms,
            cpu_ms: s.cpu_ms,
        })
        .collect()
}
