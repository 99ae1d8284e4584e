//! Light sampling: one ray to the emitter's centre (hard), or stratified directions uniform in
//! solid angle over the cone the emitter subtends (area: a sphere for point and spot lights,
//! a disc of angular radius θ for the sun), from a point on a facet ([`crate::geometric`]).

use glam::Vec3;
use penumbra_scene::{Light, LightKind};

use crate::aggregate::Rays;
use crate::geometric::{above, offset_origin};
use crate::sampling::{Rng, stratified};

/// Does the light have an extent (a radius, or an angular radius)?
pub fn has_extent(light: &Light) -> bool {
    match light.kind {
        LightKind::Directional => light.angular_radius_deg > 0.0,
        _ => light.radius > 0.0,
    }
}

/// The hard shadow ray of a point `p` on a facet with normal `n` (its seen side):
/// `Ok((origin, direction, length))` (`far` for a directional light), or `Err(v)` where no ray
/// is needed: 0 where the light's centre lies on or below the facet's plane (the facet's own
/// shadow), 1 where `p` is the centre itself.
pub fn hard_ray(light: &Light, p: Vec3, n: Vec3, far: f32) -> Result<(Vec3, Vec3, f32), f32> {
    if light.kind != LightKind::Directional && light.position_ws == p {
        return Err(1.0);
    }
    if !above(n, light.dir_to_light(p)) {
        return Err(0.0);
    }
    let o = offset_origin(p, n);
    match light.kind {
        LightKind::Directional => Ok((o, -light.direction_ws, far)),
        _ => {
            let d = light.position_ws - o;
            let len = d.length();
            if len > 0.0 {
                Ok((o, d / len, len))
            } else {
                Err(1.0)
            }
        }
    }
}

/// One ray from `p` (on a facet with normal `n`) to the light's centre: 1 lit, 0 shadowed.
pub fn hard_from(rays: &mut Rays, light: &Light, p: Vec3, n: Vec3) -> f32 {
    match hard_ray(light, p, n, rays.tracer.far) {
        Ok((o, dir, tmax)) => {
            if rays.occluded(o, dir, tmax) {
                0.0
            } else {
                1.0
            }
        }
        Err(v) => v,
    }
}

/// The fraction of the emitter, by solid angle, that `p` (on a facet with normal `n`) sees,
/// from `samples` stratified directions within the cone the emitter subtends; a direction on
/// or below the facet's plane is blocked by the facet. Emitters without extent (or one
/// sample) give the hard visibility.
pub fn area_from(rays: &mut Rays, light: &Light, p: Vec3, n: Vec3, samples: u32, seed: u64) -> f32 {
    let (axis, sin_max, sphere) = match light.kind {
        LightKind::Directional => {
            let a = light.angular_radius_deg.to_radians();
            (-light.direction_ws, a.sin(), None)
        }
        _ => {
            let d = light.position_ws - p;
            let dist = d.length();
            if light.radius <= 0.0 || dist <= light.radius {
                return hard_from(rays, light, p, n);
            }
            (
                d / dist,
                light.radius / dist,
                Some((light.position_ws, light.radius)),
            )
        }
    };
    if sin_max <= 0.0 || samples <= 1 {
        return hard_from(rays, light, p, n);
    }
    let o = offset_origin(p, n);
    let cos_max = (1.0 - sin_max * sin_max).max(0.0).sqrt();
    let (t, b) = axis.any_orthonormal_pair();
    let mut rng = Rng::new(seed);
    let mut lit = 0u32;
    for i in 0..samples {
        let (u, v) = stratified(i, samples, &mut rng);
        // Uniform in solid angle over the cone: cos θ uniform in [cos_max, 1].
        let cos_t = 1.0 - u * (1.0 - cos_max);
        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
        let phi = std::f32::consts::TAU * v;
        let dir = (t * (sin_t * phi.cos()) + b * (sin_t * phi.sin()) + axis * cos_t).normalize();
        if !above(n, dir) {
            continue;
        }
        let tmax = match sphere {
            Some((c, r)) => ray_sphere_near(o, dir, c, r).unwrap_or_else(|| (c - o).dot(dir)),
            None => rays.tracer.far,
        };
        if !rays.occluded(o, dir, tmax) {
            lit += 1;
        }
    }
    lit as f32 / samples as f32
}

fn ray_sphere_near(o: Vec3, d: Vec3, c: Vec3, r: f32) -> Option<f32> {
    let oc = o - c;
    let b = oc.dot(d);
    let cc = oc.length_squared() - r * r;
    let disc = b * b - cc;
    if disc < 0.0 {
        return None;
    }
    let t = -b - disc.sqrt();
    (t > 0.0).then_some(t)
}
