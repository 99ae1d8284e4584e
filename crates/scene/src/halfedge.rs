//! Half-edge adjacency for triangle meshes, built after welding vertices by position.
//!
//! Real meshes are messy: seams split vertices (spot), scans have holes (the bunny), modelled
//! meshes have non-manifold seams (the teapot). None of these is an error here: boundary and
//! non-manifold edges are detected, counted and left without a twin, never a panic.
//!
//! Half-edge `3 f + k` belongs to face `f` and runs from its vertex `k` to vertex `k + 1`.

use std::collections::HashMap;

use glam::Vec3;

use crate::mesh::Mesh;

/// Marks a missing twin (boundary or non-manifold edge).
pub const NONE: u32 = u32::MAX;

/// One directed edge of a triangle (see the module doc for how they are numbered).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct HalfEdge {
    /// Vertex the half-edge starts at (welded index).
    pub origin: u32,
    /// The opposite half-edge of the neighbouring face, or [`NONE`].
    pub twin: u32,
    /// Next half-edge around the same face.
    pub next: u32,
    /// The triangle it belongs to (`h / 3` for half-edge `h`), an index into
    /// [`HalfEdgeMesh::triangles`].
    pub face: u32,
}

pub use crate::mesh::{Weld, weld_by_position};

/// Counts that describe how clean a mesh is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MeshReport {
    /// Welded vertices that at least one kept triangle uses.
    pub vertices: usize,
    /// Triangles kept (degenerate ones dropped).
    pub faces: usize,
    /// Undirected edges.
    pub edges: usize,
    /// Edges with exactly one face.
    pub boundary_edges: usize,
    /// Edges with more than two faces, or two faces that disagree on orientation.
    pub non_manifold_edges: usize,
    /// Triangles dropped because two of their welded corners coincide.
    pub degenerate_faces: usize,
}

impl MeshReport {
    /// Whether every edge has exactly two faces that agree on orientation: a closed,
    /// consistently oriented surface (what silhouette-based shadow volumes assume).
    pub fn is_closed_manifold(&self) -> bool {
        self.boundary_edges == 0 && self.non_manifold_edges == 0
    }
    /// V − E + F: 2 for a sphere, 0 for a torus (for closed meshes, 2 − 2·genus).
    pub fn euler_characteristic(&self) -> i64 {
        self.vertices as i64 - self.edges as i64 + self.faces as i64
    }
}

/// A triangle mesh's half-edge adjacency over vertices welded by position, with the
/// [`MeshReport`] of how clean it is. Boundary and non-manifold edges have no twin.
pub struct HalfEdgeMesh {
    /// Welded vertex positions.
    pub positions: Vec<Vec3>,
    /// Per input vertex, its welded vertex.
    pub remap: Vec<u32>,
    /// Triangles over welded vertices (degenerate ones removed).
    pub triangles: Vec<[u32; 3]>,
    /// Three per triangle: half-edge `3 f + k` runs from corner `k` of triangle `f` to corner
    /// `k + 1`.
    pub half_edges: Vec<HalfEdge>,
    /// One outgoing half-edge per vertex (a boundary one where there is one), or [`NONE`]
    /// for a vertex no triangle uses.
    pub vertex_edge: Vec<u32>,
    /// Per half-edge: true where its edge is non-manifold (so it has no twin but is no boundary).
    pub non_manifold: Vec<bool>,
    /// Counts of vertices, faces, edges, and of the boundary, non-manifold and degenerate ones.
    pub report: MeshReport,
}

impl HalfEdgeMesh {
    /// The adjacency of `mesh` (its positions and indices; normals play no part).
    pub fn from_mesh(mesh: &Mesh) -> HalfEdgeMesh {
        Self::build(&mesh.positions, &mesh.indices)
    }

