//! Loading scenes from TOML, and meshes from OBJ and glTF 2.0.
//!
//! Every error is one line that names the file and, where the parser tells, the line.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat4, Quat, Vec3};
use serde::{Deserialize, Serialize};

use crate::mesh::Mesh;
use crate::scene::{Camera, Light, LightKind, Object, Scene};

/// A scene or mesh could not be loaded; the message is one line naming the culprit.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct SceneError(pub String);

fn err<T>(msg: impl Into<String>) -> Result<T, SceneError> {
    Err(SceneError(msg.into()))
}

/// Built-in mesh names usable as `mesh = "..."` in a scene file.
pub const BUILTIN_MESHES: &[&str] = &["plane", "box", "sphere", "torus", "cylinder"];

// --- the TOML format -------------------------------------------------------------------------

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    pub name: Option<String>,
    /// Ambient light level, default 0.15.
    pub ambient: Option<f32>,
    pub camera: Option<CameraDef>,
    #[serde(default, rename = "light")]
    pub lights: Vec<LightDef>,
    #[serde(default, rename = "object")]
    pub objects: Vec<ObjectDef>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CameraDef {
    pub position: [f32; 3],
    pub target: [f32; 3],
    pub fov_y_deg: Option<f32>,
    pub up: Option<[f32; 3]>,
    pub near: Option<f32>,
    pub far: Option<f32>,
}

#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LightKindDef {
    Point,
    Spot,
    Directional,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LightDef {
    pub kind: LightKindDef,
    pub position: Option<[f32; 3]>,
    pub direction: Option<[f32; 3]>,
    pub radius: Option<f32>,
    pub angular_radius_deg: Option<f32>,
    pub cone_angle_deg: Option<f32>,
    pub intensity: Option<f32>,
    pub color: Option<[f32; 3]>,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectDef {
    pub mesh: String,
    pub name: Option<String>,
    pub size: Option<Vec<f32>>,
    pub fit: Option<f32>,
    pub scale: Option<f32>,
    pub rotate_y_deg: Option<f32>,
    pub translate: Option<[f32; 3]>,
    pub color: Option<[f32; 3]>,
    /// Box faces split into tiles × tiles quads (walls of a room want a finer mesh).
    pub tiles: Option<u32>,
}

/// Where a scene comes from, for error messages and relative paths.
pub struct Source<'a> {
    /// Shown in messages: a file path, or `builtin:NAME`.
    pub label: &'a str,
    /// Directory relative mesh paths are resolved against.
    pub dir: &'a Path,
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
        toml::Value::Float(f) if !f.is_finite() => Err(path.clone()),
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

fn v3(a: [f32; 3]) -> Vec3 {
    Vec3::from_array(a)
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
    let mut scene = Scene {
        name: file.name.clone().unwrap_or_else(|| stem(label)),
        objects,
        lights,
        camera: auto_camera(&crate::mesh::Aabb::EMPTY),
        ambient,
    };
    scene.camera = match &file.camera {
        Some(c) => build_camera(c, &format!("{label}: camera"))?,
        None => auto_camera(&scene.bounds_ws()),
    };
    Ok(scene)
}

fn stem(label: &str) -> String {
    let base = label.strip_prefix("builtin:").unwrap_or(label);
    Path::new(base)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| base.to_string())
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
        direction_ws: direction.normalize(),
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
    let is_file = !BUILTIN_MESHES.contains(&o.mesh.as_str());
    let mesh: Arc<Mesh> = match o.mesh.as_str() {
        "plane" => {
            want(2)?;
            Arc::new(Mesh::plane(get(0, 10.0), get(1, get(0, 10.0)), tiles))
        }
        "box" => {
            want(3)?;
            let s = get(0, 1.0);
            Arc::new(Mesh::cuboid(Vec3::new(s, get(1, s), get(2, s)), tiles))
        }
        "sphere" => {
            want(1)?;
            Arc::new(Mesh::sphere(get(0, 0.5), 48, 24))
        }
        "torus" => {
            want(2)?;
            let major = get(0, 0.5);
            let minor = get(1, major * 0.3);
            if minor >= major {
                return err(format!("{what}: torus minor radius must be < major radius"));
            }
            Arc::new(Mesh::torus(major, minor, 64, 24))
        }
        "cylinder" => {
            want(2)?;
            Arc::new(Mesh::cylinder(get(0, 0.5), get(1, 1.0), 48))
        }
        file => {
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
            match cache.get(&path) {
                Some(m) => m.clone(),
                None => {
                    let m = Arc::new(load_mesh_file(&path)?);
                    cache.insert(path.clone(), m.clone());
                    m
                }
            }
        }
    };
    let fit = match (o.fit, is_file) {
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
            Mat4::from_scale(Vec3::splat(s))
                * Mat4::from_translation(Vec3::new(-b.center().x, -b.min.y, -b.center().z))
        }
        (Some(_), false) => {
            return err(format!("{what}: `fit` applies to mesh files only"));
        }
        (None, _) => Mat4::IDENTITY,
    };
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
        "obj" => load_obj(path)?,
        "gltf" | "glb" => {
            let mut all = Mesh::default();
            for (m, _, _) in gltf_primitives(path)? {
                all.append(&m);
            }
            all
        }
        _ => {
            return err(format!(
                "{label}: unknown mesh file type (expected .obj, .gltf or .glb)"
            ));
        }
    };
    finish_mesh(&mut mesh, &label)?;
    Ok(mesh)
}

