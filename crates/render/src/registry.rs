//! The registry: every technique, one line each. Adding a technique is a module under
//! `techniques/`, a shader folder under `shaders/`, and one line here; everything else (the
//! command line, `penumbra list`, the report, the tests of shaders and shared structs) reads
//! the technique's [`TechniqueInfo`].

use crate::error::RenderError;
use crate::shared::SharedStruct;
use crate::technique::TechniqueInfo;
use crate::techniques::{
    cascaded, cube_shadow_map, filterable, gtao, multipass, none, pcf, pcss, planar, psv,
    ray_traced, screen_ao, shadow_map, shadow_volumes, single_sample, smoothies,
    soft_shadow_volumes, svbsp, vertex_ao, virtual_shadow_map,
};

/// The built-in techniques, in the order `penumbra list` shows them; [`all_techniques`] adds
/// those registered at run time.
pub static REGISTRY: &[TechniqueInfo] = &[
    none::INFO,
    shadow_map::INFO,
    pcf::INFO,
    pcss::INFO,
    cube_shadow_map::INFO,
    cascaded::INFO,
    virtual_shadow_map::INFO,
    shadow_volumes::INFO,
    psv::INFO,
    svbsp::INFO,
    planar::INFO,
    multipass::INFO,
    single_sample::INFO,
    filterable::VSM,
    filterable::EVSM,
    filterable::MSM,
    smoothies::INFO,
    soft_shadow_volumes::INFO,
    screen_ao::SSAO,
    screen_ao::SSAO_HEIGHT,
    gtao::GTAO,
    vertex_ao::object::INFO,
    vertex_ao::concavity::INFO,
    ray_traced::INFO,
    ray_traced::rtao::INFO,
    ray_traced::hybrid::INFO,
];

/// The technique `render` and `tune` use when none is named.
pub const DEFAULT_TECHNIQUE: &str = shadow_map::INFO.name;
/// The technique `shimmer` measures when none is named.
pub const DEFAULT_SHIMMER: &str = cascaded::INFO.name;

/// Techniques registered at run time ([`register`]): another crate's, beside the built-in ones.
static REGISTERED: std::sync::RwLock<Vec<&'static TechniqueInfo>> =
    std::sync::RwLock::new(Vec::new());

/// Adds a technique defined outside penumbra (its [`TechniqueInfo`] and its
/// [`Technique`](crate::Technique) implementation are the caller's): from then on `list`,
/// [`find_technique`], [`parse_techniques`] (`all` included) and the evaluation see it beside
/// the built-in ones. A name already taken is an error naming it.
pub fn register(info: &'static TechniqueInfo) -> Result<(), RenderError> {
    let mut extra = REGISTERED
        .write()
        .map_err(|_| RenderError::Input("the technique registry is poisoned".into()))?;
    if REGISTRY
        .iter()
        .chain(extra.iter().copied())
        .any(|t| t.name == info.name)
    {
        return Err(RenderError::Input(format!(
            "register: a technique named \"{}\" exists already",
            info.name
        )));
    }
    extra.push(info);
    Ok(())
}

/// Every technique: the built-in ones ([`REGISTRY`]), then those registered at run time.
pub fn all_techniques() -> Vec<&'static TechniqueInfo> {
    let mut v: Vec<&'static TechniqueInfo> = REGISTRY.iter().collect();
    if let Ok(extra) = REGISTERED.read() {
        v.extend(extra.iter().copied());
    }
    v
}

fn names() -> String {
    all_techniques()
        .iter()
        .map(|t| t.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The technique named `name` (built in or registered); the error lists the valid names.
pub fn find_technique(name: &str) -> Result<&'static TechniqueInfo, RenderError> {
    all_techniques()
        .into_iter()
        .find(|t| t.name == name)
        .ok_or_else(|| {
            RenderError::Input(format!(
                "unknown technique \"{name}\": valid techniques are {}",
                names()
            ))
        })
}

/// `all`, one name, or a comma list (`shadow-map,pcf`): the techniques in that order, each
/// once. An unknown or empty name is an error listing the valid ones.
pub fn parse_techniques(list: &str) -> Result<Vec<&'static TechniqueInfo>, RenderError> {
    if list.trim() == "all" {
        return Ok(all_techniques());
    }
    let mut out: Vec<&'static TechniqueInfo> = Vec::new();
    for name in list.split(',').map(str::trim) {
        if name.is_empty() {
            return Err(RenderError::Input(format!(
                "--technique \"{list}\": an empty name in the list; valid techniques are all, {}",
                names()
            )));
        }
        let t = find_technique(name)?;
        if !out.iter().any(|o| o.name == t.name) {
            out.push(t);
        }
    }
    Ok(out)
}

