//! A light's single frustum fitted to what casts (`frustum = casters`, the map family's
//! default): a point or spot light's map is the smallest cone around the casters' boxes, a
//! sun's the casters' rectangle; the depth range reaches every receiver of the scene. Texels
//! are spent where shadows can start, not on a ground plane that shadows nothing.

use glam::Vec3;
use penumbra_scene::{Aabb, Light, LightKind};

use super::{
    LightFrustum, MAX_HALF_ANGLE_DEG, casters, cone_frustum, far_to_reach, fit_light_frustum,
    fit_to_casters,
};

/// Bădoiu–Clarkson steps: the centre is within (1 + 1/√n) of the smallest ball's radius.
const CONE_STEPS: usize = 400;

/// The smallest cone with its apex at `apex` that holds every one of `points`: its axis and
/// half-angle (radians). None where a point is the apex, or they need 90° or more.
///
/// The cone's axis is the direction of the centre of the smallest ball around the points'
/// unit directions (for a centre t·u, the ball's squared radius 1 + t² − 2t·min(d·u) is least
/// at t = min(d·u), where it is 1 − min(d·u)²: the best u is the cone's axis). That centre
/// comes from Bădoiu and Clarkson's core-set iteration, a step towards the farthest direction
/// of 1/(i + 1) each time; the half-angle is then measured exactly around it, so the cone holds
/// every point whatever the iteration's residue.
pub fn enclosing_cone(apex: Vec3, points: &[Vec3]) -> Option<(Vec3, f32)> {
    let dirs: Vec<Vec3> = points
        .iter()
        .map(|q| (*q - apex).try_normalize())
        .collect::<Option<_>>()?;
    let mut c = *dirs.first()?;
    for i in 1..=CONE_STEPS {
        let far = dirs
            .iter()
            .copied()
            .max_by(|a, b| a.distance_squared(c).total_cmp(&b.distance_squared(c)))?;
        c += (far - c) / (i as f32 + 1.0);
    }
    let axis = c.try_normalize()?;
    let min_cos = dirs.iter().map(|d| d.dot(axis)).fold(1.0f32, f32::min);
    (min_cos > 1e-3).then(|| (axis, min_cos.clamp(-1.0, 1.0).acos()))
}

