//! The frame contract: steady-state frames allocate nothing (whatever the technique, with the
//! camera moving), compute passes write the visibility and ambient layers and read the
//! scene's triangles, and the lighting pass multiplies the ambient term by the ambient layer.

use penumbra_render::frame::{ProbeGpu, probe_source};
use penumbra_render::pass::{bind_group_layout, compute_pipeline, pipeline_layout, uniform_entry};
use penumbra_render::{
    FrameContext, FrameLayouts, FrameRequest, Gpu, REGISTRY, RenderError, Renderer, SceneGpu,
    Technique, View, find_technique,
};

use penumbra_render::technique::WithAo;

use crate::{gpu, toml_scene};

/// After its first frame, a frame of any technique allocates no buffer, texture or bind group:
/// 16 frames without read-back of every registered technique on the default scene at 160×90,
/// the camera moving a little every frame (as the viewer and `shimmer` move it), counted by the
/// GPU context's own creation counters (a fresh context: nothing else creates through it).
/// Sixteen, not more: a technique's per-frame state (uniform rings, pages, trees) is made anew
/// or reused every frame, so an allocation after the first shows in the next frames; 50 took
/// six minutes a backend on 2 cores (pcss, gtao, ray-traced the slowest, 0.5–0.7 s a frame).
/// 160×90, not 640×360: what a frame allocates follows from its size only when the size
/// changes, which it never does here, and the per-pixel techniques' frames cost a sixteenth.
#[test]
fn a_steady_frame_loop_allocates_nothing_after_its_first_frame() {
    const FRAMES: usize = 16;
    let gpu = Gpu::new().expect("adapter");
    let scene = penumbra_scene::load_scene("default").expect("default");
    let sg = SceneGpu::new(&gpu, &scene);
    let mut renderer = Renderer::new(&gpu);
    for info in REGISTRY {
        // Defaults, but few samples where a technique draws many hard shadows per frame.
        let sets: Vec<String> = if info.has_param("samples") && info.name == "multipass" {
            vec!["samples=4".into()]
        } else {
            Vec::new()
        };
        let params = info.params_from(&sets).expect("defaults");
        let mut t = info.build(&gpu, &renderer.layouts, &params).expect("build");
        let mut view = View::of_scene(&scene, 160, 90);
        renderer
            .render(&gpu, &sg, &view, t.as_mut(), &FrameRequest::TIMED)
            .expect("first frame");
        let before = gpu.created();
        let start = std::time::Instant::now();
        for k in 0..FRAMES {
            view.camera.position_ws.x += 1e-3 * k as f32;
            let request = if k % 2 == 0 {
                FrameRequest::REALTIME
            } else {
                FrameRequest::TIMED
            };
            renderer
                .render(&gpu, &sg, &view, t.as_mut(), &request)
                .expect("frame");
        }
        gpu.wait().expect("wait");
        eprintln!(
            "{}: {FRAMES} frames in {:.1} s",
            info.name,
            start.elapsed().as_secs_f64()
        );
        assert_eq!(
            gpu.created(),
            before,
            "{}: allocations after the first frame",
            info.name
        );
    }
}

/// A test technique: the frame probe (`shaders/frame_probe.wgsl`), a compute pass that reads
/// the scene's triangle `triangle` and writes its first corner's height into layer `layer`
/// through the layers' storage binding.
struct Probe {
    pipeline: wgpu::ComputePipeline,
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    layer: u32,
    triangle: u32,
}

impl Probe {
    fn new(gpu: &Gpu, layouts: &FrameLayouts, layer: u32, triangle: u32) -> Probe {
        let storage = layouts
            .visibility_storage
            .as_ref()
            .expect("Vulkan and GL both store to Rgba16Float here");
        let own = bind_group_layout(
            gpu,
            "probe",
            &[uniform_entry::<ProbeGpu>(0, wgpu::ShaderStages::COMPUTE)],
        );
        let pl = pipeline_layout(
            gpu,
            "probe",
            &[Some(storage), Some(&layouts.scene_geometry), Some(&own)],
        );
        let module = gpu.shader("probe", &probe_source());
        let uniform = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("probe"),
            size: size_of::<ProbeGpu>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = gpu.bind_group("probe", &own, &[uniform.as_entire_binding()]);
        Probe {
            pipeline: compute_pipeline(gpu, &pl, &module, "probe_layers"),
            uniform,
            bind_group,
            layer,
            triangle,
        }
    }
}

