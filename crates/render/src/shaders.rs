//! WGSL sources. WGSL has no `#include`: a module is its shared parts followed by its own
//! file, joined here, and the unit test `shaders_validate` parses and validates every
//! composed module with naga.

pub const VIEW: &str = include_str!("shaders/common/view.wgsl");
pub const VERTEX_FORMAT: &str = include_str!("shaders/common/vertex_format.wgsl");
pub const SCENE_VERTEX: &str = include_str!("shaders/common/scene_vertex.wgsl");
pub const GBUFFER_READ: &str = include_str!("shaders/common/gbuffer_read.wgsl");

pub fn compose(parts: &[&str]) -> String {
    parts.join("\n")
}

pub fn gbuffer() -> String {
    compose(&[
        VIEW,
        VERTEX_FORMAT,
        SCENE_VERTEX,
        include_str!("shaders/gbuffer.wgsl"),
    ])
}

pub fn lighting() -> String {
    compose(&[
        VIEW,
        VERTEX_FORMAT,
        SCENE_VERTEX,
        include_str!("shaders/lighting.wgsl"),
    ])
}

/// A full-screen pass over the G-buffer: its own source after the shared parts.
pub fn fullscreen(own: &str) -> String {
    compose(&[VIEW, VERTEX_FORMAT, GBUFFER_READ, own])
}

/// Every module the renderer and the registered techniques compile, by name.
pub fn all() -> Vec<(String, String)> {
    let mut v = vec![
        ("gbuffer".to_string(), gbuffer()),
        ("lighting".to_string(), lighting()),
    ];
    for (name, src) in crate::techniques::extra_shaders() {
        v.push((name.to_string(), src));
    }
    for t in crate::REGISTRY {
        for (name, src) in (t.shaders)() {
            v.push((format!("{}/{name}", t.name), src));
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    fn module(name: &str, src: &str) -> (naga::Module, naga::valid::ModuleInfo) {
        let m = naga::front::wgsl::parse_str(src)
            .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
        let info = naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&m)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
        (m, info)
    }

    #[test]
    fn shaders_validate() {
        let all = all();
        assert!(all.len() >= 3);
        for (name, src) in &all {
            module(name, src);
        }
    }

    /// One truth for the structs Rust and WGSL share: naga's layout of each WGSL struct must
    /// have the size of its `#[repr(C)]` Rust twin.
    #[test]
    fn shared_structs_match_their_rust_twins() {
        let twins = crate::uniforms::shared_structs();
        let mut found = 0;
        for (name, src) in all() {
            let (m, _) = module(&name, &src);
            let mut layouter = naga::proc::Layouter::default();
            layouter.update(m.to_ctx()).expect("layout");
            for (h, ty) in m.types.iter() {
                if let Some(ty_name) = &ty.name
                    && let Some((_, size)) = twins.iter().find(|(n, _)| n == ty_name)
                {
                    assert_eq!(layouter[h].size as usize, *size, "{name}: struct {ty_name}");
                    found += 1;
                }
            }
        }
        assert!(
            found >= twins.len(),
            "every shared struct is used by some shader"
        );
    }
}