/// Common clean-up for loaded meshes: finite positions, no degenerate triangles, usable normals.
fn finish_mesh(mesh: &mut Mesh, label: &str) -> Result<(), SceneError> {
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
        for n in &mut mesh.normals {
            *n = n.normalize();
        }
    } else {
        mesh.compute_smooth_normals();
    }
    Ok(())
}

fn load_obj(path: &Path) -> Result<Mesh, SceneError> {
    let label = path.display().to_string();
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, _materials) = tobj::load_obj(path, &opts).map_err(|e| {
        let src = std::fs::read_to_string(path).unwrap_or_default();
        match find_bad_obj_line(&src) {
            Some((line, why)) => SceneError(format!("{label}:{line}: malformed OBJ: {why} ({e})")),
            None => SceneError(format!("{label}: malformed OBJ: {e}")),
        }
    })?;
    let mut mesh = Mesh::default();
    for m in models {
        let mm = &m.mesh;
        let base = mesh.positions.len() as u32;
        let n = mm.positions.len() / 3;
        mesh.positions
            .extend((0..n).map(|i| Vec3::from_slice(&mm.positions[3 * i..3 * i + 3])));
        if mm.normals.len() == mm.positions.len() {
            mesh.normals
                .extend((0..n).map(|i| Vec3::from_slice(&mm.normals[3 * i..3 * i + 3])));
        } else {
            mesh.normals.extend(std::iter::repeat_n(Vec3::ZERO, n));
        }
        if let Some(&bad) = mm.indices.iter().find(|&&i| i as usize >= n) {
            return err(format!("{label}: face index {bad} out of range"));
        }
        mesh.indices.extend(mm.indices.iter().map(|i| i + base));
    }
    Ok(mesh)
}

/// tobj reports what went wrong but not where: find the first line that a strict reading
/// rejects, so the message can point at it.
fn find_bad_obj_line(src: &str) -> Option<(usize, String)> {
    let mut nv: i64 = 0;
    for (i, line) in src.lines().enumerate() {
        let mut it = line.split_whitespace();
        let tag = it.next().unwrap_or("");
        let rest: Vec<&str> = it.collect();
        let floats = |k: usize| rest.len() >= k && rest.iter().all(|t| t.parse::<f32>().is_ok());
        match tag {
            "v" => {
                if !floats(3) {
                    return Some((i + 1, format!("bad vertex `{}`", line.trim())));
                }
                nv += 1;
            }
            "vn" if !floats(3) => return Some((i + 1, format!("bad normal `{}`", line.trim()))),
            "vt" if !floats(1) => {
                return Some((i + 1, format!("bad texture coordinate `{}`", line.trim())));
            }
            "f" => {
                if rest.len() < 3 {
                    return Some((i + 1, "face with fewer than 3 vertices".into()));
                }
                for t in &rest {
                    let idx = t.split('/').next().and_then(|s| s.parse::<i64>().ok());
                    match idx {
                        Some(k) if k > 0 && k <= nv => {}
                        Some(k) if k < 0 && -k <= nv => {}
                        _ => {
                            return Some((
                                i + 1,
                                format!("bad face vertex `{t}` ({nv} vertices so far)"),
                            ));
                        }
                    }
                }
            }
            _ => {}
        }
    }
    None
}

