//! The pipelines of `shadow-volumes`: the extrusion (a reset and the per-triangle compute
//! pass), the two-sided stencil counts (z-pass and z-fail), the full-screen passes that write
//! visibility 0 where the count is not zero and where the facet is turned away from the light,
//! and the overdraw debug view.

use super::ExtrudeParamsGpu;
use crate::frame::{COLOR_FORMAT, FrameLayouts, VISIBILITY_FORMAT};
use crate::gpu::Gpu;
use crate::pass::{
    PipelineDesc, bind_group_layout, compute_pipeline, dynamic_uniform_entry, pipeline_layout,
    storage_entry, texture_entry,
};
use crate::silhouette::gpu::adjacency_layout;

/// Format of the overdraw debug target (faces added up in red, additively blended).
pub const OVERDRAW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// Homogeneous world positions, one `vec4` a vertex.
pub const VOLUME_VERTEX: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
    array_stride: 16,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &wgpu::vertex_attr_array![0 => Float32x4],
};

/// Every pipeline and layout the hard volumes need, built once per technique.
pub struct Pipelines {
    /// Group 0 of the extrusion: its parameters (a dynamic offset per light) and the buffers
    /// it appends to.
    pub extrude_layout: wgpu::BindGroupLayout,
    /// Group 1 of the extrusion: the scene's adjacency.
    pub adjacency_layout: wgpu::BindGroupLayout,
    /// Zeroes the two `draw_indirect` blocks the extrusion appends to (one invocation).
    pub reset: wgpu::ComputePipeline,
    /// One invocation per triangle: its side quads and caps appended, as `extrude_cpu_cast`.
    pub extrude: wgpu::ComputePipeline,
    /// The volumes counted where they pass the depth test: front faces increment, back
    /// faces decrement (both wrapping).
    pub zpass: wgpu::RenderPipeline,
    /// The volumes counted where they fail the depth test: back faces increment, front faces
    /// decrement.
    pub zfail: wgpu::RenderPipeline,
    /// Visibility 0 where the stencil count is not 0.
    pub apply: wgpu::RenderPipeline,
    /// Visibility 0 where the facet under the pixel is turned away from the light.
    pub facet: wgpu::RenderPipeline,
    /// Accumulating: one added into the layer where the stencil is 0 and the facet faces the
    /// light (lit).
    pub apply_add: wgpu::RenderPipeline,
    /// Group 2 of the facet passes: the light (`ExtrudeParams`, a dynamic offset per light).
    pub light_layout: wgpu::BindGroupLayout,
    /// `debug=volumes`: every volume face adds one into the [`OVERDRAW_FORMAT`] target, no
    /// depth test.
    pub overdraw: wgpu::RenderPipeline,
    /// The overdraw counts shown over the image as a heat map (alpha-blended).
    pub heat: wgpu::RenderPipeline,
    /// Group 1 of the heat map: the overdraw target.
    pub heat_layout: wgpu::BindGroupLayout,
}

fn compute(
    gpu: &Gpu,
) -> (
    wgpu::BindGroupLayout,
    wgpu::BindGroupLayout,
    [wgpu::ComputePipeline; 2],
) {
    let cs = wgpu::ShaderStages::COMPUTE;
    let extrude_layout = bind_group_layout(
        gpu,
        "shadow-volumes extrusion",
        &[
            dynamic_uniform_entry::<ExtrudeParamsGpu>(0, cs),
            storage_entry::<[f32; 4]>(1, cs, false),
            storage_entry::<[f32; 4]>(2, cs, false),
            storage_entry::<[u32; 8]>(3, cs, false),
            storage_entry::<u32>(4, cs, true),
        ],
    );
    let adjacency_layout = adjacency_layout(gpu);
    let module = gpu.shader("shadow-volumes extrude", &super::extrude_source());
    let layout = pipeline_layout(
        gpu,
        "shadow-volumes extrusion",
        &[Some(&extrude_layout), Some(&adjacency_layout)],
    );
    let pipelines = ["reset", "extrude"].map(|e| compute_pipeline(gpu, &layout, &module, e));
    (extrude_layout, adjacency_layout, pipelines)
}

