//! Reading images and light lists back to the CPU, and the one-call render of tests and the CLI.

use super::*;
use targets::padded_row;

impl Renderer {
    /// Linear HDR radiance (RGBA, alpha = coverage), row-major from the top.
    pub fn read_hdr(&self, t: &Targets) -> Result<Vec<[f32; 4]>> {
        let raw = self.read_texture(&t.hdr, t.width, t.height, 8)?;
        Ok(raw.chunks_exact(8).map(|px| {
            let h: &[half::f16] = bytemuck::cast_slice(px);
            [h[0].to_f32(), h[1].to_f32(), h[2].to_f32(), h[3].to_f32()]
        }).collect())
    }

    /// The light count of every culling tile after the last culled frame (tests, diagnostics).
    pub fn read_tile_light_counts(&self, t: &Targets, light_count: u32) -> Result<Vec<u32>> {
        let buf = t.tile_lights.lock().unwrap_or_else(|p| p.into_inner()).clone().ok_or_else(|| Error::new("no culled frame rendered yet"))?;
        let read = self.gpu.device.create_buffer(&wgpu::BufferDescriptor { label: Some("tile lights read"), size: buf.size(), usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ, mapped_at_creation: false });
        let mut enc = self.gpu.device.create_command_encoder(&Default::default());
        enc.copy_buffer_to_buffer(&buf, 0, &read, 0, buf.size());
        self.gpu.queue.submit([enc.finish()]);
        read.slice(..).map_async(wgpu::MapMode::Read, |_| {});
        self.gpu.wait()?;
        let words: Vec<u32> = bytemuck::cast_slice(&crate::gpu::mapped(&read)?).to_vec();
        let n = (t.width.div_ceil(TILE) * t.height.div_ceil(TILE)) as usize;
        Ok((0..n).map(|i| words[i * (light_count as usize + 1)]).collect())
    }

    /// Tone-mapped sRGB 8-bit pixels, row-major from the top.
    pub fn read_ldr(&self, t: &Targets) -> Result<Vec<[u8; 4]>> {
        let raw = self.read_texture(&t.ldr, t.width, t.height, 4)?;
        Ok(raw.chunks_exact(4).map(|p| [p[0], p[1], p[2], p[3]]).collect())
    }

    /// [`Self::read_hdr`] without blocking (the browser build).
    #[cfg(target_arch = "wasm32")]
    pub async fn read_hdr_async(&self, t: &Targets) -> Result<Vec<[f32; 4]>> {
        let raw = self.read_texture_async(&t.hdr, t.width, t.height, 8).await?;
        Ok(raw.chunks_exact(8).map(|px| {
            let h: &[half::f16] = bytemuck::cast_slice(px);
            [h[0].to_f32(), h[1].to_f32(), h[2].to_f32(), h[3].to_f32()]
        }).collect())
    }

    /// [`Self::read_ldr`] without blocking (the browser build).
    #[cfg(target_arch = "wasm32")]
    pub async fn read_ldr_async(&self, t: &Targets) -> Result<Vec<[u8; 4]>> {
        let raw = self.read_texture_async(&t.ldr, t.width, t.height, 4).await?;
        Ok(raw.chunks_exact(4).map(|p| [p[0], p[1], p[2], p[3]]).collect())
    }

    /// The copy of `read_texture`, awaited instead of waited for.
    #[cfg(target_arch = "wasm32")]
    async fn read_texture_async(&self, tex: &wgpu::Texture, w: u32, h: u32, bpp: u32) -> Result<Vec<u8>> {
        let (buf, row) = self.copy_to_buffer(tex, w, h, bpp);
        let data = crate::gpu::mapped_async(&buf).await?;
        self.gpu.check("reading the image back")?;
        Ok(unpad(&data, w, h, bpp, row))
    }

    /// Copies a texture into a new MAP_READ buffer (rows padded to the copy alignment).
    fn copy_to_buffer(&self, tex: &wgpu::Texture, w: u32, h: u32, bpp: u32) -> (wgpu::Buffer, u32) {
        let row = padded_row(w, bpp);
        let buf = self.gpu.device.create_buffer(&wgpu::BufferDescriptor { label: Some("readback"), size: u64::from(row) * u64::from(h), usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ, mapped_at_creation: false });
        let mut enc = self.gpu.device.create_command_encoder(&Default::default());
        enc.copy_texture_to_buffer(
            tex.as_image_copy(),
            wgpu::TexelCopyBufferInfo { buffer: &buf, layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(row), rows_per_image: Some(h) } },
            wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        );
        self.gpu.queue.submit([enc.finish()]);
        (buf, row)
    }

    fn read_texture(&self, tex: &wgpu::Texture, w: u32, h: u32, bpp: u32) -> Result<Vec<u8>> {
        let (buf, row) = self.copy_to_buffer(tex, w, h, bpp);
        buf.slice(..).map_async(wgpu::MapMode::Read, |_| {});
        self.gpu.wait()?;
        self.gpu.check("reading the image back")?;
        let data = crate::gpu::mapped(&buf)?;
        Ok(unpad(&data, w, h, bpp, row))
    }
}

/// The rows of a padded copy, without the padding.
fn unpad(data: &[u8], w: u32, h: u32, bpp: u32, row: u32) -> Vec<u8> {
    let mut out = Vec::with_capacity((w * h * bpp) as usize);
    for y in 0..h as usize {
        let start = y * row as usize;
        out.extend_from_slice(&data[start..start + (w * bpp) as usize]);
    }
    out
}

/// A rendered image pair and its pass times.
pub struct RenderOutput {
    pub width: u32,
    pub height: u32,
    pub hdr: Vec<[f32; 4]>,
    pub ldr: Vec<[u8; 4]>,
    pub times: FrameTimes,
}

impl Renderer {
    /// Uploads, renders once and reads both images back.
    pub fn render_scene(&self, scene: &Scene, width: u32, height: u32, settings: &FrameSettings) -> Result<RenderOutput> {
        let targets = Targets::new(&self.gpu, width, height)?;
        let s = self.upload(scene)?;
        let times = self.render(&s, &targets, settings)?;
        Ok(RenderOutput { width, height, hdr: self.read_hdr(&targets)?, ldr: self.read_ldr(&targets)?, times })
    }
}
