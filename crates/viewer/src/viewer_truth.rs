//! The viewer's side of the truth: (re)starting the worker when the view holds still on a new
//! camera, size or lights, asking it to score each side's current technique, and turning its
//! answers into the overlay textures.

use std::sync::Arc;
use std::time::{Duration, Instant};

use penumbra_render::Gpu;

use crate::state::Overlay;
use crate::truth::{ScoreRequest, Scored, TruthKey, TruthWorker};
use crate::viewer::Viewer;

impl Viewer {
    fn truth_key(&self) -> TruthKey {
        TruthKey {
            camera: self.state.orbit.camera(),
            size: (self.viewport_px[2], self.viewport_px[3]),
            lights_revision: self.state.lights_revision,
        }
    }

    /// Whether side A's answer should carry the taxonomy (only when it is shown).
    pub(crate) fn wants_taxonomy(&self, k: usize) -> bool {
        k == 0 && self.state.overlay == Overlay::Taxonomy && !self.state.scene.lights.is_empty()
    }

    /// Starts, restarts or stops the worker, and sends it what is not scored yet.
    pub(crate) fn sync_truth(&mut self) {
        if self.state.b.is_none() {
            self.scored[1] = None;
            self.pending[1] = None;
        }
        if !self.state.compare {
            self.truth = None;
            self.last_key = None;
            self.clear_scores();
            return;
        }
        let key = self.truth_key();
        let current = self.truth.as_ref().is_some_and(|w| w.key == key);
        if !current {
            // A moving view restarts nothing until it has held still for STILL.
            let still = match &self.last_key {
                Some((k, since)) if *k == key => since.elapsed() >= STILL,
                _ => false,
            };
            if still {
                self.truth = Some(TruthWorker::start(
                    self.truth_gpu(),
                    &self.state.scene,
                    key.clone(),
                ));
            } else {
                self.truth = None;
            }
            self.clear_scores();
        }
        if self.last_key.as_ref().is_none_or(|(k, _)| *k != key) {
            self.last_key = Some((key, Instant::now()));
        }
        let Some(worker) = &self.truth else { return };
        if worker.ended() {
            return;
        }
        for k in 0..2 {
            let Some(side) = self.state.side(k) else {
                continue;
            };
            let taxonomy = self.wants_taxonomy(k);
            let light = self.state.light;
            let scored = self.scored[k]
                .as_ref()
                .is_some_and(|s| s.answers(side.revision, taxonomy, light));
            let asked = self.pending[k] == Some((side.revision, taxonomy, light));
            if !scored && !asked {
                worker.request(ScoreRequest {
                    side: k,
                    revision: side.revision,
                    info: side.technique,
                    params: side.params.clone(),
                    taxonomy,
                    light,
                });
                self.pending[k] = Some((side.revision, taxonomy, light));
                self.truth_error = None;
            }
        }
    }

    /// The device the truth's sessions render on: a second one, opened once, so that its
    /// errors and the frame's never meet in one device's error slot.
    fn truth_gpu(&mut self) -> Arc<Gpu> {
        let frame_gpu = &self.gpu;
        self.truth_device
            .get_or_insert_with(|| match Gpu::new() {
                Ok(g) => Arc::new(g),
                // No second device: share the frame's.
                Err(_) => frame_gpu.clone(),
            })
            .clone()
    }

    /// Starts the worker for the current view now, without waiting for the view to hold
    /// still (`--frames`, whose view does not move), and asks for the scores.
    pub fn start_truth(&mut self) {
        self.last_key = Some((self.truth_key(), Instant::now() - STILL));
        self.sync_truth();
    }

    fn clear_scores(&mut self) {
        self.scored = [None, None];
        self.pending = [None, None];
        self.overlay_ids = [None, None];
        self.overlays.clear();
        self.overlay_sig = None;
        self.truth_error = None;
    }

