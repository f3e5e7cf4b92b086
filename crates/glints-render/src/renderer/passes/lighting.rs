//! `lighting` (compute, deferred): per (method, glints on) slot one pipeline, one indirect
//! dispatch over the slot's tiles per texture set; each pixel's attributes rebuilt from its
//! triangle, then the method's light loop (`shaders/lighting.wgsl`).

use super::super::bindings::entry;
use super::super::sources::deferred_source_env;
use super::super::{DeferredBuffers, DeferredMethod, GpuScene, Renderer, Targets, glints_constants, pipeline_label};
use crate::error::Result;
use crate::gpu_types::TileInfoGpu;
use crate::timing::Timer;
use glints_methods::MethodInfo;
use std::sync::Arc;
use wgpu::util::DeviceExt;

impl Renderer {
    /// The deferred lighting pipeline of a method, for materials with glints on or off
    /// (compiled once, then cached).
    pub fn lighting_pipeline(&self, m: &'static MethodInfo, glints_on: bool) -> Result<Arc<wgpu::ComputePipeline>> {
        self.lighting_pipeline_for(m, glints_on, false)
    }

    /// [`Self::lighting_pipeline_env`] without the environment's code (scenes without one).
    pub fn lighting_pipeline_for(&self, m: &'static MethodInfo, glints_on: bool, prepare_only: bool) -> Result<Arc<wgpu::ComputePipeline>> {
        self.lighting_pipeline_env(m, glints_on, prepare_only, false)
    }

    /// [`Self::lighting_pipeline`], or its prepare-only variant (prepare_only.rs), with or
    /// without the environment's shading code (`env`).
    pub fn lighting_pipeline_env(&self, m: &'static MethodInfo, glints_on: bool, prepare_only: bool, env: bool) -> Result<Arc<wgpu::ComputePipeline>> {
        if let Some(p) = self.lighting.lock().unwrap_or_else(|p| p.into_inner()).get(&(m.id, glints_on, prepare_only, env)) {
            return Ok(p.clone());
        }
        let core = self.deferred_core()?;
        let d = &self.gpu.device;
        let module = self.gpu.shader(&format!("deferred/{}", m.id), &deferred_source_env(m, env))?;
        let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("deferred lighting"),
            bind_group_layouts: &[Some(&core.light_frame_bgl), Some(&self.method_gpu(m)?.deferred_layout), Some(&core.light_bgl), Some(&self.tex_bgl)],
            immediate_size: 0,
        });
        let p = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(&pipeline_label("deferred", m, glints_on)),
            layout: Some(&layout),
            module: &module,
            entry_point: Some("light_main"),
            compilation_options: wgpu::PipelineCompilationOptions { constants: &glints_constants(glints_on, prepare_only), ..Default::default() },
            cache: None,
        });
        self.gpu.check(&format!("creating the deferred lighting pipeline `{}`", pipeline_label("deferred", m, glints_on)))?;
        let p = Arc::new(p);
        self.lighting.lock().unwrap_or_else(|p| p.into_inner()).insert((m.id, glints_on, prepare_only, env), p.clone());
        Ok(p)
    }

}

pub(crate) struct Lighting<'a> {
    s: &'a GpuScene,
    frame_bg: &'a wgpu::BindGroup,
    args: &'a wgpu::Buffer,
    /// Per dispatch: pipeline, group 2 (its slot and material), its slot's method (group 1),
    /// the material whose textures are group 3.
    dispatches: Vec<(Arc<wgpu::ComputePipeline>, wgpu::BindGroup, &'a DeferredMethod, usize)>,
}

impl<'a> Lighting<'a> {
    pub(crate) fn new(r: &Renderer, s: &'a GpuScene, t: &Targets, bufs: &'a DeferredBuffers, frame_bg: &'a wgpu::BindGroup, prepare_only: bool) -> Result<Self> {
        let d = &r.gpu.device;
        let core = r.deferred_core()?;
        let vis = bufs.vis.create_view(&Default::default());
        let hdr = t.hdr.create_view(&Default::default());
        let mut dispatches = Vec::new();
        for dm in &s.deferred_methods {
            let pipeline = r.lighting_pipeline_env(dm.method, dm.glints_on, prepare_only, s.env.enabled && crate::env_gpu::env_supported(dm.method))?;
            for &(material, tex_of) in &dm.dispatches {
                let info = TileInfoGpu { method: dm.index, material, ..bufs.info };
                let ib = d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("tile info"), contents: bytemuck::bytes_of(&info), usage: wgpu::BufferUsages::STORAGE });
                let bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("deferred lighting"),
                    layout: &core.light_bgl,
                    entries: &[
                        entry(0, wgpu::BindingResource::TextureView(&vis)),
                        entry(1, bufs.tiles.as_entire_binding()),
                        entry(2, wgpu::BindingResource::TextureView(&hdr)),
                        entry(3, s.material_method.as_entire_binding()),
                        entry(4, ib.as_entire_binding()),
                        entry(5, s.objects_storage.as_entire_binding()),
                        entry(6, s.geometry.buffer.as_entire_binding()),
                    ],
                });
                dispatches.push((pipeline.clone(), bg, dm, tex_of));
            }
        }
        Ok(Self { s, frame_bg, args: &bufs.args, dispatches })
    }

    pub(crate) fn record(&self, enc: &mut wgpu::CommandEncoder, timer: &Timer, i: u32) {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("lighting"), timestamp_writes: timer.compute_writes(i) });
        pass.set_bind_group(0, self.frame_bg, &[]);
        for (p, bg, dm, tex_of) in &self.dispatches {
            pass.set_pipeline(p);
            pass.set_bind_group(1, &dm.bind_group, &[]);
            pass.set_bind_group(2, bg, &[]);
            pass.set_bind_group(3, &self.s.materials[*tex_of].textures, &[]);
            // The slot's (x = tiles listed, 1, 1), 12 bytes per slot.
            pass.dispatch_workgroups_indirect(self.args, u64::from(dm.index) * 12);
        }
    }
}
