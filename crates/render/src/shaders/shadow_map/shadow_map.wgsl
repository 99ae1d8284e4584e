// Shadow mapping (Williams 1978): depth from the light, then per camera pixel a comparison
// of the pixel's light-space depth against the map.

struct ShadowLight {
    view_proj: mat4x4<f32>,
    // x: 1 for a perspective light frustum, 0 for orthographic; y: near; z: far;
    // w: constant bias in world units along the light's view axis
    params: vec4<f32>,
    // x: map size in texels; yzw unused
    extra: vec4<f32>,
};

// Group 2: the light (both passes). Group 3: its map (visibility pass only: the depth pass
// writes it).
@group(2) @binding(0) var<uniform> shadow_light: ShadowLight;
@group(3) @binding(0) var shadow_map: texture_depth_2d;
@group(3) @binding(1) var shadow_sampler: sampler_comparison;

// Depth pass: only the light's clip position.
@vertex
fn vs_depth(v: SceneVertex) -> @builtin(position) vec4<f32> {
    return shadow_light.view_proj * vec4<f32>(v.position_ws, 1.0);
}

// The light-space depth a point at view depth `d` (distance along the light's axis) stores,
// moved `bias` world units towards the light. For a perspective frustum (glam's
// perspective_rh, depth in [0, 1]) ndc_z = f (d - n) / (d (f - n)); for an orthographic one
// ndc_z = (d - n) / (f - n).
fn biased_depth(p_cs: vec4<f32>) -> f32 {
    let n = shadow_light.params.y;
    let f = shadow_light.params.z;
    let bias = shadow_light.params.w;
    if shadow_light.params.x > 0.5 {
        let d = max(p_cs.w - bias, n);
        return f * (d - n) / (d * (f - n));
    }
    return p_cs.z / p_cs.w - bias / (f - n);
}

@fragment
fn fs_visibility(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let s = load_surface(vec2<i32>(frag.xy));
    if !s.valid {
        return vec4<f32>(1.0);
    }
    let p_cs = shadow_light.view_proj * vec4<f32>(s.position_ws, 1.0);
    if p_cs.w <= 0.0 {
        return vec4<f32>(1.0); // behind a perspective light: outside its frustum
    }
    let ndc = p_cs.xyz / p_cs.w;
    if any(abs(ndc.xy) > vec2<f32>(1.0)) || ndc.z < 0.0 || ndc.z > 1.0 {
        return vec4<f32>(1.0); // outside the light's frustum: nothing there casts
    }
    // clip space y up, texture v down
    let uv = ndc.xy * vec2<f32>(0.5, -0.5) + vec2<f32>(0.5);
    let vis = textureSampleCompareLevel(shadow_map, shadow_sampler, uv, biased_depth(p_cs));
    return vec4<f32>(vis, 0.0, 0.0, 1.0);
}
