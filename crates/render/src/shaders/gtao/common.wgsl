// What GTAO's passes share: their uniform and the falloff.

struct Gtao {
    view: mat4x4<f32>,
    proj: mat4x4<f32>,
    // slices, steps per side, radius (world units), power
    shape: vec4<f32>,
    // falloff kind (0 step, 1 linear, 2 sqrt, 3 exp), its tau, MIP levels, the far distance
    // the depth debug view maps to black
    falloff: vec4<f32>,
    // x: the mip a prefilter pass writes; y: the falloff's form (0 rises, 1 horizon)
    stage: vec4<u32>,
};

// The scene's obscurance falloff rho(L): 0 at L = 0, 1 at and beyond the radius.
fn rho(g: Gtao, l: f32) -> f32 {
    let r = g.shape.z;
    if l >= r {
        return 1.0;
    }
    let kind = u32(g.falloff.x);
    if kind == 0u {
        return 0.0;
    }
    if kind == 2u {
        return sqrt(l / r);
    }
    if kind == 3u {
        return 1.0 - exp(-g.falloff.y * l);
    }
    return l / r;
}
