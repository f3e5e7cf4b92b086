//! Probe kernels: run a real WGSL function of the library over a grid of inputs on the GPU
//! and read the results back. This tests the shader code itself, not a copy of it.
//!
//! The probe body is WGSL defining `fn probe(i: u32)`, which reads `probe_in` (an array of
//! vec4f, the caller's layout) and writes `probe_out`. It is composed after the common files
//! (and, with [`run_method`], after a method's module and adapter).

use crate::error::{Error, Result};
use crate::gpu::Gpu;
use glints_methods::{MethodInfo, ParamValues};
use wgpu::util::DeviceExt;

/// The bindings every probe kernel declares (group 0): input, output, count (x = items,
/// y = a caller's salt). With a method, `probe_params: MethodParams` is binding 3 and the LTC
/// table of area lights binding 4 (`shaders::LTC_BINDING_KERNEL`, declared by `method_module`).
pub const HARNESS: &str = "
@group(0) @binding(0) var<storage, read> probe_in: array<vec4f>;
@group(0) @binding(1) var<storage, read_write> probe_out: array<vec4f>;
@group(0) @binding(2) var<uniform> probe_count: vec4u;
";

/// The entry point every probe kernel ends with: `probe(i)` for each of `probe_count.x` items.
pub const ENTRY: &str = "
@compute @workgroup_size(64)
fn probe_main(@builtin(global_invocation_id) id: vec3u) {
    let i = id.x + id.y * 65535u * 64u;
    if i < probe_count.x { probe(i); }
}
";

/// Declaration of the method parameter uniform of a kernel built with a method.
pub const PARAMS_DECL: &str = "@group(0) @binding(3) var<uniform> probe_params: MethodParams;\n";

/// A compiled probe kernel: WGSL that declares [`HARNESS`] (and [`PARAMS_DECL`] with a method)
/// and ends with [`ENTRY`], with the method's parameter uniform and textures bound as the
/// renderer binds them. Built once, dispatched as often as needed (`glints quality` runs the
/// same kernel over many chunks of records).
pub struct ProbeKernel {
    pipeline: wgpu::ComputePipeline,
    bgl0: wgpu::BindGroupLayout,
    params: Option<wgpu::Buffer>,
    ltc: Option<wgpu::TextureView>,
    bg1: Option<wgpu::BindGroup>,
    _views: Vec<wgpu::TextureView>,
}

impl ProbeKernel {
    pub fn new(gpu: &Gpu, src: &str, method: Option<(&MethodInfo, &ParamValues)>) -> Result<Self> {
        Self::new_with_env(gpu, src, method, None)
    }