/// The ambient-occlusion technique `--ao` names (one whose reference is the AO one), to run
/// in one frame with the shadow techniques of `shadows`, none of which may be an AO
/// technique itself (the frame has one ambient layer). Errors list the valid names.
pub fn find_ao_technique(
    name: &str,
    shadows: &[&'static TechniqueInfo],
) -> Result<&'static TechniqueInfo, RenderError> {
    let ao_names = || {
        REGISTRY
            .iter()
            .filter(|t| t.reference.is_ambient())
            .map(|t| t.name)
            .collect::<Vec<_>>()
            .join(", ")
    };
    let t = REGISTRY.iter().find(|t| t.name == name.trim());
    let Some(t) = t.filter(|t| t.reference.is_ambient()) else {
        return Err(RenderError::Input(format!(
            "--ao \"{name}\": not an ambient-occlusion technique; valid: {}",
            ao_names()
        )));
    };
    if let Some(s) = shadows.iter().find(|s| s.reference.is_ambient()) {
        return Err(RenderError::Input(format!(
            "--ao {name}: --technique {} is an ambient-occlusion technique itself; with --ao name shadow techniques only",
            s.name
        )));
    }
    Ok(t)
}

/// Every WGSL module penumbra compiles, by name: the renderer's, the shared silhouette pass's
/// and every registered technique's.
pub fn all_shaders() -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = crate::renderer::shaders()
        .into_iter()
        .map(|(n, s)| (n.to_string(), s))
        .collect();
    v.push((
        "silhouette".into(),
        crate::silhouette::gpu::silhouette_source(),
    ));
    v.push(("frame-probe".into(), crate::frame::probe_source()));
    v.push((
        "gbuffer-from-depth".into(),
        crate::renderer::from_depth_source(),
    ));
    for t in REGISTRY {
        for (name, src) in (t.shaders)() {
            v.push((format!("{}/{name}", t.name), src));
        }
    }
    v
}

/// Every struct shared between Rust and WGSL, with the modules it must match in (by name).
pub fn all_shared_structs() -> Vec<(SharedStruct, Vec<String>)> {
    let frame = [
        crate::uniforms::VIEW_STRUCT,
        crate::uniforms::LIGHT_STRUCT,
        crate::scene_gpu::VERTEX_STRUCT,
        crate::silhouette::gpu::SILHOUETTE_PARAMS_STRUCT,
        crate::frame::PROBE_STRUCT,
        crate::renderer::FROM_DEPTH_STRUCT,
    ];
    let every: Vec<String> = all_shaders().into_iter().map(|(n, _)| n).collect();
    let mut v: Vec<(SharedStruct, Vec<String>)> =
        frame.iter().map(|s| (*s, every.clone())).collect();
    for t in REGISTRY {
        let own: Vec<String> = (t.shaders)()
            .into_iter()
            .map(|(n, _)| format!("{}/{n}", t.name))
            .collect();
        v.extend(t.structs.iter().map(|s| (*s, own.clone())));
    }
    v
}

