// Smoothies (Chan & Durand 2003). Per light: a depth map of the scene from the light; the
// smoothies (quads on the silhouette edges, leaning outwards across the light's rays, α 0 on
// the edge to 1 outside; `crate::smoothies`) rasterised from the light into a smoothie buffer
// holding, per texel, the least α' = clamp(α / (1 − b/r), 0, 1) (b the smoothie's depth, r the
// receiver's from the map) and the smoothie's depth; then per camera pixel: behind the map's
// surface → 0, behind a smoothie → the falloff of α', else 1. The outer penumbra only: the
// umbra is the hard shadow's, whatever the light's size.
// Composed after view, G-buffer read and the scene's vertex format.

struct SmoothieLight {
    view_proj: mat4x4<f32>,
    view: mat4x4<f32>,
    // x: near, y: far (linear depths), z: 1 for a perspective map (0: orthographic), w: the
    // map's size
    depth: vec4<f32>,
    // x: the sun's tan θ (0 for a point light); y: the smoothie's width at the occluder
    //    (world units); z: depth bias (a fraction of the depth); w: normal offset (texels)
    shape: vec4<f32>,
    // x: falloff (0 linear, 1 disc); y: the projection's [1][1] (one texel's footprint); z: the
    // emitter's size for `emitter_above` (a sphere light's radius, the sine of the sun's
    // angular radius)
    falloff: vec4<f32>,
    // `debug=smoothies`: the corner rectangle the buffer is shown in (x, y, width, height)
    corner: vec4<f32>,
    // the light, homogeneous (w = 1 its centre, w = 0 the direction it travels)
    light_ws: vec4<f32>,
};


// The facet's own shadow (`facet.wgsl`): the share of the emitter above the facet's plane.
fn facet_clip(s: Surface) -> f32 {
    return facet_clip_at(s, view.camera_ws.xyz, sl.light_ws, sl.falloff.z);
}

@group(2) @binding(0) var<uniform> sl: SmoothieLight;
// The map: linear depth along the light's axis, as f32 bits (GL renders no R32Float).
@group(3) @binding(0) var map: texture_2d<u32>;
@group(3) @binding(1) var smoothie_buffer: texture_2d<f32>;

fn map_depth(t: vec2<i32>) -> f32 {
    return bitcast<f32>(textureLoad(map, t, 0).x);
}

struct DepthOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) depth: f32,
};

@vertex
fn vs_light_depth(v: SceneVertex) -> DepthOut {
    let p = vec4<f32>(v.position_ws, 1.0);
    return DepthOut(sl.view_proj * p, -(sl.view * p).z);
}

@fragment
fn fs_light_depth(in: DepthOut) -> @location(0) vec4<u32> {
    return vec4<u32>(bitcast<u32>(in.depth), 0u, 0u, 0u);
}

struct SmoothieOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) alpha: f32,
    // linear depth along the light's axis
    @location(1) depth: f32,
};

// xyz: world position; w: α.
@vertex
fn vs_smoothie(@location(0) v: vec4<f32>) -> SmoothieOut {
    var out: SmoothieOut;
    out.clip = sl.view_proj * vec4<f32>(v.xyz, 1.0);
    out.alpha = v.w;
    out.depth = -(sl.view * vec4<f32>(v.xyz, 1.0)).z;
    return out;
}

// r: α' (blended by min), g: the smoothie's depth over the far plane (min).
@fragment
fn fs_smoothie(in: SmoothieOut) -> @location(0) vec4<f32> {
    let r = map_depth(vec2<i32>(in.clip.xy));
    let b = in.depth;
    if r <= b {
        // Nothing behind the smoothie here (the occluder itself, or a nearer surface).
        discard;
    }
    var a: f32;
    if sl.shape.x > 0.0 {
        // The sun: the outer penumbra is tan θ (r − b) wide, the smoothie `width`.
        a = in.alpha * sl.shape.y / (sl.shape.x * (r - b));
    } else {
        a = in.alpha / (1.0 - b / r);
    }
    return vec4<f32>(clamp(a, 0.0, 1.0), b / sl.depth.y, 0.0, 1.0);
}

