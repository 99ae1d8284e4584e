//! Visibility given from outside (the ray-traced reference): uploaded, then copied into the
//! frame's visibility layers, so the reference is lit by exactly the same lighting pass as
//! every technique. Not in the registry: `compare` uses it for the reference images.

use crate::RenderError;
use crate::technique::{FrameContext, Technique, VISIBILITY_FORMAT};

pub struct GivenVisibility {
    /// `lights` values per pixel, pixel-major, as in `FrameOutput::visibility`.
    pub visibility: Vec<f32>,
    texture: Option<wgpu::Texture>,
}

impl GivenVisibility {
    pub fn new(visibility: Vec<f32>) -> GivenVisibility {
        GivenVisibility {
            visibility,
            texture: None,
        }
    }
}

impl Technique for GivenVisibility {
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        let (w, h) = (ctx.view.width, ctx.view.height);
        let lights = ctx.visibility_layers.len();
        let n = (w * h) as usize;
        if self.visibility.len() != n * lights {
            return Err(RenderError::Input(format!(
                "given visibility has {} values, the frame needs {}x{}x{lights}",
                self.visibility.len(),
                w,
                h
            )));
        }
        let layers = lights.max(1) as u32;
        let tex = ctx.gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("given visibility"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: layers.max(2),
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: VISIBILITY_FORMAT,
            usage: wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        for l in 0..lights {
            let texels: Vec<half::f16> = (0..n)
                .flat_map(|i| {
                    let v = self.visibility[i * lights + l];
                    let v = if v.is_nan() { 1.0 } else { v };
                    [
                        // green, blue, alpha: no tint (see lighting.wgsl)
                        half::f16::from_f32(v),
                        half::f16::ONE,
                        half::f16::ONE,
                        half::f16::ONE,
                    ]
                })
                .collect();
            ctx.gpu.queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &tex,
                    mip_level: 0,
                    origin: wgpu::Origin3d {
                        x: 0,
                        y: 0,
                        z: l as u32,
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
        self.texture = Some(tex);
        Ok(())
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        let Some(tex) = &self.texture else { return };
        let lights = ctx.visibility_layers.len() as u32;
        if lights == 0 {
            return;
        }
        enc.copy_texture_to_texture(
            tex.as_image_copy(),
            ctx.visibility_texture.as_image_copy(),
            wgpu::Extent3d {
                width: ctx.view.width,
                height: ctx.view.height,
                depth_or_array_layers: lights,
            },
        );
    }
}
