//! Where a light's maps go, pure CPU maths unit-tested without a GPU: one frustum fitted to
//! the scene, six cube faces around a point light, or cascades over the camera's view depth
//! for a sun (fitted to the scene, to the whole view slice, or to the surface points the
//! camera sees, with the hysteresis that keeps sample-fitted cascades still).

use glam::{Mat4, Vec3, Vec4};
use penumbra_scene::{Aabb, Camera, Light, LightKind};

use crate::light_space::{LightFrustum, fit_light_frustum, fit_to_caster_boxes};

/// What the fit needs to know of the frame: the camera maps are fitted to, the scene's
/// bounds and the image's aspect ratio.
#[derive(Clone, Copy, Debug)]
pub struct FitInput<'a> {
    /// The camera whose view the cascades cover (and whose clip planes bound their depth).
    pub camera: &'a Camera,
    /// The scene's world-space bounds, which every light frustum encloses.
    pub bounds: &'a Aabb,
    /// The image's width over its height.
    pub aspect: f32,
    /// Every object's world box, where a single frustum is fitted to those that can cast
    /// (`frustum = casters`); None: to the whole scene.
    pub casters: Option<&'a [Aabb]>,
}

/// Layers a light's map may have (`MAX_FACES` in `common.wgsl`): 6 cube faces or 8 cascades.
pub const MAX_FACES: usize = 8;

/// How the shader picks a layer (`MODE_*` in `common.wgsl`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaceMode {
    /// One layer, one frustum (`MODE_SINGLE`).
    Single = 0,
    /// Six layers, the cube face picked by the direction from the light (`MODE_CUBE`).
    Cube = 1,
    /// One layer per cascade, picked by the point's view depth against the splits
    /// (`MODE_CASCADES`).
    Cascades = 2,
}

/// World size of one texel at unit distance (perspective) or anywhere (orthographic).
pub fn texel_world_unit(f: &LightFrustum, map_size: u32) -> f32 {
    // proj.x_axis.x is 1 / tan(half fov) for a perspective frustum (so 2 / it is the map's
    // width at unit distance) and 2 / width for an orthographic one: 2 / it is the width.
    2.0 / f.proj.x_axis.x / map_size as f32
}

/// The faces of one light: view-projections, and what the shader needs to invert them.
pub struct LightFaces {
    /// World to clip space of each layer, in layer order.
    pub view_proj: Vec<Mat4>,
    /// How the shader picks a layer.
    pub mode: FaceMode,
    /// Whether the projections are perspective (point and spot lights) or orthographic.
    pub perspective: bool,
    /// Near plane, world units along the light's view axis (cascades: the first cascade's).
    pub near: f32,
    /// Far plane, world units along the light's view axis (cascades: the first cascade's).
    pub far: f32,
    /// World size of a texel at unit distance (perspective) or anywhere (orthographic).
    pub texel_unit: f32,
    /// Cascades: far view depth of each (world units from the camera along its forward axis).
    pub splits: Vec<f32>,
    /// Cascades: world size of one texel of each.
    pub cascade_texel: Vec<f32>,
}

/// The six 90° faces around `p`, in the order +x, -x, +y, -y, +z, -z (the order of
/// `cube_face` in `common.wgsl`). Any up vectors do: lookups use these same matrices.
pub fn cube_faces(p: Vec3, bounds: &Aabb, map_size: u32) -> LightFaces {
    let far = crate::light_space::far_to_reach(p, bounds);
    let near = (far * 1e-3).max(1e-4);
    let proj = Mat4::perspective_rh(std::f32::consts::FRAC_PI_2, 1.0, near, far);
    let dirs = [
        (Vec3::X, Vec3::Y),
        (Vec3::NEG_X, Vec3::Y),
        (Vec3::Y, Vec3::Z),
        (Vec3::NEG_Y, Vec3::Z),
        (Vec3::Z, Vec3::Y),
        (Vec3::NEG_Z, Vec3::Y),
    ];
    LightFaces {
        view_proj: dirs
            .iter()
            .map(|(d, up)| proj * Mat4::look_at_rh(p, p + *d, *up))
            .collect(),
        mode: FaceMode::Cube,
        perspective: true,
        near,
        far,
        // 90°: the face spans 2 units at unit distance
        texel_unit: 2.0 / map_size as f32,
        splits: Vec::new(),
        cascade_texel: Vec::new(),
    }
}

