//! Soft shadow volumes' geometry and coverage on the CPU (Assarsson & Akenine-Möller 2003;
//! issue 11 builds the technique on it, and its CPU path is this module): the penumbra wedge of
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

use glam::{DVec2, Vec2, Vec3};

/// The signed change to the covered area of a disc of radius `r` (centred at the origin) that
/// edge `a → b` makes beyond the sector it spans: ≤ 0 for a counter-clockwise edge, zero
/// where the segment misses the disc.
pub fn edge_term(a: Vec2, b: Vec2, r: f32) -> f32 {
    edge_term_f64(a.as_dvec2(), b.as_dvec2(), r as f64) as f32
}

// In double precision: an occluder's far corners project metres away from a disc of a few
// centimetres, and the angles between them must still resolve it.
fn edge_term_f64(a: DVec2, b: DVec2, r: f64) -> f64 {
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
    pub centre: Vec3,
    pub normal: Vec3,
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
    pub to_sun: Vec3,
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

/// A plane n · x + d = 0; the wedge lies where every plane of it is ≤ 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    pub n: Vec3,
    pub d: f32,
}

impl Plane {
    fn through(n: Vec3, p: Vec3) -> Plane {
        Plane { n, d: -n.dot(p) }
    }

    pub fn distance(&self, q: Vec3) -> f32 {
        self.n.dot(q) + self.d
    }
}

/// The emitter as the wedges are built around it: a sphere, or the sun's cone of directions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WedgeLight {
    Sphere {
        centre: Vec3,
        radius: f32,
    },
    /// `travel`: the direction the light travels; `angular_radius` in radians.
    Sun {
        travel: Vec3,
        angular_radius: f32,
    },
}

impl WedgeLight {
    /// The light of a scene light, None for one without extent (no penumbra to build).
    pub fn of(light: &penumbra_scene::Light) -> Option<WedgeLight> {
        let l = match light.kind {
            penumbra_scene::LightKind::Directional => WedgeLight::Sun {
                travel: light.direction_ws.normalize_or(Vec3::NEG_Y),
                angular_radius: light.angular_radius_deg.to_radians(),
            },
            _ => WedgeLight::Sphere {
                centre: light.position_ws,
                radius: light.radius,
            },
        };
        (l.size() > 0.0).then_some(l)
    }

    /// The radius (sphere) or angular radius (sun): `WedgeParams.eye.w`.
    pub fn size(&self) -> f32 {
        match *self {
            WedgeLight::Sphere { radius, .. } => radius,
            WedgeLight::Sun { angular_radius, .. } => angular_radius,
        }
    }

    /// The direction from the light through `p`.
    fn away(&self, p: Vec3) -> Vec3 {
        match *self {
            WedgeLight::Sphere { centre, .. } => p - centre,
            WedgeLight::Sun { travel, .. } => travel,
        }
    }

    /// Towards the light from `e`, and the sine of the emitter's angular radius there; None
    /// inside a sphere.
    fn seen_from(&self, e: Vec3) -> Option<(Vec3, f32)> {
        match *self {
            WedgeLight::Sphere { centre, radius } => {
                let to_c = centre - e;
                let dist = to_c.length();
                (dist > radius).then(|| (to_c / dist, radius / dist))
            }
            WedgeLight::Sun {
                travel,
                angular_radius,
            } => Some((-travel.normalize(), angular_radius.sin())),
        }
    }
}

/// The penumbra wedge of silhouette edge e0 e1: the two planes through the edge tangent to
/// the emitter (the wedge lies behind both, away from the light), and at each end a plane
/// through the endpoint tangent to it. Every point from which the edge crosses the light lies
/// inside.
#[derive(Clone, Copy, Debug)]
pub struct Wedge {
    /// Front, back, end 0, end 1.
    pub planes: [Plane; 4],
}

