//! What penumbra knows about a scene that glTF cannot say: the scene's `extras.penumbra`,
//! written by [`crate::export`] and read back by the glTF loader (here, beside the loader, so
//! that the export depends on the loader and not the other way round).

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::scene::{Camera, Light, LightKind};

/// The key under the scene's `extras` that holds [`PenumbraExtras`].
pub const EXTRAS_KEY: &str = "penumbra";

/// What penumbra knows about a scene that glTF cannot say (the scene's `extras.penumbra`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PenumbraExtras {
    /// Format version of this object (1).
    pub version: u32,
    /// The scene's name ([`crate::Scene::name`]).
    pub name: String,
    /// The unshadowed ambient level ([`crate::Scene::ambient`]).
    pub ambient: f32,
    /// L_max; `None`: 5 % of the scene's diagonal.
    pub ao_radius: Option<f32>,
    /// step, linear, sqrt or exp; `None`: linear.
    pub ao_falloff: Option<String>,
    /// The exact camera (glTF's own holds only what its perspective camera can say).
    pub camera: CameraExtras,
    /// In the order of the glTF's lights (`KHR_lights_punctual.lights`).
    pub lights: Vec<LightExtras>,
    /// Object names, in the order of the glTF's primitives (one per object).
    pub objects: Vec<String>,
}

/// The camera exactly as penumbra holds it ([`Camera`]), world space.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CameraExtras {
    /// The eye.
    pub position: [f32; 3],
    /// The point looked at.
    pub target: [f32; 3],
    /// The direction that appears upwards in the image.
    pub up: [f32; 3],
    /// Vertical field of view, degrees.
    pub fov_y_deg: f32,
    /// `None`: fitted to the scene (what the glTF camera's znear/zfar hold is the fit).
    pub near: Option<f32>,
    /// `None`: fitted to the scene, as `near`.
    pub far: Option<f32>,
}

/// One light exactly as penumbra holds it ([`Light`]), world space.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LightExtras {
    /// point, spot or directional.
    pub kind: String,
    /// Point and spot: the emitter's centre.
    pub position: [f32; 3],
    /// The direction the light travels (unit).
    pub direction: [f32; 3],
    /// Point and spot: the emitter sphere's radius (0: a hard point light).
    pub radius: f32,
    /// Directional: the sun's angular radius in degrees.
    pub angular_radius_deg: f32,
    /// Spot: the cone's half-angle in degrees (full intensity inside 0.8 of it).
    pub cone_angle_deg: f32,
    /// Irradiance at normal incidence (no distance falloff).
    pub intensity: f32,
    /// Linear RGB.
    pub color: [f32; 3],
}

impl CameraExtras {
    /// The extras that record `c`.
    pub(crate) fn of(c: &Camera) -> CameraExtras {
        CameraExtras {
            position: c.position_ws.to_array(),
            target: c.target_ws.to_array(),
            up: c.up_ws.to_array(),
            fov_y_deg: c.fov_y_deg,
            near: c.near,
            far: c.far,
        }
    }
    /// The camera they record, as it was exported.
    pub(crate) fn camera(&self) -> Camera {
        Camera {
            position_ws: Vec3::from_array(self.position),
            target_ws: Vec3::from_array(self.target),
            up_ws: Vec3::from_array(self.up),
            fov_y_deg: self.fov_y_deg,
            near: self.near,
            far: self.far,
        }
    }
}

impl LightExtras {
    /// The extras that record `l`.
    pub(crate) fn of(l: &Light) -> LightExtras {
        LightExtras {
            kind: l.kind.name().to_string(),
            position: l.position_ws.to_array(),
            direction: l.direction_ws.to_array(),
            radius: l.radius,
            angular_radius_deg: l.angular_radius_deg,
            cone_angle_deg: l.cone_angle_deg,
            intensity: l.intensity,
            color: l.color.to_array(),
        }
    }
    /// The light, or None when `kind` is not one penumbra knows.
    pub fn light(&self) -> Option<Light> {
        let kind = match self.kind.as_str() {
            "point" => LightKind::Point,
            "spot" => LightKind::Spot,
            "directional" => LightKind::Directional,
            _ => return None,
        };
        Some(Light {
            kind,
            position_ws: Vec3::from_array(self.position),
            direction_ws: Vec3::from_array(self.direction),
            radius: self.radius,
            angular_radius_deg: self.angular_radius_deg,
            cone_angle_deg: self.cone_angle_deg,
            intensity: self.intensity,
            color: Vec3::from_array(self.color),
        })
    }
    /// Every value finite and in range (a hand-edited file is checked before it is used).
    pub fn is_valid(&self) -> bool {
        let finite = self
            .position
            .iter()
            .chain(&self.direction)
            .chain(&self.color)
            .chain(&[
                self.radius,
                self.angular_radius_deg,
                self.cone_angle_deg,
                self.intensity,
            ])
            .all(|v| v.is_finite());
        finite
            && self.radius >= 0.0
            && self.angular_radius_deg >= 0.0
            && self.intensity >= 0.0
            && Vec3::from_array(self.direction).length_squared() > 0.0
    }
}