fn depth_stencil(
    gpu: &Gpu,
    depth_compare: wgpu::CompareFunction,
    front: wgpu::StencilFaceState,
    back: wgpu::StencilFaceState,
    write_mask: u32,
) -> Option<wgpu::DepthStencilState> {
    Some(wgpu::DepthStencilState {
        format: gpu.depth_stencil_format,
        depth_write_enabled: Some(false),
        depth_compare: Some(depth_compare),
        stencil: wgpu::StencilState {
            front,
            back,
            read_mask: 0xff,
            write_mask,
        },
        bias: Default::default(),
    })
}

/// `debug=volumes`: the volumes' faces counted (additively, no depth test) into the overdraw
/// target, and its heat map over the image.
fn debug_pipelines(
    gpu: &Gpu,
    module: &wgpu::ShaderModule,
    frame_only: &wgpu::PipelineLayout,
    with_heat: &wgpu::PipelineLayout,
) -> (wgpu::RenderPipeline, wgpu::RenderPipeline) {
    let additive = wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    };
    let overdraw = PipelineDesc {
        label: "shadow volumes overdraw",
        layout: frame_only,
        module,
        vertex: "vs_volume",
        buffers: &[Some(VOLUME_VERTEX)],
        primitive: wgpu::PrimitiveState {
            cull_mode: None,
            unclipped_depth: true,
            ..Default::default()
        },
        depth_stencil: None,
        fragment: Some("fs_overdraw"),
        targets: &[Some(wgpu::ColorTargetState {
            format: OVERDRAW_FORMAT,
            blend: Some(wgpu::BlendState {
                color: additive,
                alpha: additive,
            }),
            write_mask: wgpu::ColorWrites::ALL,
        })],
    }
    .build(gpu);
    let heat = PipelineDesc {
        label: "shadow volumes heat map",
        layout: with_heat,
        module,
        vertex: "vs_fullscreen",
        buffers: &[],
        primitive: Default::default(),
        depth_stencil: None,
        fragment: Some("fs_heat"),
        targets: &[Some(wgpu::ColorTargetState {
            format: COLOR_FORMAT,
            blend: Some(wgpu::BlendState::ALPHA_BLENDING),
            write_mask: wgpu::ColorWrites::ALL,
        })],
    }
    .build(gpu);
    (overdraw, heat)
}

/// The full-screen passes after the volumes: visibility 0 where the stencil is not 0
/// (`apply`), 0 where the facet is turned away from the light (`facet`, whatever the stencil),
/// or one added where the stencil is 0 and the facet faces the light (`apply_add`, accumulating
/// lit samples). The facet passes read the G-buffer (group 1) and the light (group 2).
fn apply_pipelines(
    gpu: &Gpu,
    module: &wgpu::ShaderModule,
    frame_only: &wgpu::PipelineLayout,
    facet_layout: &wgpu::PipelineLayout,
) -> [wgpu::RenderPipeline; 3] {
    let facet_module = gpu.shader("shadow-volumes facet shadow", &super::facet_shadow_source());
    let keep = wgpu::StencilOperation::Keep;
    let test = |compare| wgpu::StencilFaceState {
        compare,
        fail_op: keep,
        depth_fail_op: keep,
        pass_op: keep,
    };
    let (not_zero, zero) = (
        test(wgpu::CompareFunction::NotEqual),
        test(wgpu::CompareFunction::Equal),
    );
    let always = test(wgpu::CompareFunction::Always);
    let write = [crate::pass::target(VISIBILITY_FORMAT)];
    let apply = PipelineDesc {
        label: "shadow volumes apply",
        layout: frame_only,
        module,
        vertex: "vs_fullscreen",
        buffers: &[],
        primitive: Default::default(),
        depth_stencil: depth_stencil(gpu, wgpu::CompareFunction::Always, not_zero, not_zero, 0),
        fragment: Some("fs_shadowed"),
        targets: &write,
    }
    .build(gpu);
    let facet = PipelineDesc {
        label: "shadow volumes facet shadow",
        layout: facet_layout,
        module: &facet_module,
        vertex: "vs_fullscreen",
        buffers: &[],
        primitive: Default::default(),
        depth_stencil: depth_stencil(gpu, wgpu::CompareFunction::Always, always, always, 0),
        fragment: Some("fs_facet_shadow"),
        targets: &write,
    }
    .build(gpu);
    let apply_add = PipelineDesc {
        label: "shadow volumes count lit",
        layout: facet_layout,
        module: &facet_module,
        vertex: "vs_fullscreen",
        buffers: &[],
        primitive: Default::default(),
        depth_stencil: depth_stencil(gpu, wgpu::CompareFunction::Always, zero, zero, 0),
        fragment: Some("fs_lit_count"),
        targets: &[Some(wgpu::ColorTargetState {
            format: VISIBILITY_FORMAT,
            blend: Some(crate::techniques::map_family::ADDITIVE),
            write_mask: wgpu::ColorWrites::RED,
        })],
    }
    .build(gpu);
    [apply, facet, apply_add]
}

