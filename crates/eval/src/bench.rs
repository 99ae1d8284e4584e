//! `penumbra bench reference`: speed of the CPU reference in shadow rays per second, and the
//! size of its BVH, on the default scene and the Stanford bunny, beside the same rays cast on
//! the GPU by `ray-traced` (its compute BVH walk) in the same run.
//! `penumbra bench volumes`: the cost of `shadow-volumes` per light (silhouettes, extrusion on
//! the CPU and on the GPU, the stencil pass), on the bunny.
//! [`frame_loop`]: a steady-state loop of frames without read-back (`render --frames`).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use penumbra_reference::{Area, Hard, Surfaces, Tracer, trace_frame};
use penumbra_render::silhouette::{AdjacencyMesh, LightSource, silhouettes};
use penumbra_render::techniques::shadow_volumes;
use penumbra_render::techniques::shadow_volumes::geometry::{Extrusion, Nudge, extrude_cpu};
use penumbra_render::{Created, FrameRequest, Gpu, Renderer, SceneGpu, Technique, View};
use penumbra_scene::Scene;
use serde::Serialize;
use serde_json::{Value, json};

use crate::given::GivenVisibility;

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

/// One scene's figures from `penumbra bench reference`: the CPU reference's BVH and its shadow
/// rays per second (best of the repeats), beside `ray-traced`'s on the GPU.
pub struct BenchRow {
    /// The scene's name.
    pub scene: String,
    /// Triangles in the scene (world space), all of which go into the BVH.
    pub triangles: usize,
    /// Wall time to build the reference's BVH, in milliseconds.
    pub build_ms: f64,
    /// The BVH's memory, in MiB.
    pub bvh_mb: f64,
    /// Hard visibility on the CPU: millions of shadow rays per second (one ray per surface
    /// pixel and light, to the light's centre).
    pub hard_mrays: f64,
    /// Area visibility on the CPU: millions of shadow rays per second (`samples` rays per
    /// surface pixel and light).
    pub area_mrays: f64,
    /// The same rays cast by `ray-traced` on the GPU (its compute BVH walk), from the same
    /// surface points: Mrays/s over the trace pass's GPU time (best of the repeats).
    pub gpu_hard_mrays: Option<f64>,
    /// The same for the area rays (`ray-traced` at `samples` per pixel and light); None
    /// without GPU timestamps.
    pub gpu_area_mrays: Option<f64>,
}

