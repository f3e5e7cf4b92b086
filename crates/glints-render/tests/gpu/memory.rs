//! Resident memory over many frames (issue 15): the deferred path on the night scene stays
//! flat, and a plain-wgpu reproducer of what made it grow on Mesa lavapipe 22.3.
//!
//! Resident memory is a property of the whole process, and this binary's other tests allocate
//! in parallel threads; so each measurement runs in a child process (this test binary again,
//! one `#[ignore]`d test selected by name, with `GLINTS_MEMORY_CHILD` set), which prints its
//! `VmRSS` readings on stdout for the parent to compare.

use std::process::Command;

const CHILD_ENV: &str = "GLINTS_MEMORY_CHILD";

/// The process's resident memory in kB (`glints_render::resident_kb`; these tests need Linux).
fn resident_kb() -> u64 {
    glints_render::resident_kb().expect("a VmRSS line in /proc/self/status (these tests need Linux)")
}

/// Runs the ignored test `name` of this binary in a child process (argument `arg` in
/// `GLINTS_MEMORY_CHILD`), returns its `rss <frame> <kB>` readings.
fn child_readings(name: &str, arg: &str) -> Vec<(u64, u64)> {
    let exe = std::env::current_exe().expect("the test binary's path");
    let out = Command::new(exe)
        .args([name, "--exact", "--ignored", "--nocapture", "--test-threads=1"])
        .env(CHILD_ENV, arg)
        .output()
        .expect("running the test binary again as the measuring child");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "child {name} ({arg}) failed: {}\nstdout:\n{stdout}\nstderr:\n{}", out.status, String::from_utf8_lossy(&out.stderr));
    let readings: Vec<(u64, u64)> = stdout
        .lines()
        // The harness's `test ... ` line may precede a reading on the same line.
        .filter_map(|l| l.find("rss ").map(|i| &l[i + 4..]))
        .filter_map(|l| l.split_once(' ').and_then(|(f, k)| Some((f.parse().ok()?, k.parse().ok()?))))
        .collect();
    assert!(readings.len() >= 2, "child {name} ({arg}) printed {} readings, not 2:\n{stdout}", readings.len());
    readings
}

/// Percent change from the first reading to the last.
fn change_percent(r: &[(u64, u64)]) -> f64 {
    let (k0, k1) = (r[0].1 as f64, r[r.len() - 1].1 as f64);
    100.0 * (k1 - k0) / k0
}

/// Readings per window of [`floor_change_percent`].
const WINDOW: usize = 5;

/// The change of the floor of resident memory, in percent: the least of the last WINDOW
/// readings against the least of the first WINDOW. Resident memory swings from frame to frame
/// (here, after the fix: ±2 % every frame, and once +30 MB for one frame, 164 420 kB at frame
/// 36 between 132 908 kB at 35 and 134 160 kB at 37), so two single readings can differ by
/// more than 5 % without any growth; memory kept from frame to frame raises the floor.
fn floor_change_percent(r: &[(u64, u64)]) -> f64 {
    let floor = |w: &[(u64, u64)]| w.iter().map(|x| x.1).min().unwrap_or(0) as f64;
    let (k0, k1) = (floor(&r[..WINDOW]), floor(&r[r.len() - WINDOW..]));
    100.0 * (k1 - k0) / k0
}

/// Deferred frames of the night scene (135 lights, every frame's camera another point of the
/// scenario-3 loop), resident memory read after every frame from FRAMES / 4 on, and the image
/// size. Measured on lavapipe (Mesa 22.3.6) before the fix: 190 764 kB after frame 10,
/// 302 508 kB after frame 40 (+58.6 %); after: a floor within 1 % (see
/// [`floor_change_percent`]). The size is small so that the run stays well under 2 minutes on
/// lavapipe (17 s here after the fix, 400 s before).
const FRAMES: u32 = 40;
const SIZE: (u32, u32) = (128, 72);

