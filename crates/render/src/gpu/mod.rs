//! The headless GPU context: adapter selection and the device, a counting wrapper around the
//! device's resource creation (so a test can prove a steady-state frame allocates nothing),
//! and read-back.
//!
//! Buffers, textures and bind groups are created through [`Gpu`]'s own `create_*` methods,
//! never `device.create_*` directly (a source test holds every module to that).

mod readback;

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Once, mpsc};

use wgpu::util::DeviceExt;

pub use readback::Readback;

use crate::error::RenderError;

/// How many buffers, textures, bind groups, pipelines (render and compute) and shader modules
/// a [`Gpu`] has created so far (never decreases).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Created {
    /// Buffers created.
    pub buffers: u64,
    /// Textures created.
    pub textures: u64,
    /// Bind groups created.
    pub bind_groups: u64,
    /// Render and compute pipelines created.
    pub pipelines: u64,
    /// Shader modules created.
    pub shader_modules: u64,
}

impl Created {
    /// What was created between `before` and `self`.
    pub fn since(&self, before: &Created) -> Created {
        Created {
            buffers: self.buffers - before.buffers,
            textures: self.textures - before.textures,
            bind_groups: self.bind_groups - before.bind_groups,
            pipelines: self.pipelines - before.pipelines,
            shader_modules: self.shader_modules - before.shader_modules,
        }
    }
}

impl std::fmt::Display for Created {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} pipelines, {} shader modules, {} buffers, {} textures, {} bind groups",
            self.pipelines, self.shader_modules, self.buffers, self.textures, self.bind_groups
        )
    }
}

#[derive(Default)]
struct Counters {
    buffers: AtomicU64,
    textures: AtomicU64,
    bind_groups: AtomicU64,
    pipelines: AtomicU64,
    shader_modules: AtomicU64,
}

/// Mesa's implicit Vulkan layer `VK_LAYER_MESA_device_select` probes Wayland when
/// `libwayland-client0` is installed and prints `error: XDG_RUNTIME_DIR is invalid or not
/// set` twice on a headless machine; `NODEVICE_SELECT=1` before the first Vulkan instance
/// skips that layer. A headless tool has no use for it (adapters are chosen here).
fn skip_device_select_layer() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        if std::env::var_os("NODEVICE_SELECT").is_none() {
            // SAFETY: done once, before any wgpu instance exists, and penumbra's other threads
            // (rayon workers, the test harness) never write the environment.
            unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
        }
    });
}

/// What the chosen adapter is, for `--verbose` and for every JSON output.
#[derive(Clone, Debug)]
pub struct AdapterSummary {
    /// "vulkan" or "gl".
    pub backend: String,
    /// The adapter's name as the driver reports it (a GPU's product name; `llvmpipe …` for
    /// Mesa's CPU rasteriser).
    pub name: String,
    /// The driver's name and version information, joined.
    pub driver: String,
    /// wgpu's `DeviceType` as written by `Debug`: "DiscreteGpu", "Cpu", ….
    pub device_type: String,
}

/// The GPU context every part of penumbra works through: wgpu's instance, adapter, device and
/// queue, what the device can do, the first validation error since the last check, and
/// counters of what was created through it ([`Gpu::created`]).
pub struct Gpu {
    /// The instance the adapter came from (a window's surface is made from it).
    pub instance: wgpu::Instance,
    /// The adapter the device was opened on.
    pub adapter: wgpu::Adapter,
    /// The device; create resources through [`Gpu`]'s own `create_*` methods, which count them.
    pub device: wgpu::Device,
    /// The device's queue: every upload and submission goes to it.
    pub queue: wgpu::Queue,
    /// The adapter in words, for logs and JSON outputs.
    pub summary: AdapterSummary,
    /// Depth-stencil format of the camera's depth buffer.
    pub depth_stencil_format: wgpu::TextureFormat,
    /// Timestamp queries are available (inside and between passes).
    pub timestamps: bool,
    /// `DEPTH_CLIP_CONTROL`: primitives can skip depth clipping (depth clamp), which shadow
    /// volumes need for vertices at infinity.
    pub unclipped_depth: bool,
    /// `Rgba16Float` (the visibility layers' format) can be a write-only storage texture:
    /// compute shaders can write visibility.
    pub storage_visibility: bool,
    /// The first GPU validation error since the last [`Gpu::check`] (wgpu reports them
    /// asynchronously; by default it would panic).
    errors: std::sync::Arc<std::sync::Mutex<Option<String>>>,
    counters: Counters,
}