    /// [`ProbeKernel::new`] with an environment's shading textures bound in group 1 after the
    /// method's resources, as the renderer binds them (`env_gpu::env_entries`; the WGSL is
    /// `renderer::probe_env_source`). Needs a method (the bindings follow its resources).
    pub fn new_with_env(gpu: &Gpu, src: &str, method: Option<(&MethodInfo, &ParamValues)>, env: Option<&crate::env_gpu::EnvGpu>) -> Result<Self> {
        if env.is_some() && method.is_none() {
            return Err(Error::new("a probe kernel with an environment needs a method (its textures follow the method's resources)"));
        }
        let module = gpu.shader("probe", src)?;
        let d = &gpu.device;
        let storage = |binding, read_only| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Storage { read_only }, has_dynamic_offset: false, min_binding_size: None },
            count: None,
        };
        let uniform = |binding| wgpu::BindGroupLayoutEntry { binding, visibility: wgpu::ShaderStages::COMPUTE, ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, min_binding_size: None }, count: None };
        let mut entries0 = vec![storage(0, true), storage(1, false), uniform(2)];
        if method.is_some() {
            entries0.push(uniform(3));
            entries0.push(crate::resources::ltc_entry(glints_methods::shaders::LTC_BINDING_KERNEL.1, wgpu::ShaderStages::COMPUTE));
        }
        let ltc = match method {
            Some(_) => Some(crate::resources::ltc_view(gpu)?),
            None => None,
        };
        let bgl0 = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("probe"), entries: &entries0 });
        let params = method.map(|(_, v)| d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("probe params"), contents: &v.to_bytes(), usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST }));
        // Group 1: the method's precomputed textures, at the bindings the renderer uses.
        let env_layout = match (method, env) {
            (Some((m, _)), Some(_)) => crate::env_gpu::env_entries(m, wgpu::ShaderStages::COMPUTE),
            _ => Vec::new(),
        };
        let (bgl1, views) = match method {
            Some((m, _)) if !m.resources.is_empty() || !env_layout.is_empty() => {
                let mut entries: Vec<_> = m.resources.iter().enumerate().map(|(i, r)| crate::resources::resource_entry(r, i, wgpu::ShaderStages::COMPUTE)).collect();
                entries.extend(env_layout.iter().cloned());
                (Some(d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("probe method"), entries: &entries })), crate::resources::method_views(gpu, m)?)
            }
            _ => (None, Vec::new()),
        };
        let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("probe"), bind_group_layouts: &[Some(&bgl0), bgl1.as_ref()], immediate_size: 0 });
        let pipeline = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor { label: Some("probe"), layout: Some(&layout), module: &module, entry_point: Some("probe_main"), compilation_options: Default::default(), cache: None });
        let bg1 = bgl1.as_ref().map(|l| {
            let mut entries: Vec<_> = views.iter().enumerate().map(|(i, v)| wgpu::BindGroupEntry { binding: crate::resources::FIRST_RESOURCE_BINDING + i as u32, resource: wgpu::BindingResource::TextureView(v) }).collect();
            if let (Some((m, _)), Some(e)) = (method, env) {
                entries.extend(e.entries(m));
            }
            d.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("probe method"), layout: l, entries: &entries })
        });
        gpu.check("building a probe kernel")?;
        Ok(Self { pipeline, bgl0, params, ltc, bg1, _views: views })
    }

    /// Replaces the method parameters (`probe_params`) of a method kernel for the next
    /// dispatches: one compiled kernel serves a sweep over parameter sets.
    pub fn set_params(&self, gpu: &Gpu, v: &ParamValues) -> Result<()> {
        let b = self.params.as_ref().ok_or_else(|| Error::new("set_params on a probe kernel without a method (build it with probe::method_kernel)"))?;
        let bytes = v.to_bytes();
        if bytes.len() as u64 != b.size() {
            return Err(Error::new(format!("set_params: {} bytes of parameters for a {}-byte uniform (values of another method?)", bytes.len(), b.size())));
        }
        gpu.queue.write_buffer(b, 0, &bytes);
        Ok(())
    }

    /// Runs the kernel over `count` items (`probe_count = (count, salt)`); `input` is any vec4
    /// array (may be empty); returns `count * out_per_item` vec4s.
    pub fn dispatch(&self, gpu: &Gpu, input: &[[f32; 4]], count: u32, out_per_item: u32, salt: u32) -> Result<Vec<[f32; 4]>> {
        let d = &gpu.device;
        let input: &[[f32; 4]] = if input.is_empty() { &[[0.0; 4]] } else { input };
        let out_size = u64::from(count.max(1)) * u64::from(out_per_item.max(1)) * 16;
        let lim = d.limits().max_storage_buffer_binding_size;
        let in_bytes = std::mem::size_of_val(input) as u64;
        if in_bytes > lim || out_size > lim {
            return Err(Error::new(format!("a probe kernel's buffer ({} MB) exceeds this adapter's storage binding limit ({} MB); use fewer items per run", in_bytes.max(out_size) >> 20, lim >> 20)));
        }
        let inb = d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("probe in"), contents: bytemuck::cast_slice(input), usage: wgpu::BufferUsages::STORAGE });
        let outb = d.create_buffer(&wgpu::BufferDescriptor { label: Some("probe out"), size: out_size, usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC, mapped_at_creation: false });
        let cnt = d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("probe count"), contents: bytemuck::cast_slice(&[count, salt, 0, 0]), usage: wgpu::BufferUsages::UNIFORM });
        let read = d.create_buffer(&wgpu::BufferDescriptor { label: Some("probe read"), size: out_size, usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
        let mut e0 = vec![
            wgpu::BindGroupEntry { binding: 0, resource: inb.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 1, resource: outb.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 2, resource: cnt.as_entire_binding() },
        ];
        if let Some(b) = &self.params {
            e0.push(wgpu::BindGroupEntry { binding: 3, resource: b.as_entire_binding() });
        }
        if let Some(v) = &self.ltc {
            e0.push(wgpu::BindGroupEntry { binding: glints_methods::shaders::LTC_BINDING_KERNEL.1, resource: wgpu::BindingResource::TextureView(v) });
        }
        let bg = d.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("probe"), layout: &self.bgl0, entries: &e0 });
        let mut enc = d.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bg, &[]);
            if let Some(b) = &self.bg1 {
                pass.set_bind_group(1, b, &[]);
            }
            let groups = count.div_ceil(64).max(1);
            pass.dispatch_workgroups(groups.min(65535), groups.div_ceil(65535), 1);
        }
        enc.copy_buffer_to_buffer(&outb, 0, &read, 0, out_size);
        gpu.queue.submit([enc.finish()]);
        read.slice(..).map_async(wgpu::MapMode::Read, |_| {});
        gpu.wait()?;
        gpu.check("running a probe kernel")?;
        Ok(bytemuck::cast_slice(&crate::gpu::mapped(&read)?).to_vec())
    }
}