/// One frustum for `light` fitted to the objects that can cast (of `objects`, each one's world
/// box, chosen by [`casters`]), reaching every point of `bounds`. A point or spot light gets
/// the smallest cone around the casters' boxes (a spot's own cone where that is narrower; at
/// most [`MAX_HALF_ANGLE_DEG`]), a sun the casters' rectangle. The whole scene's box
/// ([`fit_light_frustum`]) where nothing casts, or a light sits inside a caster's box.
pub fn fit_to_caster_boxes(light: &Light, objects: &[Aabb], bounds: &Aabb) -> LightFrustum {
    let boxes: Vec<Aabb> = casters(light, objects)
        .into_iter()
        .map(|i| objects[i])
        .collect();
    if boxes.is_empty() {
        return fit_light_frustum(light, bounds);
    }
    if light.kind == LightKind::Directional {
        let union = Aabb::from_points(boxes.iter().flat_map(|b| b.corners()));
        return fit_to_casters(light, &union, bounds);
    }
    let p = light.position_ws;
    let corners: Vec<Vec3> = boxes.iter().flat_map(|b| b.corners()).collect();
    let cone = (!boxes.iter().any(|b| b.contains(p)))
        .then(|| enclosing_cone(p, &corners))
        .flatten();
    let Some((mut axis, half)) = cone else {
        return fit_light_frustum(light, bounds);
    };
    let mut half_deg = half.to_degrees() + 0.5;
    if light.kind == LightKind::Spot && light.cone_angle_deg + 1.0 < half_deg {
        axis = light.direction_ws;
        half_deg = light.cone_angle_deg + 1.0;
    }
    let closest = boxes
        .iter()
        .map(|b| p.clamp(b.min, b.max).distance(p))
        .fold(f32::MAX, f32::min);
    let far = far_to_reach(p, bounds);
    cone_frustum(
        p,
        axis,
        half_deg.min(MAX_HALF_ANGLE_DEG),
        &corners,
        closest,
        far,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point_light(p: Vec3) -> Light {
        Light {
            kind: LightKind::Point,
            position_ws: p,
            direction_ws: Vec3::NEG_Y,
            radius: 0.0,
            angular_radius_deg: 0.0,
            cone_angle_deg: 30.0,
            intensity: 1.0,
            color: Vec3::ONE,
        }
    }

    /// Closed form: points on a circle of angular radius 20° around a tilted axis (and the
    /// axis itself) give that axis and 20°, within the iteration's residue.
    #[test]
    fn the_cone_around_a_circle_is_the_circle() {
        let axis = Vec3::new(0.3, -1.0, 0.2).normalize();
        let (t1, t2) = axis.any_orthonormal_pair();
        let r = 20f32.to_radians();
        let apex = Vec3::new(1.0, 4.0, -2.0);
        let mut pts: Vec<Vec3> = (0..12)
            .map(|k| {
                let a = k as f32 * std::f32::consts::TAU / 12.0;
                let d = axis * r.cos() + (t1 * a.cos() + t2 * a.sin()) * r.sin();
                apex + d * (2.0 + k as f32 * 0.3)
            })
            .collect();
        pts.push(apex + axis * 3.0);
        let (a, half) = enclosing_cone(apex, &pts).expect("a cone");
        assert!(a.angle_between(axis).to_degrees() < 0.5, "axis {a}");
        assert!(
            (half.to_degrees() - 20.0).abs() < 0.5,
            "half {}",
            half.to_degrees()
        );
        // Every point is inside, exactly.
        for q in &pts {
            assert!((*q - apex).normalize().dot(a) >= half.cos() - 1e-6);
        }
        // A point at the apex, or directions that need a hemisphere, give no cone.
        assert!(enclosing_cone(apex, &[apex, apex + Vec3::X]).is_none());
        assert!(enclosing_cone(apex, &[apex + Vec3::X, apex - Vec3::X]).is_none());
    }

    /// A small box on a wide ground under a point light: the fitted cone holds the box and is
    /// far narrower than the scene's (which the ground's corners push to the 80° cap), so its
    /// texels are finer; the depth range still reaches the ground's farthest corner.
    #[test]
    fn a_point_light_map_fits_the_casters_not_the_ground() {
        let ground = Aabb {
            min: Vec3::new(-20.0, 0.0, -20.0),
            max: Vec3::new(20.0, 0.0, 20.0),
        };
        let cube = Aabb {
            min: Vec3::new(0.5, 0.0, -0.5),
            max: Vec3::new(1.5, 1.0, 0.5),
        };
        let bounds = Aabb::from_points(ground.corners().into_iter().chain(cube.corners()));
        let light = point_light(Vec3::new(0.0, 4.0, 0.0));
        let fitted = fit_to_caster_boxes(&light, &[ground, cube], &bounds);
        let whole = fit_light_frustum(&light, &bounds);
        let tan_half = |f: &LightFrustum| 1.0 / f.proj.y_axis.y;
        assert!(tan_half(&fitted) < 0.25 * tan_half(&whole));
        for q in cube.corners() {
            let c = fitted.view_proj() * q.extend(1.0);
            let n = c.truncate() / c.w;
            assert!(
                n.x.abs() <= 1.0 && n.y.abs() <= 1.0 && (0.0..=1.0).contains(&n.z),
                "{q}: {n}"
            );
        }
        let far_corner = ground.corners()[0];
        assert!(fitted.far >= far_corner.distance(light.position_ws));
        // Inside a caster's box the light sees it all around: the scene's fit.
        let inside = point_light(Vec3::new(1.0, 0.5, 0.0));
        let f = fit_to_caster_boxes(&inside, &[ground, cube], &bounds);
        assert_eq!(f.proj, fit_light_frustum(&inside, &bounds).proj);
    }
}