/// `ray-traced`'s rays per second on the GPU at `samples` per pixel and light: rays cast (every
/// surface pixel, each light, `samples` each) over the trace pass's GPU time, best of `repeats`
/// timed frames after a first that builds the BVH and the pipelines. None without timestamps.
fn gpu_mrays(
    gpu: &Gpu,
    renderer: &mut Renderer,
    sg: &SceneGpu,
    view: &View,
    rays: u64,
    samples: u32,
    repeats: u32,
) -> Result<Option<f64>> {
    let info = penumbra_render::find_technique("ray-traced")?;
    let params = info.params_from(&[format!("samples={samples}")])?;
    let mut t = info.build(gpu, &renderer.layouts, &params)?;
    renderer.render(gpu, sg, view, t.as_mut(), &FrameRequest::TIMED)?;
    let mut best: Option<f64> = None;
    for _ in 0..repeats.max(1) {
        let f = renderer.render(gpu, sg, view, t.as_mut(), &FrameRequest::TIMED)?;
        let ms = f
            .stages
            .iter()
            .find(|s| s.name == "ray-traced: rays")
            .and_then(|s| s.gpu_ms)
            .filter(|&ms| ms > 0.0);
        if let Some(ms) = ms {
            let rate = rays as f64 * samples as f64 / (ms * 1e-3) * 1e-6;
            best = Some(best.map_or(rate, |b: f64| b.max(rate)));
        }
    }
    Ok(best)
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
    rays_out: RaysOut,
) -> Result<BenchRow> {
    let mut renderer = Renderer::new(gpu);
    let sg = SceneGpu::new(gpu, scene);
    let view = View::of_scene(scene, width, height);
    let mut lit = GivenVisibility::lit((width * height) as usize, scene.lights.len());
    let frame = renderer.render(gpu, &sg, &view, &mut lit, &FrameRequest::EVERYTHING)?;
    let tris = scene.triangles_ws();
    let start = Instant::now();
    let tracer = Tracer::new(&tris);
    let build_ms = start.elapsed().as_secs_f64() * 1e3;
    let geometric = crate::session::geometric_surfaces(&tris, &view, &frame);
    let surfaces = geometric.surfaces(width as usize);
    let lights = &scene.lights;
    if let Some(path) = rays_out.hard {
        let groups = ray_groups(&tracer, &scene.lights, surfaces, None);
        write_rays(path, scene, &tracer, &tris, &groups, "hard")?;
    }
    if let Some(path) = rays_out.area {
        let groups = ray_groups(&tracer, &scene.lights, surfaces, Some((samples, 1)));
        write_rays(path, scene, &tracer, &tris, &groups, "area")?;
    }
    // Best rate of at least `repeats` runs, more while under a second has been spent (up to
    // 200): a hard frame of the bunny is ~4 ms, so a few runs alone would mostly time the
    // threads waking up; Embree's figure beside it (docs/BENCHMARKS.md) is a best of 30.
    let best = |trace: &dyn Fn() -> u64| {
        let (mut best, start, mut runs) = (0.0f64, Instant::now(), 0u32);
        while runs < repeats.max(1) || (start.elapsed().as_secs_f64() < 1.0 && runs < 200) {
            let s = Instant::now();
            let rays = trace();
            best = best.max(rays as f64 / s.elapsed().as_secs_f64() * 1e-6);
            runs += 1;
        }
        best
    };
    let hard_mrays = best(&|| trace_frame(&tracer, surfaces, &Hard { lights }, &|| {}).1);
    let area = Area {
        lights,
        samples,
        seed: 1,
    };
    let area_mrays = best(&|| trace_frame(&tracer, surfaces, &area, &|| {}).1);
    let surface = frame.position.iter().filter(|p| !p[0].is_nan()).count() as u64;
    let rays = surface * lights.len() as u64;
    let gpu_hard_mrays = gpu_mrays(gpu, &mut renderer, &sg, &view, rays, 1, repeats)?;
    let gpu_area_mrays = gpu_mrays(gpu, &mut renderer, &sg, &view, rays, samples, repeats)?;
    Ok(BenchRow {
        scene: scene.name.clone(),
        triangles: tris.len(),
        build_ms,
        bvh_mb: tracer.memory_bytes() as f64 / (1024.0 * 1024.0),
        hard_mrays,
        area_mrays,
        gpu_hard_mrays,
        gpu_area_mrays,
    })
}

/// Where `bench reference` writes the rays it traces, for timing another tracer on exactly
/// them: the hard shadow rays (`--rays-out`) and the area-light sample rays
/// (`--area-rays-out`).
#[derive(Clone, Copy, Default)]
pub struct RaysOut<'a> {
    /// Where to write the hard shadow rays (one per surface pixel and light); None: not written.
    pub hard: Option<&'a std::path::Path>,
    /// Where to write the area-light sample rays (`samples` per surface pixel and light); None:
    /// not written.
    pub area: Option<&'a std::path::Path>,
}