// `falloff=disc`: the visible part of a disc whose occluder's straight edge lies x radii from
// its centre, on the far side: the outer half of a penumbra, from 1/2 at the hard shadow's
// edge (x = 0) to 1 (x = 1).
fn disc_falloff(x: f32) -> f32 {
    let c = clamp(x, 0.0, 1.0);
    let covered = (acos(c) - c * sqrt(1.0 - c * c)) / 3.14159265358979;
    return 1.0 - covered;
}

@fragment
fn fs_visibility(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let s = load_surface(vec2<i32>(frag.xy));
    if !s.valid {
        return vec4<f32>(1.0);
    }
    let size = sl.depth.w;
    let z0 = -(sl.view * vec4<f32>(s.position_ws, 1.0)).z;
    // One texel's footprint at the point, for the normal offset.
    var texel = 2.0 / (size * sl.falloff.y);
    if sl.depth.z > 0.5 {
        texel = texel * z0;
    }
    let q = s.position_ws + s.normal_ws * (sl.shape.w * texel);
    let c = sl.view_proj * vec4<f32>(q, 1.0);
    let ndc = c.xyz / c.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    if any(uv < vec2<f32>(0.0)) || any(uv >= vec2<f32>(1.0)) || c.w <= 0.0 {
        return vec4<f32>(facet_clip(s), 1.0, 1.0, 1.0);
    }
    let z = -(sl.view * vec4<f32>(q, 1.0)).z;
    // The four texels around the point, their results blended bilinearly: the map's and the
    // buffer's staircases become ramps a texel wide.
    let tc = uv * size - 0.5;
    let base = vec2<i32>(floor(tc));
    let f = fract(tc);
    let v00 = texel_visibility(base, z);
    let v10 = texel_visibility(base + vec2<i32>(1, 0), z);
    let v01 = texel_visibility(base + vec2<i32>(0, 1), z);
    let v11 = texel_visibility(base + vec2<i32>(1, 1), z);
    let v = mix(mix(v00, v10, f.x), mix(v01, v11, f.x), f.y);
    return vec4<f32>(v * facet_clip(s), 1.0, 1.0, 1.0);
}

// One texel's answer for a receiver at depth z: behind the map's surface 0, behind a smoothie
// the falloff of its α', else 1.
fn texel_visibility(texel: vec2<i32>, z: f32) -> f32 {
    let t = clamp(texel, vec2<i32>(0), vec2<i32>(i32(sl.depth.w) - 1));
    let d = map_depth(t);
    if z > d * (1.0 + sl.shape.z) {
        return 0.0;
    }
    let sm = textureLoad(smoothie_buffer, t, 0);
    if sm.x < 1.0 && z > sm.y * sl.depth.y * (1.0 + sl.shape.z) {
        if sl.falloff.x > 0.5 {
            return disc_falloff(sm.x);
        }
        return sm.x;
    }
    return 1.0;
}

// `debug=smoothies`: the smoothie buffer's α' in a corner of the image (black 0 ... white 1,
// blue where no smoothie lies), over the lit image.
@fragment
fn fs_debug(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let uv = (frag.xy - sl.corner.xy) / sl.corner.zw;
    if any(uv < vec2<f32>(0.0)) || any(uv >= vec2<f32>(1.0)) {
        discard;
    }
    // A pixel of the tile covers many texels: the least α' of a 6 × 6 grid over them, so that
    // smoothies a few texels wide still show.
    let footprint = sl.depth.w / sl.corner.zw;
    var least = 1.0;
    for (var i = 0; i < 6; i++) {
        for (var j = 0; j < 6; j++) {
            let at = (frag.xy - sl.corner.xy + (vec2<f32>(f32(i), f32(j)) + 0.5) / 6.0 - 0.5) * footprint;
            let t = clamp(vec2<i32>(at), vec2<i32>(0), vec2<i32>(i32(sl.depth.w) - 1));
            least = min(least, textureLoad(smoothie_buffer, t, 0).x);
        }
    }
    if least >= 1.0 {
        return vec4<f32>(0.15, 0.25, 0.45, 1.0);
    }
    return vec4<f32>(vec3<f32>(least), 1.0);
}
