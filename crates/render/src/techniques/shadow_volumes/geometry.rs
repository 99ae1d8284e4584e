//! Shadow-volume geometry (TECHNIQUES.md §3), pure CPU and unit-tested: the CPU reference
//! extrusion (the GPU compute path, `shaders/shadow_volumes/extrude.wgsl`, follows the same
//! rules line for line), the camera's count and the near-clip test of `method=auto`:
//!
//! - Every object is welded and given half-edge adjacency (`crate::silhouette::AdjacencyMesh`). A **closed**
//!   object (every edge has exactly two faces that agree on orientation) casts from its
//!   triangles that face *away* from the light (the "dark cap" choice): a ray from a lit
//!   point that enters a solid enters through such a face, so their volumes are the object's
//!   shadow, and a faceted curved surface does not shadow its own terminator band (where the
//!   smooth shading normal still faces the light but the facet does not; casting from the
//!   lit faces puts that band in shadow, and the ray tracer, which leaves along the shading
//!   normal, calls it lit). An **open** object
//!   (boundary or non-manifold edges: the ground plane, the bunny's holes, the teapot's seams)
//!   is *two-sided*: every triangle casts, the back-facing ones turned to face the light, so
//!   light entering through a hole is still stopped by the far wall, as the ray tracer's
//!   two-sided triangles stop it.
//! - A casting triangle emits the side quad of an edge when that edge is a **silhouette**:
//!   its neighbour faces the other way, or it has no neighbour (a boundary edge). On a
//!   two-sided object a silhouette between a lit and an unlit triangle is emitted by both (the
//!   two quads coincide and count twice, which is exactly the two triangles' volumes).
//! - Caps: the casting triangle itself (near cap) and its image at infinity (far cap). Both
//!   z-pass and z-fail draw them: the near caps lie on the dark sides of the occluders, which
//!   the camera sees. Vertices at infinity are homogeneous, `w = 0`; the camera draws volumes with
//!   depth clamping so that nothing is clipped at the far plane.
//! - The near vertices are moved a little away from the light, along the light's ray
//!   ([`Nudge`]): that changes nothing seen from the light (the shadow's outline) but keeps
//!   the near cap off the surface it would otherwise z-fight with. The distance is the ray
//!   tracer's own offset (1e-4 of the scene's diagonal), or 16 steps of the depth buffer's
//!   resolution at the vertex where that is more. The price: where an occluder's dark face
//!   touches a receiver (a pillar under its architrave) the receiver gets light in a sliver
//!   that thin along the light's rays, which the reference cannot resolve either.
//!
//! With every volume oriented outwards, the stencil count of a point is the number of casting
//! triangles between it and the light: never negative, so the non-zero rule is exact.

use glam::{Mat4, Vec3};
use penumbra_scene::mesh::ray_triangle;

use crate::silhouette::{AdjacencyMesh, LightSource, silhouettes_cast};

/// How far a near vertex moves away from the light: `max(min, per_dist2 · |p − eye|²)`.
/// Depth resolution of a perspective depth buffer at distance z is about
/// `2⁻²⁴ z² / near`; [`Nudge::for_camera`] takes 16 of those steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Nudge {
    /// The camera's position (world space): the distance the depth resolution grows with.
    pub eye: Vec3,
    /// The least nudge, world units (the ray tracer's offset, 1e-4 of the scene's diagonal).
    pub min: f32,
    /// World units of nudge per squared world unit of distance from `eye`.
    pub per_dist2: f32,
}

impl Nudge {
    /// No nudge at all: near vertices stay on the occluder's surface.
    pub const NONE: Nudge = Nudge {
        eye: Vec3::ZERO,
        min: 0.0,
        per_dist2: 0.0,
    };
    /// The nudge for a camera at `eye` with near plane `near` (world units) in a scene of
    /// diagonal `scene_diagonal`: 16 depth-buffer steps, at least the ray tracer's offset.
    pub fn for_camera(eye: Vec3, near: f32, scene_diagonal: f32) -> Nudge {
        Nudge {
            eye,
            min: 1e-4 * scene_diagonal,
            per_dist2: 16.0 * 2f32.powi(-24) / near.max(1e-6),
        }
    }
    /// How far (world units) the near vertex at `p` moves away from the light.
    pub fn at(&self, p: Vec3) -> f32 {
        self.min.max(self.per_dist2 * p.distance_squared(self.eye))
    }
}

