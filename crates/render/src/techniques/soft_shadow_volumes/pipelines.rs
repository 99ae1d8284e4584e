//! The pipelines of `soft-shadow-volumes`: the wedge build (a reset and the per-triangle
//! compute pass), the wedges' coverage (hulls, and full-screen triangles for wedges holding the
//! camera), the resolve against the hard volumes' stencil, and the overdraw debug view.

use super::WedgeParamsGpu;
use crate::frame::{FrameLayouts, VISIBILITY_FORMAT};
use crate::gpu::Gpu;
use crate::pass::{
    PipelineDesc, bind_group_layout, compute_pipeline, dynamic_uniform_entry, pipeline_layout,
    storage_entry,
};
use crate::techniques::map_family::ADDITIVE;
use crate::techniques::shadow_volumes::pipelines::OVERDRAW_FORMAT;
use crate::wedges::WedgeGpu;

pub struct Pipelines {
    /// Group 0 of the build: parameters (a dynamic offset per light), wedges, counts, the
    /// inside list, the cast bits.
    pub build_layout: wgpu::BindGroupLayout,
    pub reset: wgpu::ComputePipeline,
    pub build: wgpu::ComputePipeline,
    /// Group 2 of the camera passes: parameters, wedges, inside list, coverage sums.
    pub coverage_layout: wgpu::BindGroupLayout,
    pub hull: wgpu::RenderPipeline,
    pub inside: wgpu::RenderPipeline,
    /// Where the stencil count equals the reference (0 ... 3, drawn as that instance).
    pub resolve_equal: wgpu::RenderPipeline,
    /// Where it is the reference (4) or more.
    pub resolve_more: wgpu::RenderPipeline,
    pub overdraw: wgpu::RenderPipeline,
}

fn stencil_test(gpu: &Gpu, compare: wgpu::CompareFunction) -> Option<wgpu::DepthStencilState> {
    let face = wgpu::StencilFaceState {
        compare,
        fail_op: wgpu::StencilOperation::Keep,
        depth_fail_op: wgpu::StencilOperation::Keep,
        pass_op: wgpu::StencilOperation::Keep,
    };
    Some(wgpu::DepthStencilState {
        format: gpu.depth_stencil_format,
        depth_write_enabled: Some(false),
        depth_compare: Some(wgpu::CompareFunction::Always),
        stencil: wgpu::StencilState {
            front: face,
            back: face,
            read_mask: 0xff,
            write_mask: 0,
        },
        bias: Default::default(),
    })
}

/// Depth tested against the scene (in front of the surface or on it), nothing written.
fn depth_read(gpu: &Gpu) -> Option<wgpu::DepthStencilState> {
    Some(wgpu::DepthStencilState {
        format: gpu.depth_stencil_format,
        depth_write_enabled: Some(false),
        depth_compare: Some(wgpu::CompareFunction::LessEqual),
        stencil: Default::default(),
        bias: Default::default(),
    })
}

impl Pipelines {
    /// `adjacency_layout`: the hard volumes' (group 1 of the build is their adjacency).
    pub fn new(
        gpu: &Gpu,
        layouts: &FrameLayouts,
        adjacency_layout: &wgpu::BindGroupLayout,
    ) -> Pipelines {
        let cs = wgpu::ShaderStages::COMPUTE;
        let build_layout = bind_group_layout(
            gpu,
            "soft shadow volumes build",
            &[
                dynamic_uniform_entry::<WedgeParamsGpu>(0, cs),
                storage_entry::<WedgeGpu>(1, cs, false),
                storage_entry::<[u32; 8]>(2, cs, false),
                storage_entry::<u32>(3, cs, false),
                storage_entry::<u32>(4, cs, true),
            ],
        );
        let module = gpu.shader("soft shadow volumes build", &super::build_source());
        let layout = pipeline_layout(
            gpu,
            "soft shadow volumes build",
            &[Some(&build_layout), Some(adjacency_layout)],
        );
        let [reset, build] = ["reset", "build"].map(|e| compute_pipeline(gpu, &layout, &module, e));

        let camera = Camera::new(gpu, layouts);
        Pipelines {
            build_layout,
            reset,
            build,
            coverage_layout: camera.coverage_layout,
            hull: camera.hull,
            inside: camera.inside,
            resolve_equal: camera.resolve_equal,
            resolve_more: camera.resolve_more,
            overdraw: camera.overdraw,
        }
    }
}

