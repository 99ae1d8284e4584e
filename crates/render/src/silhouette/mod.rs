//! Silhouettes and adjacency, shared by every technique built on an occluder's outline as the
//! light sees it (TECHNIQUES.md §3 and §5): `shadow-volumes`, `smoothies` and
//! `soft-shadow-volumes`.
//!
//! - [`AdjacencyMesh`]: every object welded and given half-edge adjacency
//!   ([`HalfEdgeMesh`]), laid out as the GPU reads it (`shaders/common/adjacency.wgsl`):
//!   world-space vertices, triangles over them with a flag for open (two-sided) objects, and
//!   per triangle the triangle across each edge. A **closed** object is a 2-manifold whose
//!   every edge has two faces that agree on orientation; an **open** one (the ground plane,
//!   the bunny's holes, the teapot's seams) is two-sided: every triangle of it casts.
//! - [`silhouette_edges`]: the edges between a triangle facing the light and one facing away,
//!   and every boundary edge, as seen from the light's centre; [`gpu::SilhouettePass`] finds
//!   the same edges in a compute shader (`shaders/silhouette.wgsl`).
//! - [`silhouettes`]: the casting triangles and which of their edges are silhouettes, the
//!   form shadow volumes extrude.

pub mod gpu;

use glam::{Vec3, Vec4};
use penumbra_scene::halfedge::NONE;
use penumbra_scene::{Aabb, HalfEdgeMesh, Light, Scene};

/// Flag in a triangle's fourth word: the object is open, every triangle casts.
pub const TWO_SIDED: u32 = 1;
/// The triangle's object index sits in a triangle's fourth word above this bit.
pub const OBJECT_SHIFT: u32 = 8;

/// Which of an object's triangles cast, per light (one byte per object, bits below): the hard
/// volumes' rule ([`AdjacencyMesh::volume_cast`]) or one side only
/// ([`AdjacencyMesh::one_sided_cast`]).
pub const CAST_LIT: u8 = 1;
/// The object's triangles facing away from the light cast.
pub const CAST_UNLIT: u8 = 2;

/// One object of an [`AdjacencyMesh`].
#[derive(Clone, Debug)]
pub struct AdjacencyObject {
    /// The scene object's name.
    pub name: String,
    /// Closed 2-manifold: casts from its light-facing triangles only.
    pub closed: bool,
    /// Its triangles' indices in [`AdjacencyMesh::triangles`].
    pub triangles: std::ops::Range<u32>,
    /// Its world-space bounding box.
    pub bounds_ws: Aabb,
}

/// The whole scene as the extrusion reads it: welded world-space vertices, triangles over
/// them (`[a, b, c, flags]`) and, per triangle, the triangle across each edge (`[n0, n1, n2,
/// 0]`, [`NONE`] where there is none). Laid out as the compute shader's storage buffers.
#[derive(Clone, Debug, Default)]
pub struct AdjacencyMesh {
    /// Welded vertices, world space, `w` = 1.
    pub positions: Vec<[f32; 4]>,
    /// Per triangle `[a, b, c, flags]`: indices into `positions`, counter-clockwise from the
    /// front; `flags` is the object index above [`OBJECT_SHIFT`], and [`TWO_SIDED`].
    pub triangles: Vec<[u32; 4]>,
    /// Per triangle `[n0, n1, n2, 0]`: the triangle across edge k (vertex k to k + 1), or
    /// [`NONE`] at a boundary or non-manifold edge.
    pub adjacency: Vec<[u32; 4]>,
    /// The scene's objects, in scene order, each over a run of `triangles`.
    pub objects: Vec<AdjacencyObject>,
}

