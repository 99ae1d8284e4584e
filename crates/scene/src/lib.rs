//! penumbra's scene description, free of any GPU: meshes and their half-edge adjacency,
//! scenes with lights and a camera, loaders for TOML, OBJ and glTF, and the built-in scenes.

#![deny(missing_docs)]
pub mod builtin;
pub mod export;
pub mod fuzzing;
pub mod halfedge;
pub mod load;
pub mod mesh;
pub mod scene;
pub mod shared_models;

pub use builtin::{BUILTIN_SCENES, load_scene};
pub use halfedge::{HalfEdgeMesh, MeshReport};
pub use load::SceneError;
pub use mesh::{Aabb, Mesh};
pub use scene::{
    AO_FALLOFFS, AO_RADIUS_FRACTION, AmbientOcclusion, Camera, Light, LightKind, Object, Scene,
};
