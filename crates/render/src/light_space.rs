//! Light frusta fitted to the scene (CPU maths, unit-tested without a GPU).

use glam::{Mat4, Vec3};
use penumbra_scene::{Aabb, Light, LightKind};

mod cone;
pub use cone::{enclosing_cone, fit_to_caster_boxes};

/// The largest half-angle a single perspective light frustum is given. A point light inside
/// the scene needs more (six faces: `cube-shadow-map`); one frustum covers an 80° cone around
/// the axis towards the scene's centre and treats everything outside it as lit.
pub const MAX_HALF_ANGLE_DEG: f32 = 80.0;

/// What one shadow map of a light sees: the light's view and its projection, orthographic for
/// a directional light, square perspective with its apex at the light otherwise.
#[derive(Clone, Copy, Debug)]
pub struct LightFrustum {
    /// World to light space (right-handed, looking down −z).
    pub view: Mat4,
    /// Light to clip space, WebGPU's [0, 1] depth.
    pub proj: Mat4,
    /// `proj` is perspective (point and spot lights), not orthographic (directional lights).
    pub perspective: bool,
    /// The near plane's distance along the light's view axis (world units).
    pub near: f32,
    /// The far plane's distance along the same axis (world units).
    pub far: f32,
}

impl LightFrustum {
    /// World to the light's clip space: `proj * view`.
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
            let closest = p.clamp(bounds.min, bounds.max).distance(p);
            let far = far_to_reach(p, bounds);
            let half = half.min(MAX_HALF_ANGLE_DEG);
            cone_frustum(p, axis, half, &corners, closest, far)
        }
    }
}

/// The far plane of a perspective map at `p` that reaches every point of `bounds`: 1 % past
/// its farthest corner.
pub(crate) fn far_to_reach(p: Vec3, bounds: &Aabb) -> f32 {
    bounds
        .corners()
        .iter()
        .map(|q| q.distance(p))
        .fold(0.0f32, f32::max)
        * 1.01
        + 1e-3
}

/// The square perspective frustum from `p` along `axis`, `half_deg` degrees either side, out
/// to `far`, its near plane as far out as what it must hold allows: nothing of the boxes whose
/// `corners` are given is nearer along the axis than their nearest corner, nor (inside the
/// cone) than `closest` (the nearest box's distance) times cos(half-angle).
fn cone_frustum(
    p: Vec3,
    axis: Vec3,
    half_deg: f32,
    corners: &[Vec3],
    closest: f32,
    far: f32,
) -> LightFrustum {
    let min_axial = corners
        .iter()
        .map(|q| (*q - p).dot(axis))
        .fold(f32::MAX, f32::min);
    let near = (min_axial.max(closest * half_deg.to_radians().cos()) * 0.99).max(far * 1e-4);
    LightFrustum {
        view: Mat4::look_at_rh(p, p + axis, up_for(axis)),
        proj: Mat4::perspective_rh((2.0 * half_deg).to_radians(), 1.0, near, far),
        perspective: true,
        near,
        far,
    }
}

/// The objects that can cast a shadow on another: all but a flat one (a ground plane) that
/// every other object stands on the light's side of, which can hide nothing from the light.
/// `bounds`: each object's world box.
pub fn casters(light: &Light, bounds: &[Aabb]) -> Vec<usize> {
    let diagonal = Aabb::from_points(bounds.iter().flat_map(|b| b.corners()))
        .extent()
        .length()
        .max(1e-6);
    let towards_light = |p: Vec3| match light.kind {
        LightKind::Directional => -light.direction_ws,
        _ => light.position_ws - p,
    };
    (0..bounds.len())
        .filter(|&i| {
            let b = &bounds[i];
            let e = b.extent();
            let Some(axis) = (0..3).find(|&k| e[k] <= 1e-4 * diagonal) else {
                return true;
            };
            let plane = b.center()[axis];
            let side = towards_light(b.center())[axis].signum();
            // Casts unless every other object lies wholly on the light's side of its plane.
            !(0..bounds.len()).filter(|&j| j != i).all(|j| {
                let o = &bounds[j];
                let (lo, hi) = (o.min[axis] - plane, o.max[axis] - plane);
                side != 0.0 && lo * side >= -1e-4 * diagonal && hi * side >= -1e-4 * diagonal
            })
        })
        .collect()
}