    /// Welds `positions` and builds the adjacency of the triangle list `indices` (three per
    /// triangle, each below `positions.len()`). Any soup of triangles builds: holes, seams and
    /// non-manifold edges are counted in the report, degenerate triangles dropped.
    pub fn build(positions: &[Vec3], indices: &[u32]) -> HalfEdgeMesh {
        let weld = weld_by_position(positions);
        let mut report = MeshReport::default();
        let mut triangles = Vec::with_capacity(indices.len() / 3);
        for t in indices.chunks_exact(3) {
            let w = [0, 1, 2].map(|k| weld.remap[t[k] as usize]);
            if w[0] == w[1] || w[1] == w[2] || w[0] == w[2] {
                report.degenerate_faces += 1;
            } else {
                triangles.push(w);
            }
        }

        let mut half_edges = Vec::with_capacity(triangles.len() * 3);
        for (f, t) in triangles.iter().enumerate() {
            for (k, &origin) in t.iter().enumerate() {
                half_edges.push(HalfEdge {
                    origin,
                    twin: NONE,
                    next: (3 * f + (k + 1) % 3) as u32,
                    face: f as u32,
                });
            }
        }

        // Group half-edges by undirected edge, then pair the clean ones.
        let mut edges: HashMap<(u32, u32), Vec<u32>> = HashMap::with_capacity(half_edges.len());
        for (h, he) in half_edges.iter().enumerate() {
            let dest = half_edges[he.next as usize].origin;
            let key = (he.origin.min(dest), he.origin.max(dest));
            edges.entry(key).or_default().push(h as u32);
        }
        report.edges = edges.len();
        let mut non_manifold = vec![false; half_edges.len()];
        for list in edges.values() {
            match list.as_slice() {
                [_] => report.boundary_edges += 1,
                &[a, b] if half_edges[a as usize].origin != half_edges[b as usize].origin => {
                    half_edges[a as usize].twin = b;
                    half_edges[b as usize].twin = a;
                }
                _ => {
                    report.non_manifold_edges += 1;
                    for &h in list {
                        non_manifold[h as usize] = true;
                    }
                }
            }
        }

        let mut vertex_edge = vec![NONE; weld.positions.len()];
        for (h, he) in half_edges.iter().enumerate() {
            let slot = &mut vertex_edge[he.origin as usize];
            if *slot == NONE || he.twin == NONE {
                *slot = h as u32;
            }
        }
        report.vertices = vertex_edge.iter().filter(|&&h| h != NONE).count();
        report.faces = triangles.len();

        HalfEdgeMesh {
            positions: weld.positions,
            remap: weld.remap,
            triangles,
            half_edges,
            vertex_edge,
            non_manifold,
            report,
        }
    }

