//! The shadow taxonomy (`penumbra_eval::taxonomy`) on real frames: the built-in `default`
//! scene (ground, sphere, box, ring, pole, panel under a point light of radius 0.15), the same
//! with a point light of radius 0, and a ring lying on the ground under a low light, which
//! shadows its own far side through its hole. Small frames (192×108, 64 area samples) on the
//! software rasterisers.

use std::collections::HashMap;
use std::path::Path;
use std::sync::{Mutex, MutexGuard, OnceLock};

use glam::Vec3;
use penumbra_eval::taxonomy::{
    Exposure, Zone, ZoneCounts, ZoneGeometry, agreement, area_truth, classify, counts,
    counts_where, zone_image,
};
use penumbra_eval::{Session, SessionOptions};
use penumbra_render::{Gpu, Reference};
use penumbra_scene::Scene;

const W: u32 = 192;
const H: u32 = 108;
const SAMPLES: u32 = 64;

fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Gpu> = OnceLock::new();
    GPU.get_or_init(|| Gpu::new().expect("a GPU adapter (lavapipe or llvmpipe)"))
}

/// On GL the tests that render take turns (wgpu's GL backend holds its one context while it
/// waits: see the evaluation tests' `gpu_turn`); on Vulkan they run side by side.
fn gpu_turn() -> Option<MutexGuard<'static, ()>> {
    static GL_TURN: Mutex<()> = Mutex::new(());
    (gpu().adapter.get_info().backend == wgpu::Backend::Gl)
        .then(|| GL_TURN.lock().unwrap_or_else(|e| e.into_inner()))
}

/// A session, its zone geometry and the truth's zones and references for light 0.
struct Fixture {
    session: Session<'static>,
    geometry: ZoneGeometry,
    truth: Vec<Zone>,
    hard: Vec<f32>,
}

impl Fixture {
    fn object(&self, name: &str) -> u32 {
        let objects = &self.session.scene.objects;
        objects
            .iter()
            .position(|o| o.name == name)
            .unwrap_or_else(|| panic!("no object {name} in {}", self.session.scene.name))
            as u32
    }

    /// The truth's zone counts on one object's pixels.
    fn on(&self, name: &str) -> ZoneCounts {
        let id = self.object(name);
        counts_where(&self.truth, |i| self.geometry.receiver[i] == id)
    }
}

/// Runs `f` on the fixture called `key`, made from `scene()` the first time.
fn with_fixture<R>(key: &str, scene: fn() -> Scene, f: impl FnOnce(&Fixture) -> R) -> R {
    type Cells = Mutex<HashMap<String, &'static Mutex<Fixture>>>;
    static FIXTURES: OnceLock<Cells> = OnceLock::new();
    let cell = {
        let mut map = FIXTURES
            .get_or_init(Default::default)
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        *map.entry(key.to_string()).or_insert_with(|| {
            let _turn = gpu_turn();
            let mut session =
                Session::new(gpu(), &scene(), SessionOptions::new(W, H, SAMPLES)).expect("session");
            let geometry = ZoneGeometry::of_session(&session);
            let truth = area_truth(&mut session, &geometry, 0).expect("area reference");
            let hard = session
                .reference(Reference::Hard)
                .expect("hard")
                .values
                .clone();
            let png = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("taxonomy-{key}.png"));
            image::save_buffer(&png, &zone_image(&truth), W, H, image::ColorType::Rgba8)
                .expect("zone image");
            eprintln!("{key}: {:?} ({})", counts(&truth), png.display());
            let fixture = Fixture {
                session,
                geometry,
                truth,
                hard,
            };
            Box::leak(Box::new(Mutex::new(fixture)))
        })
    };
    let guard = cell.lock().unwrap_or_else(|e| e.into_inner());
    f(&guard)
}

fn default_scene() -> Scene {
    penumbra_scene::load_scene("default").expect("default scene")
}

/// `default` with its light shrunk to a point.
fn default_point_light() -> Scene {
    let mut s = default_scene();
    s.lights[0].radius = 0.0;
    s
}

