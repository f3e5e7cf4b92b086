//! The GPU context: adapter selection, device, error capture.
//!
//! Adapter order: discrete GPU first ("high performance"), then integrated, virtual, other and
//! last the software (CPU) adapter, so a machine without a GPU falls back to Mesa's lavapipe.
//! Within a type, native backends (Vulkan/Metal/DX12) come before GL. `--adapter` picks one by
//! index or by a case-insensitive part of its name. Tests request Vulkan explicitly
//! (`GLINTS_BACKEND=vulkan` or [`GpuOptions::vulkan`]) so Mesa's GL driver is never chosen by accident.

use crate::error::{Error, Result};
use std::sync::{Arc, Mutex};

#[derive(Clone, Debug, Default)]
pub struct GpuOptions {
    /// Backends to consider; `None` = all native ones (or `GLINTS_BACKEND` from the environment).
    pub backends: Option<wgpu::Backends>,
    /// Index or part of the name of the adapter to use.
    pub adapter: Option<String>,
}

impl GpuOptions {
    pub fn vulkan() -> Self {
        Self { backends: Some(wgpu::Backends::VULKAN), adapter: None }
    }

    /// Parses a backend name: vulkan, metal, dx12, gl, all.
    pub fn parse_backend(s: &str) -> Result<wgpu::Backends> {
        Ok(match s.to_ascii_lowercase().as_str() {
            "vulkan" | "vk" => wgpu::Backends::VULKAN,
            "metal" => wgpu::Backends::METAL,
            "dx12" | "d3d12" => wgpu::Backends::DX12,
            "gl" | "gles" | "opengl" => wgpu::Backends::GL,
            "all" => wgpu::Backends::all(),
            _ => return Err(Error::new(format!("backend `{s}` is unknown; use vulkan, metal, dx12, gl or all"))),
        })
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn resolved_backends(&self) -> Result<wgpu::Backends> {
        if let Some(b) = self.backends {
            return Ok(b);
        }
        match std::env::var("GLINTS_BACKEND") {
            Ok(s) if !s.is_empty() => Self::parse_backend(&s).map_err(|e| Error::new(format!("GLINTS_BACKEND: {e}"))),
            _ => Ok(wgpu::Backends::all()),
        }
    }
}

/// Where an adapter ranks (lower is preferred).
#[cfg(not(target_arch = "wasm32"))]
fn rank(info: &wgpu::AdapterInfo) -> (u8, u8) {
    let t = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    };
    let b = if info.backend == wgpu::Backend::Gl { 1 } else { 0 };
    (t, b)
}

/// The instance and its adapters, best first; an error when there are none.
#[cfg(not(target_arch = "wasm32"))]
fn sorted_adapters(opts: &GpuOptions) -> Result<(wgpu::Instance, Vec<wgpu::Adapter>)> {
    let backends = opts.resolved_backends()?;
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = backends;
    let instance = wgpu::Instance::new(desc);
    let mut adapters = pollster::block_on(instance.enumerate_adapters(backends));
    if adapters.is_empty() {
        return Err(Error::new(format!(
            "no GPU adapter found (backends: {backends:?}). Install a Vulkan driver — on a machine without a GPU, \
             Mesa's software driver: `apt-get install mesa-vulkan-drivers` (Debian/Ubuntu) — or choose other backends with --backend"
        )));
    }
    adapters.sort_by_key(|a| rank(&a.get_info()));
    Ok((instance, adapters))
}

/// Every adapter found, best first (what `--adapter N` indexes).
#[cfg(not(target_arch = "wasm32"))]
pub fn list_adapters(opts: &GpuOptions) -> Result<Vec<String>> {
    Ok(sorted_adapters(opts)?.1.iter().map(|a| describe(&a.get_info())).collect())
}

pub struct Gpu {
    pub instance: wgpu::Instance,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// GPU timestamp queries are available (else passes are timed on the CPU).
    pub timestamps: bool,
    errors: Arc<Mutex<Vec<String>>>,
}

impl Gpu {
    #[cfg(not(target_arch = "wasm32"))]
    pub fn new(opts: &GpuOptions) -> Result<Gpu> {
        let (instance, mut adapters) = sorted_adapters(opts)?;
        let adapter = match &opts.adapter {
            None => adapters.swap_remove(0),
            Some(want) => {
                let list = || adapters.iter().enumerate().map(|(i, a)| format!("  {i}: {}", describe(&a.get_info()))).collect::<Vec<_>>().join("\n");
                let idx = if let Ok(i) = want.parse::<usize>() {
                    (i < adapters.len()).then_some(i)
                } else {
                    adapters.iter().position(|a| a.get_info().name.to_lowercase().contains(&want.to_lowercase()))
                };
                match idx {
                    Some(i) => adapters.swap_remove(i),
                    None => return Err(Error::new(format!("--adapter `{want}` matches no adapter; the adapters here are:\n{}", list()))),
                }
            }
        };
        // The adapter's own limits: 4K readback buffers need more than the default 256 MiB.
        let limits = adapter.limits();
        pollster::block_on(Self::open(instance, adapter, limits))
    }