/// How a family member places its maps around a light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// One frustum fitted to the casters (`light_space::fit_to_caster_boxes`) or the scene.
    Fitted,
    /// Six cube faces for point and spot lights; the fitted orthographic map for a sun.
    Cube,
    /// Cascades over the camera's view depth for a sun (`light_space::fit_cascade`); the
    /// fitted frustum for point and spot lights.
    Cascaded(CascadeSettings),
}

/// `cascaded`'s settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CascadeSettings {
    /// Number of cascades, 1 to [`MAX_FACES`].
    pub count: u32,
    /// Split scheme in [0, 1]: 0 uniform, 1 logarithmic
    /// ([`cascade_splits`](crate::light_space::cascade_splits)).
    pub lambda: f32,
    /// Hold cascade sizes still and snap them to whole texels (no shimmering).
    pub stabilize: bool,
    /// Fit each cascade to the part of its slice inside the scene.
    pub to_scene: bool,
    /// Fit the splits and each cascade to the surface points the camera sees (SDSM).
    pub to_samples: bool,
    /// Cross-fade width into the next cascade, as a fraction of a cascade's depth range.
    pub blend: f32,
}

/// What sample-fitted cascades kept from the last frame (for hysteresis).
#[derive(Clone, Debug, PartialEq)]
pub struct SampleFit {
    /// Near end of the view-depth range the splits spanned (world units from the camera).
    pub near: f32,
    /// Far end of that range.
    pub far: f32,
    /// Each cascade's light-space rectangle (min x, max x, min y, max y), in world units.
    pub rects: Vec<[f32; 4]>,
}

/// Cascades fitted to the surface points the camera sees (sample distribution shadow maps):
/// the splits span the points' own depth range (not the camera's near and far planes), and
/// each cascade covers the light-space bounds of the points in its slice, those of the previous
/// cascade's cross-fade zone included. `stabilize` rounds the depth range and each rectangle
/// (grown by 5 %) outwards in 1/16 steps and keeps last frame's (`prev`) while it still covers
/// what is needed without being more than 1.25× (depth range) or 1.5× (area) too large: small
/// camera moves change nothing, so nothing shimmers.
pub fn sample_cascades(
    light: &Light,
    fit: &FitInput,
    points: &[Vec3],
    c: &CascadeSettings,
    map_size: u32,
    prev: Option<&SampleFit>,
) -> (LightFaces, SampleFit) {
    use crate::light_space::{
        cascade_from_rect, cascade_splits, fit_cascade, light_rotation, with_margin_ls,
    };
    let cam = fit.camera;
    let bounds = fit.bounds;
    let fwd = (cam.target_ws - cam.position_ws).normalize_or(Vec3::NEG_Z);
    let depth = |p: &Vec3| (*p - cam.position_ws).dot(fwd);
    let prev = prev.filter(|_| c.stabilize);
    let (near, far) = sample_depth_range(points, fit, c.stabilize, prev);
    // Last frame's rectangles are only worth keeping over the same splits.
    let prev_rects = prev
        .filter(|p| (p.near, p.far) == (near, far))
        .map(|p| &p.rects);
    let splits = cascade_splits(near, far, c.count, c.lambda);
    // Each point's view depth and light-space position, once (a cascade's bounds are those of
    // the points in its depth range, the previous cascade's fade zone included).
    let rot = light_rotation(light.direction_ws);
    let placed: Vec<(f32, Vec3)> = points
        .iter()
        .map(|p| (depth(p), rot.transform_point3(*p)))
        .collect();
    let mut rects = Vec::new();
    let cascades: Vec<_> = splits
        .iter()
        .enumerate()
        .map(|(i, &z1)| {
            let z0 = if i == 0 { near } else { splits[i - 1] };
            // The previous cascade fades into this one over its last `blend` of depth, as the
            // shader measures it (cascade 0's range from depth 0).
            let zprev = if i <= 1 { 0.0 } else { splits[i - 2] };
            let from = if i == 0 {
                f32::NEG_INFINITY
            } else {
                z0 - c.blend * (z0 - zprev)
            };
            let to = if i + 1 == splits.len() {
                f32::INFINITY
            } else {
                z1
            };
            let mut ls = Aabb::EMPTY;
            for (z, q) in &placed {
                if (from..=to).contains(z) {
                    ls.grow(*q);
                }
            }
            if ls.is_empty() {
                let dir = light.direction_ws;
                let cascade = fit_cascade(
                    dir,
                    cam,
                    fit.aspect,
                    z0,
                    z1,
                    bounds,
                    map_size,
                    c.stabilize,
                    true,
                );
                rects.push(cascade.extent);
                return cascade;
            }
            let need = with_margin_ls(ls, bounds, map_size, 4.0);
            let rect = cascade_rect(
                &need,
                prev_rects.and_then(|r| r.get(i)),
                c.stabilize,
                map_size,
            );
            rects.push(rect);
            cascade_from_rect(light.direction_ws, rect, bounds, map_size)
        })
        .collect();
    (
        cascade_faces(&cascades, splits),
        SampleFit { near, far, rects },
    )
}

