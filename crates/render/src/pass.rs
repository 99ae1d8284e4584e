//! Pass and pipeline helpers every part of the renderer uses: render passes of the shapes
//! penumbra draws (colour only, colour against the camera's depth-stencil, depth only), one
//! pipeline description for all of its pipelines, bind-group layout entries that carry real
//! `min_binding_size`s, and a uniform ring addressed by dynamic offsets.

use bytemuck::Pod;

use crate::gpu::Gpu;

/// An attachment's operations: `load` at the start, stored at the end.
pub(crate) fn keep<V>(load: wgpu::LoadOp<V>) -> wgpu::Operations<V> {
    wgpu::Operations {
        load,
        store: wgpu::StoreOp::Store,
    }
}

/// One colour attachment, cleared to `clear` or loaded as it is.
pub fn colour_attachment(
    view: &wgpu::TextureView,
    clear: Option<wgpu::Color>,
) -> Option<wgpu::RenderPassColorAttachment<'_>> {
    Some(wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: keep(clear.map_or(wgpu::LoadOp::Load, wgpu::LoadOp::Clear)),
    })
}

/// A render pass over colour targets and an optional depth(-stencil) attachment.
pub fn render_pass<'e>(
    enc: &'e mut wgpu::CommandEncoder,
    label: &str,
    colour: &[Option<wgpu::RenderPassColorAttachment>],
    depth_stencil: Option<wgpu::RenderPassDepthStencilAttachment>,
) -> wgpu::RenderPass<'e> {
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: colour,
        depth_stencil_attachment: depth_stencil,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// A render pass over one colour target without depth: cleared to `clear`, or loaded.
pub fn colour_pass<'e>(
    enc: &'e mut wgpu::CommandEncoder,
    label: &str,
    view: &wgpu::TextureView,
    clear: Option<wgpu::Color>,
) -> wgpu::RenderPass<'e> {
    render_pass(enc, label, &[colour_attachment(view, clear)], None)
}

/// A render pass writing one colour target (loaded) against the camera's depth-stencil buffer:
/// the scene's depth kept, the stencil cleared to `stencil_clear`. The stencil techniques'
/// passes (one per light, or per light and receiver).
pub fn stencil_pass<'e>(
    enc: &'e mut wgpu::CommandEncoder,
    label: &str,
    color: &wgpu::TextureView,
    depth_stencil: &wgpu::TextureView,
    stencil_clear: u32,
) -> wgpu::RenderPass<'e> {
    render_pass(
        enc,
        label,
        &[colour_attachment(color, None)],
        Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth_stencil,
            depth_ops: Some(keep(wgpu::LoadOp::Load)),
            stencil_ops: Some(keep(wgpu::LoadOp::Clear(stencil_clear))),
        }),
    )
}

/// A depth pass: `depth` cleared to 1 (far), optional colour targets beside it.
pub fn depth_pass<'e>(
    enc: &'e mut wgpu::CommandEncoder,
    label: &str,
    depth: &wgpu::TextureView,
    colour: &[Option<wgpu::RenderPassColorAttachment>],
) -> wgpu::RenderPass<'e> {
    render_pass(
        enc,
        label,
        colour,
        Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(keep(wgpu::LoadOp::Clear(1.0))),
            stencil_ops: None,
        }),
    )
}

/// The shape of every render pipeline here: one module, a vertex entry point, an optional
/// fragment entry point (depth-only passes have none) writing any number of colour targets.
pub struct PipelineDesc<'a> {
    /// The pipeline's debug label.
    pub label: &'a str,
    /// Its bind-group layouts ([`pipeline_layout`]).
    pub layout: &'a wgpu::PipelineLayout,
    /// The WGSL module holding both entry points.
    pub module: &'a wgpu::ShaderModule,
    /// The vertex entry point's name (`vs_scene`, `vs_fullscreen`, …).
    pub vertex: &'a str,
    /// The vertex buffers' layouts, by slot (`scene_gpu::VERTEX_LAYOUT` for the scene's).
    pub buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    /// Topology, winding and culling.
    pub primitive: wgpu::PrimitiveState,
    /// Depth and stencil testing and writing; None: no depth-stencil attachment.
    pub depth_stencil: Option<wgpu::DepthStencilState>,
    /// The fragment entry point's name; None: a depth-only pipeline.
    pub fragment: Option<&'a str>,
    /// The colour targets the fragment stage writes, by location.
    pub targets: &'a [Option<wgpu::ColorTargetState>],
}

