//! The viewer's side of the truth: (re)starting the worker when the view holds still on a new
//! camera, size or lights, asking it to score each side's current technique, and turning its
//! answers into the overlay textures.

use std::time::Duration;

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

    /// Starts, restarts or stops the worker, and sends it what is not scored yet.
    pub(crate) fn sync_truth(&mut self) {
        if !self.state.compare {
            self.truth = None;
            self.last_key = None;
            self.clear_scores();
            return;
        }
        let key = self.truth_key();
        let current = self.truth.as_ref().is_some_and(|w| w.key == key);
        if !current {
            // A moving view restarts nothing until it holds still for a frame.
            if self.last_key.as_ref() == Some(&key) {
                self.truth = Some(TruthWorker::start(
                    self.gpu.clone(),
                    &self.state.scene,
                    key.clone(),
                ));
                self.clear_scores();
            } else {
                self.truth = None;
                self.clear_scores();
            }
        }
        self.last_key = Some(key);
        let Some(worker) = &self.truth else { return };
        let sides = [Some(&self.state.a), self.state.b.as_ref()];
        for (k, side) in sides.into_iter().enumerate() {
            let Some(side) = side else { continue };
            let scored = self.scored[k]
                .as_ref()
                .is_some_and(|s| s.revision == side.revision && s.light == self.state.light);
            let asked = self.pending[k] == Some(side.revision);
            if !scored && !asked {
                worker.request(ScoreRequest {
                    side: k,
                    revision: side.revision,
                    info: side.technique,
                    params: side.params.clone(),
                    light: self.state.light,
                });
                self.pending[k] = Some(side.revision);
            }
        }
    }

    /// Starts the worker for the current view now, without waiting for the view to hold
    /// still (`--frames`, whose view does not move), and asks for the scores.
    pub fn start_truth(&mut self) {
        self.last_key = Some(self.truth_key());
        self.sync_truth();
    }

    fn clear_scores(&mut self) {
        self.scored = [None, None];
        self.pending = [None, None];
        self.overlay_ids = [None, None];
        self.overlays.clear();
        self.truth_error = None;
    }

    /// Takes the worker's finished answers (those still current) and uploads their pictures.
    pub(crate) fn poll_truth(&mut self) {
        let Some(worker) = &self.truth else { return };
        while let Some(r) = worker.poll() {
            match r {
                Ok(s) => {
                    let k = s.side;
                    let rev = [Some(&self.state.a), self.state.b.as_ref()][k].map(|s| s.revision);
                    if self.pending[k] == Some(s.revision) {
                        self.pending[k] = None;
                    }
                    if rev == Some(s.revision) {
                        self.scored[k] = Some(s);
                    }
                }
                Err(e) => self.truth_error = Some(e),
            }
        }
        self.upload_overlays();
    }

    /// Blocks until every side's current technique is scored (tests and `--frames`), or
    /// `timeout` passes. Returns whether it is.
    pub fn wait_for_truth(&mut self, timeout: Duration) -> bool {
        let start = std::time::Instant::now();
        loop {
            self.poll_truth();
            let sides = [Some(&self.state.a), self.state.b.as_ref()];
            let done = sides.iter().enumerate().all(|(k, s)| {
                s.is_none_or(|s| {
                    self.scored[k]
                        .as_ref()
                        .is_some_and(|r| r.revision == s.revision)
                })
            });
            if done || self.truth_error.is_some() {
                return done;
            }
            if self.truth.is_none() || start.elapsed() > timeout {
                return false;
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
        let image = |rgba: &[u8]| egui::ColorImage::from_rgba_unmultiplied([w, h], rgba);
        let opts = egui::TextureOptions::NEAREST;
        self.overlays.clear();
        self.overlay_ids = [None, None];
        match self.state.overlay {
            Overlay::None => {}
            Overlay::Error => {
                for k in 0..2 {
                    if let Some(s) = &self.scored[k]
                        && s.heat_map.len() == w * h * 4
                    {
                        let t =
                            self.ctx
                                .load_texture(format!("heat {k}"), image(&s.heat_map), opts);
                        self.overlay_ids[k] = Some(t.id());
                        self.overlays.push(t);
                    }
                }
            }
            Overlay::Taxonomy => {
                if let Some(t) = self.scored[0].as_ref().and_then(|s| s.taxonomy.as_ref()) {
                    for (k, rgba) in [&t.truth_rgba, &t.technique_rgba].into_iter().enumerate() {
                        if rgba.len() == w * h * 4 {
                            let tex =
                                self.ctx
                                    .load_texture(format!("taxonomy {k}"), image(rgba), opts);
                            self.overlay_ids[k] = Some(tex.id());
                            self.overlays.push(tex);
                        }
                    }
                }
            }
        }
    }
}

/// How long `--frames` waits for the truth before giving up.
pub const TRUTH_TIMEOUT: Duration = Duration::from_secs(600);
