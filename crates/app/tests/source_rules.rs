//! The house rules, checked in the source: the render crate is layered one way (no technique
//! imports the renderer, the renderer does not know the registry), the command line names no
//! technique, buffers, textures and bind groups are created through the counting `Gpu`, and no
//! file or function grows past its size limit.

use std::path::{Path, PathBuf};

/// Most lines a source file may have.
const MAX_FILE_LINES: usize = 800;
/// Most lines a function may have (test code aside).
const MAX_FN_LINES: usize = 100;

fn crates() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Every file under `dir` ending in one of `exts`, with its text.
fn files(dir: &Path, exts: &[&str]) -> Vec<(PathBuf, String)> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return out;
    };
    let mut entries: Vec<_> = entries.flatten().map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            out.extend(files(&p, exts));
        } else if p
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| exts.contains(&e))
        {
            let text = std::fs::read_to_string(&p).expect("readable source");
            out.push((p, text));
        }
    }
    out
}

fn sources() -> Vec<(PathBuf, String)> {
    let mut out = Vec::new();
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(crates())
        .expect("crates/")
        .flatten()
        .map(|e| e.path())
        .collect();
    dirs.sort();
    for c in dirs {
        out.extend(files(&c.join("src"), &["rs", "wgsl"]));
        out.extend(files(&c.join("tests"), &["rs"]));
    }
    assert!(out.len() > 50, "found the sources ({})", out.len());
    out
}

#[test]
fn the_render_crate_is_layered_one_way() {
    let render = crates().join("render/src");
    for (p, text) in files(&render.join("techniques"), &["rs"]) {
        assert!(
            !text.contains("crate::renderer"),
            "{}: a technique imports the renderer",
            p.display()
        );
    }
    let mut renderer = files(&render.join("renderer"), &["rs"]);
    renderer.push((
        render.join("renderer.rs"),
        std::fs::read_to_string(render.join("renderer.rs")).expect("renderer.rs"),
    ));
    for (p, text) in renderer {
        for name in ["registry", "REGISTRY", "crate::techniques"] {
            assert!(
                !text.contains(name),
                "{}: the renderer knows {name}",
                p.display()
            );
        }
    }
}

#[test]
fn the_command_line_names_no_technique() {
    // lib.rs is the library's facade, not the command line: its doc example finds one by name.
    for (p, text) in files(&crates().join("app/src"), &["rs"]) {
        if p.ends_with("lib.rs") {
            continue;
        }
        for t in penumbra_render::REGISTRY {
            assert!(
                !text.contains(&format!("\"{}\"", t.name)),
                "{}: names technique {:?}: take it from the registry",
                p.display(),
                t.name
            );
        }
    }
}

/// The steady-state test and `tune --verbose` count creations through `Gpu`: nothing may go
/// around it.
#[test]
fn resources_pipelines_and_shader_modules_are_created_through_the_counting_gpu() {
    let gpu = crates().join("render/src/gpu/mod.rs");
    let this = crates().join("app/tests/source_rules.rs");
    for (p, text) in sources() {
        if p == gpu || p == this {
            continue;
        }
        for call in [
            "device.create_buffer",
            "device.create_texture",
            "device.create_bind_group(",
            "create_buffer_init(&",
            "device.create_render_pipeline",
            "device.create_compute_pipeline",
            "device.create_shader_module",
        ] {
            assert!(
                !text.contains(call),
                "{}: {call} bypasses Gpu's counters",
                p.display()
            );
        }
    }
}

/// Techniques read their parameters as typed fields (`param_set!`), never by name: no
/// string lookup is left in them.
#[test]
fn no_technique_looks_a_parameter_up_by_name() {
    let techniques = crates().join("render/src/techniques");
    let mut found = Vec::new();
    for (p, text) in files(&techniques, &["rs"]) {
        for (i, line) in text.lines().enumerate() {
            for call in [
                ".int(\"",
                ".float(\"",
                ".choice(\"",
                ".0.get(\"",
                ".get(\"",
                ".get_int(\"",
                ".get_float(\"",
                ".field(\"",
            ] {
                if line.contains(call) {
                    found.push(format!("{}:{}: {}", p.display(), i + 1, line.trim()));
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "parameters looked up by name:\n{}",
        found.join("\n")
    );
}

/// Function spans of a Rust file outside its `#[cfg(test)]` modules: (name, first line,
/// lines). rustfmt puts a function's closing brace alone at its own indentation.
fn functions(text: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let indent = |l: &str| l.len() - l.trim_start().len();
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i];
        let t = line.trim_start();
        if t.starts_with("#[cfg(test)]") {
            // Skip the item it guards (a test module) to its closing brace.
            let start = indent(line);
            let mut j = i + 1;
            while j < lines.len() && !(indent(lines[j]) == start && lines[j].trim() == "}") {
                j += 1;
            }
            i = j + 1;
            continue;
        }
        let words = t
            .trim_start_matches("pub(crate) ")
            .trim_start_matches("pub(super) ")
            .trim_start_matches("pub ")
            .trim_start_matches("const ")
            .trim_start_matches("unsafe ");
        if let Some(rest) = words.strip_prefix("fn ") {
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            let start = indent(line);
            let mut j = i;
            // A declaration without a body (a trait's) ends in `;`.
            while j < lines.len()
                && !lines[j].trim_end().ends_with('{')
                && !lines[j].trim_end().ends_with(';')
            {
                j += 1;
            }
            if j < lines.len()
                && lines[j].trim_end().ends_with('{')
                && !lines[j].trim_end().ends_with("{}")
            {
                let mut k = j + 1;
                while k < lines.len()
                    && !(indent(lines[k]) == start && lines[k].trim_start().starts_with('}'))
                {
                    k += 1;
                }
                out.push((name, i + 1, k - i + 1));
            }
        }
        i += 1;
    }
    out
}

#[test]
fn no_file_or_function_is_too_long() {
    let mut long = Vec::new();
    for (p, text) in sources() {
        let n = text.lines().count();
        if n > MAX_FILE_LINES {
            long.push(format!("{}: {n} lines", p.display()));
        }
        let is_test_file = p.components().any(|c| c.as_os_str() == "tests");
        if p.extension().is_some_and(|e| e == "rs") && !is_test_file {
            for (name, line, len) in functions(&text) {
                if len > MAX_FN_LINES {
                    long.push(format!("{}:{line}: fn {name} has {len} lines", p.display()));
                }
            }
        }
    }
    assert!(long.is_empty(), "too long:\n{}", long.join("\n"));
}

/// The function finder itself: a known file's functions, and a long one is seen.
#[test]
fn the_function_finder_sees_functions_and_skips_test_modules() {
    let src = "fn a() {\n    x();\n}\n\n#[cfg(test)]\nmod tests {\n    fn b() {\n    }\n}\n\npub fn c(\n    y: u32,\n) -> u32 {\n    y\n}\n";
    let f = functions(src);
    assert_eq!(f, vec![("a".to_string(), 1, 3), ("c".to_string(), 11, 5)]);
    let long = format!("fn big() {{\n{}}}\n", "    x();\n".repeat(120));
    assert_eq!(functions(&long)[0].2, 122);
}
