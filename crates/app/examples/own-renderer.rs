//! A plain winit + wgpu program with its own mesh, pipelines and render loop that takes its
//! shadows from a penumbra technique: its depth pre-pass is handed to penumbra
//! (`Renderer::use_depth`), which runs the technique inside the frame and leaves one
//! visibility layer per light for the program's own shading pass to sample. The device is the
//! program's (`Gpu::from_device`); the shadow casters are the program's mesh, given to
//! penumbra as a `Scene` built in code (no scene loader).
//!
//! ```sh
//! cargo run --release --example own-renderer -- --technique pcf
//! xvfb-run cargo run --release --example own-renderer -- --frames 3 --screenshot shot.png
//! ```

use std::sync::Arc;

use anyhow::{Context, Result, anyhow};
use clap::Parser;
use glam::{Mat4, Vec3};
use penumbra::render::renderer::DepthSource;
use penumbra::render::{FrameRequest, Gpu, Renderer, SceneGpu, Technique, View, find_technique};
use penumbra::scene::mesh::Mesh;
use penumbra::scene::{AmbientOcclusion, Camera, Light, LightKind, Object, Scene};
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::window::{Window, WindowId};

#[derive(Parser, Clone)]
struct Args {
    /// The penumbra technique that makes the shadows.
    #[arg(long, default_value = "shadow-map")]
    technique: String,
    /// Frames to draw, then exit (0: until the window closes).
    #[arg(long, default_value_t = 0)]
    frames: u32,
    /// Write the last frame to this PNG.
    #[arg(long)]
    screenshot: Option<std::path::PathBuf>,
}

const W: u32 = 640;
const H: u32 = 360;
const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The program's own shader: a depth pre-pass, and Lambert shading times penumbra's layer 0
/// plus an ambient term times its ambient layer (layer 1).
const SHADER: &str = r#"
struct U { view_proj: mat4x4<f32>, light: vec4<f32> };
@group(0) @binding(0) var<uniform> u: U;
@group(0) @binding(1) var shadows: texture_2d_array<f32>;
struct V { @builtin(position) clip: vec4<f32>, @location(0) p: vec3<f32>, @location(1) n: vec3<f32> };
@vertex fn vs(@location(0) p: vec3<f32>, @location(1) n: vec3<f32>) -> V {
    return V(u.view_proj * vec4<f32>(p, 1.0), p, n);
}
@fragment fn fs(v: V) -> @location(0) vec4<f32> {
    let vis = textureLoad(shadows, vec2<i32>(v.clip.xy), 0, 0).x;
    // Layer 1 (after the one light's): the ambient layer, 1 unless the technique is an AO one.
    let ao = textureLoad(shadows, vec2<i32>(v.clip.xy), 1, 0).x;
    let l = normalize(u.light.xyz - v.p);
    let c = vec3<f32>(0.8, 0.75, 0.7) * (0.25 * ao + 0.75 * max(dot(normalize(v.n), l), 0.0) * vis);
    return vec4<f32>(pow(c, vec3<f32>(1.0 / 2.2)), 1.0);
}
"#;

/// The program's mesh: a ground, a box and a ball, as its own vertex arrays.
fn meshes() -> Vec<(Mesh, Mat4)> {
    vec![
        (Mesh::plane(8.0, 8.0, 1), Mat4::IDENTITY),
        (
            Mesh::cuboid(Vec3::ONE, 1),
            Mat4::from_translation(Vec3::new(-0.8, 0.5, 0.0)),
        ),
        (
            Mesh::sphere(0.6, 32, 16),
            Mat4::from_translation(Vec3::new(0.9, 1.0, 0.3)),
        ),
    ]
}

struct App {
    args: Args,
    state: Option<State>,
    drawn: u32,
    error: Option<anyhow::Error>,
}

struct State {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: Gpu,
    depth: wgpu::Texture,
    vertices: wgpu::Buffer,
    count: u32,
    depth_pass: wgpu::RenderPipeline,
    shade: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
    penumbra: Renderer,
    scene: SceneGpu,
    view: View,
    technique: Box<dyn Technique>,
    /// A stand-in for the layers during the depth pre-pass (which reads none): the program's
    /// bind group needs a texture there, and penumbra's layers do not exist before its first
    /// frame. Made once.
    no_layers: wgpu::TextureView,
}

