//! Indexed triangle meshes and the procedural shapes the built-in scenes are made of.
//!
//! Every mesh is in its own object space (`_os`); [`crate::Object`] places it in the world.
//! Triangles are counter-clockwise seen from outside (wgpu's default front face).

use std::collections::HashMap;

use glam::{Mat4, Vec3};

/// Möller–Trumbore: the distance `t > 0` along `d` (not necessarily unit) at which the ray
/// `o + t d` crosses triangle `[a, b, c]` (either side), or None.
pub fn ray_triangle(o: Vec3, d: Vec3, [a, b, c]: [Vec3; 3]) -> Option<f32> {
    let (e1, e2) = (b - a, c - a);
    let pv = d.cross(e2);
    let det = e1.dot(pv);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / det;
    let tv = o - a;
    let u = tv.dot(pv) * inv;
    let qv = tv.cross(e1);
    let v = d.dot(qv) * inv;
    let t = e2.dot(qv) * inv;
    (u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > 0.0).then_some(t)
}

/// An indexed triangle mesh with one normal per vertex.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Vertex positions, object space.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, object space, one per position (same index).
    pub normals: Vec<Vec3>,
    /// Triangle list: three indices into `positions` per triangle, counter-clockwise seen from
    /// outside.
    pub indices: Vec<u32>,
}

/// Axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The lowest corner: the component-wise minimum of what the box holds.
    pub min: Vec3,
    /// The highest corner: the component-wise maximum.
    pub max: Vec3,
}

impl Aabb {
    /// The box that holds nothing (`min` +∞, `max` −∞): the start of a fold with `grow` or
    /// `union`, and what `from_points` gives for no points.
    pub const EMPTY: Aabb = Aabb {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    /// The smallest box holding every point.
    pub fn from_points(points: impl IntoIterator<Item = Vec3>) -> Aabb {
        let mut b = Aabb::EMPTY;
        for p in points {
            b.grow(p);
        }
        b
    }
    /// Enlarges the box just enough to hold `p`.
    pub fn grow(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }
    /// The smallest box holding both boxes.
    pub(crate) fn union(&self, o: &Aabb) -> Aabb {
        Aabb {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }
    /// Whether the box holds no point, as [`Aabb::EMPTY`] (a box grown from a point never is).
    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x
    }
    /// The box's centre (not a number for an empty box).
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }
    /// The box's size along each axis, `max − min`, in the box's units.
    pub fn extent(&self) -> Vec3 {
        self.max - self.min
    }
    /// The eight corners: bit 0 of the index picks `max.x` over `min.x`, bit 1 `max.y`,
    /// bit 2 `max.z`.
    pub fn corners(&self) -> [Vec3; 8] {
        let (a, b) = (self.min, self.max);
        [
            Vec3::new(a.x, a.y, a.z),
            Vec3::new(b.x, a.y, a.z),
            Vec3::new(a.x, b.y, a.z),
            Vec3::new(b.x, b.y, a.z),
            Vec3::new(a.x, a.y, b.z),
            Vec3::new(b.x, a.y, b.z),
            Vec3::new(a.x, b.y, b.z),
            Vec3::new(b.x, b.y, b.z),
        ]
    }
    /// Whether `p` lies inside the box or on its boundary.
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }
    /// The box around this box's eight corners moved by `m`: it holds whatever this box
    /// holds, moved, but is looser than a box around the moved contents themselves.
    pub fn transformed(&self, m: &Mat4) -> Aabb {
        Aabb::from_points(self.corners().map(|c| m.transform_point3(c)))
    }
}

impl Mesh {
    /// Triangles in the mesh, `indices.len() / 3`.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// The object-space box around every vertex (those no triangle uses included).
    pub(crate) fn bounds(&self) -> Aabb {
        Aabb::from_points(self.positions.iter().copied())
    }