// --- glTF -----------------------------------------------------------------------------------

/// Every triangle primitive of the default scene, with node transforms applied:
/// (mesh in world space, base colour, name).
fn gltf_primitives(path: &Path) -> Result<Vec<(Mesh, Vec3, String)>, SceneError> {
    let (doc, buffers) = open_gltf(path)?;
    let label = path.display().to_string();
    let mut out = Vec::new();
    visit_gltf_nodes(&doc, &mut |node, world| {
        let Some(mesh) = node.mesh() else {
            return Ok(());
        };
        for (pi, prim) in mesh.primitives().enumerate() {
            if prim.mode() != gltf::mesh::Mode::Triangles {
                continue;
            }
            let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
            let Some(pos) = reader.read_positions() else {
                return err(format!(
                    "{label}: mesh {} has a primitive without positions",
                    mesh.index()
                ));
            };
            let mut m = Mesh {
                positions: pos.map(Vec3::from_array).collect(),
                ..Default::default()
            };
            m.normals = match reader.read_normals() {
                Some(n) => n.map(Vec3::from_array).collect(),
                None => vec![Vec3::ZERO; m.positions.len()],
            };
            m.indices = match reader.read_indices() {
                Some(ix) => ix.into_u32().collect(),
                None => (0..m.positions.len() as u32).collect(),
            };
            if let Some(&bad) = m.indices.iter().find(|&&i| i as usize >= m.positions.len()) {
                return err(format!(
                    "{label}: mesh {} index {bad} out of range",
                    mesh.index()
                ));
            }
            m.transform(&world);
            let c = prim.material().pbr_metallic_roughness().base_color_factor();
            let name = mesh
                .name()
                .map(str::to_string)
                .unwrap_or_else(|| format!("mesh{}", mesh.index()));
            out.push((m, Vec3::new(c[0], c[1], c[2]), format!("{name}.{pi}")));
        }
        Ok(())
    })?;
    Ok(out)
}

fn open_gltf(path: &Path) -> Result<(gltf::Document, Vec<gltf::buffer::Data>), SceneError> {
    let label = path.display().to_string();
    let g = gltf::Gltf::open(path).map_err(|e| {
        SceneError(format!(
            "{label}: malformed glTF: {}",
            e.to_string().replace('\n', " ")
        ))
    })?;
    let base = path.parent();
    let buffers = gltf::import_buffers(&g.document, base, g.blob.clone())
        .map_err(|e| SceneError(format!("{label}: glTF buffers: {e}")))?;
    Ok((g.document, buffers))
}

fn visit_gltf_nodes(
    doc: &gltf::Document,
    f: &mut dyn FnMut(&gltf::Node, Mat4) -> Result<(), SceneError>,
) -> Result<(), SceneError> {
    fn walk(
        node: &gltf::Node,
        parent: Mat4,
        f: &mut dyn FnMut(&gltf::Node, Mat4) -> Result<(), SceneError>,
        depth: usize,
    ) -> Result<(), SceneError> {
        if depth > 256 {
            return err("glTF node hierarchy deeper than 256 levels (a cycle?)");
        }
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        f(node, world)?;
        for c in node.children() {
            walk(&c, world, f, depth + 1)?;
        }
        Ok(())
    }
    let scene = doc.default_scene().or_else(|| doc.scenes().next());
    match scene {
        Some(s) => {
            for n in s.nodes() {
                walk(&n, Mat4::IDENTITY, f, 0)?;
            }
        }
        None => {
            for n in doc.nodes() {
                walk(&n, Mat4::IDENTITY, f, 0)?;
            }
        }
    }
    Ok(())
}