impl Pipelines {
    /// Compiles the extrusion and stencil modules and builds every pipeline against the
    /// renderer's frame and G-buffer layouts.
    pub fn new(gpu: &Gpu, layouts: &FrameLayouts) -> Pipelines {
        let (extrude_layout, adjacency_layout, [reset, extrude]) = compute(gpu);
        let module = gpu.shader("shadow-volumes stencil", &super::stencil_source());
        let frame_only = pipeline_layout(gpu, "shadow-volumes", &[Some(&layouts.frame)]);
        let heat_layout = bind_group_layout(
            gpu,
            "shadow-volumes overdraw",
            &[texture_entry(
                0,
                wgpu::TextureSampleType::Float { filterable: false },
                wgpu::TextureViewDimension::D2,
            )],
        );
        let with_heat = pipeline_layout(
            gpu,
            "shadow-volumes heat",
            &[Some(&layouts.frame), Some(&heat_layout)],
        );
        let face = |pass_op, depth_fail_op| wgpu::StencilFaceState {
            compare: wgpu::CompareFunction::Always,
            fail_op: wgpu::StencilOperation::Keep,
            depth_fail_op,
            pass_op,
        };
        let (inc, dec, keep) = (
            wgpu::StencilOperation::IncrementWrap,
            wgpu::StencilOperation::DecrementWrap,
            wgpu::StencilOperation::Keep,
        );
        let volume_primitive = wgpu::PrimitiveState {
            cull_mode: None,
            unclipped_depth: true,
            ..Default::default()
        };
        let buffers = [Some(VOLUME_VERTEX)];
        let masked = [Some(wgpu::ColorTargetState {
            format: VISIBILITY_FORMAT,
            blend: None,
            write_mask: wgpu::ColorWrites::empty(),
        })];
        let volume = |label, front, back| {
            PipelineDesc {
                label,
                layout: &frame_only,
                module: &module,
                vertex: "vs_volume",
                buffers: &buffers,
                primitive: volume_primitive,
                depth_stencil: depth_stencil(gpu, wgpu::CompareFunction::Less, front, back, 0xff),
                fragment: Some("fs_nothing"),
                targets: &masked,
            }
            .build(gpu)
        };
        // Front faces (counter-clockwise on screen) enter a volume, back faces leave it.
        let zpass = volume("shadow volumes z-pass", face(inc, keep), face(dec, keep));
        let zfail = volume("shadow volumes z-fail", face(keep, dec), face(keep, inc));
        let light_layout = bind_group_layout(
            gpu,
            "shadow-volumes light",
            &[dynamic_uniform_entry::<ExtrudeParamsGpu>(
                0,
                wgpu::ShaderStages::FRAGMENT,
            )],
        );
        let facet_layout = pipeline_layout(
            gpu,
            "shadow-volumes facet",
            &[
                Some(&layouts.frame),
                Some(&layouts.gbuffer),
                Some(&light_layout),
            ],
        );
        let [apply, facet, apply_add] = apply_pipelines(gpu, &module, &frame_only, &facet_layout);
        let (overdraw, heat) = debug_pipelines(gpu, &module, &frame_only, &with_heat);
        Pipelines {
            extrude_layout,
            adjacency_layout,
            reset,
            extrude,
            zpass,
            zfail,
            apply,
            facet,
            apply_add,
            light_layout,
            overdraw,
            heat,
            heat_layout,
        }
    }
}
