// GTAO's horizon pass, its edge-aware denoise and its debug views (Jimenez et al. 2016, in the
// structure of XeGTAO). Composed after view, G-buffer read and common.wgsl.
//
// Per pixel and slice (a direction omega in the image plane): the view vector v, the normal
// projected into the slice's plane (length |n_p|, angle n from v), and on each side the largest
// horizon cosine among `steps` samples read from the view-depth MIP chain, each counting by
// 1 - rho(its distance) with the scene's falloff rho (a sample at the radius or beyond lowers
// nothing). The horizons h1 (+omega) and h2 (-omega), clamped to the hemisphere about the
// normal, give the slice's cosine-weighted visibility |n_p| (a(h1) + a(h2)) with
// a(h) = (cos n + 2 h sin n - cos(2h - n)) / 4.

@group(2) @binding(0) var<uniform> g: Gtao;
// The view-depth MIP chain, one texture per level (GL reads no level but the first through a
// view of one level): distance in front of the camera.
@group(2) @binding(2) var chain0: texture_2d<f32>;
@group(2) @binding(3) var chain1: texture_2d<f32>;
@group(2) @binding(4) var chain2: texture_2d<f32>;
@group(2) @binding(5) var chain3: texture_2d<f32>;
@group(2) @binding(6) var chain4: texture_2d<f32>;
// The raw AO a denoise pass reads: x visibility, y, z slice 0's horizon angles / pi (+ and -
// sides), w slice 0's visibility.
@group(2) @binding(1) var raw: texture_2d<f32>;

// The depth of texel `t` of level `mip`, clamped to the level.
fn chain_load(t: vec2<i32>, mip: i32) -> f32 {
    switch mip {
        case 0: {
            return textureLoad(chain0, clamp(t, vec2<i32>(0), vec2<i32>(textureDimensions(chain0)) - 1), 0).x;
        }
        case 1: {
            return textureLoad(chain1, clamp(t, vec2<i32>(0), vec2<i32>(textureDimensions(chain1)) - 1), 0).x;
        }
        case 2: {
            return textureLoad(chain2, clamp(t, vec2<i32>(0), vec2<i32>(textureDimensions(chain2)) - 1), 0).x;
        }
        case 3: {
            return textureLoad(chain3, clamp(t, vec2<i32>(0), vec2<i32>(textureDimensions(chain3)) - 1), 0).x;
        }
        default: {
            return textureLoad(chain4, clamp(t, vec2<i32>(0), vec2<i32>(textureDimensions(chain4)) - 1), 0).x;
        }
    }
}

const PI: f32 = 3.14159265359;
const HALF_PI: f32 = 1.57079632679;

// The view-space point on the camera ray through `at` (mip-0 pixel coordinates, not rounded)
// with its depth from MIP level `mip`: 1 / depth interpolated bilinearly between the four
// texel centres around it (1 / z, not z, is linear across a plane in the image, so a plane's
// points come back on the plane, and on the slice's own line), or the nearest texel's where
// the four are not on one plane (an edge, where interpolation would make a point in mid-air).
fn chain_position(at: vec2<f32>, mip: i32) -> vec3<f32> {
    let scale = f32(1 << u32(mip));
    let c = at / scale - 0.5;
    let base = vec2<i32>(floor(c));
    let f = c - floor(c);
    var z: array<f32, 4>;
    for (var i = 0; i < 4; i++) {
        z[i] = chain_load(base + vec2<i32>(i & 1, i >> 1), mip);
    }
    let inv = vec4<f32>(1.0 / z[0], 1.0 / z[1], 1.0 / z[2], 1.0 / z[3]);
    // On a plane 1 / z is affine over the four: inv0 + inv3 = inv1 + inv2.
    let bend = abs(inv.x + inv.w - inv.y - inv.z) / max(max(inv.x, inv.y), max(inv.z, inv.w));
    var depth: f32;
    if bend > 1e-3 {
        let k = i32(f.x >= 0.5) + 2 * i32(f.y >= 0.5);
        depth = z[k];
    } else {
        depth = 1.0 / mix(mix(inv.x, inv.y, f.x), mix(inv.z, inv.w, f.x), f.y);
    }
    let uv = at / view.viewport.xy;
    let ndc = vec2<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0);
    return vec3<f32>(ndc.x * depth / g.proj[0][0], ndc.y * depth / g.proj[1][1], -depth);
}

// Interleaved gradient noise (Jimenez 2014): a per-pixel value in [0, 1) whose 5 x 5
// neighbourhoods cover the interval evenly, which the denoise then averages.
fn gradient_noise(p: vec2<f32>) -> f32 {
    return fract(52.9829189 * fract(dot(p, vec2<f32>(0.06711056, 0.00583715))));
}