    /// Each triangle's three object-space corners, in index order.
    pub fn triangles(&self) -> impl Iterator<Item = [Vec3; 3]> + '_ {
        self.indices.chunks_exact(3).map(|t| {
            [
                self.positions[t[0] as usize],
                self.positions[t[1] as usize],
                self.positions[t[2] as usize],
            ]
        })
    }

    /// Signed volume enclosed by the mesh (positive for a closed, outward-facing surface).
    pub fn signed_volume(&self) -> f32 {
        self.triangles()
            .map(|[a, b, c]| a.dot(b.cross(c)) / 6.0)
            .sum()
    }

    /// Replaces the normals with area-weighted smooth normals; vertices that share a position
    /// (seams) share a normal, so a seam-split mesh shades without visible cracks.
    pub fn compute_smooth_normals(&mut self) {
        let weld = weld_by_position(&self.positions);
        let mut acc = vec![Vec3::ZERO; weld.positions.len()];
        for t in self.indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| self.positions[t[k] as usize]);
            let n = (b - a).cross(c - a); // length = 2 * area: area weighting
            for &i in t {
                acc[weld.remap[i as usize] as usize] += n;
            }
        }
        self.normals = (0..self.positions.len())
            .map(|i| acc[weld.remap[i] as usize].normalize_or(Vec3::Y))
            .collect();
    }

    /// Drops triangles whose area is zero (or not a number); returns how many were dropped.
    pub fn remove_degenerate_triangles(&mut self) -> usize {
        let before = self.triangle_count();
        let pos = &self.positions;
        let kept: Vec<u32> = self
            .indices
            .chunks_exact(3)
            .filter(|t| {
                let [a, b, c] = [0, 1, 2].map(|k| pos[t[k] as usize]);
                let area2 = (b - a).cross(c - a).length();
                area2.is_finite() && area2 > 0.0 && t[0] != t[1] && t[1] != t[2] && t[0] != t[2]
            })
            .flatten()
            .copied()
            .collect();
        self.indices = kept;
        before - self.triangle_count()
    }

    /// Appends `other`'s vertices and triangles (its indices shifted past this mesh's
    /// vertices): one mesh of both, in one object space.
    pub(crate) fn append(&mut self, other: &Mesh) {
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.normals.extend_from_slice(&other.normals);
        self.indices.extend(other.indices.iter().map(|i| i + base));
    }

    /// Moves the mesh by `m` in place: positions by `m`, normals by its inverse transpose and
    /// renormalised, so that they stay perpendicular under a non-uniform scale.
    pub(crate) fn transform(&mut self, m: &Mat4) {
        let nm = m.inverse().transpose();
        for p in &mut self.positions {
            *p = m.transform_point3(*p);
        }
        for n in &mut self.normals {
            *n = nm.transform_vector3(*n).normalize_or(Vec3::Y);
        }
    }

    // --- procedural shapes -------------------------------------------------------------

    /// The plane y = 0 facing +y, `sx` by `sz`, centred on the origin, split into `tiles`².
    pub fn plane(sx: f32, sz: f32, tiles: u32) -> Mesh {
        let mut m = Mesh::default();
        m.push_quad(
            Vec3::ZERO,
            Vec3::Z * (sz * 0.5),
            Vec3::X * (sx * 0.5),
            tiles.max(1),
        );
        m
    }

    /// An axis-aligned box of the given size centred on the origin, with flat faces
    /// (4 vertices per face: positions repeat along edges, as in most real meshes).
    /// `tiles` subdivides each face (large boxes used as walls want a finer tessellation).
    pub fn cuboid(size: Vec3, tiles: u32) -> Mesh {
        let h = size * 0.5;
        let mut m = Mesh::default();
        let faces = [
            (Vec3::X, Vec3::Y, Vec3::Z),
            (-Vec3::X, Vec3::Z, Vec3::Y),
            (Vec3::Y, Vec3::Z, Vec3::X),
            (-Vec3::Y, Vec3::X, Vec3::Z),
            (Vec3::Z, Vec3::X, Vec3::Y),
            (-Vec3::Z, Vec3::Y, Vec3::X),
        ];
        for (n, u, v) in faces {
            // u × v = n for every row above.
            m.push_quad(n * h, u * h, v * h, tiles.max(1));
        }
        m
    }

    /// A UV sphere of radius `r`: `segments` around, `rings` from pole to pole, with a single
    /// vertex at each pole, so the mesh is closed without welding.
    pub fn sphere(r: f32, segments: u32, rings: u32) -> Mesh {
        let (segments, rings) = (segments.max(3), rings.max(2));
        let mut m = Mesh::default();
        let dir = |i: u32, j: u32| {
            let theta = std::f32::consts::PI * i as f32 / rings as f32;
            let phi = std::f32::consts::TAU * j as f32 / segments as f32;
            Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            )
        };
        m.positions.push(Vec3::Y * r);
        m.normals.push(Vec3::Y);
        for i in 1..rings {
            for j in 0..segments {
                let d = dir(i, j);
                m.positions.push(d * r);
                m.normals.push(d);
            }
        }
        let bottom = m.positions.len() as u32;
        m.positions.push(-Vec3::Y * r);
        m.normals.push(-Vec3::Y);
        let ring = |i: u32, j: u32| 1 + (i - 1) * segments + (j % segments);
        for j in 0..segments {
            m.push_oriented(0, ring(1, j), ring(1, j + 1));
            m.push_oriented(ring(rings - 1, j), bottom, ring(rings - 1, j + 1));
        }
        for i in 1..rings - 1 {
            for j in 0..segments {
                let (a, b, c, d) = (
                    ring(i, j),
                    ring(i, j + 1),
                    ring(i + 1, j + 1),
                    ring(i + 1, j),
                );
                m.push_oriented(a, b, c);
                m.push_oriented(a, c, d);
            }
        }
        m
    }

    /// A torus around the y axis: `major` radius of the ring, `minor` radius of the tube.
    pub fn torus(major: f32, minor: f32, segments: u32, sides: u32) -> Mesh {
        let (segments, sides) = (segments.max(3), sides.max(3));
        let mut m = Mesh::default();
        for i in 0..segments {
            let u = std::f32::consts::TAU * i as f32 / segments as f32;
            let ring_dir = Vec3::new(u.cos(), 0.0, u.sin());
            for j in 0..sides {
                let v = std::f32::consts::TAU * j as f32 / sides as f32;
                let n = ring_dir * v.cos() + Vec3::Y * v.sin();
                m.positions.push(ring_dir * major + n * minor);
                m.normals.push(n);
            }
        }
        let idx = |i: u32, j: u32| (i % segments) * sides + (j % sides);
        for i in 0..segments {
            for j in 0..sides {
                let (a, b, c, d) = (idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1));
                m.push_oriented(a, b, c);
                m.push_oriented(a, c, d);
            }
        }
        m
    }

    /// A closed cylinder around the y axis, centred on the origin, with flat caps
    /// (cap vertices repeat the rim's positions with their own normals).
    pub fn cylinder(radius: f32, height: f32, segments: u32) -> Mesh {
        let segments = segments.max(3);
        let hy = height * 0.5;
        let mut m = Mesh::default();
        let rim = |j: u32| {
            let a = std::f32::consts::TAU * j as f32 / segments as f32;
            Vec3::new(a.cos(), 0.0, a.sin())
        };
        // side: two rings with radial normals
        for j in 0..segments {
            let d = rim(j);
            m.positions.push(d * radius + Vec3::Y * hy);
            m.normals.push(d);
            m.positions.push(d * radius - Vec3::Y * hy);
            m.normals.push(d);
        }
        for j in 0..segments {
            let (t0, b0) = (2 * j, 2 * j + 1);
            let (t1, b1) = (2 * ((j + 1) % segments), 2 * ((j + 1) % segments) + 1);
            m.push_oriented(t0, b0, b1);
            m.push_oriented(t0, b1, t1);
        }
        // caps: a centre vertex and a rim of their own
        for (y, n) in [(hy, Vec3::Y), (-hy, -Vec3::Y)] {
            let centre = m.positions.len() as u32;
            m.positions.push(Vec3::Y * y);
            m.normals.push(n);
            for j in 0..segments {
                m.positions.push(rim(j) * radius + Vec3::Y * y);
                m.normals.push(n);
            }
            for j in 0..segments {
                m.push_oriented(centre, centre + 1 + j, centre + 1 + (j + 1) % segments);
            }
        }
        m
    }

    /// A quad centred on `c` with half-axes `u`, `v` (normal u × v), split into `tiles`².
    fn push_quad(&mut self, c: Vec3, u: Vec3, v: Vec3, tiles: u32) {
        let n = u.cross(v).normalize();
        let base = self.positions.len() as u32;
        for i in 0..=tiles {
            for j in 0..=tiles {
                let s = 2.0 * i as f32 / tiles as f32 - 1.0;
                let t = 2.0 * j as f32 / tiles as f32 - 1.0;
                self.positions.push(c + u * s + v * t);
                self.normals.push(n);
            }
        }
        let idx = |i: u32, j: u32| base + i * (tiles + 1) + j;
        for i in 0..tiles {
            for j in 0..tiles {
                let (a, b, c, d) = (idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1));
                self.indices.extend([a, b, c, a, c, d]);
            }
        }
    }

    /// Pushes a triangle, ordered so that its geometric normal agrees with its vertex normals
    /// (the procedural shapes know their outward normals analytically).
    fn push_oriented(&mut self, a: u32, b: u32, c: u32) {
        let [pa, pb, pc] = [a, b, c].map(|i| self.positions[i as usize]);
        let [na, nb, nc] = [a, b, c].map(|i| self.normals[i as usize]);
        if (pb - pa).cross(pc - pa).dot(na + nb + nc) >= 0.0 {
            self.indices.extend([a, b, c]);
        } else {
            self.indices.extend([a, c, b]);
        }
    }
}