/// The reference's rays in groups of at most 16: per 4 × 4 block of pixels (blocks in rows,
/// pixels within a block in rows), per light, the block's rays to the light's centre (hard),
/// or for each sample index the block's rays of that sample (area, `samples` > 1). A group is
/// what a 16-wide packet call of another tracer takes. Pixels whose facet hides the light
/// (and area samples below the facet's plane) cast no ray.
pub fn ray_groups(
    tracer: &Tracer,
    lights: &[penumbra_scene::Light],
    surfaces: Surfaces,
    area_samples: Option<(u32, u64)>,
) -> Vec<Vec<[f32; 7]>> {
    use glam::Vec3;
    let w = surfaces.width.max(1);
    let h = surfaces.positions.len() / w;
    let mut groups: Vec<Vec<[f32; 7]>> = Vec::new();
    for by in (0..h).step_by(4) {
        for bx in (0..w).step_by(4) {
            let pixels: Vec<usize> = (by..(by + 4).min(h))
                .flat_map(|y| (bx..(bx + 4).min(w)).map(move |x| y * w + x))
                .filter(|&i| surfaces.positions[i][0].is_finite())
                .collect();
            for (l, light) in lights.iter().enumerate() {
                let at = |i: usize| {
                    (
                        Vec3::from(surfaces.positions[i]),
                        Vec3::from(surfaces.normals[i]),
                    )
                };
                let ray = |o: Vec3, d: Vec3, t: f32| [o.x, o.y, o.z, d.x, d.y, d.z, t];
                let hard = |i: usize| {
                    let (p, n) = at(i);
                    penumbra_reference::lights::hard_ray(light, p, n, tracer.far)
                        .ok()
                        .map(|(o, d, t)| ray(o, d, t))
                };
                let Some((samples, seed)) = area_samples else {
                    groups.push(pixels.iter().filter_map(|&i| hard(i)).collect());
                    continue;
                };
                let mut cones: Vec<_> = pixels
                    .iter()
                    .filter_map(|&i| {
                        let (p, n) = at(i);
                        let seed = penumbra_reference::pixel_seed(seed, i, l);
                        penumbra_reference::lights::EmitterCone::new(light, p, n, samples, seed)
                    })
                    .collect();
                for i in 0..samples {
                    groups.push(
                        cones
                            .iter_mut()
                            .filter_map(|c| {
                                let o = c.origin;
                                c.sample(i, samples, tracer.far).map(|(d, t)| ray(o, d, t))
                            })
                            .collect(),
                    );
                }
            }
        }
    }
    groups.retain(|g| !g.is_empty());
    groups
}

/// `bench reference --rays-out FILE` (or `--area-rays-out`): the rays of [`ray_groups`]
/// (7 little-endian f32 per ray: origin, unit direction, t_max) into FILE, each group's size
/// (u32) into FILE.groups, the scene's triangles (9 f32 each, world space) into
/// FILE.triangles, and a JSON header saying so into FILE.json, so that another tracer can be
/// timed on exactly these rays. Each file is written to a temporary name and renamed.
pub fn write_rays(
    path: &std::path::Path,
    scene: &Scene,
    tracer: &Tracer,
    tris: &[[glam::Vec3; 3]],
    groups: &[Vec<[f32; 7]>],
    kind: &str,
) -> Result<u64> {
    use std::io::Write;
    let rays: Vec<f32> = groups.iter().flatten().flatten().copied().collect();
    let sizes: Vec<u32> = groups.iter().map(|g| g.len() as u32).collect();
    let count = (rays.len() / 7) as u64;
    let occluded = rays
        .chunks_exact(7)
        .filter(|r| {
            let v = |i: usize| glam::Vec3::new(r[i], r[i + 1], r[i + 2]);
            tracer.occluded(v(0), v(3), r[6])
        })
        .count();
    penumbra_metrics::write_atomic(path, |w| {
        w.write_all(bytemuck::cast_slice(&rays))?;
        Ok(())
    })?;
    let beside = |suffix: &str| {
        let mut p = path.as_os_str().to_owned();
        p.push(suffix);
        std::path::PathBuf::from(p)
    };
    penumbra_metrics::write_atomic(&beside(".groups"), |w| {
        w.write_all(bytemuck::cast_slice(&sizes))?;
        Ok(())
    })?;
    let flat: Vec<f32> = tris.iter().flatten().flat_map(|v| v.to_array()).collect();
    let tri_path = beside(".triangles");
    penumbra_metrics::write_atomic(&tri_path, |w| {
        w.write_all(bytemuck::cast_slice(&flat))?;
        Ok(())
    })?;
    let name = |p: &std::path::Path| p.file_name().map(|f| f.to_string_lossy().into_owned());
    crate::output::write_json(
        &beside(".json"),
        &json!({
            "scene": scene.name,
            "kind": kind,
            "rays": count,
            "ray_layout": ["origin.x", "origin.y", "origin.z", "dir.x", "dir.y", "dir.z", "t_max"],
            "ray_format": "little-endian f32, 7 per ray; occluded if any triangle is hit at 0 < t < t_max",
            "groups": sizes.len(),
            "groups_file": name(&beside(".groups")),
            "group_format": "little-endian u32 per group: its ray count (<= 16), in file order; a group is one 4x4 pixel block's rays to one light (hard) or for one sample index (area)",
            "triangles": tris.len(),
            "triangles_file": name(&tri_path),
            "triangle_format": "little-endian f32, 9 per triangle (v0, v1, v2 world xyz)",
            "origin": crate::session::ORIGIN,
            "occluded": occluded,
            "occluded_by": "penumbra's reference, one ray at a time (another tracer should agree up to edge grazes)",
        }),
    )?;
    Ok(count)
}

