//! `visibility` (raster, the deferred path's one raster pass): depth test LESS into the depth
//! target and, per pixel, the visible triangle's id into the visibility buffer
//! (`shaders/visibility.wgsl`, `visibility_layout.wgsl`).

use super::super::sources::visibility_source;
use super::super::{DEPTH_FORMAT, GpuScene, Renderer, Targets, VIS_FORMAT};
use super::forward::{color_attachment, depth_attachment, draw_objects};
use crate::error::Result;
use crate::mesh::Vertex;
use crate::timing::Timer;

pub(crate) fn pipeline(r: &Renderer) -> Result<wgpu::RenderPipeline> {
    let d = &r.gpu.device;
    let module = r.gpu.shader("visibility", &visibility_source())?;
    let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("visibility"), bind_group_layouts: &[Some(&r.frame_bgl), None, Some(&r.object_bgl)], immediate_size: 0 });
    // Positions only: the first 12 bytes of each `Vertex`.
    let attrs = wgpu::vertex_attr_array![0 => Float32x3];
    let vbuf = [Some(wgpu::VertexBufferLayout { array_stride: std::mem::size_of::<Vertex>() as u64, step_mode: wgpu::VertexStepMode::Vertex, attributes: &attrs })];
    Ok(d.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("visibility"),
        layout: Some(&layout),
        vertex: wgpu::VertexState { module: &module, entry_point: Some("vs_vis"), compilation_options: Default::default(), buffers: &vbuf },
        primitive: wgpu::PrimitiveState { cull_mode: Some(wgpu::Face::Back), ..Default::default() },
        depth_stencil: Some(wgpu::DepthStencilState { format: DEPTH_FORMAT, depth_write_enabled: Some(true), depth_compare: Some(wgpu::CompareFunction::Less), stencil: Default::default(), bias: Default::default() }),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState { module: &module, entry_point: Some("fs_vis"), compilation_options: Default::default(), targets: &[Some(VIS_FORMAT.into())] }),
        multiview_mask: None,
        cache: None,
    }))
}

pub(crate) struct Visibility<'a> {
    pipeline: &'a wgpu::RenderPipeline,
    s: &'a GpuScene,
    frame_bg: &'a wgpu::BindGroup,
    vis: wgpu::TextureView,
    depth: wgpu::TextureView,
}

impl<'a> Visibility<'a> {
    pub(crate) fn new(pipeline: &'a wgpu::RenderPipeline, s: &'a GpuScene, t: &Targets, vis: &wgpu::Texture, frame_bg: &'a wgpu::BindGroup) -> Self {
        Self { pipeline, s, frame_bg, vis: vis.create_view(&Default::default()), depth: t.depth.create_view(&Default::default()) }
    }

    pub(crate) fn record(&self, enc: &mut wgpu::CommandEncoder, timer: &Timer, i: u32) {
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("visibility"),
            // Id 0 = no object.
            color_attachments: &[Some(color_attachment(&self.vis, wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT)))],
            depth_stencil_attachment: Some(depth_attachment(&self.depth, wgpu::LoadOp::Clear(1.0))),
            timestamp_writes: timer.render_writes(i),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(self.pipeline);
        pass.set_bind_group(0, self.frame_bg, &[]);
        draw_objects(&mut pass, self.s, None);
    }
}
