// Filterable shadow maps (vsm, evsm, msm): what the three share. Each technique's own file
// defines `moments_of(z)` (the four values stored per texel for a depth z in [0, 1]) and
// `moment_visibility(m, z)` (visibility of a receiver at z from the filtered moments m).
// kernel.x: blur radius in texels; kernel.y: light-bleeding reduction (0 = none);
// kernel.z: evsm's exponent.

@group(3) @binding(3) var shadow_moments: texture_2d_array<f32>;
@group(3) @binding(4) var moments_sampler: sampler;
// The vertical blur pass reads the horizontally blurred moments here.
@group(1) @binding(2) var blur_source: texture_2d_array<f32>;

// Light-space depth, linear in [0, 1] between the map's near and far planes: moments of a
// linear depth keep their precision across the whole range (a perspective depth crowds them
// near 1).
fn depth01(view_depth: f32) -> f32 {
    let n = shadow_light.params.y;
    let f = shadow_light.params.z;
    return clamp((view_depth - n) / (f - n), 0.0, 1.0);
}

// Gaussian weights over [-r, r] with sigma r / 2.
fn blur_weight(i: i32, r: f32) -> f32 {
    let s = max(0.5 * r, 0.5);
    return exp(-f32(i * i) / (2.0 * s * s));
}

fn blur_radius() -> i32 {
    return i32(ceil(shadow_light.kernel.x));
}

// Depth bits → moments, blurred along x (32-bit sums, stored at 16 bits).
@fragment
fn fs_moments_h(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let layer = depth_face.index.x;
    let dims = vec2<i32>(textureDimensions(shadow_depth_bits).xy);
    let r = blur_radius();
    var sum = vec4<f32>(0.0);
    var total = 0.0;
    for (var i = -r; i <= r; i++) {
        let x = clamp(i32(frag.x) + i, 0, dims.x - 1);
        let z = bitcast<f32>(textureLoad(shadow_depth_bits, vec2<i32>(x, i32(frag.y)), layer, 0).r);
        let w = blur_weight(i, shadow_light.kernel.x);
        sum += w * moments_of(depth01(linear_depth(z)));
        total += w;
    }
    return sum / total;
}

// The x-blurred moments, blurred along y.
@fragment
fn fs_moments_v(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let layer = depth_face.index.x;
    let dims = vec2<i32>(textureDimensions(blur_source).xy);
    let r = blur_radius();
    var sum = vec4<f32>(0.0);
    var total = 0.0;
    for (var i = -r; i <= r; i++) {
        let y = clamp(i32(frag.y) + i, 0, dims.y - 1);
        let w = blur_weight(i, shadow_light.kernel.x);
        sum += w * textureLoad(blur_source, vec2<i32>(i32(frag.x), y), layer, 0);
        total += w;
    }
    return sum / total;
}

// One-tailed Chebyshev: the upper bound on the lit fraction of a receiver at z from a depth
// distribution of mean m.x and second moment m.y (1 in front of the mean).
fn chebyshev(m: vec2<f32>, z: f32, min_variance: f32) -> f32 {
    if z <= m.x {
        return 1.0;
    }
    let variance = max(m.y - m.x * m.x, min_variance);
    let d = z - m.x;
    return variance / (variance + d * d);
}

// Light-bleeding reduction: visibilities below `amount` become 0, the rest are stretched to
// [0, 1] (the bleeding lives in the low tail of the bound).
fn reduce_bleeding(v: f32) -> f32 {
    let amount = shadow_light.kernel.y;
    return clamp((v - amount) / max(1.0 - amount, 1e-4), 0.0, 1.0);
}

fn filter_visibility(lk: Lookup, pixel: vec2<f32>) -> f32 {
    // The constant and slope-scaled biases, as every family member applies them.
    let bias = (shadow_light.params.w + shadow_light.texel.y * lk.tan_theta) * lk.texel_ws;
    let z = depth01(lk.d - bias);
    let m = textureSampleLevel(shadow_moments, moments_sampler, lk.uv, lk.layer, 0.0);
    return reduce_bleeding(moment_visibility(m, z));
}

// `debug=moments`: the first light's filtered moments (its first layer) in a tile at the
// image's bottom-left corner (the viewport): grey the mean depth of each filter region (near
// white, as the depth view shows depths), red its spread (the standard deviation, full red at
// a tenth of the depth range). Where a region spans several depths the bounds let light through:
// the red is where light bleeding can happen. Each technique's `moments_mean_spread` decodes
// its own moments. At 16 bits the spread has a floor: vsm's z² - z·z cancels (the bands on
// slanted receivers), msm's quantisation is undone through large coefficients.
struct MomentsDebugVarying {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_moments_debug(@builtin(vertex_index) i: u32) -> MomentsDebugVarying {
    let t = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    var out: MomentsDebugVarying;
    out.clip = vec4<f32>(t * 2.0 - 1.0, 0.0, 1.0);
    out.uv = vec2<f32>(t.x, 1.0 - t.y); // clip y up, map v down
    return out;
}

@fragment
fn fs_moments_debug(in: MomentsDebugVarying) -> @location(0) vec4<f32> {
    let m = textureSampleLevel(shadow_moments, moments_sampler, in.uv, 0, 0.0);
    let ms = moments_mean_spread(m);
    if ms.x >= 0.999 {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0); // nothing drawn there
    }
    let g = 1.0 - clamp(ms.x, 0.0, 1.0);
    let red = clamp(ms.y * 10.0, 0.0, 1.0);
    return vec4<f32>(mix(vec3<f32>(g * g), vec3<f32>(1.0, 0.15, 0.05), red), 1.0);
}
