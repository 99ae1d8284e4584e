//! Light frusta fitted to the scene (CPU maths, unit-tested without a GPU).

use glam::{Mat4, Vec3};
use penumbra_scene::{Aabb, Light, LightKind};

/// The largest half-angle a single perspective light frustum is given. A point light inside
/// the scene needs more (six faces: `cube-shadow-map`); one frustum covers an 80° cone around
/// the axis towards the scene's centre and treats everything outside it as lit.
pub const MAX_HALF_ANGLE_DEG: f32 = 80.0;

#[derive(Clone, Copy, Debug)]
pub struct LightFrustum {
    pub view: Mat4,
    pub proj: Mat4,
    pub perspective: bool,
    /// Distances along the light's view axis (world units).
    pub near: f32,
    pub far: f32,
}

impl LightFrustum {
    pub fn view_proj(&self) -> Mat4 {
        self.proj * self.view
    }
}

fn up_for(axis: Vec3) -> Vec3 {
    if axis.cross(Vec3::Y).length_squared() < 1e-6 {
        Vec3::Z
    } else {
        Vec3::Y
    }
}

/// A frustum that sees all of `bounds` from the light: orthographic for a directional light,
/// perspective (square, apex at the light) for point and spot lights.
pub fn fit_light_frustum(light: &Light, bounds: &Aabb) -> LightFrustum {
    let c = bounds.center();
    let r = (bounds.extent().length() * 0.5).max(1e-3);
    let corners = bounds.corners();
    match light.kind {
        LightKind::Directional => {
            let dir = light.direction_ws;
            let eye = c - dir * (2.0 * r);
            let view = Mat4::look_at_rh(eye, c, up_for(dir));
            let ls = Aabb::from_points(corners.map(|p| view.transform_point3(p)));
            let m = r * 0.01;
            // view space looks down -z: depth d = -z
            let near = (-ls.max.z - m).max(1e-3);
            let far = -ls.min.z + m;
            let proj = Mat4::orthographic_rh(
                ls.min.x - m,
                ls.max.x + m,
                ls.min.y - m,
                ls.max.y + m,
                near,
                far,
            );
            LightFrustum {
                view,
                proj,
                perspective: false,
                near,
                far,
            }
        }
        LightKind::Point | LightKind::Spot => {
            let p = light.position_ws;
            let (axis, half) = if light.kind == LightKind::Spot {
                (light.direction_ws, light.cone_angle_deg + 1.0)
            } else {
                let to_c = c - p;
                let axis = if to_c.length() > r * 1e-3 {
                    to_c.normalize()
                } else {
                    Vec3::NEG_Y
                };
                let half = corners
                    .iter()
                    .map(|q| {
                        let d = (*q - p).normalize_or(axis);
                        d.dot(axis).clamp(-1.0, 1.0).acos().to_degrees()
                    })
                    .fold(0.0f32, f32::max);
                (axis, half + 0.5)
            };
            let half = half.min(MAX_HALF_ANGLE_DEG);
            let far = corners.iter().map(|q| q.distance(p)).fold(0.0f32, f32::max) * 1.01 + 1e-3;
            // Nothing in the box is nearer along the axis than its nearest corner, nor (inside
            // the cone) than the box's distance times cos(half-angle).
            let closest = p.clamp(bounds.min, bounds.max).distance(p);
            let min_axial = corners
                .iter()
                .map(|q| (*q - p).dot(axis))
                .fold(f32::MAX, f32::min);
            let near = (min_axial.max(closest * half.to_radians().cos()) * 0.99).max(far * 1e-4);
            let view = Mat4::look_at_rh(p, p + axis, up_for(axis));
            let proj = Mat4::perspective_rh((2.0 * half).to_radians(), 1.0, near, far);
            LightFrustum {
                view,
                proj,
                perspective: true,
                near,
                far,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn light(kind: LightKind, pos: Vec3, dir: Vec3) -> Light {
        Light {
            kind,
            position_ws: pos,
            direction_ws: dir.normalize(),
            radius: 0.0,
            angular_radius_deg: 0.0,
            cone_angle_deg: 30.0,
            intensity: 1.0,
            color: Vec3::ONE,
        }
    }

    fn inside(f: &LightFrustum, p: Vec3) -> bool {
        let c = f.view_proj() * p.extend(1.0);
        let n = c.truncate() / c.w;
        c.w > 0.0
            && n.x.abs() <= 1.0 + 1e-4
            && n.y.abs() <= 1.0 + 1e-4
            && (-1e-4..=1.0 + 1e-4).contains(&n.z)
    }

    #[test]
    fn fitted_frusta_contain_the_whole_scene() {
        let b = Aabb {
            min: Vec3::new(-5.0, 0.0, -5.0),
            max: Vec3::new(5.0, 2.0, 5.0),
        };
        let lights = [
            light(
                LightKind::Directional,
                Vec3::ZERO,
                Vec3::new(-0.5, -1.0, -0.3),
            ),
            light(LightKind::Directional, Vec3::ZERO, Vec3::NEG_Y),
            light(LightKind::Point, Vec3::new(2.0, 6.0, 1.5), Vec3::NEG_Y),
            light(LightKind::Point, Vec3::new(0.0, 20.0, 0.0), Vec3::NEG_Y),
        ];
        for l in &lights {
            let f = fit_light_frustum(l, &b);
            for c in b.corners() {
                assert!(inside(&f, c), "{:?}: corner {c} outside", l.kind);
            }
            assert!(inside(&f, b.center()));
        }
    }

    #[test]
    fn a_point_light_inside_the_scene_looks_towards_its_centre_with_a_capped_cone() {
        let b = Aabb {
            min: Vec3::new(-4.0, 0.0, -4.0),
            max: Vec3::new(4.0, 3.0, 4.0),
        };
        let f = fit_light_frustum(
            &light(LightKind::Point, Vec3::new(0.0, 2.5, 0.0), Vec3::NEG_Y),
            &b,
        );
        // Straight below the light: inside. The ceiling corner above it: outside (lit).
        assert!(inside(&f, Vec3::new(0.0, 0.0, 0.0)));
        assert!(inside(&f, Vec3::new(3.9, 0.0, 3.9)));
        assert!(!inside(&f, Vec3::new(3.9, 3.0, 3.9)));
    }
}
