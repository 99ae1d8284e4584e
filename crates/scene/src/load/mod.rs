//! Loading scenes from TOML, and meshes from OBJ and glTF 2.0 (one module each).
//!
//! Every error is one line that names the file and, where the parser tells, the line.

pub mod extras;
mod gltf_scene;
mod obj;
mod toml_scene;

use std::path::Path;

use glam::Vec3;

use crate::mesh::Mesh;
use crate::scene::{Camera, Scene};

pub use toml_scene::{BUILTIN_MESHES, parse_scene_toml};

/// A scene or mesh could not be loaded; the message is one line naming the culprit (line
/// breaks inside it, e.g. in a file name a scene gives, shown as `\n` and `\r`: the fuzzer
/// found `mesh = "\n"`).
#[derive(Debug, thiserror::Error)]
#[error("{}", .0.replace('\n', "\\n").replace('\r', "\\r"))]
pub struct SceneError(pub String);

fn err<T>(msg: impl Into<String>) -> Result<T, SceneError> {
    Err(SceneError(msg.into()))
}

thread_local! {
    /// Set while a third-party parser runs inside [`contain_panics`].
    static CONTAINED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs a third-party parser (tobj, gltf) and turns a panic inside it into one error line,
/// `LABEL: malformed WHAT: its parser failed (…)`, printing nothing else. The fuzzers found
/// such panics in both crates on hostile input (an index overflow in tobj, an accessor index
/// out of range in gltf-json's validation). The panic hook is wrapped once: while this
/// thread is inside, it is silent; elsewhere it is the previous one.
fn contain_panics<T>(
    label: &str,
    what: &str,
    f: impl FnOnce() -> Result<T, SceneError>,
) -> Result<T, SceneError> {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !CONTAINED.with(|c| c.get()) {
                previous(info);
            }
        }));
    });
    let was = CONTAINED.with(|c| c.replace(true));
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    CONTAINED.with(|c| c.set(was));
    r.unwrap_or_else(|payload| {
        let why = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic".to_string());
        err(format!(
            "{label}: malformed {what}: its parser failed ({})",
            why.replace('\n', " ")
        ))
    })
}

/// Where a scene comes from, for error messages and relative paths.
pub struct Source<'a> {
    /// Shown in messages: a file path, or `builtin:NAME`.
    pub label: &'a str,
    /// Directory relative mesh paths are resolved against.
    pub dir: &'a Path,
}

/// A whole `.gltf` / `.glb` as a scene (meshes, lights, camera); a panic inside the gltf crate
/// is one error line (`contain_panics`).
pub fn load_gltf_scene(path: &Path) -> Result<Scene, SceneError> {
    let label = path.display().to_string();
    contain_panics(&label, "glTF", || gltf_scene::load_gltf_scene(path))
}

/// Loads a scene from a file: `.toml`, or a whole `.gltf` / `.glb` (meshes, lights, camera).
pub fn load_scene_file(path: &Path) -> Result<Scene, SceneError> {
    let label = path.display().to_string();
    let ext = extension(path);
    if !path.exists() {
        return err(format!("{label}: scene file not found"));
    }
    match ext.as_str() {
        "toml" => {
            let src = std::fs::read_to_string(path)
                .map_err(|e| SceneError(format!("{label}: cannot read: {e}")))?;
            let dir = path.parent().unwrap_or(Path::new("."));
            parse_scene_toml(&src, &Source { label: &label, dir })
        }
        "gltf" | "glb" => load_gltf_scene(path),
        _ => err(format!(
            "{label}: unknown scene file type (expected .toml, .gltf or .glb)"
        )),
    }
}

fn v3(a: [f32; 3]) -> Vec3 {
    Vec3::from_array(a)
}

fn stem(label: &str) -> String {
    let base = label.strip_prefix("builtin:").unwrap_or(label);
    Path::new(base)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| base.to_string())
}

/// [`auto_camera`] for a scene without one, or an error naming the file where its bounds are
/// too large for f32 to place a camera framing them.
fn framing_camera(scene: &Scene, label: &str) -> Result<Camera, SceneError> {
    let b = scene.bounds_ws();
    let c = auto_camera(&b);
    if c.position_ws.is_finite() && c.target_ws.is_finite() {
        Ok(c)
    } else {
        err(format!(
            "{label}: the scene's bounds ({} to {}) are too large to frame a camera in f32; give it one",
            b.min, b.max
        ))
    }
}

/// Refuses a scene whose camera's clip planes, fitted to its bounds, are not finite in f32
/// (a plane 7.7e28 wide: the distance to its far corner overflows, and the export wrote its
/// far plane as JSON null; the fuzzer's find), naming the file.
fn check_clip_planes(scene: &Scene, label: &str) -> Result<(), SceneError> {
    let b = scene.bounds_ws();
    let (near, far) = scene.camera.clip_planes(&b);
    if near.is_finite() && far.is_finite() {
        Ok(())
    } else {
        err(format!(
            "{label}: the scene's bounds ({} to {}) are too large for the camera's clip planes in f32",
            b.min, b.max
        ))
    }
}

/// A camera that frames the given bounds from the front and above.
pub fn auto_camera(bounds: &crate::mesh::Aabb) -> Camera {
    let (c, r) = if bounds.is_empty() {
        (Vec3::ZERO, 1.0)
    } else {
        (bounds.center(), bounds.extent().length().max(1e-3) * 0.5)
    };
    let dist = r / (22.5f32.to_radians()).sin() * 1.1;
    Camera {
        position_ws: c + Vec3::new(0.0, 0.45, 1.0).normalize() * dist,
        target_ws: c,
        up_ws: Vec3::Y,
        fov_y_deg: 45.0,
        near: None,
        far: None,
    }
}

fn extension(p: &Path) -> String {
    p.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

/// Loads one mesh file (all its parts merged, glTF node transforms applied).
pub fn load_mesh_file(path: &Path) -> Result<Mesh, SceneError> {
    let label = path.display().to_string();
    if !path.exists() {
        return err(format!("{label}: mesh file not found"));
    }
    let mut mesh = match extension(path).as_str() {
        "obj" => obj::load_obj(path)?,
        "gltf" | "glb" => {
            let mut all = Mesh::default();
            let prims = contain_panics(&label, "glTF", || gltf_scene::gltf_primitives(path))?;
            for p in prims {
                all.append(&p.baked());
            }
            all
        }
        _ => {
            return err(format!(
                "{label}: unknown mesh file type (expected .obj, .gltf or .glb)"
            ));
        }
    };
    finish_mesh(&mut mesh, &label, true)?;
    Ok(mesh)
}

/// Common clean-up for loaded meshes: finite positions, no degenerate triangles, usable normals
/// (made unit length when `renormalise`; penumbra's own export keeps its normals' bits).
fn finish_mesh(mesh: &mut Mesh, label: &str, renormalise: bool) -> Result<(), SceneError> {
    if let Some(i) = mesh.positions.iter().position(|p| !p.is_finite()) {
        return err(format!(
            "{label}: vertex {} has a non-finite position",
            i + 1
        ));
    }
    mesh.remove_degenerate_triangles();
    if mesh.triangle_count() == 0 {
        return err(format!("{label}: mesh has no triangles"));
    }
    let normals_ok = mesh.normals.len() == mesh.positions.len()
        && mesh
            .normals
            .iter()
            .all(|n| n.is_finite() && n.length_squared() > 1e-12);
    if normals_ok {
        for n in mesh.normals.iter_mut().filter(|_| renormalise) {
            *n = n.normalize();
        }
    } else {
        mesh.compute_smooth_normals();
    }
    Ok(())
}
