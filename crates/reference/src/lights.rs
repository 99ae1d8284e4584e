//! Light sampling: one ray to the emitter's centre (hard), or stratified directions uniform in
//! solid angle over the cone the emitter subtends (area: a sphere for point and spot lights,
//! a disc of angular radius θ for the sun), from a point on a facet ([`crate::geometric`]).

use glam::Vec3;
use penumbra_scene::{Light, LightKind};

use crate::aggregate::Rays;
use crate::geometric::{above, offset_origin};
use crate::sampling::{Cone, Rng, stratified};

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
    let Some(mut cone) = EmitterCone::new(light, p, n, samples, seed) else {
        return hard_from(rays, light, p, n);
    };
    let mut lit = 0u32;
    for i in 0..samples {
        if let Some((dir, tmax)) = cone.sample(i, samples, rays.tracer.far)
            && !rays.occluded(cone.origin, dir, tmax)
        {
            lit += 1;
        }
    }
    lit as f32 / samples as f32
}

/// The cone an emitter subtends from one surface point, and that point's stratified samples
/// over it (uniform in solid angle): what [`area_from`] and the area estimator's packets
/// ([`crate::Area`]) both draw, in the same order from the same generator.
pub struct EmitterCone {
    /// Where the rays start (the point's offset origin).
    pub origin: Vec3,
    n: Vec3,
    cone: Cone,
    /// A sphere light's centre and radius (rays end on its near side); None for the sun.
    sphere: Option<(Vec3, f32)>,
    rng: Rng,
}

impl EmitterCone {
    /// The cone of `light` from `p` (facet normal `n`) for `samples` samples seeded with
    /// `seed`; None where the hard visibility answers instead (no extent, one sample, or the
    /// point inside a sphere light).
    pub fn new(light: &Light, p: Vec3, n: Vec3, samples: u32, seed: u64) -> Option<EmitterCone> {
        let (cone, sphere) = match light.kind {
            LightKind::Directional => (Cone::of_sun(light), None),
            _ => (
                Cone::of_sphere(light, p)?,
                Some((light.position_ws, light.radius)),
            ),
        };
        if cone.sin_max <= 0.0 || samples <= 1 {
            return None;
        }
        Some(EmitterCone {
            origin: offset_origin(p, n),
            n,
            cone,
            sphere,
            rng: Rng::new(seed),
        })
    }

    /// Sample `i` of `samples` (call in order, from 0): the ray's direction and length, or
    /// None where the direction is on or below the facet's plane (blocked by the facet).
    pub fn sample(&mut self, i: u32, samples: u32, far: f32) -> Option<(Vec3, f32)> {
        let dir = self.cone.direction(stratified(i, samples, &mut self.rng));
        if !above(self.n, dir) {
            return None;
        }
        let o = self.origin;
        let tmax = match self.sphere {
            Some((c, r)) => ray_sphere_near(o, dir, c, r).unwrap_or_else(|| (c - o).dot(dir)),
            None => far,
        };
        Some((dir, tmax))
    }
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