/// The view-depth range the splits span: the points' own, within the camera's clip planes;
/// stabilised, rounded outwards in 1/16 steps and last frame's kept while it covers the points
/// and is at most 1.25× too deep.
fn sample_depth_range(
    points: &[Vec3],
    fit: &FitInput,
    stabilize: bool,
    prev: Option<&SampleFit>,
) -> (f32, f32) {
    use crate::light_space::{quantize_down, quantize_up};
    let cam = fit.camera;
    let fwd = (cam.target_ws - cam.position_ws).normalize_or(Vec3::NEG_Z);
    let (cam_near, cam_far) = cam.clip_planes(fit.bounds);
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for p in points {
        let z = (*p - cam.position_ws).dot(fwd);
        lo = lo.min(z);
        hi = hi.max(z);
    }
    let near_raw = lo.max(cam_near);
    let far_raw = hi.min(cam_far).max(near_raw * 1.01);
    match prev {
        Some(p)
            if p.near <= near_raw
                && p.far >= far_raw
                && p.far - p.near <= 1.25 * (far_raw - near_raw) =>
        {
            (p.near, p.far)
        }
        _ if stabilize => (quantize_down(near_raw).max(cam_near), quantize_up(far_raw)),
        _ => (near_raw, far_raw),
    }
}

/// One cascade's light-space rectangle around the points it must cover (`need`): exactly
/// that, unstabilised; stabilised, grown by 5 % and rounded to 1/16 steps, or last frame's
/// (`prev`) while it still covers them and is at most 1.5× too large.
fn cascade_rect(need: &Aabb, prev: Option<&[f32; 4]>, stabilize: bool, map_size: u32) -> [f32; 4] {
    use crate::light_space::stable_rectangle;
    if !stabilize {
        return [need.min.x, need.max.x, need.min.y, need.max.y];
    }
    let area = |r: &[f32; 4]| (r[1] - r[0]) * (r[3] - r[2]);
    // 5 % of headroom, so that a rectangle outlives small camera moves (unstabilised cascades
    // are refitted every frame and need none).
    let grown = Aabb {
        min: need.min - need.extent() * 0.025,
        max: need.max + need.extent() * 0.025,
    };
    let fresh = stable_rectangle(&grown, map_size);
    match prev {
        Some(r)
            if r[0] <= need.min.x
                && r[1] >= need.max.x
                && r[2] <= need.min.y
                && r[3] >= need.max.y
                && area(r) <= 1.5 * area(&fresh) =>
        {
            *r
        }
        _ => fresh,
    }
}

/// The faces of a light drawn as cascades over view depths ending at `splits`.
fn cascade_faces(cascades: &[crate::light_space::Cascade], splits: Vec<f32>) -> LightFaces {
    LightFaces {
        view_proj: cascades.iter().map(|c| c.view_proj).collect(),
        mode: FaceMode::Cascades,
        perspective: false,
        near: cascades[0].near,
        far: cascades[0].far,
        texel_unit: cascades[0].texel,
        cascade_texel: cascades.iter().map(|c| c.texel).collect(),
        splits,
    }
}