impl AdjacencyMesh {
    /// Welds every object of `scene`, finds its adjacency (`HalfEdgeMesh`), and moves it to world
    /// space: built once per scene, not per light.
    pub fn build(scene: &Scene) -> AdjacencyMesh {
        let mut m = AdjacencyMesh::default();
        for o in &scene.objects {
            let he = HalfEdgeMesh::from_mesh(&o.mesh);
            let closed = he.report.is_closed_manifold();
            let vbase = m.positions.len() as u32;
            let tbase = m.triangles.len() as u32;
            m.positions.extend(
                he.positions
                    .iter()
                    .map(|p| o.transform.transform_point3(*p).extend(1.0).to_array()),
            );
            let object = (m.objects.len() as u32) << OBJECT_SHIFT;
            let flags = object | if closed { 0 } else { TWO_SIDED };
            m.triangles.extend(
                he.triangles
                    .iter()
                    .map(|t| [t[0] + vbase, t[1] + vbase, t[2] + vbase, flags]),
            );
            m.adjacency.extend(he.triangle_adjacency().iter().map(|n| {
                let g = |x: u32| if x == NONE { NONE } else { x + tbase };
                [g(n[0]), g(n[1]), g(n[2]), 0]
            }));
            m.objects.push(AdjacencyObject {
                name: o.name.clone(),
                closed,
                triangles: tbase..m.triangles.len() as u32,
                bounds_ws: o.bounds_ws(),
            });
        }
        m
    }

    pub(crate) fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The object triangle `t` belongs to.
    pub fn object_of(&self, t: usize) -> usize {
        (self.triangles[t][3] >> OBJECT_SHIFT) as usize
    }

    /// Does triangle `t` cast under `cast` (per object), given whether it faces the light?
    pub fn casts(&self, cast: &[u8], t: usize, lit: bool) -> bool {
        let side = if lit { CAST_LIT } else { CAST_UNLIT };
        cast.get(self.object_of(t)).is_some_and(|c| c & side != 0)
    }

    /// The hard volumes' rule: a closed object casts from the triangles facing away from the
    /// light, an open (two-sided) one from every triangle.
    pub fn volume_cast(&self) -> Vec<u8> {
        self.objects
            .iter()
            .map(|o| {
                if o.closed {
                    CAST_UNLIT
                } else {
                    CAST_LIT | CAST_UNLIT
                }
            })
            .collect()
    }

    /// One side of every object: a closed object's unlit triangles, and for an open one
    /// whichever of its lit and unlit triangles has fewer boundary edges among them (a sheet:
    /// the side it has). Soft shadow volumes sum the coverage of every silhouette loop, so an
    /// open object casting from both sides (the hard volumes' rule) would count its outline
    /// twice; one side gives one loop where the object is closed but for holes on the other
    /// side.
    pub fn one_sided_cast(&self, light: LightSource) -> Vec<u8> {
        self.objects
            .iter()
            .map(|o| {
                if o.closed {
                    return CAST_UNLIT;
                }
                // Per side: triangles and boundary edges.
                let (mut tris, mut open) = ([0usize; 2], [0usize; 2]);
                for t in o.triangles.clone() {
                    let side = light.faces(self.corners(t as usize)) as usize;
                    tris[side] += 1;
                    open[side] += self.adjacency[t as usize][..3]
                        .iter()
                        .filter(|&&n| n == NONE)
                        .count();
                }
                let lit_side = tris[0] == 0 || (tris[1] > 0 && open[1] < open[0]);
                if lit_side { CAST_LIT } else { CAST_UNLIT }
            })
            .collect()
    }

    /// The world-space corners of triangle `t`.
    pub fn corners(&self, t: usize) -> [Vec3; 3] {
        let v = self.triangles[t];
        [0, 1, 2].map(|k| Vec4::from_array(self.positions[v[k] as usize]).truncate())
    }
}

/// The light as the extrusion sees it: a position (point and spot lights: a spot's cone
/// bounds its light, not its shadows) or a direction of travel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightSource {
    /// A point, spot or sphere light's centre, world space.
    Point(Vec3),
    /// A directional light's direction of travel (from the light towards the scene).
    Directional(Vec3),
}

