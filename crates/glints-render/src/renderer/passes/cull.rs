//! `cull` (compute, both paths): per 16x16 tile, the lights that can reach it
//! (`shaders/cull.wgsl`, pipelines in `crate::cull`): the tile's frustum and spot cones, and on
//! the deferred path (after the visibility pass) also the tile's depth bounds.

use super::super::{GpuScene, Renderer, Targets};
use crate::error::Result;
use crate::gpu_types::TILE;
use crate::timing::Timer;
use std::sync::Arc;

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
    frame_bg: wgpu::BindGroup,
    bg: wgpu::BindGroup,
    pipeline: &'a wgpu::ComputePipeline,
    size: (u32, u32),
}

impl<'a> Cull<'a> {
    pub(crate) fn new(r: &'a Renderer, s: &GpuScene, t: &Targets, lists: &wgpu::Buffer, deferred: bool) -> Result<Self> {
        // The deferred path culls after its visibility pass: by the tiles' depth bounds too.
        let pipeline = if deferred { &r.deferred_core()?.cull } else { &r.cull.forward };
        let d = &r.gpu.device;
        // The pass writes the lists, so its group 0 binds a placeholder in their place.
        let placeholder = d.create_buffer(&wgpu::BufferDescriptor { label: Some("no tile lights"), size: 16, usage: wgpu::BufferUsages::STORAGE, mapped_at_creation: false });
        let frame_bg = r.frame_group(s, &placeholder);
        let bg = r.cull.bind_group(&r.gpu, lists, &t.depth.create_view(&Default::default()));
        Ok(Self { frame_bg, bg, pipeline, size: (t.width, t.height) })
    }

    pub(crate) fn record(&self, enc: &mut wgpu::CommandEncoder, timer: &Timer, i: u32) {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("cull"), timestamp_writes: timer.compute_writes(i) });
        pass.set_bind_group(0, &self.frame_bg, &[]);
        pass.set_bind_group(1, &self.bg, &[]);
        crate::cull::CullPipelines::dispatch(&mut pass, self.pipeline, self.size.0, self.size.1);
    }
}
