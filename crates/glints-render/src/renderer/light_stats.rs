//! Light-list statistics (`shaders/light_stats.wgsl`): how long the culling tiles' lists are, and
//! how many lights actually reach a pixel, for the last frame rendered into a `Targets`. A
//! diagnostic (the bench records it after its timed frames; tests): it builds its pipeline on
//! each call and reads the results back.

use super::{GpuScene, Renderer, Targets, entry};
use crate::error::{Error, Result};
use crate::gpu_types::TILE;

pub const LIGHT_STATS_WGSL: &str = include_str!("../../shaders/light_stats.wgsl");
/// Words per tile written by the shader.
const WORDS: usize = 5;

/// Light-list statistics of one frame. Means over pixels are over covered pixels (depth < 1).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LightStats {
    pub tiles: u32,
    /// Tiles with at least one covered pixel.
    pub covered_tiles: u32,
    pub covered_pixels: u64,
    /// Mean list length over all tiles (every light when culling was off).
    pub per_tile: f64,
    /// Mean list length over covered tiles.
    pub per_covered_tile: f64,
    /// Mean over covered pixels of their tile's list length: the light loop the shading runs.
    pub per_pixel: f64,
    /// Mean over covered pixels of the lights with non-zero irradiance at the pixel's point
    /// (range window and spot cone; the surface's cosine not counted).
    pub reaching_per_pixel: f64,
    /// Mean over covered tiles of the lights that reach at least one of their pixels: the
    /// tightest list a tile can have.
    pub reaching_per_tile: f64,
    /// The culling before depth bounds and spot cones (side planes only): mean over all tiles.
    pub frustum_per_tile: f64,
    /// The same, mean over covered pixels.
    pub frustum_per_pixel: f64,
}

/// The statistics module: frame, lights, the tile tests, the counting pass.
pub fn light_stats_source() -> String {
    [glints_methods::shaders::common(), super::VIEW_WGSL.into(), super::LIGHTS_WGSL.into(), crate::cull::CULL_TILE_WGSL.into(), LIGHT_STATS_WGSL.into()].join("\n")
}

impl LightStats {
    /// The means from the shader's per-tile words (covered, reach sum, reach union, list, frustum).
    pub fn from_tiles(words: &[u32]) -> Self {
        let tiles = (words.len() / WORDS) as u32;
        let (mut covered_tiles, mut px, mut reach, mut reach_tile, mut list, mut list_cov, mut list_px, mut fr, mut fr_px) = (0u32, 0u64, 0u64, 0u64, 0u64, 0u64, 0u64, 0u64, 0u64);
        for t in words.chunks_exact(WORDS) {
            let (n, sum, uni, l, f) = (u64::from(t[0]), u64::from(t[1]), u64::from(t[2]), u64::from(t[3]), u64::from(t[4]));
            list += l;
            fr += f;
            if n > 0 {
                covered_tiles += 1;
                px += n;
                reach += sum;
                reach_tile += uni;
                list_cov += l;
                list_px += l * n;
                fr_px += f * n;
            }
        }
        let mean = |a: u64, b: u64| if b == 0 { 0.0 } else { a as f64 / b as f64 };
        LightStats {
            tiles,
            covered_tiles,
            covered_pixels: px,
            per_tile: mean(list, u64::from(tiles)),
            per_covered_tile: mean(list_cov, u64::from(covered_tiles)),
            per_pixel: mean(list_px, px),
            reaching_per_pixel: mean(reach, px),
            reaching_per_tile: mean(reach_tile, u64::from(covered_tiles)),
            frustum_per_tile: mean(fr, u64::from(tiles)),
            frustum_per_pixel: mean(fr_px, px),
        }
    }
}

