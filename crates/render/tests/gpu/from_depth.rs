//! A technique inside another renderer's frame (`Renderer::use_depth`): the depth buffer
//! of a plain depth pass of the same scene and camera (the "other renderer", here), turned
//! into penumbra's G-buffer, gives the same shadows as penumbra's own G-buffer.

use penumbra_render::renderer::DepthSource;
use penumbra_render::scene_gpu::VERTEX_LAYOUT;
use penumbra_render::{FrameRequest, Read, Renderer, SceneGpu, View, find_technique};

use super::gpu;

const DEPTH_ONLY: &str = r#"
@group(0) @binding(0) var<uniform> view_proj: mat4x4<f32>;
@vertex fn vs(@location(0) p: vec3<f32>) -> @builtin(position) vec4<f32> {
    return view_proj * vec4<f32>(p, 1.0);
}
"#;

/// The other renderer: `scene`'s depth from `view_proj` into a Depth32Float texture.
fn their_depth(scene: &SceneGpu, view_proj: glam::Mat4, w: u32, h: u32) -> wgpu::Texture {
    let g = gpu();
    let depth = g.create_texture(&wgpu::TextureDescriptor {
        label: Some("their depth"),
        size: wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Depth32Float,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });
    let uniform = g.create_buffer_init(
        "their view",
        bytemuck::bytes_of(&view_proj),
        wgpu::BufferUsages::UNIFORM,
    );
    let layout = penumbra_render::pass::bind_group_layout(
        g,
        "their view",
        &[penumbra_render::pass::uniform_entry::<glam::Mat4>(
            0,
            wgpu::ShaderStages::VERTEX,
        )],
    );
    let bg = g.bind_group("their view", &layout, &[uniform.as_entire_binding()]);
    let module = g.shader("their depth", DEPTH_ONLY);
    let pl = penumbra_render::pass::pipeline_layout(g, "their depth", &[Some(&layout)]);
    let pipeline = penumbra_render::pass::PipelineDesc {
        label: "their depth",
        layout: &pl,
        module: &module,
        vertex: "vs",
        buffers: &[Some(VERTEX_LAYOUT)],
        primitive: Default::default(),
        depth_stencil: Some(wgpu::DepthStencilState {
            format: wgpu::TextureFormat::Depth32Float,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        fragment: None,
        targets: &[],
    }
    .build(g);
    let view = depth.create_view(&Default::default());
    let mut enc = g.device.create_command_encoder(&Default::default());
    {
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            ..Default::default()
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bg, &[]);
        scene.draw(&mut pass);
    }
    g.queue.submit([enc.finish()]);
    depth
}

/// shadow-map and ray-traced on `default` from the other renderer's depth: the lit/shadowed
/// answer of at most 1 % of the surface pixels differs from penumbra's own frame (measured
/// at 320×180 on lavapipe and llvmpipe: shadow-map 0.93 %, ray-traced 0.19 %). Not 0: the
/// normals are the depth's facets, not the mesh's smooth ones, so shadow-map's normal offset
/// and slope bias move along the curved meshes' terminators; ray-traced starts from a lifted
/// point, not on the facet, and skips the facet's own shadow (no triangle ids).
#[test]
fn a_technique_inside_another_renderers_frame_matches_its_own() {
    let g = gpu();
    let scene = penumbra_scene::load_scene("default").expect("built-in");
    let sg = SceneGpu::new(g, &scene);
    let (w, h) = (320, 180);
    let view = View::new(scene.camera.clone(), w, h);
    let info = view.info(&sg.bounds_ws);
    let view_proj = info.proj * info.view;
    let depth = their_depth(&sg, view_proj, w, h);
    let depth_view = depth.create_view(&Default::default());
    for name in ["shadow-map", "ray-traced"] {
        let t = find_technique(name).expect("built in");
        let params = t.params_from(&[]).expect("defaults");
        let mut own = Renderer::new(g);
        let mut a = t.build(g, &own.layouts, &params).expect("build");
        let mine = own
            .render(
                g,
                &sg,
                &view,
                a.as_mut(),
                &FrameRequest::reading(Read::Surfaces),
            )
            .expect("own frame");
        let mut theirs = Renderer::new(g);
        theirs.use_depth(
            g,
            &DepthSource {
                depth: &depth_view,
                inv_view_proj: view_proj.inverse(),
                reversed_z: false,
            },
        );
        let mut b = t.build(g, &theirs.layouts, &params).expect("build");
        let other = theirs
            .render(
                g,
                &sg,
                &view,
                b.as_mut(),
                &FrameRequest::reading(Read::Surfaces),
            )
            .expect("frame from their depth");
        let surfaces: Vec<usize> = (0..(w * h) as usize)
            .filter(|&i| mine.position[i][0].is_finite())
            .collect();
        let covered = surfaces
            .iter()
            .filter(|&&i| other.position[i][0].is_finite())
            .count();
        assert_eq!(
            covered,
            surfaces.len(),
            "{name}: every surface pixel reconstructed"
        );
        let differ = surfaces
            .iter()
            .filter(|&&i| (mine.visibility[i] > 0.5) != (other.visibility[i] > 0.5))
            .count();
        let shadowed = surfaces
            .iter()
            .filter(|&&i| mine.visibility[i] < 0.5)
            .count();
        assert!(
            shadowed > surfaces.len() / 20,
            "{name}: the scene has shadows to compare"
        );
        let pct = 100.0 * differ as f64 / surfaces.len() as f64;
        eprintln!(
            "{name}: {pct:.3} % of {} surface pixels differ",
            surfaces.len()
        );
        assert!(
            pct <= 1.0,
            "{name}: {pct:.2} % of the surface pixels differ"
        );
    }
}
