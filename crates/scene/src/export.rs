//! A scene out as glTF 2.0 (`.glb`, or `.gltf` beside its `.bin`), for another renderer to draw
//! as penumbra does: every object a node with its own transform (its matrix, exactly), its
//! mesh with the very normals penumbra shades with, its base colour; the camera (aspect ratio,
//! near and far as penumbra fits them); the lights as `KHR_lights_punctual` (penumbra's own
//! intensities; spot cones as penumbra's: full intensity inside 0.8 of the half-angle).
//!
//! What glTF cannot say goes in the scene's `extras.penumbra` ([`PenumbraExtras`]): the sphere
//! radius of point and spot lights, the sun's angular radius, the ambient level, the AO radius
//! and falloff, the exact camera (target, up, field of view in degrees, near/far or "fitted"),
//! the lights' exact directions and intensities, the objects' names and the scene's name. The
//! glTF loader reads them back, so that loading an export gives the same scene bit for bit (the
//! same `compare` scores); another engine ignores them.

use std::collections::BTreeMap;
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use glam::{Mat4, Vec3};
use gltf::json::{self, validation::Checked::Valid, validation::USize64};

use crate::load::SceneError;
use crate::mesh::Mesh;
use crate::scene::{LightKind, Scene};

pub use crate::load::extras::{CameraExtras, EXTRAS_KEY, LightExtras, PenumbraExtras};

/// The glTF document and its one binary buffer.
pub struct GltfExport {
    root: json::Root,
    bin: Vec<u8>,
}

/// The scene as a glTF document, its camera's aspect ratio `aspect` (width / height of the
/// image the scene is scored at).
pub fn export_gltf(scene: &Scene, aspect: f32) -> GltfExport {
    let mut root = json::Root {
        asset: json::Asset {
            generator: Some(format!("penumbra {}", env!("CARGO_PKG_VERSION"))),
            ..Default::default()
        },
        extensions_used: vec!["KHR_lights_punctual".to_string()],
        ..Default::default()
    };
    let mut bin: Vec<u8> = Vec::new();
    let mut nodes = object_nodes(&mut root, &mut bin, scene);
    root.push(json::Buffer {
        byte_length: USize64::from(bin.len()),
        extensions: None,
        extras: Default::default(),
        name: None,
        uri: None,
    });
    nodes.extend(light_nodes(&mut root, scene));
    nodes.push(camera_node(&mut root, scene, aspect));
    let c = &scene.camera;
    let extras = PenumbraExtras {
        version: 1,
        name: scene.name.clone(),
        ambient: scene.ambient,
        ao_radius: scene.ambient_occlusion.radius,
        ao_falloff: scene.ambient_occlusion.falloff.clone(),
        camera: CameraExtras::of(c),
        lights: scene.lights.iter().map(LightExtras::of).collect(),
        objects: scene.objects.iter().map(|o| o.name.clone()).collect(),
    };
    let extras_json = serde_json::json!({ EXTRAS_KEY: extras }).to_string();
    root.push(json::Scene {
        extensions: None,
        extras: serde_json::value::RawValue::from_string(extras_json).ok(),
        name: Some(scene.name.clone()),
        nodes,
    });
    root.scene = Some(json::Index::new(0));
    GltfExport { root, bin }
}

/// A node per object (its transform's matrix as written), its mesh's accessors once however
/// many objects share it, a material each (the object's colour).
fn object_nodes(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    scene: &Scene,
) -> Vec<json::Index<json::Node>> {
    let buffer = json::Index::new(0);
    let mut accessors: HashMap<*const Mesh, [json::Index<json::Accessor>; 3]> = HashMap::new();
    let mut nodes = Vec::new();
    for o in &scene.objects {
        let key = Arc::as_ptr(&o.mesh);
        let acc = match accessors.get(&key) {
            Some(a) => *a,
            None => {
                let a = mesh_accessors(root, bin, buffer, &o.mesh);
                accessors.insert(key, a);
                a
            }
        };
        let material = root.push(json::Material {
            name: Some(o.name.clone()),
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor([
                    o.color.x, o.color.y, o.color.z, 1.0,
                ]),
                metallic_factor: json::material::StrengthFactor(0.0),
                roughness_factor: json::material::StrengthFactor(1.0),
                ..Default::default()
            },
            ..Default::default()
        });
        let mut attributes = BTreeMap::new();
        attributes.insert(Valid(json::mesh::Semantic::Positions), acc[0]);
        attributes.insert(Valid(json::mesh::Semantic::Normals), acc[1]);
        let mesh = root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: Some(o.name.clone()),
            primitives: vec![json::mesh::Primitive {
                attributes,
                extensions: None,
                extras: Default::default(),
                indices: Some(acc[2]),
                material: Some(material),
                mode: Valid(json::mesh::Mode::Triangles),
                targets: None,
            }],
            weights: None,
        });
        nodes.push(root.push(json::Node {
            mesh: Some(mesh),
            name: Some(o.name.clone()),
            matrix: (o.transform != Mat4::IDENTITY).then(|| o.transform.to_cols_array()),
            ..Default::default()
        }));
    }
    nodes
}