/// The `--set` fuzz target's check (`fuzz/fuzz_targets/set_params.rs`, and the regression
/// test over its findings): each line of `text` is one `--set`, tried against every technique.
/// A success holds one value per declared parameter, each within its range or choices; a
/// failure is one line. Panics otherwise.
pub fn check_sets_against_every_technique(text: &str) {
    use crate::params::{ParamKind, ParamValue};
    let sets: Vec<String> = text.lines().map(str::to_string).collect();
    for info in REGISTRY {
        match info.params_from(&sets) {
            Ok(p) => {
                assert_eq!(
                    p.0.len(),
                    info.params.len(),
                    "{}: one value each",
                    info.name
                );
                for spec in info.params {
                    let v = p.0.get(spec.name).expect("declared parameter present");
                    let ok = match (spec.kind, v) {
                        (ParamKind::Float { min, max }, ParamValue::Float(x)) => {
                            x.is_finite() && *x >= min && *x <= max
                        }
                        (ParamKind::Int { min, max }, ParamValue::Int(x)) => *x >= min && *x <= max,
                        (ParamKind::Choice(c), ParamValue::Choice(s)) => c.contains(&s.as_str()),
                        _ => false,
                    };
                    assert!(
                        ok,
                        "{}: {}={v} outside {}",
                        info.name,
                        spec.name,
                        spec.domain()
                    );
                }
            }
            Err(e) => {
                let m = e.to_string();
                assert!(
                    !m.is_empty() && !m.contains('\n'),
                    "error not one line: {m:?}"
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shared::check;

    #[test]
    fn every_shader_validates() {
        let all = all_shaders();
        assert!(all.len() >= REGISTRY.len());
        for (name, src) in &all {
            crate::shaders::validate(name, src).unwrap_or_else(|e| panic!("{e}"));
        }
    }

    /// One truth for the structs Rust and WGSL share: every declared twin matches its WGSL
    /// struct field by field (name and offset) and in size, in every module of its owner
    /// that has it, and at least one module has it.
    #[test]
    fn shared_structs_match_their_wgsl_field_by_field() {
        let modules: Vec<(String, naga::Module)> = all_shaders()
            .into_iter()
            .map(|(n, s)| {
                let m = crate::shaders::validate(&n, &s).unwrap_or_else(|e| panic!("{e}"));
                (n, m)
            })
            .collect();
        for (twin, owners) in all_shared_structs() {
            let mut found = 0;
            for (name, m) in modules.iter().filter(|(n, _)| owners.contains(n)) {
                match check(m, &twin) {
                    Ok(true) => found += 1,
                    Ok(false) => {}
                    Err(e) => panic!("{name}: {e}"),
                }
            }
            assert!(
                found > 0,
                "struct {} is used by no shader of its owner",
                twin.wgsl
            );
        }
    }

    /// The check catches two fields swapped, on either side, where a size check could not:
    /// `params` and `texel` of `ShadowLight` are both `vec4<f32>`.
    #[test]
    fn swapped_fields_fail_the_struct_check() {
        let twin = crate::techniques::map_family::STRUCTS[0];
        assert_eq!(twin.wgsl, "ShadowLight");
        let (name, src) = (shadow_map::INFO.shaders)()
            .into_iter()
            .next()
            .expect("a module");
        let good = crate::shaders::validate(name, &src).expect("valid");
        assert_eq!(check(&good, &twin), Ok(true));
        // Rust side: the declaration lists the two fields the other way round.
        let mut fields = twin.fields.to_vec();
        let (i, j) = (
            fields.iter().position(|f| f.0 == "params").expect("params"),
            fields.iter().position(|f| f.0 == "texel").expect("texel"),
        );
        (fields[i].1, fields[j].1) = (fields[j].1, fields[i].1);
        let swapped = SharedStruct {
            fields: Box::leak(fields.into_boxed_slice()),
            ..twin
        };
        let e = check(&good, &swapped).expect_err("swapped Rust fields");
        assert!(e.contains("params") || e.contains("texel"), "{e}");
        // WGSL side: the struct declares them the other way round.
        let a = "    params: vec4<f32>,";
        let b = "    texel: vec4<f32>,";
        assert!(src.contains(a) && src.contains(b));
        let bad_src = src
            .replacen(a, "    PLACEHOLDER", 1)
            .replacen(b, a, 1)
            .replacen("    PLACEHOLDER", b, 1);
        let bad = crate::shaders::validate("swapped", &bad_src).expect("still valid WGSL");
        let e = check(&bad, &twin).expect_err("swapped WGSL fields");
        assert!(e.contains("texel") && e.contains("params"), "{e}");
        // And the size alone would not have told.
        assert_eq!(
            size_of::<crate::techniques::map_family::ShadowLightGpu>(),
            twin.size
        );
    }

    #[test]
    fn technique_lists_parse_and_unknown_names_list_the_valid_ones() {
        let v = parse_techniques("pcf, shadow-map,pcf").expect("list");
        assert_eq!(
            v.iter().map(|t| t.name).collect::<Vec<_>>(),
            ["pcf", "shadow-map"]
        );
        assert_eq!(parse_techniques("all").expect("all").len(), REGISTRY.len());
        let e = parse_techniques("pcf,laser")
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("laser") && e.contains("shadow-volumes"), "{e}");
        assert!(parse_techniques("pcf,").is_err());
    }

    #[test]
    fn names_are_unique_and_teaching_views_use_declared_parameters() {
        for (i, t) in REGISTRY.iter().enumerate() {
            assert!(REGISTRY[..i].iter().all(|o| o.name != t.name), "{}", t.name);
            for v in t.views {
                for s in v.sets {
                    let key = match s {
                        crate::technique::ViewSet::Value(kv) => {
                            kv.split_once('=').map(|(k, _)| k).unwrap_or(kv)
                        }
                        crate::technique::ViewSet::TunedTimes(k, _) => k,
                    };
                    assert!(t.has_param(key), "{}: view {} sets {key}", t.name, v.slug);
                }
            }
        }
    }
}
