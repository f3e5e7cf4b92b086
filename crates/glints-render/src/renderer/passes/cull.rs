//! `cull` (compute, both paths): per 16x16 tile, the lights that can reach it
//! (`shaders/cull.wgsl`).

use super::super::bindings::entry;
use super::super::sources::cull_source;
use super::super::{GpuScene, Renderer, Targets};
use crate::error::Result;
use crate::gpu::Gpu;
use crate::gpu_types::TILE;
use crate::timing::Timer;
use std::sync::Arc;

pub(crate) fn pipeline(gpu: &Gpu, frame_bgl: &wgpu::BindGroupLayout, bgl: &wgpu::BindGroupLayout) -> Result<wgpu::ComputePipeline> {
    let d = &gpu.device;
    let module = gpu.shader("cull", &cull_source())?;
    let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("cull"), bind_group_layouts: &[Some(frame_bgl), Some(bgl)], immediate_size: 0 });
    let p = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor { label: Some("cull"), layout: Some(&layout), module: &module, entry_point: Some("cull"), compilation_options: Default::default(), cache: None });
    gpu.check("creating the light-culling pipeline")?;
    Ok(p)
}

/// The light lists of these targets, (light count + 1) words per tile, grown on demand.
pub(crate) fn light_lists(r: &Renderer, s: &GpuScene, t: &Targets) -> Arc<wgpu::Buffer> {
    let need = u64::from(t.width.div_ceil(TILE) * t.height.div_ceil(TILE)) * (u64::from(s.light_count) + 1) * 4;
    let mut slot = t.tile_lights.lock().unwrap_or_else(|p| p.into_inner());
    match slot.as_ref() {
        Some(b) if b.size() >= need => b.clone(),
        _ => {
            let b = Arc::new(r.gpu.device.create_buffer(&wgpu::BufferDescriptor { label: Some("tile lights"), size: need.max(16), usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC, mapped_at_creation: false }));
            *slot = Some(b.clone());
            b
        }
    }
}

pub(crate) struct Cull<'a> {
    r: &'a Renderer,
    frame_bg: wgpu::BindGroup,
    bg: wgpu::BindGroup,
    n_tiles: u32,
}

impl<'a> Cull<'a> {
    pub(crate) fn new(r: &'a Renderer, s: &GpuScene, t: &Targets, lists: &wgpu::Buffer) -> Self {
        let d = &r.gpu.device;
        // The pass writes the lists, so its group 0 binds a placeholder in their place.
        let placeholder = d.create_buffer(&wgpu::BufferDescriptor { label: Some("no tile lights"), size: 16, usage: wgpu::BufferUsages::STORAGE, mapped_at_creation: false });
        let frame_bg = r.frame_group(s, &placeholder);
        let bg = d.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("cull"), layout: &r.cull_bgl, entries: &[entry(0, lists.as_entire_binding())] });
        Self { r, frame_bg, bg, n_tiles: t.width.div_ceil(TILE) * t.height.div_ceil(TILE) }
    }

    pub(crate) fn record(&self, enc: &mut wgpu::CommandEncoder, timer: &Timer, i: u32) {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("cull"), timestamp_writes: timer.compute_writes(i) });
        pass.set_pipeline(&self.r.cull);
        pass.set_bind_group(0, &self.frame_bg, &[]);
        pass.set_bind_group(1, &self.bg, &[]);
        pass.dispatch_workgroups(self.n_tiles.div_ceil(64), 1, 1);
    }
}