/// A light's volumes, as vertex lists of triangles (homogeneous world positions).
#[derive(Clone, Debug, Default)]
pub struct Extrusion {
    /// Side quads (two triangles each; one triangle for a directional light).
    pub sides: Vec<[f32; 4]>,
    /// Near and far caps (the far cap is a point for a directional light, so it is left out).
    pub caps: Vec<[f32; 4]>,
    /// Silhouette edges emitted (a two-sided object's lit/unlit edges count twice).
    pub silhouette_edges: usize,
}

/// The CPU reference extrusion. `shaders/shadow_volumes/extrude.wgsl` does the same per
/// triangle on the GPU.
pub fn extrude_cpu(mesh: &AdjacencyMesh, light: LightSource, nudge: &Nudge) -> Extrusion {
    extrude_cpu_cast(mesh, light, nudge, &mesh.volume_cast())
}

/// [`extrude_cpu`] with the casting triangles chosen per object by `cast`
/// (`crate::silhouette::CAST_LIT`, `CAST_UNLIT`).
pub fn extrude_cpu_cast(
    mesh: &AdjacencyMesh,
    light: LightSource,
    nudge: &Nudge,
    cast: &[u8],
) -> Extrusion {
    let mut out = Extrusion::default();
    for c in silhouettes_cast(mesh, light, cast) {
        let p = c.corners(mesh);
        for k in 0..3 {
            if c.silhouettes & (1 << k) == 0 {
                continue;
            }
            out.silhouette_edges += 1;
            let (a, b) = (p[k], p[(k + 1) % 3]);
            let (an, bn) = (near(light, a, nudge), near(light, b, nudge));
            match light {
                LightSource::Point(_) => {
                    let (af, bf) = (far(light, a), far(light, b));
                    out.sides.extend([bn, an, af, bn, af, bf]);
                }
                LightSource::Directional(_) => out.sides.extend([bn, an, far(light, a)]),
            }
        }
        let n = p.map(|x| near(light, x, nudge));
        out.caps.extend(n);
        if let LightSource::Point(_) = light {
            let f = p.map(|x| far(light, x));
            out.caps.extend([f[0], f[2], f[1]]);
        }
    }
    out
}

/// How many volumes contain `eye`: the casting triangles (see the module notes) crossed on the
/// way from the eye to the light (z-pass starts its stencil there).
pub fn camera_count(mesh: &AdjacencyMesh, light: LightSource, eye: Vec3) -> u32 {
    camera_count_cast(mesh, light, eye, &mesh.volume_cast())
}

/// [`camera_count`] with the casting triangles chosen per object by `cast`.
pub fn camera_count_cast(mesh: &AdjacencyMesh, light: LightSource, eye: Vec3, cast: &[u8]) -> u32 {
    let (dir, tmax) = match light {
        LightSource::Point(l) => (l - eye, 1.0),
        LightSource::Directional(d) => (-d, f32::INFINITY),
    };
    let mut count = 0;
    for t in 0..mesh.triangles.len() {
        let c = mesh.corners(t);
        if !mesh.casts(cast, t, light.faces(c)) {
            continue;
        }
        if ray_triangle(eye, dir, c).is_some_and(|s| s < tmax) {
            count += 1;
        }
    }
    count
}