// The cosine-weighted visibility of one side up to horizon angle h (from v), normal angle n.
fn arc(h: f32, n: f32, cos_n: f32) -> f32 {
    return (cos_n + 2.0 * h * sin(n) - cos(2.0 * h - n)) * 0.25;
}

@fragment
fn fs_gtao(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(frag.xy);
    let s = load_surface(pixel);
    if !s.valid {
        return vec4<f32>(1.0);
    }
    // The centre from the same depth as its samples (the G-buffer's position differs from the
    // depth buffer's by rounding, which at a grazing angle lifts near samples off the plane).
    let p = chain_position(frag.xy, 0);
    let normal = normalize((g.view * vec4<f32>(s.normal_ws, 0.0)).xyz);
    let v = normalize(-p);
    let size = view.viewport.xy;
    let radius = g.shape.z;
    // The radius in pixels at the centre's depth.
    let reach = radius * g.proj[1][1] * 0.5 * size.y / max(-p.z, 1e-6);
    let slices = max(u32(g.shape.x), 1u);
    let steps = max(u32(g.shape.y), 1u);
    let mips = i32(g.falloff.z);
    // Samples nearer than 1.3 pixels would read the centre's own texel.
    let min_s = 1.3 / max(reach, 1e-6);
    let noise_slice = gradient_noise(frag.xy);
    let noise_step = gradient_noise(frag.xy + vec2<f32>(5.588238, 5.588238));
    // Two directions at right angles to v and each other.
    let up = select(vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(1.0, 0.0, 0.0), abs(v.y) > 0.9);
    let basis_a = normalize(cross(up, v));
    let basis_b = cross(v, basis_a);
    var visibility = 0.0;
    var unoccluded = 0.0;
    var first = vec4<f32>(0.0);
    for (var slice = 0u; slice < slices; slice++) {
        // The slice's plane holds v and a direction `ortho` at right angles to it, turned
        // evenly about v (even angles in the image are not even about v off the axis, and
        // bias a grazing surface's unoccluded visibility by several per cent).
        let phi = PI * (f32(slice) + noise_slice) / f32(slices);
        let ortho = cos(phi) * basis_a + sin(phi) * basis_b;
        let axis = normalize(cross(ortho, v));
        let np = normal - axis * dot(normal, axis);
        let np_len = length(np);
        let cos_n = saturate(dot(np, v) / max(np_len, 1e-6));
        let n = sign(dot(ortho, np)) * acos(cos_n);
        // Per side (0: +omega, 1: -omega): the tangent plane's angle, the highest horizon
        // seen so far, and the visibility lost so far.
        let tangent = vec2<f32>(n + HALF_PI, n - HALF_PI);
        var horizon = tangent;
        var lost = vec2<f32>(0.0);
        // The falloff's weight 1 - rho at the side's previous sample (1 at the centre).
        var last_w = vec2<f32>(1.0);
        // XeGTAO's form: the horizon cosines, each sample's lerped towards the tangent's.
        var cos_horizon = cos(tangent);
        // The image direction the slice runs in: where p + eps ortho projects (the image's y
        // runs down, the view's up).
        let ndc_step = vec2<f32>(
            g.proj[0][0] * (p.x * ortho.z - ortho.x * p.z),
            g.proj[1][1] * (p.y * ortho.z - ortho.y * p.z),
        );
        let along = normalize(vec2<f32>(ndc_step.x * size.x, -ndc_step.y * size.y)) * reach;
        for (var step = 0u; step < steps; step++) {
            let jitter = fract(noise_step + f32(slice + step * steps) * 0.6180339887);
            var t = (f32(step) + jitter) / f32(steps);
            t = t * t + min_s;
            let off = along * t;
            let mip = clamp(i32(log2(max(length(off), 1.0)) - 3.3), 0, mips - 1);
            for (var side = 0; side < 2; side++) {
                let q = select(frag.xy - off, frag.xy + off, side == 0);
                if any(q < vec2<f32>(0.0)) || any(q >= size) {
                    continue;
                }
                let d = chain_position(q, mip) - p;
                let l = length(d);
                // Within the slice's plane (where the sample lies already, up to rounding).
                let in_slice = d - axis * dot(d, axis);
                let c = clamp(dot(in_slice / max(length(in_slice), 1e-9), v), -1.0, 1.0);
                let w = 1.0 - rho(g, l);
                if g.stage.y == 1u {
                    cos_horizon[side] = max(cos_horizon[side], mix(cos(tangent[side]), c, w));
                    continue;
                }
                // The sample's angle from v, signed as its side's, within the hemisphere.
                let angle = clamp(select(-acos(c), acos(c), side == 0), n - HALF_PI, n + HALF_PI);
                if abs(angle) < abs(horizon[side]) {
                    // The horizon rises: the visibility between the old and the new one is
                    // lost by 1 - rho where it rises, somewhere between the previous sample and
                    // this one: the mean of their weights (the trapezoid rule for the slice's
                    // obscurance integral).
                    let rise = abs(arc(horizon[side], n, cos_n) - arc(angle, n, cos_n));
                    lost[side] += w * rise;
                    horizon[side] = angle;
                }
                last_w[side] = w;
            }
        }
        var local = 0.0;
        if g.stage.y == 1u {
            let h1 = n + clamp(acos(cos_horizon.x) - n, -HALF_PI, HALF_PI);
            let h2 = n + clamp(-acos(cos_horizon.y) - n, -HALF_PI, HALF_PI);
            horizon = vec2<f32>(h1, h2);
            local = np_len * (arc(h1, n, cos_n) + arc(h2, n, cos_n));
        } else {
            local = np_len * (arc(tangent.x, n, cos_n) + arc(tangent.y, n, cos_n) - lost.x - lost.y);
        }
        let h1 = horizon.x;
        let h2 = horizon.y;
        visibility += local;
        // What the slice would see with nothing above the tangent plane: cos n + n sin n.
        let open = np_len * (cos_n + n * sin(n));
        unoccluded += open;
        if slice == 0u {
            first = vec4<f32>(0.0, 1.0 - h1 / PI, 1.0 + h2 / PI, local / max(open, 1e-6));
        }
    }
    // The slices' visibility over what they would see unoccluded, not over their count: only
    // the mean over the slice angle of |n_p| (cos n + n sin n) is 1, one slice's is not, and
    // with few slices the ratio is 1 on an open surface exactly and far less noisy elsewhere.
    return vec4<f32>(visibility / max(unoccluded, 1e-6), first.yzw);
}

