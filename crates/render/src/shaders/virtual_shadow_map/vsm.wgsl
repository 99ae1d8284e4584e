// Virtual shadow maps (Unreal 5's): per light a clipmap of virtual maps, 128 x 128 pages of
// 128² texels each, the texel doubling from level to level; only the pages visible pixels
// need hold a page of the physical pool (`atlas`), found through the page table. Light space
// is the light's view: for a sun, x and y in world units across it (orthographic); for a
// spot or point light, x / d and y / d (the image plane at unit distance, d the depth along
// its axis: perspective pages). The level of a pixel: the finest whose texel is not finer
// than the pixel's footprint there (`level_for`, as `pages.rs` computes it on the CPU).

const PAGE: f32 = 128.0;
const PAGES: i32 = 128;

struct Vsm {
    // world to the light's view (x, y across, -z along its axis)
    light_view: mat4x4<f32>,
    // x: level 0's texel (light-space units); y: levels; z: the angle one pixel spans;
    // w: pool pages per side
    clip: vec4<f32>,
    // x: near, y: far (depths along the axis); z: bias (texels); w: slope bias (texels x tan)
    depth: vec4<f32>,
    // x: taps (1: one comparison); y: kernel radius (texels); z: normal offset (texels);
    // w: the emitter's size for `facet_clip_at`
    kernel: vec4<f32>,
    // xyz: the light's position (w = 1), or the direction its light travels (w = 0)
    light_ws: vec4<f32>,
    // x: 1 for a perspective light; y: the debug view (0 none, 1 levels, 2 pages);
    // z: the level bias (added to log2 of the footprint)
    mode: vec4<f32>,
    // window origins in pages, two levels per entry (x, y, x, y)
    origins: array<vec4<i32>, 8>,
};

struct PageDraw {
    view_proj: mat4x4<f32>,
};

@group(2) @binding(0) var<uniform> vsm: Vsm;
@group(2) @binding(1) var<uniform> page: PageDraw;
@group(3) @binding(0) var atlas: texture_depth_2d;
@group(3) @binding(1) var atlas_cmp: sampler_comparison;
@group(3) @binding(2) var page_table: texture_2d<u32>;

// Drawing a page: the scene through the page's own projection, into its viewport.
@vertex
fn vs_page(v: SceneVertex) -> @builtin(position) vec4<f32> {
    return page.view_proj * vec4<f32>(v.position_ws, 1.0);
}

// A page cleared to the far depth before it is drawn (a full-viewport triangle at z = 1).
@vertex
fn vs_clear(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    var c = fullscreen_clip(i);
    c.z = 1.0;
    return c;
}

fn perspective() -> bool {
    return vsm.mode.x > 0.5;
}

fn origin(level: u32) -> vec2<i32> {
    let o = vsm.origins[level / 2u];
    return select(o.xy, o.zw, level % 2u == 1u);
}

fn texel_size(level: u32) -> f32 {
    return vsm.clip.x * f32(1u << level);
}

// The level for a footprint in light-space units (`Clipmap::level_for`).
fn level_for(footprint: f32) -> u32 {
    let l = floor(log2(footprint / vsm.clip.x) + vsm.mode.z);
    if !(l >= 0.0) {
        return 0u;
    }
    return min(u32(l), u32(vsm.clip.y) - 1u);
}

// A pixel's footprint at p in light-space units.
fn footprint(p: vec3<f32>) -> f32 {
    let f = distance(p, view.camera_ws.xyz) * vsm.clip.z;
    if perspective() {
        return f / max(-(vsm.light_view * vec4<f32>(p, 1.0)).z, 1e-6);
    }
    return f;
}

// The page table's entry for the page holding virtual texel t of `level` (0: none; the slot
// + 1 in the low bits, bit 31 set where the page was drawn this frame).
fn entry_at(level: u32, t: vec2<f32>) -> u32 {
    let w = vec2<i32>(floor(t / PAGE)) - origin(level);
    if any(w < vec2<i32>(0)) || any(w >= vec2<i32>(PAGES)) {
        return 0u;
    }
    return textureLoad(page_table, vec2<i32>(w.x, w.y + i32(level) * PAGES), 0).x;
}

