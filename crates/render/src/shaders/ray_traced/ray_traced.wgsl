// `ray-traced` and `rtao`: rays from the G-buffer's surface points through the scene's BVH
// (`bvh.wgsl`). The trace pass writes one estimate per pixel and layer into `estimates`
// (averaged with the earlier frames' when accumulating); the resolve pass writes the layers,
// through an edge-aware filter when asked.

struct RayTraced {
    // width, height, samples, layers traced (lights, or 1 for the ambient layer)
    counts: vec4<u32>,
    // seed, frames accumulated before this one, denoise (0 none, 1 bilateral), mode (0 lights,
    // 1 ao, 2 hybrid: a ray only where the class is neither 0 nor 1)
    frame: vec4<u32>,
    // 0 (origins are geometric: `facet.wgsl`), the far distance (directional lights), the AO
    // radius, the falloff's τ
    dist: vec4<f32>,
    // the falloff (0 step, 1 linear, 2 sqrt, 3 exp), the first layer written, 0, 0
    ao: vec4<u32>,
    // the angle one pixel spans at the image's centre (2 tan(fov/2) / height), hybrid's
    // grazing N·L, 0, 0
    pixel: vec4<f32>,
};

@group(2) @binding(0) var<uniform> rt: RayTraced;
@group(2) @binding(3) var<storage, read_write> estimates: array<f32>;
@group(2) @binding(4) var classes: texture_2d_array<f32>;
// hybrid: pixels traced, surface pixels
@group(2) @binding(5) var<storage, read_write> traced: array<atomic<u32>, 2>;
@group(3) @binding(0) var layers: texture_storage_2d_array<rgba16float, write>;

const PI: f32 = 3.14159265358979;

// PCG32 (O'Neill), as the reference samples: deterministic per pixel, layer and frame.
fn pcg(state: ptr<function, u32>) -> u32 {
    let old = *state;
    *state = old * 747796405u + 2891336453u;
    let word = ((old >> ((old >> 28u) + 4u)) ^ old) * 277803737u;
    return (word >> 22u) ^ word;
}

fn rand(state: ptr<function, u32>) -> f32 {
    return f32(pcg(state) >> 8u) * (1.0 / 16777216.0);
}

fn seed_of(pixel: u32, layer: u32) -> u32 {
    var s = rt.frame.x ^ (pixel * 9781u) ^ (layer * 6271u + 1u) ^ (rt.frame.y * 26699u);
    _ = pcg(&s);
    return s;
}

// Sample i of n in the unit square (`emitter.wgsl`), its two jitters drawn from `state`.
fn stratified(i: u32, n: u32, state: ptr<function, u32>) -> vec2<f32> {
    let j0 = rand(state);
    let j1 = rand(state);
    return stratified_with(i, n, vec2<f32>(j0, j1));
}

fn ray_sphere_near(o: vec3<f32>, d: vec3<f32>, c: vec3<f32>, r: f32) -> f32 {
    let oc = o - c;
    let b = dot(oc, d);
    let disc = b * b - (dot(oc, oc) - r * r);
    if disc < 0.0 {
        return -1.0;
    }
    return -b - sqrt(disc);
}

// One ray from `p` on a facet with normal `n` to the light's centre: 1 lit, 0 shadowed (0
// too where the centre is on or below the facet's plane: its own shadow).
fn hard_visibility(l: Light, p: vec3<f32>, n: vec3<f32>) -> f32 {
    let point = light_kind(l) != LIGHT_DIRECTIONAL;
    if point && all(l.position_ws.xyz == p) {
        return 1.0;
    }
    if !above(n, dir_to_light(l, p)) {
        return 0.0;
    }
    let o = offset_origin(p, n);
    var dir = -l.direction_ws.xyz;
    var tmax = rt.dist.y;
    if point {
        let d = l.position_ws.xyz - o;
        tmax = length(d);
        if tmax <= 0.0 {
            return 1.0;
        }
        dir = d / tmax;
    }
    return select(1.0, 0.0, occluded(o, dir, tmax));
}