impl Wedge {
    /// Under a sphere (centre, radius). None when the edge is degenerate or its line passes
    /// through the light.
    pub fn new(e0: Vec3, e1: Vec3, centre: Vec3, radius: f32) -> Option<Wedge> {
        Wedge::around(WedgeLight::Sphere { centre, radius }, e0, e1)
    }

    /// Under any [`WedgeLight`]; `shaders/soft_shadow_volumes/build.wgsl` builds the same.
    pub fn around(light: WedgeLight, e0: Vec3, e1: Vec3) -> Option<Wedge> {
        let u = (e1 - e0).try_normalize()?;
        let (a, sa) = match light {
            WedgeLight::Sphere { centre, radius } => {
                let w = centre - (e0 + u * u.dot(centre - e0));
                let h = w.length();
                if h <= radius {
                    return None;
                }
                (w / h, radius / h)
            }
            WedgeLight::Sun {
                travel,
                angular_radius,
            } => {
                let s = -travel.normalize();
                let sp = s - u * u.dot(s);
                let l = sp.length();
                let sin_a = angular_radius.sin();
                if l <= sin_a {
                    return None;
                }
                (sp / l, sin_a / l)
            }
        };
        let b = u.cross(a);
        let sb = (1.0 - sa * sa).max(0.0).sqrt();
        // Both normals see the emitter at their tangent angle: the light on the positive side.
        let (n_front, n_back) = (a * sa + b * sb, a * sa - b * sb);
        // At an end e, the light's rays past e fill a cone from the emitter through e; the
        // plane through e tangent to it, leaning outwards as far as it can (in the plane of
        // the edge and the light), has all of that cone behind it.
        let side = |e: Vec3, along: Vec3| -> Option<Plane> {
            let (g, s) = light.seen_from(e)?;
            let out = (along - g * along.dot(g)).try_normalize()?;
            let n = -out * (1.0 - s * s).max(0.0).sqrt() + g * s;
            Some(Plane::through(n, e))
        };
        Some(Wedge {
            planes: [
                Plane::through(n_front, e0),
                Plane::through(n_back, e0),
                side(e0, u)?,
                side(e1, -u)?,
            ],
        })
    }

    pub fn contains(&self, q: Vec3) -> bool {
        self.planes.iter().all(|p| p.distance(q) <= 0.0)
    }
}

/// The fraction of the emitter that edge a → b adds to (+) or takes from (−) what the centre's
/// hard shadow says, seen from `p`: `edge_coverage` in `wedge.wgsl`, in double precision. The
/// edge is projected from p onto the plane at unit distance towards the light's centre, where
/// the emitter is a disc of radius tan θ (θ its angular radius from p), after the part of it
/// not in front of p (towards the light) is cut off.
pub fn edge_coverage(light: WedgeLight, p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let (n, r) = match light {
        WedgeLight::Sun {
            travel,
            angular_radius,
        } => (
            -travel.normalize().as_dvec3(),
            (angular_radius as f64).tan(),
        ),
        WedgeLight::Sphere { centre, radius } => {
            let to_c = (centre - p).as_dvec3();
            let dist = to_c.length();
            let s = radius as f64 / dist;
            if s >= 1.0 {
                return 0.0;
            }
            (to_c / dist, s / (1.0 - s * s).sqrt())
        }
    };
    let (mut pa, mut pb) = ((a - p).as_dvec3(), (b - p).as_dvec3());
    let (mut da, mut db) = (pa.dot(n), pb.dot(n));
    let least = 1e-4 * pa.length().max(pb.length());
    if da < least && db < least {
        return 0.0;
    }
    if da < least {
        pa = pb + (pa - pb) * ((db - least) / (db - da));
        da = least;
    } else if db < least {
        pb = pa + (pb - pa) * ((da - least) / (da - db));
        db = least;
    }
    let u = n.any_orthonormal_vector();
    let v = n.cross(u);
    let (qa, qb) = (pa / da, pb / db);
    let t = edge_term_f64(
        DVec2::new(qa.dot(u), qa.dot(v)),
        DVec2::new(qb.dot(u), qb.dot(v)),
        r,
    );
    (t / (std::f64::consts::PI * r * r)) as f32
}

