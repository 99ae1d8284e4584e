//! Soft shadow volumes' geometry and coverage on the CPU (Assarsson & Akenine-Möller 2003;
//! `soft-shadow-volumes` is built on it, and its CPU path is this module): the penumbra wedge of
//! a silhouette edge under a spherical light, and the part of the light's disc that an edge
//! takes away, seen from a point.
//!
//! Coverage: project the occluder's silhouette from the point onto the light's disc (radius R,
//! centre at the origin of the disc's plane). For any closed polygon P, the area of P ∩ disc
//! is πR² · w (w: the polygon's winding number about the disc's centre, the hard shadow from
//! the centre) plus, per edge ab, the signed difference between (triangle 0ab ∩ disc) and the
//! disc's sector between the rays through a and b. That difference is zero unless segment ab
//! crosses the disc, which is what a point inside the edge's wedge sees. In polar angle φ about
//! the foot of the perpendicular from the centre to the edge's line (distance h), the edge lies at
//! ρ(φ) = h / cos φ and is inside the disc for |φ| ≤ φc = acos(h / R), so the difference is
//! ∫ ½(ρ² − R²) dφ = ½[h² tan φ − R² φ] over [φa, φb] clamped to [−φc, φc]. It is signed by
//! the direction of travel, with no table and no sampling.

pub mod geometry;

use glam::{DVec2, Vec2, Vec3};

pub(crate) use geometry::WEDGE_STRUCT;
pub use geometry::{Plane, Wedge, WedgeGpu, WedgeLight, build_wedges, edge_coverage, wedge_record};

/// The signed change to the covered area of a disc of radius `r` (centred at the origin) that
/// edge `a → b` makes beyond the sector it spans: ≤ 0 for a counter-clockwise edge, zero
/// where the segment misses the disc.
pub fn edge_term(a: Vec2, b: Vec2, r: f32) -> f32 {
    edge_term_f64(a.as_dvec2(), b.as_dvec2(), r as f64) as f32
}

// In double precision: an occluder's far corners project metres away from a disc of a few
// centimetres, and the angles between them must still resolve it.
pub(crate) fn edge_term_f64(a: DVec2, b: DVec2, r: f64) -> f64 {
    let d = b - a;
    let len2 = d.length_squared();
    if len2 <= 1e-300 || r <= 0.0 {
        return 0.0;
    }
    // The foot of the perpendicular from the centre to the line, and its distance h.
    let foot = a - d * (a.dot(d) / len2);
    let h = foot.length();
    if h >= r || h <= 1e-12 * r {
        // The line misses the disc, or passes through its centre (`disc_covered_fraction`
        // looks from beside it).
        return 0.0;
    }
    let theta0 = foot.y.atan2(foot.x);
    let angle = |p: DVec2| {
        let mut phi = p.y.atan2(p.x) - theta0;
        while phi > std::f64::consts::PI {
            phi -= std::f64::consts::TAU;
        }
        while phi < -std::f64::consts::PI {
            phi += std::f64::consts::TAU;
        }
        phi
    };
    let phi_c = (h / r).acos();
    let f = |phi: f64| {
        let p = phi.clamp(-phi_c, phi_c);
        0.5 * (h * h * p.tan() - r * r * p)
    };
    f(angle(b)) - f(angle(a))
}

/// The fraction of a disc of radius `r` that polygon `poly` (closed, any orientation, simple)
/// covers: the winding number about the centre times the disc, plus every edge's term.
pub fn disc_covered_fraction(poly: &[Vec2], r: f32) -> f32 {
    let poly: Vec<DVec2> = poly.iter().map(|p| p.as_dvec2()).collect();
    covered_f64(&poly, r as f64) as f32
}

