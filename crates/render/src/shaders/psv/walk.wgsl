// The TOP tree's walk: one invocation per pixel, from the truth's geometric ray origin at the
// G-buffer's point (`facet.wgsl`), writing the layer's visibility (0 or 1) and, with debug, the
// nodes visited as a heat map tint. `walk = stack` is PSV's: intersection subtrees wait on a
// stack of `STACK` entries while the point goes down its side of each plane (a pixel that
// would overflow it is walked again stackless, so no pixel is ever wrong for want of room);
// `stackless` is Deep PSV's: no stack, the depth test skipping subtrees that lie wholly
// farther from the light than the point, and each finished subtree jumping back to where its
// triangle last entered an intersection subtree.

struct Node {
    plane: vec4<f32>,
    link: vec4<u32>,
};

@group(2) @binding(1) var<storage, read> nodes: array<Node>;
@group(3) @binding(0) var layers: texture_storage_2d_array<rgba16float, write>;

const STACK: u32 = 48u;

// How far inside a plane a point must be to count as inside: a tenth of the build's margin,
// still some 10 times the rounding of its distance. A point is in a triangle's volume when
// it is that far inside all four planes, which then holds for the exact volume too, and the
// build's margins put every such volume on the side of every plane above it the walk takes:
// so a point is found in shadow exactly when some triangle's planes say so, whatever shape
// the order of insertion gave the tree (the same numbers on every run).
fn inside_margin(q: vec3<f32>) -> f32 {
    return psv.tol.w * (length(q) + psv.tol.y);
}

struct Walked {
    shadowed: bool,
    visited: u32,
    // the stack was too small: walk again without one
    overflow: bool,
};

// Whether the intersection child of `node` (place in its four: `place`) can hold a triangle
// whose volume holds q, at signed distance d from its plane.
fn in_wedge(n: Node, place: u32, q: vec3<f32>, d: f32) -> bool {
    if n.link.y == 0u {
        return false;
    }
    if place == 3u {
        return true;
    }
    let bound = bitcast<f32>(n.link.w) * select(1.0, length(q), point_light());
    return abs(d) <= bound + margin(q);
}

fn walk_stack(q: vec3<f32>) -> Walked {
    var r: Walked;
    r.shadowed = false;
    r.visited = 0u;
    r.overflow = false;
    var stack: array<u32, STACK>;
    var size = 0u;
    let inside = -inside_margin(q);
    var current = nodes[0].link.x;
    loop {
        if current == 0u {
            if size == 0u {
                break;
            }
            size -= 1u;
            current = stack[size];
        }
        r.visited += 1u;
        let n = nodes[current];
        let place = current % 4u;
        let d = dot(n.plane.xyz, q) + n.plane.w;
        if in_wedge(n, place, q, d) {
            if size == STACK {
                r.overflow = true;
                return r;
            }
            stack[size] = n.link.y;
            size += 1u;
        }
        if d >= inside {
            current = n.link.x;
        } else if place == 3u {
            r.shadowed = true;
            return r;
        } else {
            current += 1u;
        }
    }
    return r;
}

fn walk_stackless(q: vec3<f32>) -> Walked {
    var r: Walked;
    r.shadowed = false;
    r.visited = 0u;
    r.overflow = false;
    let key = key_bits(depth_key(q) + margin(q));
    let inside = -inside_margin(q);
    var second = false;
    var current = nodes[0].link.x;
    loop {
        if current <= TOP {
            break;
        }
        r.visited += 1u;
        let n = nodes[current];
        let place = current % 4u;
        // Everything below this triangle's first node lies at least as far from the light.
        if place == 0u && key < n.link.z {
            current = nodes[current + 2u].link.z;
            second = true;
            continue;
        }
        let d = dot(n.plane.xyz, q) + n.plane.w;
        if !second && in_wedge(n, place, q, d) {
            current = n.link.y;
            continue;
        }
        if d >= inside {
            if n.link.x == 0u {
                // This subtree is done: back to where its triangle entered the last one.
                second = true;
                current = nodes[current - place + 2u].link.z;
            } else {
                second = false;
                current = n.link.x;
            }
        } else if place == 3u {
            r.shadowed = true;
            return r;
        } else {
            second = false;
            current += 1u;
        }
    }
    return r;
}

// Nodes visited as a tint: 1 blue, then green, yellow, red at 256 and more.
fn heat(visited: u32) -> vec3<f32> {
    let x = clamp(log2(f32(max(visited, 1u))) / 8.0, 0.0, 1.0);
    let c = clamp(vec3<f32>(2.0 * x - 0.5, 1.0 - abs(2.0 * x - 1.0) * 1.2, 1.0 - 2.0 * x), vec3<f32>(0.0), vec3<f32>(1.0));
    return mix(vec3<f32>(1.0), c, 0.65);
}

@compute @workgroup_size(8, 8)
fn walk_pass(@builtin(global_invocation_id) gid: vec3<u32>) {
    let size = textureDimensions(gbuf_position);
    if gid.x >= size.x || gid.y >= size.y {
        return;
    }
    let s = load_surface(vec2<i32>(gid.xy));
    let f = ray_start(s, view.camera_ws.xyz);
    let p = f.position_ws;
    let n = f.normal_ws;
    let on_surface = f.valid;
    var v = 1.0;
    var w: Walked;
    w.visited = 0u;
    if on_surface {
        let to_light = select(-psv.light.xyz, psv.light.xyz - p, point_light());
        if point_light() && all(psv.light.xyz == p) {
            v = 1.0;
        } else if !above(n, to_light) {
            // The facet's own shadow: the light is behind its plane.
            v = 0.0;
        } else {
            var q = offset_origin(p, n);
            if point_light() {
                q -= psv.light.xyz;
            }
            if psv.counts.w == 0u {
                w = walk_stack(q);
                if w.overflow {
                    let visited = w.visited;
                    w = walk_stackless(q);
                    w.visited += visited;
                }
            } else {
                w = walk_stackless(q);
            }
            v = select(1.0, 0.0, w.shadowed);
        }
    }
    var tint = vec3<f32>(1.0);
    if psv.tol.z != 0.0 && s.valid {
        tint = heat(w.visited);
    }
    textureStore(layers, vec2<i32>(gid.xy), i32(psv.counts.z), vec4<f32>(v, tint));
}