/// A node per light, looking along its direction (glTF lights shine down -Z), and the
/// lights themselves in the root's `KHR_lights_punctual`.
fn light_nodes(root: &mut json::Root, scene: &Scene) -> Vec<json::Index<json::Node>> {
    let mut nodes = Vec::new();
    let bounds = scene.bounds_ws();
    let mut lights = Vec::new();
    for (i, l) in scene.lights.iter().enumerate() {
        use json::extensions::scene::khr_lights_punctual as khr;
        let (type_, spot) = match l.kind {
            LightKind::Point => (khr::Type::Point, None),
            LightKind::Directional => (khr::Type::Directional, None),
            LightKind::Spot => {
                let outer = l.cone_angle_deg.to_radians();
                (
                    khr::Type::Spot,
                    Some(khr::Spot {
                        inner_cone_angle: 0.8 * outer,
                        outer_cone_angle: outer,
                    }),
                )
            }
        };
        lights.push(khr::Light {
            color: l.color.to_array(),
            extensions: None,
            extras: Default::default(),
            intensity: l.intensity,
            name: Some(format!("light{i}")),
            range: None,
            spot,
            type_: Valid(type_),
        });
        let position = match l.kind {
            // A sun has no position; put it outside the scene, for editors to show.
            LightKind::Directional => {
                bounds.center() - l.direction_ws.normalize() * bounds.extent().length()
            }
            _ => l.position_ws,
        };
        nodes.push(root.push(json::Node {
            name: Some(format!("light{i}")),
            translation: Some(position.to_array()),
            rotation: Some(json::scene::UnitQuaternion(
                looking_along(l.direction_ws).to_array(),
            )),
            extensions: Some(json::extensions::scene::Node {
                khr_lights_punctual: Some(khr::KhrLightsPunctual {
                    light: json::Index::new(i as u32),
                }),
            }),
            ..Default::default()
        }));
    }
    root.extensions = Some(json::extensions::root::Root {
        khr_lights_punctual: Some(json::extensions::root::KhrLightsPunctual { lights }),
    });

    nodes
}

/// The camera's node: the view's inverse is its transform; znear/zfar are penumbra's fitted
/// planes, the aspect ratio the image's.
fn camera_node(root: &mut json::Root, scene: &Scene, aspect: f32) -> json::Index<json::Node> {
    let c = &scene.camera;
    let (near, far) = c.clip_planes(&scene.bounds_ws());
    let camera = root.push(json::Camera {
        name: Some("camera".into()),
        orthographic: None,
        perspective: Some(json::camera::Perspective {
            aspect_ratio: Some(aspect),
            yfov: c.fov_y_deg.to_radians(),
            zfar: Some(far),
            znear: near,
            extensions: None,
            extras: Default::default(),
        }),
        type_: Valid(json::camera::Type::Perspective),
        extensions: None,
        extras: Default::default(),
    });
    let (_, rot, pos) = c.view().inverse().to_scale_rotation_translation();
    root.push(json::Node {
        name: Some("camera".into()),
        camera: Some(camera),
        translation: Some(pos.to_array()),
        rotation: Some(json::scene::UnitQuaternion(rot.normalize().to_array())),
        ..Default::default()
    })
}

/// The rotation that turns -Z (where glTF lights and cameras look) onto `dir`.
fn looking_along(dir: Vec3) -> glam::Quat {
    glam::Quat::from_rotation_arc(Vec3::NEG_Z, dir.normalize_or(Vec3::NEG_Y)).normalize()
}

/// Positions, normals and indices of one mesh appended to `bin` (each view 4-byte aligned).
fn mesh_accessors(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    buffer: json::Index<json::Buffer>,
    mesh: &Mesh,
) -> [json::Index<json::Accessor>; 3] {
    let b = mesh.bounds();
    let pos = push_vec3(root, bin, buffer, &mesh.positions, Some((b.min, b.max)));
    let nrm = push_vec3(root, bin, buffer, &mesh.normals, None);
    let offset = bin.len();
    bin.extend(mesh.indices.iter().flat_map(|i| i.to_le_bytes()));
    let view = root.push(json::buffer::View {
        buffer,
        byte_length: USize64::from(mesh.indices.len() * 4),
        byte_offset: Some(USize64::from(offset)),
        byte_stride: None,
        name: None,
        target: Some(Valid(json::buffer::Target::ElementArrayBuffer)),
        extensions: None,
        extras: Default::default(),
    });
    let idx = root.push(json::Accessor {
        buffer_view: Some(view),
        byte_offset: Some(USize64(0)),
        count: USize64::from(mesh.indices.len()),
        component_type: Valid(json::accessor::GenericComponentType(
            json::accessor::ComponentType::U32,
        )),
        extensions: None,
        extras: Default::default(),
        type_: Valid(json::accessor::Type::Scalar),
        min: None,
        max: None,
        name: None,
        normalized: false,
        sparse: None,
    });
    [pos, nrm, idx]
}