// The emitter's unoccluded fraction by solid angle from `samples` stratified directions
// uniform over the cone it subtends, as the reference's area estimator samples it; and, when
// `blockers`, the penumbra's width in world units there from the mean distance to what the
// occluded rays hit (PCSS's similar triangles: the emitter's size × blocker distance over the
// emitter's distance beyond it), 0 where no ray is occluded.
fn area_visibility(l: Light, p: vec3<f32>, n: vec3<f32>, samples: u32, blockers: bool, state: ptr<function, u32>) -> vec2<f32> {
    var axis = -l.direction_ws.xyz;
    // The sun's sin θ, computed once on the CPU as the reference computes it.
    var sin_max = l.size.z;
    let sphere = light_kind(l) != LIGHT_DIRECTIONAL;
    if sphere {
        let d = l.position_ws.xyz - p;
        let dist = length(d);
        if l.size.x <= 0.0 || dist <= l.size.x {
            return vec2<f32>(hard_visibility(l, p, n), 0.0);
        }
        axis = d / dist;
        sin_max = l.size.x / dist;
    }
    if sin_max <= 0.0 || samples <= 1u {
        return vec2<f32>(hard_visibility(l, p, n), 0.0);
    }
    let o = offset_origin(p, n);
    let cos_max = cone_cos_max(sin_max);
    let basis = orthonormal(axis);
    var lit = 0u;
    var blocker_sum = 0.0;
    var light_dist = rt.dist.y;
    for (var i = 0u; i < samples; i++) {
        let dir = cone_direction(basis, cos_max, stratified(i, samples, state));
        // Below the facet's plane: the facet itself blocks it (its distance 0 for the blocker
        // estimate).
        if !above(n, dir) {
            continue;
        }
        var tmax = rt.dist.y;
        if sphere {
            let c = l.position_ws.xyz;
            let t = ray_sphere_near(o, dir, c, l.size.x);
            tmax = select(dot(c - o, dir), t, t > 0.0);
            light_dist = length(c - o);
        }
        if blockers {
            let t = closest_hit(o, dir, tmax);
            if t < 0.0 {
                lit += 1u;
            } else {
                blocker_sum += t;
            }
        } else if !occluded(o, dir, tmax) {
            lit += 1u;
        }
    }
    let hidden = samples - lit;
    var width = 0.0;
    if hidden > 0u {
        let t = blocker_sum / f32(hidden);
        // The emitter's diameter seen from the blocker, carried back to the receiver.
        width = 2.0 * sin_max * light_dist * t / max(light_dist - t, 1e-6);
        if !sphere {
            width = 2.0 * tan(asin(sin_max)) * t;
        }
    }
    return vec2<f32>(f32(lit) / f32(samples), width);
}

// ρ(L): 0 at the surface, 1 at the radius and beyond (the reference's falloffs).
fn rho(hit: f32) -> f32 {
    let r = rt.dist.z;
    if hit < 0.0 || hit >= r {
        return 1.0;
    }
    switch rt.ao.x {
        case 0u: { return 0.0; }
        case 2u: { return sqrt(hit / r); }
        case 3u: { return 1.0 - exp(-rt.dist.w * hit); }
        default: { return hit / r; }
    }
}

// Obscurance: the mean of ρ over `samples` stratified cosine-weighted directions about the
// facet's normal n, from the offset origin of `p`.
fn obscurance(p: vec3<f32>, n: vec3<f32>, samples: u32, state: ptr<function, u32>) -> f32 {
    let o = offset_origin(p, n);
    let basis = orthonormal(n);
    var sum = 0.0;
    for (var i = 0u; i < samples; i++) {
        let uv = stratified(i, samples, state);
        let r = sqrt(uv.x);
        let phi = 2.0 * PI * uv.y;
        let local = vec3<f32>(r * cos(phi), r * sin(phi), sqrt(max(1.0 - uv.x, 0.0)));
        let dir = normalize(basis * local);
        sum += rho(closest_hit(o, dir, rt.dist.z));
    }
    return sum / f32(samples);
}

