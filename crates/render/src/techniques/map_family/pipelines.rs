//! The family's pipelines and layouts: the depth pass from the light (cull mode and rasteriser
//! slope bias from the parameters; a depth-bits colour target for techniques that read depths)
//! and the full-screen visibility pass whose filter is the technique's own WGSL.

use super::MapParams;
use super::moments::{MomentPipelines, map_entries};
use super::{DEPTH_FORMAT, DepthFaceGpu, MapAccess, ShadowLightGpu};
use crate::frame::{FrameLayouts, VISIBILITY_FORMAT};
use crate::gpu::Gpu;
use crate::pass::{
    PipelineDesc, bind_group_layout, comparison_sampler_entry, dynamic_uniform_entry,
    pipeline_layout, target, texture_entry,
};
use crate::scene_gpu::VERTEX_LAYOUT;

/// Adding into the target: accumulated visibility.
pub const ADDITIVE: wgpu::BlendState = wgpu::BlendState {
    color: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    },
    alpha: wgpu::BlendComponent::REPLACE,
};

pub struct Pipelines {
    /// Group 2: the light's uniform and the face being drawn, both by dynamic offset.
    pub light_layout: wgpu::BindGroupLayout,
    /// Group 3: a light's map (and its depth bits).
    pub map_layout: wgpu::BindGroupLayout,
    pub depth: wgpu::RenderPipeline,
    /// `cull=auto`: the depth pass of closed objects (front faces culled); `depth` draws the
    /// open ones.
    pub depth_closed: Option<wgpu::RenderPipeline>,
    pub visibility: wgpu::RenderPipeline,
    /// The same, adding into the layer (`FrameContext::accumulate`).
    pub visibility_add: wgpu::RenderPipeline,
    /// One comparison sampler per map (GL cannot pair one texture with two samplers):
    /// nearest, or bilinear for the hardware 2×2 filter.
    pub cmp: wgpu::Sampler,
    /// The filterable maps' moment passes (`MapAccess::Moments`).
    pub moments: Option<MomentPipelines>,
}

/// The depth pass from the light: the parameters' cull mode and rasteriser slope bias, and a
/// depth-bits colour target where the technique reads depths.
fn depth_pipeline(
    gpu: &Gpu,
    module: &wgpu::ShaderModule,
    light_layout: &wgpu::BindGroupLayout,
    params: &MapParams,
    access: MapAccess,
    cull_mode: Option<wgpu::Face>,
) -> wgpu::RenderPipeline {
    let layout = pipeline_layout(gpu, "shadow depth", &[None, None, Some(light_layout)]);
    let bits = access.bits_format();
    let ids = access == MapAccess::DepthsAndIds;
    PipelineDesc {
        label: "shadow depth",
        layout: &layout,
        module,
        vertex: if ids { "vs_depth_id" } else { "vs_depth" },
        buffers: &[Some(VERTEX_LAYOUT)],
        primitive: wgpu::PrimitiveState {
            cull_mode,
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: wgpu::DepthBiasState {
                constant: 0,
                slope_scale: params.raster_slope_bias,
                clamp: 0.0,
            },
        }),
        fragment: bits.map(|_| if ids { "fs_depth_ids" } else { "fs_depth_bits" }),
        targets: &[bits.and_then(target)],
    }
    .build(gpu)
}

impl Pipelines {
    pub fn new(
        gpu: &Gpu,
        layouts: &FrameLayouts,
        params: &MapParams,
        module_src: &str,
        access: MapAccess,
    ) -> Pipelines {
        let vf = wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT;
        let light_layout = bind_group_layout(
            gpu,
            "shadow light",
            &[
                dynamic_uniform_entry::<ShadowLightGpu>(0, vf),
                dynamic_uniform_entry::<DepthFaceGpu>(1, vf),
            ],
        );
        let d2a = wgpu::TextureViewDimension::D2Array;
        let mut entries = vec![
            texture_entry(0, wgpu::TextureSampleType::Depth, d2a),
            comparison_sampler_entry(1),
        ];
        if access.bits_format().is_some() {
            entries.push(texture_entry(2, wgpu::TextureSampleType::Uint, d2a));
        }
        if access == MapAccess::Moments {
            entries.extend(map_entries());
        }
        let map_layout = bind_group_layout(gpu, "shadow map", &entries);
        let module = gpu.shader("shadow map family", module_src);
        let moments = (access == MapAccess::Moments)
            .then(|| MomentPipelines::new(gpu, &module, &light_layout, &map_layout));
        let depth = depth_pipeline(
            gpu,
            &module,
            &light_layout,
            params,
            access,
            params.cull.face(),
        );
        let depth_closed = (params.cull == super::Cull::Auto).then(|| {
            let front = Some(wgpu::Face::Front);
            depth_pipeline(gpu, &module, &light_layout, params, access, front)
        });
        let vis_layout = pipeline_layout(
            gpu,
            "shadow visibility",
            &[
                Some(&layouts.frame),
                Some(&layouts.gbuffer),
                Some(&light_layout),
                Some(&map_layout),
            ],
        );
        let vis = |blend: Option<wgpu::BlendState>, write_mask: wgpu::ColorWrites| {
            PipelineDesc {
                label: "fs_visibility",
                layout: &vis_layout,
                module: &module,
                vertex: "vs_fullscreen",
                buffers: &[],
                primitive: Default::default(),
                depth_stencil: None,
                fragment: Some("fs_visibility"),
                targets: &[Some(wgpu::ColorTargetState {
                    format: VISIBILITY_FORMAT,
                    blend,
                    write_mask,
                })],
            }
            .build(gpu)
        };
        // Written: visibility in red, the debug tint in green, blue and alpha. Added: red only
        // (the tint of an accumulating layer stays as it was cleared).
        let visibility = vis(None, wgpu::ColorWrites::ALL);
        let visibility_add = vis(Some(ADDITIVE), wgpu::ColorWrites::RED);
        let mode = if access == MapAccess::CompareBilinear {
            wgpu::FilterMode::Linear
        } else {
            wgpu::FilterMode::Nearest
        };
        let cmp = gpu.device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow comparison"),
            compare: Some(wgpu::CompareFunction::LessEqual),
            mag_filter: mode,
            min_filter: mode,
            ..Default::default()
        });
        Pipelines {
            light_layout,
            map_layout,
            depth,
            depth_closed,
            visibility,
            visibility_add,
            cmp,
            moments,
        }
    }
}