    /// Takes the worker's finished answers (those still current) and uploads their pictures.
    pub(crate) fn poll_truth(&mut self) {
        let Some(worker) = &mut self.truth else {
            return;
        };
        while let Some(r) = worker.poll() {
            match r {
                Ok(s) => {
                    let k = s.side.min(1);
                    let rev = self.state.side(k).map(|s| s.revision);
                    if self.pending[k].is_some_and(|(r, _, _)| r == s.revision) {
                        self.pending[k] = None;
                    }
                    if rev == Some(s.revision) {
                        self.scored[k] = Some(s);
                    }
                }
                Err(f) => {
                    let k = f.side.min(1);
                    if self.pending[k].is_some_and(|(r, _, _)| r == f.revision) {
                        self.pending[k] = None;
                    }
                    // The first word is the telling one ("the worker ended" follows it).
                    if self.truth_error.is_none() {
                        self.truth_error = Some(f.message);
                    }
                }
            }
        }
        self.upload_overlays();
    }

    /// Whether side `k`'s answer is the one its current technique, parameters and (for the
    /// taxonomy) light ask for.
    pub(crate) fn is_current(&self, k: usize) -> bool {
        match (self.state.side(k), &self.scored[k.min(1)]) {
            (Some(side), Some(s)) => {
                s.answers(side.revision, self.wants_taxonomy(k), self.state.light)
            }
            _ => false,
        }
    }

    /// Blocks until every side's current technique is scored (tests and `--frames`), or
    /// `timeout` passes: Err says why not (the worker's own error, or the time).
    pub fn wait_for_truth(&mut self, timeout: Duration) -> Result<(), String> {
        let start = Instant::now();
        loop {
            self.poll_truth();
            let b = self.state.b.is_some();
            if self.is_current(0) && (!b || self.is_current(1)) {
                return Ok(());
            }
            if let Some(e) = &self.truth_error {
                return Err(e.clone());
            }
            if self.truth.is_none() {
                return Err("the truth is not being traced (is the comparison on?)".into());
            }
            if start.elapsed() > timeout {
                return Err(format!(
                    "the ray-traced truth did not finish within {timeout:?}"
                ));
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// The scores of side `k`, if current.
    pub fn scored(&self, k: usize) -> Option<&Scored> {
        self.scored[k].as_ref()
    }

    /// The overlay pictures of the current answers: side A's and B's heat maps, or for the
    /// taxonomy side A's truth (left) and its technique's (right).
    fn upload_overlays(&mut self) {
        let (w, h) = match &self.truth {
            Some(t) => (t.key.size.0 as usize, t.key.size.1 as usize),
            None => return,
        };
        // Uploaded again only when the answers or the overlay changed.
        let sig = (
            self.state.overlay,
            [0, 1].map(|k| self.scored[k].as_ref().map(|s| (s.revision, s.light))),
            (w, h),
        );
        if self.overlay_sig == Some(sig) {
            return;
        }
        self.overlay_sig = Some(sig);
        let pictures: [Option<&[u8]>; 2] = match self.state.overlay {
            Overlay::None => [None, None],
            Overlay::Error => [0, 1].map(|k| self.scored[k].as_ref().map(|s| &s.heat_map[..])),
            Overlay::Taxonomy => match self.scored[0].as_ref().and_then(|s| s.taxonomy.as_ref()) {
                Some(t) => [Some(&t.truth_rgba[..]), Some(&t.technique_rgba[..])],
                None => [None, None],
            },
        };
        let mut handles = Vec::new();
        let mut ids = [None, None];
        for (k, rgba) in pictures.into_iter().enumerate() {
            if let Some(rgba) = rgba.filter(|p| p.len() == w * h * 4) {
                let image = egui::ColorImage::from_rgba_unmultiplied([w, h], rgba);
                let t = self.ctx.load_texture(
                    format!("overlay {k}"),
                    image,
                    egui::TextureOptions::NEAREST,
                );
                ids[k] = Some(t.id());
                handles.push(t);
            }
        }
        self.overlays = handles;
        self.overlay_ids = ids;
    }
}

/// How long the view must hold still before the truth is traced for it.
pub const STILL: Duration = Duration::from_millis(250);

/// How long `--frames` waits for the truth before giving up.
pub const TRUTH_TIMEOUT: Duration = Duration::from_secs(600);
