//! The scene's BVH flattened for a GPU: a binary BVH from the same crate as the reference
//! (obvhs's PLOC builder with reinsertion), each node two 16-byte words, each triangle its
//! three corners, in leaf order. The reference's packets walk it as it is; the GPU's walks
//! (`ray-traced`, `rtao`) take it reordered depth first with skip links (penumbra-render's
//! `threaded`), and their nearest-hit walk has a fixed-size stack; [`FlatBvh::depth`] says how
//! deep that stack must be (near child first, the far one pushed: at most one entry per level).
//!
//! Binary rather than the reference's eight-wide compressed nodes: its traversal in WGSL is a
//! dozen lines with no octant ordering or quantised child boxes to decode, and its node is
//! exactly what a shader reads.

use std::time::Duration;

use glam::Vec3;

/// One node: `min`, then `count` (0: inner, its children at `first` and `first + 1`; else a
/// leaf of `count` triangles from `first`), `max`, `first`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FlatNode {
    /// The box's low corner, world space.
    pub min: [f32; 3],
    /// 0 for an inner node, else the leaf's number of triangles.
    pub count: u32,
    /// The box's high corner, world space.
    pub max: [f32; 3],
    /// An inner node's first child (the second follows it), or a leaf's first triangle in
    /// [`FlatBvh::triangles`].
    pub first: u32,
}

/// A BVH over a scene's triangles, ready to upload.
#[derive(Clone, Debug, Default)]
pub struct FlatBvh {
    /// The root first; empty for a scene without triangles.
    pub nodes: Vec<FlatNode>,
    /// Every triangle's corners in leaf order (`w` 0).
    pub triangles: Vec<[[f32; 4]; 3]>,
    /// Per triangle in leaf order, its index in the triangles the BVH was built from (the same
    /// index more than once where [`FlatBvh::new_slow`] split a triangle).
    pub primitive_indices: Vec<u32>,
    /// Levels from the root to the deepest leaf (1: the root is a leaf).
    pub depth: u32,
    /// The reference's far distance for these triangles (rays toward a directional light).
    pub far: f32,
}

impl FlatBvh {
    /// Builds the BVH over `triangles_ws` (world space, a scene's `triangles_ws()` order, which
    /// [`FlatBvh::primitive_indices`] refers to), each triangle in one leaf; no nodes for no
    /// triangles.
    pub fn new(triangles_ws: &[[Vec3; 3]]) -> FlatBvh {
        FlatBvh::build(triangles_ws, obvhs::BvhBuildParams::medium_build())
    }

    /// [`FlatBvh::new`] built for fewer boxes on a ray's way, at a slower build (obvhs's
    /// `slow_build`): a wider search, more reinsertion, and spatial pre-splits of large
    /// triangles where obvhs finds them worth it (one triangle can then be in several leaves,
    /// its corners repeated in [`FlatBvh::triangles`]).
    /// The GPU's walks take it: on lavapipe `rtao` is about 10 % faster for it on `default` and
    /// `room`, and what a ray hits is the same.
    pub fn new_slow(triangles_ws: &[[Vec3; 3]]) -> FlatBvh {
        FlatBvh::build(triangles_ws, obvhs::BvhBuildParams::slow_build())
    }

    fn build(triangles_ws: &[[Vec3; 3]], params: obvhs::BvhBuildParams) -> FlatBvh {
        let bounds = penumbra_scene::Aabb::from_points(triangles_ws.iter().flatten().copied());
        let far = crate::extents::ray_extents(&bounds);
        if triangles_ws.is_empty() {
            return FlatBvh {
                far,
                ..FlatBvh::default()
            };
        }
        let tris = crate::extents::obvhs_triangles(triangles_ws);
        let bvh =
            obvhs::bvh2::builder::build_bvh2_from_tris(&tris, params, &mut Duration::default());
        let nodes: Vec<FlatNode> = bvh
            .nodes
            .iter()
            .map(|n| FlatNode {
                min: n.aabb.min.to_array(),
                count: n.prim_count,
                max: n.aabb.max.to_array(),
                first: n.first_index,
            })
            .collect();
        let triangles = bvh
            .primitive_indices
            .iter()
            .map(|&i| triangles_ws[i as usize].map(|v| [v.x, v.y, v.z, 0.0]))
            .collect();
        let depth = depth_of(&nodes);
        FlatBvh {
            nodes,
            triangles,
            primitive_indices: bvh.primitive_indices.clone(),
            depth,
            far,
        }
    }
}

