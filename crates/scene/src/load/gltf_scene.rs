//! glTF 2.0 (`.gltf` with its buffers, `.glb`): meshes with node transforms, base colours,
//! KHR_lights_punctual lights and the first camera.

use std::path::Path;
use std::sync::Arc;

use glam::{Mat4, Vec3};

use super::extras::{EXTRAS_KEY, LightExtras, PenumbraExtras};
use super::{SceneError, auto_camera, check_clip_planes, err, finish_mesh, framing_camera, stem};
use crate::mesh::Mesh;
use crate::scene::{AmbientOcclusion, Camera, Light, LightKind, Object, Scene};

/// One triangle primitive: its mesh in object space, the node's world transform, the base
/// colour and a name.
pub(super) struct Primitive {
    pub mesh: Mesh,
    pub world: Mat4,
    pub color: Vec3,
    pub name: String,
}

impl Primitive {
    /// The mesh in world space.
    pub fn baked(mut self) -> Mesh {
        self.mesh.transform(&self.world);
        self.mesh
    }
}

pub(super) fn gltf_primitives(path: &Path) -> Result<Vec<Primitive>, SceneError> {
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
            let accessors = [
                prim.get(&gltf::Semantic::Positions),
                prim.get(&gltf::Semantic::Normals),
                prim.indices(),
            ];
            for a in accessors.iter().flatten() {
                check_accessor(&label, a, &buffers)?;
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
            let c = prim.material().pbr_metallic_roughness().base_color_factor();
            let name = mesh
                .name()
                .map(str::to_string)
                .unwrap_or_else(|| format!("mesh{}", mesh.index()));
            out.push(Primitive {
                mesh: m,
                world,
                color: Vec3::new(c[0], c[1], c[2]),
                name: format!("{name}.{pi}"),
            });
        }
        Ok(())
    })?;
    Ok(out)
}

/// A binary glTF's header must give a length from 12 bytes to the file's size: the gltf crate
/// allocates what the header says before reading (a length below 12 wraps to 4 GB).
fn check_glb_header(path: &Path, label: &str) -> Result<(), SceneError> {
    use std::io::Read;
    let mut head = [0u8; 12];
    let size = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
    let Ok(mut f) = std::fs::File::open(path) else {
        return Ok(()); // the open below reports it
    };
    let n = f.read(&mut head).unwrap_or(0);
    if n < 4 || &head[..4] != b"glTF" {
        return Ok(()); // JSON glTF
    }
    if n < 12 {
        return err(format!(
            "{label}: malformed glTF: binary header truncated ({n} bytes)"
        ));
    }
    let length = u32::from_le_bytes([head[8], head[9], head[10], head[11]]) as u64;
    if length < 12 || length > size {
        return err(format!(
            "{label}: malformed glTF: binary header says {length} bytes, the file has {size}"
        ));
    }
    Ok(())
}

/// The most elements an accessor without a buffer view (all zeros, perhaps sparse) may have:
/// its count comes from the JSON alone, and the reader allocates for it up front (a count of
/// 2^40 aborted the process). 16 M vertices is past any mesh penumbra draws.
const MAX_VIEWLESS_COUNT: usize = 1 << 24;

/// An accessor's claims against the bytes behind it, in checked arithmetic, before the gltf
/// crate reads it (it computes `offset + stride × (count − 1) + size` unchecked, and
/// allocates `count` elements first): the last element inside its view, the view inside its
/// buffer, a sparse count within the accessor's.
fn check_accessor(
    label: &str,
    a: &gltf::Accessor,
    buffers: &[gltf::buffer::Data],
) -> Result<(), SceneError> {
    let i = a.index();
    let count = a.count();
    if let Some(sparse) = a.sparse()
        && sparse.count() > count
    {
        return err(format!(
            "{label}: accessor {i}: {} sparse values for {count} elements",
            sparse.count()
        ));
    }
    let Some(view) = a.view() else {
        if count > MAX_VIEWLESS_COUNT {
            return err(format!(
                "{label}: accessor {i}: {count} elements without a buffer view (at most {MAX_VIEWLESS_COUNT})"
            ));
        }
        return Ok(());
    };
    let size = a.size();
    let stride = view.stride().unwrap_or(size);
    let end = match count.checked_sub(1) {
        None => Some(0),
        Some(last) => stride
            .checked_mul(last)
            .and_then(|b| b.checked_add(a.offset()))
            .and_then(|b| b.checked_add(size)),
    };
    let in_view = end.filter(|&e| e <= view.length());
    let Some(_) = in_view else {
        return err(format!(
            "{label}: accessor {i}: {count} elements of {size} bytes (stride {stride}) overrun its buffer view of {} bytes",
            view.length()
        ));
    };
    let buffer_len = buffers.get(view.buffer().index()).map_or(0, |d| d.0.len());
    if view
        .offset()
        .checked_add(view.length())
        .is_none_or(|e| e > buffer_len)
    {
        return err(format!(
            "{label}: buffer view {}: {} bytes at {} overrun its buffer of {buffer_len} bytes",
            view.index(),
            view.length(),
            view.offset()
        ));
    }
    Ok(())
}

