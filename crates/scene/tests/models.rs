//! Half-edge tests on real meshes from `../shared/models/` (beside the repository root).
//! Each test is skipped, with a message saying so, when that folder is absent.

use std::path::PathBuf;

use penumbra_scene::{HalfEdgeMesh, load::load_mesh_file};

fn model(name: &str) -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/models")
        .join(name);
    if p.exists() {
        Some(p)
    } else {
        eprintln!(
            "skipped: {} not found (tests read ../shared/models beside the repository)",
            p.display()
        );
        None
    }
}

#[test]
fn spot_welds_into_a_closed_genus_0_surface() {
    let Some(p) = model("spot.obj") else { return };
    let mesh = load_mesh_file(&p).expect("spot.obj loads");
    let he = HalfEdgeMesh::from_mesh(&mesh);
    // spot is split along UV seams: without welding it would have boundary edges.
    assert!(
        he.positions.len() < mesh.positions.len(),
        "welding merged seam vertices"
    );
    assert_eq!(he.report.boundary_edges, 0, "{:?}", he.report);
    assert_eq!(he.report.non_manifold_edges, 0, "{:?}", he.report);
    assert_eq!(
        he.report.euler_characteristic(),
        2,
        "genus 0: {:?}",
        he.report
    );
    assert!(
        he.half_edges
            .iter()
            .all(|h| h.twin != penumbra_scene::halfedge::NONE)
    );
}

#[test]
fn bunny_boundary_loops_are_found() {
    let Some(p) = model("stanford-bunny.obj") else {
        return;
    };
    let mesh = load_mesh_file(&p).expect("bunny loads");
    let he = HalfEdgeMesh::from_mesh(&mesh);
    let loops = he.boundary_loops();
    // The scan has holes in its base: a handful of boundary loops, every boundary half-edge in
    // exactly one loop, and each loop closes (its last vertex leads back to its first).
    assert!(
        !loops.is_empty() && loops.len() < 20,
        "{} loops",
        loops.len()
    );
    let in_loops: usize = loops.iter().map(|l| l.len()).sum();
    assert_eq!(in_loops, he.report.boundary_edges);
    for l in &loops {
        assert!(l.len() >= 3, "a hole has at least 3 edges: {l:?}");
        let (first, last) = (l[0], *l.last().expect("non-empty"));
        let closes = he.one_ring(last).contains(&first);
        assert!(closes, "loop of {} does not close", l.len());
    }
    eprintln!(
        "bunny: {:?}, {} boundary loops of sizes {:?}",
        he.report,
        loops.len(),
        loops.iter().map(|l| l.len()).collect::<Vec<_>>()
    );
}

#[test]
fn messy_meshes_are_reported_not_fatal() {
    for name in ["suzanne.obj", "teapot.obj"] {
        let Some(p) = model(name) else { return };
        let mesh = load_mesh_file(&p).expect("loads");
        let he = HalfEdgeMesh::from_mesh(&mesh);
        // suzanne has open eye holes; the teapot has open, non-manifold seams.
        assert!(!he.report.is_closed_manifold(), "{name}: {:?}", he.report);
        assert_eq!(
            he.report.faces + he.report.degenerate_faces,
            mesh.triangle_count()
        );
        eprintln!("{name}: {:?}", he.report);
    }
}
