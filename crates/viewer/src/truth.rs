//! "Compare with ray-traced truth": a worker thread holds an evaluation [`Session`] for the
//! current view (the same one `penumbra compare` builds, so the numbers are compare's), traces
//! the references the techniques need and scores each side's technique when asked. When the
//! view or the scene changes the worker is cancelled (its trace stops between bands of rows)
//! and a new one starts.

use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::sync::mpsc::{Receiver, Sender, TryRecvError, channel};

use anyhow::Result;
use penumbra_eval::session::Live;
use penumbra_eval::taxonomy::ZoneGeometry;
use penumbra_eval::{Session, SessionOptions};
use penumbra_metrics::score::VisibilityScore;
use penumbra_render::{Gpu, Params, Reference, TechniqueInfo};
use penumbra_scene::{Camera, Scene};

use crate::taxonomy_view::{TaxonomyResult, taxonomy_of};

/// Area-reference samples per light (compare's default).
pub const TRUTH_SAMPLES: u32 = 64;

/// What the truth depends on: the camera, the view's size, the lights.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct TruthKey {
    /// The camera traced (the orbit's, at the moment the key was taken).
    pub(crate) camera: Camera,
    /// The 3D view's width and height in pixels.
    pub(crate) size: (u32, u32),
    /// [`ViewerState::lights_revision`](crate::ViewerState::lights_revision) when taken.
    pub(crate) lights_revision: u64,
}

/// A side's technique to score against the truth.
#[derive(Clone)]
pub(crate) struct ScoreRequest {
    /// The side asking: 0 for A, 1 for B.
    pub(crate) side: usize,
    /// The side's revision the request is for (its answer says which it answers).
    pub(crate) revision: u64,
    /// The technique to run on the truth's session.
    pub(crate) info: &'static TechniqueInfo,
    /// Its parameters.
    pub(crate) params: Params,
    /// Classify the taxonomy too (it traces the area reference: only when it is shown).
    pub(crate) taxonomy: bool,
    /// The light the taxonomy classifies.
    pub(crate) light: usize,
}

/// A failed request: which side and revision, and why.
pub(crate) struct Failed {
    /// The side that asked (0 when the worker itself failed).
    pub(crate) side: usize,
    /// The revision it asked for (0 when the worker itself failed).
    pub(crate) revision: u64,
    /// Why, as one line with its causes (`{:#}`).
    pub(crate) message: String,
}

/// A side's scores and pictures for one technique revision.
pub struct Scored {
    /// The side scored: 0 for A, 1 for B.
    pub(crate) side: usize,
    /// The side's revision scored.
    pub(crate) revision: u64,
    /// The light the taxonomy classified.
    pub light: usize,
    /// The technique scored (its registry name).
    pub(crate) technique: &'static str,
    /// The reference it was scored against (area, hard or ambient occlusion).
    pub(crate) reference: Reference,
    /// One per light (or one for the ambient layer): compare's numbers.
    pub scores: Vec<VisibilityScore>,
    /// compare's heat map (RGBA8, `size`).
    pub heat_map: Vec<u8>,
    /// The taxonomy of `light`, when it was asked for (never for an AO technique).
    pub(crate) taxonomy: Option<TaxonomyResult>,
}

/// The truth's worker thread for one [`TruthKey`]: it traces the references for that view
/// and scores the requests sent to it, until dropped (which cancels the trace).
pub(crate) struct TruthWorker {
    /// The view it traces.
    pub(crate) key: TruthKey,
    live: Live,
    requests: Sender<ScoreRequest>,
    results: Receiver<Result<Scored, Failed>>,
    /// The thread has ended (reported once).
    ended: bool,
}

/// How many references (each one pass over the rows) scoring `info` traces, with the
/// taxonomy or not.
pub fn references_needed(info: &TechniqueInfo, params: &Params, taxonomy: bool) -> u64 {
    match info.reference_for(params) {
        // The soft scores split the area reference's penumbra with the hard one.
        Reference::Area => 2,
        Reference::Ao => 1,
        // The taxonomy classifies the area reference.
        Reference::Hard => 1 + taxonomy as u64,
    }
}