/// Matches `Wedge` in `shaders/soft_shadow_volumes/wedge.wgsl`: the edge (e0.w = 1 where the
/// camera is inside the wedge) and its four lateral directions.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct WedgeGpu {
    pub e0: [f32; 4],
    pub e1: [f32; 4],
    pub f0: [f32; 4],
    pub b0: [f32; 4],
    pub f1: [f32; 4],
    pub b1: [f32; 4],
}

pub const WEDGE_STRUCT: crate::shared::SharedStruct =
    crate::shared::shared_struct!(WedgeGpu as "Wedge" { e0, e1, f0, b0, f1, b1 });

/// The wedge of edge e0 → e1 as the GPU draws it, seen from a camera at `eye`: the CPU path of
/// `soft-shadow-volumes`, built as `build.wgsl` builds it.
pub fn wedge_record(light: WedgeLight, e0: Vec3, e1: Vec3, eye: Vec3) -> Option<WedgeGpu> {
    let w = Wedge::around(light, e0, e1)?;
    let [front, back, s0, s1] = w.planes;
    let lateral = |a: Plane, b: Plane, e: Vec3| -> [f32; 4] {
        let mut d = a.n.cross(b.n).normalize_or_zero();
        if d.dot(light.away(e)) < 0.0 {
            d = -d;
        }
        d.extend(0.0).to_array()
    };
    let inside = w.contains(eye);
    Some(WedgeGpu {
        e0: e0.extend(if inside { 1.0 } else { 0.0 }).to_array(),
        e1: e1.extend(1.0).to_array(),
        f0: lateral(front, s0, e0),
        b0: lateral(back, s0, e0),
        f1: lateral(front, s1, e1),
        b1: lateral(back, s1, e1),
    })
}

