//! The scene: objects (mesh + transform + colour), lights and a camera, all in world space (`_ws`).

use std::sync::Arc;

use glam::{Mat4, Vec3, Vec4};

use crate::mesh::{Aabb, Mesh};

/// One thing in the scene: a mesh placed in the world, with its colour. Every object casts
/// and receives shadows.
#[derive(Clone, Debug)]
pub struct Object {
    /// The scene file's `name` for it, else its mesh's name; names the object in messages.
    pub name: String,
    /// The object-space mesh, shared between objects that use the same mesh file.
    pub mesh: Arc<Mesh>,
    /// Object space to world space.
    pub transform: Mat4,
    /// Linear RGB albedo.
    pub color: Vec3,
}

impl Object {
    /// The world-space plane `(n, d)` with `n·x + d = 0` (n unit) that holds every vertex of
    /// this object, when it is flat (a `plane` mesh, or any mesh lying in one plane to within
    /// 1e-5 of its size): a receiver for planar projected shadows. None otherwise.
    pub fn flat_plane(&self) -> Option<glam::Vec4> {
        let pts: Vec<Vec3> = self
            .mesh
            .positions
            .iter()
            .map(|p| self.transform.transform_point3(*p))
            .collect();
        let size = Aabb::from_points(pts.iter().copied()).extent().length();
        if size.is_nan() || size <= 0.0 {
            return None;
        }
        // The normal of the largest triangle is the most precise.
        let mut best = (0.0f32, Vec3::ZERO, Vec3::ZERO);
        for t in self.mesh.indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| pts[t[k] as usize]);
            let n = (b - a).cross(c - a);
            if n.length() > best.0 {
                best = (n.length(), n / n.length(), a);
            }
        }
        let (area2, n, a) = best;
        if area2 <= 0.0 {
            return None;
        }
        let d = -n.dot(a);
        let tol = 1e-5 * size;
        pts.iter()
            .all(|p| (n.dot(*p) + d).abs() <= tol)
            .then(|| n.extend(d))
    }

    /// The world-space box around the transformed vertices (tight, unlike the transformed
    /// object-space box).
    pub fn bounds_ws(&self) -> Aabb {
        Aabb::from_points(
            self.mesh
                .positions
                .iter()
                .map(|p| self.transform.transform_point3(*p)),
        )
    }
}

/// The kind of emitter, which decides which of [`Light`]'s fields apply.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightKind {
    /// Emits in every direction from `position_ws`: a sphere of `radius`, or a point.
    Point,
    /// A point light limited to a cone of half-angle `cone_angle_deg` around `direction_ws`.
    Spot,
    /// A light at infinity travelling along `direction_ws`: a sun, a disc of angular radius
    /// `angular_radius_deg`, or parallel rays.
    Directional,
}

impl LightKind {
    /// The kind as scene files and the glTF extras spell it: `point`, `spot` or `directional`.
    pub fn name(self) -> &'static str {
        match self {
            LightKind::Point => "point",
            LightKind::Spot => "spot",
            LightKind::Directional => "directional",
        }
    }
}

/// One light, in world space; [`LightKind`] says which fields apply.
#[derive(Clone, Debug)]
pub struct Light {
    /// Point, spot or directional.
    pub kind: LightKind,
    /// Point and spot: the emitter's centre.
    pub position_ws: Vec3,
    /// Directional and spot: the (unit) direction the light travels.
    pub direction_ws: Vec3,
    /// Point and spot: radius of the spherical emitter; 0 is a hard point light.
    pub radius: f32,
    /// Directional: angular radius of the emitter disc, in degrees.
    pub angular_radius_deg: f32,
    /// Spot: half-angle of the cone, in degrees (full intensity inside `0.8 ×` of it).
    pub cone_angle_deg: f32,
    /// Irradiance at normal incidence, scaling `color`; light has no distance falloff, so a
    /// point light's position changes only its direction and its shadows.
    pub intensity: f32,
    /// Linear RGB.
    pub color: Vec3,
}

impl Light {
    /// Whether the emitter has a size (a sphere of radius > 0, a sun of angular radius > 0):
    /// its shadows have penumbrae, and the area reference is their truth.
    pub fn has_extent(&self) -> bool {
        match self.kind {
            LightKind::Directional => self.angular_radius_deg > 0.0,
            LightKind::Point | LightKind::Spot => self.radius > 0.0,
        }
    }

    /// Unit vector from `p_ws` towards the light's centre.
    pub fn dir_to_light(&self, p_ws: Vec3) -> Vec3 {
        match self.kind {
            LightKind::Directional => -self.direction_ws,
            _ => (self.position_ws - p_ws).normalize_or(Vec3::Y),
        }
    }

    /// The light's centre in homogeneous coordinates: `(position, 1)` for point and spot
    /// lights, `(direction of travel, 0)` for a directional light (a point at infinity).
    /// Shadow volumes extrude away from it, planar shadows project from it.
    pub fn homogeneous_ws(&self) -> Vec4 {
        match self.kind {
            LightKind::Directional => self.direction_ws.normalize().extend(0.0),
            LightKind::Point | LightKind::Spot => self.position_ws.extend(1.0),
        }
    }
}

