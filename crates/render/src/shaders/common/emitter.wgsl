// The emitter's samples, as the reference draws them (`penumbra_reference::sampling`, line
// for line; a GPU test holds the two equal): the stratified pattern from two jitters, the
// frame about an axis (glam's `any_orthonormal_pair`, Duff et al. 2017, the sign of -0.0
// included), and directions uniform in solid angle over a cone.

// Sample i of n in the unit square from the jitters j (u's first): a jittered k × k grid
// when n = k², else n strata along u with v free (`stratified_with`).
fn stratified_with(i: u32, n: u32, j: vec2<f32>) -> vec2<f32> {
    let k = u32(round(sqrt(f32(n))));
    if k * k == n {
        return vec2<f32>((f32(i % k) + j.x) / f32(k), (f32(i / k) + j.y) / f32(k));
    }
    return vec2<f32>((f32(i) + j.x) / f32(n), j.y);
}

// Tangent, bitangent and `n` as the columns (`Vec3::any_orthonormal_pair`).
fn orthonormal(n: vec3<f32>) -> mat3x3<f32> {
    let s = select(1.0, -1.0, (bitcast<u32>(n.z) & 0x80000000u) != 0u);
    let a = -1.0 / (s + n.z);
    let b = n.x * n.y * a;
    let t = vec3<f32>(1.0 + s * n.x * n.x * a, s * b, -s * n.x);
    let bt = vec3<f32>(b, s + n.y * n.y * a, -n.y);
    return mat3x3<f32>(t, bt, n);
}

// cos of a cone's half-angle from its sine (`Cone::new`).
fn cone_cos_max(sin_max: f32) -> f32 {
    return sqrt(max(1.0 - sin_max * sin_max, 0.0));
}

// The direction of uv in the cone about the last column of `frame` (`Cone::direction`):
// cos θ uniform in [cos_max, 1], φ = 2π v.
fn cone_direction(frame: mat3x3<f32>, cos_max: f32, uv: vec2<f32>) -> vec3<f32> {
    let cos_t = 1.0 - uv.x * (1.0 - cos_max);
    let sin_t = sqrt(max(1.0 - cos_t * cos_t, 0.0));
    let phi = 6.28318530717959 * uv.y;
    return normalize(frame * vec3<f32>(sin_t * cos(phi), sin_t * sin(phi), cos_t));
}