impl Technique for Probe {
    fn prepare(&mut self, ctx: &FrameContext) -> Result<(), RenderError> {
        let u = ProbeGpu {
            layer: self.layer,
            triangle: self.triangle,
            width: ctx.view.width,
            height: ctx.view.height,
        };
        ctx.gpu
            .queue
            .write_buffer(&self.uniform, 0, bytemuck::bytes_of(&u));
        Ok(())
    }

    fn record(&self, ctx: &FrameContext, enc: &mut wgpu::CommandEncoder) {
        let mut pass = enc.begin_compute_pass(&Default::default());
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, ctx.targets.storage.expect("storage"), &[]);
        pass.set_bind_group(1, ctx.bindings.scene_geometry, &[]);
        pass.set_bind_group(2, &self.bind_group, &[]);
        pass.dispatch_workgroups(ctx.view.width.div_ceil(8), ctx.view.height.div_ceil(8), 1);
    }
}

/// A plane at height 0.25 under a camera; with or without a light.
fn raised_plane(light: bool) -> penumbra_scene::Scene {
    let light = if light {
        "[[light]]\nkind = \"directional\"\ndirection = [0.0, -1.0, 0.0]\n"
    } else {
        ""
    };
    toml_scene(&format!(
        "ambient = 1.0\n[camera]\nposition = [0.0, 3.0, 2.0]\ntarget = [0.0, 0.0, 0.0]\n{light}\n\
         [[object]]\nmesh = \"plane\"\nsize = [20.0, 20.0]\ntranslate = [0.0, 0.25, 0.0]\ncolor = [0.8, 0.8, 0.8]\n"
    ))
}

/// A compute shader reads the scene's vertex and index buffers and writes a light's layer
/// through the storage binding: every pixel of the layer holds the plane's height, 0.25
/// (exact in f16), on this backend.
#[test]
fn compute_writes_the_layers_and_reads_the_scenes_triangles() {
    let gpu = gpu();
    assert!(
        gpu.storage_visibility,
        "{}: Rgba16Float storage",
        gpu.summary.name
    );
    let scene = raised_plane(true);
    let sg = SceneGpu::new(gpu, &scene);
    let mut renderer = Renderer::new(gpu);
    let mut probe = Probe::new(gpu, &renderer.layouts, 0, 1);
    let view = View::of_scene(&scene, 96, 64);
    let f = renderer
        .render(gpu, &sg, &view, &mut probe, &FrameRequest::EVERYTHING)
        .expect("frame");
    assert_eq!(f.visibility.len(), 96 * 64);
    assert!(
        f.visibility.iter().all(|&v| v == 0.25),
        "{:?}",
        &f.visibility[..8]
    );
    assert!(
        f.ambient.iter().all(|&v| v == 1.0),
        "the ambient layer is untouched"
    );
}

