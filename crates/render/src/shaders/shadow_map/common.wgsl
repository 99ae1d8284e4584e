// Shared by the shadow-map family (shadow-map, pcf, pcss, cube-shadow-map): which texel of which
// map a surface point reads, and the biases that keep it from shadowing itself.
//
// A light has 1 map (a frustum fitted to the scene), 6 (a cube of 90° faces around a point
// light, in the order +x, -x, +y, -y, +z, -z) or up to 8 cascades (orthographic maps over
// slices of the camera's view depth). Either way they are layers of one depth array, and the
// lookup picks the layer itself with the same matrices the depth pass drew with: no cube-map
// face conventions, and no seams where faces meet.

const MAX_FACES: u32 = 8u;
const MODE_SINGLE: u32 = 0u;
const MODE_CUBE: u32 = 1u;
const MODE_CASCADES: u32 = 2u;

struct ShadowLight {
    // one view-projection per layer (face or cascade)
    view_proj: array<mat4x4<f32>, 8>,
    // x: 1 for a perspective light frustum, 0 for orthographic; y: near; z: far;
    // w: constant bias, in texels of the map at the receiver (× the world size of one there)
    params: vec4<f32>,
    // x: map size in texels; y: slope bias (texels × tan θ); z: normal offset (texels);
    // w: world size of one texel at unit distance (perspective) or anywhere (orthographic)
    texel: vec4<f32>,
    // technique-specific: pcf (samples, radius in texels, pattern, -),
    // pcss (blocker samples, filter samples, light radius or tan of angular radius, max texels)
    kernel: vec4<f32>,
    // xyz: light position (w = 1) or the direction it travels (w = 0)
    light_ws: vec4<f32>,
    // x: layers; y: mode (MODE_*); z: cascade blend width (fraction of a cascade's depth
    // range); w: 1 to tint each layer (debug view)
    faces: vec4<f32>,
    // cascades: the far view depth of each cascade (8 values)
    splits: array<vec4<f32>, 2>,
    // cascades: world size of a texel in each cascade
    cascade_texel: array<vec4<f32>, 2>,
    // cascades: the camera's position (xyz) and forward direction (xyz of camera_fwd);
    // camera_fwd.w: the emitter's size for `facet_clip` (a sphere light's radius, the sine of
    // the sun's angular radius; 0 for a technique scored as a point light's)
    camera_ws: vec4<f32>,
    camera_fwd: vec4<f32>,
    // contact shadows: x samples (0 off, negative: the contact term alone), y the march's
    // length and z the thickness (fractions of the distance from the camera), w the angle one
    // pixel spans (2 tan(fov / 2) / height)
    contact: vec4<f32>,
};


fn mode() -> u32 {
    return u32(shadow_light.faces.y + 0.5);
}

fn split(i: u32) -> f32 {
    return shadow_light.splits[i / 4u][i % 4u];
}

// The camera's view depth of a point (distance along its forward axis).
fn view_depth(p_ws: vec3<f32>) -> f32 {
    return dot(p_ws - shadow_light.camera_ws.xyz, shadow_light.camera_fwd.xyz);
}

fn cascade_of(p_ws: vec3<f32>) -> u32 {
    let z = view_depth(p_ws);
    let n = u32(shadow_light.faces.x);
    for (var i = 0u; i < n; i++) {
        if z <= split(i) {
            return i;
        }
    }
    return n - 1u;
}

// The face the depth pass is drawing (x).
struct DepthFace {
    index: vec4<u32>,
};

// Group 2: the light (depth pass and visibility pass). Group 3: its map (visibility pass only:
// the depth pass writes it).
@group(2) @binding(0) var<uniform> shadow_light: ShadowLight;
@group(2) @binding(1) var<uniform> depth_face: DepthFace;
@group(3) @binding(0) var shadow_map: texture_depth_2d_array;
// Nearest-texel comparisons; bilinear (the hardware 2×2 filter) for pcf's `hardware` pattern.
@group(3) @binding(1) var shadow_cmp: sampler_comparison;

// Techniques that read the map's depths themselves (pcss's blocker search, the debug view)
// cannot `textureLoad` a depth texture on GL: their depth pass also writes each texel's
// depth, as f32 bits, into an R32Uint target (exact, and renderable on both backends).
@group(3) @binding(2) var shadow_depth_bits: texture_2d_array<u32>;