/// A ring (torus, major radius 0.8, tube 0.25) lying on the ground, and a light 6 m away only
/// ~10° above the ring's centre: from the inner side of the ring's far half, which faces the
/// light, the ray to it crosses the hole (1.1 m) rising only ~0.19 m, into the near half
/// (0.5 m tall). The camera looks over the near half onto that inner side.
const RING: &str = r#"
name = "ring-on-ground"
[camera]
position = [3.0, 2.6, 1.2]
target = [-0.2, 0.25, 0.0]
fov_y_deg = 35.0
[[light]]
kind = "point"
position = [6.0, 1.3, 0.0]
radius = 0.1
[[object]]
name = "ground"
mesh = "plane"
size = [8.0, 8.0]
[[object]]
name = "ring"
mesh = "torus"
size = [0.8, 0.25]
translate = [0.0, 0.25, 0.0]
"#;

/// `examples/bunny.toml`: the Stanford bunny on a ground plane under a point light of radius
/// 0.1, when ../shared/models has it.
fn bunny_scene() -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/bunny.toml");
    penumbra_scene::load::load_scene_file(&path).expect("bunny scene")
}

fn ring_scene() -> Scene {
    let source = penumbra_scene::load::Source {
        label: "ring-on-ground.toml",
        dir: Path::new("."),
    };
    penumbra_scene::load::parse_scene_toml(RING, &source).expect("ring scene")
}

/// The sphere and the box are convex: nothing of either stands between another part of it
/// and the light, so neither has a single self-shadowed pixel; both are seen lit, and the
/// sphere is also seen in attached shadow (so the zero is not for want of pixels).
#[test]
fn convex_solids_have_no_self_shadow() {
    with_fixture("default", default_scene, |f| {
        let (sphere, boxed) = (f.on("sphere"), f.on("box"));
        eprintln!("sphere {sphere:?}\nbox {boxed:?}\nring {:?}", f.on("ring"));
        assert_eq!(sphere.get(Zone::SelfShadow), 0, "sphere: {sphere:?}");
        assert_eq!(boxed.get(Zone::SelfShadow), 0, "box: {boxed:?}");
        // Tens of pixels of each at 192×108 (the sphere is ~25 pixels across).
        assert!(
            sphere.get(Zone::Lit) > 20 && sphere.get(Zone::Attached) > 20,
            "{sphere:?}"
        );
        assert!(boxed.get(Zone::Lit) > 20, "{boxed:?}");
    });
}

/// The ground around the point under the sphere's centre (where it rests) is in the sphere's
/// umbra: every ground pixel within 0.25 m of it is a cast shadow whose blocker is the sphere.
/// (Within 0.25 m the sphere hides the light with an angular margin of ≥ 0.17 rad, six times
/// the emitter's 0.03 rad; the ground nearer than ~0.13 m in front of the contact is hidden
/// from the camera by the sphere itself.)
#[test]
fn the_ground_under_the_sphere_is_cast_shadow() {
    with_fixture("default", default_scene, |f| {
        let (ground, sphere) = (f.object("ground"), f.object("sphere"));
        let o = &f.session.scene.objects[sphere as usize];
        let centre = o.transform.transform_point3(Vec3::ZERO);
        let below = Vec3::new(centre.x, 0.0, centre.z);
        let near: Vec<usize> = (0..f.geometry.pixels())
            .filter(|&i| f.geometry.receiver[i] == ground)
            .filter(|&i| Vec3::from(f.session.base.position[i]).distance(below) < 0.25)
            .collect();
        eprintln!("{} ground pixels within 0.25 m of {below}", near.len());
        assert!(
            near.len() >= 3,
            "ground pixels near {below}: {}",
            near.len()
        );
        for &i in &near {
            assert_eq!(f.truth[i], Zone::CastShadow, "pixel {i}");
            assert_eq!(
                f.geometry.at(i, 0),
                Exposure::Facing {
                    blocker: Some(sphere)
                },
                "pixel {i}"
            );
        }
    });
}