// The 5 x 5 binomial kernel over the raw AO, leaving out neighbours off the centre's tangent
// plane (by more than 1 % of their distance from the camera) or facing another way: the
// G-buffer's exact positions and normals are the edges. Passes slice 0's horizons through.
fn denoise(frag: vec4<f32>) -> vec4<f32> {
    let pixel = vec2<i32>(frag.xy);
    let centre = textureLoad(raw, pixel, 0);
    let s = load_surface(pixel);
    if !s.valid {
        return vec4<f32>(1.0, centre.yzw);
    }
    let tolerance = 0.01 * distance(view.camera_ws.xyz, s.position_ws);
    let size = vec2<i32>(view.viewport.xy);
    let k = array<f32, 5>(1.0, 4.0, 6.0, 4.0, 1.0);
    var sum = 0.0;
    var weight = 0.0;
    for (var y = -2; y <= 2; y++) {
        for (var x = -2; x <= 2; x++) {
            let q = clamp(pixel + vec2<i32>(x, y), vec2<i32>(0), size - 1);
            let t = load_surface(q);
            if !t.valid {
                continue;
            }
            let plane = abs(dot(t.position_ws - s.position_ws, s.normal_ws));
            let w = k[x + 2] * k[y + 2] * saturate(1.0 - plane / tolerance)
                * smoothstep(0.7, 0.95, dot(t.normal_ws, s.normal_ws));
            sum += w * textureLoad(raw, q, 0).x;
            weight += w;
        }
    }
    return vec4<f32>(select(centre.x, sum / weight, weight > 0.0), centre.yzw);
}

// The visibility as the ambient layer takes it: in [0, 1], raised to `power`.
fn final_value(c: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(pow(saturate(c.x), g.shape.w), c.yzw);
}

@fragment
fn fs_denoise(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return denoise(frag);
}

// The last denoise pass, into the ambient layer.
@fragment
fn fs_denoise_final(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return final_value(denoise(frag));
}

// `denoise=0`: the raw AO as it is, into the ambient layer.
@fragment
fn fs_copy(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return final_value(textureLoad(raw, vec2<i32>(frag.xy), 0));
}

// `debug=depth-mip`: the chain's mips 0 to 4 in vertical bands from left to right, each pixel
// the depth of the texel it falls in (near white, the far distance black).
@fragment
fn fs_debug_depth(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let mips = i32(g.falloff.z);
    let band = clamp(i32(frag.x / view.viewport.x * f32(mips)), 0, mips - 1);
    let pixel = vec2<i32>(frag.xy);
    let z = chain_load(pixel >> vec2<u32>(u32(band)), band);
    let grey = saturate(1.0 - z / g.falloff.w);
    return vec4<f32>(vec3<f32>(grey * grey), 1.0);
}

// `debug=horizons`: slice 0's horizon on the + side (red) and the - side (green), bright where
// the horizon stands high (1 at the view vector, 0 flat behind), and its visibility (blue).
@fragment
fn fs_debug_horizons(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(frag.xy);
    if !load_surface(pixel).valid {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let c = textureLoad(raw, pixel, 0);
    return vec4<f32>(saturate(c.y), saturate(c.z), saturate(c.w), 1.0);
}