@fragment
fn fs_depth_bits(@builtin(position) p: vec4<f32>) -> @location(0) u32 {
    return bitcast<u32>(p.z);
}

// Techniques that also read which object is nearest the light (single-sample's object-ID
// map): depth bits in red, the object's id (index + 1; 0 where nothing was drawn) in green.
struct DepthIdVarying {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) object_id: u32,
};

@vertex
fn vs_depth_id(v: SceneVertex) -> DepthIdVarying {
    var out: DepthIdVarying;
    out.clip = shadow_light.view_proj[depth_face.index.x] * vec4<f32>(v.position_ws, 1.0);
    out.object_id = v.object_id + 1u;
    return out;
}

@fragment
fn fs_depth_ids(in: DepthIdVarying) -> @location(0) vec2<u32> {
    return vec2<u32>(bitcast<u32>(in.clip.z), in.object_id);
}

// A filter may tint its pixel for a debug view (shown where `faces.w` is 2).
var<private> filter_tint: vec3<f32> = vec3<f32>(1.0);

// Depth pass: only the light's clip position.
@vertex
fn vs_depth(v: SceneVertex) -> @builtin(position) vec4<f32> {
    return shadow_light.view_proj[depth_face.index.x] * vec4<f32>(v.position_ws, 1.0);
}

// The cube face whose frustum contains direction d from the light: its major axis.
fn cube_face(d: vec3<f32>) -> u32 {
    let a = abs(d);
    if a.x >= a.y && a.x >= a.z {
        return select(1u, 0u, d.x >= 0.0);
    }
    if a.y >= a.z {
        return select(3u, 2u, d.y >= 0.0);
    }
    return select(5u, 4u, d.z >= 0.0);
}

fn face_of(p_ws: vec3<f32>) -> u32 {
    switch mode() {
        case MODE_CUBE: {
            return cube_face(p_ws - shadow_light.light_ws.xyz);
        }
        case MODE_CASCADES: {
            return cascade_of(p_ws);
        }
        default: {
            return 0u;
        }
    }
}

fn is_perspective() -> bool {
    return shadow_light.params.x > 0.5;
}

// World size of one map texel at view depth d.
fn texel_world(d: f32, layer: u32) -> f32 {
    if mode() == MODE_CASCADES {
        return shadow_light.cascade_texel[layer / 4u][layer % 4u];
    }
    return select(shadow_light.texel.w, shadow_light.texel.w * d, is_perspective());
}

// The depth a point at view depth `d` stores: glam's perspective_rh with depth in [0, 1] gives
// ndc_z = f (d - n) / (d (f - n)); orthographic gives (d - n) / (f - n).
fn depth_of(d: f32) -> f32 {
    let n = shadow_light.params.y;
    let f = shadow_light.params.z;
    if is_perspective() {
        let dd = max(d, n);
        return f * (dd - n) / (dd * (f - n));
    }
    return (d - n) / (f - n);
}

// The inverse: view depth of a stored depth value.
fn linear_depth(z: f32) -> f32 {
    let n = shadow_light.params.y;
    let f = shadow_light.params.z;
    if is_perspective() {
        return f * n / (f - z * (f - n));
    }
    return n + z * (f - n);
}

fn to_light(p_ws: vec3<f32>) -> vec3<f32> {
    if shadow_light.light_ws.w > 0.5 {
        return normalize(shadow_light.light_ws.xyz - p_ws);
    }
    return -shadow_light.light_ws.xyz;
}

struct Lookup {
    // false: outside the light's frustum (nothing there casts: lit)
    inside: bool,
    uv: vec2<f32>,
    // the map layer (cube face) to read
    layer: u32,
    // view depth of the (offset) point along the light's axis
    d: f32,
    // tan of the angle between the normal and the light, clamped
    tan_theta: f32,
    // world size of a texel at d
    texel_ws: f32,
    // the receiver's object (index + 1), as the G-buffer and the object-ID map hold it
    object_id: u32,
    // the receiver plane's rise in stored depth per map texel of offset (x, y), from its normal
    plane_grad: vec2<f32>,
};