/// [`fit_light_frustum`] aimed at the casters only (`casters`: their union box), reaching as
/// far as the whole scene (`bounds`): a point outside it is lit, since nothing that can
/// shadow it lies between it and the light. Fewer, smaller texels are wasted on a ground plane
/// that casts nothing.
pub fn fit_to_casters(light: &Light, casters: &Aabb, bounds: &Aabb) -> LightFrustum {
    if casters.is_empty() {
        return fit_light_frustum(light, bounds);
    }
    let mut f = fit_light_frustum(light, casters);
    let whole = fit_light_frustum(light, bounds);
    if f.perspective {
        let half = (1.0 / f.proj.y_axis.y).atan();
        f.far = whole.far;
        f.near = f.near.min(whole.near.max(f.far * 1e-4));
        f.proj = Mat4::perspective_rh(2.0 * half, 1.0, f.near, f.far);
    } else {
        // Same axis and rectangle; the depths of the whole scene, the eye moved back along
        // the axis until all of it lies in front.
        let m = 0.01 * bounds.extent().length().max(1e-3);
        let ls = Aabb::from_points(bounds.corners().map(|p| f.view.transform_point3(p)));
        let shift = (1e-3 + m + ls.max.z).max(0.0);
        f.view = Mat4::from_translation(Vec3::new(0.0, 0.0, -shift)) * f.view;
        let (near, far) = (-ls.max.z + shift - m, -ls.min.z + shift + m);
        let x = f.proj.x_axis.x;
        let y = f.proj.y_axis.y;
        let (cx, cy) = (-f.proj.w_axis.x / x, -f.proj.w_axis.y / y);
        let (hx, hy) = (1.0 / x, 1.0 / y);
        f.proj = Mat4::orthographic_rh(cx - hx, cx + hx, cy - hy, cy + hy, near, far);
        f.near = near;
        f.far = far;
    }
    f
}

/// The far view depth of each of `count` cascades over [near, far]: the practical split
/// scheme (Zhang et al. 2006), λ between uniform (0) and logarithmic (1).
pub fn cascade_splits(near: f32, far: f32, count: u32, lambda: f32) -> Vec<f32> {
    (1..=count)
        .map(|i| {
            let t = i as f32 / count as f32;
            let log = near * (far / near).powf(t);
            let uni = near + (far - near) * t;
            lambda * log + (1.0 - lambda) * uni
        })
        .collect()
}

/// `x` rounded up to a multiple of 1/16 of its power of two: a value that stays put under
/// small changes of `x` (float noise, a camera step).
pub fn quantize_up(x: f32) -> f32 {
    if x <= 0.0 || !x.is_finite() {
        return x;
    }
    let step = 2f32.powi(x.log2().floor() as i32 - 4);
    (x / step).ceil() * step
}

/// One cascade's orthographic map.
#[derive(Clone, Copy, Debug)]
pub struct Cascade {
    /// World to the cascade's clip space: its orthographic projection times the light's fixed
    /// rotation ([`light_rotation`]).
    pub view_proj: Mat4,
    /// The near plane's depth along the light (world units; `orthographic_rh`'s near).
    pub near: f32,
    /// The far plane's depth along the light (world units; `orthographic_rh`'s far).
    pub far: f32,
    /// World size of one texel.
    pub texel: f32,
    /// Light-space x/y extent: (min x, max x, min y, max y).
    pub extent: [f32; 4],
}

/// The light's fixed orientation for cascades: a rotation looking along `dir` (no camera
/// dependence, so that snapping to its texel grid is meaningful).
pub fn light_rotation(dir: Vec3) -> Mat4 {
    Mat4::look_at_rh(Vec3::ZERO, dir, up_for(dir))
}

