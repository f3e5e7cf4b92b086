//! `classify` (compute, deferred): per 16x16 tile, the set of lighting slots its pixels use,
//! and the tile appended to each slot's list and indirect dispatch (`shaders/classify.wgsl`).

use super::super::bindings::entry;
use super::super::sources::classify_source;
use super::super::{DeferredBuffers, GpuScene, Renderer, Targets, slot_count};
use crate::error::Result;
use crate::timing::Timer;
use wgpu::util::DeviceExt;

pub(crate) fn pipeline(r: &Renderer, bgl: &wgpu::BindGroupLayout) -> Result<wgpu::ComputePipeline> {
    let d = &r.gpu.device;
    let module = r.gpu.shader("classify", &classify_source())?;
    let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("classify"), bind_group_layouts: &[Some(&r.frame_bgl), Some(bgl)], immediate_size: 0 });
    Ok(d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor { label: Some("classify"), layout: Some(&layout), module: &module, entry_point: Some("classify"), compilation_options: Default::default(), cache: None }))
}

pub(crate) struct Classify<'a> {
    pipeline: &'a wgpu::ComputePipeline,
    frame_bg: &'a wgpu::BindGroup,
    bg: wgpu::BindGroup,
    tiles: (u32, u32),
}

impl<'a> Classify<'a> {
    pub(crate) fn new(r: &'a Renderer, s: &GpuScene, t: &Targets, bufs: &DeferredBuffers, frame_bg: &'a wgpu::BindGroup) -> Result<Self> {
        let d = &r.gpu.device;
        let core = r.deferred_core()?;
        // Every slot's indirect dispatch starts at (0, 1, 1) tiles.
        let args: Vec<u32> = (0..slot_count()).flat_map(|_| [0u32, 1, 1]).collect();
        r.gpu.queue.write_buffer(&bufs.args, 0, bytemuck::cast_slice(&args));
        let info = d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("tile info"), contents: bytemuck::bytes_of(&bufs.info), usage: wgpu::BufferUsages::UNIFORM });
        let vis = bufs.vis.create_view(&Default::default());
        let depth = t.depth.create_view(&Default::default());
        let hdr = t.hdr.create_view(&Default::default());
        let bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("classify"),
            layout: &core.classify_bgl,
            entries: &[
                entry(0, wgpu::BindingResource::TextureView(&vis)),
                entry(1, wgpu::BindingResource::TextureView(&depth)),
                entry(2, bufs.tiles.as_entire_binding()),
                entry(3, bufs.args.as_entire_binding()),
                entry(4, wgpu::BindingResource::TextureView(&hdr)),
                entry(5, s.material_method.as_entire_binding()),
                entry(6, info.as_entire_binding()),
                entry(7, s.objects_storage.as_entire_binding()),
            ],
        });
        Ok(Self { pipeline: &core.classify, frame_bg, bg, tiles: (bufs.info.tiles_x, bufs.info.n_tiles / bufs.info.tiles_x) })
    }

    pub(crate) fn record(&self, enc: &mut wgpu::CommandEncoder, timer: &Timer, i: u32) {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("classify"), timestamp_writes: timer.compute_writes(i) });
        pass.set_pipeline(self.pipeline);
        pass.set_bind_group(0, self.frame_bg, &[]);
        pass.set_bind_group(1, &self.bg, &[]);
        pass.dispatch_workgroups(self.tiles.0, self.tiles.1, 1);
    }
}