fn init(window: Arc<Window>, args: &Args) -> Result<State> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle());
    let surface = instance.create_surface(window.clone())?;
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        compatible_surface: Some(&surface),
        ..Default::default()
    }))?;
    // penumbra's G-buffer needs the primitive index; shadow volumes want unclipped depth and
    // the profiler timestamps, where the adapter has them. The rest is the program's choice.
    let wanted = wgpu::Features::DEPTH_CLIP_CONTROL
        | wgpu::Features::DEPTH32FLOAT_STENCIL8
        | wgpu::Features::TIMESTAMP_QUERY
        | wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS;
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        required_features: wgpu::Features::PRIMITIVE_INDEX | (adapter.features() & wanted),
        required_limits: adapter.limits(),
        ..Default::default()
    }))?;
    let gpu = Gpu::from_device(instance, adapter.clone(), device.clone(), queue)?;
    let caps = surface.get_capabilities(&adapter);
    let format = caps.formats[0].remove_srgb_suffix();
    let config = wgpu::SurfaceConfiguration {
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | (caps.usages & wgpu::TextureUsages::COPY_SRC),
        ..surface
            .get_default_config(&adapter, W, H)
            .context("no surface configuration")?
    };
    let config = wgpu::SurfaceConfiguration {
        format,
        view_formats: vec![],
        ..config
    };
    surface.configure(&device, &config);
    let depth = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("my depth"),
        size: wgpu::Extent3d {
            width: W,
            height: H,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: DEPTH,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });
    // The program's vertex buffer: position and normal, triangle lists, world space.
    let mut data: Vec<[f32; 6]> = Vec::new();
    let mut objects = Vec::new();
    for (i, (mesh, m)) in meshes().into_iter().enumerate() {
        for &k in &mesh.indices {
            let (p, n) = (
                m.transform_point3(mesh.positions[k as usize]),
                mesh.normals[k as usize],
            );
            data.push([p.x, p.y, p.z, n.x, n.y, n.z]);
        }
        objects.push(Object {
            name: format!("part {i}"),
            mesh: Arc::new(mesh),
            transform: m,
            color: Vec3::ONE,
        });
    }
    let vertices = wgpu::util::DeviceExt::create_buffer_init(
        &device,
        &wgpu::util::BufferInitDescriptor {
            label: Some("my vertices"),
            contents: bytemuck::cast_slice(&data),
            usage: wgpu::BufferUsages::VERTEX,
        },
    );
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("mine"),
        source: wgpu::ShaderSource::Wgsl(SHADER.into()),
    });
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("mine"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2Array,
                    multisampled: false,
                },
                count: None,
            },
        ],
    });
    let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("mine"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline = |fragment: Option<wgpu::FragmentState>, compare| {
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("mine"),
            layout: Some(&pl),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: 24,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
                })],
            },
            primitive: Default::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH,
                depth_write_enabled: Some(compare == wgpu::CompareFunction::Less),
                depth_compare: Some(compare),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment,
            multiview_mask: None,
            cache: None,
        })
    };
    let depth_pass = pipeline(None, wgpu::CompareFunction::Less);
    let targets = [Some(wgpu::ColorTargetState::from(config.format))];
    let shade = pipeline(
        Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs"),
            compilation_options: Default::default(),
            targets: &targets,
        }),
        wgpu::CompareFunction::Equal,
    );
    let uniform = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("mine"),
        size: 80,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    // The same mesh and light for penumbra, built in code.
    let light = Light {
        kind: LightKind::Point,
        position_ws: Vec3::new(2.0, 5.0, 2.5),
        direction_ws: Vec3::NEG_Y,
        radius: 0.15,
        angular_radius_deg: 0.0,
        cone_angle_deg: 0.0,
        intensity: 1.0,
        color: Vec3::ONE,
    };
    let camera = Camera {
        position_ws: Vec3::new(0.0, 3.0, 6.5),
        target_ws: Vec3::new(0.0, 0.5, 0.0),
        up_ws: Vec3::Y,
        fov_y_deg: 45.0,
        near: Some(0.1),
        far: Some(50.0),
    };
    let scene = Scene {
        name: "own".into(),
        objects,
        lights: vec![light.clone()],
        camera: camera.clone(),
        ambient: 0.1,
        ambient_occlusion: AmbientOcclusion::default(),
    };
    let info = find_technique(&args.technique)?;
    let mut penumbra = Renderer::new(&gpu);
    let technique = info.build(&gpu, &penumbra.layouts, &info.params_from(&[])?)?;
    let view_proj =
        Mat4::perspective_rh(45f32.to_radians(), W as f32 / H as f32, 0.1, 50.0) * camera.view();
    let depth_view = depth.create_view(&Default::default());
    penumbra.use_depth(
        &gpu,
        &DepthSource {
            depth: &depth_view,
            inv_view_proj: view_proj.inverse(),
            reversed_z: false,
        },
    );
    let mut u = view_proj.to_cols_array().to_vec();
    u.extend([
        light.position_ws.x,
        light.position_ws.y,
        light.position_ws.z,
        1.0,
    ]);
    gpu.queue
        .write_buffer(&uniform, 0, bytemuck::cast_slice(&u));
    Ok(State {
        window,
        surface,
        config,
        depth,
        vertices,
        count: data.len() as u32,
        depth_pass,
        shade,
        layout,
        uniform,
        scene: SceneGpu::new(&gpu, &scene),
        view: View::new(camera, W, H),
        penumbra,
        technique,
        no_layers: no_layers(&device),
        gpu,
    })
}