    /// The browser's WebGPU adapter (glints-web): there is one adapter, asked for with
    /// `requestAdapter` (high performance). The device gets the adapter's limits, as natively;
    /// WebGPU guarantees at least its defaults (128 MiB storage bindings, 8 storage buffers a
    /// stage), which the forward path fits at any size; the deferred path checks its buffers
    /// against the device's limits per frame (`check_deferred_size`) and says so when they do not fit.
    #[cfg(target_arch = "wasm32")]
    pub async fn new_web() -> Result<Gpu> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = wgpu::Backends::BROWSER_WEBGPU;
        let instance = wgpu::Instance::new(desc);
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions { power_preference: wgpu::PowerPreference::HighPerformance, ..Default::default() })
            .await
            .map_err(|e| Error::new(format!("this browser offers WebGPU but no adapter ({e}); enable hardware acceleration, or in Chrome try chrome://flags/#enable-unsafe-webgpu")))?;
        let limits = adapter.limits();
        Self::open(instance, adapter, limits).await
    }

    /// Opens the device on `adapter` with timestamps and the triangle index where offered.
    async fn open(instance: wgpu::Instance, adapter: wgpu::Adapter, limits: wgpu::Limits) -> Result<Gpu> {
        let info = adapter.get_info();
        let timestamps = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let mut features = wgpu::Features::empty();
        if timestamps {
            features |= wgpu::Features::TIMESTAMP_QUERY;
        }
        // The deferred path's visibility pass writes the triangle index (primitive_index).
        if adapter.features().contains(wgpu::Features::PRIMITIVE_INDEX) {
            features |= wgpu::Features::PRIMITIVE_INDEX;
        }
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("glints"),
                required_features: features,
                required_limits: limits,
                experimental_features: wgpu::ExperimentalFeatures::disabled(),
                memory_hints: wgpu::MemoryHints::Performance,
                trace: wgpu::Trace::Off,
            })
            .await
            .map_err(|e| Error::new(format!("adapter {}: cannot open a device ({e})", describe(&info))))?;
        let errors = Arc::new(Mutex::new(Vec::new()));
        let sink = errors.clone();
        // Validation errors become Err results (see `check`), never panics.
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            sink.lock().unwrap_or_else(|p| p.into_inner()).push(e.to_string());
        }));
        Ok(Gpu { instance, adapter, device, queue, info, timestamps, errors })
    }

    /// One line: name, type, backend, driver.
    pub fn describe(&self) -> String {
        describe(&self.info)
    }

    /// Returns the first GPU error recorded since the last call, as an internal error.
    pub fn check(&self, what: &str) -> Result<()> {
        let mut e = self.errors.lock().unwrap_or_else(|p| p.into_inner());
        if e.is_empty() {
            return Ok(());
        }
        let first = e.remove(0);
        e.clear();
        Err(Error::new(format!("GPU error while {what}: {first}")))
    }

    pub fn wait(&self) -> Result<()> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| Error::new(format!("waiting for the GPU failed: {e}")))
    }

    /// Compiles a WGSL module; a compile error is returned with the module's label.
    pub fn shader(&self, label: &str, source: &str) -> Result<wgpu::ShaderModule> {
        // Parse with naga first: its message carries line numbers, wgpu's error scope may not.
        if let Err(e) = naga::front::wgsl::parse_str(source) {
            return Err(Error::new(format!("shader `{label}` does not compile:\n{}", e.emit_to_string(source))));
        }
        let desc = wgpu::ShaderModuleDescriptor { label: Some(label), source: wgpu::ShaderSource::Wgsl(source.into()) };
        // In a browser an error scope resolves only when the page yields to its event loop, so
        // nothing can wait for it here: the browser's own compile errors reach the device's
        // error sink (`check`) and the console instead.
        #[cfg(target_arch = "wasm32")]
        return Ok(self.device.create_shader_module(desc));
        #[cfg(not(target_arch = "wasm32"))]
        {
            let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
            let m = self.device.create_shader_module(desc);
            if let Some(e) = pollster::block_on(scope.pop()) {
                return Err(Error::new(format!("shader `{label}` is invalid: {e}")));
            }
            Ok(m)
        }
    }
}

pub fn describe(info: &wgpu::AdapterInfo) -> String {
    let driver = if info.driver.is_empty() { String::new() } else { format!(", driver {} {}", info.driver, info.driver_info).trim_end().to_string() };
    format!("{} ({:?}, {:?}{})", info.name, info.device_type, info.backend, driver)
}

/// Copies a mapped buffer's bytes out and unmaps it.
pub fn mapped(buf: &wgpu::Buffer) -> Result<Vec<u8>> {
    let v = buf.slice(..).get_mapped_range().map_err(|e| Error::new(format!("reading a GPU buffer failed: {e}")))?.to_vec();
    buf.unmap();
    Ok(v)
}

/// Maps a MAP_READ buffer and returns its bytes without blocking: the browser build's readback
/// (the mapping completes when the page yields to its event loop, which awaiting does).
#[cfg(target_arch = "wasm32")]
pub async fn mapped_async(buf: &wgpu::Buffer) -> Result<Vec<u8>> {
    use std::cell::RefCell;
    use std::rc::Rc;
    use std::task::{Poll, Waker};
    type Slot = (Option<std::result::Result<(), wgpu::BufferAsyncError>>, Option<Waker>);
    let slot: Rc<RefCell<Slot>> = Rc::default();
    let s = slot.clone();
    buf.slice(..).map_async(wgpu::MapMode::Read, move |r| {
        let mut s = s.borrow_mut();
        s.0 = Some(r);
        if let Some(w) = s.1.take() {
            w.wake();
        }
    });
    let r = std::future::poll_fn(|cx| {
        let mut s = slot.borrow_mut();
        match s.0.take() {
            Some(r) => Poll::Ready(r),
            None => {
                s.1 = Some(cx.waker().clone());
                Poll::Pending
            }
        }
    })
    .await;
    r.map_err(|e| Error::new(format!("reading a GPU buffer failed: {e}")))?;
    mapped(buf)
}
