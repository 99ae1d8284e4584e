//! `virtual-shadow-map` against the hard reference and against `cascaded` at map_size=2048
//! (4 × 2048² texels per sun), at the acceptance size (640×360).

use penumbra_eval::TechniqueRun;

use crate::common::{models_example, run, run_full, spec, with_session};

const VSM: &str = "virtual-shadow-map";

fn measure(r: &TechniqueRun, key: &str) -> f64 {
    r.frame
        .measures
        .iter()
        .find(|m| m.0 == key)
        .map(|m| m.1)
        .unwrap_or_else(|| panic!("{key} missing from {:?}", r.frame.measures))
}

/// Its wrong % and cascaded's on `scene`, with the memory check: the pool and the page table
/// together no larger than cascaded's four 2048² maps.
fn against_cascaded(scene: &str) -> (f64, f64) {
    with_session(scene, |s| {
        let (v, rows) = run_full(s, VSM, &[]);
        let (_, cascaded) = run(s, "cascaded", &["map_size=2048"]);
        assert!(
            measure(&v, "physical_bytes") <= measure(&v, "cascaded_2048_bytes"),
            "{:?}",
            v.frame.measures
        );
        eprintln!(
            "{scene}: virtual-shadow-map {:.4} %, cascaded {:.4} %",
            rows[0].score.wrong_pct, cascaded[0].score.wrong_pct
        );
        (rows[0].score.wrong_pct, cascaded[0].score.wrong_pct)
    })
}

/// The acceptance on the long view (a camera 1.7 m up over 200 m) and pillars: texels that
/// follow the screen halve the cascades' error with no more memory. Measured 0.041 % against
/// 0.122 % on the long view (its 1,080 pages at level bias −2 overflow the 961-page pool, so
/// the frame runs a level coarser, 346 pages) and 0.025 % against 0.062 % on pillars (817
/// pages), Vulkan and GL alike.
#[test]
fn virtual_maps_halve_cascades_on_the_long_view() {
    if let Some(scene) = models_example(&spec("examples/long-view.toml")) {
        let (v, c) = against_cascaded(&scene);
        assert!(v <= 0.5 * c, "virtual {v} against cascaded {c}");
    }
}

#[test]
fn virtual_maps_halve_cascades_on_pillars() {
    let (v, c) = against_cascaded("pillars");
    assert!(v <= 0.5 * c, "virtual {v} against cascaded {c}");
}

/// The scored frame requests and draws its pages (every one requested is drawn: nothing was
/// held); the next frame, the same view, draws none and keeps them all.
#[test]
fn a_still_second_frame_draws_no_pages() {
    with_session("pillars", |s| {
        let (v, _) = run_full(s, VSM, &[]);
        // `run`'s measures are its second frame's (the timed one, the same view)
        let requested = measure(&v, "pages_requested");
        assert!(requested > 100.0, "{requested}");
        assert_eq!(measure(&v, "pages_drawn"), 0.0);
        assert_eq!(measure(&v, "pages_cached"), requested);
        assert_eq!(measure(&v, "pages_drawn_since_built"), requested);
    });
}

/// A spot light and a point light get one perspective virtual map each: scored on
/// many-occluders (sun, point light, spot) and default (a point light), below 1 % wrong on
/// every light (measured 0.26, 0.68, 0.52 % there with the PCF lookup, where cascaded, one map
/// for the point and the spot, has 0.64, 1.08, 1.21 %; 0.012 % on default).
#[test]
fn point_and_spot_lights_are_scored() {
    for scene in ["many-occluders", "default"] {
        let rows = with_session(scene, |s| run_full(s, VSM, &[]).1);
        for r in &rows {
            assert!(r.score.wrong_pct < 1.0, "{scene}: {r:?}");
        }
    }
}
