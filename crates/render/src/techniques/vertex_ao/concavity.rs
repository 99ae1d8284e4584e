//! `ao-self`: each mesh's occlusion of itself from its one-ring (TECHNIQUES.md §6), precomputed
//! when the scene changes, no rays and no other object: an object welded by position into a
//! half-edge mesh; per vertex, the cosine between its (area-weighted, welded) normal and the
//! direction to each one-ring neighbour, the "dirt" measure. A neighbour above the tangent plane
//! at elevation e hides the directions under it: where the ring rises by e all round (a cone),
//! the cosine-weighted share of the hemisphere left open is cos² e exactly, so each neighbour
//! occludes sin² e = max(cos, 0)² and the vertex the mean of its ring's; neighbours below the
//! plane (convex) occlude nothing. Then smoothed over the one-ring (`smooth` times) and scaled
//! by `intensity`. A V-groove of walls at 45° gives 0.75 where its truth is 0.71; what lies
//! beyond the one-ring, and every other object, it cannot see by design.

use glam::Vec3;
use penumbra_reference::Falloff;
use penumbra_scene::{HalfEdgeMesh, Scene};

use super::{PerVertexAo, PerVertexValues, VIEWS, VertexAoTechnique, refined, shaders};
use crate::error::RenderError;
use crate::frame::FrameLayouts;
use crate::gpu::Gpu;
use crate::params::{ParamSet, ParamSpec, Params};
use crate::scene_gpu::object_vertices;
use crate::technique::{Reference, Scored, Technique, TechniqueInfo};
use crate::techniques::screen_ao::{AoDebug, ao_debug_help};

crate::choice! {
    /// `reach` of AoSelfParams.
    pub enum AoSelfReach {
        /// `radius`.
        Radius = "radius",
        /// `ring`.
        Ring = "ring",
    }
}

crate::param_set! {
    /// The technique's parameters.
    pub struct AoSelfParams {
        intensity: f32 = "1", Float(0.0, 8.0), "the occlusion's scale: AO = 1 - intensity x (the one-ring's mean sin² of elevation); 1 is exact for a cone";
        smooth: u32 = "1", Int(0, 16), "passes of smoothing over the one-ring (each vertex the mean of itself and its neighbours)";
        reach: AoSelfReach = "radius", Choice, "radius: each neighbour's curvature carried out to the scene's AO radius, under its falloff (a paraboloid); ring: its elevation held (a cone), blind to the radius";
        debug: AoDebug = "none", Choice, ao_debug_help!();
    }
}

/// Its declarations.
pub const PARAMS: &[ParamSpec] = AoSelfParams::SPECS;

/// `ao-self`'s registry entry: per-vertex self-occlusion, scored against the AO reference.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "ao-self",
    description: "mesh self-occlusion: per-vertex concavity of the half-edge one-ring (the dirt measure), smoothed once; no other object occludes, by design",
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
pub struct AoSelf {
    intensity: f32,
    smooth: u32,
    radius_reach: bool,
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    let p = AoSelfParams::from_params(params)?;
    let method = AoSelf {
        intensity: p.intensity,
        smooth: p.smooth,
        radius_reach: p.reach == AoSelfReach::Radius,
    };
    let debug = p.debug == AoDebug::Ao;
    Ok(Box::new(VertexAoTechnique::new(
        gpu, layouts, debug, method,
    )))
}

/// How far a neighbour's rise is taken to hold (`reach`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reach {
    /// The ring's elevation held all the way out (a cone): a neighbour at elevation e occludes
    /// sin² e, whatever the AO radius and falloff.
    Ring,
    /// The ring's curvature carried out to the AO radius (a paraboloid through the neighbour):
    /// the horizon rises with the distance, and each rise is weighted by the falloff where the
    /// surface that makes it lies.
    Radius(Falloff),
}

/// Steps of the integral over the distance in [`Reach::Radius`].
const STEPS: usize = 32;

/// The occlusion of the directions over one neighbour `d` (from the vertex) under normal `n`.
fn neighbour_occlusion(n: Vec3, d: Vec3, reach: Reach) -> f32 {
    let l = d.length();
    if l <= 0.0 {
        return 0.0;
    }
    let z = n.dot(d);
    if z <= 0.0 {
        return 0.0;
    }
    let Reach::Radius(falloff) = reach else {
        return (z / l).min(1.0).powi(2);
    };
    // The parabola h(x) = c x² through the neighbour (x its distance in the tangent plane):
    // the surface at x is seen at elevation tan e = c x, from distance s = x √(1 + (c x)²).
    let x_n = (l * l - z * z).max(0.0).sqrt();
    if x_n <= 1e-6 * l {
        return 1.0;
    }
    let c = z / (x_n * x_n);
    let r = falloff.max_distance();
    // The x where s reaches the radius: x² + c² x⁴ = r².
    let x_r = (((1.0 + 4.0 * c * c * r * r).sqrt() - 1.0) / (2.0 * c * c)).sqrt();
    let sin2 = |x: f32| {
        let t = c * x;
        t * t / (1.0 + t * t)
    };
    let mut sum = 0.0;
    for k in 0..STEPS {
        let (x0, x1) = (
            x_r * k as f32 / STEPS as f32,
            x_r * (k + 1) as f32 / STEPS as f32,
        );
        let xm = 0.5 * (x0 + x1);
        let s = xm * (1.0 + (c * xm).powi(2)).sqrt();
        sum += (sin2(x1) - sin2(x0)) * (1.0 - falloff.rho(Some(s)));
    }
    sum
}