#[test]
fn deferred_frames_keep_resident_memory_flat() {
    let r = child_readings("gpu::memory::deferred_frames_child", "deferred");
    assert!(r.len() >= 2 * WINDOW, "{} readings, fewer than two windows of {WINDOW}", r.len());
    let (change, floor) = (change_percent(&r), floor_change_percent(&r));
    let (first, last) = (r[0], r[r.len() - 1]);
    eprintln!("deferred night {}x{}: resident memory {} kB after frame {}, {} kB after frame {} ({change:+.2} %); floor of frames {}-{} to {}-{}: {floor:+.2} %", SIZE.0, SIZE.1, first.1, first.0, last.1, last.0, first.0, r[WINDOW - 1].0, r[r.len() - WINDOW].0, last.0);
    assert!(floor.abs() < 5.0, "the floor of resident memory changed by {floor:+.2} % from frames {}-{} to {}-{} of the deferred path ({change:+.2} % first to last; readings {r:?}); issue 15: a lighting pipeline that reads a uniform buffer is recompiled on every bind by Mesa lavapipe 22.3", first.0, r[WINDOW - 1].0, r[r.len() - WINDOW].0, last.0);
}

#[test]
#[ignore = "the measuring child of deferred_frames_keep_resident_memory_flat (own process)"]
fn deferred_frames_child() {
    assert!(std::env::var_os(CHILD_ENV).is_some(), "run by deferred_frames_keep_resident_memory_flat, which sets {CHILD_ENV}");
    let r = super::support::renderer();
    let none = &glints_methods::methods()[0];
    let scene = glints_render::night::night_scene(none);
    let mut gs = r.upload(&scene).expect("night scene uploads");
    let t = glints_render::Targets::new(&r.gpu, SIZE.0, SIZE.1).expect("targets");
    let settings = glints_render::FrameSettings { path: glints_render::ShadingPath::Deferred, ..Default::default() };
    for i in 1..=FRAMES {
        // The scenario-3 camera loop (31 s) in FRAMES steps, as `glints bench` walks it.
        gs.scene.camera = glints_render::night::night_camera(31.0 * i as f32 / FRAMES as f32);
        r.render(&gs, &t, &settings).expect("a deferred frame");
        if i >= FRAMES / 4 {
            println!("rss {i} {}", resident_kb());
        }
    }
}

// --- The reproducer: plain wgpu, one small compute pipeline bound and dispatched per submit.

/// A compute module whose one branch is decided by `p.mode`, read from a uniform buffer
/// (`uniform`) or a read-only storage buffer. The first branch is a long chain of arithmetic
/// (so that folding `p.mode` removes most of the shader), the other a single operation.
fn reproducer_wgsl(uniform: bool) -> String {
    let space = if uniform { "uniform" } else { "storage, read" };
    let mut chain = String::new();
    for k in 0..120 {
        chain.push_str(&format!("        x = fract(sin(x * {}.1 + y) * 43758.5) + cos(y * {k}.3);\n        y = y * 0.9 + x * x;\n", k + 1));
    }
    format!(
        "struct P {{ mode: u32, a: u32, b: u32, c: u32 }}\n\
         @group(0) @binding(0) var<{space}> p: P;\n\
         @group(0) @binding(1) var<storage, read_write> out: array<f32>;\n\
         @compute @workgroup_size(64)\n\
         fn main(@builtin(global_invocation_id) g: vec3u) {{\n\
             var x = f32(g.x);\n\
             var y = f32(g.x) * 0.5;\n\
             if p.mode == 0u {{\n{chain}    }} else {{\n        x = x + y;\n    }}\n\
             out[g.x] = x + y;\n\
         }}\n"
    )
}

/// Submits of the reproducer, each one pass that binds the pipeline and dispatches once;
/// resident memory is read after submit SUBMITS / 4 and SUBMITS.
const SUBMITS: u32 = 200;

