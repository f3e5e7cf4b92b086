//! The exported SPIR-V computes what the WGSL original computes.
//!
//! For every registered method and each of its presets, one batch of shading points (footprints
//! from 1e-4 to 0.3 UV per pixel, random frames of reference, directions over the hemisphere
//! and a few below it) is evaluated twice on the GPU:
//!  * WGSL original: `probe::run_method` (the library module composed as the renderer does),
//!    a probe body calling `method_prepare` / `method_eval`;
//!  * export: the exported `.spv` file's example kernel `glints_kernel`, with the material and
//!    parameters as uniforms and the method's textures at set 1, binding 2 + i.
//!
//! wgpu has no safe way to hand raw SPIR-V to the driver (passthrough is `unsafe`, which the
//! workspace forbids), so the file goes through `ShaderSource::SpirV`: naga reads the exported
//! binary back (spv-in) and wgpu rebuilds the pipeline from that. What is compared is therefore
//! what the exported words mean, bindings and all; `export.rs` runs `spirv-val` on the raw words.
//!
//! Would catch: a wrong binding or descriptor set in the export, a struct layout that differs
//! between the kernel and the host (Material, params, samples), a back-end option that changes
//! arithmetic, a kernel that does not call the method, or a method the export misses.

use glints_export::{SAMPLE_VEC4S, Target, export_method};
use glints_methods::{MaterialGpu, MethodInfo, ParamValues, methods};
use glints_render::{Gpu, GpuOptions, probe, resources};
use std::sync::{Arc, OnceLock};
use wgpu::util::DeviceExt;

fn gpu() -> Arc<Gpu> {
    static GPU: OnceLock<Arc<Gpu>> = OnceLock::new();
    GPU.get_or_init(|| Arc::new(Gpu::new(&GpuOptions::vulkan()).unwrap_or_else(|e| panic!("GPU tests need a Vulkan adapter and found none: {e}"))))
        .clone()
}

const MATERIAL: MaterialGpu = MaterialGpu {
    base_color: [0.9, 0.7, 0.3],
    metallic: 1.0,
    alpha: [0.3, 0.2],
    ndf: 0,
    diffuse: 0,
    f0_dielectric: 0.04,
    seed: 11,
    glints: 1,
    _pad: 0,
};

/// The probe body for the WGSL original: the example kernel's arithmetic over `probe_in`.
fn body() -> String {
    let m = MATERIAL;
    format!(
        "fn probe(i: u32) {{
    let b = {SAMPLE_VEC4S}u * i;
    let mat = Material(vec3f({:?}, {:?}, {:?}), {:?}, vec2f({:?}, {:?}), {}u, {}u, {:?}, {}u, {}u, 0u);
    let s = GlintSurface(probe_in[b].xy, probe_in[b].zw, probe_in[b + 1u].xy, probe_in[b + 2u].xyz, probe_in[b + 3u].xyz,
                         probe_in[b + 4u].xyz, probe_in[b + 1u].z, bitcast<u32>(probe_in[b + 1u].w), probe_in[b + 5u].xyz,
                         probe_in[b + 6u].xyz, probe_in[b + 7u].xyz, probe_in[b + 9u].xyz, probe_in[b + 10u], probe_in[b + 11u].xyz);
    let px = method_prepare(probe_params, s, mat);
    probe_out[i] = vec4f(method_eval(probe_params, px, mat, probe_in[b + 8u].xyz, probe_in[b + 9u].xyz), 1.0);
}}",
        m.base_color[0], m.base_color[1], m.base_color[2], m.metallic, m.alpha[0], m.alpha[1], m.ndf, m.diffuse, m.f0_dielectric, m.seed, m.glints
    )
}

