//! Built-in scenes. Each is a TOML file compiled into the binary, so `penumbra scenes --export`
//! prints exactly what is rendered, and the exported file loads back unchanged.

use std::path::Path;

use crate::load::{SceneError, Source, parse_scene_toml};
use crate::scene::Scene;

/// One built-in scene: a TOML scene file compiled into the binary.
pub struct BuiltinScene {
    /// What `--scene` takes, e.g. `default`; also the scene's label (`builtin:NAME`).
    pub name: &'static str,
    /// One line on what the scene holds and which shadow problem it exercises (`penumbra scenes`).
    pub description: &'static str,
    /// The scene file's text, in the format [`crate::load::parse_scene_toml`] reads.
    pub toml: &'static str,
}

/// Every built-in scene, in the order `penumbra scenes` lists them (`default` first).
pub const BUILTIN_SCENES: &[BuiltinScene] = &[
    BuiltinScene {
        name: "default",
        description: "ground, sphere, box, floating ring, thin low pole, grazing panel; a point light of radius 0.15",
        toml: include_str!("../scenes/default.toml"),
    },
    BuiltinScene {
        name: "pillars",
        description: "a long colonnade under a directional sun, seen from a low camera (cascades)",
        toml: include_str!("../scenes/pillars.toml"),
    },
    BuiltinScene {
        name: "room",
        description: "a closed room, point light and camera inside, occluders all around (cube maps)",
        toml: include_str!("../scenes/room.toml"),
    },
    BuiltinScene {
        name: "wide-light",
        description: "a tall pillar and a raised ball close under a wide light (soft shadow volumes' one silhouette)",
        toml: include_str!("../scenes/wide-light.toml"),
    },
    BuiltinScene {
        name: "overlap",
        description: "two slats whose penumbrae overlap under a wide light (soft shadow volumes sum them)",
        toml: include_str!("../scenes/overlap.toml"),
    },
    BuiltinScene {
        name: "many-occluders",
        description: "2,400 small open leaves in an overlapping canopy under a sun, a point light and a spot (partitioned shadow volumes, SVBSP)",
        toml: include_str!("../scenes/many-occluders.toml"),
    },
];

/// The built-in scene called `name`, or None when there is none (a file path, a typo).
pub fn builtin_scene(name: &str) -> Option<&'static BuiltinScene> {
    BUILTIN_SCENES.iter().find(|s| s.name == name)
}

/// The built-in scenes' names, in [`BUILTIN_SCENES`] order (for error messages and listings).
pub fn builtin_names() -> Vec<&'static str> {
    BUILTIN_SCENES.iter().map(|s| s.name).collect()
}

/// Resolves `--scene NAME|FILE`: a built-in name, or a path to a .toml/.gltf/.glb file.
pub fn load_scene(spec: &str) -> Result<Scene, SceneError> {
    if let Some(b) = builtin_scene(spec) {
        let label = format!("builtin:{}", b.name);
        return parse_scene_toml(
            b.toml,
            &Source {
                label: &label,
                dir: Path::new("."),
            },
        );
    }
    let path = Path::new(spec);
    let looks_like_file = spec.contains('.') || spec.contains('/') || spec.contains('\\');
    if !looks_like_file && !path.exists() {
        return Err(SceneError(format!(
            "unknown scene \"{spec}\": valid built-in scenes are {} (or give a .toml/.gltf/.glb path)",
            builtin_names().join(", ")
        )));
    }
    crate::load::load_scene_file(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::halfedge::HalfEdgeMesh;

    #[test]
    fn every_builtin_scene_loads_and_its_solids_are_closed() {
        for b in BUILTIN_SCENES {
            let s = load_scene(b.name).unwrap_or_else(|e| panic!("{}: {e}", b.name));
            assert!(!s.lights.is_empty(), "{}", b.name);
            for o in &s.objects {
                if o.name == "ground" || o.name.starts_with("leaf ") {
                    continue; // planes (the ground, leaves) are single-sided by design
                }
                let he = HalfEdgeMesh::from_mesh(&o.mesh);
                assert!(
                    he.report.is_closed_manifold(),
                    "{} / {}: {:?}",
                    b.name,
                    o.name,
                    he.report
                );
            }
        }
        let room = load_scene("room").expect("room");
        let b = room.bounds_ws();
        assert!(b.contains(room.camera.position_ws) && b.contains(room.lights[0].position_ws));
    }

    #[test]
    fn unknown_scene_lists_the_valid_ones() {
        let e = load_scene("nosuch").unwrap_err().0;
        assert!(e.contains("default, pillars, room"), "{e}");
    }
}
