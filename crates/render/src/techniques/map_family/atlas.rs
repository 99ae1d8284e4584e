//! The family's maps, kept between frames: per light one depth array (a layer per face or
//! cascade, plus a spare), its per-layer views, the optional depth-bits copy and the bind
//! group the visibility pass reads it through. A light's map is made again only when its
//! size, its number of layers or what the technique reads of it changes.

use super::{DEPTH_FORMAT, MapAccess};
use crate::gpu::Gpu;

/// What a light's map is made for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MapShape {
    pub size: u32,
    pub faces: u32,
    pub access: MapAccess,
}

pub struct LightMap {
    pub shape: MapShape,
    /// One render view per face (a layer of the map array).
    pub depth_views: Vec<wgpu::TextureView>,
    /// The map's depths as f32 bits (R32Uint; Rg32Uint with object ids), for techniques that
    /// read depths themselves.
    pub bits_views: Option<Vec<wgpu::TextureView>>,
    /// All layers of the depth bits, for the debug view.
    pub bits_array: Option<wgpu::TextureView>,
    pub bind_group: wgpu::BindGroup,
}

impl LightMap {
    pub fn new(
        gpu: &Gpu,
        shape: MapShape,
        layout: &wgpu::BindGroupLayout,
        cmp: &wgpu::Sampler,
    ) -> LightMap {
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
        let mut resources = vec![
            wgpu::BindingResource::TextureView(&map_array),
            wgpu::BindingResource::Sampler(cmp),
        ];
        if let Some(v) = &bits_binding {
            resources.push(wgpu::BindingResource::TextureView(v));
        }
        let bind_group = gpu.bind_group("shadow map", layout, &resources);
        LightMap {
            shape,
            depth_views: layer_views(&map),
            bits_views: bits.as_ref().map(layer_views),
            bits_array: bits.as_ref().map(array_view),
            bind_group,
        }
    }
}