/// The part of a frustum slice (corners: near then far, each in the order (−1,−1), (1,−1),
/// (−1,1), (1,1)) inside a box, as the points that span it: the corners of either inside the
/// other, and where the edges of either cross the faces of the other. Empty when they do not
/// meet.
pub fn clip_slice_to_box(corners: &[Vec3; 8], b: &Aabb) -> Vec<Vec3> {
    let centre = corners.iter().copied().sum::<Vec3>() / 8.0;
    // The slice's six faces as planes (n, d) with n pointing inwards.
    let faces: [[usize; 3]; 6] = [
        [0, 1, 2],
        [4, 5, 6],
        [0, 2, 4],
        [1, 3, 5],
        [0, 1, 4],
        [2, 3, 6],
    ];
    let planes: Vec<(Vec3, f32)> = faces
        .iter()
        .map(|&[a, bb, c]| {
            let n = (corners[bb] - corners[a]).cross(corners[c] - corners[a]);
            let n = if n.dot(centre - corners[a]) < 0.0 {
                -n
            } else {
                n
            };
            let n = n.normalize_or_zero();
            (n, -n.dot(corners[a]))
        })
        .collect();
    let size = (b.extent().length() + (corners[7] - corners[0]).length()).max(1e-6);
    let tol = 1e-5 * size;
    let in_slice = |p: Vec3| planes.iter().all(|(n, d)| n.dot(p) + d >= -tol);
    let in_box = |p: Vec3| {
        p.cmpge(b.min - Vec3::splat(tol)).all() && p.cmple(b.max + Vec3::splat(tol)).all()
    };
    let slice_edges: [(usize, usize); 12] = [
        (0, 1),
        (1, 3),
        (3, 2),
        (2, 0),
        (4, 5),
        (5, 7),
        (7, 6),
        (6, 4),
        (0, 4),
        (1, 5),
        (2, 6),
        (3, 7),
    ];
    let bc = b.corners();
    let mut box_edges = Vec::new();
    for i in 0..8 {
        for j in i + 1..8 {
            // Box corners differing in exactly one coordinate share an edge.
            let same = (bc[i] - bc[j])
                .abs()
                .cmplt(Vec3::splat(tol))
                .bitmask()
                .count_ones();
            if same == 2 {
                box_edges.push((bc[i], bc[j]));
            }
        }
    }
    let mut out: Vec<Vec3> = corners.iter().copied().filter(|p| in_box(*p)).collect();
    out.extend(bc.iter().copied().filter(|p| in_slice(*p)));
    for &(i, j) in &slice_edges {
        let (p, q) = (corners[i], corners[j]);
        for axis in 0..3 {
            for plane in [b.min[axis], b.max[axis]] {
                let den = q[axis] - p[axis];
                if den.abs() < 1e-12 {
                    continue;
                }
                let t = (plane - p[axis]) / den;
                if (0.0..=1.0).contains(&t) {
                    let x = p + (q - p) * t;
                    if in_box(x) {
                        out.push(x);
                    }
                }
            }
        }
    }
    for &(p, q) in &box_edges {
        for (n, d) in &planes {
            let den = n.dot(q - p);
            if den.abs() < 1e-12 {
                continue;
            }
            let t = -(n.dot(p) + d) / den;
            if (0.0..=1.0).contains(&t) {
                let x = p + (q - p) * t;
                if in_slice(x) {
                    out.push(x);
                }
            }
        }
    }
    out
}