/// The one-ring occlusion of a mesh (before smoothing and intensity) per vertex of its welded
/// half-edge mesh: the mean over the ring of each neighbour's occlusion, n the welded vertex's
/// area-weighted normal.
pub fn ring_occlusion(mesh: &HalfEdgeMesh, reach: Reach) -> Vec<f32> {
    let mut normals = vec![Vec3::ZERO; mesh.positions.len()];
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|k| mesh.positions[k as usize]);
        let n = (b - a).cross(c - a);
        for &k in t {
            normals[k as usize] += n;
        }
    }
    (0..mesh.positions.len())
        .map(|v| {
            let (p, n) = (mesh.positions[v], normals[v].normalize_or_zero());
            let ring = mesh.one_ring(v as u32);
            if ring.is_empty() {
                return 0.0;
            }
            let sum: f32 = ring
                .iter()
                .map(|&j| neighbour_occlusion(n, mesh.positions[j as usize] - p, reach))
                .sum();
            sum / ring.len() as f32
        })
        .collect()
}

/// Each vertex the mean of itself and its one-ring, `passes` times.
pub fn smoothed(mesh: &HalfEdgeMesh, mut values: Vec<f32>, passes: u32) -> Vec<f32> {
    for _ in 0..passes {
        values = (0..values.len())
            .map(|v| {
                let ring = mesh.one_ring(v as u32);
                let sum: f32 = ring.iter().map(|&j| values[j as usize]).sum();
                (values[v] + sum) / (1 + ring.len()) as f32
            })
            .collect();
    }
    values
}

/// The ambient factor of every vertex of `positions` (an object's, in world space) under
/// `indices`: welded, its ring occlusion smoothed `passes` times and scaled by `intensity`.
pub fn self_occlusion(
    positions: &[Vec3],
    indices: &[u32],
    reach: Reach,
    passes: u32,
    intensity: f32,
) -> Vec<f32> {
    let mesh = HalfEdgeMesh::build(positions, indices);
    let occlusion = smoothed(&mesh, ring_occlusion(&mesh, reach), passes);
    mesh.remap
        .iter()
        .map(|&w| (1.0 - intensity * occlusion[w as usize]).clamp(0.0, 1.0))
        .collect()
}

impl PerVertexAo for AoSelf {
    const STAGE: &'static str = "ao-self: per-vertex ao";

    fn compute(&self, scene: &Scene) -> PerVertexValues {
        let (vertices, indices) = refined(scene, 0.0);
        let reach = if self.radius_reach {
            Reach::Radius(Falloff::of_scene(scene))
        } else {
            Reach::Ring
        };
        let mut values = Vec::with_capacity(vertices.len());
        for o in &scene.objects {
            let world: Vec<Vec3> = object_vertices(o).map(|(p, _)| p).collect();
            values.extend(self_occlusion(
                &world,
                &o.mesh.indices,
                reach,
                self.smooth,
                self.intensity,
            ));
        }
        PerVertexValues {
            note: format!(
                "ao-self: {} vertices of {} objects from their one-rings",
                vertices.len(),
                scene.objects.len()
            ),
            vertices,
            indices,
            values,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fan of `k` triangles round an apex at the origin, its ring at radius 1 and height `h`,
    /// wound so that the faces' normals point up (+y).
    fn cone(k: usize, h: f32) -> (Vec<Vec3>, Vec<u32>) {
        let mut p = vec![Vec3::ZERO];
        for i in 0..k {
            let a = std::f32::consts::TAU * i as f32 / k as f32;
            p.push(Vec3::new(a.cos(), h, a.sin()));
        }
        let mut idx = Vec::new();
        for i in 0..k as u32 {
            idx.extend([0, 1 + (i + 1) % k as u32, 1 + i]);
        }
        (p, idx)
    }

    /// A funnel's apex (the ring at elevation e all round) leaves cos² e of the cosine-weighted
    /// hemisphere open: the closed form, to float rounding.
    #[test]
    fn a_cones_apex_sees_cos_squared_of_its_elevation() {
        for h in [0.2f32, 0.5, 1.0, 2.0] {
            let (p, idx) = cone(12, h);
            let ao = self_occlusion(&p, &idx, Reach::Ring, 0, 1.0);
            let e = h.atan2(1.0);
            assert!(
                (ao[0] - e.cos().powi(2)).abs() < 1e-5,
                "h {h}: {} vs {}",
                ao[0],
                e.cos().powi(2)
            );
        }
    }

    /// A convex apex (the ring below its tangent plane) and a flat one occlude nothing.
    #[test]
    fn convex_and_flat_vertices_are_open() {
        for h in [-1.0f32, 0.0] {
            let (p, idx) = cone(8, h);
            assert_eq!(
                self_occlusion(&p, &idx, Reach::Ring, 0, 1.0)[0],
                1.0,
                "h {h}"
            );
        }
    }

    /// Seam vertices (the same position twice) get one value: the mesh is welded first, so a
    /// split vertex sees its whole ring.
    #[test]
    fn split_vertices_share_their_welded_value() {
        let (mut p, mut idx) = cone(8, 0.5);
        // Split the apex: the second half of the fan uses a copy of it.
        p.push(Vec3::ZERO);
        let copy = p.len() as u32 - 1;
        for t in idx.chunks_exact_mut(3).skip(4) {
            t[0] = copy;
        }
        let ao = self_occlusion(&p, &idx, Reach::Ring, 0, 1.0);
        let e = 0.5f32.atan2(1.0);
        assert_eq!(ao[0], ao[copy as usize]);
        assert!((ao[0] - e.cos().powi(2)).abs() < 1e-5);
    }
}
