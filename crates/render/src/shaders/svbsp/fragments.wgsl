// `svbsp`: the fragments the CPU's shadow-volume BSP tree split every polygon into, drawn as
// geometry into the light's layer. A fragment writes only where the G-buffer shows its own
// triangle (the triangle-id test: the fragments land on exactly the points that are scored,
// wherever the rasteriser puts their interpolated depth) and where the G-buffer's point lies
// inside the fragment's polygon, tested exactly: each fragment is drawn pushed out by 1.5
// pixels around its centre (so no pixel falls between two fragments whose shared edges the
// tree split differently, a T-junction), and the test keeps only its own points. Then the
// facet's own shadow.

struct SvbspLight {
    // the light: its position (w = 1) or the direction its light travels (w = 0)
    light: vec4<f32>,
    // debug (1: fragments tinted, lit green and shadowed red, alternate ones darker, outlined),
    // 0, 0, 0
    mode: vec4<u32>,
    // the angle one pixel spans (2 tan(fov / 2) / height), 0, 0, 0
    pixel: vec4<f32>,
};

@group(2) @binding(0) var<uniform> sv: SvbspLight;

// Every fragment's polygon: its vertices' (first, count) in `polygon_vertices`, followed
// there by its unit normal.
@group(2) @binding(1) var<storage, read> polygons: array<vec2<u32>>;
@group(2) @binding(2) var<storage, read> polygon_vertices: array<vec4<f32>>;

struct FragmentIn {
    @location(0) position_ws: vec3<f32>,
    // the triangle, and (fragment index << 1) | lit
    @location(1) info: vec2<u32>,
    // the fragment's centre
    @location(2) centre_ws: vec3<f32>,
};

struct FragmentOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) info: vec2<u32>,
};

@vertex
fn vs_fragment(v: FragmentIn) -> FragmentOut {
    var o: FragmentOut;
    let c = view.view_proj * vec4<f32>(v.centre_ws, 1.0);
    var p = view.view_proj * vec4<f32>(v.position_ws, 1.0);
    // 1.5 pixels outward from the centre on the screen (both in front of the camera): each
    // vertex further along its ray from the centre, so the polygon only grows.
    if p.w > 0.0 && c.w > 0.0 {
        let d = p.xy / p.w - c.xy / c.w;
        let len = length(d * view.viewport.xy);
        if len > 0.0 {
            p = vec4<f32>(p.xy + d / len * 3.0 * p.w, p.zw);
        }
    }
    o.clip = p;
    o.info = v.info;
    return o;
}

// How far inside fragment `k`'s convex polygon `q` (on its plane, up to rounding) lies: the
// least signed distance to its edges' lines (negative outside).
fn inside_by(k: u32, q: vec3<f32>) -> f32 {
    let span = polygons[k];
    // The polygon's normal follows its vertices (Newell's, from the CPU: three of its
    // vertices may lie on one line where the tree split an edge).
    let n = polygon_vertices[span.x + span.y].xyz;
    var least = 3.4e38;
    for (var i = 0u; i < span.y; i++) {
        let u = polygon_vertices[span.x + i].xyz;
        let e = polygon_vertices[span.x + (i + 1u) % span.y].xyz - u;
        let len = length(e);
        if len > 0.0 {
            least = min(least, dot(cross(e, q - u), n) / len);
        }
    }
    return least;
}

@fragment
fn fs_fragment(f: FragmentOut) -> @location(0) vec4<f32> {
    let s = load_surface(vec2<i32>(f.clip.xy));
    if !s.valid || s.triangle != f.info.x {
        discard;
    }
    let q = facet_at(s.triangle, s.position_ws, view.camera_ws.xyz).position_ws;
    // Inside, its boundary included (within rounding of the coordinates).
    let d = inside_by(f.info.y >> 1u, q);
    if d < -1e-6 * (length(q) + 1.0) {
        discard;
    }
    let lit = (f.info.y & 1u) == 1u;
    var tint = vec3<f32>(1.0);
    if sv.mode.x != 0u {
        let shade = select(0.8, 1.0, ((f.info.y >> 1u) & 1u) == 0u);
        tint = select(vec3<f32>(1.0, 0.5, 0.5), vec3<f32>(0.6, 1.0, 0.6), lit) * shade;
        // The fragment's outline: within a pixel of its edges.
        if d < length(q - view.camera_ws.xyz) * sv.pixel.x {
            tint *= 0.3;
        }
    }
    return vec4<f32>(select(0.0, 1.0, lit), tint);
}

// Visibility 0 on facets turned away from the light (the truth's rule), as shadow-volumes.
@fragment
fn fs_facet_shadow(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let s = load_surface(vec2<i32>(frag.xy));
    if facet_clip_at(s, view.camera_ws.xyz, sv.light, 0.0) != 0.0 {
        discard;
    }
    return vec4<f32>(0.0, 1.0, 1.0, 1.0);
}
