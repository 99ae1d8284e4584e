// Forward lighting: Lambert + Blinn-Phong per light, times the light's visibility from the
// active technique, plus the ambient term times the ambient layer. Light is additive.

// One layer per light, visibility in the red channel (cleared to 1 = lit); green, blue and
// alpha multiply the pixel's colour (1 = none): techniques' debug views tint through them.
// Layer `light_count` is the ambient layer (red: 1 = unoccluded), written by
// ambient-occlusion techniques.
@group(1) @binding(0) var visibility: texture_2d_array<f32>;

const SPECULAR: f32 = 0.25;
const SHININESS: f32 = 48.0;

fn spot_factor(l: Light, to_light: vec3<f32>) -> f32 {
    if light_kind(l) != LIGHT_SPOT {
        return 1.0;
    }
    let c = dot(-to_light, l.direction_ws.xyz);
    return smoothstep(l.direction_ws.w, l.radiance.w, c);
}

@fragment
fn fs_lighting(in: SceneVarying, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let n = facing_normal(in.normal_ws, front);
    let v = normalize(view.camera_ws.xyz - in.position_ws);
    let pixel = vec2<i32>(in.clip.xy);
    let ambient = textureLoad(visibility, pixel, i32(view.light_count), 0).r;
    var color = in.color * view.ambient * ambient;
    var tint = vec3<f32>(1.0);
    for (var i = 0u; i < view.light_count; i++) {
        let l = lights[i];
        let layer = textureLoad(visibility, pixel, i32(i), 0);
        tint *= layer.gba;
        let to_light = dir_to_light(l, in.position_ws);
        let n_dot_l = dot(n, to_light);
        if n_dot_l <= 0.0 {
            continue; // attached shadow
        }
        let vis = layer.r;
        let h = normalize(to_light + v);
        let spec = SPECULAR * pow(max(dot(n, h), 0.0), SHININESS);
        let radiance = l.radiance.rgb * spot_factor(l, to_light) * vis;
        color += radiance * (in.color * n_dot_l + vec3<f32>(spec));
    }
    return vec4<f32>(color * tint, 1.0);
}