/// Fits a cascade covering the camera's view depths [z0, z1] for a directional light going
/// along `dir`, with depth covering all of `bounds` (casters outside the slice still cast).
/// `to_scene`: fit to the part of the slice inside the scene's bounds (the sky above a low
/// colonnade holds nothing to shadow) rather than to the whole slice.
/// `stabilize`: a size that does not follow every camera turn and a corner snapped to whole
/// texels (the grid does not move as the camera moves): no shimmering. For the whole slice that
/// size is the slice's bounding sphere (constant); for its part in the scene, the sides of its
/// light-space rectangle rounded up to 1/16 steps of their powers of two (they change only at
/// those steps). Otherwise the tightest light-space box.
#[allow(clippy::too_many_arguments)]
pub fn fit_cascade(
    dir: Vec3,
    camera: &penumbra_scene::Camera,
    aspect: f32,
    z0: f32,
    z1: f32,
    bounds: &Aabb,
    map_size: u32,
    stabilize: bool,
    to_scene: bool,
) -> Cascade {
    let rot = light_rotation(dir);
    let fwd = (camera.target_ws - camera.position_ws).normalize_or(Vec3::NEG_Z);
    let view = camera.view();
    let inv = view.inverse();
    let right = inv.x_axis.truncate().normalize_or(Vec3::X);
    let up = inv.y_axis.truncate().normalize_or(Vec3::Y);
    let tan_y = (camera.fov_y_deg.to_radians() * 0.5).tan();
    let corners: Vec<Vec3> = [z0, z1]
        .iter()
        .flat_map(|&z| {
            let (hh, hw) = (z * tan_y, z * tan_y * aspect);
            [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)]
                .map(|(sx, sy)| camera.position_ws + fwd * z + right * (sx * hw) + up * (sy * hh))
        })
        .collect();
    // The scene in light space: a cascade need not reach beyond it.
    let scene_ls = Aabb::from_points(bounds.corners().map(|p| rot.transform_point3(p)));
    let c8: [Vec3; 8] = std::array::from_fn(|i| corners[i]);
    let clipped = if to_scene {
        clip_slice_to_box(&c8, bounds)
    } else {
        Vec::new()
    };
    let extent = if stabilize && !clipped.is_empty() {
        // The part of the slice inside the scene, in light space; each side of its rectangle
        // rounded up to a 1/16 step of its power of two (stays put under small camera moves),
        // its corner snapped to whole texels of the fixed rotation. The texels need not be
        // square: a long thin region keeps all of the map's resolution across it.
        let ls = Aabb::from_points(clipped.iter().map(|p| rot.transform_point3(*p)));
        stable_rectangle(&ls, map_size)
    } else if stabilize {
        // The slice's bounding sphere, centre on the view axis: equal distance to the near
        // and far corner rings (radii r0, r1 about the axis), clamped into the slice.
        let r0 = z0 * tan_y * (1.0 + aspect * aspect).sqrt();
        let r1 = z1 * tan_y * (1.0 + aspect * aspect).sqrt();
        let c = ((z1 * z1 + r1 * r1 - z0 * z0 - r0 * r0) / (2.0 * (z1 - z0))).clamp(z0, z1);
        let radius = ((c - z0).powi(2) + r0 * r0)
            .sqrt()
            .max(((z1 - c).powi(2) + r1 * r1).sqrt());
        // No larger than the scene: a far cascade's sphere can be many times the scene's size.
        let scene_half = 0.5 * scene_ls.extent().x.max(scene_ls.extent().y);
        let radius = radius.min(scene_half * 1.01);
        // Rounded up: float noise must not change it.
        let radius = quantize_up(radius);
        let texel = 2.0 * radius / map_size as f32;
        // Keep the square inside the scene where it can be (the part of the slice inside the
        // scene stays covered), then snap its centre to whole texels of the fixed rotation.
        let centre = rot.transform_point3(camera.position_ws + fwd * c);
        let keep_in = |v: f32, lo: f32, hi: f32| {
            if lo + radius <= hi - radius {
                v.clamp(lo + radius, hi - radius)
            } else {
                0.5 * (lo + hi)
            }
        };
        let cx = (keep_in(centre.x, scene_ls.min.x, scene_ls.max.x) / texel).floor() * texel;
        let cy = (keep_in(centre.y, scene_ls.min.y, scene_ls.max.y) / texel).floor() * texel;
        [cx - radius, cx + radius, cy - radius, cy + radius]
    } else {
        // The tightest box around the slice (`to_scene`: around its part inside the scene),
        // cut to the scene.
        let inside = if clipped.is_empty() {
            &corners
        } else {
            &clipped
        };
        let ls = Aabb::from_points(inside.iter().map(|p| rot.transform_point3(*p)));
        [
            ls.min.x.max(scene_ls.min.x),
            ls.max.x.min(scene_ls.max.x),
            ls.min.y.max(scene_ls.min.y),
            ls.max.y.min(scene_ls.max.y),
        ]
    };
    cascade_of(rot, extent, &scene_ls, bounds, map_size)
}