/// Refuses a buffer whose URI names something other than a plain file (`/dev/zero` would be
/// read forever): the gltf crate reads whatever the path opens.
fn check_buffer_uris(
    label: &str,
    doc: &gltf::Document,
    base: Option<&Path>,
) -> Result<(), SceneError> {
    for b in doc.buffers() {
        if let gltf::buffer::Source::Uri(uri) = b.source()
            && !uri.starts_with("data:")
        {
            let p = base.map_or_else(|| Path::new(uri).to_path_buf(), |d| d.join(uri));
            if p.exists() && !p.is_file() {
                return err(format!(
                    "{label}: buffer {}: `{uri}` is not a plain file",
                    b.index()
                ));
            }
        }
    }
    Ok(())
}

fn open_gltf(path: &Path) -> Result<(gltf::Document, Vec<gltf::buffer::Data>), SceneError> {
    let label = path.display().to_string();
    check_glb_header(path, &label)?;
    let g = gltf::Gltf::open(path).map_err(|e| {
        SceneError(format!(
            "{label}: malformed glTF: {}",
            e.to_string().replace('\n', " ")
        ))
    })?;
    let base = path.parent();
    check_buffer_uris(&label, &g.document, base)?;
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
        parent: Option<Mat4>,
        f: &mut dyn FnMut(&gltf::Node, Mat4) -> Result<(), SceneError>,
        depth: usize,
    ) -> Result<(), SceneError> {
        if depth > 256 {
            return err("glTF node hierarchy deeper than 256 levels (a cycle?)");
        }
        // A root node's matrix as written (IDENTITY × M would turn a -0 into +0).
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        let world = parent.map_or(local, |p| p * local);
        f(node, world)?;
        for c in node.children() {
            walk(&c, Some(world), f, depth + 1)?;
        }
        Ok(())
    }
    let scene = doc.default_scene().or_else(|| doc.scenes().next());
    match scene {
        Some(s) => {
            for n in s.nodes() {
                walk(&n, None, f, 0)?;
            }
        }
        None => {
            for n in doc.nodes() {
                walk(&n, None, f, 0)?;
            }
        }
    }
    Ok(())
}

/// The scene's `extras.penumbra`, when the file is penumbra's own export; a malformed one is
/// an error (it names the file), one absent is None.
fn penumbra_extras(
    doc: &gltf::Document,
    label: &str,
) -> Result<Option<PenumbraExtras>, SceneError> {
    let scene = doc.default_scene().or_else(|| doc.scenes().next());
    let Some(raw) = scene.and_then(|s| s.extras().as_ref().map(|r| r.get().to_string())) else {
        return Ok(None);
    };
    let v: serde_json::Value = serde_json::from_str(&raw)
        .map_err(|e| SceneError(format!("{label}: malformed scene extras: {e}")))?;
    let Some(p) = v.get(EXTRAS_KEY) else {
        return Ok(None);
    };
    let x: PenumbraExtras = serde_json::from_value(p.clone())
        .map_err(|e| SceneError(format!("{label}: malformed extras.{EXTRAS_KEY}: {e}")))?;
    let cam = &x.camera;
    let cam_ok = cam
        .position
        .iter()
        .chain(&cam.target)
        .chain(&cam.up)
        .chain(&[cam.fov_y_deg])
        .chain(cam.near.iter())
        .chain(cam.far.iter())
        .all(|v| v.is_finite())
        && (1.0..=170.0).contains(&cam.fov_y_deg);
    if !cam_ok {
        return err(format!(
            "{label}: extras.{EXTRAS_KEY}.camera: values must be finite, fov_y_deg in 1..=170"
        ));
    }
    if let Some(i) = x
        .lights
        .iter()
        .position(|l| !l.is_valid() || l.light().is_none())
    {
        return err(format!(
            "{label}: extras.{EXTRAS_KEY}.lights[{i}]: unknown kind or a non-finite, negative or zero value"
        ));
    }
    if !(x.ambient.is_finite() && x.ambient >= 0.0)
        || x.ao_radius.is_some_and(|r| !(r.is_finite() && r > 0.0))
    {
        return err(format!(
            "{label}: extras.{EXTRAS_KEY}: ambient must be finite and >= 0, ao_radius finite and > 0"
        ));
    }
    if let Some(f) = &x.ao_falloff
        && !crate::scene::AO_FALLOFFS.contains(&f.as_str())
    {
        return err(format!(
            "{label}: extras.{EXTRAS_KEY}.ao_falloff \"{f}\": valid falloffs are {}",
            crate::scene::AO_FALLOFFS.join(", ")
        ));
    }
    Ok(Some(x))
}

