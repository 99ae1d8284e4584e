//! WGSL sources shared by the renderer and the techniques. WGSL has no `#include`: a module is
//! its shared parts followed by its own file, joined here. The registry's unit tests parse and
//! validate every composed module with naga and check the structs it shares with Rust.

pub(crate) const VIEW: &str = include_str!("shaders/common/view.wgsl");
pub(crate) const VERTEX_FORMAT: &str = include_str!("shaders/common/vertex_format.wgsl");
pub(crate) const SCENE_VERTEX: &str = include_str!("shaders/common/scene_vertex.wgsl");
pub(crate) const GBUFFER_READ: &str = include_str!("shaders/common/gbuffer_read.wgsl");
const SCENE_STORAGE: &str = include_str!("shaders/common/scene_storage.wgsl");
const FACET: &str = include_str!("shaders/common/facet.wgsl");
/// The frame's bind group declared at its fixed place (`frame::group::FRAME`): `view` and
/// `lights`, after [`VIEW`]'s structs.
pub(crate) const FRAME_GROUP: &str = include_str!("shaders/common/frame_group.wgsl");
/// The emitter's samples as the reference draws them (`penumbra_reference::sampling`'s
/// `stratified_with` and `Cone`): `stratified_with`, `orthonormal`, `cone_cos_max`,
/// `cone_direction`.
pub const EMITTER: &str = include_str!("shaders/common/emitter.wgsl");

/// One WGSL module from its parts, in order (shared parts first, the module's own last).
pub fn compose(parts: &[&str]) -> String {
    parts.join("\n")
}

/// A camera pass over the scene's vertices: the view, the vertex format and `vs_scene`,
/// then its own source.
pub fn scene_pass(own: &str) -> String {
    compose(&[VIEW, FRAME_GROUP, VERTEX_FORMAT, SCENE_VERTEX, own])
}

/// A full-screen pass over the G-buffer: its own source after the shared parts.
pub fn fullscreen(own: &str) -> String {
    compose(&[VIEW, VERTEX_FORMAT, GBUFFER_READ, own])
}

/// The scene's vertices and indices as storage buffers, bound at `group`
/// (`FrameLayouts::scene_geometry`).
pub fn scene_storage(group: u32) -> String {
    SCENE_STORAGE.replace("SCENE_GROUP", &group.to_string())
}

/// The truth's geometric ray origins (`facet_at`, `offset_origin`, `above`) over the scene's
/// facet planes (`SceneGpu::facets`), bound at `group` and `binding`.
pub fn facet(group: u32, binding: u32) -> String {
    FACET
        .replace("FACET_GROUP", &group.to_string())
        .replace("FACET_BINDING", &binding.to_string())
}

/// Parses and validates one module with naga: the module, or the error with its place in the
/// source.
#[cfg(test)]
pub fn validate(name: &str, src: &str) -> Result<naga::Module, String> {
    let m = naga::front::wgsl::parse_str(src)
        .map_err(|e| format!("{name}: {}", e.emit_to_string(src)))?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        // The G-buffer writes the primitive index (`Gpu` requires the feature).
        naga::valid::Capabilities::PRIMITIVE_INDEX,
    )
    .validate(&m)
    .map_err(|e| format!("{name}: {}", e.emit_to_string(src)))?;
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::group;

    /// The WGSL's fixed groups are the Rust side's named ones: `view` and `lights` where
    /// `frame::group::FRAME` binds the frame, the G-buffer where `frame::group::GBUFFER` binds
    /// it (a pass composing these files cannot disagree with the renderer's `set_bind_group`).
    #[test]
    fn the_wgsl_groups_are_the_named_ones() {
        let src = compose(&[VIEW, FRAME_GROUP, GBUFFER_READ]);
        let module = validate("frame and G-buffer groups", &src).expect("valid WGSL");
        let group_of = |name: &str| {
            module
                .global_variables
                .iter()
                .find(|(_, v)| v.name.as_deref() == Some(name))
                .and_then(|(_, v)| v.binding.as_ref())
                .map(|b| b.group)
        };
        assert_eq!(group_of("view"), Some(group::FRAME));
        assert_eq!(group_of("lights"), Some(group::FRAME));
        assert_eq!(group_of("gbuf_position"), Some(group::GBUFFER));
        assert_eq!(group_of("gbuf_normal"), Some(group::GBUFFER));
    }
}
