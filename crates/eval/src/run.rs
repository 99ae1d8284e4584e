//! A technique's run on a session, in three steps: the scored frame ([`Session::start_run`]),
//! one timed frame ([`Session::time_run`]), then the scores, FLIP and the heat map
//! ([`Session::finish_run`]). A teaching view skips the timed frame.
//!
//! (FLIP on a thread of its own, overlapping the next technique's scored frame, was tried: on
//! two cores lavapipe's frames already use both, and the report took as long.)

use std::time::Instant;

use anyhow::{Result, bail};
use penumbra_metrics::score::{flip_mean, heat_map};
use penumbra_render::{
    FrameOutput, FrameRequest, Params, Reference, Scored, Technique, TechniqueInfo,
};

use crate::session::{Session, TechniqueRun};

/// A run after its scored frame.
pub struct StartedRun {
    info: &'static TechniqueInfo,
    params: Params,
    technique: Option<Box<dyn Technique>>,
    frame: FrameOutput,
    wall_ms: f64,
    gpu_ms: Option<f64>,
}

impl Session<'_> {
    /// A technique's full run: one frame read back and scored (it also compiles the
    /// pipelines), then one timed frame without read-back, the scores, FLIP and the heat map.
    pub fn run(&mut self, info: &'static TechniqueInfo, params: Params) -> Result<TechniqueRun> {
        // With --verbose the scored frame is timed too, and the two frames' GPU times printed:
        // where they agreed, a run's cost could come from its scored frame. On lavapipe they do
        // not: the first frame is 10–85 % slower (planar 3.8×), its shaders' first use.
        let verbose = self.opts.verbose;
        let mut started = self.start_run(info, params, verbose)?;
        let first = started.gpu_ms;
        self.time_run(&mut started)?;
        if verbose && let (Some(a), Some(b)) = (first, started.gpu_ms) {
            eprintln!(
                "{}: GPU {a:.2} ms in the scored frame, {b:.2} ms in the timed one ({:+.1} %)",
                info.name,
                (a / b - 1.0) * 100.0
            );
        }
        self.finish_run(started)
    }

    /// A run for its scores alone: the scored frame, the scores and the heat map, without the
    /// timed frame or FLIP (`wall_ms` and `flip_mean` NaN; the frame's measures and stages
    /// are the scored frame's, so a figure that comes a frame late is missing). The scores
    /// are [`Session::run`]'s, value for value: the scored frame is the first either way. What
    /// the tests use where they assert scores only.
    pub fn run_scored(
        &mut self,
        info: &'static TechniqueInfo,
        params: Params,
    ) -> Result<TechniqueRun> {
        let started = self.start_run(info, params, false)?;
        self.finish_run_with(started, false)
    }

    /// A run without the timed frame (a teaching view: its cost is the scored frame's GPU
    /// time, the technique's passes by timestamp queries; `wall_ms` is NaN).
    pub fn run_untimed(
        &mut self,
        info: &'static TechniqueInfo,
        params: Params,
    ) -> Result<TechniqueRun> {
        self.run_untimed_kept(info, params, &mut None)
    }

    /// [`Session::run_untimed`] with the instance of the last such run of `info` kept in
    /// `kept` and given these parameters in place where it can take them (a view that changes
    /// a bias compiles nothing); its frame is a new instance's first either way.
    pub fn run_untimed_kept(
        &mut self,
        info: &'static TechniqueInfo,
        params: Params,
        kept: &mut Option<Box<dyn Technique>>,
    ) -> Result<TechniqueRun> {
        let mut started = self.start_run_with(info, params, true, kept.take())?;
        *kept = started.technique.take();
        self.finish_run(started)
    }

    /// The technique built and its scored frame: only what scoring needs read back, the
    /// session's G-buffer kept and copied in. `timed`: with the GPU's timestamps.
    pub fn start_run(
        &mut self,
        info: &'static TechniqueInfo,
        params: Params,
        timed: bool,
    ) -> Result<StartedRun> {
        self.start_run_with(info, params, timed, None)
    }

    fn start_run_with(
        &mut self,
        info: &'static TechniqueInfo,
        params: Params,
        timed: bool,
        kept: Option<Box<dyn Technique>>,
    ) -> Result<StartedRun> {
        if info.scored == Scored::PlaneReceivers
            && self.scene.objects.iter().all(|o| o.flat_plane().is_none())
        {
            eprintln!(
                "note: {}: scene {} has no flat receiver (a `plane` mesh): its visibility is 1 everywhere and no pixel is scored",
                info.name, self.scene.name
            );
        }
        let gpu = self.gpu;
        let start = Instant::now();
        let mut technique = info.reuse_or_build(gpu, &self.renderer.layouts, kept, &params)?;
        self.spent.add("technique builds", start);
        let start = Instant::now();
        let scored = FrameRequest {
            reuse_gbuffer: true,
            timings: timed,
            ..FrameRequest::reading(penumbra_render::Read::Scored)
        };
        let (sg, view) = (&self.scene_gpu, &self.view);
        let mut frame = self
            .renderer
            .render(gpu, sg, view, technique.as_mut(), &scored)?;
        frame.position = self.base.position.clone();
        frame.normal = self.base.normal.clone();
        frame.object_id = self.base.object_id.clone();
        frame.triangle = self.base.triangle.clone();
        self.spent.add("scored frames", start);
        let gpu_ms = frame.gpu_ms;
        Ok(StartedRun {
            info,
            params,
            technique: Some(technique),
            frame,
            wall_ms: f64::NAN,
            gpu_ms,
        })
    }

    /// One timed frame after the scored one (which also compiled and allocated): a steady
    /// frame without read-back.
    pub fn time_run(&mut self, run: &mut StartedRun) -> Result<()> {
        let Some(technique) = run.technique.as_mut() else {
            bail!(
                "{}: the run's technique was taken before its timed frame",
                run.info.name
            );
        };
        let start = Instant::now();
        let (sg, view) = (&self.scene_gpu, &self.view);
        let timed =
            self.renderer
                .render(self.gpu, sg, view, technique.as_mut(), &FrameRequest::TIMED)?;
        (run.wall_ms, run.gpu_ms) = (timed.wall_ms, timed.gpu_ms);
        run.frame.stages = timed.stages;
        // A technique's own figures may come a frame late (`hybrid`'s read-back counter):
        // the timed frame, the same view again, has them.
        run.frame.measures = timed.measures;
        self.spent.add("timed frames", start);
        Ok(())
    }

    /// The scores, FLIP and the heat map.
    pub fn finish_run(&mut self, run: StartedRun) -> Result<TechniqueRun> {
        self.finish_run_with(run, true)
    }

    /// [`Session::finish_run`], FLIP only when `with_flip` (NaN otherwise).
    fn finish_run_with(&mut self, run: StartedRun, with_flip: bool) -> Result<TechniqueRun> {
        let StartedRun {
            info,
            params,
            frame,
            wall_ms,
            gpu_ms,
            ..
        } = run;
        if self.opts.verbose {
            for note in &frame.notes {
                eprintln!("{note}");
            }
        }
        let start = Instant::now();
        let before = self.spent.of("references");
        let scores = self.scores_for(info, &params, &frame)?;
        let masks = self.masks_for(info);
        let (w, h) = (self.opts.width, self.opts.height);
        let lights = self.scene.lights.len();
        let reference = self.reference(info.reference_for(&params))?;
        let heat = if info.reference.is_ambient() {
            heat_map(&frame.color, &frame.ambient, &reference.values, &masks, 1)
        } else {
            heat_map(
                &frame.color,
                &frame.visibility,
                &reference.values,
                &masks,
                lights,
            )
        };
        let flip_start = Instant::now();
        let flip = if with_flip {
            flip_mean(&reference.image, &frame.color, w, h)
        } else {
            f64::NAN
        };
        let ao_flip = (with_flip && info.reference.is_ambient()).then(|| {
            let reference = self.ambient_only(&frame, &self.references[&Reference::Ao].values);
            flip_mean(&reference, &self.ambient_only(&frame, &frame.ambient), w, h)
        });
        let flip_secs = flip_start.elapsed().as_secs_f64();
        // Scoring and the heat map, less the references traced on the way and FLIP.
        let traced = self.spent.of("references") - before;
        self.spent.add_secs("FLIP", flip_secs);
        self.spent.add_secs(
            "scoring, heat maps",
            start.elapsed().as_secs_f64() - traced - flip_secs,
        );
        let run = TechniqueRun {
            info,
            params,
            frame,
            wall_ms,
            gpu_ms,
            scores,
            flip_mean: flip,
            ao_flip,
            heat_map: heat,
        };
        Ok(run)
    }
}
