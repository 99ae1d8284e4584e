//! The report's page: every technique and every teaching view the registry declares, offline.

use penumbra_eval::report::{Teach, scene_report, write_index};
use penumbra_render::{REGISTRY, ViewSection};

use crate::common::with_session_at;

/// The report of the default scene at 160×90 (what it checks is which files exist, not what
/// they show): an offline page whose every image exists (three
/// references, image and heat map per shadow technique, the AO section's images, the artifacts'
/// heat maps and the inside views the registry declares), with the tuning curves and the
/// sortable table.
#[test]
fn report_writes_an_offline_page_with_all_its_images() {
    let out = std::env::temp_dir().join(format!("penumbra-report-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).expect("dir");
    let (r, j) = with_session_at("default", (160, 90), 4, |s| {
        scene_report(s, &out, "default".into(), Teach::All).expect("report")
    });
    write_index(&out, &[r], "", "").expect("index");
    let html = std::fs::read_to_string(out.join("index.html")).expect("index.html");
    assert!(
        !html.contains("src=\"http") && !html.contains("href=\"http"),
        "no network links"
    );
    let mut images = 0;
    for part in html.split("src=\"").skip(1) {
        let src = &part[..part.find('"').expect("closing quote")];
        assert!(out.join(src).exists(), "missing image {src}");
        images += 1;
    }
    let views = REGISTRY
        .iter()
        .flat_map(|t| t.views)
        .filter(|v| matches!(v.section, ViewSection::Artifact | ViewSection::Inside))
        .filter(|v| v.scene.is_none())
        .count();
    // Shadow techniques: image and heat map; the AO section: the traced AO and its ambient-only
    // image, and per AO technique its layer, its ambient-only image and its heat map.
    let ao = REGISTRY.iter().filter(|t| t.reference.is_ambient()).count();
    assert!(ao > 0);
    assert_eq!(
        images,
        3 + 2 * (REGISTRY.len() - ao) + 2 + 3 * ao + views,
        "{images} images"
    );
    assert!(html.contains("<h3>Ambient occlusion</h3>") && html.contains("error: ao_mae"));
    let artifacts = REGISTRY
        .iter()
        .flat_map(|t| t.views)
        .filter(|v| v.section == ViewSection::Artifact && v.scene.is_none())
        .count();
    assert!(html.contains("peter-panning") && html.contains("Bias tuning"));
    assert!(html.contains("double-blending") && html.contains("volume-overdraw"));
    assert!(html.contains("<svg") && html.contains("sortable"));
    // The soft techniques' profile across a penumbra, and the zones in the table.
    assert!(html.contains("A penumbra's shape") && html.contains("umbra lit %"));
    // Multipass's convergence: one scored point per N, its cost beside it.
    let points = &j["convergence"][0]["points"];
    assert!(html.contains("Convergence: <code>multipass</code>"));
    assert_eq!(points.as_array().map(|a| a.len()), Some(5), "{points}");
    assert!(points[4]["penumbra_mae"].as_f64() < points[0]["penumbra_mae"].as_f64());
    assert!(
        j["tune"]["best_wrong_pct"].is_number()
            && j["artifacts"].as_array().map(|a| a.len()) == Some(artifacts)
    );
    // Smoothies' inner-penumbra score is the method's: the page says so beside the zones.
    assert!(html.contains("the inner score is the method"));
    // A scene a view is about gets that view only (its scores, not the others' views).
    let (_, j) = with_session_at("overlap", (160, 90), 4, |s| {
        scene_report(s, &out, "overlap".into(), Teach::AboutOnly).expect("report")
    });
    let about: Vec<&str> = REGISTRY
        .iter()
        .flat_map(|t| t.views)
        .filter(|v| v.scene == Some("overlap") && v.section == ViewSection::Artifact)
        .map(|v| v.slug)
        .collect();
    let ran: Vec<&str> = j["artifacts"]
        .as_array()
        .map(|a| a.iter().filter_map(|v| v["artifact"].as_str()).collect())
        .unwrap_or_default();
    assert_eq!(ran, about);
    std::fs::remove_dir_all(&out).ok();
}
