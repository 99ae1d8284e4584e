//! The TOML scene format: its keys (`SceneFile` and the `*Def` structs, documented in the
//! README) and how a parsed file becomes a [`Scene`].

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat4, Quat, Vec3};
use serde::{Deserialize, Serialize};

use super::{
    SceneError, Source, auto_camera, check_clip_planes, err, extension, framing_camera,
    load_mesh_file, stem, v3,
};
use crate::mesh::Mesh;
use crate::scene::{AO_FALLOFFS, AmbientOcclusion, Camera, Light, LightKind, Object, Scene};

/// Built-in mesh names usable as `mesh = "..."` in a scene file.
pub const BUILTIN_MESHES: &[&str] = &["plane", "box", "sphere", "torus", "cylinder"];

// --- the TOML format -------------------------------------------------------------------------

/// A whole scene file: its top-level keys, `[camera]`, `[[light]]`s, `[[object]]`s and
/// `[ambient_occlusion]`.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SceneFile {
    pub name: Option<String>,
    /// Ambient light level, default 0.15.
    pub ambient: Option<f32>,
    pub camera: Option<CameraDef>,
    #[serde(default, rename = "light")]
    pub lights: Vec<LightDef>,
    #[serde(default, rename = "object")]
    pub objects: Vec<ObjectDef>,
    pub ambient_occlusion: Option<AmbientOcclusionDef>,
}

/// `[ambient_occlusion]`: the scene's AO radius (world units) and falloff.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct AmbientOcclusionDef {
    pub radius: Option<f32>,
    pub falloff: Option<String>,
}

/// `[camera]`: position and target are required; field of view 45°, up +y, near and far
/// fitted to the scene where left out.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CameraDef {
    pub position: [f32; 3],
    pub target: [f32; 3],
    pub fov_y_deg: Option<f32>,
    pub up: Option<[f32; 3]>,
    pub near: Option<f32>,
    pub far: Option<f32>,
}

/// A light's `kind`: `point`, `spot` or `directional`.
#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum LightKindDef {
    Point,
    Spot,
    Directional,
}

/// One `[[light]]`: which keys a kind needs is checked when the scene is built.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LightDef {
    pub kind: LightKindDef,
    pub position: Option<[f32; 3]>,
    pub direction: Option<[f32; 3]>,
    pub radius: Option<f32>,
    pub angular_radius_deg: Option<f32>,
    pub cone_angle_deg: Option<f32>,
    pub intensity: Option<f32>,
    pub color: Option<[f32; 3]>,
}

/// One `[[object]]`: a built-in solid or a mesh file, placed by scale, then rotation about y,
/// then translation.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ObjectDef {
    /// A name in [`BUILTIN_MESHES`], or a .obj/.gltf/.glb path relative to the scene file.
    pub mesh: String,
    pub name: Option<String>,
    /// Built-in solids only: plane `[x, z]`, box `[x, y, z]`, sphere `[radius]`, torus
    /// `[major, minor]`, cylinder `[radius, height]`; trailing values may be left out.
    pub size: Option<Vec<f32>>,
    /// Mesh files only: the largest extent becomes `fit`, centred on x = z = 0, lowest point
    /// at y = 0 (before `scale`).
    pub fit: Option<f32>,
    pub scale: Option<f32>,
    pub rotate_y_deg: Option<f32>,
    pub translate: Option<[f32; 3]>,
    pub color: Option<[f32; 3]>,
    /// Box faces split into tiles × tiles quads (walls of a room want a finer mesh).
    pub tiles: Option<u32>,
}

/// Parses a TOML scene. Numbers must be finite; unknown keys are errors.
pub fn parse_scene_toml(src: &str, source: &Source) -> Result<Scene, SceneError> {
    let label = source.label;
    let file: SceneFile = toml::from_str(src).map_err(|e| toml_error(label, src, &e))?;
    // toml accepts `nan` and `inf`: reject them with the key's path.
    let table: toml::Table = toml::from_str(src).map_err(|e| toml_error(label, src, &e))?;
    check_finite(&toml::Value::Table(table), &mut String::new())
        .map_err(|path| SceneError(format!("{label}: {path}: not a finite number")))?;
    build_scene(file, source)
}

