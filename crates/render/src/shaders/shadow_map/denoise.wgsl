// pcss's `denoise`: a small edge-aware blur of one light's visibility, against the noise of
// the per-pixel rotated taps. Over (2r + 1)² pixels, a neighbour counts if it is the same
// object, by its world distance (a Gaussian of `sigma`, a fixed fraction of the scene's size:
// neighbours in screen space can be metres apart on a far receiver, where visibility changes
// from pixel to pixel) and by how much it faces the same way (the normals' cosine to the
// 8th): penumbrae are smoothed along a surface, not across a silhouette or a crease.

struct Denoise {
    radius: i32,
    sigma: f32,
    _pad1: u32,
    _pad2: u32,
};

@group(2) @binding(0) var<uniform> denoise: Denoise;
@group(2) @binding(1) var noisy: texture_2d<f32>;

@fragment
fn fs_denoise(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let c = vec2<i32>(frag.xy);
    let centre = textureLoad(noisy, c, 0);
    let s = load_surface(c);
    if !s.valid {
        return centre;
    }
    let dims = vec2<i32>(textureDimensions(noisy));
    let r = denoise.radius;
    var sum = 0.0;
    var total = 0.0;
    for (var dy = -r; dy <= r; dy++) {
        for (var dx = -r; dx <= r; dx++) {
            let q = clamp(c + vec2<i32>(dx, dy), vec2<i32>(0), dims - 1);
            let t = load_surface(q);
            if !t.valid || t.object_id != s.object_id {
                continue;
            }
            let d = length(t.position_ws - s.position_ws) / denoise.sigma;
            let facing = max(dot(s.normal_ws, t.normal_ws), 0.0);
            let f2 = facing * facing;
            let f4 = f2 * f2;
            let w = exp(-d * d) * f4 * f4;
            sum += w * textureLoad(noisy, q, 0).r;
            total += w;
        }
    }
    // The centre always counts (weight 1): total > 0.
    return vec4<f32>(sum / max(total, 1e-9), centre.gba);
}
