//! Tiled light culling (`shaders/cull.wgsl`, tests in `shaders/cull_tile.wgsl`): one 16×16
//! workgroup per tile. The forward path culls by the tile's frustum and spot cones; the deferred
//! path, whose depth buffer exists before culling, also by the tile's depth bounds (2.5D).

use crate::error::Result;
use crate::gpu::Gpu;

pub const CULL_TILE_WGSL: &str = include_str!("../shaders/cull_tile.wgsl");

/// The culling pipelines and their group-1 layout (list out, depth texture). The deferred
/// entry point reads the depth buffer with `textureLoad`, which wgpu's GL backend cannot
/// compile, so its pipeline is made on the deferred path's first use
/// ([`CullPipelines::deferred_pipeline`], kept with the renderer's other deferred pipelines).
pub struct CullPipelines {
    pub bgl: wgpu::BindGroupLayout,
    /// Frustum and cone tests only (no depth exists before the forward raster pass).
    pub forward: wgpu::ComputePipeline,
    layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
}

/// The light-culling module: frame, lights, the tile tests, the entry points.
pub fn cull_source() -> String {
    [glints_methods::shaders::common(), crate::renderer::VIEW_WGSL.into(), crate::renderer::LIGHTS_WGSL.into(), CULL_TILE_WGSL.into(), crate::renderer::CULL_WGSL.into()].join("\n")
}

impl CullPipelines {
    pub fn new(gpu: &Gpu, frame_bgl: &wgpu::BindGroupLayout) -> Result<Self> {
        let d = &gpu.device;
        // The layout is the table of renderer/bindings.rs (checked against the WGSL there).
        let bgl = crate::renderer::bindings_layout(d, "cull", &crate::renderer::cull_bindings());
        let module = gpu.shader("cull", &cull_source())?;
        let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("cull"), bind_group_layouts: &[Some(frame_bgl), Some(&bgl)], immediate_size: 0 });
        let forward = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor { label: Some("cull_forward"), layout: Some(&layout), module: &module, entry_point: Some("cull_forward"), compilation_options: Default::default(), cache: None });
        gpu.check("creating the light-culling pipeline")?;
        Ok(Self { bgl, forward, layout, module })
    }

    /// The deferred path's culling pipeline: also the tile's depth bounds, reduced from the
    /// depth buffer in the same workgroup.
    pub fn deferred_pipeline(&self, gpu: &Gpu) -> Result<wgpu::ComputePipeline> {
        let p = gpu.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor { label: Some("cull_deferred"), layout: Some(&self.layout), module: &self.module, entry_point: Some("cull_deferred"), compilation_options: Default::default(), cache: None });
        gpu.check("creating the deferred light-culling pipeline")?;
        Ok(p)
    }

    /// Group 1 of a cull pass: the lists it writes and the depth buffer (read by the deferred
    /// entry point only).
    pub fn bind_group(&self, gpu: &Gpu, lists: &wgpu::Buffer, depth: &wgpu::TextureView) -> wgpu::BindGroup {
        gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("cull"),
            layout: &self.bgl,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: lists.as_entire_binding() }, wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(depth) }],
        })
    }

    /// Records the pass with `pipeline` (forward or deferred): one workgroup per tile of a
    /// `width`×`height` image.
    pub fn dispatch(pass: &mut wgpu::ComputePass<'_>, pipeline: &wgpu::ComputePipeline, width: u32, height: u32) {
        pass.set_pipeline(pipeline);
        pass.dispatch_workgroups(width.div_ceil(crate::gpu_types::TILE), height.div_ceil(crate::gpu_types::TILE), 1);
    }
}
