//! The filterable maps' extra passes (`vsm`, `evsm`, `msm`; TECHNIQUES.md §5): after a face's
//! depth pass, one full-screen pass turns its depth bits into the technique's moments and
//! blurs them along x (`fs_moments_h`, into a spare array), a second blurs along y back into
//! the moments array (`fs_moments_v`), which the visibility pass samples bilinearly.
//!
//! Precision: 16-bit floats (`Rgba16Float`), the one float format both backends render to and
//! filter (GL renders no 32-bit float target, and filtering them needs `FLOAT32_FILTERABLE`,
//! which GL lacks). The moments are computed and blurred in 32-bit arithmetic and stored at 16
//! bits after each pass; each technique's moments are shaped for it (msm's quantisation
//! transform, evsm's exponent capped where 16-bit floats overflow).

use crate::frame::COLOR_FORMAT;
use crate::gpu::Gpu;
use crate::pass::{PipelineDesc, bind_group_layout, pipeline_layout, target, texture_entry};

/// Format of the moments arrays and of the blur passes' targets (see the module's note on
/// precision).
pub const MOMENTS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// A filtering sampler for the fragment stage.
pub fn filtering_sampler_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
        count: None,
    }
}

/// The map layout's extra entries: the moments array (3) and its bilinear sampler (4).
pub fn map_entries() -> [wgpu::BindGroupLayoutEntry; 2] {
    [
        texture_entry(
            3,
            wgpu::TextureSampleType::Float { filterable: true },
            wgpu::TextureViewDimension::D2Array,
        ),
        filtering_sampler_entry(4),
    ]
}

/// The moments' passes (shared by every light) and the bilinear sampler the visibility pass
/// reads them with.
pub(crate) struct MomentPipelines {
    /// Group 1 of the vertical pass: the horizontally blurred moments (binding 2).
    pub blur_layout: wgpu::BindGroupLayout,
    /// Depth bits to moments, blurred along x into the spare array (`fs_moments_h`).
    pub horizontal: wgpu::RenderPipeline,
    /// The spare blurred along y back into the moments array (`fs_moments_v`).
    pub vertical: wgpu::RenderPipeline,
    /// `debug=moments`: the first light's moments drawn into the image (`fs_moments_debug`).
    pub debug: wgpu::RenderPipeline,
    /// Bilinear, for the visibility pass's moment lookups.
    pub sampler: wgpu::Sampler,
}

impl MomentPipelines {
    /// Builds the passes from the member's `module` against the family's light and map
    /// layouts.
    pub fn new(
        gpu: &Gpu,
        module: &wgpu::ShaderModule,
        light_layout: &wgpu::BindGroupLayout,
        map_layout: &wgpu::BindGroupLayout,
    ) -> MomentPipelines {
        let blur_layout = bind_group_layout(
            gpu,
            "moments blur source",
            &[texture_entry(
                2,
                wgpu::TextureSampleType::Float { filterable: true },
                wgpu::TextureViewDimension::D2Array,
            )],
        );
        let pass = |label: &str, fragment: &str, layout: &wgpu::PipelineLayout| {
            PipelineDesc {
                label,
                layout,
                module,
                vertex: "vs_fullscreen",
                buffers: &[],
                primitive: Default::default(),
                depth_stencil: None,
                fragment: Some(fragment),
                targets: &[target(MOMENTS_FORMAT)],
            }
            .build(gpu)
        };
        let h_layout = pipeline_layout(
            gpu,
            "moments horizontal",
            &[None, None, Some(light_layout), Some(map_layout)],
        );
        let v_layout = pipeline_layout(
            gpu,
            "moments vertical",
            &[None, Some(&blur_layout), Some(light_layout)],
        );
        let debug = PipelineDesc {
            label: "moments debug view",
            layout: &h_layout,
            module,
            vertex: "vs_moments_debug",
            buffers: &[],
            primitive: Default::default(),
            depth_stencil: None,
            fragment: Some("fs_moments_debug"),
            targets: &[target(COLOR_FORMAT)],
        }
        .build(gpu);
        MomentPipelines {
            debug,
            horizontal: pass("moments horizontal", "fs_moments_h", &h_layout),
            vertical: pass("moments vertical", "fs_moments_v", &v_layout),
            blur_layout,
            sampler: gpu.device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("moments bilinear"),
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                ..Default::default()
            }),
        }
    }
}

/// A light's moments: the array the visibility pass samples and the spare the horizontal
/// pass writes, a render view per face of each, and the spare's bind group.
pub(crate) struct MomentTargets {
    /// The moments array the visibility pass samples (a layer per face, as the depth map).
    pub texture: wgpu::Texture,
    /// One render view per face of `texture`, the vertical pass's targets.
    pub views: Vec<wgpu::TextureView>,
    /// One render view per face of the spare, the horizontal pass's targets.
    pub spare_views: Vec<wgpu::TextureView>,
    /// The spare array bound for the vertical pass (group 1, binding 2).
    pub blur_bind_group: wgpu::BindGroup,
}

impl MomentTargets {
    /// `desc` is the depth map's descriptor (size and layers); `layer_views` makes the
    /// per-face views, `array_view` the whole array.
    pub fn new(
        gpu: &Gpu,
        desc: &wgpu::TextureDescriptor,
        blur_layout: &wgpu::BindGroupLayout,
        layer_views: impl Fn(&wgpu::Texture) -> Vec<wgpu::TextureView>,
        array_view: impl Fn(&wgpu::Texture) -> wgpu::TextureView,
    ) -> MomentTargets {
        let make = |label| {
            gpu.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                format: MOMENTS_FORMAT,
                ..desc.clone()
            })
        };
        let texture = make("shadow moments");
        let spare = make("shadow moments, blurred along x");
        let spare_array = array_view(&spare);
        let blur_bind_group = gpu.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("moments blur source"),
            layout: blur_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 2,
                resource: wgpu::BindingResource::TextureView(&spare_array),
            }],
        });
        MomentTargets {
            views: layer_views(&texture),
            spare_views: layer_views(&spare),
            texture,
            blur_bind_group,
        }
    }
}
