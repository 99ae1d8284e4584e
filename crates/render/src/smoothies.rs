//! Smoothies' geometry on the CPU (Chan & Durand 2003; the `smoothies` technique is built on it):
//! each silhouette edge, as the light's centre sees it, becomes a quad leaning outwards from
//! the occluder across the light's rays, `width` world units wide at the occluder, with α
//! rising from 0 on the edge to 1 on its outer side; at each silhouette vertex a corner quad
//! joins the two edges' quads. Rasterised from the light into a smoothie buffer (depth and α),
//! they give a receiver at depth r behind a smoothie at depth b the visibility
//! α' = clamp(α / (1 − b/r), 0, 1): the outer penumbra, widening with the receiver's distance.

use std::collections::HashMap;

use glam::Vec3;

use crate::silhouette::LightSource;

/// One vertex of a smoothie triangle: where it is, and the smoothie's α there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothieVertex {
    /// World-space position.
    pub position: Vec3,
    /// The smoothie's α: 0 on the silhouette edge, rising to 1 (or the cut) at its outer edge.
    pub alpha: f32,
}

/// The direction across the light's ray at `v` that points away from the occluder, for an
/// edge `a → b` counter-clockwise as seen from the light (the lit triangle's winding: the
/// occluder lies to the left of travel as the light sees it).
pub fn outward(light: LightSource, v: Vec3, a: Vec3, b: Vec3) -> Option<Vec3> {
    light.away(v).cross(b - a).try_normalize()
}

/// The smoothie triangles of `edges` (pairs of points, counter-clockwise as the light sees
/// them): a quad per edge and, where two edges meet, a corner quad between their outward
/// directions. `width`: the smoothie's width at the occluder, world units.
pub fn smoothies(light: LightSource, edges: &[(Vec3, Vec3)], width: f32) -> Vec<SmoothieVertex> {
    smoothies_cut(light, edges, width, |_| 1.0)
}

