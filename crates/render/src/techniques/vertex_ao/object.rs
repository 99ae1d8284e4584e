//! `ao-object`: object-space obscurance baked per vertex (TECHNIQUES.md §6). At load time (when
//! the scene changes, never per frame) each vertex casts `samples` cosine-weighted rays with the
//! reference's own BVH and falloff ρ, over the scene's AO radius, from its position along its
//! normal: the reference's estimator, at the vertices instead of the pixels. `simplify` < 1
//! bakes against occluders simplified by meshoptimizer (each object welded by position, then
//! reduced to that share of its triangles), the lecture's "simplified occluder geometry loses
//! little". The bake's time and the occluders' triangle count are in `--verbose`.

use glam::Vec3;
use penumbra_reference::{Falloff, Tracer};
use penumbra_scene::{HalfEdgeMesh, Scene};
use rayon::prelude::*;

use super::{PerVertexAo, PerVertexValues, VIEWS, VertexAoTechnique, refined, shaders};
use crate::error::RenderError;
use crate::frame::FrameLayouts;
use crate::gpu::Gpu;
use crate::params::{ParamSet, ParamSpec, Params};
use crate::scene_gpu::object_vertices;
use crate::technique::{Reference, Scored, Technique, TechniqueInfo};
use crate::techniques::screen_ao::{AoDebug, ao_debug_help};

/// How far a baked vertex's rays start along its normal, as a fraction of the scene's bounding-box
/// diagonal (1.4 mm in the 14 m default scene: the reference's own offset before its origins
/// became geometric).
pub const VERTEX_LIFT: f32 = 1e-4;

crate::param_set! {
    /// The technique's parameters.
    pub struct AoObjectParams {
        samples: u32 = "256", Int(1, 4096), "cosine-weighted rays per vertex";
        simplify: f32 = "1", Float(0.01, 1.0), "the share of each object's triangles the occluders keep (meshoptimizer); 1: the scene itself";
        debug: AoDebug = "none", Choice, ao_debug_help!();
    }
}

/// Its declarations.
pub const PARAMS: &[ParamSpec] = AoObjectParams::SPECS;

/// `ao-object`'s registry entry: obscurance baked per vertex at load time, scored against the
/// AO reference.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "ao-object",
    description: "object-space AO: obscurance baked per vertex with the reference's BVH and falloff at load time, optionally against meshopt-simplified occluders",
    reference: Reference::Ao,
    scored: Scored::Surfaces,
    samples_choose_reference: false,
    zone_note: None,
    params: PARAMS,
    create,
    shaders,
    structs: &[],
    views: VIEWS,
};

/// The method's settings (its parameters).
pub struct AoObject {
    samples: u32,
    simplify: f32,
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    let p = AoObjectParams::from_params(params)?;
    let method = AoObject {
        samples: p.samples,
        simplify: p.simplify,
    };
    let debug = p.debug == AoDebug::Ao;
    Ok(Box::new(VertexAoTechnique::new(
        gpu, layouts, debug, method,
    )))
}

/// The scene's triangles in world space, each object reduced to `share` of its triangles by
/// meshoptimizer after welding its vertices by position (seams would otherwise pin it).
pub fn occluders(scene: &Scene, share: f32) -> Vec<[Vec3; 3]> {
    let mut out = Vec::new();
    for o in &scene.objects {
        let world: Vec<Vec3> = object_vertices(o).map(|(p, _)| p).collect();
        if share >= 1.0 {
            out.extend(
                o.mesh
                    .indices
                    .chunks_exact(3)
                    .map(|t| [0, 1, 2].map(|k| world[t[k] as usize])),
            );
            continue;
        }
        let welded = HalfEdgeMesh::build(&world, &o.mesh.indices);
        let indices: Vec<u32> = welded.triangles.iter().flatten().copied().collect();
        let target = ((welded.triangles.len() as f32 * share).round() as usize).max(1) * 3;
        let kept = simplified(&welded.positions, &indices, target);
        out.extend(
            kept.chunks_exact(3)
                .map(|t| [0, 1, 2].map(|k| welded.positions[t[k] as usize])),
        );
    }
    out
}

/// meshoptimizer's edge-collapse simplifier towards `target` indices; where the topology stops
/// it well above the target (borders, small parts), its sloppy simplifier, which ignores it.
fn simplified(positions: &[Vec3], indices: &[u32], target: usize) -> Vec<u32> {
    let bytes: &[u8] = bytemuck::cast_slice(positions);
    let Ok(adapter) = meshopt::VertexDataAdapter::new(bytes, 12, 0) else {
        return indices.to_vec();
    };
    let kept = meshopt::simplify(
        indices,
        &adapter,
        target,
        1.0,
        meshopt::SimplifyOptions::None,
        None,
    );
    if kept.len() <= target + target / 2 {
        return kept;
    }
    meshopt::simplify_sloppy(indices, &adapter, target, 1.0, None)
}

impl PerVertexAo for AoObject {
    const STAGE: &'static str = "ao-object: per-vertex ao";

    fn compute(&self, scene: &Scene) -> PerVertexValues {
        let falloff = Falloff::of_scene(scene);
        let radius = falloff.max_distance();
        let tris = occluders(scene, self.simplify);
        let tracer = Tracer::new(&tris);
        let (vertices, indices) = refined(scene, 0.5 * radius);
        let samples = self.samples;
        // A vertex lies on several facets at once and its normal is the smooth one, so the
        // truth's geometric origin (one facet's plane) does not exist there: its rays start
        // lifted along the vertex normal by VERTEX_LIFT of the scene's diagonal, clear of the
        // facets around it that bend below that normal.
        let lift = VERTEX_LIFT * tracer.bounds.extent().length();
        let values: Vec<f32> = vertices
            .par_iter()
            .enumerate()
            .map(|(i, v)| {
                let (p, n) = (Vec3::from(v.position_ws), Vec3::from(v.normal_ws));
                tracer.ambient_occlusion(p + n * lift, n, falloff, samples, i as u64)
            })
            .collect();
        let total: usize = scene.objects.iter().map(|o| o.mesh.indices.len() / 3).sum();
        PerVertexValues {
            note: format!(
                "ao-object: baked {} vertices x {samples} rays against {} of {total} triangles",
                vertices.len(),
                tris.len()
            ),
            vertices,
            indices,
            values,
        }
    }
}