/// The deepest leaf's level, walking from the root.
fn depth_of(nodes: &[FlatNode]) -> u32 {
    let mut deepest = 0;
    let mut stack = vec![(0usize, 1u32)];
    while let Some((i, d)) = stack.pop() {
        deepest = deepest.max(d);
        let n = nodes[i];
        if n.count == 0 && (n.first as usize + 1) < nodes.len() {
            stack.push((n.first as usize, d + 1));
            stack.push((n.first as usize + 1, d + 1));
        }
    }
    deepest
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every triangle is in exactly one leaf, every leaf's box holds its triangles, every inner
    /// node's box holds its children's: the layout the GPU walks is the whole scene.
    #[test]
    fn the_flat_bvh_covers_every_triangle_once() {
        let mut tris = Vec::new();
        for i in 0..500 {
            let o = Vec3::new((i % 10) as f32, (i / 10 % 10) as f32, (i / 100) as f32);
            tris.push([o, o + Vec3::X * 0.5, o + Vec3::Y * 0.5]);
        }
        let b = FlatBvh::new(&tris);
        assert_eq!(b.triangles.len(), 500);
        let mut seen = vec![0u32; b.triangles.len()];
        let inside =
            |n: &FlatNode, p: [f32; 4]| (0..3).all(|k| n.min[k] <= p[k] && p[k] <= n.max[k]);
        for n in &b.nodes {
            if n.count > 0 {
                for t in n.first..n.first + n.count {
                    seen[t as usize] += 1;
                    assert!(b.triangles[t as usize].iter().all(|&p| inside(n, p)));
                }
            } else {
                for c in [n.first, n.first + 1] {
                    let c = b.nodes[c as usize];
                    assert!(inside(n, [c.min[0], c.min[1], c.min[2], 0.0]));
                    assert!(inside(n, [c.max[0], c.max[1], c.max[2], 0.0]));
                }
            }
        }
        assert!(seen.iter().all(|&s| s == 1));
        assert!(b.depth >= 4 && b.depth <= 40, "depth {}", b.depth);
    }

    /// The slow build (with pre-splits) still has every triangle, and each leaf's triangles
    /// meet its box: the GPU's BVH misses nothing the reference has.
    #[test]
    fn the_slow_bvh_has_every_triangle() {
        let mut tris = Vec::new();
        for i in 0..300 {
            let o = Vec3::new((i % 10) as f32, (i / 10 % 10) as f32, (i / 100) as f32);
            tris.push([o, o + Vec3::X * 0.3, o + Vec3::new(0.0, 0.3, 0.2)]);
        }
        // A few large triangles across the others: the ones pre-splits are for.
        for k in 0..4 {
            let y = k as f32 * 2.5;
            tris.push([
                Vec3::new(-1.0, y, -1.0),
                Vec3::new(11.0, y + 1.0, 0.0),
                Vec3::new(0.0, y, 4.0),
            ]);
        }
        let b = FlatBvh::new_slow(&tris);
        let mut seen = vec![0u32; tris.len()];
        for &i in &b.primitive_indices {
            seen[i as usize] += 1;
        }
        assert!(seen.iter().all(|&s| s >= 1));
        for n in b.nodes.iter().filter(|n| n.count > 0) {
            for t in n.first..n.first + n.count {
                let [lo, hi] = [n.min, n.max].map(Vec3::from);
                let tri = b.triangles[t as usize].map(|p| Vec3::new(p[0], p[1], p[2]));
                let (tlo, thi) = (
                    tri[0].min(tri[1]).min(tri[2]),
                    tri[0].max(tri[1]).max(tri[2]),
                );
                assert!(
                    tlo.cmple(hi).all() && thi.cmpge(lo).all(),
                    "leaf box meets its triangle"
                );
            }
        }
    }
}