/// Every wedge of a light on the CPU, in silhouette order (the casting triangles' silhouette
/// edges under `cast`, as the hard volumes find them), and which of them hold the camera.
pub fn build_wedges(
    mesh: &crate::silhouette::AdjacencyMesh,
    light: WedgeLight,
    cast: &[u8],
    eye: Vec3,
) -> (Vec<WedgeGpu>, Vec<u32>) {
    let source = match light {
        WedgeLight::Sphere { centre, .. } => crate::silhouette::LightSource::Point(centre),
        WedgeLight::Sun { travel, .. } => crate::silhouette::LightSource::Directional(travel),
    };
    let (mut wedges, mut inside) = (Vec::new(), Vec::new());
    for c in crate::silhouette::silhouettes_cast(mesh, source, cast) {
        let tri = mesh.triangles[c.triangle as usize];
        let v = if c.flipped {
            [tri[0], tri[2], tri[1]]
        } else {
            [tri[0], tri[1], tri[2]]
        };
        let p = v.map(|i| glam::Vec4::from_array(mesh.positions[i as usize]).truncate());
        for k in 0..3 {
            if c.silhouettes & (1 << k) == 0 {
                continue;
            }
            if let Some(w) = wedge_record(light, p[k], p[(k + 1) % 3], eye) {
                if w.e0[3] > 0.5 {
                    inside.push(wedges.len() as u32);
                }
                wedges.push(w);
            }
        }
    }
    (wedges, inside)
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
        use crate::silhouette::{AdjacencyMesh, LightSource, silhouette_edges};
        use penumbra_scene::{Mesh, Object};
        let mut scene = penumbra_scene::load_scene("default").expect("default");
        scene.objects = vec![Object {
            name: "plate".into(),
            mesh: std::sync::Arc::new(Mesh::cuboid(Vec3::new(1.0, 0.01, 1.0), 1)),
            transform: glam::Mat4::from_translation(Vec3::new(-0.35, 1.0, 0.0)),
            color: Vec3::ONE,
        }];
        let mesh = AdjacencyMesh::build(&scene);
        let top = [
            Vec3::new(-0.85, 1.005, -0.5),
            Vec3::new(0.15, 1.005, -0.5),
            Vec3::new(0.15, 1.005, 0.5),
            Vec3::new(-0.85, 1.005, 0.5),
        ];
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

    /// The technique's own CPU path on the same plate: the wedge records of its silhouette (the
    /// hard volumes' casting rule, one-sided), each edge's coverage seen from p (the sphere as
    /// the disc it shows p, the reference's cone of directions) and the centre's hard count give
    /// the plate's covered part of the light within 0.01; every edge with a non-zero term has p
    /// inside its wedge; and a camera is inside exactly the wedges whose planes hold it.
    #[test]
    fn wedge_records_give_a_plates_soft_shadow() {
        use crate::silhouette::{AdjacencyMesh, LightSource};
        use penumbra_scene::{Mesh, Object};
        let mut scene = penumbra_scene::load_scene("default").expect("default");
        scene.objects = vec![Object {
            name: "plate".into(),
            mesh: std::sync::Arc::new(Mesh::cuboid(Vec3::new(1.0, 0.01, 1.0), 1)),
            transform: glam::Mat4::from_translation(Vec3::new(-0.35, 1.0, 0.0)),
            color: Vec3::ONE,
        }];
        let mesh = AdjacencyMesh::build(&scene);
        let top = [
            Vec3::new(-0.85, 1.005, -0.5),
            Vec3::new(0.15, 1.005, -0.5),
            Vec3::new(0.15, 1.005, 0.5),
            Vec3::new(-0.85, 1.005, 0.5),
        ];
        let (centre, radius) = (Vec3::new(0.3, 4.0, 0.2), 0.5);
        let light = WedgeLight::Sphere { centre, radius };
        let cast = mesh.one_sided_cast(LightSource::Point(centre));
        let eye = Vec3::new(0.1, 0.5, 0.3);
        let (wedges, inside) = build_wedges(&mesh, light, &cast, eye);
        // The outline: the top face and the lit side beyond it (the light stands past x = 0.15).
        assert!(wedges.len() >= 4, "{} wedges", wedges.len());
        let edge = |w: &WedgeGpu| (Vec3::from_slice(&w.e0[..3]), Vec3::from_slice(&w.e1[..3]));
        for (i, w) in wedges.iter().enumerate() {
            let (a, b) = edge(w);
            let holds = Wedge::around(light, a, b).expect("wedge").contains(eye);
            assert_eq!(holds, inside.contains(&(i as u32)));
        }
        for x in [-0.9, -0.3, 0.0, 0.05, 0.1, 0.2, 0.6] {
            let p = Vec3::new(x, 0.0, 0.3);
            let t = (1.0 - p.y) / (centre - p).y;
            let h = p + (centre - p) * t;
            let hard = ((-0.85..=0.15).contains(&h.x) && (-0.5..=0.5).contains(&h.z)) as u32;
            let mut covered = hard as f32;
            for w in &wedges {
                let (a, b) = edge(w);
                let f = edge_coverage(light, p, a, b);
                if f != 0.0 {
                    assert!(Wedge::around(light, a, b).expect("wedge").contains(p));
                }
                covered += f;
            }
            let d = centre.distance(p);
            let seen = DiscLight {
                centre,
                normal: (p - centre) / d,
                radius: radius / (1.0 - (radius / d).powi(2)).sqrt(),
            };
            let truth = 1.0 - seen.covered_by(p, &top).expect("projects");
            let soft = 1.0 - covered.clamp(0.0, 1.0);
            assert!((soft - truth).abs() < 0.01, "at {p}: {soft} vs {truth}");
        }
    }

    /// An open object casts from one side only: a sheet from the side it has, a nearly closed
    /// mesh from the side without its holes, a closed one from its unlit side.
    #[test]
    fn open_objects_cast_from_one_side() {
        use crate::silhouette::{AdjacencyMesh, CAST_LIT, CAST_UNLIT, LightSource};
        use penumbra_scene::{Mesh, Object};
        let mut scene = penumbra_scene::load_scene("default").expect("default");
        // A cube without its bottom face (two triangles): open, holes facing down.
        let cube = Mesh::cuboid(Vec3::ONE, 1);
        let below: Vec<usize> = (0..cube.indices.len() / 3)
            .filter(|&t| (0..3).all(|k| cube.positions[cube.indices[3 * t + k] as usize].y < -0.4))
            .collect();
        assert_eq!(below.len(), 2);
        let mut open = cube.clone();
        open.indices = (0..cube.indices.len() / 3)
            .filter(|t| !below.contains(t))
            .flat_map(|t| cube.indices[3 * t..3 * t + 3].to_vec())
            .collect();
        let object = |name: &str, mesh: Mesh| Object {
            name: name.into(),
            mesh: std::sync::Arc::new(mesh),
            transform: glam::Mat4::IDENTITY,
            color: Vec3::ONE,
        };
        scene.objects = vec![
            object("sheet", Mesh::plane(2.0, 2.0, 2)),
            object("open box", open),
            object("box", cube),
        ];
        let mesh = AdjacencyMesh::build(&scene);
        let from_above = mesh.one_sided_cast(LightSource::Point(Vec3::new(0.2, 5.0, 0.1)));
        assert_eq!(from_above, vec![CAST_LIT, CAST_LIT, CAST_UNLIT]);
        let from_below = mesh.one_sided_cast(LightSource::Point(Vec3::new(0.2, -5.0, 0.1)));
        assert_eq!(from_below, vec![CAST_UNLIT, CAST_UNLIT, CAST_UNLIT]);
    }

    #[test]
    fn every_point_whose_view_the_edge_cuts_is_inside_its_wedge() {
        let (centre, radius) = (Vec3::new(0.0, 5.0, 0.0), 0.4);
        let (e0, e1) = (Vec3::new(-0.5, 1.0, 0.0), Vec3::new(0.5, 1.0, 0.1));
        let wedge = Wedge::new(e0, e1, centre, radius).expect("a wedge");
        let sphere_cut = |q: Vec3| {
            // The plane through q and the edge's line cuts the sphere, and the segment's
            // projection from q reaches the sphere's outline: tested by sampling the segment.
            (0..=200).any(|i| {
                let x = e0 + (e1 - e0) * (i as f32 / 200.0);
                let dir = (x - q).normalize();
                let to_c = centre - q;
                let along = to_c.dot(dir);
                along > 0.0 && (to_c - dir * along).length() < radius
            })
        };
        let (mut cut, mut inside) = (0, 0);
        for i in 0..40 {
            for j in 0..40 {
                let q = Vec3::new(
                    -1.5 + 3.0 * i as f32 / 39.0,
                    0.0,
                    -1.5 + 3.0 * j as f32 / 39.0,
                );
                if sphere_cut(q) {
                    cut += 1;
                    let d = wedge.planes.map(|p| p.distance(q));
                    assert!(
                        wedge.contains(q),
                        "{q} sees the edge cross the light: {d:?}"
                    );
                }
                inside += wedge.contains(q) as usize;
            }
        }
        // The penumbra is a strip 2R/4 = 0.2 m wide along the 1 m edge's shadow: ~45 of the
        // 1600 points. The wedge is tight: it holds few more than the sampled segment finds
        // (the sphere's outline against the flat cut near the ends).
        assert!(
            cut > 30 && inside <= cut + cut / 5,
            "cut {cut}, inside {inside}"
        );
        assert!(
            !wedge.contains(Vec3::new(0.0, 3.0, 0.0)),
            "between the edge and the light"
        );
    }
}
