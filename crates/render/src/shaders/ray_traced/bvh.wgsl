// The scene's BVH on the GPU (`penumbra_reference::FlatBvh`, reordered by the render crate's
// `threaded`): a binary tree in depth-first order with skip links, and Woop, Benthin & Wald's
// watertight ray-triangle test (JCGT 2013): no ray slips between two triangles that share an
// edge.

struct BvhNode {
    min: vec3<f32>,
    // a leaf's triangle count; INNER | its second child for an inner node (the first follows it)
    count: u32,
    max: vec3<f32>,
    // a leaf's first triangle; an inner node's skip link (the node past its subtree)
    first: u32,
};

const BVH_STACK: u32 = 64u;
// `count`'s top bit: an inner node, its second child's index in the bits below.
const INNER: u32 = 0x80000000u;

struct BvhTriangle {
    v0: vec4<f32>,
    v1: vec4<f32>,
    v2: vec4<f32>,
};

@group(2) @binding(1) var<storage, read> bvh_nodes: array<BvhNode>;
@group(2) @binding(2) var<storage, read> bvh_triangles: array<BvhTriangle>;

// A ray with what the watertight test precomputes: the axis of its largest direction (kz),
// the other two (kx, ky, swapped to keep the winding), and the shear.
struct TraceRay {
    origin: vec3<f32>,
    dir: vec3<f32>,
    inv_dir: vec3<f32>,
    kx: u32,
    ky: u32,
    kz: u32,
    shear: vec3<f32>,
};

fn make_ray(origin: vec3<f32>, dir: vec3<f32>) -> TraceRay {
    var r: TraceRay;
    r.origin = origin;
    r.dir = dir;
    let tiny = 1e-30;
    r.inv_dir = vec3<f32>(
        select(1.0 / dir.x, sign(dir.x + tiny) * 1e30, abs(dir.x) < tiny),
        select(1.0 / dir.y, sign(dir.y + tiny) * 1e30, abs(dir.y) < tiny),
        select(1.0 / dir.z, sign(dir.z + tiny) * 1e30, abs(dir.z) < tiny),
    );
    let a = abs(dir);
    var kz = 2u;
    if a.x > a.y && a.x > a.z {
        kz = 0u;
    } else if a.y > a.z {
        kz = 1u;
    }
    var kx = (kz + 1u) % 3u;
    var ky = (kx + 1u) % 3u;
    if dir[kz] < 0.0 {
        let t = kx;
        kx = ky;
        ky = t;
    }
    r.kx = kx;
    r.ky = ky;
    r.kz = kz;
    r.shear = vec3<f32>(dir[kx] / dir[kz], dir[ky] / dir[kz], 1.0 / dir[kz]);
    return r;
}

// Distance to the triangle along the ray within (tmin, tmax], or -1.
fn hit_triangle(r: TraceRay, t: BvhTriangle, tmin: f32, tmax: f32) -> f32 {
    let a = t.v0.xyz - r.origin;
    let b = t.v1.xyz - r.origin;
    let c = t.v2.xyz - r.origin;
    let ax = a[r.kx] - r.shear.x * a[r.kz];
    let ay = a[r.ky] - r.shear.y * a[r.kz];
    let bx = b[r.kx] - r.shear.x * b[r.kz];
    let by = b[r.ky] - r.shear.y * b[r.kz];
    let cx = c[r.kx] - r.shear.x * c[r.kz];
    let cy = c[r.ky] - r.shear.y * c[r.kz];
    let u = cx * by - cy * bx;
    let v = ax * cy - ay * cx;
    let w = bx * ay - by * ax;
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return -1.0;
    }
    let det = u + v + w;
    if det == 0.0 {
        return -1.0;
    }
    let az = r.shear.z * a[r.kz];
    let bz = r.shear.z * b[r.kz];
    let cz = r.shear.z * c[r.kz];
    let dist = (u * az + v * bz + w * cz) / det;
    if dist > tmin && dist <= tmax {
        return dist;
    }
    return -1.0;
}

