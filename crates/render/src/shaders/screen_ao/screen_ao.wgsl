// Screen-space ambient occlusion from the camera's depth buffer: `fs_ssao` and `fs_height`, one
// per technique, then the blur both share.
//
// SSAO, the normal-oriented hemisphere form (LearnOpenGL's, after Crytek's full sphere): per
// pixel, `samples` kernel points in the hemisphere around the normal (scaled towards the
// centre), turned by a 4 × 4 tile of rotation vectors, each projected into the depth buffer;
// a kernel point counts as occluded where the scene's depth there is in front of it by more
// than `bias` and the scene's point there lies above the tangent plane by more than `bias`,
// weighted by the range check smoothstep(0, 1, radius / |Δz|). Then a 4 × 4 box
// blur matching the tile. The depth is linearised with the camera's own projection matrix:
// view z = −P[3][2] / (d + P[2][2]) for wgpu's [0, 1] depth. Composed after view and G-buffer read.


const MAX_KERNEL: u32 = 64u;

struct Ssao {
    view: mat4x4<f32>,
    proj: mat4x4<f32>,
    // xyz: kernel point in tangent space (z along the normal), scaled towards the centre
    kernel: array<vec4<f32>, 64>,
    // x: kernel points (ssao) or sample pairs (height) used, y: radius (world units),
    // z: bias (world units), w: intensity
    shape: vec4<f32>,
    // height: x: the separation (world units) beyond which a difference is another object
    extra: vec4<f32>,
};

@group(2) @binding(0) var<uniform> ssao: Ssao;
// The blur's input (bound in the blur pass only).
@group(2) @binding(1) var raw: texture_2d<f32>;
// The camera's depth buffer (`FrameBindings::depth`): depth in x.
@group(3) @binding(0) var depth: texture_2d<f32>;

// The camera-space z (negative in front) of the scene at a pixel, from its stored depth.
fn view_z(pixel: vec2<i32>) -> f32 {
    let d = textureLoad(depth, pixel, 0).x;
    return -ssao.proj[3][2] / (d + ssao.proj[2][2]);
}

// A unit vector in the plane z = 0 from a pixel of the 4 × 4 tile (an integer hash: the same
// tile everywhere, as a repeated noise texture gives).
fn tile_rotation(pixel: vec2<i32>) -> vec3<f32> {
    let t = vec2<u32>(vec2<i32>(pixel.x & 3, pixel.y & 3));
    var h = t.x * 0x9e3779b9u + t.y * 0x85ebca6bu + 0x27d4eb2fu;
    h = (h ^ (h >> 15u)) * 0x2c1b3c6du;
    h = h ^ (h >> 12u);
    let a = f32(h & 0xffffu) / 65536.0 * 6.28318530718;
    return vec3<f32>(cos(a), sin(a), 0.0);
}

@fragment
fn fs_ssao(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(frag.xy);
    let s = load_surface(pixel);
    if !s.valid {
        return vec4<f32>(1.0);
    }
    let p = (ssao.view * vec4<f32>(s.position_ws, 1.0)).xyz;
    let n = normalize((ssao.view * vec4<f32>(s.normal_ws, 0.0)).xyz);
    // TBN: the tile's vector made orthogonal to the normal (Gram–Schmidt).
    let r = tile_rotation(pixel);
    let t = normalize(r - n * dot(r, n) + select(vec3<f32>(0.0), vec3<f32>(1.0, 0.0, 0.0), abs(dot(r, n)) > 0.999));
    let b = cross(n, t);
    let radius = ssao.shape.y;
    let count = min(u32(ssao.shape.x), MAX_KERNEL);
    let size = vec2<f32>(view.viewport.xy);
    var occlusion = 0.0;
    for (var i = 0u; i < count; i++) {
        let k = ssao.kernel[i].xyz;
        let q = p + (t * k.x + b * k.y + n * k.z) * radius;
        let c = ssao.proj * vec4<f32>(q, 1.0);
        if c.w <= 0.0 {
            continue;
        }
        let uv = vec2<f32>(c.x / c.w * 0.5 + 0.5, 0.5 - c.y / c.w * 0.5);
        if any(uv < vec2<f32>(0.0)) || any(uv >= vec2<f32>(1.0)) {
            continue;
        }
        let texel = vec2<i32>(uv * size);
        let z = view_z(texel);
        // The scene's point at that pixel, back along its view ray: it occludes only from above
        // the tangent plane (a flat receiver seen at a grazing angle, whose depth changes a lot
        // across a pixel, never occludes itself).
        let ndc = vec2<f32>((f32(texel.x) + 0.5) / size.x * 2.0 - 1.0, 1.0 - (f32(texel.y) + 0.5) / size.y * 2.0);
        let o = vec3<f32>(ndc.x * -z / ssao.proj[0][0], ndc.y * -z / ssao.proj[1][1], z);
        let above = dot(o - p, n) > ssao.shape.z;
        let range = smoothstep(0.0, 1.0, radius / max(abs(p.z - z), 1e-6));
        occlusion += select(0.0, 1.0, z >= q.z + ssao.shape.z && above) * range;
    }
    let ao = clamp(1.0 - ssao.shape.w * occlusion / f32(max(count, 1u)), 0.0, 1.0);
    return vec4<f32>(ao, 1.0, 1.0, 1.0);
}

