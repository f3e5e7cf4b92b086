//! `tonemap` (compute, both paths): exposure, tone mapper and sRGB encoding from the HDR
//! target into the output (`shaders/tonemap.wgsl`).

use super::super::bindings::entry;
use super::super::sources::tonemap_source;
use super::super::{GpuScene, Renderer, Targets};
use crate::error::Result;
use crate::gpu::Gpu;
use crate::timing::Timer;

pub(crate) fn pipeline(gpu: &Gpu, bgl: &wgpu::BindGroupLayout) -> Result<wgpu::ComputePipeline> {
    let d = &gpu.device;
    let module = gpu.shader("tonemap", &tonemap_source())?;
    let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("tonemap"), bind_group_layouts: &[Some(bgl)], immediate_size: 0 });
    let p = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor { label: Some("tonemap"), layout: Some(&layout), module: &module, entry_point: Some("tonemap"), compilation_options: Default::default(), cache: None });
    gpu.check("creating the tone-mapping pipeline")?;
    Ok(p)
}

pub(crate) struct Tonemap<'a> {
    r: &'a Renderer,
    bg: wgpu::BindGroup,
    size: (u32, u32),
}

impl<'a> Tonemap<'a> {
    pub(crate) fn new(r: &'a Renderer, s: &GpuScene, t: &Targets) -> Self {
        let hdr = t.hdr.create_view(&Default::default());
        let ldr = t.ldr.create_view(&Default::default());
        let bg = r.gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("tonemap"),
            layout: &r.tonemap_bgl,
            entries: &[
                entry(0, s.frame_buf.as_entire_binding()),
                entry(1, wgpu::BindingResource::TextureView(&hdr)),
                entry(2, wgpu::BindingResource::TextureView(&ldr)),
                entry(3, wgpu::BindingResource::TextureView(&s.env.radiance)),
                entry(4, wgpu::BindingResource::Sampler(&s.env.sampler)),
            ],
        });
        Self { r, bg, size: (t.width, t.height) }
    }

    pub(crate) fn record(&self, enc: &mut wgpu::CommandEncoder, timer: &Timer, i: u32) {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("tonemap"), timestamp_writes: timer.compute_writes(i) });
        pass.set_pipeline(&self.r.tonemap);
        pass.set_bind_group(0, &self.bg, &[]);
        // One thread per pixel, 16 x 16 per workgroup.
        pass.dispatch_workgroups(self.size.0.div_ceil(16), self.size.1.div_ceil(16), 1);
    }
}