// The receiver plane through p with normal nrm, as the map sees it: how much its stored depth
// rises per texel of map offset (Isidoro's receiver-plane depth bias, from the normal rather
// than screen derivatives). Two tangent steps of one texel's size are projected; the 2 × 2
// system from map offsets to depth is solved for the gradient. The stored depth (ndc z) of a
// plane is affine in map uv, for perspective maps too (1/d is affine in uv, z affine in 1/d),
// so the gradient of z, unlike that of view depth, holds across a wide kernel.
fn receiver_plane_gradient(p: vec3<f32>, nrm: vec3<f32>, layer: u32, step: f32) -> vec2<f32> {
    let a = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), abs(nrm.x) > 0.9);
    let t1 = normalize(cross(nrm, a));
    let t2 = cross(nrm, t1);
    let m0 = map_point_z(p, layer);
    let m1 = map_point_z(p + t1 * step, layer) - m0;
    let m2 = map_point_z(p + t2 * step, layer) - m0;
    let texels = shadow_light.texel.x;
    let u1 = m1.xy * texels;
    let u2 = m2.xy * texels;
    let det = u1.x * u2.y - u1.y * u2.x;
    if abs(det) < 1e-8 {
        return vec2<f32>(0.0);
    }
    // g · u1 = m1.z, g · u2 = m2.z
    return vec2<f32>(m1.z * u2.y - m2.z * u1.y, m2.z * u1.x - m1.z * u2.x) / det;
}

// Where a world point lands in layer `layer`: map uv and the depth the map stores there.
fn map_point_z(p_ws: vec3<f32>, layer: u32) -> vec3<f32> {
    let c = shadow_light.view_proj[layer] * vec4<f32>(p_ws, 1.0);
    let ndc = c.xyz / c.w;
    return vec3<f32>(ndc.xy * vec2<f32>(0.5, -0.5) + vec2<f32>(0.5), ndc.z);
}

// A tap `o` texels from the lookup, snapped to the centre of the texel it reads, where the
// stored depth was rasterised: `o` is moved there, so the receiver plane is evaluated at the
// same place as the depth it is compared with (nearest-texel reads otherwise differ from the
// plane by up to half a texel's slope, which is what acne is made of).
struct Tap {
    texel: vec2<i32>,
    uv: vec2<f32>,
    o: vec2<f32>,
};

fn snap_tap(lk: Lookup, o: vec2<f32>) -> Tap {
    let dims = shadow_light.texel.x;
    let t = clamp(floor(lk.uv * dims + o), vec2<f32>(0.0), vec2<f32>(dims - 1.0));
    let uv = (t + 0.5) / dims;
    return Tap(vec2<i32>(t), uv, (uv - lk.uv) * dims);
}

// Where a surface point reads the map: moved along its normal by `normal_offset` texels
// (scaled by sin θ, so surfaces facing the light move least: Holbein's normal offset),
// then projected into the light.
fn shadow_lookup(s: Surface) -> Lookup {
    return shadow_lookup_layer(s, face_of(s.position_ws));
}

// The lookup in a given layer (cascade blending reads two; a cube face may move to its
// neighbour when the normal offset crosses the edge).
fn shadow_lookup_layer(s: Surface, layer0: u32) -> Lookup {
    var out: Lookup;
    out.object_id = s.object_id;
    let l = to_light(s.position_ws);
    let cos_t = clamp(dot(s.normal_ws, l), 0.0, 1.0);
    let sin_t = sqrt(max(1.0 - cos_t * cos_t, 0.0));
    out.tan_theta = min(sin_t / max(cos_t, 1e-3), 10.0);
    let p0_cs = shadow_light.view_proj[layer0] * vec4<f32>(s.position_ws, 1.0);
    let d0 = select(1.0, p0_cs.w, is_perspective());
    let offset = s.normal_ws * (shadow_light.texel.z * texel_world(max(d0, 1e-6), layer0) * sin_t);
    let p = s.position_ws + offset;
    // A cube face is chosen by direction: the offset point may cross into the next face.
    out.layer = select(layer0, face_of(p), mode() == MODE_CUBE);
    let p_cs = shadow_light.view_proj[out.layer] * vec4<f32>(p, 1.0);
    if p_cs.w <= 0.0 {
        out.inside = false;
        return out;
    }
    let ndc = p_cs.xyz / p_cs.w;
    // A cube's faces cover every direction: the major-axis face always contains the point (up
    // to rounding, hence the clamp; a strict test would crack along the cube's edges).
    let cube = mode() == MODE_CUBE;
    out.inside = (cube || all(abs(ndc.xy) <= vec2<f32>(1.0))) && ndc.z >= 0.0 && ndc.z <= 1.0;
    let xy = select(ndc.xy, clamp(ndc.xy, vec2<f32>(-1.0), vec2<f32>(1.0)), cube);
    out.uv = xy * vec2<f32>(0.5, -0.5) + vec2<f32>(0.5); // clip y up, texture v down
    let n = shadow_light.params.y;
    let f = shadow_light.params.z;
    out.d = select(n + ndc.z * (f - n), p_cs.w, is_perspective());
    out.texel_ws = texel_world(out.d, out.layer);
    out.plane_grad = receiver_plane_gradient(p, s.normal_ws, out.layer, out.texel_ws);
    return out;
}

