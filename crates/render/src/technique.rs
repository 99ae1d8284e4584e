//! The interface every shadow (and ambient-occlusion) technique implements, and the one
//! declaration of everything about it ([`TechniqueInfo`]): its name, parameters, shaders,
//! the structs it shares with WGSL, which reference it is scored against, and its teaching
//! views. The registry (`crate::registry`) lists them; nothing else names a technique.
//!
//! A technique fills one visibility layer per light (cleared to 1 = lit), or the ambient
//! layer, for the current view. It may read the G-buffer (exact world positions and normals),
//! the camera's depth-stencil buffer (already holding the scene's depth), and the scene's
//! geometry. It allocates in `prepare` only when its inputs changed (map size, light count,
//! the scene's generation), never every frame.

use crate::error::RenderError;
use crate::frame::{FrameContext, FrameLayouts};
use crate::gpu::Gpu;
use crate::params::{ParamSpec, Params};
use crate::shared::SharedStruct;

/// The ray-traced quantity a technique is scored against, which also says which layers it
/// writes: hard and area visibility are per light, ambient occlusion is the ambient layer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Reference {
    /// One ray to each light's centre: hard shadows.
    Hard,
    /// The unoccluded fraction of each emitter: soft shadows.
    Area,
    /// Obscurance within the scene's AO radius: the ambient layer.
    Ao,
}

impl Reference {
    /// The reference's name in JSON and file names (`reference_<name>.npy`).
    pub fn name(self) -> &'static str {
        match self {
            Reference::Hard => "hard",
            Reference::Area => "area",
            Reference::Ao => "ao",
        }
    }

    /// The technique's kind as `penumbra list` shows it.
    pub fn kind(self) -> &'static str {
        match self {
            Reference::Hard => "hard",
            Reference::Area => "soft",
            Reference::Ao => "ambient",
        }
    }

    /// Scored on the ambient layer (one row), not per light.
    pub fn is_ambient(self) -> bool {
        self == Reference::Ao
    }
}

/// Which pixels a technique's result is defined on, and so scored on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scored {
    /// Every surface pixel facing the light (every surface pixel for the ambient layer).
    Surfaces,
    /// Only pixels of the scene's flat receivers (`planar`: 1 elsewhere by definition).
    PlaneReceivers,
}

impl Scored {
    /// The scored pixels in words, as the JSON outputs state them.
    pub fn describe(self) -> &'static str {
        match self {
            Scored::Surfaces => "surface pixels facing the light",
            Scored::PlaneReceivers => "plane-receiver pixels facing the light",
        }
    }
}

/// Where the report shows a teaching view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViewSection {
    /// "Artifacts on purpose": a parameter set that provokes an artifact, shown as its heat
    /// map with its scores.
    Artifact,
    /// "Seen from inside": the lit image of a parameter set that shows how the technique works
    /// (a debug view, a cure switched off).
    Inside,
    /// "Shimmer": flicker over a camera path (scenes with a directional light only).
    Shimmer,
    /// "Convergence": the soft error and the cost as the integer parameter `param` takes each
    /// of `values` (plotted on log axes).
    Convergence {
        /// The integer parameter swept (`samples`).
        param: &'static str,
        /// The values it takes, one run each.
        values: &'static [u32],
    },
}