/// The near-plane rectangle of a camera, from its inverse view-projection (world corners).
pub fn near_rectangle(inv_view_proj: Mat4) -> [Vec3; 4] {
    [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .map(|(x, y)| inv_view_proj.project_point3(Vec3::new(x, y, 0.0)))
}

/// Can some volume reach the camera's near clip volume (the eye and the near rectangle)?
/// A point there is in shadow only if an occluder lies between it and the light, so it is
/// enough to test each object's bounds against the convex hull of the near clip volume and
/// the light. Conservative (separating axes: the box's, and the hull's face planes taken
/// from every triple of its points): `true` may be a false alarm, `false` never is.
pub fn near_clip_may_be_shadowed(
    mesh: &AdjacencyMesh,
    light: LightSource,
    eye: Vec3,
    near: [Vec3; 4],
) -> bool {
    let mut pts = vec![eye];
    pts.extend(near);
    // For a directional light the hull runs to infinity towards the light.
    let (extra, toward) = match light {
        LightSource::Point(l) => (Some(l), None),
        LightSource::Directional(d) => (None, Some(-d)),
    };
    pts.extend(extra);
    let mut axes: Vec<Vec3> = vec![Vec3::X, Vec3::Y, Vec3::Z];
    for i in 0..pts.len() {
        for j in i + 1..pts.len() {
            if let Some(u) = toward {
                axes.push((pts[j] - pts[i]).cross(u));
            }
            for k in j + 1..pts.len() {
                axes.push((pts[j] - pts[i]).cross(pts[k] - pts[i]));
            }
        }
    }
    axes.retain(|a| a.length_squared() > 1e-12);
    let hull_interval = |a: Vec3| {
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        for p in &pts {
            lo = lo.min(a.dot(*p));
            hi = hi.max(a.dot(*p));
        }
        if let Some(u) = toward {
            let s = a.dot(u);
            if s > 1e-9 {
                hi = f32::INFINITY;
            } else if s < -1e-9 {
                lo = f32::NEG_INFINITY;
            }
        }
        (lo, hi)
    };
    mesh.objects.iter().any(|o| {
        let c = o.bounds_ws.corners();
        axes.iter().all(|&a| {
            let (hlo, hhi) = hull_interval(a);
            let blo = c.iter().map(|p| a.dot(*p)).fold(f32::INFINITY, f32::min);
            let bhi = c
                .iter()
                .map(|p| a.dot(*p))
                .fold(f32::NEG_INFINITY, f32::max);
            // Overlap on every axis tested: cannot rule the object out.
            blo <= hhi && bhi >= hlo
        })
    })
}

/// The near vertex: `p` moved away from the light along its ray.
fn near(light: LightSource, p: Vec3, nudge: &Nudge) -> [f32; 4] {
    (p + light.away(p).normalize_or_zero() * nudge.at(p))
        .extend(1.0)
        .to_array()
}

/// `p` projected to infinity away from the light (homogeneous, w = 0).
fn far(light: LightSource, p: Vec3) -> [f32; 4] {
    light.away(p).extend(0.0).to_array()
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;
    use penumbra_scene::{Mesh, Object, Scene};
    use std::sync::Arc;

    fn object(name: &str, mesh: Mesh, at: Vec3) -> Object {
        Object {
            name: name.into(),
            mesh: Arc::new(mesh),
            transform: Mat4::from_translation(at),
            color: Vec3::ONE,
        }
    }

    fn scene(objects: Vec<Object>) -> Scene {
        let mut s = penumbra_scene::load_scene("default").expect("default");
        s.objects = objects;
        s
    }

    /// Signed volume of a closed triangle list (divergence theorem), finite points only.
    fn signed_volume(v: &[[f32; 4]]) -> f32 {
        v.chunks_exact(3)
            .map(|t| {
                let [a, b, c] = [0, 1, 2].map(|k| Vec4::from_array(t[k]).truncate());
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    #[test]
    fn a_cube_under_a_point_light_has_a_closed_outward_volume() {
        // A unit cube with the light straight above: the top face lit, the other five cast;
        // 4 silhouette edges.
        let s = scene(vec![object(
            "box",
            Mesh::cuboid(Vec3::ONE, 1),
            Vec3::new(0.0, 0.5, 0.0),
        )]);
        let m = AdjacencyMesh::build(&s);
        assert!(m.objects[0].closed);
        let light = LightSource::Point(Vec3::new(0.0, 5.0, 0.0));
        let e = extrude_cpu(&m, light, &Nudge::NONE);
        assert_eq!(e.silhouette_edges, 4);
        assert_eq!(e.sides.len(), 4 * 6);
        assert_eq!(e.caps.len(), 10 * 2 * 3); // five faces' triangles, near and far
        // Truncate the infinite volume at a finite distance: replacing w = 0 points by the
        // point 10 units out gives a closed frustum whose volume is positive (outward
        // orientation) and matches the closed form.
        let l = Vec3::new(0.0, 5.0, 0.0);
        let finite: Vec<[f32; 4]> = e
            .sides
            .iter()
            .chain(&e.caps)
            .map(|p| {
                let v = Vec4::from_array(*p);
                if v.w == 0.0 {
                    // far point along the ray from the light, at height y = -5 (10 below it)
                    let d = v.truncate();
                    (l + d * (10.0 / -d.y)).extend(1.0).to_array()
                } else {
                    *p
                }
            })
            .collect();
        // Frustum from the top face's outline (y = 1, side 1, 4 below the light) to y = -5
        // (10 below): side 2.5; V = h/3 (A1 + A2 + sqrt(A1 A2)) with h = 6, less the cube
        // itself (the volume starts at its dark faces).
        let expect = 6.0 / 3.0 * (1.0 + 6.25 + 2.5) - 1.0;
        let got = signed_volume(&finite);
        assert!(
            (got - expect).abs() < 1e-3,
            "volume {got}, expected {expect}"
        );
    }

    #[test]
    fn an_open_plane_is_two_sided_and_counts_once_from_either_side() {
        // A single quad with the light below it: it still casts (two-sided), upwards.
        let s = scene(vec![object("plane", Mesh::plane(2.0, 2.0, 2), Vec3::ZERO)]);
        let m = AdjacencyMesh::build(&s);
        assert!(!m.objects[0].closed);
        for ly in [3.0, -3.0] {
            let light = LightSource::Point(Vec3::new(0.1, ly, 0.2));
            let e = extrude_cpu(&m, light, &Nudge::NONE);
            // The 8 boundary edges of the 2x2 tiled quad are the silhouette.
            assert_eq!(e.silhouette_edges, 8, "light at y = {ly}");
            let behind = Vec3::new(0.0, -ly.signum() * 1.0, 0.0);
            let in_front = Vec3::new(0.0, ly.signum() * 1.0, 0.0);
            assert_eq!(camera_count(&m, light, behind), 1);
            assert_eq!(camera_count(&m, light, in_front), 0);
        }
    }

    #[test]
    fn camera_count_of_nested_occluders_under_a_sun() {
        // Two closed boxes stacked under a sun from +y: a point under both is in 2 volumes
        // (off the faces' diagonals, where a ray would meet both triangles of a face).
        let s = scene(vec![
            object("a", Mesh::cuboid(Vec3::ONE, 1), Vec3::new(0.0, 2.0, 0.0)),
            object("b", Mesh::cuboid(Vec3::ONE, 1), Vec3::new(0.0, 4.0, 0.0)),
        ]);
        let m = AdjacencyMesh::build(&s);
        let sun = LightSource::Directional(Vec3::new(0.0, -1.0, 0.0));
        assert_eq!(camera_count(&m, sun, Vec3::new(0.1, 0.0, 0.3)), 2);
        assert_eq!(camera_count(&m, sun, Vec3::new(0.1, 3.0, 0.3)), 1);
        assert_eq!(camera_count(&m, sun, Vec3::new(2.0, 0.0, 0.0)), 0);
        // Directional sides are triangles to one point at infinity.
        let e = extrude_cpu(&m, sun, &Nudge::NONE);
        assert_eq!(e.sides.len(), 2 * 4 * 3);
        // The sides are edge-on to the sun (not facing it): bottom and sides cast, near caps only.
        assert_eq!(e.caps.len(), 2 * 10 * 3);
    }

    #[test]
    fn the_near_clip_test_sees_occluders_between_camera_and_light_only() {
        let s = scene(vec![object(
            "box",
            Mesh::cuboid(Vec3::ONE, 1),
            Vec3::new(0.0, 2.0, 0.0),
        )]);
        let m = AdjacencyMesh::build(&s);
        let light = LightSource::Point(Vec3::new(0.0, 5.0, 0.0));
        let rect = |c: Vec3| {
            [(-0.1, -0.1), (0.1, -0.1), (0.1, 0.1), (-0.1, 0.1)]
                .map(|(x, y)| c + Vec3::new(x, y, -0.1))
        };
        // Camera under the box: its near plane may be shadowed.
        let under = Vec3::new(0.0, 0.5, 0.0);
        assert!(near_clip_may_be_shadowed(&m, light, under, rect(under)));
        // Camera off to the side, at the light's height: nothing in between.
        let side = Vec3::new(6.0, 5.0, 0.0);
        assert!(!near_clip_may_be_shadowed(&m, light, side, rect(side)));
        let sun = LightSource::Directional(Vec3::new(0.0, -1.0, 0.0));
        assert!(near_clip_may_be_shadowed(&m, sun, under, rect(under)));
        assert!(!near_clip_may_be_shadowed(&m, sun, side, rect(side)));
    }
}