// The biased reference depth for a tap `offset_texels` away from the lookup: constant bias
// (texels of the map at the receiver, so that one value holds at any scene scale),
// slope-scaled bias, and the receiver plane's own rise across the tap (tan θ × distance).
// The receiver-plane term is capped at tan θ = RECEIVER_PLANE_MAX_TAN: on curved receivers
// and at grazing angles a wide kernel would otherwise bias whole penumbrae into light.
const RECEIVER_PLANE_MAX_TAN: f32 = 1.0;

fn reference_depth(lk: Lookup, offset_texels: f32) -> f32 {
    let bias = shadow_light.params.w * lk.texel_ws
        + shadow_light.texel.y * lk.texel_ws * lk.tan_theta
        + offset_texels * lk.texel_ws * min(lk.tan_theta, RECEIVER_PLANE_MAX_TAN);
    return depth_of(lk.d - bias);
}

// Members whose `kernel` holds the light's size in z and the widest search in texels in w
// (pcss, single-sample). Lateral world distance, on the receiver at depth d, that a blocker
// at depth db shifts across the light's extent: R (d - db) / db for a sphere of radius R
// (similar triangles), (d - db) tan α for a sun of angular radius α.
fn penumbra_world(d: f32, db: f32) -> f32 {
    if is_perspective() {
        return shadow_light.kernel.z * (d - db) / max(db, 1e-4);
    }
    return shadow_light.kernel.z * (d - db);
}

// The blocker search radius in texels: the part of the map through which the receiver sees
// the light. For a perspective map a blocker at depth db covers R (d - db) / (d db) in map
// units, largest for the nearest possible blocker (the near plane); for a sun, the blocker
// at the near plane shifts (d - n) tan α. Capped at kernel.w.
fn blocker_search_texels(lk: Lookup) -> f32 {
    let n = shadow_light.params.y;
    var search = penumbra_world(lk.d, n) / lk.texel_ws;
    if is_perspective() {
        search = shadow_light.kernel.z * (lk.d - n) / (n * lk.texel_ws);
    }
    return clamp(search, 1.0, shadow_light.kernel.w);
}

// The biased reference depth for a tap `o` texels away that follows the receiver's plane
// (signed: taps where the plane recedes from the light compare deeper), with the constant and
// slope-scaled biases. The rise is capped at RECEIVER_PLANE_MAX_SLOPE texel widths per texel:
// near grazing the plane's gradient explodes.
const RECEIVER_PLANE_MAX_SLOPE: f32 = 4.0;

fn reference_depth_plane(lk: Lookup, o: vec2<f32>) -> f32 {
    let cap = length(o) * lk.texel_ws * RECEIVER_PLANE_MAX_SLOPE;
    let z = clamp(depth_of(lk.d) + dot(lk.plane_grad, o), 0.0, 1.0);
    let rise = clamp(linear_depth(z) - lk.d, -cap, cap);
    let bias = (shadow_light.params.w + shadow_light.texel.y * lk.tan_theta) * lk.texel_ws;
    return depth_of(lk.d + rise - bias);
}

// One comparison, nearest texel: 1 lit, 0 shadowed.
fn compare_tap(uv: vec2<f32>, layer: u32, ref_depth: f32) -> f32 {
    return textureSampleCompareLevel(shadow_map, shadow_cmp, uv, layer, ref_depth);
}

// Interleaved gradient noise (Jimenez 2014): a per-pixel rotation for sample patterns.
fn interleaved_gradient_noise(pixel: vec2<f32>) -> f32 {
    return fract(52.9829189 * fract(dot(pixel, vec2<f32>(0.06711056, 0.00583715))));
}