/// The camera passes' pipelines.
struct Camera {
    coverage_layout: wgpu::BindGroupLayout,
    hull: wgpu::RenderPipeline,
    inside: wgpu::RenderPipeline,
    resolve_equal: wgpu::RenderPipeline,
    resolve_more: wgpu::RenderPipeline,
    overdraw: wgpu::RenderPipeline,
}

impl Camera {
    fn new(gpu: &Gpu, layouts: &FrameLayouts) -> Camera {
        let vf = wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT;
        let coverage_layout = bind_group_layout(
            gpu,
            "soft shadow volumes coverage",
            &[
                dynamic_uniform_entry::<WedgeParamsGpu>(0, vf),
                storage_entry::<WedgeGpu>(1, vf, true),
                storage_entry::<u32>(2, vf, true),
                storage_entry::<i32>(3, wgpu::ShaderStages::FRAGMENT, false),
            ],
        );
        let module = gpu.shader("soft shadow volumes coverage", &super::coverage_source());
        let layout = pipeline_layout(
            gpu,
            "soft shadow volumes coverage",
            &[
                Some(&layouts.frame),
                Some(&layouts.gbuffer),
                Some(&coverage_layout),
            ],
        );
        let hull_primitive = wgpu::PrimitiveState {
            cull_mode: Some(wgpu::Face::Back),
            unclipped_depth: true,
            ..Default::default()
        };
        let camera = |label, vertex, depth_stencil, fragment, targets| {
            PipelineDesc {
                label,
                layout: &layout,
                module: &module,
                vertex,
                buffers: &[],
                primitive: hull_primitive,
                depth_stencil,
                fragment: Some(fragment),
                targets,
            }
            .build(gpu)
        };
        let hull = camera(
            "wedge hulls",
            "vs_hull",
            depth_read(gpu),
            "fs_coverage",
            &[],
        );
        let inside = camera(
            "wedges holding the camera",
            "vs_inside",
            depth_read(gpu),
            "fs_coverage",
            &[],
        );
        let vis = [crate::pass::target(VISIBILITY_FORMAT)];
        let resolve = |label, compare, fragment| {
            PipelineDesc {
                label,
                layout: &layout,
                module: &module,
                vertex: "vs_resolve",
                buffers: &[],
                primitive: Default::default(),
                depth_stencil: stencil_test(gpu, compare),
                fragment: Some(fragment),
                targets: &vis,
            }
            .build(gpu)
        };
        let resolve_equal = resolve(
            "soft shadow volumes resolve (count = reference)",
            wgpu::CompareFunction::Equal,
            "fs_resolve",
        );
        // The test is `reference <op> stencil`: 4 ≤ count.
        let resolve_more = resolve(
            "soft shadow volumes resolve (count ≥ reference)",
            wgpu::CompareFunction::LessEqual,
            "fs_resolve",
        );
        let overdraw = overdraw(gpu, &layout, &module);
        Camera {
            coverage_layout,
            hull,
            inside,
            resolve_equal,
            resolve_more,
            overdraw,
        }
    }
}

/// `debug=wedges`: both sides of every hull face, no depth test, counted additively.
fn overdraw(
    gpu: &Gpu,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
) -> wgpu::RenderPipeline {
    PipelineDesc {
        label: "wedge overdraw",
        layout,
        module,
        vertex: "vs_hull",
        buffers: &[],
        primitive: wgpu::PrimitiveState {
            cull_mode: None,
            unclipped_depth: true,
            ..Default::default()
        },
        depth_stencil: None,
        fragment: Some("fs_wedge_overdraw"),
        targets: &[Some(wgpu::ColorTargetState {
            format: OVERDRAW_FORMAT,
            blend: Some(ADDITIVE),
            write_mask: wgpu::ColorWrites::ALL,
        })],
    }
    .build(gpu)
}