// One comparison at virtual texel t: 1 lit, 0 shadowed, -1 where no page holds it. Rows run
// down from the page's top edge (its largest y), as the page's viewport has them.
fn tap(level: u32, t: vec2<f32>, ref_depth: f32) -> f32 {
    let e = entry_at(level, t) & 0x7fffffffu;
    if e == 0u {
        return -1.0;
    }
    let s = e - 1u;
    let n = u32(vsm.clip.w);
    let local = t - floor(t / PAGE) * PAGE;
    let texel = vec2<f32>(min(floor(local.x), PAGE - 1.0), PAGE - 1.0 - min(floor(local.y), PAGE - 1.0));
    let corner = vec2<f32>(f32(s % n), f32(s / n)) * PAGE;
    let uv = (corner + texel + 0.5) / (f32(n) * PAGE);
    return textureSampleCompareLevel(atlas, atlas_cmp, uv, ref_depth);
}

// The depth a point at depth d along the axis stores (orthographic or perspective_rh).
fn stored_depth(d: f32) -> f32 {
    let n = vsm.depth.x;
    let f = vsm.depth.y;
    if perspective() {
        let dd = max(d, n);
        return f * (dd - n) / (dd * (f - n));
    }
    return (d - n) / (f - n);
}

fn to_light(p: vec3<f32>) -> vec3<f32> {
    if vsm.light_ws.w > 0.5 {
        return normalize(vsm.light_ws.xyz - p);
    }
    return -vsm.light_ws.xyz;
}

// 16 points of a Poisson disk in the unit disk.
const DISK: array<vec2<f32>, 16> = array<vec2<f32>, 16>(
    vec2<f32>(-0.94201624, -0.39906216), vec2<f32>(0.94558609, -0.76890725),
    vec2<f32>(-0.094184101, -0.92938870), vec2<f32>(0.34495938, 0.29387760),
    vec2<f32>(-0.91588581, 0.45771432), vec2<f32>(-0.81544232, -0.87912464),
    vec2<f32>(-0.38277543, 0.27676845), vec2<f32>(0.97484398, 0.75648379),
    vec2<f32>(0.44323325, -0.97511554), vec2<f32>(0.53742981, -0.47373420),
    vec2<f32>(-0.26496911, -0.41893023), vec2<f32>(0.79197514, 0.19090188),
    vec2<f32>(-0.24188840, 0.99706507), vec2<f32>(-0.81409955, 0.91437590),
    vec2<f32>(0.19984126, 0.78641367), vec2<f32>(0.14383161, -0.14100790)
);

// The receiver's plane as the light sees it: how far its depth rises per light-space world
// unit across (x, y), from its normal in the light's view (0 where it faces away), capped at
// RECEIVER_MAX_SLOPE (near grazing the gradient explodes).
const RECEIVER_MAX_SLOPE: f32 = 4.0;

fn receiver_gradient(n_ws: vec3<f32>) -> vec2<f32> {
    let n = (vsm.light_view * vec4<f32>(n_ws, 0.0)).xyz;
    if n.z <= 1e-3 {
        return vec2<f32>(0.0);
    }
    let g = n.xy / n.z;
    let m = length(g);
    return select(g, g * (RECEIVER_MAX_SLOPE / m), m > RECEIVER_MAX_SLOPE);
}

