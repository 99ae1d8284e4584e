//! The viewer's camera: an orbit around a target point (yaw about the scene camera's up
//! axis, pitch above its horizon, a distance), which the mouse turns, zooms and pans and the
//! keyboard flies. It converts to and from the scene's [`Camera`] exactly enough that an
//! untouched viewer draws the scene's own view.

use glam::Vec3;
use penumbra_scene::{Aabb, Camera};

/// Radians of orbit per point of mouse drag.
pub const ORBIT_RAD_PER_POINT: f32 = 0.008;
/// Scroll zoom: the distance is multiplied by `exp(-ZOOM_PER_POINT × scroll)` (scroll in
/// points, positive away from the user = closer).
pub const ZOOM_PER_POINT: f32 = 0.0025;
/// Fly speed in scene diagonals per second.
pub const FLY_DIAGONALS_PER_S: f32 = 0.35;
/// Pitch stays this far from the poles (radians), where the orbit's frame degenerates.
const POLE_MARGIN: f32 = 0.02;

/// The viewer's camera as an orbit: the eye at `distance` from `target` in the direction
/// given by `yaw` and `pitch` about `up`, looking at the target. World units and radians
/// throughout; [`Orbit::camera`] turns it into the scene's [`Camera`] the renderer draws.
#[derive(Clone, Debug, PartialEq)]
pub struct Orbit {
    /// The point the eye orbits and looks at (world space).
    pub target: Vec3,
    /// The world's up for the orbit (the scene camera's up, normalised).
    pub up: Vec3,
    /// Angle about `up` of the eye's offset from the target (radians).
    pub yaw: f32,
    /// Angle of that offset above the plane normal to `up` (radians).
    pub pitch: f32,
    /// From the target to the eye (world units, positive).
    pub distance: f32,
    /// Vertical field of view (degrees), the scene camera's.
    pub(crate) fov_y_deg: f32,
    /// The scene camera's near plane (world units), if it sets one.
    pub(crate) near: Option<f32>,
    /// The scene camera's far plane (world units), if it sets one.
    pub(crate) far: Option<f32>,
    /// The camera it was made from, until it moves: an untouched viewer draws (and scores)
    /// exactly the scene's view, not its float round trip.
    pub exact: Option<Camera>,
}

/// Two unit vectors that, with `up`, make a right-handed frame (the orbit's yaw 0 and 90°).
fn horizon(up: Vec3) -> (Vec3, Vec3) {
    let e1 = up.any_orthonormal_vector();
    (e1, up.cross(e1))
}

impl Orbit {
    /// The orbit of the scene camera `c`: its target, its up (normalised, `+Y` if it is zero)
    /// and the eye's offset as yaw, pitch and distance; it draws `c` exactly until it moves.
    pub(crate) fn from_camera(c: &Camera) -> Orbit {
        let up = c.up_ws.normalize_or(Vec3::Y);
        let d = c.position_ws - c.target_ws;
        let distance = d.length().max(1e-6);
        let (e1, e2) = horizon(up);
        let pitch = (d.dot(up) / distance).clamp(-1.0, 1.0).asin();
        let yaw = d.dot(e2).atan2(d.dot(e1));
        Orbit {
            target: c.target_ws,
            up,
            yaw,
            pitch,
            distance,
            fov_y_deg: c.fov_y_deg,
            near: c.near,
            far: c.far,
            exact: Some(c.clone()),
        }
    }

    /// Unit vector from the target to the eye.
    pub fn offset_dir(&self) -> Vec3 {
        let (e1, e2) = horizon(self.up);
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        (e1 * cy + e2 * sy) * cp + self.up * sp
    }

    /// The eye's position (world space): the scene camera's own while untouched.
    fn eye(&self) -> Vec3 {
        match &self.exact {
            Some(c) => c.position_ws,
            None => self.target + self.offset_dir() * self.distance,
        }
    }

    /// The scene [`Camera`] for this orbit, as the renderer and the truth take it (the one it
    /// was made from, unchanged, while untouched).
    pub fn camera(&self) -> Camera {
        if let Some(c) = &self.exact {
            return c.clone();
        }
        Camera {
            position_ws: self.eye(),
            target_ws: self.target,
            up_ws: self.up,
            fov_y_deg: self.fov_y_deg,
            near: self.near,
            far: self.far,
        }
    }

    /// Camera-space right and up (unit, world space).
    fn screen_axes(&self) -> (Vec3, Vec3) {
        let fwd = -self.offset_dir();
        let right = fwd.cross(self.up).normalize_or(Vec3::X);
        (right, right.cross(fwd))
    }