fn toml_error(label: &str, src: &str, e: &toml::de::Error) -> SceneError {
    let msg = e.message().trim().replace('\n', " ");
    match e.span() {
        Some(span) => {
            let line = src[..span.start.min(src.len())].matches('\n').count() + 1;
            SceneError(format!("{label}:{line}: {msg}"))
        }
        None => SceneError(format!("{label}: {msg}")),
    }
}

fn check_finite(v: &toml::Value, path: &mut String) -> Result<(), String> {
    match v {
        // Scene numbers are f32: a finite f64 past f32's range would become infinite.
        toml::Value::Float(f) if !f.is_finite() || f.abs() > f32::MAX as f64 => Err(path.clone()),
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                let len = path.len();
                path.push_str(&format!("[{i}]"));
                check_finite(x, path)?;
                path.truncate(len);
            }
            Ok(())
        }
        toml::Value::Table(t) => {
            for (k, x) in t {
                let len = path.len();
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
                check_finite(x, path)?;
                path.truncate(len);
            }
            Ok(())
        }
        _ => Ok(()),
    }
}

fn build_scene(file: SceneFile, source: &Source) -> Result<Scene, SceneError> {
    let label = source.label;
    let mut cache: HashMap<PathBuf, Arc<Mesh>> = HashMap::new();
    let mut objects = Vec::new();
    for (i, o) in file.objects.iter().enumerate() {
        let what = format!("{label}: object[{i}]");
        objects.push(build_object(o, &what, source.dir, &mut cache)?);
    }
    if objects.is_empty() {
        return err(format!("{label}: the scene has no [[object]]"));
    }

    let mut lights = Vec::new();
    for (i, l) in file.lights.iter().enumerate() {
        lights.push(build_light(l, &format!("{label}: light[{i}]"))?);
    }

    let ambient = file.ambient.unwrap_or(0.15);
    if ambient < 0.0 {
        return err(format!("{label}: ambient must be >= 0, got {ambient}"));
    }
    let ambient_occlusion = build_ao(file.ambient_occlusion.as_ref(), label)?;
    let mut scene = Scene {
        name: file.name.clone().unwrap_or_else(|| stem(label)),
        objects,
        lights,
        camera: auto_camera(&crate::mesh::Aabb::EMPTY),
        ambient,
        ambient_occlusion,
    };
    scene.camera = match &file.camera {
        Some(c) => build_camera(c, &format!("{label}: camera"))?,
        None => framing_camera(&scene, label)?,
    };
    check_clip_planes(&scene, label)?;
    Ok(scene)
}

fn build_ao(d: Option<&AmbientOcclusionDef>, label: &str) -> Result<AmbientOcclusion, SceneError> {
    let Some(d) = d else {
        return Ok(AmbientOcclusion::default());
    };
    if let Some(r) = d.radius
        && !(r.is_finite() && r > 0.0)
    {
        return err(format!(
            "{label}: [ambient_occlusion] radius must be a positive distance, got {r}"
        ));
    }
    if let Some(f) = &d.falloff
        && !AO_FALLOFFS.contains(&f.as_str())
    {
        return err(format!(
            "{label}: [ambient_occlusion] falloff \"{f}\": valid falloffs are {}",
            AO_FALLOFFS.join(", ")
        ));
    }
    Ok(AmbientOcclusion {
        radius: d.radius,
        falloff: d.falloff.clone(),
    })
}

fn build_camera(c: &CameraDef, what: &str) -> Result<Camera, SceneError> {
    let fov = c.fov_y_deg.unwrap_or(45.0);
    if !(fov > 0.0 && fov < 179.0) {
        return err(format!("{what}: fov_y_deg must be in (0, 179), got {fov}"));
    }
    if v3(c.position).distance(v3(c.target)) < 1e-6 {
        return err(format!("{what}: position and target coincide"));
    }
    let up = c.up.map(v3).unwrap_or(Vec3::Y);
    if up.length() < 1e-6 {
        return err(format!("{what}: up must not be zero"));
    }
    if let (Some(n), Some(f)) = (c.near, c.far)
        && !(n > 0.0 && f > n)
    {
        return err(format!(
            "{what}: need 0 < near < far, got near {n}, far {f}"
        ));
    }
    if c.near.is_some_and(|n| n <= 0.0) {
        return err(format!("{what}: near must be > 0"));
    }
    Ok(Camera {
        position_ws: v3(c.position),
        target_ws: v3(c.target),
        up_ws: up.normalize(),
        fov_y_deg: fov,
        near: c.near,
        far: c.far,
    })
}

