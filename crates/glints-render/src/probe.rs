//! Probe kernels: run a real WGSL function of the library over a grid of inputs on the GPU
//! and read the results back. This tests the shader code itself, not a copy of it.
//!
//! The probe body is WGSL defining `fn probe(i: u32)`, which reads `probe_in` (an array of
//! vec4f, the caller's layout) and writes `probe_out`. It is composed after the common files
//! (and, with [`run_method`], after a method's module and adapter).

use crate::error::{Error, Result};
use crate::gpu::Gpu;
use glints_methods::MethodInfo;
use wgpu::util::DeviceExt;

const HARNESS: &str = "
@group(0) @binding(0) var<storage, read> probe_in: array<vec4f>;
@group(0) @binding(1) var<storage, read_write> probe_out: array<vec4f>;
@group(0) @binding(2) var<uniform> probe_count: vec4u;
";

const ENTRY: &str = "
@compute @workgroup_size(64)
fn probe_main(@builtin(global_invocation_id) id: vec3u) {
    let i = id.x + id.y * 65535u * 64u;
    if i < probe_count.x { probe(i); }
}
";

/// Runs `body` over `count` items; `input` is any vec4 array; returns `count * out_per_item` vec4s.
pub fn run(gpu: &Gpu, prelude: &str, body: &str, input: &[[f32; 4]], count: u32, out_per_item: u32) -> Result<Vec<[f32; 4]>> {
    let src = format!("{prelude}\n{HARNESS}\n{body}\n{ENTRY}");
    let module = gpu.shader("probe", &src)?;
    let d = &gpu.device;
    let input: Vec<[f32; 4]> = if input.is_empty() { vec![[0.0; 4]] } else { input.to_vec() };
    let inb = d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("probe in"), contents: bytemuck::cast_slice(&input), usage: wgpu::BufferUsages::STORAGE });
    let out_size = u64::from(count.max(1)) * u64::from(out_per_item.max(1)) * 16;
    let outb = d.create_buffer(&wgpu::BufferDescriptor { label: Some("probe out"), size: out_size, usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC, mapped_at_creation: false });
    let cnt = d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("probe count"), contents: bytemuck::cast_slice(&[count, 0, 0, 0]), usage: wgpu::BufferUsages::UNIFORM });
    let read = d.create_buffer(&wgpu::BufferDescriptor { label: Some("probe read"), size: out_size, usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
    let pipeline = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor { label: Some("probe"), layout: None, module: &module, entry_point: Some("probe_main"), compilation_options: Default::default(), cache: None });
    let bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("probe"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry { binding: 0, resource: inb.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 1, resource: outb.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 2, resource: cnt.as_entire_binding() },
        ],
    });
    let mut enc = d.create_command_encoder(&Default::default());
    {
        let mut pass = enc.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bg, &[]);
        let groups = count.div_ceil(64).max(1);
        pass.dispatch_workgroups(groups.min(65535), groups.div_ceil(65535), 1);
    }
    enc.copy_buffer_to_buffer(&outb, 0, &read, 0, out_size);
    gpu.queue.submit([enc.finish()]);
    read.slice(..).map_async(wgpu::MapMode::Read, |_| {});
    gpu.wait()?;
    gpu.check("running a probe kernel").map_err(|e| Error::new(format!("{e}\n--- probe source ---\n{body}")))?;
    let out: Vec<[f32; 4]> = bytemuck::cast_slice(&crate::gpu::mapped(&read)?).to_vec();
    Ok(out)
}

/// A probe over the common files only (microfacet, hash, frame conventions).
pub fn run_common(gpu: &Gpu, body: &str, input: &[[f32; 4]], count: u32, out_per_item: u32) -> Result<Vec<[f32; 4]>> {
    run(gpu, &glints_methods::shaders::common(), body, input, count, out_per_item)
}

/// A probe over a method's module: `method_prepare` / `method_eval` are callable.
pub fn run_method(gpu: &Gpu, m: &MethodInfo, body: &str, input: &[[f32; 4]], count: u32, out_per_item: u32) -> Result<Vec<[f32; 4]>> {
    let prelude = format!("{}\n{}\n{}", glints_methods::shaders::common(), m.wgsl, glints_methods::shaders::adapter(m));
    run(gpu, &prelude, body, input, count, out_per_item)
}