// 32 points of a Poisson disk in the unit disk (minimum distance ~0.27).
const POISSON: array<vec2<f32>, 32> = array<vec2<f32>, 32>(
    vec2<f32>(-0.975402, -0.0711386), vec2<f32>(-0.920347, -0.41142),
    vec2<f32>(-0.883908, 0.217872), vec2<f32>(-0.884518, 0.568041),
    vec2<f32>(-0.811945, 0.90521), vec2<f32>(-0.792474, -0.779962),
    vec2<f32>(-0.614856, 0.386578), vec2<f32>(-0.580859, -0.208777),
    vec2<f32>(-0.53795, 0.716666), vec2<f32>(-0.515427, 0.0899991),
    vec2<f32>(-0.454634, -0.707938), vec2<f32>(-0.420942, 0.991272),
    vec2<f32>(-0.261147, 0.588488), vec2<f32>(-0.211219, 0.114841),
    vec2<f32>(-0.146336, -0.259194), vec2<f32>(-0.139439, -0.888668),
    vec2<f32>(0.0116886, 0.326395), vec2<f32>(0.0380566, 0.625477),
    vec2<f32>(0.0625935, -0.50853), vec2<f32>(0.125584, 0.0469069),
    vec2<f32>(0.169469, -0.997253), vec2<f32>(0.320597, 0.291055),
    vec2<f32>(0.359172, -0.633717), vec2<f32>(0.435713, -0.250832),
    vec2<f32>(0.507797, -0.916562), vec2<f32>(0.545763, 0.730216),
    vec2<f32>(0.56859, 0.11655), vec2<f32>(0.743156, -0.505173),
    vec2<f32>(0.736442, -0.189734), vec2<f32>(0.843562, 0.357036),
    vec2<f32>(0.865413, 0.763726), vec2<f32>(0.872005, -0.927)
);

fn rotate(v: vec2<f32>, angle: f32) -> vec2<f32> {
    let c = cos(angle);
    let s = sin(angle);
    return vec2<f32>(c * v.x - s * v.y, s * v.x + c * v.y);
}

// Tap i of n from the Poisson disk, rotated by `angle`. The table is sorted by x, so fewer
// than 32 taps take evenly spaced entries (covering the whole disc, not its left half); more
// than 32 reuse the disc at a second rotation.
fn poisson_tap(i: u32, n: u32, angle: f32) -> vec2<f32> {
    if n <= 32u {
        return rotate(POISSON[(i * 32u) / max(n, 1u)], angle);
    }
    return rotate(POISSON[i % 32u], angle + f32(i / 32u) * 1.9);
}

// The facet's own shadow, the truth's rule (`facet.wgsl`'s `emitter_above`): the share of the
// emitter above the plane of the facet drawn at the pixel (all or nothing for a technique scored
// as a point light's). A map cannot see this where the facet turns away just past the
// terminator of a smooth-shaded mesh: its depth there is its lit neighbour's, which the bias
// puts in front.
fn facet_clip(s: Surface) -> f32 {
    return facet_clip_at(s, view.camera_ws.xyz, shadow_light.light_ws, shadow_light.camera_fwd.w);
}