/// The sphere's far side from the light is in attached shadow: every sphere pixel whose
/// normal faces away from the light (N·L < 0, computed here from the G-buffer) is Attached,
/// there are tens of them, and the Attached pixels' normals point away from the light on
/// average.
#[test]
fn the_far_side_of_the_sphere_is_attached() {
    with_fixture("default", default_scene, |f| {
        let sphere = f.object("sphere");
        let light = &f.session.scene.lights[0];
        let n_dot_l = |i: usize| {
            let p = Vec3::from(f.session.base.position[i]);
            Vec3::from(f.session.base.normal[i]).dot(light.dir_to_light(p))
        };
        let pixels: Vec<usize> = (0..f.geometry.pixels())
            .filter(|&i| f.geometry.receiver[i] == sphere)
            .collect();
        let away: Vec<usize> = pixels
            .iter()
            .copied()
            .filter(|&i| n_dot_l(i) < 0.0)
            .collect();
        let attached: Vec<usize> = pixels
            .iter()
            .copied()
            .filter(|&i| f.truth[i] == Zone::Attached)
            .collect();
        let turned = pixels
            .iter()
            .filter(|&&i| f.geometry.at(i, 0) == Exposure::TurnedAway)
            .count();
        eprintln!(
            "sphere: {} pixels, {} with N·L < 0, {} attached ({turned} past the mesh's terminator)",
            pixels.len(),
            away.len(),
            attached.len()
        );
        assert!(away.len() > 20, "{} sphere pixels face away", away.len());
        for &i in &away {
            assert_eq!(f.truth[i], Zone::Attached, "pixel {i}: N·L {}", n_dot_l(i));
        }
        let mean = attached.iter().map(|&i| n_dot_l(i)).sum::<f32>() / attached.len() as f32;
        assert!(mean < -0.1, "attached pixels' mean N·L {mean}");
    });
}

/// A point light (radius 0) casts no penumbra: the area reference is the hard one, so no
/// pixel is inner or outer penumbra, while umbrae remain. The same scene with the default
/// radius 0.15 has both penumbrae.
#[test]
fn a_point_light_has_no_penumbra_and_an_extended_one_has_both() {
    let point = with_fixture("default-point", default_point_light, |f| counts(&f.truth));
    let extended = with_fixture("default", default_scene, |f| counts(&f.truth));
    eprintln!("point {point:?}\nextended {extended:?}");
    assert_eq!(point.penumbra(), 0, "{point:?}");
    assert!(point.get(Zone::CastShadow) > 100, "{point:?}");
    // Hundreds of each at 192×108: the ring's and the box's penumbrae are ~10 cm wide.
    assert!(extended.get(Zone::InnerPenumbra) > 20, "{extended:?}");
    assert!(extended.get(Zone::OuterPenumbra) > 20, "{extended:?}");
}

/// A ring lying on the ground under a low light shadows the inner side of its own far half:
/// SelfShadow pixels appear on it, each with the ring as its centre ray's blocker, and the
/// ground inside and behind it is in the ring's cast shadow.
#[test]
fn a_concave_ring_shadows_itself() {
    with_fixture("ring", ring_scene, |f| {
        let (ring, ground) = (f.on("ring"), f.on("ground"));
        eprintln!("ring {ring:?}\nground {ground:?}");
        let id = f.object("ring");
        assert!(ring.get(Zone::SelfShadow) > 20, "ring: {ring:?}");
        for i in (0..f.geometry.pixels()).filter(|&i| f.truth[i] == Zone::SelfShadow) {
            assert_eq!(f.geometry.receiver[i], id, "pixel {i}");
            assert_eq!(f.geometry.at(i, 0), Exposure::Facing { blocker: Some(id) });
        }
        assert!(ground.get(Zone::CastShadow) > 20, "ground: {ground:?}");
        assert_eq!(
            ground.get(Zone::SelfShadow),
            0,
            "a plane cannot shadow itself"
        );
    });
}