impl BenchRow {
    /// The row as the JSON object `bench reference --json` writes (rates in Mrays/s, the BVH's
    /// build time in ms and its size in MiB; a missing GPU rate is null).
    pub fn to_json(&self) -> Value {
        json!({
            "scene": self.scene,
            "triangles": self.triangles,
            "bvh_build_ms": self.build_ms,
            "bvh_mb": self.bvh_mb,
            "hard_mrays_per_s": self.hard_mrays,
            "area_mrays_per_s": self.area_mrays,
            "gpu_hard_mrays_per_s": self.gpu_hard_mrays,
            "gpu_area_mrays_per_s": self.gpu_area_mrays,
        })
    }
}

/// One light's figures from `penumbra bench volumes`.
pub struct VolumeBenchRow {
    /// The light's index in the scene.
    pub light: usize,
    /// The light's kind by name (`point`, `spot`, `directional`, …).
    pub light_kind: &'static str,
    /// The stencil method the technique chose for this light (`z-pass` or `z-fail`), as its stage
    /// name says; `?` when no stencil stage was timed.
    pub method: String,
    /// Triangles that cast a volume for this light (under the hard volumes' rule), as the
    /// silhouette search found them.
    pub casting_triangles: usize,
    /// Silhouette edges the extrusion emitted, each a side quad (a two-sided object's edges
    /// count twice).
    pub silhouette_edges: usize,
    /// Triangles of the CPU-extruded shadow volume, sides and caps together.
    pub volume_triangles: usize,
    /// Median CPU times: the silhouette search alone, and search plus extrusion.
    pub cpu_silhouette_ms: f64,
    /// Median CPU time of the silhouette search and the extrusion together, in milliseconds.
    pub cpu_extrusion_ms: f64,
    /// Median GPU times (timestamps): the compute extrusion, and the stencil pass.
    pub gpu_extrusion_ms: Option<f64>,
    /// Median GPU time of the light's stencil pass, in milliseconds; None without timestamps.
    pub stencil_ms: Option<f64>,
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v[v.len() / 2])
}

/// `shadow-volumes` on one scene, per light: the CPU silhouette search and extrusion (timed
/// here, `frames` times), the GPU extrusion and the stencil pass (the technique's timestamps
/// over `frames` rendered frames with `extrusion=gpu`). Medians.
pub fn bench_volumes(
    gpu: &Gpu,
    scene: &Scene,
    width: u32,
    height: u32,
    frames: u32,
    sets: &[String],
) -> Result<Vec<VolumeBenchRow>> {
    let mut renderer = Renderer::new(gpu);
    let sg = SceneGpu::new(gpu, scene);
    let view = View::of_scene(scene, width, height);
    let info = &shadow_volumes::INFO;
    let mut sets = sets.to_vec();
    sets.push("extrusion=gpu".into());
    let params = info.params_from(&sets)?;
    let mut t = info.build(gpu, &renderer.layouts, &params)?;
    let mut stages: std::collections::BTreeMap<String, Vec<f64>> = Default::default();
    // warm-up: pipelines, buffers
    renderer.render(gpu, &sg, &view, t.as_mut(), &FrameRequest::TIMED)?;
    for _ in 0..frames.max(1) {
        let f = renderer.render(gpu, &sg, &view, t.as_mut(), &FrameRequest::TIMED)?;
        for s in f.stages {
            if let Some(ms) = s.gpu_ms {
                stages.entry(s.name).or_default().push(ms);
            }
        }
    }
    let mesh = AdjacencyMesh::build(scene);
    let (near, _) = scene.camera.clip_planes(&sg.bounds_ws);
    let nudge = Nudge::for_camera(
        scene.camera.position_ws,
        near,
        sg.bounds_ws.extent().length(),
    );
    let mut rows = Vec::new();
    for (l, light) in scene.lights.iter().enumerate() {
        let src = LightSource::of(light);
        let (mut sil_ms, mut ext_ms) = (Vec::new(), Vec::new());
        let (mut casting, mut extrusion) = (0, Default::default());
        for _ in 0..frames.max(1) {
            let s = Instant::now();
            casting = silhouettes(&mesh, src).len();
            sil_ms.push(s.elapsed().as_secs_f64() * 1e3);
            let s = Instant::now();
            extrusion = extrude_cpu(&mesh, src, &nudge);
            ext_ms.push(s.elapsed().as_secs_f64() * 1e3);
        }
        let extrusion: Extrusion = extrusion;
        let find = |prefix: &str| {
            stages
                .iter()
                .find(|(k, _)| k.starts_with(prefix))
                .map(|(k, v)| (k.clone(), median(v.clone())))
        };
        let gpu_extrusion_ms = find(&format!("light {l}: extrusion")).and_then(|(_, m)| m);
        let stencil = find(&format!("light {l}: stencil pass"));
        let method = stencil
            .as_ref()
            .and_then(|(k, _)| k.split('(').nth(1))
            .map(|m| m.trim_end_matches(')').to_string())
            .unwrap_or_else(|| "?".into());
        rows.push(VolumeBenchRow {
            light: l,
            light_kind: light.kind.name(),
            method,
            casting_triangles: casting,
            silhouette_edges: extrusion.silhouette_edges,
            volume_triangles: (extrusion.sides.len() + extrusion.caps.len()) / 3,
            cpu_silhouette_ms: median(sil_ms).unwrap_or(0.0),
            cpu_extrusion_ms: median(ext_ms).unwrap_or(0.0),
            gpu_extrusion_ms,
            stencil_ms: stencil.and_then(|(_, m)| m),
        });
    }
    Ok(rows)
}