fn build_light(l: &LightDef, what: &str) -> Result<Light, SceneError> {
    let kind = match l.kind {
        LightKindDef::Point => LightKind::Point,
        LightKindDef::Spot => LightKind::Spot,
        LightKindDef::Directional => LightKind::Directional,
    };
    let need = |v: Option<[f32; 3]>, key: &str| -> Result<Vec3, SceneError> {
        v.map(v3)
            .ok_or_else(|| SceneError(format!("{what}: a {} light needs `{key}`", kind.name())))
    };
    let position = match kind {
        LightKind::Directional => Vec3::ZERO,
        _ => need(l.position, "position")?,
    };
    let direction = match kind {
        LightKind::Point => Vec3::NEG_Y,
        _ => need(l.direction, "direction")?,
    };
    if direction.length() < 1e-6 {
        return err(format!("{what}: direction must not be zero"));
    }
    // A component near f32's limit is finite, but its square is not: the length overflows and
    // `normalize` gives the zero vector (the fuzzer's find: z = -7.7e28, whose sun the export
    // placed at a null translation). `try_normalize` refuses both that and NaN.
    let Some(direction) = direction.try_normalize() else {
        return err(format!(
            "{what}: direction is too large to normalise in f32"
        ));
    };
    let radius = l.radius.unwrap_or(0.0);
    let angular = l.angular_radius_deg.unwrap_or(0.0);
    let cone = l.cone_angle_deg.unwrap_or(30.0);
    let intensity = l.intensity.unwrap_or(1.0);
    let color = l.color.map(v3).unwrap_or(Vec3::ONE);
    if radius < 0.0 {
        return err(format!("{what}: radius must be >= 0, got {radius}"));
    }
    if !(0.0..45.0).contains(&angular) {
        return err(format!(
            "{what}: angular_radius_deg must be in [0, 45), got {angular}"
        ));
    }
    if !(cone > 0.0 && cone < 90.0) {
        return err(format!(
            "{what}: cone_angle_deg must be in (0, 90), got {cone}"
        ));
    }
    if intensity < 0.0 || color.min_element() < 0.0 {
        return err(format!("{what}: intensity and color must be >= 0"));
    }
    Ok(Light {
        kind,
        position_ws: position,
        direction_ws: direction,
        radius,
        angular_radius_deg: angular,
        cone_angle_deg: cone,
        intensity,
        color,
    })
}

fn build_object(
    o: &ObjectDef,
    what: &str,
    dir: &Path,
    cache: &mut HashMap<PathBuf, Arc<Mesh>>,
) -> Result<Object, SceneError> {
    let size = o.size.clone().unwrap_or_default();
    if size.iter().any(|s| *s <= 0.0) {
        return err(format!("{what}: size must be > 0, got {size:?}"));
    }
    let is_file = !BUILTIN_MESHES.contains(&o.mesh.as_str());
    let mesh = if is_file {
        file_mesh(o, &size, what, dir, cache)?
    } else {
        builtin_mesh(o, &size, what)?
    };
    let fit = fit_transform(o.fit, is_file, &mesh, what)?;
    let scale = o.scale.unwrap_or(1.0);
    if scale <= 0.0 {
        return err(format!("{what}: scale must be > 0, got {scale}"));
    }
    let transform = Mat4::from_scale_rotation_translation(
        Vec3::splat(scale),
        Quat::from_rotation_y(o.rotate_y_deg.unwrap_or(0.0).to_radians()),
        o.translate.map(v3).unwrap_or(Vec3::ZERO),
    ) * fit;
    let color = o.color.map(v3).unwrap_or(Vec3::splat(0.8));
    if color.min_element() < 0.0 {
        return err(format!("{what}: color must be >= 0"));
    }
    Ok(Object {
        name: o.name.clone().unwrap_or_else(|| o.mesh.clone()),
        mesh,
        transform,
        color,
    })
}