/// The orthographic cascade over light-space `extent`, its depth covering the whole scene
/// (casters outside the slice still cast).
fn cascade_of(
    rot: Mat4,
    extent: [f32; 4],
    scene_ls: &Aabb,
    bounds: &Aabb,
    map_size: u32,
) -> Cascade {
    let m = (bounds.extent().length() * 0.01).max(1e-3);
    let (near, far) = (-scene_ls.max.z - m, -scene_ls.min.z + m);
    let proj = Mat4::orthographic_rh(extent[0], extent[1], extent[2], extent[3], near, far);
    Cascade {
        view_proj: proj * rot,
        near,
        far,
        texel: ((extent[1] - extent[0]).max(extent[3] - extent[2]) / map_size as f32).max(1e-9),
        extent,
    }
}

/// A light-space rectangle around `ls` that stays put under small changes of it: each side
/// rounded up to a 1/16 step of its power of two, the corner snapped to whole texels.
pub fn stable_rectangle(ls: &Aabb, map_size: u32) -> [f32; 4] {
    let c = ls.center();
    let span = |e: f32, c: f32| {
        let side = quantize_up(e.max(1e-6) * 1.02);
        let texel = side / map_size as f32;
        let x0 = ((c - 0.5 * side) / texel).floor() * texel;
        (x0, x0 + side + texel)
    };
    let (x0, x1) = span(ls.extent().x, c.x);
    let (y0, y1) = span(ls.extent().y, c.y);
    [x0, x1, y0, y1]
}

/// The light-space box a cascade fitted to surface points must cover (sample distribution
/// shadow maps, Lauritzen et al. 2011): `ls`, the light-space bounds (in the frame of
/// [`light_rotation`]) of the points of the cascade's depth slice, plus `margin_texels` of a
/// `map_size` map on every side (lookups move along the normal) and 1e-4 of the scene's
/// diagonal.
pub fn with_margin_ls(ls: Aabb, bounds: &Aabb, map_size: u32, margin_texels: f32) -> Aabb {
    let e = ls.extent();
    let m = margin_texels * e.x.max(e.y) / map_size as f32 + 1e-4 * bounds.extent().length();
    Aabb {
        min: ls.min - Vec3::new(m, m, 0.0),
        max: ls.max + Vec3::new(m, m, 0.0),
    }
}

/// The orthographic cascade over the light-space rectangle `extent` (min x, max x, min y,
/// max y) for a directional light going along `dir`, its depth covering the whole scene.
pub fn cascade_from_rect(dir: Vec3, extent: [f32; 4], bounds: &Aabb, map_size: u32) -> Cascade {
    let rot = light_rotation(dir);
    let scene_ls = Aabb::from_points(bounds.corners().map(|p| rot.transform_point3(p)));
    cascade_of(rot, extent, &scene_ls, bounds, map_size)
}

