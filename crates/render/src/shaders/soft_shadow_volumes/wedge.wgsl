// Soft shadow volumes' shared parts (Assarsson & Akenine-Möller 2003): the per-light
// parameters, the wedge record, and the emitter as seen from a point. The CPU twins are in
// `crate::wedges` (`wedge_record`, `edge_term`).

struct WedgeParams {
    // xyz: light position (w = 1) or the direction it travels (w = 0)
    light: vec4<f32>,
    // xyz: the camera; w: the emitter's radius (point, spot) or angular radius (sun, radians)
    eye: vec4<f32>,
    triangle_count: u32,
    // invocations per row of the dispatch grid (x groups × 64)
    row_threads: u32,
    // where this light's per-object `cast` bits start
    cast_offset: u32,
    _pad: u32,
};

// One penumbra wedge: the silhouette edge e0 → e1 (counter-clockwise as the light's centre
// sees it; e0.w = 1 where the camera is inside the wedge) and the directions of its four
// lateral edges, away from the light: front ∩ side 0, back ∩ side 0, front ∩ side 1,
// back ∩ side 1.
struct Wedge {
    e0: vec4<f32>,
    e1: vec4<f32>,
    f0: vec4<f32>,
    b0: vec4<f32>,
    f1: vec4<f32>,
    b1: vec4<f32>,
};

// Coverage is summed per pixel as fixed point: 2^20 steps per whole emitter.
const COVERAGE_SCALE: f32 = 1048576.0;

fn light_is_directional(p: WedgeParams) -> bool {
    return p.light.w < 0.5;
}

// The signed part of a disc of radius r (centre at the origin) that edge a → b adds beyond the
// sector it spans; zero where the segment misses the disc. With the foot of the perpendicular
// from the centre at distance h and x the position along the line (counter-clockwise positive),
// the difference is [½(h x − r² atan(x / h))] over x clamped to the chord.
fn edge_term(a: vec2<f32>, b: vec2<f32>, r: f32) -> f32 {
    let d = b - a;
    let len2 = dot(d, d);
    if len2 <= 1e-30 {
        return 0.0;
    }
    let foot = a - d * (dot(a, d) / len2);
    let h = length(foot);
    if h >= r || h <= 0.0 {
        return 0.0;
    }
    let fh = foot / h;
    let t = vec2<f32>(-fh.y, fh.x);
    let xc = sqrt(r * r - h * h);
    let xa = clamp(dot(a, t), -xc, xc);
    let xb = clamp(dot(b, t), -xc, xc);
    let fa = 0.5 * (h * xa - r * r * atan(xa / h));
    let fb = 0.5 * (h * xb - r * r * atan(xb / h));
    return fb - fa;
}

// The fraction of the emitter that edge a → b adds to (+) or takes from (−) what the centre's
// hard shadow says, seen from p: the edge projected from p onto the plane at unit distance
// towards the light's centre (the emitter there is a disc of radius tan θ, θ its angular
// radius from p), the part of it behind p's side of the light cut off first.
fn edge_coverage(params: WedgeParams, p: vec3<f32>, a: vec3<f32>, b: vec3<f32>) -> f32 {
    var n: vec3<f32>;
    var r: f32;
    if light_is_directional(params) {
        n = -normalize(params.light.xyz);
        r = tan(params.eye.w);
    } else {
        let to_c = params.light.xyz - p;
        let dist = length(to_c);
        let s = params.eye.w / dist;
        if s >= 1.0 {
            return 0.0;
        }
        n = to_c / dist;
        r = s / sqrt(1.0 - s * s);
    }
    var pa = a - p;
    var pb = b - p;
    var da = dot(pa, n);
    var db = dot(pb, n);
    // Only the part of the edge in front of p (towards the light) can hide it.
    let least = 1e-4 * max(length(pa), length(pb));
    if da < least && db < least {
        return 0.0;
    }
    if da < least {
        pa = pb + (pa - pb) * ((db - least) / (db - da));
        da = least;
    } else if db < least {
        pb = pa + (pb - pa) * ((da - least) / (da - db));
        db = least;
    }
    // An orthonormal basis (u, v, n), right-handed (Duff et al. 2017).
    let sg = select(-1.0, 1.0, n.z >= 0.0);
    let k = -1.0 / (sg + n.z);
    let m = n.x * n.y * k;
    let u = vec3<f32>(1.0 + sg * n.x * n.x * k, sg * m, -sg * n.x);
    let v = vec3<f32>(m, sg + n.y * n.y * k, -n.y);
    let qa = pa / da;
    let qb = pb / db;
    let term = edge_term(vec2<f32>(dot(qa, u), dot(qa, v)), vec2<f32>(dot(qb, u), dot(qb, v)), r);
    return term / (3.14159265358979 * r * r);
}
