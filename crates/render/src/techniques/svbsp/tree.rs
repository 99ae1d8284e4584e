//! The shadow-volume BSP tree (Chin & Feiner, "Near Real-Time Shadow Generation Using BSP
//! Trees", SIGGRAPH 1989) on the CPU: the scene's polygons, nearest the light first, each
//! filtered down the tree of the volumes before it. The parts that land in an `In` cell are
//! inside an earlier polygon's volume: shadowed. The parts that land in an `Out` cell are lit,
//! and their own volume (one plane through the light per edge, then the polygon's plane) takes
//! that cell's place. Every polygon ends split into lit and shadowed fragments.
//!
//! The order matters to the algorithm (a polygon must come after everything that can shadow
//! it), and no simple key gives it for every scene (Chin & Feiner use a BSP of the scene to
//! get it): here the polygons are sorted by their nearest vertex's depth from the light, and
//! the lit fragments are then filtered once more through the finished tree, which holds the
//! union of every polygon's volume whatever the order (a fragment inside another's volume
//! adds only what that volume holds). What the second pass changes is counted: the order's
//! errors, for the teaching view.

use glam::Vec3;

/// Where the light is: a point, or a direction its light travels (a sun).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightAt {
    /// A point light (or spot) at this position.
    Point(Vec3),
    /// A directional light travelling along this unit direction.
    Direction(Vec3),
}

/// A plane n·x + w = 0; the positive side is "out" (lit) for every plane of a volume.
#[derive(Clone, Copy, Debug)]
struct Plane {
    n: Vec3,
    w: f32,
}

impl Plane {
    fn at(&self, p: Vec3) -> f32 {
        self.n.dot(p) + self.w
    }
}

/// A child: a node's index, or one of the two cells.
const OUT: u32 = u32::MAX;
const IN: u32 = u32::MAX - 1;

struct Node {
    plane: Plane,
    /// Positive side, negative side.
    children: [u32; 2],
}

/// Where a fragment landed: the cell, and the slot that points at it (to put a volume there).
#[derive(Clone, Copy)]
enum Slot {
    Root,
    Child(u32, usize),
}

/// A polygon's fragments: convex polygons in its plane, lit or in shadow.
#[derive(Clone, Debug, Default)]
pub struct Fragments {
    /// The lit fragments.
    pub lit: Vec<Vec<Vec3>>,
    /// The fragments in shadow.
    pub shadowed: Vec<Vec<Vec3>>,
}

/// One light's tree over a scene's triangles, and every triangle's fragments.
pub struct Svbsp {
    nodes: Vec<Node>,
    root: u32,
    /// Per triangle of the input, its fragments.
    pub fragments: Vec<Fragments>,
    /// Lit fragments the second pass found in shadow (the order's errors).
    pub reclassified: usize,
    eps: f32,
}

/// The side of every vertex: 1 above the plane by more than `eps`, −1 below, 0 on it.
fn sides(poly: &[Vec3], plane: &Plane, eps: f32) -> Vec<(f32, i8)> {
    poly.iter()
        .map(|&p| {
            let d = plane.at(p);
            (
                d,
                if d > eps {
                    1
                } else if d < -eps {
                    -1
                } else {
                    0
                },
            )
        })
        .collect()
}

/// `poly` split by `plane`: (positive part, negative part), either possibly empty. A polygon
/// within `eps` of the plane goes to the positive side (a polygon on a capping plane is lit).
fn split(poly: &[Vec3], plane: &Plane, eps: f32) -> (Vec<Vec3>, Vec<Vec3>) {
    let s = sides(poly, plane, eps);
    if s.iter().all(|x| x.1 >= 0) {
        return (poly.to_vec(), Vec::new());
    }
    if s.iter().all(|x| x.1 <= 0) {
        return (Vec::new(), poly.to_vec());
    }
    let (mut front, mut back) = (Vec::new(), Vec::new());
    for i in 0..poly.len() {
        let j = (i + 1) % poly.len();
        let (a, (da, sa)) = (poly[i], s[i]);
        let (b, (db, sb)) = (poly[j], s[j]);
        if sa >= 0 {
            front.push(a);
        }
        if sa <= 0 {
            back.push(a);
        }
        if (sa > 0 && sb < 0) || (sa < 0 && sb > 0) {
            let x = a + (b - a) * (da / (da - db));
            front.push(x);
            back.push(x);
        }
    }
    (front, back)
}

