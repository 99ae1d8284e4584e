//! The exact hard shadows for many occluders, `partitioned-shadow-volumes` and `svbsp`,
//! against the hard reference (and PSV against `shadow-volumes`), at the acceptance size
//! (640×360).

use penumbra_render::Reference;

use crate::common::{models_example, run, run_full, spec, with_session};

const PSV: &str = "partitioned-shadow-volumes";

/// Both walks: every light's wrong % ≤ 0.05 (the acceptance bound: PSV answers the
/// reference's own question, is the segment from the geometric origin to the light blocked,
/// so only points within rounding of a shadow boundary may differ) and ≤ shadow-volumes' on
/// the same light; the two walks give the same pixels.
fn assert_exact(scene: &str) {
    with_session(scene, |s| {
        let (_, volumes) = run(s, "shadow-volumes", &[]);
        let (stack, rows) = run(s, PSV, &["walk=stack"]);
        let (stackless, rows_stackless) = run(s, PSV, &["walk=stackless"]);
        assert_eq!(rows.len(), s.scene.lights.len());
        for ((row, other), sv) in rows.iter().zip(&rows_stackless).zip(&volumes) {
            eprintln!(
                "{scene} light {:?}: psv {:.4} %, shadow-volumes {:.4} %",
                row.light, row.score.wrong_pct, sv.score.wrong_pct
            );
            assert!(row.score.wrong_pct <= 0.05, "{scene}: {row:?}");
            assert!(
                row.score.wrong_pct <= sv.score.wrong_pct,
                "{scene}: psv {row:?} against shadow-volumes {sv:?}"
            );
            assert_eq!(row.score.wrong_pct, other.score.wrong_pct, "{scene}");
        }
        assert!(
            stack.frame.visibility == stackless.frame.visibility,
            "{scene}: the walks differ"
        );
    });
}

#[test]
fn psv_is_exact_on_default() {
    assert_exact("default");
}

#[test]
fn psv_is_exact_on_room() {
    assert_exact("room");
}

#[test]
fn psv_is_exact_on_pillars() {
    assert_exact("pillars");
}

#[test]
fn psv_is_exact_on_every_light_of_two_lights() {
    assert_exact(&spec("examples/two-lights.toml"));
}

/// Every example with meshes from `../shared/models` (the bunny's holes, suzanne's loose parts,
/// seams, self-intersections; long-view's 200 m ground): PSV needs no adjacency and no closed
/// mesh.
#[test]
fn psv_is_exact_on_the_mesh_examples() {
    for example in [
        "examples/models.toml",
        "examples/bunny.toml",
        "examples/soft-bunny.toml",
        "examples/soft-cow.toml",
        "examples/lone-spot.toml",
        "examples/soft-sun.toml",
        "examples/long-view.toml",
    ] {
        if let Some(scene) = models_example(&spec(example)) {
            assert_exact(&scene);
        }
    }
}

/// The built-in scene for many occluders is what it claims: at least 2,000 separate open
/// casters, several lights, at least 30 % of its surface pixels in shadow (the reference's,
/// averaged over the lights); and PSV is exact there too.
#[test]
fn many_occluders_has_them_and_psv_is_exact_there() {
    with_session("many-occluders", |s| {
        let open = s
            .scene
            .objects
            .iter()
            .filter(|o| !penumbra_render::scene_gpu::closed_outward(o))
            .count();
        assert!(open >= 2000, "{open} open objects");
        let lights = s.scene.lights.len();
        assert!(lights >= 3, "{lights} lights");
        let hard = s.reference(Reference::Hard).expect("hard").values.clone();
        let (mut shadowed, mut scored) = (0usize, 0usize);
        for v in &hard {
            if !v.is_nan() {
                scored += 1;
                shadowed += (*v < 0.5) as usize;
            }
        }
        let share = 100.0 * shadowed as f64 / scored.max(1) as f64;
        eprintln!("many-occluders: {share:.1} % of the scored pixels in shadow");
        assert!(share >= 30.0, "{share:.1} % in shadow");
    });
    assert_exact("many-occluders");
    assert_svbsp_exact("many-occluders");
}

/// `svbsp`: every light's wrong % ≤ 0.05 (the acceptance bound: its fragments are the exact
/// lit and shadowed parts of every polygon, tested per pixel against the G-buffer's point).
fn assert_svbsp_exact(scene: &str) {
    with_session(scene, |s| {
        let (r, rows) = run_full(s, "svbsp", &[]);
        assert_eq!(rows.len(), s.scene.lights.len());
        for row in &rows {
            eprintln!(
                "{scene} svbsp light {:?}: {:.4} %",
                row.light, row.score.wrong_pct
            );
            assert!(row.score.wrong_pct <= 0.05, "{scene}: {row:?}");
        }
        // The build is reported apart from the frame.
        let built = r.frame.measures.iter().find(|m| m.0 == "build_ms");
        assert!(built.is_some_and(|m| m.1 > 0.0), "{:?}", r.frame.measures);
    });
}

#[test]
fn svbsp_is_exact_on_default_and_room() {
    assert_svbsp_exact("default");
    assert_svbsp_exact("room");
}

/// The tree's shape depends on the order the GPU runs the insertions in; the answer must not:
/// three runs give the same pixels, bit for bit (soft-bunny: its thin, grazing triangles
/// were where a margin-less build answered differently from run to run).
#[test]
fn psv_gives_the_same_pixels_on_every_run() {
    let Some(scene) = models_example(&spec("examples/soft-bunny.toml")) else {
        return;
    };
    with_session(&scene, |s| {
        let first = run(s, PSV, &[]).0.frame.visibility;
        for _ in 0..2 {
            assert!(run(s, PSV, &[]).0.frame.visibility == first);
        }
    });
}

/// `debug=nodes` tints the surfaces by the nodes visited, and leaves the visibility as it is.
#[test]
fn the_nodes_view_tints_without_changing_the_shadows() {
    with_session("default", |s| {
        let plain = run(s, PSV, &[]).0.frame;
        let debug = run(s, PSV, &["debug=nodes"]).0.frame;
        assert!(plain.visibility == debug.visibility);
        let changed = plain
            .color
            .chunks(4)
            .zip(debug.color.chunks(4))
            .filter(|(a, b)| a != b)
            .count();
        // Every surface pixel is tinted (one node visited at least); the background is not.
        let surfaces = plain.position.iter().filter(|p| p[0].is_finite()).count();
        assert!(changed * 10 >= surfaces * 9, "{changed} of {surfaces}");
    });
}