// Entry distance of the ray into the node's box within [0, tmax], or -1.
fn hit_box(r: TraceRay, n: BvhNode, tmax: f32) -> f32 {
    let t0 = (n.min - r.origin) * r.inv_dir;
    let t1 = (n.max - r.origin) * r.inv_dir;
    let lo = min(t0, t1);
    let hi = max(t0, t1);
    let near = max(max(lo.x, lo.y), max(lo.z, 0.0));
    // Widened by 2 ulps' worth so a box no thicker than a flat triangle is not missed.
    let far = min(min(hi.x, hi.y), min(hi.z, tmax)) * 1.0000004;
    return select(-1.0, near, near <= far);
}

// The nodes are in depth-first order, left child first (a threaded BVH): an inner node's
// left child is the next node, and its `first` is the node past its subtree, which for the
// left child is the right one. Shadow rays walk it with no stack; nearest hits near child
// first, with one.

// Whether anything is hit within (0, tmax]. A box hit goes on to the next node, an inner box
// missed jumps past its subtree: every step moves forward, so the walk ends whatever the
// tree's depth. (On lavapipe twice as fast as the near-first walk with a stack, which only
// pays where the nearest hit is wanted.)
fn any_hit(r: TraceRay, tmax: f32) -> bool {
    let nodes = arrayLength(&bvh_nodes);
    if arrayLength(&bvh_triangles) == 0u {
        return false;
    }
    var i = 0u;
    while i < nodes {
        let n = bvh_nodes[i];
        let hit = hit_box(r, n, tmax) >= 0.0;
        let leaf = n.count < INNER;
        if hit && leaf {
            for (var k = 0u; k < n.count; k++) {
                if hit_triangle(r, bvh_triangles[n.first + k], 0.0, tmax) >= 0.0 {
                    return true;
                }
            }
        }
        i = select(i + 1u, n.first, !hit && !leaf);
    }
    return false;
}

// The nearest hit within (0, tmax], or -1 (also for an empty scene): near child first, the
// far one pushed on a stack of BVH_STACK entries (the CPU checks the tree's depth against it
// before it uploads, so the stack cannot overflow).
fn nearest_hit(r: TraceRay, tmax_in: f32) -> f32 {
    if arrayLength(&bvh_triangles) == 0u || hit_box(r, bvh_nodes[0], tmax_in) < 0.0 {
        return -1.0;
    }
    var tmax = tmax_in;
    var best = -1.0;
    var stack: array<u32, BVH_STACK>;
    var sp = 0u;
    var node = 0u;
    loop {
        let n = bvh_nodes[node];
        if n.count < INNER {
            for (var k = 0u; k < n.count; k++) {
                let d = hit_triangle(r, bvh_triangles[n.first + k], 0.0, tmax);
                if d >= 0.0 {
                    best = d;
                    tmax = d;
                }
            }
        } else {
            let a = node + 1u;
            let b = n.count & ~INNER;
            let ta = hit_box(r, bvh_nodes[a], tmax);
            let tb = hit_box(r, bvh_nodes[b], tmax);
            if ta >= 0.0 && tb >= 0.0 {
                let near_a = ta <= tb;
                node = select(b, a, near_a);
                stack[sp] = select(a, b, near_a);
                sp += 1u;
                continue;
            }
            if ta >= 0.0 {
                node = a;
                continue;
            }
            if tb >= 0.0 {
                node = b;
                continue;
            }
        }
        if sp == 0u {
            break;
        }
        sp -= 1u;
        node = stack[sp];
    }
    return best;
}

fn occluded(origin: vec3<f32>, dir: vec3<f32>, tmax: f32) -> bool {
    return any_hit(make_ray(origin, dir), tmax);
}

fn closest_hit(origin: vec3<f32>, dir: vec3<f32>, tmax: f32) -> f32 {
    return nearest_hit(make_ray(origin, dir), tmax);
}
