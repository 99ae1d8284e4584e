//! The BVH as the GPU walks it (`shaders/ray_traced/bvh.wgsl`): the reference crate's
//! [`FlatBvh`](penumbra_reference::FlatBvh) nodes reordered depth first, left child first,
//! with skip links, so shadow rays walk it without a stack and nearest hits near child first.

use bytemuck::{Pod, Zeroable};
use penumbra_reference::FlatNode;

use crate::shared::SharedStruct;

/// Matches `BvhNode` in `bvh.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct BvhNodeGpu {
    /// The node's box, lower corner (world space).
    pub min: [f32; 3],
    /// A leaf's number of triangles; an inner node's second child with [`INNER`] (its first
    /// child follows it).
    pub count: u32,
    /// The node's box, upper corner (world space).
    pub max: [f32; 3],
    /// A leaf's first triangle; an inner node's skip link, the node past its subtree.
    pub first: u32,
}

impl BvhNodeGpu {
    fn of(n: &FlatNode) -> BvhNodeGpu {
        BvhNodeGpu {
            min: n.min,
            count: n.count,
            max: n.max,
            first: n.first,
        }
    }
}

/// `count`'s top bit in [`threaded`]'s layout: an inner node, its second child in the bits
/// below (`INNER` in `bvh.wgsl`).
pub const INNER: u32 = 1 << 31;

/// The BVH in depth-first order, left child first: an inner node's first child follows it,
/// its `count` is [`INNER`] with its second child's index, and its `first` the index past its
/// subtree (where a walk that misses its box goes on, so the shadow rays' walk in `bvh.wgsl`
/// needs no stack); leaves keep their triangles.
pub fn threaded(nodes: &[FlatNode]) -> Vec<BvhNodeGpu> {
    enum Step {
        Visit(usize),
        Second(usize),
        Close(usize),
    }
    let mut out: Vec<BvhNodeGpu> = Vec::with_capacity(nodes.len());
    let mut todo = vec![Step::Visit(0)];
    while let Some(step) = todo.pop() {
        match step {
            Step::Visit(i) => {
                let n = nodes[i];
                out.push(BvhNodeGpu::of(&n));
                if n.count == 0 {
                    let at = out.len() - 1;
                    todo.push(Step::Close(at));
                    todo.push(Step::Visit(n.first as usize + 1));
                    todo.push(Step::Second(at));
                    todo.push(Step::Visit(n.first as usize));
                }
            }
            Step::Second(at) => out[at].count = INNER | out.len() as u32,
            Step::Close(at) => out[at].first = out.len() as u32,
        }
    }
    out
}

/// [`BvhNodeGpu`]'s layout, checked against `BvhNode` in `bvh.wgsl`.
pub const BVH_NODE_STRUCT: SharedStruct =
    crate::shared::shared_struct!(BvhNodeGpu as "BvhNode" { min, count, max, first });

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use penumbra_reference::FlatBvh;

    /// The reordered tree is the same tree: each inner node's first child follows it, its
    /// second is where `count` says, both are the original's children with their boxes, its
    /// skip link is the node just past its subtree, and every node comes once, the root first
    /// and the last node's subtree ending at the array's end.
    #[test]
    fn the_threaded_layout_is_the_same_tree_with_skip_links() {
        let mut tris = Vec::new();
        for i in 0..700 {
            let o = Vec3::new((i % 9) as f32, (i / 9 % 11) as f32 * 0.7, (i / 99) as f32);
            tris.push([
                o,
                o + Vec3::new(0.4, 0.1, 0.0),
                o + Vec3::new(0.0, 0.5, 0.3),
            ]);
        }
        let flat = FlatBvh::new_slow(&tris);
        let t = threaded(&flat.nodes);
        assert_eq!(t.len(), flat.nodes.len());
        // Walks both trees side by side; returns the threaded index past `at`'s subtree.
        fn check(flat: &[FlatNode], t: &[BvhNodeGpu], orig: usize, at: usize) -> usize {
            let (o, n) = (flat[orig], t[at]);
            assert_eq!((o.min, o.max), (n.min, n.max), "node {at}'s box");
            if o.count > 0 {
                assert_eq!((o.count, o.first), (n.count, n.first), "leaf {at}");
                return at + 1;
            }
            assert!(n.count & INNER != 0, "inner node {at} is marked");
            let second = (n.count & !INNER) as usize;
            let past_first = check(flat, t, o.first as usize, at + 1);
            assert_eq!(second, past_first, "node {at}'s second child");
            let past = check(flat, t, o.first as usize + 1, second);
            assert_eq!(n.first as usize, past, "node {at}'s skip link");
            past
        }
        assert_eq!(check(&flat.nodes, &t, 0, 0), t.len());
    }
}
