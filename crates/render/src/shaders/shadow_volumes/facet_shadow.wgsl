// The facet's own shadow, which volumes cannot give: a closed mesh casts from its faces turned
// away from the light, so a point on such a face lies on its volume's boundary, never inside.
// The truth's rule (`penumbra_reference::geometric`): where the facet under the pixel has the
// light on or below its plane, visibility is 0. Both passes read the G-buffer's triangle and
// the light of the volumes being counted (`ExtrudeParams.light`, homogeneous: w = 1 a point,
// w = 0 the direction the light travels).


// The first field of `ExtrudeParams` (`extrude.wgsl`): the rest of that uniform is unread.
struct VolumeLight {
    light: vec4<f32>,
};

@group(2) @binding(0) var<uniform> volume: VolumeLight;

// 0 where the facet under the pixel has the light on or below its plane, 1 elsewhere (and
// where there is no facet): `facet.wgsl`'s clip for a point light.
fn facet_lit(frag: vec4<f32>) -> f32 {
    let s = load_surface(vec2<i32>(frag.xy));
    return facet_clip_at(s, view.camera_ws.xyz, volume.light, 0.0);
}

// Visibility 0 on facets turned away from the light, whatever the stencil says.
@fragment
fn fs_facet_shadow(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    if facet_lit(frag) != 0.0 {
        discard;
    }
    return vec4<f32>(0.0, 1.0, 1.0, 1.0);
}

// Accumulating (`multipass` counting lit samples): stencil test `equal 0` passes where the
// point is in no volume, and one is added there unless its facet is turned away.
@fragment
fn fs_lit_count(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    if facet_lit(frag) == 0.0 {
        discard;
    }
    return vec4<f32>(1.0, 0.0, 0.0, 0.0);
}