/// Help printed when no adapter could be found.
pub const NO_ADAPTER_HELP: &str = "no GPU adapter found: install a software Vulkan driver \
     (Debian/Ubuntu: `apt-get install mesa-vulkan-drivers`), or make OpenGL via EGL available \
     (`apt-get install libegl1 libgl1-mesa-dri`) and run with WGPU_BACKEND=gl";

fn backend_name(b: wgpu::Backend) -> String {
    match b {
        wgpu::Backend::Vulkan => "vulkan".into(),
        wgpu::Backend::Gl => "gl".into(),
        other => format!("{other:?}").to_lowercase(),
    }
}

/// The adapter: the backends named by `WGPU_BACKEND` (vulkan, gl) if set, otherwise Vulkan
/// first and GL as the fallback; among adapters of one backend, a real GPU before a CPU
/// rasteriser. The error says which package to install when there is none.
fn choose_adapter(
    display: Option<Box<dyn wgpu::wgt::WgpuHasDisplayHandle>>,
) -> Result<(wgpu::Instance, wgpu::Adapter), RenderError> {
    let allowed = match std::env::var("WGPU_BACKEND") {
        Ok(s) if !s.trim().is_empty() => {
            let b = wgpu::Backends::from_comma_list(&s);
            if !b.intersects(wgpu::Backends::VULKAN | wgpu::Backends::GL) {
                return Err(RenderError::Gpu(format!(
                    "WGPU_BACKEND=\"{s}\": supported backends are vulkan and gl"
                )));
            }
            b & (wgpu::Backends::VULKAN | wgpu::Backends::GL)
        }
        _ => wgpu::Backends::VULKAN | wgpu::Backends::GL,
    };
    skip_device_select_layer();
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    // A window's display connection (the viewer): GL needs it to present through EGL.
    desc.display = display;
    desc.backends = allowed;
    desc.flags = wgpu::InstanceFlags::empty();
    let instance = wgpu::Instance::new(desc);
    let adapters = pollster::block_on(instance.enumerate_adapters(allowed));
    let rank = |a: &wgpu::Adapter| {
        let i = a.get_info();
        let backend = match i.backend {
            wgpu::Backend::Vulkan => 0,
            _ => 1,
        };
        let kind = match i.device_type {
            wgpu::DeviceType::DiscreteGpu => 0,
            wgpu::DeviceType::IntegratedGpu => 1,
            wgpu::DeviceType::VirtualGpu => 2,
            wgpu::DeviceType::Cpu => 3,
            wgpu::DeviceType::Other => 4,
        };
        (backend, kind)
    };
    let adapter = adapters
        .into_iter()
        .min_by_key(rank)
        .ok_or_else(|| RenderError::Gpu(NO_ADAPTER_HELP.into()))?;
    Ok((instance, adapter))
}

impl Gpu {
    /// Opens the device of the chosen adapter (see `choose_adapter`) with the features
    /// penumbra uses where the adapter has them.
    pub fn new() -> Result<Gpu, RenderError> {
        Gpu::open(None)
    }

    /// [`Gpu::new`] on an instance connected to a window system's display (a window's surface
    /// is made from [`Gpu::instance`]).
    pub fn with_display(
        display: Box<dyn wgpu::wgt::WgpuHasDisplayHandle>,
    ) -> Result<Gpu, RenderError> {
        Gpu::open(Some(display))
    }