impl Renderer {
    /// The light-list statistics of the last frame rendered from `s` into `t` (its depth buffer,
    /// its lists and its frame uniform). Runs a counting pass and reads it back: not for timed
    /// frames.
    pub fn light_stats(&self, s: &GpuScene, t: &Targets) -> Result<LightStats> {
        let lists = t.tile_lights.lock().unwrap_or_else(|p| p.into_inner()).clone().ok_or_else(|| Error::new("light statistics: no frame rendered into these targets yet; render one first"))?;
        let d = &self.gpu.device;
        let c = wgpu::ShaderStages::COMPUTE;
        let bgl = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("light stats"), entries: &[wgpu::BindGroupLayoutEntry { binding: 0, visibility: c, ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Depth, view_dimension: wgpu::TextureViewDimension::D2, multisampled: false }, count: None }, super::storage_entry(1, c, false)] });
        let module = self.gpu.shader("light stats", &light_stats_source())?;
        let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("light stats"), bind_group_layouts: &[Some(&self.frame_bgl), Some(&bgl)], immediate_size: 0 });
        let pipeline = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor { label: Some("light stats"), layout: Some(&layout), module: &module, entry_point: Some("light_stats"), compilation_options: Default::default(), cache: None });
        let (tx, ty) = (t.width.div_ceil(TILE), t.height.div_ceil(TILE));
        let size = u64::from(tx * ty) * WORDS as u64 * 4;
        let out = d.create_buffer(&wgpu::BufferDescriptor { label: Some("light stats"), size, usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC, mapped_at_creation: false });
        let read = d.create_buffer(&wgpu::BufferDescriptor { label: Some("light stats read"), size, usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ, mapped_at_creation: false });
        let depth_view = t.depth.create_view(&Default::default());
        let frame_bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame"),
            layout: &self.frame_bgl,
            entries: &[entry(0, s.frame_buf.as_entire_binding()), entry(1, s.light_buf.as_entire_binding()), entry(2, lists.as_entire_binding()), entry(glints_methods::shaders::LTC_BINDING_RENDER.1, wgpu::BindingResource::TextureView(&self.ltc_view))],
        });
        let bg = d.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("light stats"), layout: &bgl, entries: &[entry(0, wgpu::BindingResource::TextureView(&depth_view)), entry(1, out.as_entire_binding())] });
        let mut enc = d.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("light stats"), timestamp_writes: None });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &frame_bg, &[]);
            pass.set_bind_group(1, &bg, &[]);
            pass.dispatch_workgroups(tx, ty, 1);
        }
        enc.copy_buffer_to_buffer(&out, 0, &read, 0, size);
        self.gpu.queue.submit([enc.finish()]);
        read.slice(..).map_async(wgpu::MapMode::Read, |_| {});
        self.gpu.wait()?;
        self.gpu.check("counting the light-list statistics")?;
        let words: Vec<u32> = bytemuck::cast_slice(&crate::gpu::mapped(&read)?).to_vec();
        Ok(LightStats::from_tiles(&words))
    }
}

#[cfg(test)]
mod tests {
    use super::LightStats;

    #[test]
    fn means_weight_pixels_and_skip_empty_tiles() {
        // Tile 0: 10 covered pixels, 30 reaching in sum, 4 reach the tile, list 5, frustum 8.
        // Tile 1: 30 pixels, 30 reaching, 2 reach the tile, list 3, frustum 4. Tile 2: empty, list 0, frustum 6.
        let s = LightStats::from_tiles(&[10, 30, 4, 5, 8, 30, 30, 2, 3, 4, 0, 0, 0, 0, 6]);
        assert_eq!((s.tiles, s.covered_tiles, s.covered_pixels), (3, 2, 40));
        assert_eq!(s.per_tile, 8.0 / 3.0);
        assert_eq!(s.per_covered_tile, 4.0);
        assert_eq!(s.per_pixel, (5.0 * 10.0 + 3.0 * 30.0) / 40.0);
        assert_eq!(s.reaching_per_pixel, 60.0 / 40.0);
        assert_eq!(s.reaching_per_tile, 3.0);
        assert_eq!(s.frustum_per_tile, 18.0 / 3.0);
        assert_eq!(s.frustum_per_pixel, (8.0 * 10.0 + 4.0 * 30.0) / 40.0);
        assert_eq!(LightStats::from_tiles(&[]), LightStats::default());
    }
}