@compute @workgroup_size(8, 8)
fn trace_pass(@builtin(global_invocation_id) gid: vec3<u32>) {
    let w = rt.counts.x;
    let h = rt.counts.y;
    if gid.x >= w || gid.y >= h {
        return;
    }
    let pixel = gid.y * w + gid.x;
    let s = load_surface(vec2<i32>(gid.xy));
    let f = ray_start(s, view.camera_ws.xyz);
    let k = f32(rt.frame.y);
    let total = rt.counts.w * w * h;
    var unsure = false;
    let p = f.position_ws;
    let n = f.normal_ws;
    let on_surface = f.valid;
    for (var l = 0u; l < rt.counts.w; l++) {
        var v = vec2<f32>(1.0, 0.0);
        if on_surface {
            var state = seed_of(pixel, l);
            if rt.frame.w == 2u {
                let c = textureLoad(classes, vec2<i32>(gid.xy), i32(l), 0).r;
                v.x = c;
                // The facet's own shadow is exact without a ray. Unsure: the kernel
                // disagrees, or the facet is so steep in the map (N·L under `grazing`) that
                // its own surface lies within a few texels' depth of it.
                let nl = dot(n, dir_to_light(lights[l], p));
                if nl <= 0.0 {
                    v.x = 0.0;
                } else if (c > 0.0 && c < 1.0) || nl < rt.pixel.y {
                    v.x = hard_visibility(lights[l], p, n);
                    unsure = true;
                }
            } else if rt.frame.w == 1u {
                v.x = obscurance(p, n, rt.counts.z, &state);
            } else {
                v = area_visibility(lights[l], p, n, rt.counts.z, rt.frame.z == 1u, &state);
                // The penumbra's width in pixels across the surface as the camera sees it
                // (foreshortened: the narrower extent, so the filter never spans more).
                let to_eye = view.camera_ws.xyz - s.position_ws;
                let footprint = length(to_eye) * rt.pixel.x;
                let facing = abs(dot(s.normal_ws, normalize(to_eye)));
                v.y = v.y * facing / max(footprint, 1e-9);
            }
        }
        let i = l * w * h + pixel;
        // Accumulating: the running mean over this and the k frames before it.
        estimates[i] = select(v.x, (estimates[i] * k + v.x) / (k + 1.0), k > 0.0);
        estimates[total + i] = select(v.y, (estimates[total + i] * k + v.y) / (k + 1.0), k > 0.0);
    }
    if rt.frame.w == 2u && s.valid {
        atomicAdd(&traced[1], 1u);
        if unsure {
            atomicAdd(&traced[0], 1u);
        }
    }
}

// The edge-aware filter: a Gaussian over neighbours on the centre's tangent plane (within 1 %
// of its distance to the camera) and facing its way, as wide as the penumbra there (σ half
// of the widest penumbra estimate within 2 pixels, at most 1.5 px: a 5 x 5 window):
// a narrow penumbra is left sharp, a wide one smoothed. AO (no widths): σ 1.5 px.
fn bilateral(center: vec2<i32>, s: Surface, layer: u32) -> f32 {
    let w = i32(rt.counts.x);
    let h = i32(rt.counts.y);
    let base = layer * rt.counts.x * rt.counts.y;
    let widths = rt.counts.w * rt.counts.x * rt.counts.y + base;
    let tolerance = 0.01 * max(length(s.position_ws - view.camera_ws.xyz), 1e-6);
    var sigma = 1.5;
    if rt.frame.w == 0u {
        var widest = 0.0;
        for (var dy = -2; dy <= 2; dy++) {
            for (var dx = -2; dx <= 2; dx++) {
                let q = clamp(center + vec2<i32>(dx, dy), vec2<i32>(0), vec2<i32>(w - 1, h - 1));
                widest = max(widest, estimates[widths + u32(q.y * w + q.x)]);
            }
        }
        sigma = min(0.5 * widest, 1.5);
        if sigma < 0.3 {
            return estimates[base + u32(center.y * w + center.x)];
        }
    }
    let spread = 2.0 * sigma * sigma;
    var sum = 0.0;
    var weights = 0.0;
    for (var dy = -2; dy <= 2; dy++) {
        for (var dx = -2; dx <= 2; dx++) {
            let q = center + vec2<i32>(dx, dy);
            if q.x < 0 || q.y < 0 || q.x >= w || q.y >= h {
                continue;
            }
            let sq = load_surface(q);
            if !sq.valid {
                continue;
            }
            let plane = abs(dot(s.normal_ws, sq.position_ws - s.position_ws)) / tolerance;
            let facing = max(dot(s.normal_ws, sq.normal_ws), 0.0);
            let wt = exp(-f32(dx * dx + dy * dy) / spread) * exp(-plane * plane) * pow(facing, 16.0);
            sum += wt * estimates[base + u32(q.y * w + q.x)];
            weights += wt;
        }
    }
    return select(estimates[base + u32(center.y * w + center.x)], sum / weights, weights > 0.0);
}

@compute @workgroup_size(8, 8)
fn resolve_pass(@builtin(global_invocation_id) gid: vec3<u32>) {
    let w = rt.counts.x;
    let h = rt.counts.y;
    if gid.x >= w || gid.y >= h {
        return;
    }
    let pixel = vec2<i32>(gid.xy);
    let s = load_surface(pixel);
    for (var l = 0u; l < rt.counts.w; l++) {
        var v = estimates[l * w * h + gid.y * w + gid.x];
        if rt.frame.z == 1u && s.valid {
            v = bilateral(pixel, s, l);
        }
        textureStore(layers, pixel, i32(rt.ao.y + l), vec4<f32>(v, 1.0, 1.0, 1.0));
    }
}