fn covered_f64(poly: &[DVec2], r: f64) -> f64 {
    let n = poly.len();
    if n < 3 || r <= 0.0 {
        return 0.0;
    }
    // An edge through the centre leaves the winding number undefined there; the covered area
    // is continuous in the disc's position, so look from a hair beside it (1e-9 R).
    let through_centre = (0..n).any(|i| {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let d = b - a;
        a.perp_dot(d).abs() <= 1e-10 * r * d.length() && a.dot(d) <= 0.0 && b.dot(d) >= 0.0
    });
    if through_centre {
        let nudge = DVec2::new(0.6, 0.8) * (1e-9 * r);
        let moved: Vec<DVec2> = poly.iter().map(|p| *p + nudge).collect();
        return covered_f64(&moved, r);
    }
    let (mut winding, mut terms, mut signed_area) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        winding += a.perp_dot(b).atan2(a.dot(b));
        terms += edge_term_f64(a, b, r);
        signed_area += a.perp_dot(b);
    }
    let disc = std::f64::consts::PI * r * r;
    let w = (winding / std::f64::consts::TAU).round();
    // Clockwise polygons give the negated area.
    ((disc * w + terms) * signed_area.signum()).clamp(0.0, disc) / disc
}

/// What an occluder is projected onto from a point: a disc of `radius()` about the origin of
/// a plane.
pub trait Emitter {
    /// The disc's radius in the plane's units (world units for a disc light, tan α for the sun's
    /// disc at unit distance).
    fn radius(&self) -> f32;

    /// The sign of a loop counter-clockwise as seen from the light, in the plane's
    /// coordinates: +1 where the plane's normal points towards the light's side (the sun),
    /// −1 where it faces the receivers (a sphere light's disc).
    fn loop_sign(&self) -> f32;

    /// Where the ray from `p` through `x` meets the emitter's plane, in the plane's
    /// coordinates; None when `x` does not lie towards the light from `p`.
    fn project(&self, p: Vec3, x: Vec3) -> Option<Vec2>;

    /// The fraction of the emitter that a planar occluder (polygon `poly` in world space) hides
    /// from `p`; None where a vertex does not project.
    fn covered_by(&self, p: Vec3, poly: &[Vec3]) -> Option<f32> {
        let proj: Option<Vec<Vec2>> = poly.iter().map(|x| self.project(p, *x)).collect();
        Some(disc_covered_fraction(&proj?, self.radius()))
    }
}

/// The coordinates of `y` in the plane orthogonal to unit `n`.
fn in_plane(n: Vec3, y: Vec3) -> Vec2 {
    let u = n.any_orthonormal_vector();
    Vec2::new(y.dot(u), y.dot(n.cross(u)))
}

/// A flat light of radius `radius` at `centre`, facing along `normal` (the reference's disc:
/// a sphere light's disc facing the scene centre).
#[derive(Clone, Copy, Debug)]
pub struct DiscLight {
    /// The disc's centre, world space.
    pub centre: Vec3,
    /// The direction the disc faces (normalised where used).
    pub normal: Vec3,
    /// Its radius, world units.
    pub radius: f32,
}

impl Emitter for DiscLight {
    fn radius(&self) -> f32 {
        self.radius
    }

    fn loop_sign(&self) -> f32 {
        -1.0
    }

    fn project(&self, p: Vec3, x: Vec3) -> Option<Vec2> {
        let n = self.normal.normalize_or(Vec3::Y);
        let to_plane = n.dot(self.centre - p);
        let along = n.dot(x - p);
        if along.abs() <= 1e-12 || to_plane / along <= 0.0 {
            return None;
        }
        Some(in_plane(n, p + (x - p) * (to_plane / along) - self.centre))
    }
}

/// The sun's disc: directions within `angular_radius` of `to_sun`, projected on the plane at
/// unit distance along it (a disc of radius tan α).
#[derive(Clone, Copy, Debug)]
pub struct SunDisc {
    /// The direction towards the sun (normalised where used).
    pub to_sun: Vec3,
    /// The sun's angular radius α, radians.
    pub angular_radius: f32,
}

