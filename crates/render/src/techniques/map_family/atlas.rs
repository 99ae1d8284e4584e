//! The family's maps, kept between frames: per light one depth array (a layer per face or
//! cascade, plus a spare), its per-layer views, the optional depth-bits copy and the bind
//! group the visibility pass reads it through. A light's map is made again only when its
//! size, its number of layers or what the technique reads of it changes.

use super::moments::MomentTargets;
use super::pipelines::Pipelines;
use super::{DEPTH_FORMAT, MapAccess};
use crate::gpu::Gpu;

/// What a light's map is made for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MapShape {
    /// Width and height of each layer, in texels.
    pub size: u32,
    /// Layers in use: 1 (one frustum), 6 (cube faces) or the cascade count (the spare layer
    /// not counted).
    pub faces: u32,
    /// What the technique reads of the map (decides the depth-bits copy and the moments).
    pub access: MapAccess,
}

/// One light's map and everything made with it, kept until its [`MapShape`] changes.
pub(crate) struct LightMap {
    /// What it was made for.
    pub shape: MapShape,
    /// One render view per face (a layer of the map array).
    pub depth_views: Vec<wgpu::TextureView>,
    /// The map's depths as f32 bits (R32Uint; Rg32Uint with object ids), for techniques that
    /// read depths themselves.
    pub bits_views: Option<Vec<wgpu::TextureView>>,
    /// All layers of the depth bits, for the debug view.
    pub bits_array: Option<wgpu::TextureView>,
    /// The filterable maps' moments (`MapAccess::Moments`).
    pub moments: Option<MomentTargets>,
    /// The visibility pass's group: the depth array and its comparison sampler, then the
    /// depth bits and the moments with their sampler where `shape.access` has them.
    pub bind_group: wgpu::BindGroup,
}

impl LightMap {
    /// Creates the map (`shape.faces` layers plus a spare) and its views and bind group
    /// against the family's layouts in `p`.
    pub fn new(gpu: &Gpu, shape: MapShape, p: &Pipelines) -> LightMap {
        // One spare layer: wgpu's GL backend takes a 1-layer array texture for a plain 2-D
        // texture and a 6-layer one for a cube map, and neither binds as a 2-D array.
        let layers = shape.faces + 1;
        let desc = wgpu::TextureDescriptor {
            label: Some("shadow map"),
            size: wgpu::Extent3d {
                width: shape.size,
                height: shape.size,
                depth_or_array_layers: layers,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        };
        let layer_views = |t: &wgpu::Texture| -> Vec<wgpu::TextureView> {
            (0..shape.faces)
                .map(|l| {
                    t.create_view(&wgpu::TextureViewDescriptor {
                        dimension: Some(wgpu::TextureViewDimension::D2),
                        base_array_layer: l,
                        array_layer_count: Some(1),
                        ..Default::default()
                    })
                })
                .collect()
        };
        let array_view = |t: &wgpu::Texture| {
            t.create_view(&wgpu::TextureViewDescriptor {
                dimension: Some(wgpu::TextureViewDimension::D2Array),
                ..Default::default()
            })
        };
        let map = gpu.create_texture(&desc);
        let bits = shape.access.bits_format().map(|format| {
            gpu.create_texture(&wgpu::TextureDescriptor {
                label: Some("shadow map depth bits"),
                format,
                ..desc
            })
        });
        let map_array = array_view(&map);
        let bits_binding = bits.as_ref().map(array_view);
        let moments = p
            .moments
            .as_ref()
            .map(|mp| MomentTargets::new(gpu, &desc, &mp.blur_layout, layer_views, array_view));
        let moments_binding = moments.as_ref().map(|m| array_view(&m.texture));
        let mut resources = vec![
            wgpu::BindingResource::TextureView(&map_array),
            wgpu::BindingResource::Sampler(&p.cmp),
        ];
        if let Some(v) = &bits_binding {
            resources.push(wgpu::BindingResource::TextureView(v));
        }
        if let (Some(v), Some(mp)) = (&moments_binding, &p.moments) {
            resources.push(wgpu::BindingResource::TextureView(v));
            resources.push(wgpu::BindingResource::Sampler(&mp.sampler));
        }
        let bind_group = gpu.bind_group("shadow map", &p.map_layout, &resources);
        LightMap {
            shape,
            depth_views: layer_views(&map),
            bits_views: bits.as_ref().map(layer_views),
            bits_array: bits.as_ref().map(array_view),
            moments,
            bind_group,
        }
    }
}