/// The file's KHR_lights_punctual lights (photometric intensities as written) and its first
/// camera, placed by their nodes. A light or camera whose node's transform overflows (a
/// translation beyond f32, scales multiplying to infinity) is an error naming the node.
fn lights_and_camera(
    doc: &gltf::Document,
    label: &str,
) -> Result<(Vec<Light>, Option<Camera>), SceneError> {
    let mut lights = Vec::new();
    let mut camera = None;
    visit_gltf_nodes(doc, &mut |node, world| {
        let (_, rot, pos) = world.to_scale_rotation_translation();
        let fwd = (rot * Vec3::NEG_Z).normalize_or(Vec3::NEG_Y);
        let placed = pos.is_finite() && fwd.is_finite() && rot.is_finite();
        if !placed && (node.light().is_some() || node.camera().is_some()) {
            return err(format!(
                "{label}: node {}: its world transform is not finite (a light or camera cannot be placed)",
                node.index()
            ));
        }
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
    Ok((lights, camera))
}

/// A whole glTF file as a scene: every primitive an object (its node's transform kept as the
/// object's), KHR_lights_punctual lights, the first camera (or an automatic one). glTF light
/// intensities are photometric (cd, lx); they are normalised so the brightest light has
/// intensity 1. With no light, one sun is added.
///
/// A file penumbra exported ([`crate::export`]) carries what glTF cannot say in the scene's
/// `extras.penumbra`: then the scene's name, ambient, AO definition, camera, lights and object
/// names are those, and the meshes' normals are taken as written (they are penumbra's own),
/// so that the scene loads back bit for bit.
pub fn load_gltf_scene(path: &Path) -> Result<Scene, SceneError> {
    let label = path.display().to_string();
    let (doc, _) = open_gltf(path)?;
    let extras = penumbra_extras(&doc, &label)?;
    let prims = gltf_primitives(path)?;
    let names = extras
        .as_ref()
        .map(|x| x.objects.clone())
        .filter(|n| n.len() == prims.len());
    let mut objects = Vec::new();
    for (i, p) in prims.into_iter().enumerate() {
        let Primitive {
            mut mesh,
            world,
            color,
            name,
        } = p;
        // The node's transform kept as the object's (as a TOML scene keeps its own); one that
        // overflowed to infinity is baked, and the mesh check refuses what that leaves.
        let transform = if world.is_finite() {
            world
        } else {
            mesh.transform(&world);
            Mat4::IDENTITY
        };
        let name = names.as_ref().map_or(name, |n| n[i].clone());
        if finish_mesh(&mut mesh, &format!("{label}: {name}"), extras.is_none()).is_err() {
            continue; // an empty primitive among others is no reason to refuse the file
        }
        objects.push(Object {
            name,
            mesh: Arc::new(mesh),
            transform,
            color,
        });
    }
    if objects.is_empty() {
        return err(format!("{label}: mesh has no triangles"));
    }
    let (mut lights, camera) = lights_and_camera(&doc, &label)?;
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
        ambient_occlusion: Default::default(),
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
    scene.camera = match camera {
        Some(c) => c,
        None => framing_camera(&scene, &label)?,
    };
    if let Some(x) = extras {
        // penumbra's own export: what glTF could not say, exactly. The lights only when they
        // are still the file's lights (an editor may have added or removed some).
        scene.name = x.name;
        scene.ambient = x.ambient;
        scene.ambient_occlusion = AmbientOcclusion {
            radius: x.ao_radius,
            falloff: x.ao_falloff,
        };
        scene.camera = x.camera.camera();
        // A scene without lights stays without (the default sun is for files without extras).
        if x.lights.len() == doc.lights().map_or(0, |l| l.len()) {
            scene.lights = x.lights.iter().filter_map(LightExtras::light).collect();
        }
    }
    check_clip_planes(&scene, &label)?;
    Ok(scene)
}
