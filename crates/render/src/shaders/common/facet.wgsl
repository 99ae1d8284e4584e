// The truth's geometric ray origins on the GPU (`penumbra_reference::geometric`, line for
// line): the G-buffer's point snapped onto the plane of the triangle drawn there, that plane's
// normal turned toward the camera, directions below it blocked by the facet itself, and rays
// leaving from Wächter & Binder's integer-ULP offset (Ray Tracing Gems ch. 6). The planes are
// the renderer's `SceneGpu::facets`, computed once on the CPU, so both sides read the same
// bits. Bind them at the group and binding the pass chooses (FACET_GROUP, FACET_BINDING are
// replaced when composed).

@group(FACET_GROUP) @binding(FACET_BINDING) var<storage, read> facets: array<vec4<f32>>;

const OFFSET_ORIGIN: f32 = 0.03125;
const OFFSET_FLOAT_SCALE: f32 = 1.52587890625e-5;
const OFFSET_INT_SCALE: f32 = 256.0;

struct Facet {
    // false where the triangle id names no triangle, or a degenerate one
    valid: bool,
    // the point on the facet
    position_ws: vec3<f32>,
    // the facet's unit normal, on the side the camera sees
    normal_ws: vec3<f32>,
};

fn offset_coordinate(p: f32, n: f32) -> f32 {
    if abs(p) < OFFSET_ORIGIN {
        return p + OFFSET_FLOAT_SCALE * n;
    }
    let ulps = i32(OFFSET_INT_SCALE * n);
    let bits = bitcast<i32>(p);
    return bitcast<f32>(select(bits + ulps, bits - ulps, p < 0.0));
}

// Where rays from `p` on a facet with normal `n` start.
fn offset_origin(p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(offset_coordinate(p.x, n.x), offset_coordinate(p.y, n.y), offset_coordinate(p.z, n.z));
}

// Does `dir` leave the facet above its plane?
fn above(n: vec3<f32>, dir: vec3<f32>) -> bool {
    return dot(n, dir) > 0.0;
}

// The facet under a G-buffer point `p` (triangle `triangle`), seen from `eye`.
fn facet_at(triangle: u32, p: vec3<f32>, eye: vec3<f32>) -> Facet {
    var f: Facet;
    f.valid = false;
    f.position_ws = p;
    f.normal_ws = vec3<f32>(0.0);
    if triangle >= arrayLength(&facets) {
        return f;
    }
    let plane = facets[triangle];
    let n = plane.xyz;
    if dot(n, n) == 0.0 {
        return f;
    }
    f.valid = true;
    f.normal_ws = select(-n, n, dot(n, eye) - plane.w >= 0.0);
    let ray = p - eye;
    let across = dot(n, ray);
    if abs(across) > 1.17549435e-38 {
        f.position_ws = p + ray * ((plane.w - dot(n, p)) / across);
    }
    return f;
}

// Where a pixel's rays start: the facet under it (`facet_at`); for a surface without a
// triangle id (another renderer's depth, `Renderer::use_depth`), its reconstructed point and
// normal, lifted off the surface by a thousandth of its distance (the depth buffer's
// precision, not the facet's ULPs). Not valid where the pixel shows no surface.
fn ray_start(s: Surface, eye: vec3<f32>) -> Facet {
    var f = facet_at(s.triangle, s.position_ws, eye);
    f.valid = s.valid && f.valid;
    if s.valid && s.triangle == 0xffffffffu {
        f.normal_ws = s.normal_ws;
        f.position_ws = s.position_ws + s.normal_ws * (1e-3 * length(eye - s.position_ws));
        f.valid = true;
    }
    return f;
}

// The share of an emitter above the facet's plane (the truth's per-sample rule, in closed
// form): `light` homogeneous (w = 1: the emitter's centre; w = 0: the direction the light
// travels), `size` a sphere light's radius or the sine of the sun's angular radius, 0 for a
// point (then 1 or 0 as its centre is above the plane or not). An emitter of angular radius α
// whose centre is β above the plane keeps the circular segment of its disc above it,
// (acos(−x) + x √(1 − x²)) / π with x = sin β / sin α (the disc seen flat: small emitters).
fn emitter_above(f: Facet, light: vec4<f32>, size: f32) -> f32 {
    var to_light = -light.xyz;
    var sin_a = size;
    if light.w != 0.0 {
        let d = light.xyz - f.position_ws;
        let dist = length(d);
        to_light = d / max(dist, 1e-30);
        sin_a = select(1.0, size / dist, dist > size);
    }
    let sin_b = dot(f.normal_ws, normalize(to_light));
    if sin_a <= 0.0 {
        return select(0.0, 1.0, sin_b > 0.0);
    }
    let x = clamp(sin_b / sin_a, -1.0, 1.0);
    return (acos(-x) + x * sqrt(max(1.0 - x * x, 0.0))) / 3.14159265358979;
}

// `emitter_above` of the facet under a G-buffer surface, seen from `eye` (1 where no facet:
// the background's triangle id is past every plane).
fn facet_clip_at(s: Surface, eye: vec3<f32>, light: vec4<f32>, size: f32) -> f32 {
    let f = facet_at(s.triangle, s.position_ws, eye);
    if !f.valid {
        return 1.0;
    }
    return emitter_above(f, light, size);
}