impl Emitter for SunDisc {
    fn radius(&self) -> f32 {
        self.angular_radius.tan()
    }

    fn loop_sign(&self) -> f32 {
        1.0
    }

    fn project(&self, p: Vec3, x: Vec3) -> Option<Vec2> {
        let s = self.to_sun.normalize_or(Vec3::Y);
        let d = x - p;
        let along = d.dot(s);
        if along <= 1e-12 {
            return None;
        }
        Some(in_plane(s, d / along - s))
    }
}

/// Soft shadow volumes' visibility of a light at `p`, on the CPU: the hard shadow from the
/// light's centre (`hard`: how many silhouette loops hide the centre from `p`, as the hard
/// volumes count) plus, per silhouette edge `a → b` (counter-clockwise as seen from the
/// light's centre: the lit triangle's winding), the signed part of the light it adds or takes
/// away. Penumbrae of several loops are summed, not united (the method's own error), and the
/// silhouette is the centre's (the other).
pub fn soft_visibility<E: Emitter>(light: &E, p: Vec3, edges: &[(Vec3, Vec3)], hard: u32) -> f32 {
    let r = light.radius() as f64;
    if r <= 0.0 {
        return if hard > 0 { 0.0 } else { 1.0 };
    }
    let mut covered = hard as f64;
    for (a, b) in edges {
        if let (Some(pa), Some(pb)) = (light.project(p, *a), light.project(p, *b)) {
            let t = edge_term_f64(pa.as_dvec2(), pb.as_dvec2(), r);
            covered += light.loop_sign() as f64 * t / (std::f64::consts::PI * r * r);
        }
    }
    (1.0 - covered.clamp(0.0, 1.0)) as f32
}

