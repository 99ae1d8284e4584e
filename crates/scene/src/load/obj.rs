//! OBJ meshes (tobj), with errors that point at the offending line.

use std::path::Path;

use glam::Vec3;

use super::{SceneError, err};
use crate::mesh::Mesh;

pub(super) fn load_obj(path: &Path) -> Result<Mesh, SceneError> {
    let label = path.display().to_string();
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let loaded = super::contain_panics(&label, "OBJ", || Ok(tobj::load_obj(path, &opts)))?;
    let (models, _materials) = loaded.map_err(|e| {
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
                        // `-k` would overflow at i64::MIN.
                        Some(k) if k < 0 && k >= -nv => {}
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

#[cfg(test)]
mod tests {
    use super::*;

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