impl Projection {
    /// The faces of `light` for this frame (sample-fitted cascades aside: [`sample_cascades`]).
    pub fn faces(self, light: &Light, fit: &FitInput, map_size: u32) -> LightFaces {
        let bounds = fit.bounds;
        match self {
            Projection::Cube if light.kind != LightKind::Directional => {
                return cube_faces(light.position_ws, bounds, map_size);
            }
            Projection::Cascaded(CascadeSettings {
                count,
                lambda,
                stabilize,
                to_scene,
                ..
            }) if light.kind == LightKind::Directional => {
                let cam = fit.camera;
                let (near, far) = cam.clip_planes(bounds);
                // The clip planes are fitted to the scene from where the camera stands: they
                // move with it. Stable cascades need stable splits: round them up to 1/16 of
                // their power of two.
                let (near, far) = if stabilize {
                    (
                        crate::light_space::quantize_up(near),
                        crate::light_space::quantize_up(far),
                    )
                } else {
                    (near, far)
                };
                let aspect = fit.aspect;
                let splits = crate::light_space::cascade_splits(near, far, count, lambda);
                let cascades: Vec<_> = splits
                    .iter()
                    .enumerate()
                    .map(|(i, &z1)| {
                        let z0 = if i == 0 { near } else { splits[i - 1] };
                        crate::light_space::fit_cascade(
                            light.direction_ws,
                            cam,
                            aspect,
                            z0,
                            z1,
                            bounds,
                            map_size,
                            stabilize,
                            to_scene,
                        )
                    })
                    .collect();
                return cascade_faces(&cascades, splits);
            }
            _ => {}
        }
        let f = match fit.casters {
            Some(objects) => fit_to_caster_boxes(light, objects, bounds),
            None => fit_light_frustum(light, bounds),
        };
        LightFaces {
            view_proj: vec![f.view_proj()],
            mode: FaceMode::Single,
            perspective: f.perspective,
            near: f.near,
            far: f.far,
            texel_unit: texel_world_unit(&f, map_size),
            splits: Vec::new(),
            cascade_texel: Vec::new(),
        }
    }

    /// The cascades' cross-fade width (a fraction of a cascade's depth range); 0 for the
    /// other projections.
    pub fn blend(self) -> f32 {
        match self {
            Projection::Cascaded(c) => c.blend,
            _ => 0.0,
        }
    }
}