impl<'a> PipelineDesc<'a> {
    /// A full-screen pass: the module's `vs_fullscreen` triangle, no vertex buffers, no depth,
    /// its `fragment` writing `targets`.
    pub fn fullscreen(
        label: &'a str,
        layout: &'a wgpu::PipelineLayout,
        module: &'a wgpu::ShaderModule,
        fragment: &'a str,
        targets: &'a [Option<wgpu::ColorTargetState>],
    ) -> PipelineDesc<'a> {
        PipelineDesc {
            label,
            layout,
            module,
            vertex: "vs_fullscreen",
            buffers: &[],
            primitive: Default::default(),
            depth_stencil: None,
            fragment: Some(fragment),
            targets,
        }
    }

    /// The render pipeline (created through `gpu`, counted); no multisampling.
    pub fn build(&self, gpu: &Gpu) -> wgpu::RenderPipeline {
        gpu.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(self.label),
            layout: Some(self.layout),
            vertex: wgpu::VertexState {
                module: self.module,
                entry_point: Some(self.vertex),
                compilation_options: Default::default(),
                buffers: self.buffers,
            },
            primitive: self.primitive,
            depth_stencil: self.depth_stencil.clone(),
            multisample: Default::default(),
            fragment: self.fragment.map(|entry| wgpu::FragmentState {
                module: self.module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                targets: self.targets,
            }),
            multiview_mask: None,
            cache: None,
        })
    }
}

/// A target a later pass reads: `layers` layers of `size`, rendered to and sampled (the
/// visibility before a blur, counts before their resolve, an overdraw heat map).
pub fn read_back_target(
    gpu: &Gpu,
    label: &str,
    size: (u32, u32),
    layers: u32,
    format: wgpu::TextureFormat,
) -> wgpu::Texture {
    gpu.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: layers,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    })
}

/// One colour target without blending.
pub fn target(format: wgpu::TextureFormat) -> Option<wgpu::ColorTargetState> {
    Some(wgpu::ColorTargetState {
        format,
        blend: None,
        write_mask: wgpu::ColorWrites::ALL,
    })
}

/// A pipeline layout of these bind-group layouts (None: a group the pipeline does not use).
pub fn pipeline_layout(
    gpu: &Gpu,
    label: &str,
    groups: &[Option<&wgpu::BindGroupLayout>],
) -> wgpu::PipelineLayout {
    gpu.device
        .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: groups,
            immediate_size: 0,
        })
}

/// A bind-group layout of `entries`.
pub fn bind_group_layout(
    gpu: &Gpu,
    label: &str,
    entries: &[wgpu::BindGroupLayoutEntry],
) -> wgpu::BindGroupLayout {
    gpu.device
        .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(label),
            entries,
        })
}

/// A compute pipeline of one entry point.
pub fn compute_pipeline(
    gpu: &Gpu,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    entry: &str,
) -> wgpu::ComputePipeline {
    gpu.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(entry),
        layout: Some(layout),
        module,
        entry_point: Some(entry),
        compilation_options: Default::default(),
        cache: None,
    })
}

/// The binding size of one `T`, for `min_binding_size`.
fn size_of_binding<T>() -> Option<wgpu::BufferSize> {
    wgpu::BufferSize::new(size_of::<T>() as u64)
}

/// A uniform buffer holding one `T` (validated against `T`'s size when bound).
pub fn uniform_entry<T: Pod>(binding: u32, vis: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: vis,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: size_of_binding::<T>(),
        },
        count: None,
    }
}

/// As [`uniform_entry`], addressed by a dynamic offset: one slot of a buffer of many
/// (`UniformRing` in penumbra's own passes).
pub fn dynamic_uniform_entry<T: Pod>(
    binding: u32,
    vis: wgpu::ShaderStages,
) -> wgpu::BindGroupLayoutEntry {
    let mut e = uniform_entry::<T>(binding, vis);
    if let wgpu::BindingType::Buffer {
        has_dynamic_offset, ..
    } = &mut e.ty
    {
        *has_dynamic_offset = true;
    }
    e
}

/// A storage buffer: an array of at least one `T`.
pub fn storage_entry<T: Pod>(
    binding: u32,
    vis: wgpu::ShaderStages,
    read_only: bool,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: vis,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: size_of_binding::<T>(),
        },
        count: None,
    }
}

/// A sampled texture, visible to fragment and compute shaders.
pub fn texture_entry(
    binding: u32,
    sample_type: wgpu::TextureSampleType,
    dim: wgpu::TextureViewDimension,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Texture {
            sample_type,
            view_dimension: dim,
            multisampled: false,
        },
        count: None,
    }
}

