//! Soft shadow volumes' geometry: the penumbra wedge of a silhouette edge (its planes, and
//! the record the GPU draws), every wedge of a light built on the CPU (the technique's CPU
//! path), and an edge's signed part of the emitter seen from a point (the coverage shader's
//! twin).

use glam::{DVec2, Vec3};

use super::edge_term_f64;

/// A plane n · x + d = 0; the wedge lies where every plane of it is ≤ 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// The unit normal, pointing out of the wedge.
    pub n: Vec3,
    /// The offset: −n · p for any point p on the plane (world units).
    pub d: f32,
}

impl Plane {
    fn through(n: Vec3, p: Vec3) -> Plane {
        Plane { n, d: -n.dot(p) }
    }

    fn distance(&self, q: Vec3) -> f32 {
        self.n.dot(q) + self.d
    }
}

/// The emitter as the wedges are built around it: a sphere, or the sun's cone of directions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WedgeLight {
    /// A point or spot light's emitter sphere.
    Sphere {
        /// The sphere's centre, world space.
        centre: Vec3,
        /// Its radius, world units.
        radius: f32,
    },
    /// The sun: the directions within its angular radius of its direction of travel.
    Sun {
        /// The direction the light travels (normalised where used).
        travel: Vec3,
        /// The sun's angular radius, radians.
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

    fn contains(&self, q: Vec3) -> bool {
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
    /// The edge's first end, world space; w = 1 where the camera is inside the wedge, else 0.
    pub e0: [f32; 4],
    /// Its second end, world space; w = 1.
    pub e1: [f32; 4],
    /// At e0, the direction (away from the light; w = 0) in which the front plane meets the
    /// end plane there.
    pub f0: [f32; 4],
    /// At e0, the same for the back plane.
    pub b0: [f32; 4],
    /// At e1, the front plane against the end plane there.
    pub f1: [f32; 4],
    /// At e1, the back plane against the end plane there.
    pub b1: [f32; 4],
}

pub(crate) const WEDGE_STRUCT: crate::shared::SharedStruct =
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
    for (a, b) in crate::silhouette::casting_edges(mesh, source, cast) {
        if let Some(w) = wedge_record(light, a, b, eye) {
            if w.e0[3] > 0.5 {
                inside.push(wedges.len() as u32);
            }
            wedges.push(w);
        }
    }
    (wedges, inside)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wedges::{DiscLight, Emitter};

    /// The technique's own CPU path on the same plate: the wedge records of its silhouette (the
    /// hard volumes' casting rule, one-sided), each edge's coverage seen from p (the sphere as
    /// the disc it shows p, the reference's cone of directions) and the centre's hard count give
    /// the plate's covered part of the light within 0.01; every edge with a non-zero term has p
    /// inside its wedge; and a camera is inside exactly the wedges whose planes hold it.
    #[test]
    fn wedge_records_give_a_plates_soft_shadow() {
        use crate::silhouette::LightSource;
        let (mesh, top) = crate::wedges::plate();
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
