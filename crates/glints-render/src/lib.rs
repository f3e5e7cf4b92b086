//! # glints-render — the wgpu renderer
//!
//! `gpu` (adapter and device), `mesh` (procedural meshes), `scene` (TOML scenes, camera,
//! lights), `renderer` (pipelines per method, forward path, tone mapping), `timing`
//! (timestamps per pass), `output` (PNG/EXR), `probe` (run WGSL functions in tests), `sparkle`
//! (the sparkle measure of the contract suite and the browser test).

pub mod cull;
pub mod env;
pub mod env_gpu;
pub mod error;
pub mod gltf_load;
pub mod gpu;
pub mod gpu_types;
pub mod mesh;
pub mod night;
pub mod output;
pub mod prepare_only;
pub mod probe;
pub mod renderer;
pub mod resources;
pub mod scene;
pub mod sparkle;
pub mod textures;
pub mod timing;

pub use error::{Error, Result};
pub use gpu::{Gpu, GpuOptions};
pub use renderer::{FrameSettings, RenderOutput, Renderer, ShadingPath, Targets, ToneMap};
pub use scene::Scene;

/// The process's resident memory in kB (`VmRSS` of /proc/self/status; None off Linux): what
/// the viewer's scripted mode and the memory tests read (issue 15).
pub fn resident_kb() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    s.lines().find_map(|l| l.strip_prefix("VmRSS:"))?.trim().trim_end_matches("kB").trim().parse().ok()
}