fn srgb_to_linear(c: u8) -> f32 {
    let c = c as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The ambient layer lights the ambient term: with no light in the scene, a surface's colour is
/// albedo × ambient × the layer, so writing 0.25 into it (the probe again, into the layer after
/// the lights') makes the lit image a quarter as bright, in linear light, as with the layer left
/// at 1.
#[test]
fn the_ambient_layer_multiplies_the_ambient_term() {
    let gpu = gpu();
    let scene = raised_plane(false);
    let sg = SceneGpu::new(gpu, &scene);
    let mut renderer = Renderer::new(gpu);
    let view = View::of_scene(&scene, 96, 64);
    let none = find_technique("none").expect("none");
    let mut plain = none
        .build(
            gpu,
            &renderer.layouts,
            &none.params_from(&[]).expect("params"),
        )
        .expect("none");
    let a = renderer
        .render(gpu, &sg, &view, plain.as_mut(), &FrameRequest::EVERYTHING)
        .expect("frame");
    let mut probe = Probe::new(gpu, &renderer.layouts, 0, 1);
    let b = renderer
        .render(gpu, &sg, &view, &mut probe, &FrameRequest::EVERYTHING)
        .expect("frame");
    assert!(b.ambient.iter().all(|&v| v == 0.25));
    let centre = 4 * (32 * 96 + 48);
    let (la, lb) = (
        srgb_to_linear(a.color[centre]),
        srgb_to_linear(b.color[centre]),
    );
    // 8-bit sRGB steps near 0.2 linear are below 0.5 %.
    assert!((la - 0.8).abs() < 0.01, "albedo × ambient: {la}");
    assert!((lb / la - 0.25).abs() < 0.01, "{lb} / {la}");
}

/// Past its budget of timestamps the profiler times no more scopes but still lists them
/// (without GPU time), however deeply nested: every scope begun inside the outer one is
/// recorded, the outer and the first inner ones are timed, and nothing panics.
#[test]
fn the_profiler_lists_every_scope_past_its_timestamp_budget() {
    use penumbra_render::profiler::{MAX_TIMESTAMPS, Profiler};
    let gpu = gpu();
    let p = Profiler::new(gpu);
    p.start_frame();
    let mut enc = gpu.device.create_command_encoder(&Default::default());
    let outer = p.begin(&mut enc, "outer");
    let n = MAX_TIMESTAMPS as usize + 44;
    let scopes: Vec<_> = (0..n).map(|i| p.begin(&mut enc, format!("s{i}"))).collect();
    for s in scopes.into_iter().rev() {
        p.end(&mut enc, s);
    }
    p.end(&mut enc, outer);
    p.resolve(&mut enc);
    gpu.queue.submit([enc.finish()]);
    let stages = p.read(gpu).expect("read");
    assert_eq!(stages.len(), n + 1);
    if gpu.timestamps {
        assert!(stages[0].gpu_ms.is_some(), "the outer scope keeps its end");
        assert!(stages[1].gpu_ms.is_some());
        assert!(stages[n].gpu_ms.is_none(), "past the budget: untimed");
        let timed = stages.iter().filter(|s| s.gpu_ms.is_some()).count();
        assert_eq!(
            timed,
            MAX_TIMESTAMPS as usize / 2,
            "every stamp used, in pairs"
        );
    }
}

/// A shadow technique and an AO technique in one frame (`--ao`, [`WithAo`]) give the lights'
/// layers the shadow technique gives alone and the ambient layer the AO technique gives alone,
/// value for value (neither writes the other's layers), and the lit image differs from the
/// shadow technique's alone where the AO darkens the ambient term (the room's corners).
#[test]
fn a_shadow_and_an_ao_technique_share_a_frame() {
    let gpu = gpu();
    let scene = penumbra_scene::load_scene("room").expect("room");
    let sg = SceneGpu::new(gpu, &scene);
    let mut renderer = Renderer::new(gpu);
    let view = View::of_scene(&scene, 320, 180);
    let build = |name: &str, renderer: &Renderer| {
        let info = find_technique(name).expect("registered");
        let params = info.params_from(&[]).expect("defaults");
        info.build(gpu, &renderer.layouts, &params).expect("build")
    };
    let frame = |t: &mut dyn Technique, renderer: &mut Renderer| {
        renderer
            .render(gpu, &sg, &view, t, &FrameRequest::EVERYTHING)
            .expect("frame")
    };
    for (shadow, ao) in [("pcf", "gtao"), ("shadow-volumes", "ao-object")] {
        let alone = frame(build(shadow, &renderer).as_mut(), &mut renderer);
        let ao_alone = frame(build(ao, &renderer).as_mut(), &mut renderer);
        let mut both = WithAo {
            shadow: build(shadow, &renderer),
            ao: build(ao, &renderer),
        };
        let together = frame(&mut both, &mut renderer);
        assert_eq!(together.visibility, alone.visibility, "{shadow}+{ao}");
        assert_eq!(together.ambient, ao_alone.ambient, "{shadow}+{ao}");
        let darker = together
            .color
            .iter()
            .zip(&alone.color)
            .filter(|(a, b)| a < b)
            .count();
        assert!(darker > 1000, "{shadow}+{ao}: {darker} channels darker");
    }
}