impl Scored {
    /// Whether this answers `revision` as asked now (with the taxonomy of `light` if wanted).
    pub fn answers(&self, revision: u64, taxonomy: bool, light: usize) -> bool {
        self.revision == revision && (!taxonomy || (self.taxonomy.is_some() && self.light == light))
    }
}

impl TruthWorker {
    /// Starts a worker for `scene` seen through `key` (its own session; `gpu` is shared).
    pub(crate) fn start(gpu: Arc<Gpu>, scene: &Scene, key: TruthKey) -> TruthWorker {
        let live = Live::default();
        let (req_tx, req_rx) = channel::<ScoreRequest>();
        let (res_tx, res_rx) = channel();
        let mut scene = scene.clone();
        scene.camera = key.camera.clone();
        let mut opts = SessionOptions::new(key.size.0, key.size.1, TRUTH_SAMPLES);
        opts.live = Some(live.clone());
        let cancel = live.cancel.clone();
        // Detached: a cancelled trace ends at its next band, and nobody waits for it.
        std::thread::spawn(move || {
            let mut session = match Session::new(&gpu, &scene, opts) {
                Ok(s) => s,
                Err(e) => {
                    let message = format!("{e:#}");
                    let _ = res_tx.send(Err(Failed {
                        side: 0,
                        revision: 0,
                        message,
                    }));
                    return;
                }
            };
            let mut geometry = None;
            while let Ok(first) = req_rx.recv() {
                // A slider dragged asks once a frame: score only each side's latest request.
                let mut latest: [Option<ScoreRequest>; 2] = [None, None];
                for req in std::iter::once(first).chain(req_rx.try_iter()) {
                    let k = req.side.min(1);
                    latest[k] = Some(req);
                }
                for req in latest.into_iter().flatten() {
                    // A failed request (a technique that cannot run here) leaves the worker
                    // for the next one; a cancelled trace ends it.
                    let out = score(&mut session, &mut geometry, &req).map_err(|e| Failed {
                        side: req.side,
                        revision: req.revision,
                        message: format!("{e:#}"),
                    });
                    if res_tx.send(out).is_err() || cancel.load(Ordering::Relaxed) {
                        return;
                    }
                }
            }
        });
        TruthWorker {
            key,
            live,
            requests: req_tx,
            results: res_rx,
            ended: false,
        }
    }

    /// Queues `req` (only each side's latest queued request is scored).
    pub(crate) fn request(&self, req: ScoreRequest) {
        // A worker that has ended drops it (and `poll` has said so).
        let _ = self.requests.send(req);
    }

    /// Rows traced so far (over every reference).
    pub(crate) fn rows(&self) -> u64 {
        self.live.rows.load(Ordering::Relaxed)
    }

    /// The next finished result, if any. A worker that ended without a word (it panicked)
    /// reads as a failure.
    pub(crate) fn poll(&mut self) -> Option<Result<Scored, Failed>> {
        match self.results.try_recv() {
            Ok(r) => Some(r),
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) if self.ended => None,
            Err(TryRecvError::Disconnected) => Some(Err(Failed {
                side: 0,
                revision: 0,
                message: "the truth's worker thread ended".into(),
            }))
            .inspect(|_| self.ended = true),
        }
    }

    /// Whether the thread has ended (nothing more will be scored).
    pub(crate) fn ended(&self) -> bool {
        self.ended
    }
}

impl Drop for TruthWorker {
    /// Cancels the trace under way; the request channel closes with the worker, which ends the
    /// thread's loop.
    fn drop(&mut self) {
        self.live.cancel.store(true, Ordering::Relaxed);
    }
}

fn score(
    session: &mut Session,
    geometry: &mut Option<ZoneGeometry>,
    req: &ScoreRequest,
) -> Result<Scored> {
    let run = session.run(req.info, req.params.clone())?;
    let reference = req.info.reference_for(&req.params);
    let taxonomy = if !req.taxonomy || reference.is_ambient() || session.scene.lights.is_empty() {
        None
    } else {
        Some(taxonomy_of(session, geometry, &run.frame, req.light)?)
    };
    Ok(Scored {
        side: req.side,
        revision: req.revision,
        light: req.light,
        technique: req.info.name,
        reference,
        scores: run.scores,
        heat_map: run.heat_map,
        taxonomy,
    })
}
