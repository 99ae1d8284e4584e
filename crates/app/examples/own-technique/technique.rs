//! `cpu-rays`, a technique defined outside penumbra: hard shadows by one CPU ray per pixel and
//! light, from the G-buffer's surface point (moved a thousandth of the scene's diagonal toward
//! the light) through `penumbra_reference`'s BVH, written into the light's visibility layer
//! through an upload texture. It implements [`Technique`] here and is registered at run time
//! (the `own-technique` example; `tests/own_technique.rs` includes this same file).

use glam::Vec3;
use penumbra::reference::Tracer;
use penumbra::render::frame::{FrameContext, FrameLayouts, VISIBILITY_FORMAT};
use penumbra::render::params::{ParamSet, Params};
use penumbra::render::{Gpu, Reference, RenderError, Scored, Technique, TechniqueInfo};
use penumbra::scene::LightKind;

penumbra::render::param_set! {
    /// cpu-rays' parameters.
    pub struct CpuRaysParams {
        lift: f32 = "0.001", Float(0.0, 0.1), "how far the ray starts toward the light, as a fraction of the scene's bounding-box diagonal";
    }
}

/// Its declaration: everything `list`, `--set` and the evaluation read.
pub static CPU_RAYS: TechniqueInfo = TechniqueInfo {
    name: "cpu-rays",
    description: "an example from outside: one CPU ray per pixel and light from the G-buffer's point, offset toward the light (hard)",
    reference: Reference::Hard,
    scored: Scored::Surfaces,
    samples_choose_reference: false,
    zone_note: None,
    params: CpuRaysParams::SPECS,
    create,
    shaders: Vec::new,
    structs: &[],
    views: &[],
};

fn create(_: &Gpu, _: &FrameLayouts, params: &Params) -> Result<Box<dyn Technique>, RenderError> {
    Ok(Box::new(CpuRays {
        p: CpuRaysParams::from_params(params)?,
        tracer: None,
        upload: None,
    }))
}

/// The technique: its BVH (made again when the scene changes) and its upload texture.
pub struct CpuRays {
    p: CpuRaysParams,
    tracer: Option<(u64, Tracer, f32)>,
    upload: Option<(wgpu::Texture, (u32, u32, u32))>,
}

impl Technique for CpuRays {
    fn wants_surface_points(&self) -> bool {
        true
    }

    fn update(
        &mut self,
        _: &Gpu,
        params: &Params,
    ) -> Result<penumbra::render::Change, RenderError> {
        self.p = CpuRaysParams::from_params(params)?;
        Ok(penumbra::render::Change::Uniforms)
    }

    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        let scene = &ctx.scene.scene;
        if self
            .tracer
            .as_ref()
            .is_none_or(|t| t.0 != ctx.scene.generation)
        {
            let diagonal = ctx.scene.bounds_ws.extent().length();
            self.tracer = Some((
                ctx.scene.generation,
                Tracer::new(&scene.triangles_ws()),
                diagonal,
            ));
        }
        let (w, h) = (ctx.view.width, ctx.view.height);
        let layers = ctx.lights.len() as u32;
        if self.upload.as_ref().is_none_or(|u| u.1 != (w, h, layers)) {
            let texture = ctx.gpu.create_texture(&wgpu::TextureDescriptor {
                label: Some("cpu-rays upload"),
                size: wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: layers.max(1),
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: VISIBILITY_FORMAT,
                usage: wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            });
            self.upload = Some((texture, (w, h, layers)));
        }
        let (Some((_, tracer, diagonal)), Some((texture, _)), Some(points)) =
            (&self.tracer, &self.upload, ctx.surface_pixels)
        else {
            return Ok(());
        };
        let lift = self.p.lift * diagonal;
        for (l, light) in ctx.lights.iter().enumerate() {
            let texels: Vec<half::f16> = points
                .iter()
                .flat_map(|&p| {
                    let v = visibility(tracer, light, p, lift);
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
                    texture,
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
        Ok(())
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        let Some((texture, _)) = &self.upload else {
            return;
        };
        // One copy per light into the layer its result goes to.
        for l in 0..ctx.lights.len() as u32 {
            let layer = ctx.light_layers.map_or(l, |m| m[l as usize]);
            let mut src = texture.as_image_copy();
            src.origin.z = l;
            let mut dst = ctx.targets.texture.as_image_copy();
            dst.origin.z = layer;
            enc.copy_texture_to_texture(
                src,
                dst,
                wgpu::Extent3d {
                    width: ctx.view.width,
                    height: ctx.view.height,
                    depth_or_array_layers: 1,
                },
            );
        }
    }
}

/// 1 where the ray from `p` (lifted toward the light) reaches it, 0 where something is in
/// the way; 1 off surfaces (NaN points).
fn visibility(tracer: &Tracer, light: &penumbra::scene::Light, p: Vec3, lift: f32) -> f32 {
    if !p.is_finite() {
        return 1.0;
    }
    let dir = light.dir_to_light(p);
    let tmax = match light.kind {
        LightKind::Directional => f32::INFINITY,
        _ => (light.position_ws - p).length() - lift,
    };
    if tracer.occluded(p + dir * lift, dir, tmax) {
        0.0
    } else {
        1.0
    }
}