/// A whole glTF file as a scene: every primitive an object, KHR_lights_punctual lights, the
/// first camera (or an automatic one). glTF light intensities are photometric (cd, lx); they
/// are normalised so the brightest light has intensity 1. With no light, one sun is added.
pub fn load_gltf_scene(path: &Path) -> Result<Scene, SceneError> {
    let label = path.display().to_string();
    let prims = gltf_primitives(path)?;
    let mut objects = Vec::new();
    for (mut m, color, name) in prims {
        if finish_mesh(&mut m, &format!("{label}: {name}")).is_err() {
            continue; // an empty primitive among others is no reason to refuse the file
        }
        objects.push(Object {
            name,
            mesh: Arc::new(m),
            transform: Mat4::IDENTITY,
            color,
        });
    }
    if objects.is_empty() {
        return err(format!("{label}: mesh has no triangles"));
    }
    let (doc, _) = open_gltf(path)?;
    let mut lights = Vec::new();
    let mut camera = None;
    visit_gltf_nodes(&doc, &mut |node, world| {
        let (_, rot, pos) = world.to_scale_rotation_translation();
        let fwd = (rot * Vec3::NEG_Z).normalize_or(Vec3::NEG_Y);
        if let Some(l) = node.light() {
            use gltf::khr_lights_punctual::Kind;
            let (kind, cone) = match l.kind() {
                Kind::Directional => (LightKind::Directional, 30.0),
                Kind::Point => (LightKind::Point, 30.0),
                Kind::Spot {
                    outer_cone_angle, ..
                } => (
                    LightKind::Spot,
                    outer_cone_angle.to_degrees().clamp(1.0, 89.0),
                ),
            };
            lights.push(Light {
                kind,
                position_ws: pos,
                direction_ws: fwd,
                radius: 0.0,
                angular_radius_deg: 0.0,
                cone_angle_deg: cone,
                intensity: l.intensity().max(0.0),
                color: Vec3::from_array(l.color()),
            });
        }
        if camera.is_none()
            && let Some(c) = node.camera()
        {
            let fov = match c.projection() {
                gltf::camera::Projection::Perspective(p) => p.yfov().to_degrees(),
                gltf::camera::Projection::Orthographic(_) => 45.0,
            };
            camera = Some(Camera {
                position_ws: pos,
                target_ws: pos + fwd,
                up_ws: (rot * Vec3::Y).normalize_or(Vec3::Y),
                fov_y_deg: fov.clamp(1.0, 170.0),
                near: None,
                far: None,
            });
        }
        Ok(())
    })?;
    let max_i = lights.iter().map(|l| l.intensity).fold(0.0f32, f32::max);
    for l in &mut lights {
        l.intensity = if max_i > 0.0 {
            l.intensity / max_i
        } else {
            1.0
        };
    }
    let mut scene = Scene {
        name: stem(&label),
        objects,
        lights,
        camera: auto_camera(&crate::mesh::Aabb::EMPTY),
        ambient: 0.15,
    };
    if scene.lights.is_empty() {
        scene.lights.push(Light {
            kind: LightKind::Directional,
            position_ws: Vec3::ZERO,
            direction_ws: Vec3::new(-0.4, -1.0, -0.3).normalize(),
            radius: 0.0,
            angular_radius_deg: 0.27,
            cone_angle_deg: 30.0,
            intensity: 1.0,
            color: Vec3::ONE,
        });
    }
    scene.camera = camera.unwrap_or_else(|| auto_camera(&scene.bounds_ws()));
    Ok(scene)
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
    }

    #[test]
    fn obj_errors_point_at_the_line() {
        assert_eq!(
            find_bad_obj_line("v 0 0 0\nv 1 x 0\n").map(|x| x.0),
            Some(2)
        );
        assert_eq!(
            find_bad_obj_line("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n").map(|x| x.0),
            Some(4)
        );
        assert_eq!(
            find_bad_obj_line("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -1\n"),
            None
        );
    }
}
