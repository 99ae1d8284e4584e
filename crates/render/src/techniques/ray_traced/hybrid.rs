//! `hybrid`: a shadow map decides where it can and rays decide the rest (TECHNIQUES.md §7).
//! `pcf` (the shadow-map family's parameters, its kernel of `samples` taps within `radius`
//! texels) runs first and writes the lights' layers; each pixel whose PCF neighbourhood agrees
//! (visibility exactly 0: surely shadowed, exactly 1: surely lit) keeps that answer, and only
//! the unsure ones cast one hard ray through `ray-traced`'s BVH walk: where the kernel
//! straddles an edge, and where the receiver is so steep in the map (N·L under `grazing`)
//! that its own surface lies within a few texels' depth of it — the shadow terminator on
//! curved meshes, where bias and normal offset make the map say lit and the truth (rays from
//! the real triangles) says shadowed. Measured: without the grazing test `hybrid` missed
//! 0.20 % of the models' pixels, all at terminators; with it 0.016 %. The share of surface pixels traced is `traced_pct` in the JSON (a
//! GPU counter, read back one frame later: the frame after waits for it).

use super::{BVH_NODE_STRUCT, Backend, Mode, RAY_TRACED_STRUCT, RtCore, RtSettings, backend_help};
use crate::error::RenderError;
use crate::frame::{FrameContext, FrameLayouts};
use crate::gpu::Gpu;
use crate::params::{ParamSet, ParamSpec, Params};
use crate::technique::{Reference, Scored, Technique, TechniqueInfo};
use crate::techniques::pcf::{self, PcfParams};

crate::param_set! {
    /// hybrid's parameters: its PCF map's, then the trace's.
    pub struct HybridParams {
        @base pcf: PcfParams {};
        grazing: f32 = "0.5", Float(0.0, 1.0), "pixels facing the light at an N·L below this are traced too: so steep in the map that their own surface lies within a few texels' depth (the terminator, where bias errs)";
        backend: Backend = "auto", Choice, backend_help!();
    }
}

/// Its declarations.
pub const PARAMS: &[ParamSpec] = HybridParams::SPECS;

/// `hybrid`'s registry entry: hard, scored against the hard reference.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "hybrid",
    description: "hybrid shadows: a PCF shadow map answers where its kernel agrees (surely lit or shadowed), one ray per light through the GPU BVH where it does not",
    reference: Reference::Hard,
    scored: Scored::Surfaces,
    samples_choose_reference: false,
    zone_note: None,
    params: PARAMS,
    create,
    shaders,
    structs: &[RAY_TRACED_STRUCT, BVH_NODE_STRUCT],
    views: &[],
};

fn shaders() -> Vec<(&'static str, String)> {
    let mut v = (pcf::INFO.shaders)();
    v.extend(super::shaders());
    v
}

/// `hybrid`: the `pcf` technique it starts from, and the core that traces where its kernel
/// disagrees.
pub struct Hybrid {
    map: Box<dyn Technique>,
    core: RtCore,
}

fn create(
    gpu: &Gpu,
    layouts: &FrameLayouts,
    params: &Params,
) -> Result<Box<dyn Technique>, RenderError> {
    let p = HybridParams::from_params(params)?;
    let settings = RtSettings {
        samples: 1,
        grazing: p.grazing,
        denoise: false,
        accumulate: false,
        backend: p.backend,
    };
    Ok(Box::new(Hybrid {
        map: (pcf::INFO.create)(gpu, layouts, params)?,
        core: RtCore::new(gpu, layouts, settings, Mode::Hybrid, INFO.name)?,
    }))
}

impl Technique for Hybrid {
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        self.map.prepare(ctx)?;
        self.core.prepare(ctx)
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        self.map.record(ctx, enc);
        self.core.record(ctx, enc, "hybrid");
    }

    fn notes(&self) -> Vec<String> {
        let mut notes = self.core.notes();
        if let Some(p) = self.core.traced_pct() {
            notes.push(format!("hybrid: traced {p:.2} % of the surface pixels"));
        }
        notes
    }

    fn measures(&self) -> Vec<(&'static str, f64)> {
        self.core
            .traced_pct()
            .map(|p| ("traced_pct", p))
            .into_iter()
            .collect()
    }
}
