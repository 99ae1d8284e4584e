//! What the viewer shows, as plain data the panel edits and the frame reads: the scene (its
//! lights edited live), the camera, the technique of each side of the A/B split with its
//! parameters, the debug view and the truth overlay. Every change bumps a revision, so the
//! GPU side rebuilds only what changed and the truth job restarts only when the view or the
//! scene did.

use std::sync::atomic::{AtomicU64, Ordering};

use anyhow::{Result, anyhow};
use penumbra_render::params::ParamKind;
use penumbra_render::registry::find_ao_technique;
use penumbra_render::{ParamValue, Params, REGISTRY, TechniqueInfo, find_technique};
use penumbra_scene::Scene;

use crate::orbit::Orbit;

/// Revisions come from one counter for every side, so side B's numbers never repeat A's
/// (a split turned on copies A, and a stale answer must not pass for a new revision's).
static REVISIONS: AtomicU64 = AtomicU64::new(1);

/// A revision no side has had before.
pub fn next_revision() -> u64 {
    REVISIONS.fetch_add(1, Ordering::Relaxed)
}

/// One side of the view: a technique (and an AO technique beside it) and their parameters.
#[derive(Clone)]
pub struct Side {
    /// The registry's technique this side draws.
    pub technique: &'static TechniqueInfo,
    /// Its parameters (every declared one, checked against its declaration).
    pub params: Params,
    /// The ambient-occlusion technique drawn beside it and its parameters, if any (never
    /// beside a technique that is itself an AO technique).
    pub(crate) ao: Option<(&'static TechniqueInfo, Params)>,
    /// Bumped whenever the technique or a parameter changes (the GPU side rebuilds it).
    pub revision: u64,
}

impl Side {
    /// A side drawing `technique` at its default parameters, with no AO technique.
    pub(crate) fn new(technique: &'static TechniqueInfo) -> Side {
        Side {
            technique,
            params: defaults(technique),
            ao: None,
            revision: next_revision(),
        }
    }

    /// Switches to technique `t` at its defaults (an AO technique dropped if `t` is one
    /// itself); choosing the technique already shown changes nothing.
    pub fn set_technique(&mut self, t: &'static TechniqueInfo) {
        if t.name != self.technique.name {
            self.technique = t;
            self.params = defaults(t);
            if t.reference.is_ambient() {
                self.ao = None;
            }
            self.revision = next_revision();
        }
    }

    /// Sets one parameter (checked against its declaration, as `--set` is).
    pub fn set(&mut self, key: &str, value: &str) -> Result<()> {
        let spec = self
            .technique
            .params
            .iter()
            .find(|s| s.name == key)
            .ok_or_else(|| anyhow!("{} has no parameter \"{key}\"", self.technique.name))?;
        let v = spec.parse(value).map_err(|e| anyhow!(e))?;
        self.set_value(key, v);
        Ok(())
    }

    /// Sets parameter `key` to an already parsed value, unchecked (a new revision only if the
    /// value differs).
    pub fn set_value(&mut self, key: &str, v: ParamValue) {
        if self.params.0.get(key) != Some(&v) {
            self.params.0.insert(key.to_string(), v);
            self.revision = next_revision();
        }
    }

    /// Puts every parameter back to its declared default.
    pub(crate) fn reset(&mut self) {
        let d = defaults(self.technique);
        if d != self.params {
            self.params = d;
            self.revision = next_revision();
        }
    }

    /// Chooses the AO technique beside this side's (at its defaults), or none.
    pub(crate) fn set_ao(&mut self, ao: Option<&'static TechniqueInfo>) {
        let same = match (&self.ao, ao) {
            (None, None) => true,
            (Some((a, _)), Some(b)) => a.name == b.name,
            _ => false,
        };
        if !same {
            self.ao = ao.map(|t| (t, defaults(t)));
            self.revision = next_revision();
        }
    }

    /// The technique's debug-view choices (its `debug` parameter), if it declares any.
    pub fn debug_choices(&self) -> &'static [&'static str] {
        match self.technique.params.iter().find(|s| s.name == "debug") {
            Some(s) => match s.kind {
                ParamKind::Choice(c) => c,
                _ => &[],
            },
            None => &[],
        }
    }
}

/// A technique's parameters at their declared defaults.
pub fn defaults(t: &'static TechniqueInfo) -> Params {
    // The registry's defaults parse (a unit test of the render crate checks every one).
    t.params_from(&[]).unwrap_or_default()
}

/// What is drawn over (or instead of) the lit image.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layer {
    /// The lit image (with the technique's own debug view, if one is chosen).
    Lit,
    /// Light `i`'s visibility layer, grey.
    Visibility(usize),
    /// The ambient layer, grey.
    Ambient,
}