/// Result of welding: unique positions and, for every input vertex, its welded index.
pub struct Weld {
    /// One position per welded vertex: the first input vertex of each cluster, in input order.
    pub positions: Vec<Vec3>,
    /// Per input vertex, the index of its welded vertex in `positions`.
    pub remap: Vec<u32>,
}

/// Merges vertices closer than a tolerance relative to the mesh size (1e-6 of the bounding
/// box diagonal: far below any modelled feature, far above float noise in exported seams).
pub fn weld_by_position(positions: &[Vec3]) -> Weld {
    let bounds = Aabb::from_points(positions.iter().copied());
    let diag = if bounds.is_empty() {
        1.0
    } else {
        bounds.extent().length().max(f32::MIN_POSITIVE)
    };
    let eps = diag * 1e-6;
    // Cells from the box's corner: at most 1e6 cells along the diagonal, whatever the mesh's
    // distance from the origin (an absolute key saturates far from it, or when every vertex
    // coincides and eps is denormal).
    let origin = if bounds.is_empty() {
        Vec3::ZERO
    } else {
        bounds.min
    };
    let key = |p: Vec3| {
        let q = ((p - origin) / eps).floor();
        (q.x as i64, q.y as i64, q.z as i64)
    };
    let mut grid: HashMap<(i64, i64, i64), Vec<u32>> = HashMap::new();
    let mut out = Weld {
        positions: Vec::new(),
        remap: Vec::with_capacity(positions.len()),
    };
    for &p in positions {
        let (kx, ky, kz) = key(p);
        let mut found = None;
        'search: for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let cell = (
                        kx.saturating_add(dx),
                        ky.saturating_add(dy),
                        kz.saturating_add(dz),
                    );
                    if let Some(cands) = grid.get(&cell) {
                        for &c in cands {
                            if out.positions[c as usize].distance(p) <= eps {
                                found = Some(c);
                                break 'search;
                            }
                        }
                    }
                }
            }
        }
        let idx = found.unwrap_or_else(|| {
            let i = out.positions.len() as u32;
            out.positions.push(p);
            grid.entry((kx, ky, kz)).or_default().push(i);
            i
        });
        out.remap.push(idx);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_outward(m: &Mesh, name: &str) {
        for t in m.indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
            let n = [0, 1, 2].map(|k| m.normals[t[k] as usize]);
            let g = (b - a).cross(c - a);
            assert!(
                g.dot(n[0] + n[1] + n[2]) > 0.0,
                "{name}: triangle {t:?} faces inward"
            );
        }
    }

    #[test]
    fn procedural_shapes_face_outwards_and_enclose_their_volume() {
        use std::f32::consts::PI;
        // Volumes of the tessellated shapes approach the closed forms from below;
        // the tolerances are the tessellation error at the chosen resolution.
        let b = Mesh::cuboid(Vec3::new(1.0, 2.0, 3.0), 2);
        assert_outward(&b, "box");
        assert!((b.signed_volume() - 6.0).abs() < 1e-4);

        let s = Mesh::sphere(1.0, 64, 32);
        assert_outward(&s, "sphere");
        let v = 4.0 / 3.0 * PI;
        assert!(
            (s.signed_volume() - v).abs() / v < 0.01,
            "{}",
            s.signed_volume()
        );

        let t = Mesh::torus(1.0, 0.25, 64, 32);
        assert_outward(&t, "torus");
        let v = 2.0 * PI * PI * 1.0 * 0.25 * 0.25;
        assert!(
            (t.signed_volume() - v).abs() / v < 0.01,
            "{}",
            t.signed_volume()
        );

        let c = Mesh::cylinder(0.5, 2.0, 64);
        assert_outward(&c, "cylinder");
        let v = PI * 0.25 * 2.0;
        assert!(
            (c.signed_volume() - v).abs() / v < 0.01,
            "{}",
            c.signed_volume()
        );

        let p = Mesh::plane(2.0, 4.0, 1);
        assert_outward(&p, "plane");
        assert!(p.normals.iter().all(|n| *n == Vec3::Y));
        assert_eq!(p.bounds().extent(), Vec3::new(2.0, 0.0, 4.0));
    }

    #[test]
    fn degenerate_triangles_are_dropped() {
        let mut m = Mesh::plane(1.0, 1.0, 1);
        m.indices.extend([0, 0, 1, 0, 1, 1]);
        assert_eq!(m.remove_degenerate_triangles(), 2);
        assert_eq!(m.triangle_count(), 2);
    }
}