/// Deterministic shading points, `SAMPLE_VEC4S` vec4s each (layout of `GlintsSample`).
fn samples(n: usize) -> Vec<[f32; 4]> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut rnd = move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((state >> 40) as f32) / (1u64 << 24) as f32
    };
    let mut v = Vec::new();
    for k in 0..n {
        // Footprint: 1e-4 .. 0.3 UV per pixel, random orientation and anisotropy up to 8.
        let size = 1e-4f32 * 3000f32.powf(rnd());
        let ang = rnd() * std::f32::consts::TAU;
        let aniso = 1.0 + 7.0 * rnd();
        let (c, s) = (ang.cos(), ang.sin());
        let dx = [c * size * aniso, s * size * aniso];
        let dy = [-s * size, c * size];
        let uv = [rnd() * 4.0 - 2.0, rnd() * 4.0 - 2.0];
        let seed = (rnd() * 65536.0) as u32;
        let dir = |rnd: &mut dyn FnMut() -> f32, below: bool| {
            let z = if below { -0.3 * rnd() } else { 0.02 + 0.98 * rnd() };
            let phi = rnd() * std::f32::consts::TAU;
            let r = (1.0 - z * z).max(0.0).sqrt();
            [r * phi.cos(), r * phi.sin(), z, 0.0]
        };
        // Every 16th light is below the horizon (the result must be 0 there, in both).
        let wi = dir(&mut rnd, k % 16 == 15);
        // Half of the views mirror the light (near the specular peak, where glints show).
        let wo = if k % 2 == 0 { [-wi[0], -wi[1], wi[2].abs().max(0.05), 0.0] } else { dir(&mut rnd, false) };
        let norm = |w: [f32; 4]| {
            let l = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
            [w[0] / l, w[1] / l, w[2] / l, 0.0]
        };
        let pos = [rnd() * 2.0 - 1.0, rnd() * 2.0 - 1.0, rnd() * 2.0 - 1.0, 0.0];
        v.extend_from_slice(&[
            [uv[0], uv[1], dx[0], dx[1]],
            [dy[0], dy[1], 1.0 + 9.0 * rnd(), f32::from_bits(seed)],
            pos,
            [size, 0.0, 0.0, 0.0],
            [0.0, size, 0.0, 0.0],
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            norm(wi),
            norm(wo),
            // Curvature: normal derivatives up to 0.05 per pixel (0 for every 4th point).
            if k % 4 == 0 { [0.0; 4] } else { [0.05 * (rnd() - 0.5), 0.05 * (rnd() - 0.5), 0.05 * (rnd() - 0.5), 0.05 * (rnd() - 0.5)] },
            // Normal-map slope covariance up to 0.02 per axis (0 for every 3rd point).
            if k % 3 == 0 { [0.0; 4] } else { let (vx, vy) = (0.02 * rnd(), 0.02 * rnd()); [vx, vy, 0.5 * (vx * vy).sqrt() * (rnd() - 0.5), 0.0] },
        ]);
    }
    v
}