fn push_vec3(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    buffer: json::Index<json::Buffer>,
    v: &[Vec3],
    min_max: Option<(Vec3, Vec3)>,
) -> json::Index<json::Accessor> {
    let offset = bin.len();
    bin.extend(
        v.iter()
            .flat_map(|p| p.to_array())
            .flat_map(f32::to_le_bytes),
    );
    let view = root.push(json::buffer::View {
        buffer,
        byte_length: USize64::from(v.len() * 12),
        byte_offset: Some(USize64::from(offset)),
        byte_stride: None,
        name: None,
        target: Some(Valid(json::buffer::Target::ArrayBuffer)),
        extensions: None,
        extras: Default::default(),
    });
    let (min, max) = match min_max {
        Some((lo, hi)) => (
            Some(serde_json::json!(lo.to_array())),
            Some(serde_json::json!(hi.to_array())),
        ),
        None => (None, None),
    };
    root.push(json::Accessor {
        buffer_view: Some(view),
        byte_offset: Some(USize64(0)),
        count: USize64::from(v.len()),
        component_type: Valid(json::accessor::GenericComponentType(
            json::accessor::ComponentType::F32,
        )),
        extensions: None,
        extras: Default::default(),
        type_: Valid(json::accessor::Type::Vec3),
        min,
        max,
        name: None,
        normalized: false,
        sparse: None,
    })
}

impl GltfExport {
    /// The binary glTF (`.glb`): the JSON chunk and the buffer in one file.
    pub fn to_glb(&self) -> Result<Vec<u8>, SceneError> {
        let json = json::serialize::to_vec(&self.root)
            .map_err(|e| SceneError(format!("glTF export: {e}")))?;
        let mut bin = self.bin.clone();
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let glb = gltf::binary::Glb {
            header: gltf::binary::Header {
                magic: *b"glTF",
                version: 2,
                length: 0, // filled in by to_vec
            },
            json: std::borrow::Cow::Owned(json),
            bin: Some(std::borrow::Cow::Owned(bin)),
        };
        glb.to_vec()
            .map_err(|e| SceneError(format!("glTF export: {e}")))
    }

    /// The JSON glTF, its buffer named `bin_name` (a file beside it).
    pub fn to_gltf_json(&self, bin_name: &str) -> Result<Vec<u8>, SceneError> {
        let mut root = self.root.clone();
        if let Some(b) = root.buffers.first_mut() {
            b.uri = Some(bin_name.to_string());
        }
        json::serialize::to_vec_pretty(&root).map_err(|e| SceneError(format!("glTF export: {e}")))
    }

    /// Writes `.glb`, or `.gltf` with `<stem>.bin` beside it; each file through a temporary
    /// name, renamed when whole.
    pub fn write(&self, path: &Path) -> Result<(), SceneError> {
        let label = path.display().to_string();
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        match ext.as_str() {
            "glb" => write_atomic(path, &self.to_glb()?),
            "gltf" => {
                let stem = path
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "scene".into());
                let bin_name = format!("{stem}.bin");
                write_atomic(&path.with_file_name(&bin_name), &self.bin)?;
                write_atomic(path, &self.to_gltf_json(&bin_name)?)
            }
            _ => Err(SceneError(format!(
                "{label}: the export must end in .glb or .gltf"
            ))),
        }
    }
}

fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), SceneError> {
    let label = path.display().to_string();
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension()
            .map(|e| e.to_string_lossy().into_owned())
            .unwrap_or_default()
    ));
    std::fs::write(&tmp, bytes).map_err(|e| SceneError(format!("{label}: cannot write: {e}")))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        SceneError(format!("{label}: cannot write: {e}"))
    })
}

/// The view as numbers, for a renderer that sets its camera from matrices (`--camera-json`):
/// the image size, the look-at, the fitted near/far, and the view and projection matrices
/// (column-major; `projection` maps depth to [0, 1] as WebGPU, Vulkan and D3D do,
/// `projection_gl` to [-1, 1] as OpenGL and three.js do), and the scene's bounds.
pub fn camera_json(scene: &Scene, width: u32, height: u32) -> serde_json::Value {
    let c = &scene.camera;
    let bounds = scene.bounds_ws();
    let (near, far) = c.clip_planes(&bounds);
    let aspect = width as f32 / height as f32;
    let gl = Mat4::perspective_rh_gl(c.fov_y_deg.to_radians(), aspect, near, far);
    serde_json::json!({
        "width": width,
        "height": height,
        "position": c.position_ws.to_array(),
        "target": c.target_ws.to_array(),
        "up": c.up_ws.to_array(),
        "fov_y_deg": c.fov_y_deg,
        "near": near,
        "far": far,
        "view": c.view().to_cols_array(),
        "projection": c.projection(aspect, &bounds).to_cols_array(),
        "projection_gl": gl.to_cols_array(),
        "scene_bounds": { "min": bounds.min.to_array(), "max": bounds.max.to_array() },
    })
}