/// Up to eight values packed into two `vec4`s in order (the rest 0), as `ShadowLight`'s
/// per-cascade arrays take them; values past the eighth are dropped.
pub fn pack8(v: &[f32]) -> [Vec4; 2] {
    let mut a = [0.0f32; 8];
    for (d, s) in a.iter_mut().zip(v) {
        *d = *s;
    }
    [Vec4::from_slice(&a[..4]), Vec4::from_slice(&a[4..])]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sun() -> Light {
        Light {
            kind: LightKind::Directional,
            position_ws: Vec3::ZERO,
            direction_ws: Vec3::new(-0.3, -1.0, -0.4).normalize(),
            radius: 0.0,
            angular_radius_deg: 0.27,
            cone_angle_deg: 30.0,
            intensity: 1.0,
            color: Vec3::ONE,
        }
    }

    fn camera(x: f32) -> Camera {
        Camera {
            position_ws: Vec3::new(x, 1.7, 12.0),
            target_ws: Vec3::new(x, 0.5, 0.0),
            up_ws: Vec3::Y,
            fov_y_deg: 50.0,
            near: None,
            far: None,
        }
    }

    /// Points on a 40 m ground strip in front of a camera at `x` (a deterministic grid that
    /// moves with it), as its G-buffer would give them.
    fn ground_points_at(x: f32) -> Vec<Vec3> {
        let mut v = Vec::new();
        for i in 0..60 {
            for j in 0..40 {
                v.push(Vec3::new(x - 10.0 + i as f32 / 3.0, 0.0, 11.0 - j as f32));
            }
        }
        v
    }

    fn ground_points() -> Vec<Vec3> {
        ground_points_at(0.0)
    }

    const BOUNDS: Aabb = Aabb {
        min: Vec3::new(-20.0, 0.0, -40.0),
        max: Vec3::new(20.0, 4.0, 20.0),
    };

    fn settings(stabilize: bool) -> CascadeSettings {
        CascadeSettings {
            count: 4,
            lambda: 0.75,
            stabilize,
            to_scene: true,
            to_samples: true,
            blend: 0.1,
        }
    }

    fn fit(cam: &Camera) -> FitInput<'_> {
        FitInput {
            camera: cam,
            bounds: &BOUNDS,
            aspect: 16.0 / 9.0,
            casters: None,
        }
    }

    /// Every point falls inside the map of the cascade its view depth selects (as the shader
    /// selects it), within its depth range: no point the camera sees is left unshadowed.
    #[test]
    fn sample_cascades_cover_every_point_in_its_own_cascade() {
        let cam = camera(0.0);
        let points = ground_points();
        for stabilize in [false, true] {
            let (faces, _) = sample_cascades(
                &sun(),
                &fit(&cam),
                &points,
                &settings(stabilize),
                1024,
                None,
            );
            assert_eq!(faces.view_proj.len(), 4);
            assert!(
                faces.splits.windows(2).all(|w| w[0] < w[1]),
                "{:?}",
                faces.splits
            );
            let fwd = (cam.target_ws - cam.position_ws).normalize();
            for p in &points {
                let z = (*p - cam.position_ws).dot(fwd);
                let c = faces.splits.iter().position(|&s| z <= s).unwrap_or(3);
                let ndc = faces.view_proj[c].project_point3(*p);
                assert!(
                    ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0 && (0.0..=1.0).contains(&ndc.z),
                    "{p} in cascade {c}: {ndc}"
                );
            }
            // Near cascades are finer than far ones.
            assert!(faces.cascade_texel[0] < faces.cascade_texel[3]);
        }
    }

    /// Hysteresis: a camera moved by a centimetre keeps the stabilised fit exactly (depth range
    /// and every rectangle), so nothing in the maps moves; unstabilised cascades follow the
    /// move; and a large move leaves last frame's fit behind.
    #[test]
    fn stabilised_sample_fits_hold_still_under_small_moves() {
        let (points, moved) = (ground_points(), ground_points_at(0.01));
        let (cam0, cam1, far) = (camera(0.0), camera(0.01), camera(6.0));
        let first =
            |s: bool| sample_cascades(&sun(), &fit(&cam0), &points, &settings(s), 1024, None);
        let (f0, s0) = first(true);
        let (f1, s1) = sample_cascades(
            &sun(),
            &fit(&cam1),
            &moved,
            &settings(true),
            1024,
            Some(&s0),
        );
        assert_eq!(s1, s0, "a small move keeps the fit");
        assert_eq!(f1.view_proj, f0.view_proj);
        let (u0, _) = first(false);
        let (u1, _) = sample_cascades(&sun(), &fit(&cam1), &moved, &settings(false), 1024, None);
        assert_ne!(
            u1.view_proj, u0.view_proj,
            "unstabilised cascades follow every move"
        );
        // Moved 6 m sideways, the points' depths and light-space bounds change: refitted.
        let (_, s2) = sample_cascades(
            &sun(),
            &fit(&far),
            &ground_points_at(6.0),
            &settings(true),
            1024,
            Some(&s0),
        );
        assert_ne!(s2.rects, s0.rects);
    }

    /// Cube faces: the centre of each face's direction projects to the centre of that face,
    /// in the order of `cube_face` in the shader (+x, -x, +y, -y, +z, -z).
    #[test]
    fn cube_faces_look_along_the_six_axes() {
        let p = Vec3::new(0.5, 2.0, -1.0);
        let f = cube_faces(p, &BOUNDS, 512);
        assert_eq!(f.view_proj.len(), 6);
        for (k, d) in [
            Vec3::X,
            Vec3::NEG_X,
            Vec3::Y,
            Vec3::NEG_Y,
            Vec3::Z,
            Vec3::NEG_Z,
        ]
        .iter()
        .enumerate()
        {
            let ndc = f.view_proj[k].project_point3(p + *d * 3.0);
            assert!(ndc.x.abs() < 1e-4 && ndc.y.abs() < 1e-4, "face {k}: {ndc}");
            assert!((0.0..1.0).contains(&ndc.z));
        }
    }
}