/// A built-in solid from its `size` values (defaults where they are left out).
fn builtin_mesh(o: &ObjectDef, size: &[f32], what: &str) -> Result<Arc<Mesh>, SceneError> {
    let get = |i: usize, default: f32| size.get(i).copied().unwrap_or(default);
    let want = |n: usize| -> Result<(), SceneError> {
        if size.len() > n {
            return err(format!(
                "{what}: mesh \"{}\" takes at most {n} size values, got {}",
                o.mesh,
                size.len()
            ));
        }
        Ok(())
    };
    let tiles = o.tiles.unwrap_or(1).clamp(1, 256);
    let mesh = match o.mesh.as_str() {
        "plane" => {
            want(2)?;
            Mesh::plane(get(0, 10.0), get(1, get(0, 10.0)), tiles)
        }
        "box" => {
            want(3)?;
            let s = get(0, 1.0);
            Mesh::cuboid(Vec3::new(s, get(1, s), get(2, s)), tiles)
        }
        "sphere" => {
            want(1)?;
            Mesh::sphere(get(0, 0.5), 48, 24)
        }
        "torus" => {
            want(2)?;
            let major = get(0, 0.5);
            let minor = get(1, major * 0.3);
            if minor >= major {
                return err(format!("{what}: torus minor radius must be < major radius"));
            }
            Mesh::torus(major, minor, 64, 24)
        }
        _ => {
            want(2)?;
            Mesh::cylinder(get(0, 0.5), get(1, 1.0), 48)
        }
    };
    Ok(Arc::new(mesh))
}

/// A mesh file relative to the scene's folder, loaded once however many objects use it.
fn file_mesh(
    o: &ObjectDef,
    size: &[f32],
    what: &str,
    dir: &Path,
    cache: &mut HashMap<PathBuf, Arc<Mesh>>,
) -> Result<Arc<Mesh>, SceneError> {
    let file = o.mesh.as_str();
    let ext = extension(Path::new(file));
    if !matches!(ext.as_str(), "obj" | "gltf" | "glb") {
        return err(format!(
            "{what}: mesh \"{file}\" is neither a built-in ({}) nor a .obj/.gltf/.glb file",
            BUILTIN_MESHES.join(", ")
        ));
    }
    if !size.is_empty() {
        return err(format!(
            "{what}: `size` applies to built-in meshes only; use `fit` or `scale` for files"
        ));
    }
    let path = dir.join(file);
    if let Some(m) = cache.get(&path) {
        return Ok(m.clone());
    }
    let m = Arc::new(load_mesh_file(&path)?);
    cache.insert(path, m.clone());
    Ok(m)
}