impl Svbsp {
    /// The tree and the fragments of `triangles` (world space) under `light`; `scale` is the
    /// scene's size (|centre| + radius), which sets the tolerance of "on a plane".
    pub fn build(triangles: &[[Vec3; 3]], light: LightAt, scale: f32) -> Svbsp {
        let mut t = Svbsp {
            nodes: Vec::new(),
            root: OUT,
            fragments: vec![Fragments::default(); triangles.len()],
            reclassified: 0,
            eps: 2e-6 * scale.max(1e-6),
        };
        let depth = |p: Vec3| match light {
            LightAt::Point(l) => p.distance(l),
            LightAt::Direction(d) => p.dot(d),
        };
        let mut order: Vec<(f32, usize)> = triangles
            .iter()
            .enumerate()
            .map(|(i, tri)| {
                (
                    tri.iter().map(|&p| depth(p)).fold(f32::INFINITY, f32::min),
                    i,
                )
            })
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for &(_, i) in &order {
            let tri = triangles[i];
            let mut landed = Vec::new();
            t.filter(t.root, Slot::Root, tri.to_vec(), &mut landed);
            for (poly, cell, slot) in landed {
                if cell == IN {
                    t.fragments[i].shadowed.push(poly);
                } else {
                    t.add_volume(&poly, light, slot);
                    t.fragments[i].lit.push(poly);
                }
            }
        }
        t.second_pass();
        t
    }

    /// Nodes in the tree.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Every lit fragment filtered through the finished tree: the parts in a cell `In` move
    /// to the shadowed fragments.
    fn second_pass(&mut self) {
        for i in 0..self.fragments.len() {
            let lit = std::mem::take(&mut self.fragments[i].lit);
            for poly in lit {
                let mut landed = Vec::new();
                self.filter(self.root, Slot::Root, poly, &mut landed);
                for (p, cell, _) in landed {
                    if cell == IN {
                        self.reclassified += 1;
                        self.fragments[i].shadowed.push(p);
                    } else {
                        self.fragments[i].lit.push(p);
                    }
                }
            }
        }
    }

    /// `poly` down the subtree `at` (reached through `slot`): its pieces with their cells.
    fn filter(&self, at: u32, slot: Slot, poly: Vec<Vec3>, out: &mut Vec<(Vec<Vec3>, u32, Slot)>) {
        if poly.len() < 3 {
            return;
        }
        if at == IN || at == OUT {
            out.push((poly, at, slot));
            return;
        }
        let node = &self.nodes[at as usize];
        let (front, back) = split(&poly, &node.plane, self.eps);
        let children = node.children;
        self.filter(children[0], Slot::Child(at, 0), front, out);
        self.filter(children[1], Slot::Child(at, 1), back, out);
    }

    /// The volume of the lit fragment `poly` in place of the `Out` cell at `slot`: a chain of
    /// its edges' planes through the light (outside: `Out`), then its own plane (beyond it:
    /// `In`). Nothing where the fragment is edge-on to the light.
    fn add_volume(&mut self, poly: &[Vec3], light: LightAt, slot: Slot) {
        let centre = poly.iter().copied().sum::<Vec3>() / poly.len() as f32;
        let n = newell_normal(poly);
        if n == Vec3::ZERO {
            return;
        }
        let mut cap = Plane {
            n,
            w: -n.dot(centre),
        };
        let toward = match light {
            LightAt::Point(l) => cap.at(l),
            LightAt::Direction(d) => -n.dot(d),
        };
        let reach = match light {
            LightAt::Point(l) => centre.distance(l),
            LightAt::Direction(_) => 1.0,
        };
        // Edge-on to the light (within 10⁻⁵ of its distance): a volume of no thickness, whose
        // planes rounding would orient any way (a streak of false shadow across the scene).
        let tolerance = 1e-5 * reach;
        if toward.abs() <= tolerance {
            return;
        }
        if toward < 0.0 {
            cap = Plane {
                n: -cap.n,
                w: -cap.w,
            };
        }
        let mut planes = Vec::with_capacity(poly.len() + 1);
        for i in 0..poly.len() {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            let m = match light {
                LightAt::Point(l) => (a - l).cross(b - a),
                LightAt::Direction(d) => (b - a).cross(d),
            };
            let Some(m) = m.try_normalize() else {
                continue;
            };
            let mut p = Plane { n: m, w: -m.dot(a) };
            let side = p.at(centre);
            if side.abs() <= self.eps {
                return; // a sliver seen edge-on: the same
            }
            if side > 0.0 {
                p = Plane { n: -p.n, w: -p.w };
            }
            planes.push(p);
        }
        planes.push(cap);
        let first = self.nodes.len() as u32;
        let last = planes.len() - 1;
        for (k, plane) in planes.into_iter().enumerate() {
            let next = if k == last { IN } else { first + k as u32 + 1 };
            self.nodes.push(Node {
                plane,
                children: [OUT, next],
            });
        }
        match slot {
            Slot::Root => self.root = first,
            Slot::Child(at, side) => self.nodes[at as usize].children[side] = first,
        }
    }
}

