//! `none`: no shadows at all, visibility 1 everywhere. The baseline every technique beats.

use crate::error::RenderError;
use crate::frame::{FrameContext, FrameLayouts};
use crate::gpu::Gpu;
use crate::params::Params;
use crate::technique::{Reference, Scored, Technique, TechniqueInfo};

/// `none`'s registry entry: no parameters, no shaders, scored against the hard reference.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "none",
    description: "no shadows: every light fully visible everywhere (the baseline)",
    reference: Reference::Hard,
    scored: Scored::Surfaces,
    samples_choose_reference: false,
    zone_note: None,
    params: &[],
    create,
    shaders: Vec::new,
    structs: &[],
    views: &[],
};

struct NoShadows;

fn create(_: &Gpu, _: &FrameLayouts, _: &Params) -> Result<Box<dyn Technique>, RenderError> {
    Ok(Box::new(NoShadows))
}

impl Technique for NoShadows {
    fn prepare(&mut self, _: &FrameContext) -> Result<(), RenderError> {
        Ok(())
    }
    // The renderer clears every visibility layer to 1: nothing to do.
    fn record(&self, _: &FrameContext, _: &mut wgpu::CommandEncoder) {}
}