/// `x` rounded down to a multiple of 1/16 of its power of two (the lower end of a range that
/// should only grow in steps).
pub fn quantize_down(x: f32) -> f32 {
    if x <= 0.0 || !x.is_finite() {
        return x;
    }
    let step = 2f32.powi(x.log2().floor() as i32 - 4);
    (x / step).floor() * step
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
    fn a_slice_clipped_to_a_box_spans_exactly_their_intersection() {
        // A frustum slice looking down -z from the origin, 2..10 deep, and a box cutting it.
        let slice: [Vec3; 8] = std::array::from_fn(|i| {
            let z = if i < 4 { 2.0 } else { 10.0 };
            let (sx, sy) = [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)][i % 4];
            Vec3::new(sx * 0.8 * z, sy * 0.5 * z, -z)
        });
        let inside_slice = |p: Vec3| {
            let z = -p.z;
            (2.0..=10.0).contains(&z) && p.x.abs() <= 0.8 * z + 1e-4 && p.y.abs() <= 0.5 * z + 1e-4
        };
        for b in [
            Aabb {
                min: Vec3::new(-3.0, -1.0, -7.0),
                max: Vec3::new(12.0, 1.5, 0.0),
            },
            Aabb {
                min: Vec3::splat(-100.0),
                max: Vec3::splat(100.0),
            },
            Aabb {
                min: Vec3::new(-0.5, -0.5, -6.0),
                max: Vec3::new(0.5, 0.5, -5.0),
            },
        ] {
            let pts = clip_slice_to_box(&slice, &b);
            assert!(!pts.is_empty());
            let got = Aabb::from_points(pts.iter().copied());
            for p in &pts {
                assert!(
                    inside_slice(*p) && b.contains(*p + (b.center() - *p) * 1e-6),
                    "{p}"
                );
            }
            // Dense samples of the intersection all lie within the clipped points' bounds,
            // and reach them (within the sampling step).
            let mut seen = Aabb::EMPTY;
            let n = 40;
            for i in 0..=n {
                for j in 0..=n {
                    for k in 0..=n {
                        let t = Vec3::new(i as f32, j as f32, k as f32) / n as f32;
                        let p = b.min.max(Vec3::splat(-12.0))
                            + (b.max.min(Vec3::splat(12.0)) - b.min.max(Vec3::splat(-12.0))) * t;
                        if inside_slice(p) {
                            assert!(
                                got.contains(p) || (p - p.clamp(got.min, got.max)).length() < 1e-3,
                                "{p} outside {got:?}"
                            );
                            seen.grow(p);
                        }
                    }
                }
            }
            // A grid point next to a slanted face can sit a step inside it on every axis.
            let step =
                3.0 * (b.max.min(Vec3::splat(12.0)) - b.min.max(Vec3::splat(-12.0))) / n as f32;
            assert!(
                (seen.min - got.min)
                    .abs()
                    .cmple(step + Vec3::splat(1e-3))
                    .all(),
                "{seen:?} vs {got:?}"
            );
            assert!(
                (seen.max - got.max)
                    .abs()
                    .cmple(step + Vec3::splat(1e-3))
                    .all(),
                "{seen:?} vs {got:?}"
            );
        }
        // Apart: nothing.
        let far = Aabb {
            min: Vec3::new(50.0, 50.0, 50.0),
            max: Vec3::new(51.0, 51.0, 51.0),
        };
        assert!(clip_slice_to_box(&slice, &far).is_empty());
    }

    #[test]
    fn cascade_splits_go_from_uniform_to_logarithmic() {
        let u = cascade_splits(1.0, 100.0, 4, 0.0);
        assert_eq!(u, vec![25.75, 50.5, 75.25, 100.0]);
        let l = cascade_splits(1.0, 100.0, 4, 1.0);
        for (a, b) in l.iter().zip([3.1622777, 10.0, 31.622776, 100.0]) {
            assert!((a - b).abs() < 1e-3, "{a} vs {b}");
        }
        let p = cascade_splits(1.0, 100.0, 4, 0.5);
        assert!(p.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn stable_cascades_keep_their_size_and_snap_to_whole_texels() {
        let b = Aabb {
            min: Vec3::new(-10.0, 0.0, -50.0),
            max: Vec3::new(10.0, 5.0, 10.0),
        };
        let dir = Vec3::new(-0.5, -0.6, -0.4).normalize();
        let mut sizes = Vec::new();
        for k in 0..5 {
            // the camera moves and turns a little each step
            let cam = penumbra_scene::Camera {
                position_ws: Vec3::new(0.013 * k as f32, 1.2, 8.0 - 0.021 * k as f32),
                target_ws: Vec3::new(0.5 + 0.05 * k as f32, 1.4, -20.0),
                up_ws: Vec3::Y,
                fov_y_deg: 50.0,
                near: None,
                far: None,
            };
            let c = fit_cascade(dir, &cam, 16.0 / 9.0, 5.0, 15.0, &b, 1024, true, false);
            // The extent's corners sit on the texel grid of the fixed light rotation.
            for e in c.extent {
                let f = (e / c.texel).round() - e / c.texel;
                assert!(f.abs() < 1e-2, "not on the grid: {e} / {}", c.texel);
            }
            sizes.push(c.extent[1] - c.extent[0]);
        }
        assert!(
            sizes.iter().all(|s| (s - sizes[0]).abs() < 1e-4),
            "{sizes:?}"
        );
        // Unstabilised, the box follows the camera's turn: its size changes.
        let cam = |t: f32| penumbra_scene::Camera {
            position_ws: Vec3::new(0.0, 1.2, 8.0),
            target_ws: Vec3::new(t, 1.4, -20.0),
            up_ws: Vec3::Y,
            fov_y_deg: 50.0,
            near: None,
            far: None,
        };
        let a = fit_cascade(
            dir,
            &cam(0.0),
            16.0 / 9.0,
            5.0,
            15.0,
            &b,
            1024,
            false,
            false,
        );
        let c = fit_cascade(
            dir,
            &cam(3.0),
            16.0 / 9.0,
            5.0,
            15.0,
            &b,
            1024,
            false,
            false,
        );
        assert!(((a.extent[1] - a.extent[0]) - (c.extent[1] - c.extent[0])).abs() > 1e-3);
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

    /// The default scene's ground plane holds everything up and casts on nothing: the fit
    /// leaves it out, aims at the rest (every caster's corner inside the frustum), still
    /// reaches the ground's far corners in depth, and sees it with texels at least 3 times
    /// smaller than the whole-scene fit's (its cone is far narrower).
    #[test]
    fn the_casters_fit_leaves_out_a_ground_that_casts_nothing() {
        let scene = penumbra_scene::load_scene("default").expect("default");
        let boxes: Vec<Aabb> = scene.objects.iter().map(|o| o.bounds_ws()).collect();
        let light = &scene.lights[0];
        let c = casters(light, &boxes);
        let ground = scene
            .objects
            .iter()
            .position(|o| o.name == "ground")
            .expect("ground");
        assert!(!c.contains(&ground));
        assert_eq!(c.len(), boxes.len() - 1);
        let caster_box = Aabb::from_points(c.iter().flat_map(|&i| boxes[i].corners()));
        let bounds = Aabb::from_points(boxes.iter().flat_map(|b| b.corners()));
        let f = fit_to_casters(light, &caster_box, &bounds);
        let whole = fit_light_frustum(light, &bounds);
        for p in caster_box.corners() {
            let q = f.view_proj().project_point3(p);
            assert!(q.x.abs() <= 1.0 && q.y.abs() <= 1.0 && (0.0..=1.0).contains(&q.z));
        }
        for p in bounds.corners() {
            let d = -f.view.transform_point3(p).z;
            assert!(d <= f.far, "{p}: {d} beyond {}", f.far);
        }
        assert!(f.near > 0.0);
        assert!(f.proj.y_axis.y > 3.0 * whole.proj.y_axis.y);
        // Lit from below, the ground would hide everything: it casts.
        let mut under = light.clone();
        under.position_ws.y = -4.0;
        assert!(casters(&under, &boxes).contains(&ground));
    }
}