/// Runs the exported SPIR-V's `glints_kernel` over `input`.
fn run_export(g: &Gpu, m: &MethodInfo, params: &ParamValues, input: &[[f32; 4]], count: usize) -> Vec<[f32; 4]> {
    let f = export_method(m, Target::Spirv).unwrap();
    let words: Vec<u32> = f.bytes.chunks_exact(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    let d = &g.device;
    let module = d.create_shader_module(wgpu::ShaderModuleDescriptor { label: Some("export spv"), source: wgpu::ShaderSource::SpirV(words.into()) });
    let buf = |label, contents: &[u8], usage| d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage });
    let samples = buf("samples", bytemuck::cast_slice(input), wgpu::BufferUsages::STORAGE);
    let size = (count * 16) as u64;
    let results = d.create_buffer(&wgpu::BufferDescriptor { label: Some("results"), size, usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC, mapped_at_creation: false });
    let material = buf("material", bytemuck::bytes_of(&MATERIAL), wgpu::BufferUsages::UNIFORM);
    let params = buf("params", &params.to_bytes(), wgpu::BufferUsages::UNIFORM);
    let read = d.create_buffer(&wgpu::BufferDescriptor { label: Some("read"), size, usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
    let entry = |binding, ty| wgpu::BindGroupLayoutEntry { binding, visibility: wgpu::ShaderStages::COMPUTE, ty: wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None }, count: None };
    let bgl0 = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("kernel"),
        entries: &[
            entry(0, wgpu::BufferBindingType::Storage { read_only: true }),
            entry(1, wgpu::BufferBindingType::Storage { read_only: false }),
            entry(2, wgpu::BufferBindingType::Uniform),
            entry(3, wgpu::BufferBindingType::Uniform),
        ],
    });
    let tex_entries: Vec<_> = m.resources.iter().enumerate().map(|(i, r)| resources::resource_entry(r, i, wgpu::ShaderStages::COMPUTE)).collect();
    let bgl1 = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("method"), entries: &tex_entries });
    let views = resources::method_views(g, m).unwrap();
    let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("kernel"), bind_group_layouts: &[Some(&bgl0), Some(&bgl1)], immediate_size: 0 });
    let pipeline = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor { label: Some("kernel"), layout: Some(&layout), module: &module, entry_point: Some(glints_export::KERNEL_ENTRY), compilation_options: Default::default(), cache: None });
    let bg0 = d.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("kernel"),
        layout: &bgl0,
        entries: &[
            wgpu::BindGroupEntry { binding: 0, resource: samples.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 1, resource: results.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 2, resource: material.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 3, resource: params.as_entire_binding() },
        ],
    });
    let e1: Vec<_> = views.iter().enumerate().map(|(i, v)| wgpu::BindGroupEntry { binding: resources::FIRST_RESOURCE_BINDING + i as u32, resource: wgpu::BindingResource::TextureView(v) }).collect();
    let bg1 = d.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("method"), layout: &bgl1, entries: &e1 });
    let mut enc = d.create_command_encoder(&Default::default());
    {
        let mut pass = enc.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bg0, &[]);
        pass.set_bind_group(1, &bg1, &[]);
        pass.dispatch_workgroups((count as u32).div_ceil(64), 1, 1);
    }
    enc.copy_buffer_to_buffer(&results, 0, &read, 0, size);
    g.queue.submit([enc.finish()]);
    read.slice(..).map_async(wgpu::MapMode::Read, |_| {});
    g.wait().unwrap();
    g.check(&format!("running the exported SPIR-V of {}", m.id)).unwrap();
    bytemuck::cast_slice(&glints_render::gpu::mapped(&read).unwrap()).to_vec()
}

#[test]
fn exported_spirv_matches_the_wgsl_original_for_every_method_and_preset() {
    let g = gpu();
    const N: usize = 512;
    let input = samples(N);
    for m in methods() {
        for preset in m.preset_names() {
            let params = m.preset(preset).unwrap();
            let want = probe::run_method(&g, m, &params, &body(), &input, N as u32, 1).unwrap();
            let got = run_export(&g, m, &params, &input, N);
            let (mut worst, mut nonzero) = (0.0f64, 0);
            for k in 0..N {
                for c in 0..3 {
                    let (a, b) = (want[k][c] as f64, got[k][c] as f64);
                    assert!(b.is_finite() && b >= 0.0, "{} {preset} sample {k}: export gave {b}", m.id);
                    // Same IR, same arithmetic: differences come from instruction order only.
                    let rel = (a - b).abs() / a.abs().max(b.abs()).max(1e-6);
                    worst = worst.max(rel);
                    assert!(rel <= 1e-4, "{} {preset} sample {k} channel {c}: WGSL {a}, exported SPIR-V {b}", m.id);
                    nonzero += usize::from(a > 0.0);
                }
                assert_eq!(got[k][3], 1.0, "{} {preset} sample {k}: the kernel did not write it", m.id);
            }
            // Not vacuous: most lights above the horizon reflect something (a quarter of that
            // where a preset leaves most cells empty: chermain2021's `authors`, relative area 0.025).
            let sparse = params.get("relative_area").is_some_and(|a| a < 0.5);
            let floor = if sparse { N / 4 } else { N };
            assert!(nonzero > floor, "{} {preset}: only {nonzero} non-zero channels of {}", m.id, 3 * N);
            eprintln!("{} {preset}: {N} samples, {nonzero} non-zero channels, worst relative difference {worst:.3e}", m.id);
        }
    }
}
