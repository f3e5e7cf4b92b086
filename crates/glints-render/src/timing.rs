//! Per-pass GPU timing: timestamp queries where the adapter has them, else CPU wall time
//! around each pass submitted alone (an upper bound that includes submission overhead).
//!
//! In a browser (wasm32) nothing may block on the GPU: a frame's timestamps are copied to the
//! read buffer and mapped in the background, and `run` returns the times of the last frame whose
//! mapping has completed (usually one or two frames old; none yet on the first frames). While a
//! mapping is in flight the next frames still write and resolve their timestamps but skip the
//! copy. Without timestamp queries the browser build reports no times (CPU wall time around a
//! submission that does not wait would say nothing).

use crate::error::{Error, Result};
use crate::gpu::Gpu;

/// Time of one pass in milliseconds.
#[derive(Clone, Debug, PartialEq)]
pub struct PassTime {
    pub pass: &'static str,
    pub ms: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimingSource {
    GpuTimestamps,
    CpuFallback,
}

pub const MAX_PASSES: u32 = 8;

/// One pass: records its commands into the encoder, with the timer's writes for slot `i`.
pub type PassFn<'a> = &'a dyn Fn(&mut wgpu::CommandEncoder, &Timer, u32);

pub struct Timer {
    queries: Option<(wgpu::QuerySet, wgpu::Buffer, wgpu::Buffer)>,
    #[cfg(target_arch = "wasm32")]
    web: std::rc::Rc<std::cell::RefCell<WebTimes>>,
}

/// The browser build's timestamps in flight and the last ones read.
#[cfg(target_arch = "wasm32")]
#[derive(Default)]
struct WebTimes {
    in_flight: bool,
    last: Vec<PassTime>,
}

impl Timer {
    pub fn new(gpu: &Gpu) -> Self {
        if !gpu.timestamps || std::env::var_os("GLINTS_CPU_TIMING").is_some() {
            return Self { queries: None, #[cfg(target_arch = "wasm32")] web: Default::default() };
        }
        let n = 2 * MAX_PASSES;
        let set = gpu.device.create_query_set(&wgpu::QuerySetDescriptor { label: Some("pass timestamps"), ty: wgpu::QueryType::Timestamp, count: n });
        let size = u64::from(n) * 8;
        let resolve = gpu.device.create_buffer(&wgpu::BufferDescriptor { label: Some("timestamp resolve"), size, usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC, mapped_at_creation: false });
        let read = gpu.device.create_buffer(&wgpu::BufferDescriptor { label: Some("timestamp read"), size, usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
        Self { queries: Some((set, resolve, read)), #[cfg(target_arch = "wasm32")] web: Default::default() }
    }

    pub fn source(&self) -> TimingSource {
        if self.queries.is_some() { TimingSource::GpuTimestamps } else { TimingSource::CpuFallback }
    }

    /// Timestamp writes for pass number `i` (None on the CPU fallback).
    pub fn render_writes(&self, i: u32) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        self.queries.as_ref().map(|(set, _, _)| wgpu::RenderPassTimestampWrites { query_set: set, beginning_of_pass_write_index: Some(2 * i), end_of_pass_write_index: Some(2 * i + 1) })
    }

    pub fn compute_writes(&self, i: u32) -> Option<wgpu::ComputePassTimestampWrites<'_>> {
        self.queries.as_ref().map(|(set, _, _)| wgpu::ComputePassTimestampWrites { query_set: set, beginning_of_pass_write_index: Some(2 * i), end_of_pass_write_index: Some(2 * i + 1) })
    }

    /// Runs the passes (each a closure recording into an encoder), returns their times: in a
    /// browser those of the last frame whose timestamps have been read back (see the module doc).
    #[cfg(target_arch = "wasm32")]
    pub fn run(&self, gpu: &Gpu, passes: &[(&'static str, PassFn<'_>)]) -> Result<Vec<PassTime>> {
        assert!(passes.len() as u32 <= MAX_PASSES);
        let mut enc = gpu.device.create_command_encoder(&Default::default());
        for (i, (_, record)) in passes.iter().enumerate() {
            record(&mut enc, self, i as u32);
        }
        let Some((set, resolve, read)) = &self.queries else {
            gpu.queue.submit([enc.finish()]);
            gpu.check("rendering")?;
            return Ok(Vec::new());
        };
        let n = 2 * passes.len() as u32;
        enc.resolve_query_set(set, 0..n, resolve, 0);
        let copy = !self.web.borrow().in_flight;
        if copy {
            enc.copy_buffer_to_buffer(resolve, 0, read, 0, u64::from(n) * 8);
        }
        gpu.queue.submit([enc.finish()]);
        if copy {
            self.web.borrow_mut().in_flight = true;
            let names: Vec<&'static str> = passes.iter().map(|(name, _)| *name).collect();
            let period = f64::from(gpu.queue.get_timestamp_period());
            let (web, buf) = (self.web.clone(), read.clone());
            read.slice(..).map_async(wgpu::MapMode::Read, move |r| {
                let mut w = web.borrow_mut();
                w.in_flight = false;
                if r.is_err() {
                    return;
                }
                if let Ok(bytes) = crate::gpu::mapped(&buf) {
                    let ticks: &[u64] = bytemuck::cast_slice(&bytes[..names.len() * 16]);
                    w.last = names.iter().enumerate().map(|(i, name)| PassTime { pass: name, ms: ticks[2 * i + 1].wrapping_sub(ticks[2 * i]) as f64 * period * 1e-6 }).collect();
                }
            });
        }
        gpu.check("rendering")?;
        Ok(self.web.borrow().last.clone())
    }

    /// Runs the passes (each a closure recording into an encoder), returns their times.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn run(&self, gpu: &Gpu, passes: &[(&'static str, PassFn<'_>)]) -> Result<Vec<PassTime>> {
        assert!(passes.len() as u32 <= MAX_PASSES);
        match &self.queries {
            Some((set, resolve, read)) => {
                let mut enc = gpu.device.create_command_encoder(&Default::default());
                for (i, (_, record)) in passes.iter().enumerate() {
                    record(&mut enc, self, i as u32);
                }
                let n = 2 * passes.len() as u32;
                enc.resolve_query_set(set, 0..n, resolve, 0);
                enc.copy_buffer_to_buffer(resolve, 0, read, 0, u64::from(n) * 8);
                gpu.queue.submit([enc.finish()]);
                read.slice(..).map_async(wgpu::MapMode::Read, |_| {});
                gpu.wait()?;
                gpu.check("rendering")?;
                let ticks: Vec<u64> = bytemuck::cast_slice(&crate::gpu::mapped(read)?[..(n as usize) * 8]).to_vec();
                let period = f64::from(gpu.queue.get_timestamp_period());
                Ok(passes
                    .iter()
                    .enumerate()
                    .map(|(i, (name, _))| PassTime { pass: name, ms: ticks[2 * i + 1].wrapping_sub(ticks[2 * i]) as f64 * period * 1e-6 })
                    .collect())
            }
            None => {
                let mut out = Vec::new();
                for (i, (name, record)) in passes.iter().enumerate() {
                    let mut enc = gpu.device.create_command_encoder(&Default::default());
                    record(&mut enc, self, i as u32);
                    let t0 = std::time::Instant::now();
                    gpu.queue.submit([enc.finish()]);
                    gpu.wait()?;
                    out.push(PassTime { pass: name, ms: t0.elapsed().as_secs_f64() * 1e3 });
                }
                gpu.check("rendering")?;
                Ok(out)
            }
        }
    }
}

impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Self {
        Error::new(e.to_string())
    }
}