/// One parameter of a teaching view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ViewSet {
    /// `key=value`, as on the command line.
    Value(&'static str),
    /// The value `tune` found for this parameter, times the factor.
    TunedTimes(&'static str, f32),
}

/// A parameter set the report renders to teach something about a technique.
#[derive(Clone, Copy, Debug)]
pub struct TeachingView {
    /// Folder name and label.
    pub slug: &'static str,
    /// What the report says under the view: the parameters and what to look for.
    pub caption: &'static str,
    /// Which section of the report shows it.
    pub section: ViewSection,
    /// Start from the biases `penumbra tune` finds (the report tunes the technique first),
    /// not from the defaults.
    pub from_tuned: bool,
    /// The built-in scene the view is about (the report adds it to the scenes it reports
    /// and shows the view there only); None: every scene of the report.
    pub scene: Option<&'static str>,
    /// The parameters it sets, over the defaults (over the tuned values, with `from_tuned`).
    pub sets: &'static [ViewSet],
}

/// Builds a technique from its parameters, against the renderer's frame layouts.
pub type CreateFn = fn(&Gpu, &FrameLayouts, &Params) -> Result<Box<dyn Technique>, RenderError>;

/// One entry of the registry: everything about a technique.
pub struct TechniqueInfo {
    /// The name `--technique` takes and every output uses (`pcss`, `shadow-volumes`); unique
    /// among all techniques, built-in and registered.
    pub name: &'static str,
    /// One line for `penumbra list` and the report: the method in brief and what it models.
    pub description: &'static str,
    /// What it is scored against (and so whether it is hard, soft or ambient).
    pub reference: Reference,
    /// Which pixels its result is scored on.
    pub scored: Scored,
    /// Whether its `samples` parameter chooses the reference: the hard one at 1 sample, `reference`
    /// (the area one) above (`ray-traced`). See [`TechniqueInfo::reference_for`].
    pub samples_choose_reference: bool,
    /// What the report says beside the technique's penumbra zone scores, where a zone's error
    /// is the method's by design (smoothies never model the inner penumbra).
    pub zone_note: Option<&'static str>,
    /// Its parameters with their defaults and ranges (`param_set!`'s `SPECS`), in the order
    /// `penumbra list` shows them.
    pub params: &'static [ParamSpec],
    /// Builds an instance (see [`TechniqueInfo::build`], which checks for GPU errors).
    pub create: CreateFn,
    /// Every WGSL module the technique compiles (validated by a unit test).
    pub shaders: fn() -> Vec<(&'static str, String)>,
    /// The structs it shares with its WGSL (checked field by field against naga).
    pub structs: &'static [SharedStruct],
    /// The report's teaching views of it.
    pub views: &'static [TeachingView],
}

impl TechniqueInfo {
    /// What a run with `params` is scored against: `reference`, or the hard reference at one
    /// sample where the samples choose it.
    pub fn reference_for(&self, params: &Params) -> Reference {
        if self.samples_choose_reference && params.get_int("samples").is_some_and(|n| n <= 1) {
            Reference::Hard
        } else {
            self.reference
        }
    }

    /// Creates the technique; GPU errors (a shader the driver refused) become an error that
    /// names the technique.
    pub fn build(
        &self,
        gpu: &Gpu,
        layouts: &FrameLayouts,
        params: &Params,
    ) -> Result<Box<dyn Technique>, RenderError> {
        let t = (self.create)(gpu, layouts, params)?;
        gpu.check(&format!("creating technique {}", self.name))?;
        Ok(t)
    }

    /// Gives `technique` (one of this info's) the parameters `params`: updated in place where
    /// it can take them, else built again. Returns what the change needed.
    pub fn apply(
        &self,
        gpu: &Gpu,
        layouts: &FrameLayouts,
        technique: &mut Box<dyn Technique>,
        params: &Params,
    ) -> Result<Change, RenderError> {
        match technique.update(gpu, params)? {
            Change::Rebuild => {
                *technique = self.build(gpu, layouts, params)?;
                Ok(Change::Rebuild)
            }
            done => Ok(done),
        }
    }

    /// An instance for `params`: `kept` (an earlier instance of this technique) given them
    /// through [`TechniqueInfo::apply`], or a new one where there is none.
    pub fn reuse_or_build(
        &self,
        gpu: &Gpu,
        layouts: &FrameLayouts,
        kept: Option<Box<dyn Technique>>,
        params: &Params,
    ) -> Result<Box<dyn Technique>, RenderError> {
        match kept {
            Some(mut t) => {
                self.apply(gpu, layouts, &mut t, params)?;
                Ok(t)
            }
            None => self.build(gpu, layouts, params),
        }
    }

    /// "hard", "soft" or "ambient".
    pub fn kind(&self) -> &'static str {
        self.reference.kind()
    }

    /// Its parameters from `key=value` strings over the defaults.
    pub fn params_from(&self, sets: &[String]) -> Result<Params, RenderError> {
        Params::from_sets(self.name, self.params, sets)
    }

    /// Whether it takes a parameter named `name`.
    pub fn has_param(&self, name: &str) -> bool {
        self.params.iter().any(|p| p.name == name)
    }
}

/// What a change of a technique's parameters needed (see [`Technique::update`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Change {
    /// Nothing but uniforms (written by the next `prepare`).
    Uniforms,
    /// New maps or targets (made by the next `prepare`), the same pipelines.
    Maps,
    /// Pipeline state changed: the technique must be built again.
    Rebuild,
}