// Contact shadows (screen-space shadows: Bend Studio's, Bevy's, three.js's SSSNode): from the
// surface point, `contact.x` samples jittered along a march of `contact.y` × its distance
// from the camera toward the light, each projected into the G-buffer. A sample behind the
// surface the camera sees there (its plane, by more than one pixel's footprint), where that
// surface faces away from the light, and by less than `contact.z` × the sample's distance, is
// in shadow. The march
// never passes the light, nor the screen's edge. What the map loses at contacts (its bias,
// its texels) is inside the march's reach; long shadows stay the map's.
fn contact_visibility(s: Surface, pixel: vec2<f32>) -> f32 {
    let n = u32(abs(shadow_light.contact.x) + 0.5);
    let p = s.position_ws;
    let cam = view.camera_ws.xyz;
    var len = shadow_light.contact.y * distance(p, cam);
    if shadow_light.light_ws.w > 0.5 {
        len = min(len, distance(p, shadow_light.light_ws.xyz));
    }
    let l = to_light(p);
    let jitter = interleaved_gradient_noise(pixel);
    for (var i = 0u; i < n; i++) {
        let u = (f32(i) + jitter) / f32(n);
        let q = p + l * (len * u * u);
        let c = view.view_proj * vec4<f32>(q, 1.0);
        if c.w <= 0.0 {
            break;
        }
        let ndc = c.xy / c.w;
        if any(abs(ndc) >= vec2<f32>(1.0)) {
            break;
        }
        let px = vec2<i32>((ndc * vec2<f32>(0.5, -0.5) + vec2<f32>(0.5)) * view.viewport.xy);
        let o = load_surface(px);
        if !o.valid || o.triangle == s.triangle {
            continue;
        }
        // The seen surface must face away from the light (a ray enters a solid only through
        // such faces: the lit faces the march sees are its own surface's neighbours, or a
        // convex object it passes behind), the sample must be behind that surface's own plane
        // (not merely behind its rasterised depth), and by less than the thickness along the
        // camera's ray (farther, the ray passes behind the object).
        // Seen edge-on (a silhouette), its normal says little about which side is inside.
        let to_cam = normalize(cam - o.position_ws);
        if dot(o.normal_ws, l) >= 0.0 || dot(o.normal_ws, to_cam) < 0.05 {
            continue;
        }
        let behind = dot(o.position_ws - q, o.normal_ws);
        let ahead = distance(q, cam) - distance(o.position_ws, cam);
        if behind > shadow_light.contact.w * c.w && ahead < shadow_light.contact.z * c.w {
            return 0.0;
        }
    }
    return 1.0;
}

// The map's visibility with the contact term applied as `contact.x` asks.
fn with_contact(v: f32, s: Surface, pixel: vec2<f32>) -> f32 {
    // Off, or shadowed already (a march would change nothing).
    if shadow_light.contact.x == 0.0 || (shadow_light.contact.x > 0.0 && v <= 0.0) {
        return v;
    }
    let c = contact_visibility(s, pixel);
    return select(v * c, c * facet_clip(s), shadow_light.contact.x < 0.0);
}

// The visibility pass of every technique in the family: background is lit, points outside the
// light's frustum get only the facet's own shadow (`facet_clip`); inside, the technique's
// `filter_visibility` decides, times the facet's own shadow.
@fragment
fn fs_visibility(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let s = load_surface(vec2<i32>(frag.xy));
    if !s.valid {
        return vec4<f32>(1.0);
    }
    let lk = shadow_lookup(s);
    if !lk.inside {
        return vec4<f32>(with_contact(facet_clip(s), s, frag.xy), 1.0, 1.0, 1.0);
    }
    var v = filter_visibility(lk, frag.xy);
    // Cascades: cross-fade into the next cascade over the last `blend` of this one's range.
    if mode() == MODE_CASCADES && lk.layer + 1u < u32(shadow_light.faces.x) {
        let far = split(lk.layer);
        let near = select(0.0, split(lk.layer - 1u), lk.layer > 0u);
        let width = shadow_light.faces.z * (far - near);
        let t = (view_depth(s.position_ws) - (far - width)) / max(width, 1e-6);
        if t > 0.0 {
            let lk2 = shadow_lookup_layer(s, lk.layer + 1u);
            if lk2.inside {
                v = mix(v, filter_visibility(lk2, frag.xy), clamp(t, 0.0, 1.0));
            }
        }
    }
    v = with_contact(v * facet_clip(s), s, frag.xy);
    // Green, blue and alpha tint the lit image (1 = no tint): the debug view of the layers.
    var tint = vec3<f32>(1.0);
    if shadow_light.faces.w > 1.5 {
        tint = filter_tint;
    } else if shadow_light.faces.w > 0.5 {
        tint = LAYER_TINTS[lk.layer % 8u];
    }
    return vec4<f32>(v, tint);
}

const LAYER_TINTS: array<vec3<f32>, 8> = array<vec3<f32>, 8>(
    vec3<f32>(1.0, 0.55, 0.55), vec3<f32>(0.55, 1.0, 0.55), vec3<f32>(0.55, 0.65, 1.0),
    vec3<f32>(1.0, 1.0, 0.5), vec3<f32>(1.0, 0.55, 1.0), vec3<f32>(0.5, 1.0, 1.0),
    vec3<f32>(1.0, 0.8, 0.5), vec3<f32>(0.75, 0.75, 0.75)
);
