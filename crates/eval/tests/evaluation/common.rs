//! Shared by the tests of this binary: one GPU, one session per (scene, size, samples).

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard, OnceLock};

use penumbra_eval::compare::{ResultRow, rows};
use penumbra_eval::{Session, SessionOptions, TechniqueRun};
use penumbra_render::{Gpu, find_technique};

pub const W: usize = 640;
pub const H: usize = 360;

pub fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Gpu> = OnceLock::new();
    GPU.get_or_init(|| Gpu::new().expect("a GPU adapter (lavapipe or llvmpipe)"))
}

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A scene spec: a built-in name as it is, `examples/...` from the repository.
pub fn spec(scene: &str) -> String {
    if scene.contains('/') {
        repo().join(scene).to_string_lossy().into_owned()
    } else {
        scene.to_string()
    }
}

type Key = (String, u32, u32, u32);

/// On GL, the turn of one test at the GPU (None on Vulkan). wgpu's GL backend holds the one
/// GL context while it waits for a submission and panics when another thread waits more than
/// 6 s for it ("Could not lock adapter context"): a frame of 256 shadow volumes (multipass)
/// takes about that long here. So on GL the tests that render take turns; on Vulkan they run
/// side by side.
pub fn gpu_turn() -> Option<MutexGuard<'static, ()>> {
    static GL_TURN: Mutex<()> = Mutex::new(());
    (gpu().adapter.get_info().backend == wgpu::Backend::Gl)
        .then(|| GL_TURN.lock().unwrap_or_else(|e| e.into_inner()))
}

/// Runs `f` on the shared session of `scene` at `width × height` with `samples` area samples
/// (made the first time it is asked for; tests of one scene take turns).
pub fn with_session_at<R>(
    scene: &str,
    (width, height): (u32, u32),
    samples: u32,
    f: impl FnOnce(&mut Session<'static>) -> R,
) -> R {
    static SESSIONS: OnceLock<Mutex<HashMap<Key, &'static Mutex<Session<'static>>>>> =
        OnceLock::new();
    let key = (scene.to_string(), width, height, samples);
    // The turn first: a new session uploads the scene and draws its G-buffer, and on GL no
    // other test may draw meanwhile.
    let _turn = gpu_turn();
    let cell = {
        let mut map = SESSIONS
            .get_or_init(Default::default)
            .lock()
            .expect("sessions");
        *map.entry(key).or_insert_with(|| {
            let s = penumbra_scene::load_scene(&spec(scene)).expect("scene loads");
            let session = Session::new(gpu(), &s, SessionOptions::new(width, height, samples))
                .expect("session");
            Box::leak(Box::new(Mutex::new(session)))
        })
    };
    let mut guard = cell.lock().unwrap_or_else(|e| e.into_inner());
    f(&mut guard)
}

/// [`with_session_at`] at the acceptance size, 640×360, with 64 area samples.
pub fn with_session<R>(scene: &str, f: impl FnOnce(&mut Session<'static>) -> R) -> R {
    with_session_at(scene, (W as u32, H as u32), 64, f)
}

/// One technique's run with `sets` for its scores (`Session::run_scored`: the scored frame
/// alone, no timed frame, no FLIP), and its result rows.
pub fn run(
    session: &mut Session<'static>,
    technique: &str,
    sets: &[&str],
) -> (TechniqueRun, Vec<ResultRow>) {
    run_with(session, technique, sets, false)
}

/// [`run`] as `compare` runs it (`Session::run`): a timed frame after the scored one, whose
/// stages and measures the run reports (a figure that comes a frame late), and FLIP.
pub fn run_full(
    session: &mut Session<'static>,
    technique: &str,
    sets: &[&str],
) -> (TechniqueRun, Vec<ResultRow>) {
    run_with(session, technique, sets, true)
}

fn run_with(
    session: &mut Session<'static>,
    technique: &str,
    sets: &[&str],
    full: bool,
) -> (TechniqueRun, Vec<ResultRow>) {
    let info = find_technique(technique).expect("technique");
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let params = info.params_from(&sets).expect("params");
    let run = if full {
        session.run(info, params)
    } else {
        session.run_scored(info, params)
    }
    .expect("run");
    let rows = rows(session, &run);
    (run, rows)
}

/// The rows of `technique` with `sets` on `scene` (640×360), scores only ([`run`]).
pub fn score(scene: &str, technique: &str, sets: &[&str]) -> Vec<ResultRow> {
    with_session(scene, |s| run(s, technique, sets).1)
}

/// [`score`] with the timed frame's stages and FLIP ([`run_full`]).
pub fn score_full(scene: &str, technique: &str, sets: &[&str]) -> Vec<ResultRow> {
    with_session(scene, |s| run_full(s, technique, sets).1)
}

/// A shared model's example scene, or None (skipped; a failure when CI is set).
pub fn models_example(name: &str) -> Option<String> {
    penumbra_scene::shared_models::for_test("stanford-bunny.obj")?;
    Some(name.to_string())
}