/// A thin plate (1 m × 1 cm × 1 m, closed, its top at y = 1.005) as the silhouettes see it,
/// and its top face's corners: the wedge tests' occluder.
#[cfg(test)]
pub(crate) fn plate() -> (crate::silhouette::AdjacencyMesh, [Vec3; 4]) {
    use penumbra_scene::{Mesh, Object};
    let mut scene = penumbra_scene::load_scene("default").expect("default");
    scene.objects = vec![Object {
        name: "plate".into(),
        mesh: std::sync::Arc::new(Mesh::cuboid(Vec3::new(1.0, 0.01, 1.0), 1)),
        transform: glam::Mat4::from_translation(Vec3::new(-0.35, 1.0, 0.0)),
        color: Vec3::ONE,
    }];
    let top = [
        Vec3::new(-0.85, 1.005, -0.5),
        Vec3::new(0.15, 1.005, -0.5),
        Vec3::new(0.15, 1.005, 0.5),
        Vec3::new(-0.85, 1.005, 0.5),
    ];
    (crate::silhouette::AdjacencyMesh::build(&scene), top)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The covered fraction of the disc by quadrature: an n × n grid of cell centres.
    fn grid_fraction(inside: impl Fn(Vec2) -> bool, r: f32, n: usize) -> f32 {
        let (mut hit, mut all) = (0usize, 0usize);
        for i in 0..n {
            for j in 0..n {
                let q = Vec2::new(
                    (i as f32 + 0.5) / n as f32 * 2.0 - 1.0,
                    (j as f32 + 0.5) / n as f32 * 2.0 - 1.0,
                ) * r;
                if q.length() <= r {
                    all += 1;
                    hit += inside(q) as usize;
                }
            }
        }
        hit as f32 / all as f32
    }

    /// Even-odd point-in-polygon.
    fn in_poly(poly: &[Vec2], q: Vec2) -> bool {
        let mut inside = false;
        for i in 0..poly.len() {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            if (a.y > q.y) != (b.y > q.y) && q.x < a.x + (q.y - a.y) / (b.y - a.y) * (b.x - a.x) {
                inside = !inside;
            }
        }
        inside
    }

    fn v(x: f32, y: f32) -> Vec2 {
        Vec2::new(x, y)
    }

    #[test]
    fn closed_form_coverage_matches_quadrature() {
        // Convex and concave, centre inside and outside, edges across the rim, clockwise too.
        let polys: Vec<Vec<Vec2>> = vec![
            vec![v(-0.3, -2.0), v(2.0, -2.0), v(2.0, 2.0), v(-0.3, 2.0)], // half-plane-ish
            vec![v(0.2, 0.1), v(1.5, 0.3), v(0.4, 1.4)],                  // centre outside
            vec![v(-0.5, -0.4), v(0.6, -0.5), v(0.1, 0.7)],               // inside the disc
            vec![v(-2.0, -0.2), v(2.0, -0.6), v(0.0, 0.3), v(-0.1, 2.0)], // concave
            vec![v(-0.3, 2.0), v(2.0, 2.0), v(2.0, -2.0), v(-0.3, -2.0)], // clockwise
            vec![v(3.0, 3.0), v(4.0, 3.0), v(4.0, 4.0)],                  // misses
            vec![v(-3.0, -3.0), v(3.0, -3.0), v(3.0, 3.0), v(-3.0, 3.0)], // covers it
        ];
        for (k, p) in polys.iter().enumerate() {
            let exact = disc_covered_fraction(p, 1.0);
            let grid = grid_fraction(|q| in_poly(p, q), 1.0, 1200);
            // The grid's own error is about its perimeter cells: ~4/1200 of the disc.
            assert!(
                (exact - grid).abs() < 3e-3,
                "polygon {k}: {exact} vs {grid}"
            );
        }
    }

    #[test]
    fn an_edge_term_is_zero_unless_the_segment_crosses_the_disc() {
        assert_eq!(edge_term(v(2.0, -1.0), v(2.0, 1.0), 1.0), 0.0); // the line misses
        assert_eq!(edge_term(v(0.5, 2.0), v(0.5, 3.0), 1.0), 0.0); // the segment misses
        // Across the disc at x = 0.5, counter-clockwise: minus the circular segment beyond it.
        let h: f32 = 0.5;
        let segment = h.acos() - h * (1.0 - h * h).sqrt();
        let t = edge_term(v(0.5, -5.0), v(0.5, 5.0), 1.0);
        assert!((t + segment).abs() < 1e-4, "{t} vs -{segment}");
        assert!((edge_term(v(0.5, 5.0), v(0.5, -5.0), 1.0) - segment).abs() < 1e-4);
    }

    #[test]
    fn a_plate_hides_the_part_of_the_light_its_rays_say() {
        let light = DiscLight {
            centre: Vec3::new(0.3, 4.0, 0.2),
            normal: Vec3::new(0.1, -1.0, 0.05),
            radius: 0.5,
        };
        // A square plate 1 m above the ground, off to one side: a point under its edge.
        let plate = [
            Vec3::new(-1.0, 1.0, -1.0),
            Vec3::new(0.15, 1.0, -1.0),
            Vec3::new(0.15, 1.0, 1.0),
            Vec3::new(-1.0, 1.0, 1.0),
        ];
        for p in [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(0.13, 0.0, 0.3),
            Vec3::new(-2.0, 0.0, 0.0),
        ] {
            let exact = light.covered_by(p, &plate).expect("projects");
            // Quadrature over the disc: a ray from p to each grid point, tested on the plate.
            let n = light.normal.normalize();
            let (u, w) = (
                n.any_orthonormal_vector(),
                n.cross(n.any_orthonormal_vector()),
            );
            let grid = grid_fraction(
                |q| {
                    let x = light.centre + u * q.x + w * q.y;
                    let t = (1.0 - p.y) / (x.y - p.y);
                    let h = p + (x - p) * t;
                    (-1.0..=0.15).contains(&h.x) && (-1.0..=1.0).contains(&h.z)
                },
                light.radius,
                800,
            );
            assert!((exact - grid).abs() < 5e-3, "at {p}: {exact} vs {grid}");
        }
    }

    #[test]
    fn a_plate_hides_the_part_of_the_sun_its_rays_say() {
        let sun = SunDisc {
            to_sun: Vec3::new(0.3, 1.0, -0.2),
            angular_radius: 2f32.to_radians(),
        };
        // A plate edge along z at x = 0, 1 m up: the sun's 2° disc spans ±3.5 cm at the ground.
        let plate = [
            Vec3::new(-2.0, 1.0, -2.0),
            Vec3::new(0.0, 1.0, -2.0),
            Vec3::new(0.0, 1.0, 2.0),
            Vec3::new(-2.0, 1.0, 2.0),
        ];
        let s = sun.to_sun.normalize();
        let (u, w) = (
            s.any_orthonormal_vector(),
            s.cross(s.any_orthonormal_vector()),
        );
        // -0.3 is right under the edge (the centre of the sun on it: half covered).
        for x in [-0.32, -0.3, -0.29, -0.28] {
            let p = Vec3::new(x, 0.0, 0.1);
            let exact = sun.covered_by(p, &plate).expect("projects");
            let grid = grid_fraction(
                |q| {
                    let d = s + u * q.x + w * q.y; // a direction within the sun's disc
                    let h = p + d * ((1.0 - p.y) / d.y);
                    (-2.0..=0.0).contains(&h.x) && (-2.0..=2.0).contains(&h.z)
                },
                sun.radius(),
                800,
            );
            assert!((exact - grid).abs() < 5e-3, "at {p}: {exact} vs {grid}");
        }
    }

    /// A thin plate (1 cm) as a closed mesh: its silhouette from the light's centre, the hard
    /// count from the centre and the edge terms give the plate's covered part of the light, as
    /// the polygon coverage (checked against quadrature above) does, for the sphere light's
    /// disc and the sun.
    #[test]
    fn silhouette_edges_give_a_plates_soft_shadow() {
        use crate::silhouette::{LightSource, silhouette_edges};
        let (mesh, top) = plate();
        let hides = |p: Vec3, towards: Vec3| {
            let t = (1.0 - p.y) / towards.y;
            let h = p + towards * t;
            t > 0.0 && (-0.85..=0.15).contains(&h.x) && (-0.5..=0.5).contains(&h.z)
        };
        let edges_for = |source: LightSource| -> Vec<(Vec3, Vec3)> {
            let at = |i: u32| Vec3::from_slice(&mesh.positions[i as usize][..3]);
            silhouette_edges(&mesh, source)
                .iter()
                .map(|e| (at(e.a), at(e.b)))
                .collect()
        };
        let disc = DiscLight {
            centre: Vec3::new(0.3, 4.0, 0.2),
            normal: Vec3::new(-0.1, -1.0, -0.05),
            radius: 0.5,
        };
        let disc_edges = edges_for(LightSource::Point(disc.centre));
        let sun = SunDisc {
            to_sun: Vec3::new(0.3, 1.0, -0.2),
            angular_radius: 2f32.to_radians(),
        };
        let sun_edges = edges_for(LightSource::Directional(-sun.to_sun));
        for x in [-0.9, -0.3, 0.0, 0.05, 0.1, 0.2, 0.6] {
            let p = Vec3::new(x, 0.0, 0.3);
            let hard = hides(p, disc.centre - p) as u32;
            let soft = soft_visibility(&disc, p, &disc_edges, hard);
            let truth = 1.0 - disc.covered_by(p, &top).expect("projects");
            assert!(
                (soft - truth).abs() < 0.01,
                "disc at {p}: {soft} vs {truth}"
            );
            let hard = hides(p, sun.to_sun) as u32;
            let soft = soft_visibility(&sun, p, &sun_edges, hard);
            let truth = 1.0 - sun.covered_by(p, &top).expect("projects");
            assert!((soft - truth).abs() < 0.01, "sun at {p}: {soft} vs {truth}");
        }
    }
}
