//! The headless GPU context: adapter selection, device, and read-back helpers.

use std::sync::mpsc;

use crate::RenderError;

/// What the chosen adapter is, for `--verbose` and for every JSON output.
#[derive(Clone, Debug)]
pub struct AdapterSummary {
    /// "vulkan" or "gl".
    pub backend: String,
    pub name: String,
    pub driver: String,
    pub device_type: String,
}

pub struct Gpu {
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub summary: AdapterSummary,
    /// Depth-stencil format of the camera's depth buffer.
    pub depth_stencil_format: wgpu::TextureFormat,
    /// Timestamp queries are available (inside and between passes).
    pub timestamps: bool,
    /// `DEPTH_CLIP_CONTROL`: primitives can skip depth clipping (depth clamp), which shadow
    /// volumes need for vertices at infinity.
    pub unclipped_depth: bool,
    /// The first GPU validation error since the last [`Gpu::check`] (wgpu reports them
    /// asynchronously; by default it would panic).
    errors: std::sync::Arc<std::sync::Mutex<Option<String>>>,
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

impl Gpu {
    /// Picks an adapter: the backends named by `WGPU_BACKEND` (vulkan, gl) if set, otherwise
    /// Vulkan first and GL as the fallback. Among adapters of one backend, a real GPU is
    /// preferred over a CPU rasteriser.
    pub fn new() -> Result<Gpu, RenderError> {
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
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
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
        let info = adapter.get_info();
        let features = adapter.features();
        let want = wgpu::Features::DEPTH32FLOAT_STENCIL8
            | wgpu::Features::TIMESTAMP_QUERY
            | wgpu::Features::TIMESTAMP_QUERY_INSIDE_PASSES
            | wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS
            | wgpu::Features::DEPTH_CLIP_CONTROL;
        let required_features = features & want;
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
        Ok(Gpu {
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
            adapter,
            device,
            queue,
            depth_stencil_format,
            errors,
        })
    }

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

    pub fn shader(&self, label: &str, source: &str) -> wgpu::ShaderModule {
        self.device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            })
    }

    /// Maps a `MAP_READ` buffer (after the work writing it was submitted), copies it out and
    /// unmaps it again.
    pub fn read_buffer(&self, buffer: &wgpu::Buffer) -> Result<Vec<u8>, RenderError> {
        let slice = buffer.slice(..);
        let (tx, rx) = mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.wait()?;
        rx.recv()
            .map_err(|_| RenderError::Gpu("read-back callback never ran".into()))?
            .map_err(|e| RenderError::Gpu(format!("read-back failed: {e}")))?;
        let out = slice
            .get_mapped_range()
            .map_err(|e| RenderError::Gpu(format!("read-back mapping failed: {e}")))?
            .to_vec();
        buffer.unmap();
        Ok(out)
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

    /// Blocks until all submitted work is done.
    pub fn wait(&self) -> Result<(), RenderError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| RenderError::Gpu(format!("device poll failed: {e}")))?;
        self.check("GPU work")
    }
}

/// A pending copy of one texture layer to the CPU.
pub struct Readback {
    buffer: wgpu::Buffer,
    width: u32,
    height: u32,
    bytes_per_pixel: u32,
    padded_row: u32,
}

impl Readback {
    /// Records a copy of mip 0, `layer`, of a colour texture into a mappable buffer.
    /// Rows are padded to `COPY_BYTES_PER_ROW_ALIGNMENT` (256) in the buffer; [`Readback::finish`]
    /// strips the padding again.
    pub fn record(
        gpu: &Gpu,
        enc: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        layer: u32,
    ) -> Readback {
        let (width, height) = (texture.width(), texture.height());
        let bytes_per_pixel = texture
            .format()
            .block_copy_size(None)
            .expect("colour formats have a block size");
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row = (width * bytes_per_pixel).div_ceil(align) * align;
        let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: padded_row as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        enc.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d {
                    x: 0,
                    y: 0,
                    z: layer,
                },
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
        Readback {
            buffer,
            width,
            height,
            bytes_per_pixel,
            padded_row,
        }
    }

    /// Maps the buffer (after the copy was submitted) and returns tightly packed rows,
    /// row 0 at the top of the image.
    pub fn finish(self, gpu: &Gpu) -> Result<Vec<u8>, RenderError> {
        let data = gpu.read_buffer(&self.buffer)?;
        let row = (self.width * self.bytes_per_pixel) as usize;
        let mut out = Vec::with_capacity(row * self.height as usize);
        for y in 0..self.height as usize {
            let start = y * self.padded_row as usize;
            out.extend_from_slice(&data[start..start + row]);
        }
        Ok(out)
    }
}