impl LightSource {
    /// The source of a scene light: a directional light's direction, any other's centre.
    pub fn of(light: &Light) -> LightSource {
        let h = light.homogeneous_ws();
        if h.w == 0.0 {
            LightSource::Directional(h.truncate())
        } else {
            LightSource::Point(h.truncate())
        }
    }
    /// `xyz`: position or direction; `w`: 1 for a point, 0 for a direction (the GPU's form).
    pub fn to_vec4(self) -> Vec4 {
        match self {
            LightSource::Point(p) => p.extend(1.0),
            LightSource::Directional(d) => d.extend(0.0),
        }
    }
    /// Does triangle `[a, b, c]` (counter-clockwise from its front) face the light?
    pub fn faces(self, [a, b, c]: [Vec3; 3]) -> bool {
        let n = (b - a).cross(c - a);
        let to_light = match self {
            LightSource::Point(l) => l - a,
            LightSource::Directional(d) => -d,
        };
        n.dot(to_light) > 0.0
    }
    /// The direction from the light through `p` (unnormalised for a point light).
    pub fn away(self, p: Vec3) -> Vec3 {
        match self {
            LightSource::Point(l) => p - l,
            LightSource::Directional(d) => d,
        }
    }
}

/// One casting triangle: its index, whether it was turned to face the light (a back-facing
/// triangle: every casting triangle of a closed object, the unlit ones of an open object), and
/// which of its edges (in the turned order) are silhouettes (bit k: edge k → k + 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Casting {
    /// The triangle's index in [`AdjacencyMesh::triangles`].
    pub triangle: u32,
    /// It faces away from the light and casts turned round: corners a, c, b
    /// ([`Casting::corners`]).
    pub flipped: bool,
    /// Bit k set: edge k → k + 1 (in the turned order) is a silhouette edge.
    pub silhouettes: u8,
}

impl Casting {
    /// The triangle's corners in the order it casts in (turned to face the light where it
    /// was flipped): its edges k → k + 1 run counter-clockwise as the light's centre sees them.
    pub fn corners(&self, mesh: &AdjacencyMesh) -> [Vec3; 3] {
        let [a, b, c] = mesh.corners(self.triangle as usize);
        if self.flipped { [a, c, b] } else { [a, b, c] }
    }
}

/// The silhouette edges of the triangles that cast under `cast`, as point pairs in the order
/// they cast in (counter-clockwise as the light's centre sees them): what wedges and smoothies
/// are built on.
pub fn casting_edges(mesh: &AdjacencyMesh, light: LightSource, cast: &[u8]) -> Vec<(Vec3, Vec3)> {
    let mut edges = Vec::new();
    for c in silhouettes_cast(mesh, light, cast) {
        let p = c.corners(mesh);
        for k in (0..3).filter(|k| c.silhouettes & (1 << k) != 0) {
            edges.push((p[k], p[(k + 1) % 3]));
        }
    }
    edges
}

/// The silhouette search on its own, under the hard volumes' rule
/// ([`AdjacencyMesh::volume_cast`]): which triangles cast, and which of their edges have a
/// neighbour facing the other way, or none.
pub fn silhouettes(mesh: &AdjacencyMesh, light: LightSource) -> Vec<Casting> {
    silhouettes_cast(mesh, light, &mesh.volume_cast())
}

/// [`silhouettes`] with the casting triangles chosen per object by `cast`.
pub fn silhouettes_cast(mesh: &AdjacencyMesh, light: LightSource, cast: &[u8]) -> Vec<Casting> {
    let lit: Vec<bool> = (0..mesh.triangle_count())
        .map(|t| light.faces(mesh.corners(t)))
        .collect();
    let mut out = Vec::new();
    for t in 0..mesh.triangles.len() {
        if !mesh.casts(cast, t, lit[t]) {
            continue;
        }
        let adj = mesh.adjacency[t];
        // Turned to face the light, a triangle's edges (and their neighbours) run the other way.
        let nb = if lit[t] {
            [adj[0], adj[1], adj[2]]
        } else {
            [adj[2], adj[1], adj[0]]
        };
        let mut mask = 0u8;
        for (k, &m) in nb.iter().enumerate() {
            if m == NONE || lit[m as usize] != lit[t] {
                mask |= 1 << k;
            }
        }
        out.push(Casting {
            triangle: t as u32,
            flipped: !lit[t],
            silhouettes: mask,
        });
    }
    out
}

