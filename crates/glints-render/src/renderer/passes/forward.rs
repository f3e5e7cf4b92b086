//! `forward` (raster, the forward path): one pipeline per (method, glints on) shades in the
//! fragment shader (`shaders/forward.wgsl`); and the drawing of the scene's objects, which the
//! visibility pass shares.

use super::super::sources::forward_source_env;
use super::super::{DEPTH_FORMAT, GpuScene, HDR_FORMAT, Renderer, Targets, glints_constants, pipeline_label};
use crate::error::Result;
use crate::mesh::Vertex;
use crate::timing::Timer;
use glints_methods::MethodInfo;
use std::sync::Arc;

impl Renderer {
    /// The forward pipeline of a method, for materials with glints on or off (compiled once,
    /// then cached).
    pub fn forward_pipeline(&self, m: &'static MethodInfo, glints_on: bool) -> Result<Arc<wgpu::RenderPipeline>> {
        self.forward_pipeline_for(m, glints_on, false)
    }

    /// [`Self::forward_pipeline_for`] without the environment's code (scenes without one).
    pub fn forward_pipeline_for(&self, m: &'static MethodInfo, glints_on: bool, prepare_only: bool) -> Result<Arc<wgpu::RenderPipeline>> {
        self.forward_pipeline_env(m, glints_on, prepare_only, false)
    }

    /// [`Self::forward_pipeline`], or its prepare-only variant (prepare_only.rs), with or
    /// without the environment's shading code (`env`).
    pub fn forward_pipeline_env(&self, m: &'static MethodInfo, glints_on: bool, prepare_only: bool, env: bool) -> Result<Arc<wgpu::RenderPipeline>> {
        if let Some(p) = self.forward.lock().unwrap_or_else(|p| p.into_inner()).get(&(m.id, glints_on, prepare_only, env)) {
            return Ok(p.clone());
        }
        let d = &self.gpu.device;
        let module = self.gpu.shader(&format!("forward/{}", m.id), &forward_source_env(m, env))?;
        let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("forward"),
            bind_group_layouts: &[Some(&self.frame_bgl), Some(&self.method_gpu(m)?.layout), Some(&self.object_bgl), Some(&self.tex_bgl)],
            immediate_size: 0,
        });
        let attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x4];
        let p = d.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(&pipeline_label("forward", m, glints_on)),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout { array_stride: std::mem::size_of::<Vertex>() as u64, step_mode: wgpu::VertexStepMode::Vertex, attributes: &attrs })],
            },
            primitive: wgpu::PrimitiveState { cull_mode: Some(wgpu::Face::Back), ..Default::default() },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: wgpu::PipelineCompilationOptions { constants: &glints_constants(glints_on, prepare_only), ..Default::default() },
                targets: &[Some(HDR_FORMAT.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        self.gpu.check(&format!("creating the forward pipeline `{}`", pipeline_label("forward", m, glints_on)))?;
        let p = Arc::new(p);
        self.forward.lock().unwrap_or_else(|p| p.into_inner()).insert((m.id, glints_on, prepare_only, env), p.clone());
        Ok(p)
    }

}

pub(crate) struct Forward<'a> {
    s: &'a GpuScene,
    frame_bg: &'a wgpu::BindGroup,
    pipelines: Vec<Arc<wgpu::RenderPipeline>>,
    hdr: wgpu::TextureView,
    depth: wgpu::TextureView,
}

impl<'a> Forward<'a> {
    pub(crate) fn new(r: &Renderer, s: &'a GpuScene, t: &Targets, frame_bg: &'a wgpu::BindGroup, prepare_only: bool) -> Result<Self> {
        let pipelines = s.materials.iter().map(|m| r.forward_pipeline_env(m.method, m.glints_on, prepare_only, s.env.enabled && crate::env_gpu::env_supported(m.method))).collect::<Result<_>>()?;
        Ok(Self { s, frame_bg, pipelines, hdr: t.hdr.create_view(&Default::default()), depth: t.depth.create_view(&Default::default()) })
    }

    pub(crate) fn record(&self, enc: &mut wgpu::CommandEncoder, timer: &Timer, i: u32) {
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("forward"),
            color_attachments: &[Some(color_attachment(&self.hdr, wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT)))],
            depth_stencil_attachment: Some(depth_attachment(&self.depth, wgpu::LoadOp::Clear(1.0))),
            timestamp_writes: timer.render_writes(i),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, self.frame_bg, &[]);
        draw_objects(&mut pass, self.s, Some(&self.pipelines));
    }
}

pub(crate) fn color_attachment(view: &wgpu::TextureView, load: wgpu::LoadOp<wgpu::Color>) -> wgpu::RenderPassColorAttachment<'_> {
    wgpu::RenderPassColorAttachment { view, depth_slice: None, resolve_target: None, ops: wgpu::Operations { load, store: wgpu::StoreOp::Store } }
}

pub(crate) fn depth_attachment(view: &wgpu::TextureView, load: wgpu::LoadOp<f32>) -> wgpu::RenderPassDepthStencilAttachment<'_> {
    wgpu::RenderPassDepthStencilAttachment { view, depth_ops: Some(wgpu::Operations { load, store: wgpu::StoreOp::Store }), stencil_ops: None }
}

/// Draws every object from the scene geometry buffer. With `pipelines` (forward), switches
/// pipeline, material group 1 and textures group 3 per material; without (visibility pass,
/// whose pipeline is set), only the object's group 2.
pub(crate) fn draw_objects(pass: &mut wgpu::RenderPass<'_>, s: &GpuScene, pipelines: Option<&[Arc<wgpu::RenderPipeline>]>) {
    if s.objects.is_empty() {
        return;
    }
    let mut current: Option<usize> = None;
    pass.set_vertex_buffer(0, s.geometry.buffer.slice(..s.geometry.index_offset));
    pass.set_index_buffer(s.geometry.buffer.slice(s.geometry.index_offset..), wgpu::IndexFormat::Uint32);
    for o in &s.objects {
        if let Some(p) = pipelines
            && current != Some(o.material)
        {
            pass.set_pipeline(&p[o.material]);
            pass.set_bind_group(1, &s.materials[o.material].bind_group, &[]);
            pass.set_bind_group(3, &s.materials[o.material].textures, &[]);
            current = Some(o.material);
        }
        let mesh = &s.meshes[&o.mesh];
        pass.set_bind_group(2, &o.bind_group, &[]);
        pass.draw_indexed(mesh.first_index..mesh.first_index + mesh.count, mesh.base_vertex as i32, 0..1);
    }
}