#[test]
#[ignore = "the measuring child of lavapipe_recompiles_uniform_branches (own process)"]
fn reproducer_child() {
    let kind = std::env::var(CHILD_ENV).unwrap_or_else(|_| panic!("run by lavapipe_recompiles_uniform_branches, which sets {CHILD_ENV}"));
    let uniform = kind == "uniform";
    let gpu = super::support::gpu();
    let d = &gpu.device;
    let module = d.create_shader_module(wgpu::ShaderModuleDescriptor { label: Some("reproducer"), source: wgpu::ShaderSource::Wgsl(reproducer_wgsl(uniform).into()) });
    let buf_ty = if uniform { wgpu::BufferBindingType::Uniform } else { wgpu::BufferBindingType::Storage { read_only: true } };
    let entry = |binding, ty| wgpu::BindGroupLayoutEntry { binding, visibility: wgpu::ShaderStages::COMPUTE, ty: wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None }, count: None };
    let bgl = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: None, entries: &[entry(0, buf_ty), entry(1, wgpu::BufferBindingType::Storage { read_only: false })] });
    let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: None, bind_group_layouts: &[Some(&bgl)], immediate_size: 0 });
    let pipeline = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor { label: None, layout: Some(&layout), module: &module, entry_point: Some("main"), compilation_options: Default::default(), cache: None });
    use wgpu::util::DeviceExt;
    let usage = if uniform { wgpu::BufferUsages::UNIFORM } else { wgpu::BufferUsages::STORAGE };
    // mode 1: the short branch, so folding the value removes the long one.
    let params = d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: None, contents: bytemuck::cast_slice(&[1u32, 0, 0, 0]), usage });
    let out = d.create_buffer(&wgpu::BufferDescriptor { label: None, size: 64 * 4, usage: wgpu::BufferUsages::STORAGE, mapped_at_creation: false });
    let bg = d.create_bind_group(&wgpu::BindGroupDescriptor { label: None, layout: &bgl, entries: &[wgpu::BindGroupEntry { binding: 0, resource: params.as_entire_binding() }, wgpu::BindGroupEntry { binding: 1, resource: out.as_entire_binding() }] });
    for i in 1..=SUBMITS {
        let mut enc = d.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bg, &[]);
            pass.dispatch_workgroups(1, 1, 1);
        }
        gpu.queue.submit([enc.finish()]);
        d.poll(wgpu::PollType::wait_indefinitely()).expect("the submit completes");
        if i == SUBMITS / 4 || i == SUBMITS {
            println!("rss {i} {}", resident_kb());
        }
    }
}

/// The cause of issue 15 shown with plain wgpu: on Mesa lavapipe 22.3 a compute pipeline whose
/// branch is decided by a uniform-buffer value grows resident memory on every bind (the
/// driver compiles a variant with the value folded in, and keeps it), the same pipeline
/// reading the value from a storage buffer does not. Driver-specific (a later Mesa, or
/// another driver, may behave otherwise), so not run by default:
/// `cargo test --test gpu lavapipe_recompiles -- --ignored --nocapture` (docs/lavapipe.md).
#[test]
#[ignore = "characterizes Mesa lavapipe 22.3 (docs/lavapipe.md); run with --ignored"]
fn lavapipe_recompiles_uniform_branches() {
    let u = child_readings("gpu::memory::reproducer_child", "uniform");
    let s = child_readings("gpu::memory::reproducer_child", "storage");
    let (cu, cs) = (change_percent(&u), change_percent(&s));
    eprintln!("reproducer, {SUBMITS} submits: uniform branch {} -> {} kB ({cu:+.2} %), storage branch {} -> {} kB ({cs:+.2} %)", u[0].1, u[1].1, s[0].1, s[1].1);
    assert!(cs.abs() < 5.0, "the storage-buffer variant changed resident memory by {cs:+.2} %");
    assert!(cu > 2.0 * cs.abs().max(1.0), "the uniform-buffer variant grew by only {cu:+.2} % (storage {cs:+.2} %): this driver does not recompile per bind");
}