/// Runs `body` over `count` items; `input` is any vec4 array; returns `count * out_per_item` vec4s.
pub fn run(gpu: &Gpu, prelude: &str, body: &str, input: &[[f32; 4]], count: u32, out_per_item: u32) -> Result<Vec<[f32; 4]>> {
    run_with(gpu, None, prelude, body, input, count, out_per_item)
}

fn run_with(gpu: &Gpu, method: Option<(&MethodInfo, &ParamValues)>, prelude: &str, body: &str, input: &[[f32; 4]], count: u32, out_per_item: u32) -> Result<Vec<[f32; 4]>> {
    let params_decl = if method.is_some() { PARAMS_DECL } else { "" };
    let src = format!("{prelude}\n{HARNESS}\n{params_decl}{body}\n{ENTRY}");
    let with_body = |e: Error| Error::new(format!("{e}\n--- probe source ---\n{body}"));
    ProbeKernel::new(gpu, &src, method).map_err(with_body)?.dispatch(gpu, input, count, out_per_item, 0).map_err(with_body)
}

/// A probe over the common files only (microfacet, hash, frame conventions).
pub fn run_common(gpu: &Gpu, body: &str, input: &[[f32; 4]], count: u32, out_per_item: u32) -> Result<Vec<[f32; 4]>> {
    run(gpu, &glints_methods::shaders::common(), body, input, count, out_per_item)
}

/// A probe over a method's module: `method_prepare` / `method_eval` are callable, the
/// method's textures are bound as the renderer binds them, and `params` is the uniform
/// `probe_params: MethodParams`.
pub fn run_method(gpu: &Gpu, m: &MethodInfo, params: &ParamValues, body: &str, input: &[[f32; 4]], count: u32, out_per_item: u32) -> Result<Vec<[f32; 4]>> {
    run_with(gpu, Some((m, params)), &method_prelude(m), body, input, count, out_per_item)
}

/// The method's module with the kernels' LTC binding (what every method probe starts with).
pub fn method_prelude(m: &MethodInfo) -> String {
    glints_methods::shaders::method_module(m, glints_methods::shaders::LTC_BINDING_KERNEL)
}

/// The kernel of [`run_method`], compiled once: dispatch it as often as needed, with
/// [`ProbeKernel::set_params`] between dispatches to sweep parameter sets.
pub fn method_kernel(gpu: &Gpu, m: &MethodInfo, params: &ParamValues, body: &str) -> Result<ProbeKernel> {
    let src = format!("{}\n{HARNESS}\n{PARAMS_DECL}{body}\n{ENTRY}", method_prelude(m));
    ProbeKernel::new(gpu, &src, Some((m, params))).map_err(|e| Error::new(format!("{e}\n--- probe source ---\n{body}")))
}
