//! `penumbra bench reference`: speed of the CPU reference in shadow rays per second, and the
//! size of its BVH, on the default scene and the Stanford bunny.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use penumbra_reference::{Quantity, Surfaces, Tracer, trace_frame};
use penumbra_render::techniques::REGISTRY;
use penumbra_render::{Gpu, Params, Renderer, SceneGpu};
use penumbra_scene::Scene;
use serde_json::{Value, json};

/// The bunny scene, when `../shared/models/stanford-bunny.obj` can be found (beside the
/// current directory's repository, or beside the one this binary was built from).
pub fn bunny_scene_path() -> Option<PathBuf> {
    let candidates = [
        PathBuf::from("examples/bunny.toml"),
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/bunny.toml"),
    ];
    candidates.into_iter().find(|p| {
        p.exists()
            && p.parent()
                .map(|d| d.join("../../shared/models/stanford-bunny.obj").exists())
                .unwrap_or(false)
    })
}

pub struct BenchRow {
    pub scene: String,
    pub triangles: usize,
    pub build_ms: f64,
    pub bvh_mb: f64,
    pub hard_mrays: f64,
    pub area_mrays: f64,
}

/// Renders the scene's G-buffer once, then times hard and area tracing over it (best of
/// `repeats`).
pub fn bench_scene(
    gpu: &Gpu,
    scene: &Scene,
    width: u32,
    height: u32,
    samples: u32,
    repeats: u32,
) -> Result<BenchRow> {
    let renderer = Renderer::new(gpu);
    let sg = SceneGpu::new(gpu, scene);
    let none = REGISTRY
        .iter()
        .find(|t| t.name == "none")
        .expect("none is registered");
    let mut t = none.build(gpu, &renderer.layouts, &Params::default())?;
    let frame = renderer.render(gpu, &sg, t.as_mut(), width, height)?;
    let tris = scene.triangles_ws();
    let start = Instant::now();
    let tracer = Tracer::new(&tris);
    let build_ms = start.elapsed().as_secs_f64() * 1e3;
    let rate = |q: Quantity| {
        let mut best = 0.0f64;
        for _ in 0..repeats.max(1) {
            let s = Instant::now();
            let surfaces = Surfaces {
                width: width as usize,
                positions: &frame.position,
                normals: &frame.normal,
            };
            let (_, rays) = trace_frame(&tracer, &scene.lights, surfaces, q, 1, &|| {});
            best = best.max(rays as f64 / s.elapsed().as_secs_f64() * 1e-6);
        }
        best
    };
    let hard_mrays = rate(Quantity::Hard);
    let area_mrays = rate(Quantity::Area { samples });
    Ok(BenchRow {
        scene: scene.name.clone(),
        triangles: tris.len(),
        build_ms,
        bvh_mb: tracer.memory_bytes() as f64 / (1024.0 * 1024.0),
        hard_mrays,
        area_mrays,
    })
}

impl BenchRow {
    pub fn to_json(&self) -> Value {
        json!({
            "scene": self.scene,
            "triangles": self.triangles,
            "bvh_build_ms": self.build_ms,
            "bvh_mb": self.bvh_mb,
            "hard_mrays_per_s": self.hard_mrays,
            "area_mrays_per_s": self.area_mrays,
        })
    }
}