/// [`smoothies`] cut short: at silhouette vertex v the smoothie reaches only `cut(v)` ∈ [0, 1]
/// of its width, with α `cut(v)` at its outer edge (the same ramp, stopped early). Where no
/// receiver lies deep enough behind v to see α' below 1 past that point, the cut changes nothing
/// but the fill.
pub fn smoothies_cut(
    light: LightSource,
    edges: &[(Vec3, Vec3)],
    width: f32,
    cut: impl Fn(Vec3) -> f32,
) -> Vec<SmoothieVertex> {
    let vert = |p: Vec3, alpha: f32| SmoothieVertex { position: p, alpha };
    let mut out = Vec::new();
    let mut quad = |p: [Vec3; 4], alpha: [f32; 4]| {
        // p0 p1 on the silhouette, p2 p3 outside: two triangles.
        for i in [0, 1, 2, 0, 2, 3] {
            out.push(vert(p[i], alpha[i]));
        }
    };
    for &(a, b) in edges {
        let (Some(oa), Some(ob)) = (outward(light, a, a, b), outward(light, b, a, b)) else {
            continue;
        };
        let (ca, cb) = (cut(a).clamp(0.0, 1.0), cut(b).clamp(0.0, 1.0));
        quad(
            [a, b, b + ob * (width * cb), a + oa * (width * ca)],
            [0.0, 0.0, cb, ca],
        );
    }
    // Corners: where an edge ends at a vertex another starts from (edges by their start).
    let key = |p: Vec3| p.to_array().map(f32::to_bits);
    let mut starting: HashMap<[u32; 3], Vec<usize>> = HashMap::new();
    for (i, &(a, _)) in edges.iter().enumerate() {
        starting.entry(key(a)).or_default().push(i);
    }
    for &(a0, b0) in edges {
        for &j in starting.get(&key(b0)).map_or(&[][..], Vec::as_slice) {
            let (a1, b1) = edges[j];
            let v = b0;
            let (Some(o0), Some(o1)) = (outward(light, v, a0, b0), outward(light, v, a1, b1))
            else {
                continue;
            };
            // Only a convex corner leaves a gap between the two quads to fill.
            if light.away(v).dot(o0.cross(o1)) >= 0.0 {
                continue;
            }
            let mid = (o0 + o1).normalize_or(o0);
            // The mid point lies on the outer edge of a square corner: 1 / cos of half the turn.
            let c = cut(v).clamp(0.0, 1.0);
            let (w, reach) = (width * c, width * c / mid.dot(o0).max(0.5));
            quad([v, v, v + o1 * w, v + mid * reach], [0.0, 0.0, c, c]);
            quad([v, v, v + mid * reach, v + o0 * w], [0.0, 0.0, c, c]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A square 2 × 2 at height 1 lit from straight above, its outline counter-clockwise as
    /// seen from the light (looking down −y: x right, z down the view, so counter-clockwise is
    /// x → −z).
    fn square() -> Vec<(Vec3, Vec3)> {
        let c = [
            Vec3::new(-1.0, 1.0, 1.0),
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(1.0, 1.0, -1.0),
            Vec3::new(-1.0, 1.0, -1.0),
        ];
        (0..4).map(|i| (c[i], c[(i + 1) % 4])).collect()
    }

    #[test]
    fn smoothies_frame_the_outline_outside_it() {
        let light = LightSource::Directional(Vec3::NEG_Y);
        let width = 0.1;
        let tris = smoothies(light, &square(), width);
        // Four edge quads and four corners of two quads each: 12 quads, 24 triangles.
        assert_eq!(tris.len(), 12 * 6);
        let mut area = 0.0;
        for t in tris.chunks(3) {
            let (p0, p1, p2) = (t[0].position, t[1].position, t[2].position);
            area += 0.5 * (p1 - p0).cross(p2 - p0).length();
            for v in t {
                // In the plane of the square, never inside it, never beyond the frame.
                let p = v.position;
                assert!((p.y - 1.0).abs() < 1e-6);
                let inside = p.x.abs() < 1.0 - 1e-5 && p.z.abs() < 1.0 - 1e-5;
                assert!(!inside, "{p} lies over the occluder");
                let out = (p.x.abs() - 1.0).max(0.0).hypot((p.z.abs() - 1.0).max(0.0));
                let on_frame = p.x.abs().max(p.z.abs()) - 1.0;
                assert!(
                    on_frame <= width + 1e-5 && out <= width * 1.42,
                    "{p} beyond the frame"
                );
                // α is 0 on the outline and 1 on the frame's outer side.
                let expect = if on_frame.abs() < 1e-5 { 0.0 } else { 1.0 };
                assert_eq!(v.alpha, expect, "{p}");
            }
        }
        // The frame: four sides 2 × 0.1 and four square corners 0.1 × 0.1.
        let expected = 4.0 * 2.0 * width + 4.0 * width * width;
        assert!((area - expected).abs() < 1e-4, "{area} vs {expected}");
    }

    #[test]
    fn under_a_point_light_the_quads_lean_across_its_rays() {
        let l = Vec3::new(0.3, 5.0, -0.2);
        let light = LightSource::Point(l);
        for (a, b) in square() {
            let o = outward(light, a, a, b).expect("an edge");
            assert!(o.dot(a - l).abs() < 1e-5, "across the ray");
            assert!(o.dot(b - a).abs() < 1e-5, "across the edge");
            // Away from the square's centre, as the light sees it.
            assert!(o.dot(a - Vec3::new(0.0, 1.0, 0.0)) > 0.0);
        }
    }

    /// The half-edge silhouettes come in the winding `outward` expects: a cube's smoothies
    /// under a light straight above frame its top face, outside it.
    #[test]
    fn a_cubes_silhouette_gets_its_smoothies_outside() {
        use crate::silhouette::{AdjacencyMesh, silhouette_edges};
        use penumbra_scene::{Mesh, Object};
        let mut scene = penumbra_scene::load_scene("default").expect("default");
        scene.objects = vec![Object {
            name: "cube".into(),
            mesh: std::sync::Arc::new(Mesh::cuboid(Vec3::ONE, 1)),
            transform: glam::Mat4::IDENTITY,
            color: Vec3::ONE,
        }];
        let mesh = AdjacencyMesh::build(&scene);
        let light = LightSource::Point(Vec3::new(0.0, 5.0, 0.0));
        let at = |i: u32| Vec3::from_slice(&mesh.positions[i as usize][..3]);
        let edges: Vec<(Vec3, Vec3)> = silhouette_edges(&mesh, light)
            .iter()
            .map(|e| (at(e.a), at(e.b)))
            .collect();
        let tris = smoothies(light, &edges, 0.05);
        assert_eq!(tris.len(), 12 * 6);
        for v in &tris {
            let p = v.position;
            assert!(p.x.abs().max(p.z.abs()) >= 0.5 - 1e-5, "{p} over the cube");
        }
    }

    /// A cut smoothie keeps the ramp: at half its reach its outer edge has α 1/2, so a point
    /// the full smoothie gives α there gets the same α from the cut one.
    #[test]
    fn a_cut_smoothie_keeps_its_ramp() {
        let light = LightSource::Directional(Vec3::NEG_Y);
        let full = smoothies(light, &square(), 0.1);
        let cut = smoothies_cut(light, &square(), 0.1, |_| 0.5);
        assert_eq!(full.len(), cut.len());
        for (f, c) in full.iter().zip(&cut) {
            if f.alpha == 0.0 {
                assert_eq!(f.position, c.position);
                continue;
            }
            assert!((c.alpha - 0.5).abs() < 1e-6);
            // Outer points lie half as far from the outline, on the same ray from it.
            let out = |p: Vec3| (p.x.abs() - 1.0).max(0.0).hypot((p.z.abs() - 1.0).max(0.0));
            assert!((out(c.position) - 0.5 * out(f.position)).abs() < 1e-5);
        }
    }
}