/// The truth overlay.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Overlay {
    /// The image alone (the scores are still shown).
    None,
    /// False shadow red, false light blue (or the signed AO error), over the image.
    Error,
    /// The taxonomy of the chosen light's truth, and beside it the technique's own.
    Taxonomy,
}

impl Overlay {
    /// The names `--compare` takes.
    pub const NAMES: [&'static str; 3] = ["none", "error", "taxonomy"];

    /// The overlay `--compare` names (one of [`Overlay::NAMES`]); Err lists the valid ones.
    pub fn parse(name: &str) -> Result<Overlay> {
        match name {
            "none" => Ok(Overlay::None),
            "error" => Ok(Overlay::Error),
            "taxonomy" => Ok(Overlay::Taxonomy),
            _ => Err(anyhow!(
                "--compare {name}: valid overlays are {}",
                Overlay::NAMES.join(", ")
            )),
        }
    }
}

/// What the pointer is holding in the view, besides the camera.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grab {
    /// The split's divider.
    Divider,
    /// Light `i`'s handle.
    Light(usize),
}

/// Everything the viewer shows.
pub struct ViewerState {
    /// The scene drawn, its lights as edited (the geometry is never changed).
    pub scene: Scene,
    /// The camera, shared by both sides.
    pub orbit: Orbit,
    /// Side A: the whole view, or the left of the divider while the split is on.
    pub a: Side,
    /// The B side of the split screen, when it is on.
    pub b: Option<Side>,
    /// The divider's position, a fraction of the view's width.
    pub divider: f32,
    /// The debug view: the lit image or a visibility layer drawn grey (both sides).
    pub layer: Layer,
    /// What the comparison draws over the view, while `compare` is on.
    pub overlay: Overlay,
    /// Trace the truth for the current view and score the technique against it.
    pub compare: bool,
    /// The light the taxonomy and the gizmo edit.
    pub light: usize,
    /// Bumped when the lights change.
    pub lights_revision: u64,
    /// Per object, how far it is moved from where the scene put it (the "Objects" panel);
    /// the scene's own transforms stay as loaded. The truth is traced for the scene as loaded.
    pub object_offsets: Vec<glam::Vec3>,
    /// The object the "Objects" panel moves.
    pub object: usize,
    /// Bumped when an object moves.
    pub objects_revision: u64,
    /// What a press in the view took hold of, until it is released.
    pub grab: Option<Grab>,
    /// Set by `F12` (save a screenshot) and `P` (print the camera) for the frame loop.
    pub screenshot_requested: bool,
    /// Messages for the panel's status line (the last screenshot, errors).
    pub status: String,
}

impl ViewerState {
    /// The state a viewer starts in: `scene` seen through its own camera, side A drawing
    /// `technique` (with the AO technique `ao` beside it) at its defaults, no split, no
    /// comparison. Err: a technique the registry does not have, or an `ao` that is not an AO
    /// technique (or is given beside one).
    pub fn new(scene: Scene, technique: &str, ao: Option<&str>) -> Result<ViewerState> {
        let t = find_technique(technique)?;
        let mut a = Side::new(t);
        if let Some(name) = ao {
            a.set_ao(Some(find_ao_technique(name, &[t])?));
        }
        let orbit = Orbit::from_camera(&scene.camera);
        let object_offsets = vec![glam::Vec3::ZERO; scene.objects.len()];
        Ok(ViewerState {
            object_offsets,
            scene,
            orbit,
            a,
            b: None,
            divider: 0.5,
            layer: Layer::Lit,
            overlay: Overlay::None,
            compare: false,
            light: 0,
            lights_revision: 0,
            object: 0,
            objects_revision: 0,
            grab: None,
            screenshot_requested: false,
            status: String::new(),
        })
    }

    /// Turns the split on (B starts as a copy of A: compare two parameter sets of one
    /// technique, or pick another) or off.
    pub fn set_split(&mut self, on: bool) {
        match (on, self.b.is_some()) {
            (true, false) => {
                let mut b = self.a.clone();
                b.revision = next_revision();
                self.b = Some(b);
            }
            (false, true) => self.b = None,
            _ => {}
        }
    }

    /// Side `k`: A (0) or, while the split is on, B (1).
    pub fn side(&self, k: usize) -> Option<&Side> {
        match k {
            0 => Some(&self.a),
            _ => self.b.as_ref(),
        }
    }

    /// Marks the lights as edited: the GPU's copy is updated and the truth traced again.
    pub(crate) fn lights_changed(&mut self) {
        self.lights_revision += 1;
    }
}

/// The shadow techniques (A or B can be any technique; the AO drop-down lists these).
pub fn ao_techniques() -> impl Iterator<Item = &'static TechniqueInfo> {
    REGISTRY.iter().filter(|t| t.reference.is_ambient())
}