/// The unit normal of a planar polygon by Newell's sums about its centre (every vertex
/// counts, so collinear ones do no harm); zero for a degenerate one.
pub fn newell_normal(poly: &[Vec3]) -> Vec3 {
    let centre = poly.iter().copied().sum::<Vec3>() / poly.len().max(1) as f32;
    let mut normal = Vec3::ZERO;
    for i in 0..poly.len() {
        normal += (poly[i] - centre).cross(poly[(i + 1) % poly.len()] - centre);
    }
    normal.try_normalize().unwrap_or(Vec3::ZERO)
}

/// The area of a convex polygon.
pub fn area(poly: &[Vec3]) -> f32 {
    let mut s = Vec3::ZERO;
    for i in 1..poly.len().saturating_sub(1) {
        s += (poly[i] - poly[0]).cross(poly[i + 1] - poly[0]);
    }
    0.5 * s.length()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(y: f32, h: f32) -> [[Vec3; 3]; 2] {
        let p = |x: f32, z: f32| Vec3::new(x, y, z);
        [
            [p(-h, -h), p(h, -h), p(h, h)],
            [p(-h, -h), p(h, h), p(-h, h)],
        ]
    }

    /// One square 0.5 m across, 1 m over a 10 m plane, a point light 3 m over the plane:
    /// the plane's shadowed fragments make exactly the square projected from the light, a
    /// square of half-size 0.25 × 3 / 2 = 0.375 (area 0.5625 m²), and every shadowed vertex
    /// lies on the projected square's outline or inside it.
    #[test]
    fn a_square_over_a_plane_shadows_its_exact_projection() {
        let mut tris = quad(0.0, 5.0).to_vec();
        tris.extend(quad(1.0, 0.25));
        let t = Svbsp::build(&tris, LightAt::Point(Vec3::new(0.0, 3.0, 0.0)), 10.0);
        let shadowed: Vec<&Vec<Vec3>> = t.fragments[..2]
            .iter()
            .flat_map(|f| f.shadowed.iter())
            .collect();
        let a: f32 = shadowed.iter().map(|p| area(p)).sum();
        assert!((a - 0.5625).abs() < 1e-5, "shadowed area {a}");
        for p in shadowed.iter().flat_map(|p| p.iter()) {
            assert!(
                p.x.abs() <= 0.375 + 1e-5 && p.z.abs() <= 0.375 + 1e-5,
                "{p}"
            );
        }
        let lit: f32 = t.fragments[..2]
            .iter()
            .flat_map(|f| f.lit.iter())
            .map(|p| area(p))
            .sum();
        assert!((lit + a - 100.0).abs() < 1e-3, "lit {lit} + shadowed {a}");
        // The square itself is lit; the sun the same way: the projection is the square.
        assert!(t.fragments[2..].iter().all(|f| f.shadowed.is_empty()));
        let sun = Svbsp::build(&tris, LightAt::Direction(Vec3::NEG_Y), 10.0);
        let a: f32 = sun.fragments[..2]
            .iter()
            .flat_map(|f| f.shadowed.iter())
            .map(|p| area(p))
            .sum();
        assert!((a - 0.25).abs() < 1e-5, "sun: shadowed area {a}");
    }

    /// The order's errors are caught: a triangle reaching up beside the light (its nearest
    /// vertex 0.2 m from it, so it comes before the square, whose nearest is 1.06 m) passes
    /// under the square, inside its volume: the first pass finds it lit there (the square's
    /// volume is not in the tree yet), the second pass in shadow.
    #[test]
    fn a_bad_order_is_corrected_by_the_second_pass() {
        let mut tris = vec![[
            Vec3::new(0.2, 2.99, 0.0),
            Vec3::new(-0.5, 0.0, -0.4),
            Vec3::new(-0.5, 0.0, 0.4),
        ]];
        tris.extend(quad(2.0, 0.25));
        let t = Svbsp::build(&tris, LightAt::Point(Vec3::new(0.0, 3.0, 0.0)), 4.0);
        let a: f32 = t.fragments[0].shadowed.iter().map(|p| area(p)).sum();
        assert!(
            t.reclassified > 0 && a > 0.01,
            "{} reclassified, {a} m² shadowed",
            t.reclassified
        );
        // Its point (-0.15, 1.495, 0) is under the square's middle: in a shadowed fragment.
        let q = Vec3::new(-0.15, 1.495, 0.0);
        assert!(t.fragments[0].shadowed.iter().any(|p| inside(p, q)));
    }

    /// Whether `q` (in the convex polygon's plane) lies inside it.
    fn inside(poly: &[Vec3], q: Vec3) -> bool {
        let n = (poly[1] - poly[0]).cross(poly[2] - poly[0]);
        (0..poly.len()).all(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            (b - a).cross(q - a).dot(n) >= -1e-6
        })
    }
}