    /// Checks the structure's invariants: three half-edges per face whose `next` cycle has
    /// length 3 within the face, origins the face's corners; every twin's twin is itself and
    /// runs the other way; half-edges without a twin are exactly the boundary ones (one per
    /// boundary edge) and the non-manifold ones; the edge count adds up; each vertex's edge
    /// leaves it. The first violation, named, or Ok. (The half-edge fuzz target asserts this
    /// on every triangle soup it builds.)
    pub fn check(&self) -> Result<(), String> {
        let n = self.half_edges.len();
        if n != 3 * self.triangles.len() || self.non_manifold.len() != n {
            return Err(format!("{n} half-edges for {} faces", self.triangles.len()));
        }
        let (mut paired, mut lone) = (0usize, 0usize);
        for (h, he) in self.half_edges.iter().enumerate() {
            let (f, k) = (h / 3, h % 3);
            let n1 = he.next as usize;
            if he.face as usize != f || n1 / 3 != f || n1 == h {
                return Err(format!(
                    "half-edge {h}: next {n1} or face {} not its own",
                    he.face
                ));
            }
            if self.half_edges[self.prev(h as u32) as usize].next as usize != h {
                return Err(format!("half-edge {h}: next cycle is not of length 3"));
            }
            if he.origin != self.triangles[f][k] {
                return Err(format!(
                    "half-edge {h}: origin is not corner {k} of face {f}"
                ));
            }
            match he.twin {
                NONE if self.non_manifold[h] => {}
                NONE => lone += 1,
                t if (t as usize) >= n => {
                    return Err(format!("half-edge {h}: twin {t} out of range"));
                }
                t => {
                    let tw = &self.half_edges[t as usize];
                    if tw.twin as usize != h || t as usize == h {
                        return Err(format!("half-edge {h}: twin {t}'s twin is {}", tw.twin));
                    }
                    if tw.origin != self.dest(h as u32) || self.dest(t) != he.origin {
                        return Err(format!(
                            "half-edge {h}: twin {t} does not run the other way"
                        ));
                    }
                    if self.non_manifold[h] {
                        return Err(format!("half-edge {h}: non-manifold yet twinned"));
                    }
                    paired += 1;
                }
            }
        }
        let r = &self.report;
        if lone != r.boundary_edges {
            return Err(format!(
                "{lone} untwinned half-edges, {} boundary edges",
                r.boundary_edges
            ));
        }
        if paired / 2 + r.boundary_edges + r.non_manifold_edges != r.edges {
            return Err(format!(
                "{} twinned pairs + {} boundary + {} non-manifold != {} edges",
                paired / 2,
                r.boundary_edges,
                r.non_manifold_edges,
                r.edges
            ));
        }
        for (v, &h) in self.vertex_edge.iter().enumerate() {
            if h != NONE
                && self
                    .half_edges
                    .get(h as usize)
                    .is_none_or(|e| e.origin as usize != v)
            {
                return Err(format!("vertex {v}: its edge {h} does not leave it"));
            }
        }
        if r.faces != self.triangles.len() {
            return Err(format!(
                "report says {} faces, {} built",
                r.faces,
                self.triangles.len()
            ));
        }
        Ok(())
    }

    /// Per triangle, the neighbouring triangle across each of its edges (edge `k` runs from
    /// its vertex `k` to `k + 1`), or [`NONE`] at a boundary or non-manifold edge: the
    /// "triangles with adjacency" a geometry shader would be fed, as face indices.
    pub fn triangle_adjacency(&self) -> Vec<[u32; 3]> {
        (0..self.triangles.len())
            .map(|f| {
                [0, 1, 2].map(|k| match self.half_edges[3 * f + k].twin {
                    NONE => NONE,
                    t => self.half_edges[t as usize].face,
                })
            })
            .collect()
    }

    /// The vertex half-edge `h` ends at (welded index).
    fn dest(&self, h: u32) -> u32 {
        self.half_edges[self.half_edges[h as usize].next as usize].origin
    }

    /// The half-edge before `h` around its face (the one that ends where `h` starts).
    fn prev(&self, h: u32) -> u32 {
        let n = self.half_edges[h as usize].next;
        self.half_edges[n as usize].next
    }

    /// The outgoing half-edges of vertex `v`, in order around it. At a boundary vertex the walk
    /// starts at the boundary; at a non-manifold vertex it covers one fan of faces only.
    pub fn outgoing(&self, v: u32) -> Vec<u32> {
        let start = self.vertex_edge[v as usize];
        let mut out = Vec::new();
        if start == NONE {
            return out;
        }
        // Rotate one way: h -> twin(prev(h)) keeps the origin at v.
        let mut h = start;
        loop {
            out.push(h);
            let t = self.half_edges[self.prev(h) as usize].twin;
            if t == NONE || t == start || out.len() > self.half_edges.len() {
                if t == start {
                    return out; // closed fan
                }
                break;
            }
            h = t;
        }
        // Open fan: also rotate the other way from the start: h -> next(twin(h)).
        let mut h = start;
        loop {
            let t = self.half_edges[h as usize].twin;
            if t == NONE {
                break;
            }
            h = self.half_edges[t as usize].next;
            if out.contains(&h) {
                break;
            }
            out.insert(0, h);
        }
        out
    }

