// Soft shadow volumes in the camera. Each wedge's hull (its two tangent faces and two end
// faces; the far side lies at infinity, w = 0) is drawn front faces only against the scene's
// depth: a convex hull is entered once along a ray, so every surface point inside a wedge gets
// exactly one fragment, in front of it. A wedge that holds the camera is entered nowhere and is
// drawn as a full-screen triangle instead. The fragment adds the edge's signed part of the
// emitter, seen from the G-buffer's point, into a per-pixel fixed-point sum (integer atomics:
// exact and order-independent, where an Rgba16Float blend would keep 11 bits). The resolve then
// writes 1 − clamp(hard + sum, 0, 1), hard the centre's shadow-volume count: every loop's
// coverage summed (each object's hides its part of the light; overlaps are counted twice).
// Composed after view, vertex format, G-buffer read and `wedge.wgsl`.

@group(2) @binding(0) var<uniform> params: WedgeParams;
@group(2) @binding(1) var<storage, read> wedges: array<Wedge>;
@group(2) @binding(2) var<storage, read> inside: array<u32>;
@group(2) @binding(3) var<storage, read_write> coverage: array<atomic<i32>>;

struct HullOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) wedge: u32,
};

// The hull's points: 0 e0, 1 e1, 2 f0, 3 b0, 4 f1, 5 b1 (2..5 directions, at infinity).
fn hull_point(w: Wedge, i: u32) -> vec4<f32> {
    switch i {
        case 0u: { return vec4<f32>(w.e0.xyz, 1.0); }
        case 1u: { return vec4<f32>(w.e1.xyz, 1.0); }
        case 2u: { return w.f0; }
        case 3u: { return w.b0; }
        case 4u: { return w.f1; }
        default: { return w.b1; }
    }
}

// Six triangles: front (0 1 4, 0 4 2), back (0 1 5, 0 5 3), end 0 (0 2 3), end 1 (1 4 5).
const HULL = array<u32, 18>(0u, 1u, 4u, 0u, 4u, 2u, 0u, 1u, 5u, 0u, 5u, 3u, 0u, 2u, 3u, 1u, 4u, 5u);

// A triangle's edge vector from its first corner (always a finite point) to corner q.
fn edge_from(p0: vec4<f32>, q: vec4<f32>) -> vec3<f32> {
    if q.w == 0.0 {
        return q.xyz;
    }
    return q.xyz - p0.xyz;
}

@vertex
fn vs_hull(@builtin(vertex_index) vi: u32) -> HullOut {
    var out: HullOut;
    let slot = vi / 18u;
    let k = vi % 18u;
    out.wedge = slot;
    let w = wedges[slot];
    if w.e0.w > 0.5 {
        // Holds the camera: drawn full-screen instead.
        out.clip = vec4<f32>(0.0, 0.0, 0.0, 1.0);
        return out;
    }
    let tri = k / 3u;
    var c = k % 3u;
    var hull = HULL;
    let p0 = hull_point(w, hull[tri * 3u]);
    let p1 = hull_point(w, hull[tri * 3u + 1u]);
    let p2 = hull_point(w, hull[tri * 3u + 2u]);
    // Outward facing: the normal must point away from a point inside (the edge's middle,
    // pushed along the lateral directions).
    let n = cross(edge_from(p0, p1), edge_from(p0, p2));
    let len = length(w.e1.xyz - w.e0.xyz);
    let inward = 0.5 * (w.e0.xyz + w.e1.xyz) - p0.xyz
        + normalize(w.f0.xyz + w.b0.xyz + w.f1.xyz + w.b1.xyz) * len;
    if dot(n, inward) > 0.0 && c > 0u {
        c = 3u - c;
    }
    out.clip = view.view_proj * hull_point(w, hull[tri * 3u + c]);
    return out;
}

@vertex
fn vs_inside(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> HullOut {
    var out: HullOut;
    out.clip = fullscreen_clip(vi);
    out.wedge = inside[ii];
    return out;
}

fn pixel_index(frag: vec4<f32>) -> u32 {
    return u32(frag.y) * u32(view.viewport.x) + u32(frag.x);
}

@fragment
fn fs_coverage(in: HullOut) {
    let s = load_surface(vec2<i32>(in.clip.xy));
    if !s.valid {
        return;
    }
    let w = wedges[in.wedge];
    let f = edge_coverage(params, s.position_ws, w.e0.xyz, w.e1.xyz);
    if f != 0.0 {
        atomicAdd(&coverage[pixel_index(in.clip)], i32(round(f * COVERAGE_SCALE)));
    }
}

// `debug=wedges`: each hull face counted into the overdraw target (both sides, no depth test).
@fragment
fn fs_wedge_overdraw(in: HullOut) -> @location(0) vec4<f32> {
    return vec4<f32>(1.0, 0.0, 0.0, 1.0);
}

// The resolve is drawn once per stencil count k = 0, 1, 2, 3 (stencil test `equal k`) and once
// for 4 and more, with k as the instance: the number of silhouette loops that hide the centre.
struct ResolveOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) hard: u32,
};

@vertex
fn vs_resolve(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> ResolveOut {
    return ResolveOut(fullscreen_clip(vi), ii);
}

// The facet's own shadow (`facet.wgsl`): the share of the emitter above the plane of the facet
// under the pixel, which the wedges of the mesh's own silhouette cannot give where the facet is
// turned away just past a smooth-shaded terminator (its volume starts at that facet).
fn facet_clip(clip: vec4<f32>) -> f32 {
    let s = load_surface(vec2<i32>(clip.xy));
    var size = params.eye.w;
    if params.light.w == 0.0 {
        size = sin(size);
    }
    return facet_clip_at(s, view.camera_ws.xyz, params.light, size);
}

@fragment
fn fs_resolve(in: ResolveOut) -> @location(0) vec4<f32> {
    let sum = f32(atomicLoad(&coverage[pixel_index(in.clip)])) / COVERAGE_SCALE;
    let v = 1.0 - clamp(f32(in.hard) + sum, 0.0, 1.0);
    return vec4<f32>(v * facet_clip(in.clip), 1.0, 1.0, 1.0);
}