/// The classification of any visibility: the hard reference's values (0 or 1) give only
/// lit, attached, cast and self-shadow, umbra exactly where the precomputed centre ray is
/// blocked (the hard reference casts that ray too, as packets through another BVH); the
/// truth agrees with itself on every zone; and the hard reference, taken as a technique,
/// models none of the truth's penumbra and all of its attached shadow.
#[test]
fn classify_takes_any_visibility() {
    with_fixture("default", default_scene, |f| {
        let lights = f.session.scene.lights.len();
        let hard = classify(&f.geometry, &f.hard, lights, 0);
        let c = counts(&hard);
        eprintln!("hard {c:?}");
        assert_eq!(c.penumbra(), 0, "{c:?}");
        let mut facing = 0;
        for (i, zone) in hard.iter().enumerate() {
            if let Exposure::Facing { blocker } = f.geometry.at(i, 0) {
                facing += 1;
                assert_eq!(zone.is_umbra(), blocker.is_some(), "pixel {i}");
            }
        }
        assert!(facing > 5000, "{facing} facing pixels");

        for (zone, truth, same) in agreement(&f.truth, &f.truth) {
            assert_eq!(truth, same, "{zone:?}");
        }
        let rows = agreement(&f.truth, &hard);
        let row = |z: Zone| rows[z.index()];
        for z in [Zone::InnerPenumbra, Zone::OuterPenumbra] {
            let (_, truth, same) = row(z);
            assert!(truth > 0 && same == 0, "{z:?}: {truth} {same}");
        }
        for z in [Zone::Attached, Zone::NoSurface] {
            let (_, truth, same) = row(z);
            assert_eq!(truth, same, "{z:?}");
        }
        // Lit by the whole emitter means lit at its centre, but for an occluder thinner than
        // the samples' spacing; the default scene has none.
        let (_, lit, same) = row(Zone::Lit);
        assert_eq!(lit, same, "lit: {lit} {same}");
    });
}

/// Every zone has its own words and its own colour, and the image is those colours.
#[test]
fn zones_have_distinct_labels_and_colours() {
    for (i, a) in Zone::ALL.iter().enumerate() {
        assert_eq!(a.index(), i);
        for b in &Zone::ALL[i + 1..] {
            assert_ne!(a.label(), b.label());
            let (ca, cb) = (a.color(), b.color());
            // Apart by at least 60 in some channel (of 255): told apart at a glance.
            let apart = (0..3).map(|k| ca[k].abs_diff(cb[k])).max().unwrap_or(0);
            assert!(apart >= 60, "{a:?} {ca:?} vs {b:?} {cb:?}");
        }
    }
    let img = zone_image(&[Zone::Lit, Zone::SelfShadow]);
    assert_eq!(img[..4], Zone::Lit.color());
    assert_eq!(img[4..], Zone::SelfShadow.color());
}

/// The ring's tube has 24 sides: its flat facets turn away from the light up to 15° before
/// the interpolated normal does, and from the pixels in that band the centre ray goes back
/// into the tube's own facets within a few centimetres. That is the tessellated surface's
/// attached shadow (the "shadow terminator"), not the ring shadowing itself: those pixels
/// are [`Exposure::TurnedAway`], classified as the terminator band whatever the visibility,
/// and all lie
/// where the interpolated N·L is below sin 16° ≈ 0.28 (the facet's angle to its corners'
/// normals, 15° around the tube and 5.6° along it, with margin).
#[test]
fn the_tessellated_terminator_is_attached_not_self_shadow() {
    with_fixture("ring", ring_scene, |f| {
        let light = &f.session.scene.lights[0];
        let turned: Vec<usize> = (0..f.geometry.pixels())
            .filter(|&i| f.geometry.at(i, 0) == Exposure::TurnedAway)
            .collect();
        eprintln!("{} ring pixels past the facets' terminator", turned.len());
        assert!(
            !turned.is_empty(),
            "the ring's tessellation shows its terminator"
        );
        let id = f.object("ring");
        for &i in &turned {
            let p = Vec3::from(f.session.base.position[i]);
            let n_dot_l = Vec3::from(f.session.base.normal[i]).dot(light.dir_to_light(p));
            assert!(n_dot_l > 0.0 && n_dot_l < 0.28, "pixel {i}: N·L {n_dot_l}");
            assert_eq!(f.geometry.receiver[i], id, "pixel {i}");
            for v in [0.0, 0.5, 1.0] {
                let z = penumbra_eval::taxonomy::zone_of(f.geometry.at(i, 0), id, v);
                assert_eq!(z, Zone::Terminator, "pixel {i}, v {v}");
            }
        }
    });
}

/// The Stanford bunny (from ../shared/models: skipped where it is missing, a failure when CI
/// is set) is concave: under its light its head and ears shadow its own body.
#[test]
fn the_bunny_shadows_itself() {
    if penumbra_scene::shared_models::for_test("stanford-bunny.obj").is_none() {
        return;
    }
    with_fixture("bunny", bunny_scene, |f| {
        let bunny = f.on("bunny");
        eprintln!("bunny {bunny:?}");
        assert!(bunny.get(Zone::SelfShadow) > 20, "{bunny:?}");
    });
}