// The lecture's height method: pairs of samples on opposite sides of the centre, in screen
// space within the radius projected at the centre's depth; per pair the centre's height h (its
// distance from the camera less the pair's mean) says: h ≤ 0, the centre is on a ridge or a
// plane (1/z, not z, is linear across a plane, so a plane gives h < 0): no obscurance; h beyond
// the separation: the pair lies on another object in front: none either; between, the
// quadratic weight 4 (h/s)(1 − h/s), greatest at half the separation.
@fragment
fn fs_height(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(frag.xy);
    if !load_surface(pixel).valid {
        return vec4<f32>(1.0);
    }
    let size = vec2<f32>(view.viewport.xy);
    let centre = -view_z(pixel);
    // The radius in pixels at the centre's depth.
    let reach = ssao.shape.y * ssao.proj[1][1] * 0.5 * size.y / max(centre, 1e-6);
    let pairs = max(u32(ssao.shape.x), 1u);
    let sep = ssao.extra.x;
    let turn = tile_rotation(pixel);
    var obscurance = 0.0;
    for (var i = 0u; i < pairs; i++) {
        // A golden-angle spiral, turned by the tile.
        let a = f32(i) * 2.39996323 + atan2(turn.y, turn.x);
        let r = reach * sqrt((f32(i) + 0.5) / f32(pairs));
        let o = vec2<f32>(cos(a), sin(a)) * max(r, 1.0);
        let q1 = clamp(vec2<i32>(frag.xy + o), vec2<i32>(0), vec2<i32>(size) - 1);
        let q2 = clamp(vec2<i32>(frag.xy - o), vec2<i32>(0), vec2<i32>(size) - 1);
        let h = centre - 0.5 * (-view_z(q1) - view_z(q2));
        if h > ssao.shape.z && h < sep {
            let x = h / sep;
            obscurance += 4.0 * x * (1.0 - x);
        }
    }
    let ao = clamp(1.0 - ssao.shape.w * obscurance / f32(pairs), 0.0, 1.0);
    return vec4<f32>(ao, 1.0, 1.0, 1.0);
}

// The 4 × 4 box blur over the raw AO, matching the rotation tile; background pixels left out.
@fragment
fn fs_blur(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(frag.xy);
    if !load_surface(pixel).valid {
        return vec4<f32>(1.0);
    }
    let size = vec2<i32>(view.viewport.xy);
    var sum = 0.0;
    var n = 0.0;
    for (var y = -2; y < 2; y++) {
        for (var x = -2; x < 2; x++) {
            let q = clamp(pixel + vec2<i32>(x, y), vec2<i32>(0), size - 1);
            if load_surface(q).valid {
                sum += textureLoad(raw, q, 0).x;
                n += 1.0;
            }
        }
    }
    return vec4<f32>(sum / max(n, 1.0), 1.0, 1.0, 1.0);
}
