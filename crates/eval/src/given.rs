//! Visibility given from outside (the ray-traced reference): uploaded, then copied into the
//! frame's layers, so the reference is lit by exactly the same lighting pass as every
//! technique. Not a registered technique: the evaluation uses it for the reference images.

use penumbra_render::frame::{FrameContext, VISIBILITY_FORMAT};
use penumbra_render::{RenderError, Technique};

/// A [`Technique`] whose visibility layers (and ambient layer) are given values rather than
/// computed: the traced references, an outside renderer's visibility, or every light fully
/// visible for the G-buffer pass.
pub struct GivenVisibility {
    /// `lights` values per pixel, pixel-major, as in `FrameOutput::visibility`.
    visibility: Vec<f32>,
    /// One value per pixel for the ambient layer; None leaves it at 1.
    ambient: Option<Vec<f32>>,
    /// The upload texture, kept while the frame's size and layer count stay.
    texture: Option<(wgpu::Texture, (u32, u32, u32))>,
    dirty: bool,
}

impl GivenVisibility {
    /// Gives `visibility` (one value per pixel and light, pixel-major, in [0, 1]; NaN reads
    /// as 1) and, where Some, the ambient layer (one value per pixel); uploaded on the next frame.
    pub fn new(visibility: Vec<f32>, ambient: Option<Vec<f32>>) -> GivenVisibility {
        GivenVisibility {
            visibility,
            ambient,
            texture: None,
            dirty: true,
        }
    }

    /// Every light fully visible, the ambient layer 1.
    pub fn lit(pixels: usize, lights: usize) -> GivenVisibility {
        GivenVisibility::new(vec![1.0; pixels * lights], None)
    }

    /// Replaces what is given (the texture is kept).
    pub fn set(&mut self, visibility: Vec<f32>, ambient: Option<Vec<f32>>) {
        self.visibility = visibility;
        self.ambient = ambient;
        self.dirty = true;
    }

    fn upload(
        &self,
        ctx: &FrameContext,
        tex: &wgpu::Texture,
        layer: u32,
        values: &[f32],
        stride: usize,
        at: usize,
    ) {
        let (w, h) = (ctx.view.width, ctx.view.height);
        let texels: Vec<half::f16> = (0..(w * h) as usize)
            .flat_map(|i| {
                let v = values[i * stride + at];
                let v = if v.is_nan() { 1.0 } else { v };
                // green, blue, alpha: no tint (see lighting.wgsl)
                [
                    half::f16::from_f32(v),
                    half::f16::ONE,
                    half::f16::ONE,
                    half::f16::ONE,
                ]
            })
            .collect();
        ctx.gpu.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: tex,
                mip_level: 0,
                origin: wgpu::Origin3d {
                    x: 0,
                    y: 0,
                    z: layer,
                },
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(&texels),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(w * 8),
                rows_per_image: Some(h),
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
    }
}

impl Technique for GivenVisibility {
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        let (w, h) = (ctx.view.width, ctx.view.height);
        let lights = ctx.targets.layers.len();
        let n = (w * h) as usize;
        if self.visibility.len() != n * lights {
            return Err(RenderError::Input(format!(
                "given visibility has {} values, the frame needs {w}x{h}x{lights}",
                self.visibility.len(),
            )));
        }
        if self.ambient.as_ref().is_some_and(|a| a.len() != n) {
            return Err(RenderError::Input(format!(
                "given ambient layer has the wrong size for {w}x{h}"
            )));
        }
        let key = (w, h, lights as u32 + 1);
        if self.texture.as_ref().is_none_or(|(_, k)| *k != key) {
            let tex = ctx.gpu.create_texture(&wgpu::TextureDescriptor {
                label: Some("given visibility"),
                size: wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: (lights as u32 + 1).max(2),
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: VISIBILITY_FORMAT,
                usage: wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            });
            self.texture = Some((tex, key));
            self.dirty = true;
        }
        if self.dirty
            && let Some((tex, _)) = &self.texture
        {
            for l in 0..lights {
                self.upload(ctx, tex, l as u32, &self.visibility, lights, l);
            }
            let ones;
            let ambient = match &self.ambient {
                Some(a) => a,
                None => {
                    ones = vec![1.0; n];
                    &ones
                }
            };
            self.upload(ctx, tex, lights as u32, ambient, 1, 0);
            self.dirty = false;
        }
        Ok(())
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        let Some((tex, _)) = &self.texture else {
            return;
        };
        enc.copy_texture_to_texture(
            tex.as_image_copy(),
            ctx.targets.texture.as_image_copy(),
            wgpu::Extent3d {
                width: ctx.view.width,
                height: ctx.view.height,
                depth_or_array_layers: ctx.targets.layers.len() as u32 + 1,
            },
        );
    }
}