/// A silhouette edge as seen from the light's centre: from vertex `a` to `b` of the
/// [`AdjacencyMesh`], in the winding of `triangle` (the lit one of the two; a boundary edge's
/// only one).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct SilhouetteEdge {
    /// The edge's first vertex, an index into [`AdjacencyMesh::positions`].
    pub a: u32,
    /// Its second vertex, the same way.
    pub b: u32,
    /// The triangle whose winding gives the edge's direction (an index into
    /// [`AdjacencyMesh::triangles`]).
    pub triangle: u32,
    /// No neighbour across it (an open mesh's boundary, or a non-manifold edge).
    pub boundary: bool,
}

/// Every silhouette edge of `mesh` for `light`: where a lit triangle meets one facing away,
/// and every edge without a neighbour. `shaders/silhouette.wgsl` applies the same rule.
pub fn silhouette_edges(mesh: &AdjacencyMesh, light: LightSource) -> Vec<SilhouetteEdge> {
    let lit: Vec<bool> = (0..mesh.triangle_count())
        .map(|t| light.faces(mesh.corners(t)))
        .collect();
    let mut out = Vec::new();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let m = mesh.adjacency[t][k];
            let boundary = m == NONE;
            if boundary || (lit[t] && !lit[m as usize]) {
                out.push(SilhouetteEdge {
                    a: tri[k],
                    b: tri[(k + 1) % 3],
                    triangle: t as u32,
                    boundary,
                });
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Mat4;
    use penumbra_scene::{Mesh, Object};
    use std::sync::Arc;

    fn scene(objects: Vec<(Mesh, Vec3)>) -> Scene {
        let mut s = penumbra_scene::load_scene("default").expect("default");
        s.objects = objects
            .into_iter()
            .map(|(m, at)| Object {
                name: "o".into(),
                mesh: Arc::new(m),
                transform: Mat4::from_translation(at),
                color: Vec3::ONE,
            })
            .collect();
        s
    }

    /// A cube lit straight along an axis has a four-edge silhouette (the lit face's outline);
    /// lit along a body diagonal, six (the hexagon between three lit and three dark faces).
    #[test]
    fn a_cube_has_four_or_six_silhouette_edges() {
        let m = AdjacencyMesh::build(&scene(vec![(Mesh::cuboid(Vec3::ONE, 1), Vec3::ZERO)]));
        assert!(m.objects[0].closed);
        let above = silhouette_edges(&m, LightSource::Point(Vec3::new(0.0, 5.0, 0.0)));
        assert_eq!(above.len(), 4);
        assert!(above.iter().all(|e| !e.boundary));
        let diagonal = silhouette_edges(&m, LightSource::Directional(Vec3::new(-1.0, -1.0, -1.0)));
        assert_eq!(diagonal.len(), 6);
        // Each edge is emitted once, by its lit triangle.
        let mut keys: Vec<(u32, u32)> = diagonal
            .iter()
            .map(|e| (e.a.min(e.b), e.a.max(e.b)))
            .collect();
        keys.sort();
        keys.dedup();
        assert_eq!(keys.len(), 6);
    }

    /// An open quad's outline is its silhouette from either side: boundary edges, whatever
    /// faces the light.
    #[test]
    fn an_open_plane_is_outlined_by_its_boundary() {
        let m = AdjacencyMesh::build(&scene(vec![(Mesh::plane(2.0, 2.0, 2), Vec3::ZERO)]));
        assert!(!m.objects[0].closed);
        for y in [3.0, -3.0] {
            let e = silhouette_edges(&m, LightSource::Point(Vec3::new(0.1, y, 0.2)));
            assert_eq!(e.len(), 8, "light at y = {y}");
            assert!(e.iter().all(|e| e.boundary));
        }
    }
}