    fn open(display: Option<Box<dyn wgpu::wgt::WgpuHasDisplayHandle>>) -> Result<Gpu, RenderError> {
        let (instance, adapter) = choose_adapter(display)?;
        let info = adapter.get_info();
        let features = adapter.features();
        let want = wgpu::Features::DEPTH32FLOAT_STENCIL8
            | wgpu::Features::TIMESTAMP_QUERY
            | wgpu::Features::TIMESTAMP_QUERY_INSIDE_PASSES
            | wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS
            | wgpu::Features::DEPTH_CLIP_CONTROL;
        // The G-buffer records the triangle drawn at each pixel (the truth's geometric ray
        // origins and the techniques' facet normals need it): required, not wanted.
        if !features.contains(wgpu::Features::PRIMITIVE_INDEX) {
            return Err(RenderError::Gpu(format!(
                "adapter {} ({}) lacks wgpu's PRIMITIVE_INDEX feature (the fragment shader's primitive index), which penumbra's G-buffer needs",
                info.name,
                backend_name(info.backend)
            )));
        }
        let required_features = (features & want) | wgpu::Features::PRIMITIVE_INDEX;
        let limits = adapter.limits();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("penumbra"),
            required_features,
            required_limits: limits,
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| RenderError::Gpu(format!("cannot open device on {}: {e}", info.name)))?;
        Gpu::from_device(instance, adapter, device, queue)
    }

    /// A context over a device you opened yourself (your engine's): penumbra creates its
    /// resources on `device` and submits to `queue`, and reads the features it can use from
    /// what `device` was opened with. The device must have `PRIMITIVE_INDEX` (the G-buffer
    /// records the triangle drawn at each pixel); `DEPTH32FLOAT_STENCIL8`, the timestamp
    /// queries and `DEPTH_CLIP_CONTROL` are used where present. Installs an uncaptured-error
    /// handler on `device` (see [`Gpu::check`]).
    pub fn from_device(
        instance: wgpu::Instance,
        adapter: wgpu::Adapter,
        device: wgpu::Device,
        queue: wgpu::Queue,
    ) -> Result<Gpu, RenderError> {
        let info = adapter.get_info();
        let required_features = device.features();
        if !required_features.contains(wgpu::Features::PRIMITIVE_INDEX) {
            return Err(RenderError::Gpu(format!(
                "the device given to Gpu::from_device ({}, {}) was opened without wgpu's PRIMITIVE_INDEX feature, which penumbra's G-buffer needs",
                info.name,
                backend_name(info.backend)
            )));
        }
        let errors = std::sync::Arc::new(std::sync::Mutex::new(None::<String>));
        let sink = errors.clone();
        device.on_uncaptured_error(std::sync::Arc::new(move |e: wgpu::Error| {
            if let Ok(mut slot) = sink.lock()
                && slot.is_none()
            {
                *slot = Some(
                    e.to_string()
                        .split_whitespace()
                        .collect::<Vec<_>>()
                        .join(" "),
                );
            }
        }));
        let depth_stencil_format =
            if required_features.contains(wgpu::Features::DEPTH32FLOAT_STENCIL8) {
                wgpu::TextureFormat::Depth32FloatStencil8
            } else {
                wgpu::TextureFormat::Depth24PlusStencil8
            };
        let storage_visibility = adapter
            .get_texture_format_features(wgpu::TextureFormat::Rgba16Float)
            .allowed_usages
            .contains(wgpu::TextureUsages::STORAGE_BINDING);
        Ok(Gpu {
            storage_visibility,
            counters: Counters::default(),
            summary: AdapterSummary {
                backend: backend_name(info.backend),
                name: info.name.clone(),
                driver: format!("{} {}", info.driver, info.driver_info)
                    .trim()
                    .to_string(),
                device_type: format!("{:?}", info.device_type),
            },
            unclipped_depth: required_features.contains(wgpu::Features::DEPTH_CLIP_CONTROL),
            timestamps: required_features.contains(
                wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS,
            ),
            instance,
            adapter,
            device,
            queue,
            depth_stencil_format,
            errors,
        })
    }

    /// A buffer (counted).
    pub fn create_buffer(&self, desc: &wgpu::BufferDescriptor) -> wgpu::Buffer {
        self.counters.buffers.fetch_add(1, Ordering::Relaxed);
        self.device.create_buffer(desc)
    }

    /// A buffer holding `contents` from the start.
    pub fn create_buffer_init(
        &self,
        label: &str,
        contents: &[u8],
        usage: wgpu::BufferUsages,
    ) -> wgpu::Buffer {
        self.counters.buffers.fetch_add(1, Ordering::Relaxed);
        self.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
    }

    /// A texture (counted).
    pub fn create_texture(&self, desc: &wgpu::TextureDescriptor) -> wgpu::Texture {
        self.counters.textures.fetch_add(1, Ordering::Relaxed);
        self.device.create_texture(desc)
    }

    /// A bind group (counted); [`Gpu::bind_group`] is the short form.
    pub fn create_bind_group(&self, desc: &wgpu::BindGroupDescriptor) -> wgpu::BindGroup {
        self.counters.bind_groups.fetch_add(1, Ordering::Relaxed);
        self.device.create_bind_group(desc)
    }

    /// A bind group of `resources` at bindings 0, 1, 2, … of `layout`.
    pub fn bind_group(
        &self,
        label: &str,
        layout: &wgpu::BindGroupLayout,
        resources: &[wgpu::BindingResource],
    ) -> wgpu::BindGroup {
        let entries: Vec<wgpu::BindGroupEntry> = resources
            .iter()
            .enumerate()
            .map(|(i, r)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: r.clone(),
            })
            .collect();
        self.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout,
            entries: &entries,
        })
    }

    /// A render pipeline (counted).
    pub fn create_render_pipeline(
        &self,
        desc: &wgpu::RenderPipelineDescriptor,
    ) -> wgpu::RenderPipeline {
        self.counters.pipelines.fetch_add(1, Ordering::Relaxed);
        self.device.create_render_pipeline(desc)
    }

    /// A compute pipeline (counted).
    pub fn create_compute_pipeline(
        &self,
        desc: &wgpu::ComputePipelineDescriptor,
    ) -> wgpu::ComputePipeline {
        self.counters.pipelines.fetch_add(1, Ordering::Relaxed);
        self.device.create_compute_pipeline(desc)
    }

    /// Everything created so far through this context.
    pub fn created(&self) -> Created {
        Created {
            buffers: self.counters.buffers.load(Ordering::Relaxed),
            textures: self.counters.textures.load(Ordering::Relaxed),
            bind_groups: self.counters.bind_groups.load(Ordering::Relaxed),
            pipelines: self.counters.pipelines.load(Ordering::Relaxed),
            shader_modules: self.counters.shader_modules.load(Ordering::Relaxed),
        }
    }

    /// The stride of uniform slots addressed by dynamic offsets: `size` rounded up to the
    /// device's `min_uniform_buffer_offset_alignment`.
    pub fn uniform_stride(&self, size: usize) -> u64 {
        let align = self.device.limits().min_uniform_buffer_offset_alignment as u64;
        (size as u64).div_ceil(align).max(1) * align
    }

    /// The largest width or height of a 2-D texture the device allows, texels.
    pub fn max_texture_size(&self) -> u32 {
        self.device.limits().max_texture_dimension_2d
    }

    /// Checks a requested 2-D texture size against the device's limit; the error names it.
    pub fn check_texture_size(&self, what: &str, w: u32, h: u32) -> Result<(), RenderError> {
        let max = self.max_texture_size();
        if w == 0 || h == 0 {
            return Err(RenderError::Input(format!(
                "{what}: size {w}x{h} must be at least 1x1"
            )));
        }
        if w > max || h > max {
            return Err(RenderError::Input(format!(
                "{what}: size {w}x{h} exceeds the device limit max_texture_dimension_2d = {max} ({})",
                self.summary.name
            )));
        }
        Ok(())
    }

    /// A WGSL module (counted).
    pub fn shader(&self, label: &str, source: &str) -> wgpu::ShaderModule {
        self.counters.shader_modules.fetch_add(1, Ordering::Relaxed);
        self.device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            })
    }

    /// Maps a `MAP_READ` buffer (after the work writing it was submitted), copies it out and
    /// unmaps it again.
    pub fn read_buffer(&self, buffer: &wgpu::Buffer) -> Result<Vec<u8>, RenderError> {
        let mut out = Vec::new();
        self.map_read_all(&[buffer], |_, bytes| out = bytes.to_vec())?;
        Ok(out)
    }

    /// Maps every buffer (after the work writing them was submitted) with one wait, hands
    /// each mapped range to `f` with its index, and unmaps them: no copy the caller does not
    /// make itself.
    pub fn map_read_all(
        &self,
        buffers: &[&wgpu::Buffer],
        f: impl FnMut(usize, &[u8]),
    ) -> Result<(), RenderError> {
        self.map_read_after(None, buffers, f)
    }

    /// [`Gpu::map_read_all`] waiting only for submission `after` (None: the latest), so that
    /// work submitted since goes on while the caller reads.
    pub fn map_read_after(
        &self,
        after: Option<&wgpu::SubmissionIndex>,
        buffers: &[&wgpu::Buffer],
        mut f: impl FnMut(usize, &[u8]),
    ) -> Result<(), RenderError> {
        let (tx, rx) = mpsc::channel();
        for b in buffers {
            let tx = tx.clone();
            b.slice(..).map_async(wgpu::MapMode::Read, move |r| {
                let _ = tx.send(r);
            });
        }
        drop(tx);
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: after.cloned(),
                timeout: None,
            })
            .map_err(|e| RenderError::Gpu(format!("device poll failed: {e}")))?;
        self.check("GPU work")?;
        for _ in buffers {
            rx.recv()
                .map_err(|_| RenderError::Gpu("read-back callback never ran".into()))?
                .map_err(|e| RenderError::Gpu(format!("read-back failed: {e}")))?;
        }
        for (i, b) in buffers.iter().enumerate() {
            {
                let view = b
                    .slice(..)
                    .get_mapped_range()
                    .map_err(|e| RenderError::Gpu(format!("read-back mapping failed: {e}")))?;
                f(i, &view);
            }
            b.unmap();
        }
        Ok(())
    }

    /// Fails with the first GPU error reported since the last check (a shader the driver
    /// refused, a limit exceeded), naming the adapter.
    pub fn check(&self, what: &str) -> Result<(), RenderError> {
        let taken = self.errors.lock().ok().and_then(|mut e| e.take());
        match taken {
            Some(e) => Err(RenderError::Gpu(format!(
                "{what} on {} ({}): {e}",
                self.summary.name, self.summary.backend
            ))),
            None => Ok(()),
        }
    }

    /// Blocks until the work of one submission (and all before it) is done.
    pub fn wait_for(&self, submission: &wgpu::SubmissionIndex) -> Result<(), RenderError> {
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(submission.clone()),
                timeout: None,
            })
            .map(|_| ())
            .map_err(|e| RenderError::Gpu(format!("device poll failed: {e}")))?;
        self.check("GPU work")
    }

    /// Blocks until all submitted work is done.
    pub fn wait(&self) -> Result<(), RenderError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| RenderError::Gpu(format!("device poll failed: {e}")))?;
        self.check("GPU work")
    }
}