    /// The neighbouring vertices of `v` (its one-ring), in order around it.
    pub fn one_ring(&self, v: u32) -> Vec<u32> {
        let out = self.outgoing(v);
        let mut ring: Vec<u32> = out.iter().map(|&h| self.dest(h)).collect();
        // At a boundary the last neighbour is reached only by the previous edge of the last face.
        if let Some(&last) = out.last() {
            let p = self.prev(last);
            if self.half_edges[p as usize].twin == NONE {
                let o = self.half_edges[p as usize].origin;
                if !ring.contains(&o) {
                    ring.push(o);
                }
            }
        }
        ring
    }

    /// Closed loops of boundary half-edges (holes of an open mesh), as vertex lists.
    /// Non-manifold edges are not boundaries; where several boundary loops touch at one vertex,
    /// loops are split there.
    pub fn boundary_loops(&self) -> Vec<Vec<u32>> {
        let mut by_origin: HashMap<u32, Vec<u32>> = HashMap::new();
        let mut boundary = Vec::new();
        for (h, he) in self.half_edges.iter().enumerate() {
            if self.is_boundary(h as u32) {
                by_origin.entry(he.origin).or_default().push(h as u32);
                boundary.push(h as u32);
            }
        }
        let mut used = vec![false; self.half_edges.len()];
        let mut loops = Vec::new();
        for &start in &boundary {
            if used[start as usize] {
                continue;
            }
            let mut lp = Vec::new();
            let mut h = start;
            loop {
                used[h as usize] = true;
                lp.push(self.half_edges[h as usize].origin);
                let d = self.dest(h);
                let next = by_origin
                    .get(&d)
                    .and_then(|c| c.iter().copied().find(|&c| !used[c as usize]));
                match next {
                    Some(n) => h = n,
                    None => break,
                }
            }
            loops.push(lp);
        }
        loops
    }

    /// True when half-edge `h` lies on an edge with exactly one face (not a non-manifold one).
    pub fn is_boundary(&self, h: u32) -> bool {
        self.half_edges[h as usize].twin == NONE && !self.non_manifold[h as usize]
    }
}

#[cfg(test)]
mod tests {