    /// A drag of (`dx`, `dy`) points turns the eye about the target: right drags turn the
    /// scene right (the eye goes left), down drags raise the eye.
    pub fn rotate(&mut self, dx: f32, dy: f32) {
        self.exact = None;
        self.yaw -= dx * ORBIT_RAD_PER_POINT;
        let lim = std::f32::consts::FRAC_PI_2 - POLE_MARGIN;
        self.pitch = (self.pitch + dy * ORBIT_RAD_PER_POINT).clamp(-lim, lim);
    }

    /// Scrolling `points` (positive: away from the user) moves the eye towards the target.
    pub fn zoom(&mut self, points: f32) {
        self.exact = None;
        self.distance = (self.distance * (-ZOOM_PER_POINT * points).exp()).max(1e-4);
    }

    /// A pan drag of (`dx`, `dy`) points in a view `view_h_points` high moves target and eye
    /// together so that the point under the cursor at the target's depth follows it.
    pub fn pan(&mut self, dx: f32, dy: f32, view_h_points: f32) {
        self.exact = None;
        let (right, up) = self.screen_axes();
        let half_h = self.distance * (self.fov_y_deg.to_radians() * 0.5).tan();
        let per_point = 2.0 * half_h / view_h_points.max(1.0);
        self.target += (-right * dx + up * dy) * per_point;
    }

    /// Flies eye and target by `local` (x right, y up, z forward) × `speed` world units.
    pub fn fly(&mut self, local: Vec3, speed: f32) {
        self.exact = None;
        let (right, up) = self.screen_axes();
        let fwd = -self.offset_dir();
        self.target += (right * local.x + up * local.y + fwd * local.z) * speed;
    }

    /// Frames `bounds`: the target at its centre, the distance at which its bounding sphere
    /// fits the vertical field of view; the direction is kept.
    pub fn frame(&mut self, bounds: &Aabb) {
        self.exact = None;
        let centre = (bounds.min + bounds.max) * 0.5;
        let radius = ((bounds.max - bounds.min).length() * 0.5).max(1e-3);
        self.target = centre;
        self.distance = radius / (self.fov_y_deg.to_radians() * 0.5).sin();
    }

    /// The camera as a scene file's `[camera]` block.
    pub fn toml(&self) -> String {
        let (e, t, u) = (self.eye(), self.target, self.up);
        let mut s = format!(
            "[camera]\nposition = [{:.4}, {:.4}, {:.4}]\ntarget = [{:.4}, {:.4}, {:.4}]\nup = [{:.4}, {:.4}, {:.4}]\nfov_y_deg = {:.3}\n",
            e.x, e.y, e.z, t.x, t.y, t.z, u.x, u.y, u.z, self.fov_y_deg
        );
        if let Some(n) = self.near {
            s += &format!("near = {n}\n");
        }
        if let Some(f) = self.far {
            s += &format!("far = {f}\n");
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cam() -> Camera {
        Camera {
            position_ws: Vec3::new(3.0, 4.0, 5.0),
            target_ws: Vec3::new(0.0, 1.0, 0.0),
            up_ws: Vec3::Y,
            fov_y_deg: 45.0,
            near: None,
            far: None,
        }
    }

    #[test]
    fn a_camera_round_trips() {
        let c = Orbit::from_camera(&cam()).camera();
        assert!((c.position_ws - cam().position_ws).length() < 1e-5);
        assert_eq!(c.target_ws, cam().target_ws);
    }

    #[test]
    fn rotating_keeps_the_distance_and_zoom_scales_it() {
        let mut o = Orbit::from_camera(&cam());
        let d0 = o.distance;
        o.rotate(100.0, -40.0);
        assert!(((o.eye() - o.target).length() - d0).abs() < 1e-4);
        o.zoom(200.0);
        // exp(-0.0025 × 200) = e^-0.5
        assert!((o.distance - d0 * (-0.5f32).exp()).abs() < 1e-4);
    }

    #[test]
    fn a_quarter_turn_of_yaw_is_a_quarter_turn_about_up() {
        let mut o = Orbit::from_camera(&cam());
        let before = o.eye() - o.target;
        o.rotate(-std::f32::consts::FRAC_PI_2 / ORBIT_RAD_PER_POINT, 0.0);
        let after = o.eye() - o.target;
        let flat = |v: Vec3| Vec3::new(v.x, 0.0, v.z);
        assert!(flat(before).dot(flat(after)).abs() < 1e-3);
        assert!((before.y - after.y).abs() < 1e-4);
    }

    #[test]
    fn framing_fits_the_bounding_sphere() {
        let mut o = Orbit::from_camera(&cam());
        let b = Aabb {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        };
        o.frame(&b);
        assert_eq!(o.target, Vec3::ZERO);
        let r = 3f32.sqrt();
        assert!((o.distance - r / 22.5f32.to_radians().sin()).abs() < 1e-4);
    }
}