/// `fit = f`: the mesh file's largest extent becomes `f`, centred on x = z = 0, lowest point
/// at y = 0.
fn fit_transform(
    fit: Option<f32>,
    is_file: bool,
    mesh: &Mesh,
    what: &str,
) -> Result<Mat4, SceneError> {
    match (fit, is_file) {
        (Some(f), true) => {
            if f <= 0.0 {
                return err(format!("{what}: fit must be > 0, got {f}"));
            }
            let b = mesh.bounds();
            let ext = b.extent().max_element();
            if ext <= 0.0 {
                return err(format!("{what}: mesh has no extent, cannot fit it"));
            }
            let s = f / ext;
            Ok(Mat4::from_scale(Vec3::splat(s))
                * Mat4::from_translation(Vec3::new(-b.center().x, -b.min.y, -b.center().z)))
        }
        (Some(_), false) => err(format!("{what}: `fit` applies to mesh files only")),
        (None, _) => Ok(Mat4::IDENTITY),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(src: &str) -> Result<Scene, SceneError> {
        parse_scene_toml(
            src,
            &Source {
                label: "t.toml",
                dir: Path::new("."),
            },
        )
    }

    const BRIEF_EXAMPLE: &str = r#"
[camera]
position = [0.0, 2.0, 6.0]
target = [0.0, 0.5, 0.0]
fov_y_deg = 45.0

[[light]]
kind = "point"
position = [2.0, 5.0, 2.0]
direction = [0.0, -1.0, 0.0]
radius = 0.2
angular_radius_deg = 0.27
intensity = 1.0
color = [1.0, 1.0, 1.0]

[[object]]
mesh = "plane"
size = [10.0, 10.0]
scale = 1.0
rotate_y_deg = 0.0
translate = [0.0, 0.0, 0.0]
color = [0.8, 0.8, 0.8]

[[object]]
mesh = "box"
size = [1.0, 2.0, 3.0]
translate = [0.0, 1.0, 0.0]
rotate_y_deg = 90.0
"#;

    #[test]
    fn the_documented_keys_load() {
        let s = parse(BRIEF_EXAMPLE).expect("example scene");
        assert_eq!(s.objects.len(), 2);
        assert_eq!(s.lights[0].kind, LightKind::Point);
        assert_eq!(s.lights[0].radius, 0.2);
        let b = s.objects[1].bounds_ws();
        // Rotated by 90 degrees about y: x and z extents swap.
        assert!((b.extent() - Vec3::new(3.0, 2.0, 1.0)).abs().max_element() < 1e-5);
        assert!((b.min.y - 0.0).abs() < 1e-6);
    }

    #[test]
    fn bad_scenes_name_the_culprit() {
        let e = parse("[camera]\nposition = [0, 1\n").unwrap_err().0;
        assert!(e.starts_with("t.toml:2:"), "{e}");
        let e = parse(&BRIEF_EXAMPLE.replace("radius = 0.2", "radius = nan"))
            .unwrap_err()
            .0;
        assert!(e.contains("light[0].radius") && e.contains("finite"), "{e}");
        let e = parse(&BRIEF_EXAMPLE.replace("intensity = 1.0", "intensity = inf"))
            .unwrap_err()
            .0;
        assert!(e.contains("light[0].intensity"), "{e}");
        let e = parse(&BRIEF_EXAMPLE.replace("\"point\"", "\"laser\""))
            .unwrap_err()
            .0;
        assert!(e.contains("laser") && e.contains("directional"), "{e}");
        let e = parse(&BRIEF_EXAMPLE.replace("fov_y_deg", "fov"))
            .unwrap_err()
            .0;
        assert!(e.contains("fov"), "{e}");
        let e = parse(&BRIEF_EXAMPLE.replace("\"box\"", "\"cube\""))
            .unwrap_err()
            .0;
        assert!(e.contains("object[1]") && e.contains("cylinder"), "{e}");
        let e = parse(&BRIEF_EXAMPLE.replace("\"box\"\nsize = [1.0, 2.0, 3.0]", "\"missing.obj\""))
            .unwrap_err()
            .0;
        assert!(e.contains("missing.obj") && e.contains("not found"), "{e}");
        let e = parse("").unwrap_err().0;
        assert!(e.contains("no [[object]]"), "{e}");
        let ao = |table: &str| parse(&format!("[ambient_occlusion]\n{table}\n{BRIEF_EXAMPLE}"));
        let e = ao("falloff = \"cubic\"").unwrap_err().0;
        assert!(
            e.contains("[ambient_occlusion] falloff") && e.contains("sqrt"),
            "{e}"
        );
        let e = ao("radius = -1.0").unwrap_err().0;
        assert!(e.contains("[ambient_occlusion] radius"), "{e}");
        let e = ao("radius = 0.5\nextent = 2").unwrap_err().0;
        assert!(e.contains("extent"), "{e}");
    }

    /// A scene's `[ambient_occlusion]` is its AO definition; a scene without one leaves both
    /// parts to the user of it.
    #[test]
    fn a_scene_defines_its_ambient_occlusion() {
        let s = parse(&format!(
            "[ambient_occlusion]\nradius = 0.4\nfalloff = \"sqrt\"\n{BRIEF_EXAMPLE}"
        ))
        .expect("scene");
        assert_eq!(s.ambient_occlusion.radius, Some(0.4));
        assert_eq!(s.ambient_occlusion.falloff.as_deref(), Some("sqrt"));
        let plain = parse(BRIEF_EXAMPLE).expect("scene");
        assert_eq!(plain.ambient_occlusion, AmbientOcclusion::default());
    }
}