    /// The invariants hold on a clean closed mesh, a holed one and a non-manifold one, and a
    /// deliberately broken twin is caught (what the fuzz target would report).
    #[test]
    fn invariants_hold_and_a_broken_twin_is_caught() {
        let sphere = Mesh::sphere(1.0, 12, 6);
        let mut holed = Mesh::cuboid(Vec3::ONE, 2);
        holed.indices.truncate(holed.indices.len() - 6);
        let fin = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z, Vec3::NEG_Z],
            normals: vec![Vec3::Y; 5],
            indices: vec![0, 1, 2, 1, 0, 3, 0, 1, 4],
        };
        for m in [&sphere, &holed, &fin] {
            HalfEdgeMesh::from_mesh(m).check().expect("invariants");
        }
        let mut broken = HalfEdgeMesh::from_mesh(&sphere);
        let t = broken.half_edges[0].twin;
        broken.half_edges[0].twin = broken.half_edges[t as usize].next;
        let e = broken.check().expect_err("a broken twin");
        assert!(e.contains("twin"), "{e}");
    }

    use super::*;

    fn closed(m: &Mesh) -> HalfEdgeMesh {
        let he = HalfEdgeMesh::from_mesh(m);
        assert!(he.report.is_closed_manifold(), "{:?}", he.report);
        assert!(he.half_edges.iter().all(|h| h.twin != NONE));
        for (i, h) in he.half_edges.iter().enumerate() {
            let t = &he.half_edges[h.twin as usize];
            assert_eq!(t.twin as usize, i);
            assert_eq!(t.origin, he.dest(i as u32));
        }
        he
    }

    #[test]
    fn adjacency_is_symmetric_and_shares_an_edge() {
        let he = closed(&Mesh::sphere(1.0, 12, 6));
        let adj = he.triangle_adjacency();
        for (f, n) in adj.iter().enumerate() {
            for (k, &g) in n.iter().enumerate() {
                assert_ne!(g, NONE, "closed mesh: face {f} edge {k}");
                let g = g as usize;
                // The neighbour lists f back, across the same two vertices (reversed).
                let kb = adj[g]
                    .iter()
                    .position(|&x| x as usize == f)
                    .expect("symmetric");
                let t = he.triangles[f];
                let u = he.triangles[g];
                assert_eq!((t[k], t[(k + 1) % 3]), (u[(kb + 1) % 3], u[kb]));
            }
        }
        // An open single quad: each triangle has one neighbour and two boundary edges.
        let plane = HalfEdgeMesh::from_mesh(&Mesh::plane(1.0, 1.0, 1));
        for n in plane.triangle_adjacency() {
            assert_eq!(n.iter().filter(|&&g| g == NONE).count(), 2);
        }
    }

    #[test]
    fn every_half_edge_of_a_closed_mesh_has_a_twin() {
        closed(&Mesh::cuboid(Vec3::ONE, 3));
        closed(&Mesh::cylinder(0.5, 1.0, 24));
    }

    #[test]
    fn euler_characteristic_of_sphere_and_torus() {
        assert_eq!(
            closed(&Mesh::sphere(1.0, 32, 16))
                .report
                .euler_characteristic(),
            2
        );
        assert_eq!(
            closed(&Mesh::torus(1.0, 0.3, 32, 12))
                .report
                .euler_characteristic(),
            0
        );
        // The box repeats positions along every edge: welding makes it one closed surface.
        assert_eq!(closed(&Mesh::cuboid(Vec3::ONE, 1)).report.vertices, 8);
    }

    #[test]
    fn one_ring_of_interior_and_boundary_vertices() {
        // Sphere pole: every vertex of the first ring, in order.
        let he = closed(&Mesh::sphere(1.0, 12, 6));
        let ring = he.one_ring(0);
        assert_eq!(ring.len(), 12);
        // A tiled plane: the centre vertex of a 2x2 tiling has 6 neighbours (two diagonals),
        // a corner vertex 2 or 3 depending on the diagonal.
        let m = Mesh::cuboid(Vec3::ONE, 2);
        let he = HalfEdgeMesh::from_mesh(&m);
        for v in 0..he.positions.len() as u32 {
            let ring = he.one_ring(v);
            let faces = he.outgoing(v).len();
            assert_eq!(ring.len(), faces, "closed fan: as many neighbours as faces");
        }
        let plane = {
            let mut p = Mesh::default();
            p.append(&Mesh::plane(1.0, 1.0, 1));
            p
        };
        let he = HalfEdgeMesh::from_mesh(&plane);
        assert_eq!(he.report.boundary_edges, 4);
        let total: usize = (0..4).map(|v| he.one_ring(v).len()).sum();
        assert_eq!(
            total,
            2 + 3 + 2 + 3,
            "two corners on the diagonal see 3 neighbours"
        );
    }

    #[test]
    fn open_and_non_manifold_meshes_are_counted_not_fatal() {
        // Two triangles sharing an edge with the same orientation: non-manifold (flipped face).
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)];
        let he = HalfEdgeMesh::build(&p, &[0, 1, 2, 0, 1, 3]);
        assert_eq!(he.report.non_manifold_edges, 1);
        assert_eq!(he.report.boundary_edges, 4);
        // Three faces on one edge.
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z, -Vec3::Y];
        let he = HalfEdgeMesh::build(&p, &[0, 1, 2, 1, 0, 3, 1, 0, 4]);
        assert_eq!(he.report.non_manifold_edges, 1);
        // An open box (top removed) has one boundary loop of 4 vertices.
        let mut m = Mesh::cuboid(Vec3::ONE, 1);
        m.indices.drain(12..18); // the +y face
        let he = HalfEdgeMesh::from_mesh(&m);
        assert_eq!(he.report.boundary_edges, 4);
        let loops = he.boundary_loops();
        assert_eq!(loops.len(), 1);
        assert_eq!(loops[0].len(), 4);
    }
}