/// A shadow or ambient-occlusion technique, once built ([`TechniqueInfo::build`]): each frame
/// the renderer calls `prepare`, then `record` between the G-buffer and the lighting, then
/// `overlay` over the lit image, where one is drawn.
pub trait Technique {
    /// Takes new parameters (of the same technique) in place where it can, and says what the
    /// change needed; [`Change::Rebuild`] (the default) leaves the technique as it was and
    /// the caller builds a new one ([`TechniqueInfo::apply`]). After an update the next
    /// frame equals a new instance's first frame.
    fn update(&mut self, _gpu: &Gpu, _params: &Params) -> Result<Change, RenderError> {
        Ok(Change::Rebuild)
    }
    /// Whether `prepare` needs the G-buffer's surface points (costs a read-back before the
    /// technique's passes). False by default.
    fn wants_surface_points(&self) -> bool {
        false
    }
    /// CPU work for this frame (light frusta, uploads); valid until the next call. Allocates
    /// only when its inputs changed.
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError>;
    /// Records the GPU passes that write the visibility (or ambient) layers, timing them
    /// through `ctx.profiler`.
    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder);
    /// Whether the technique honours `FrameContext::accumulate` (adds each light's visibility
    /// into its layer): a base a multi-sample technique can count into. False by default.
    fn accumulates(&self) -> bool {
        false
    }
    /// Whether [`Technique::record_visibility`] can read what this frame's `record` drew
    /// (its shadow maps) at the surfaces of another view: `shimmer` holds surface points
    /// still under the maps a moving camera's frame made. False by default (the results
    /// depend on the view in other ways, or there are no maps).
    fn shares_maps(&self) -> bool {
        false
    }
    /// Records only the passes that read the surfaces, against what the last `record` drew,
    /// for another view's G-buffer (see [`Technique::shares_maps`]). Nothing by default.
    fn record_visibility(&self, _ctx: &FrameContext, _enc: &mut wgpu::CommandEncoder) {}
    /// What the technique did that `--verbose` reports (a bake's time and size). None by
    /// default.
    fn notes(&self) -> Vec<String> {
        Vec::new()
    }
    /// Figures of the technique's own the JSON reports beside the scores (`hybrid`'s
    /// `traced_pct`). None by default.
    fn measures(&self) -> Vec<(&'static str, f64)> {
        Vec::new()
    }
    /// Debug views drawn over the lit image (`color`, after lighting). None by default.
    fn overlay(
        &self,
        _ctx: &FrameContext,
        _enc: &mut wgpu::CommandEncoder,
        _color: &wgpu::TextureView,
    ) {
    }
}

/// A shadow technique and an ambient-occlusion technique in one frame (`--ao`): the first
/// writes the lights' layers, the second the ambient layer, which nothing else writes, so
/// each one's layers (and scores) are what it would give alone. Recorded shadow first; both
/// report their notes and draw their debug views.
pub struct WithAo {
    /// Writes the lights' visibility layers.
    pub shadow: Box<dyn Technique>,
    /// Writes the ambient layer.
    pub ao: Box<dyn Technique>,
}

impl Technique for WithAo {
    fn wants_surface_points(&self) -> bool {
        self.shadow.wants_surface_points() || self.ao.wants_surface_points()
    }
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        self.shadow.prepare(ctx)?;
        self.ao.prepare(ctx)
    }
    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        self.shadow.record(ctx, enc);
        self.ao.record(ctx, enc);
    }
    fn accumulates(&self) -> bool {
        self.shadow.accumulates()
    }
    fn shares_maps(&self) -> bool {
        self.shadow.shares_maps()
    }
    fn record_visibility(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        self.shadow.record_visibility(ctx, enc);
    }
    fn notes(&self) -> Vec<String> {
        let mut notes = self.shadow.notes();
        notes.extend(self.ao.notes());
        notes
    }
    fn measures(&self) -> Vec<(&'static str, f64)> {
        let mut m = self.shadow.measures();
        m.extend(self.ao.measures());
        m
    }
    fn overlay(
        &self,
        ctx: &FrameContext,
        enc: &mut wgpu::CommandEncoder,
        color: &wgpu::TextureView,
    ) {
        self.shadow.overlay(ctx, enc, color);
        self.ao.overlay(ctx, enc, color);
    }
}