/// A 1 × 1, two-layer texture array in the layers' format.
fn no_layers(device: &wgpu::Device) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("no layers yet"),
            size: wgpu::Extent3d {
                width: 1,
                height: 1,
                depth_or_array_layers: 2,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba16Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        })
        .create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        })
}

impl State {
    /// One frame: the program's depth pre-pass, penumbra's technique inside it, the
    /// program's shading pass sampling the visibility; the image read back when `shot`.
    fn frame(&mut self, shot: Option<&std::path::Path>) -> Result<()> {
        let device = &self.gpu.device;
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(device, &self.config);
                return Ok(());
            }
            other => return Err(anyhow!("no surface texture: {other:?}")),
        };
        let target = frame.texture.create_view(&Default::default());
        let depth_view = self.depth.create_view(&Default::default());
        let bg0 = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&self.no_layers),
                },
            ],
        });
        let mut enc = device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                ..Default::default()
            });
            pass.set_pipeline(&self.depth_pass);
            pass.set_bind_group(0, &bg0, &[]);
            pass.set_vertex_buffer(0, self.vertices.slice(..));
            pass.draw(0..self.count, 0..1);
        }
        self.gpu.queue.submit([enc.finish()]);
        // penumbra's technique in the program's frame: its depth in, visibility out.
        self.penumbra.render(
            &self.gpu,
            &self.scene,
            &self.view,
            self.technique.as_mut(),
            &FrameRequest::REALTIME,
        )?;
        let (_, layers) = self
            .penumbra
            .frame_textures()
            .ok_or_else(|| anyhow!("no frame"))?;
        let layers = layers.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        let bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("mine"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&layers),
                },
            ],
        });
        let mut enc = device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                ..Default::default()
            });
            pass.set_pipeline(&self.shade);
            pass.set_bind_group(0, &bg, &[]);
            pass.set_vertex_buffer(0, self.vertices.slice(..));
            pass.draw(0..self.count, 0..1);
        }
        let readback = shot.map(|_| {
            let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("screenshot"),
                size: (W * 4 * H) as u64,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            });
            enc.copy_texture_to_buffer(
                frame.texture.as_image_copy(),
                wgpu::TexelCopyBufferInfo {
                    buffer: &buffer,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(W * 4),
                        rows_per_image: Some(H),
                    },
                },
                wgpu::Extent3d {
                    width: W,
                    height: H,
                    depth_or_array_layers: 1,
                },
            );
            buffer
        });
        self.gpu.queue.submit([enc.finish()]);
        if let (Some(path), Some(buffer)) = (shot, readback) {
            let slice = buffer.slice(..);
            slice.map_async(wgpu::MapMode::Read, |_| {});
            device.poll(wgpu::PollType::wait_indefinitely())?;
            let mut rgba = slice.get_mapped_range()?.to_vec();
            if matches!(self.config.format, wgpu::TextureFormat::Bgra8Unorm) {
                rgba.chunks_exact_mut(4).for_each(|p| p.swap(0, 2));
            }
            image::save_buffer(path, &rgba, W, H, image::ColorType::Rgba8)?;
            println!("wrote {}", path.display());
        }
        self.window.pre_present_notify();
        self.gpu.queue.present(frame);
        Ok(())
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.state.is_some() {
            return;
        }
        let attrs = Window::default_attributes()
            .with_title("own renderer, penumbra's shadows")
            .with_inner_size(winit::dpi::PhysicalSize::new(W, H))
            .with_resizable(false);
        let result = event_loop
            .create_window(attrs)
            .map_err(anyhow::Error::from)
            .and_then(|w| init(Arc::new(w), &self.args));
        match result {
            Ok(s) => {
                s.window.request_redraw();
                self.state = Some(s);
            }
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::RedrawRequested => {
                let Some(s) = &mut self.state else { return };
                self.drawn += 1;
                let last = self.args.frames > 0 && self.drawn >= self.args.frames;
                let shot = self.args.screenshot.as_deref().filter(|_| last);
                if let Err(e) = s.frame(shot) {
                    self.error = Some(e);
                    event_loop.exit();
                    return;
                }
                if last {
                    event_loop.exit();
                } else {
                    s.window.request_redraw();
                }
            }
            _ => {}
        }
    }
}

fn main() -> Result<()> {
    let args = Args::parse();
    let event_loop = EventLoop::new().context("no window system (run it under xvfb-run)")?;
    let mut app = App {
        args,
        state: None,
        drawn: 0,
        error: None,
    };
    event_loop.run_app(&mut app)?;
    match app.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}