/// A write-only storage texture for compute shaders.
pub fn storage_texture_entry(
    binding: u32,
    format: wgpu::TextureFormat,
    dim: wgpu::TextureViewDimension,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::StorageTexture {
            access: wgpu::StorageTextureAccess::WriteOnly,
            format,
            view_dimension: dim,
        },
        count: None,
    }
}

/// A comparison sampler for the fragment stage.
pub fn comparison_sampler_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
        count: None,
    }
}

/// Uniform slots of one `T` each in one buffer, `stride` apart (the device's uniform offset
/// alignment), bound once with a dynamic offset per draw. Values are staged on the CPU and
/// uploaded with one write; the buffer grows (a new allocation) only when more slots are
/// needed than ever before.
pub(crate) struct UniformRing<T: Pod> {
    label: &'static str,
    buffer: wgpu::Buffer,
    stride: u64,
    capacity: usize,
    staging: Vec<u8>,
    _t: std::marker::PhantomData<T>,
}

impl<T: Pod> UniformRing<T> {
    /// A ring of `capacity` slots (at least one), the stride `gpu`'s uniform offset alignment.
    pub fn new(gpu: &Gpu, label: &'static str, capacity: usize) -> UniformRing<T> {
        let stride = gpu.uniform_stride(size_of::<T>());
        let capacity = capacity.max(1);
        UniformRing {
            label,
            buffer: Self::allocate(gpu, label, stride, capacity),
            stride,
            capacity,
            staging: Vec::new(),
            _t: std::marker::PhantomData,
        }
    }

    fn allocate(gpu: &Gpu, label: &str, stride: u64, capacity: usize) -> wgpu::Buffer {
        gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: stride * capacity as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// Stages `values` in slots 0, 1, … and uploads them. Returns true when the buffer had to
    /// grow (bind groups over it must then be made again).
    pub fn write(&mut self, gpu: &Gpu, values: &[T]) -> bool {
        let grew = values.len() > self.capacity;
        if grew {
            self.capacity = values.len().next_power_of_two();
            self.buffer = Self::allocate(gpu, self.label, self.stride, self.capacity);
        }
        self.staging.clear();
        self.staging
            .resize(values.len().max(1) * self.stride as usize, 0);
        for (i, v) in values.iter().enumerate() {
            let at = i * self.stride as usize;
            self.staging[at..at + size_of::<T>()].copy_from_slice(bytemuck::bytes_of(v));
        }
        if !values.is_empty() {
            gpu.queue.write_buffer(&self.buffer, 0, &self.staging);
        }
        grew
    }

    /// The dynamic offset of slot `i`.
    pub fn offset(&self, i: usize) -> u32 {
        (i as u64 * self.stride) as u32
    }

    /// The binding of one slot (bind with a dynamic offset).
    pub fn binding(&self) -> wgpu::BindingResource<'_> {
        wgpu::BindingResource::Buffer(wgpu::BufferBinding {
            buffer: &self.buffer,
            offset: 0,
            size: wgpu::BufferSize::new(size_of::<T>() as u64),
        })
    }
}

/// A buffer kept between frames and grown (a new allocation, a power of two) only when the
/// data outgrows it. [`GrowBuffer::write`] says when it grew: bind groups over it must then be
/// made again.
pub(crate) struct GrowBuffer {
    pub buffer: wgpu::Buffer,
    capacity: u64,
}

impl GrowBuffer {
    /// An empty buffer of `bytes` (rounded up to a power of two), to be filled on the GPU.
    pub fn new(gpu: &Gpu, label: &str, usage: wgpu::BufferUsages, bytes: u64) -> GrowBuffer {
        let capacity = bytes.max(48).next_power_of_two();
        GrowBuffer {
            buffer: gpu.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: capacity,
                usage: usage | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            capacity,
        }
    }

    /// Uploads `data` into the buffer in `slot`, first making one (at least 48 bytes, a power
    /// of two) where there is none or it is too small. Returns true when it made one.
    pub fn write<T: Pod>(
        slot: &mut Option<GrowBuffer>,
        gpu: &Gpu,
        label: &str,
        usage: wgpu::BufferUsages,
        data: &[T],
    ) -> bool {
        // Never empty (storage bindings may not be), and room for a triangle of vec4s.
        let bytes = (std::mem::size_of_val(data) as u64).max(48);
        let grew = slot.as_ref().is_none_or(|b| b.capacity < bytes);
        if grew {
            *slot = Some(GrowBuffer::new(gpu, label, usage, bytes));
        }
        if let Some(b) = slot
            && !data.is_empty()
        {
            gpu.queue
                .write_buffer(&b.buffer, 0, bytemuck::cast_slice(data));
        }
        grew
    }
}