impl VolumeBenchRow {
    /// The row as one entry of the `lights` array `bench volumes --json` writes (times in ms,
    /// a missing GPU time null).
    pub fn to_json(&self) -> Value {
        json!({
            "light": self.light,
            "light_kind": self.light_kind,
            "method": self.method,
            "casting_triangles": self.casting_triangles,
            "silhouette_edges": self.silhouette_edges,
            "volume_triangles": self.volume_triangles,
            "cpu_silhouette_ms": self.cpu_silhouette_ms,
            "cpu_silhouette_and_extrusion_ms": self.cpu_extrusion_ms,
            "gpu_extrusion_ms": self.gpu_extrusion_ms,
            "stencil_pass_ms": self.stencil_ms,
        })
    }
}

/// What a steady-state loop measured.
#[derive(Clone, Debug, Serialize)]
pub struct LoopStats {
    /// Timed frames in the loop (the untimed first frame not counted).
    pub frames: u32,
    /// Medians over the loop's frames: wall time from submission to the GPU's end, in ms.
    pub wall_ms: f64,
    /// Median GPU time of the whole frame (timestamps), in ms; None without timestamps.
    pub gpu_ms: Option<f64>,
    /// Buffers, textures and bind groups created after the first frame.
    pub created_after_first: CreatedJson,
}

/// GPU objects created between two points of a run, as [`LoopStats`] serialises them: a
/// steady-state loop should create none.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct CreatedJson {
    /// Buffers created.
    pub buffers: u64,
    /// Textures created.
    pub textures: u64,
    /// Bind groups created.
    pub bind_groups: u64,
}

fn since(a: Created, b: Created) -> CreatedJson {
    CreatedJson {
        buffers: b.buffers - a.buffers,
        textures: b.textures - a.textures,
        bind_groups: b.bind_groups - a.bind_groups,
    }
}

/// `frames` frames without read-back, each timed (wall time to the GPU's end, GPU time of the
/// whole frame from timestamps), after one untimed first frame.
pub fn frame_loop(
    gpu: &Gpu,
    renderer: &mut Renderer,
    scene: &SceneGpu,
    view: &View,
    technique: &mut dyn Technique,
    frames: u32,
) -> Result<LoopStats> {
    renderer.render(gpu, scene, view, technique, &FrameRequest::TIMED)?;
    let before = gpu.created();
    let (mut wall, mut gpu_ms) = (Vec::new(), Vec::new());
    for _ in 0..frames {
        let f = renderer.render(gpu, scene, view, technique, &FrameRequest::TIMED)?;
        wall.push(f.wall_ms);
        gpu_ms.extend(f.frame_gpu_ms);
    }
    Ok(LoopStats {
        frames,
        wall_ms: median(wall).unwrap_or(0.0),
        gpu_ms: median(gpu_ms),
        created_after_first: since(before, gpu.created()),
    })
}
