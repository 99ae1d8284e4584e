//! Read-back: a mappable buffer sized for one layer of a texture, kept between frames; a copy
//! is recorded into it, and once the work is submitted its rows come out tightly packed.

use super::Gpu;
use crate::error::RenderError;

/// A mappable buffer for one layer of a `width × height` texture of one format.
pub struct Readback {
    buffer: wgpu::Buffer,
    width: u32,
    height: u32,
    bytes_per_pixel: u32,
    padded_row: u32,
}

impl Readback {
    /// A buffer for one layer of `texture` (its size and format). Rows are padded to
    /// `COPY_BYTES_PER_ROW_ALIGNMENT` (256) in the buffer; [`Readback::read`] strips them.
    pub fn for_texture(gpu: &Gpu, texture: &wgpu::Texture) -> Readback {
        let (width, height) = (texture.width(), texture.height());
        let bytes_per_pixel = texture
            .format()
            .block_copy_size(None)
            .expect("colour formats have a block size");
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row = (width * bytes_per_pixel).div_ceil(align) * align;
        let buffer = gpu.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: padded_row as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Readback {
            buffer,
            width,
            height,
            bytes_per_pixel,
            padded_row,
        }
    }

    /// Records a copy of mip 0, `layer`, of `texture` (the size and format this was made for).
    pub fn record(&self, enc: &mut wgpu::CommandEncoder, texture: &wgpu::Texture, layer: u32) {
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
                buffer: &self.buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d {
                width: self.width,
                height: self.height,
                depth_or_array_layers: 1,
            },
        );
    }

    /// The buffer to map ([`Gpu::map_read_all`]).
    pub fn buffer(&self) -> &wgpu::Buffer {
        &self.buffer
    }

    /// The image's rows (tightly packed, row 0 at the top) in the mapped `data` of
    /// [`Readback::buffer`].
    pub fn rows<'d>(&self, data: &'d [u8]) -> impl Iterator<Item = &'d [u8]> + 'd {
        let (row, padded) = (
            (self.width * self.bytes_per_pixel) as usize,
            self.padded_row as usize,
        );
        (0..self.height as usize).map(move |y| &data[y * padded..y * padded + row])
    }

    /// Maps the buffer (after the copy was submitted) and returns tightly packed rows,
    /// row 0 at the top of the image.
    pub fn read(&self, gpu: &Gpu) -> Result<Vec<u8>, RenderError> {
        let mut out =
            Vec::with_capacity((self.width * self.bytes_per_pixel * self.height) as usize);
        gpu.map_read_all(&[&self.buffer], |_, data| {
            for r in self.rows(data) {
                out.extend_from_slice(r);
            }
        })?;
        Ok(out)
    }
}