// The visibility at level `level`, or -1 where a tap has no page there. Each tap compares
// against the receiver's own plane at the centre of the texel it reads (where the stored
// depth was rasterised), less the bias: a filter wider than a point, or a texel centre off
// the pixel's point, then does not shadow its own surface.
fn visibility_at(s: Surface, level: u32, pixel: vec2<f32>) -> f32 {
    let l = to_light(s.position_ws);
    let cos_t = clamp(dot(s.normal_ws, l), 0.0, 1.0);
    let sin_t = sqrt(max(1.0 - cos_t * cos_t, 0.0));
    let tan_t = min(sin_t / max(cos_t, 1e-3), 10.0);
    let texel = texel_size(level);
    let v0 = vsm.light_view * vec4<f32>(s.position_ws, 1.0);
    // light-space units to world units at the receiver
    let scale = select(1.0, max(-v0.z, 1e-6), perspective());
    let p = s.position_ws + s.normal_ws * (vsm.kernel.z * texel * scale * sin_t);
    let v = vsm.light_view * vec4<f32>(p, 1.0);
    let d = -v.z;
    let xy = select(v.xy, v.xy / max(d, 1e-6), perspective());
    let bias = (vsm.depth.z + vsm.depth.w * tan_t) * texel * scale;
    let grad = receiver_gradient(s.normal_ws);
    let t = xy / texel;
    let taps = u32(vsm.kernel.x);
    var rot = mat2x2<f32>(1.0, 0.0, 0.0, 1.0);
    if taps > 1u {
        let a = 6.2831853 * fract(52.9829189 * fract(dot(pixel, vec2<f32>(0.06711056, 0.00583715))));
        rot = mat2x2<f32>(cos(a), sin(a), -sin(a), cos(a));
    }
    var lit = 0.0;
    for (var i = 0u; i < taps; i++) {
        var o = vec2<f32>(0.0);
        if taps > 1u {
            o = rot * DISK[i % 16u] * vsm.kernel.y;
        }
        // the texel's centre, in world units across the light from the lookup point
        let delta = (floor(t + o) + 0.5 - t) * texel * scale;
        let rise = dot(grad, delta);
        let r = tap(level, t + o, stored_depth(d + rise - bias));
        if r < 0.0 {
            return -1.0;
        }
        lit += r;
    }
    return lit / f32(taps);
}

const LEVEL_TINTS: array<vec3<f32>, 8> = array<vec3<f32>, 8>(
    vec3<f32>(1.0, 0.55, 0.55), vec3<f32>(0.55, 1.0, 0.55), vec3<f32>(0.55, 0.65, 1.0),
    vec3<f32>(1.0, 1.0, 0.5), vec3<f32>(1.0, 0.55, 1.0), vec3<f32>(0.5, 1.0, 1.0),
    vec3<f32>(1.0, 0.8, 0.5), vec3<f32>(0.75, 0.75, 0.75)
);

// Each surface point at its level (the finest with a page, coarser where the pool had no room
// for it), times the facet's own shadow. Debug tints: the level (texel density), or the page's
// state (drawn this frame red, kept from an earlier frame green, none blue).
@fragment
fn fs_visibility(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let s = load_surface(vec2<i32>(frag.xy));
    if !s.valid {
        return vec4<f32>(1.0);
    }
    var level = level_for(footprint(s.position_ws));
    let levels = u32(vsm.clip.y);
    var v = -1.0;
    for (var k = 0u; k < 4u && level < levels; k++) {
        v = visibility_at(s, level, frag.xy);
        if v >= 0.0 {
            break;
        }
        level += 1u;
    }
    var tint = vec3<f32>(1.0);
    let debug = u32(vsm.mode.y + 0.5);
    if v < 0.0 {
        v = 1.0;
        level = min(level, levels - 1u);
        if debug == 2u {
            tint = vec3<f32>(0.5, 0.6, 1.0);
        }
    } else if debug == 2u {
        let vp = vsm.light_view * vec4<f32>(s.position_ws, 1.0);
        let xy = select(vp.xy, vp.xy / max(-vp.z, 1e-6), perspective());
        let drawn = (entry_at(level, xy / texel_size(level)) & 0x80000000u) != 0u;
        tint = select(vec3<f32>(0.6, 1.0, 0.6), vec3<f32>(1.0, 0.5, 0.5), drawn);
    }
    if debug == 1u {
        tint = LEVEL_TINTS[level % 8u];
    }
    v *= facet_clip_at(s, view.camera_ws.xyz, vsm.light_ws, vsm.kernel.w);
    return vec4<f32>(v, tint);
}