/// A perspective pinhole camera, in world space.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// The eye.
    pub position_ws: Vec3,
    /// The point the camera looks at, in the centre of the image.
    pub target_ws: Vec3,
    /// The direction that appears upwards in the image (need not be perpendicular to the
    /// view direction).
    pub up_ws: Vec3,
    /// Vertical field of view in degrees.
    pub fov_y_deg: f32,
    /// Clip planes; `None` fits them to the scene.
    pub near: Option<f32>,
    /// Far clip plane; `None` fits it to the scene (see [`Camera::clip_planes`]).
    pub far: Option<f32>,
}

impl Camera {
    /// World to view space: right-handed, the camera looking down −z with `up_ws` towards +y.
    /// An up vector parallel to the view direction is replaced by +z.
    pub fn view(&self) -> Mat4 {
        let fwd = (self.target_ws - self.position_ws).normalize_or(-Vec3::Z);
        // An up vector parallel to the view direction would make look_at degenerate.
        let up = if fwd.cross(self.up_ws).length_squared() < 1e-8 {
            Vec3::Z
        } else {
            self.up_ws
        };
        Mat4::look_at_rh(self.position_ws, self.target_ws, up)
    }

    /// Near and far planes: as given, or fitted to the scene bounds (far just beyond the
    /// farthest corner; near a thousandth of it, which keeps 24-bit depth precise enough).
    pub fn clip_planes(&self, bounds: &Aabb) -> (f32, f32) {
        let far_fit = bounds
            .corners()
            .iter()
            .map(|c| c.distance(self.position_ws))
            .fold(0.0f32, f32::max)
            * 1.05
            + 1e-3;
        let far = self.far.unwrap_or(far_fit);
        let near = self.near.unwrap_or((far * 1e-3).max(1e-4));
        (near, far.max(near * 2.0))
    }

    /// Right-handed perspective with WebGPU's [0, 1] depth range.
    pub fn projection(&self, aspect: f32, bounds: &Aabb) -> Mat4 {
        let (near, far) = self.clip_planes(bounds);
        Mat4::perspective_rh(self.fov_y_deg.to_radians(), aspect, near, far)
    }
}

/// A whole scene as every technique, the reference and the scorer see it: objects, lights and
/// a camera, all in world space.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The file's `name`, else its stem; labels reports and outputs.
    pub name: String,
    /// What casts and receives shadows, in file order (a loaded scene has at least one).
    pub objects: Vec<Object>,
    /// The lights, in file order.
    pub lights: Vec<Light>,
    /// The viewpoint the scene is rendered and scored from.
    pub camera: Camera,
    /// Ambient light level (added to albedo × ambient, unshadowed).
    pub ambient: f32,
    /// How ambient occlusion is defined for the scene (`[ambient_occlusion]`): the reference
    /// and every AO technique use the same radius and falloff.
    pub ambient_occlusion: AmbientOcclusion,
}

/// The obscurance falloffs a scene may name (TECHNIQUES.md §6): ρ(L) rising from 0 at L = 0 to
/// 1 at the radius.
pub const AO_FALLOFFS: &[&str] = &["step", "linear", "sqrt", "exp"];

/// The scene's own AO definition; what is not given is chosen where it is used (the radius
/// from the scene's size, the falloff `linear`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AmbientOcclusion {
    /// L_max, world units.
    pub radius: Option<f32>,
    /// One of [`AO_FALLOFFS`].
    pub falloff: Option<String>,
}

/// The AO radius where neither the scene nor the user gives one: this fraction of the
/// scene's bounding-box diagonal (0.7 m in the 14 m default scene).
pub const AO_RADIUS_FRACTION: f32 = 0.05;

impl Scene {
    /// The scene's AO radius: its own, else [`AO_RADIUS_FRACTION`] of its diagonal.
    pub fn ao_radius(&self) -> f32 {
        self.ambient_occlusion
            .radius
            .unwrap_or_else(|| AO_RADIUS_FRACTION * self.bounds_ws().extent().length())
    }

    /// The scene's AO falloff: its own, else `linear`.
    pub fn ao_falloff(&self) -> &str {
        self.ambient_occlusion
            .falloff
            .as_deref()
            .unwrap_or("linear")
    }

    /// The world-space box around every object ([`Aabb::EMPTY`] for a scene without one).
    pub fn bounds_ws(&self) -> Aabb {
        self.objects
            .iter()
            .fold(Aabb::EMPTY, |b, o| b.union(&o.bounds_ws()))
    }

    /// Triangles over all objects (a mesh shared by several objects counts once for each).
    pub fn triangle_count(&self) -> usize {
        self.objects.iter().map(|o| o.mesh.triangle_count()).sum()
    }

    /// All triangles in world space, one after another (for ray tracers and tests).
    pub fn triangles_ws(&self) -> Vec<[Vec3; 3]> {
        let mut out = Vec::with_capacity(self.triangle_count());
        for o in &self.objects {
            out.extend(
                o.mesh
                    .triangles()
                    .map(|t| t.map(|p| o.transform.transform_point3(p))),
            );
        }
        out
    }
}
