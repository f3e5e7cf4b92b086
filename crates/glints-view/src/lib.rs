//! # glints-view — the comparison viewer (`glints view`, SPEC §3, thesis appendix B)
//!
//! An eframe/egui window over `glints-render`. eframe's wgpu is the renderer's wgpu (30), so the
//! viewer opens one device with [`glints_render::Gpu`] and hands it to eframe
//! (`WgpuSetup::Existing`): each frame the renderer draws into its own targets, the tone-mapped
//! image is copied on the GPU into a texture registered with egui, and egui shows it under the UI.
//!
//! Modules: `app` (the window), `comparison` (the comparison scene's state), `lights` (the
//! Lights panel's edits, testable without a window), `environment` (the Environment panel's
//! picker: scene's own, off, sky, constant or file, intensity, rotation), `scene_file` (scenes opened from files and
//! "save scene as"), `stats` (frame-time statistics), `numbers` (the comma-or-dot number fields).
//! Without the default feature `window` everything but `app` is built (no eframe): the browser
//! build (`crates/glints-web`) reuses `comparison`, `numbers` and `stats`.

#[cfg(feature = "window")]
mod app;
pub mod comparison;
pub mod environment;
pub mod lights;
pub mod numbers;
pub mod scene_file;
pub mod stats;

use anyhow::{Result, anyhow};
use glints_render::ShadingPath;
#[cfg(feature = "window")]
use glints_render::{Gpu, GpuOptions, Renderer};
use std::path::PathBuf;
#[cfg(feature = "window")]
use std::sync::Arc;

/// `glints view` options.
#[derive(clap::Args, Clone, Debug)]
pub struct ViewerArgs {
    /// Scene to open: comparison (one object or two side by side), night (the demo scene), a
    /// built-in scene name (see `glints render --help`), a .toml scene file or a .gltf/.glb file
    /// (framed by a default camera and lit by a default light).
    #[arg(long, default_value = "comparison")]
    pub scene: String,
    /// Method of the glinty materials at start (both halves of the comparison; see `glints methods`);
    /// default: deliot2023.
    #[arg(long)]
    pub method: Option<String>,
    /// Preset of that method at start: a name or a .toml preset file (default: `default`).
    #[arg(long)]
    pub preset: Option<String>,
    /// Start the comparison scene in split view (two copies side by side).
    #[arg(long)]
    pub split: bool,
    /// Shading path at start: forward or deferred.
    #[arg(long, default_value = "forward")]
    pub path: String,
    /// Window size WIDTHxHEIGHT in points.
    #[arg(long, default_value = "1280x800", allow_hyphen_values = true)]
    pub size: String,
    /// Scripted mode: run this many frames, then (with --screenshot) save the window and exit.
    /// Prints the resident memory (Linux: VmRSS) to stderr after frames 1, 10 and every 100th,
    /// and on stdout its change from frame 1000 (100 for runs under 2000 frames) to the last.
    #[arg(long)]
    pub frames: Option<u64>,
    /// Scripted mode: after --frames N, save what the window shows (UI included) to this .png,
    /// or the 3D view's linear radiance to this .exr, then exit.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Folder of saved presets (listed in the preset picker, written by "save preset").
    #[arg(long, default_value = "presets")]
    pub preset_dir: PathBuf,
    /// Start with the UI hidden (as after F1): the 3D view fills the window.
    #[arg(long)]
    pub hide_ui: bool,
    /// Environment lighting at start: `sky` (the procedural sky with a sun) or an
    /// equirectangular .hdr / .exr file; replaces the scene's own [environment] (the
    /// Environment panel changes it).
    #[arg(long)]
    pub env: Option<String>,
}

/// Which scene the viewer shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneKind {
    Comparison,
    Night,
    /// A scene file, glTF file or built-in scene name opened with `--scene`, Open or drag and drop.
    File,
}

/// The method both scenes start with: the one whose contract says `viewer_default`
/// (deliot2023: its defaults sparkle at viewer distances; chermain2020's defaults look converged
/// there, see its docs page), else the first registered glint method, else `none`.
pub fn default_method() -> &'static glints_methods::MethodInfo {
    let all = glints_methods::methods();
    let none = glints_methods::baseline();
    all.iter().find(|m| m.contract.viewer_default).or_else(|| all.iter().find(|m| m.id != none.id)).unwrap_or(none)
}

/// What `run` checked before opening a window.
#[cfg_attr(not(feature = "window"), allow(dead_code))]
pub(crate) struct Plan {
    pub scene: SceneKind,
    /// The scene `--scene` named when it is not comparison or night (loaded here, so a bad file
    /// fails before a window opens).
    pub file: Option<scene_file::OpenedScene>,
    pub method: &'static glints_methods::MethodInfo,
    pub preset: String,
    pub split: bool,
    pub path: ShadingPath,
    pub size: (u32, u32),
    pub frames: Option<u64>,
    pub screenshot: Option<PathBuf>,
    pub preset_dir: PathBuf,
    pub hide_ui: bool,
    /// `--env`: the environment the picker starts with (none: the scene's own).
    pub env: Option<glints_render::env::Environment>,
}

/// Checks the options (no GPU, no window): every bad value's message names it and the fix.
#[cfg_attr(not(feature = "window"), allow(dead_code))]
pub(crate) fn plan(a: &ViewerArgs) -> Result<Plan> {
    let (scene, file) = match a.scene.as_str() {
        // `compare` was the comparison's alias before files could be opened; it stays one (the
        // built-in render scene of that name opens as assets/scenes/compare.toml).
        "comparison" | "compare" => (SceneKind::Comparison, None),
        "night" => (SceneKind::Night, None),
        s => match scene_file::open(s) {
            Ok(o) => (SceneKind::File, Some(o)),
            Err(e) => return Err(anyhow!("--scene `{s}`: {e}; or comparison / night, the viewer's own scenes")),
        },
    };
    let method = match a.method.as_deref() {
        Some(id) => glints_methods::method(id).map_err(|e| anyhow!("--method: {e}"))?,
        None => default_method(),
    };
    let preset = a.preset.clone().unwrap_or_else(|| "default".into());
    method.preset(&preset).map_err(|e| anyhow!("--preset: {e}"))?;
    let path = ShadingPath::parse(&a.path)?;
    let bad_size = || anyhow!("--size `{}`: expected WIDTHxHEIGHT in points, at least 320x180, e.g. --size 1280x800", a.size);
    let (w, h) = a.size.split_once(['x', 'X']).ok_or_else(bad_size)?;
    let size: (u32, u32) = (w.trim().parse().map_err(|_| bad_size())?, h.trim().parse().map_err(|_| bad_size())?);
    if size.0 < 320 || size.1 < 180 || size.0 > 16384 || size.1 > 16384 {
        return Err(bad_size());
    }
    if a.frames == Some(0) {
        return Err(anyhow!("--frames 0: give at least 1 frame"));
    }
    if let Some(p) = &a.screenshot {
        if a.frames.is_none() {
            return Err(anyhow!("--screenshot {}: needs --frames N (the frame after which the window is saved)", p.display()));
        }
        glints_render::output::kind_of(p)
            .map_err(|_| anyhow!("--screenshot {}: end the file name in .png (the window) or .exr (the 3D view's linear radiance)", p.display()))?;
        if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty() && !d.exists()) {
            return Err(anyhow!("--screenshot {}: folder {} does not exist; create it first", p.display(), dir.display()));
        }
    }
    let env = a.env.as_deref().map(glints_render::env::Environment::from_arg).transpose().map_err(|e| anyhow!("{e}"))?;
    Ok(Plan { scene, file, method, preset, split: a.split, path, size, frames: a.frames, screenshot: a.screenshot.clone(), preset_dir: a.preset_dir.clone(), hide_ui: a.hide_ui, env })
}

/// Opens the window and runs until it is closed (or, in scripted mode, after the frames).
#[cfg(feature = "window")]
pub fn run(gpu: &GpuOptions, args: &ViewerArgs) -> Result<()> {
    let plan = plan(args)?;
    let gpu = Arc::new(Gpu::new(gpu)?);
    let renderer = Renderer::new(gpu.clone())?;
    let outcome = app::Outcome::default();
    let options = eframe::NativeOptions {
        viewport: eframe::egui::ViewportBuilder::default().with_title("glints view").with_inner_size([plan.size.0 as f32, plan.size.1 as f32]),
        renderer: eframe::Renderer::Wgpu,
        wgpu_options: eframe::egui_wgpu::WgpuConfiguration {
            // The renderer's device: one wgpu, one device, textures shared without copies to the CPU.
            wgpu_setup: eframe::egui_wgpu::WgpuSetup::Existing(eframe::egui_wgpu::WgpuSetupExisting {
                instance: gpu.instance.clone(),
                adapter: gpu.adapter.clone(),
                device: gpu.device.clone(),
                queue: gpu.queue.clone(),
            }),
            ..Default::default()
        },
        ..Default::default()
    };
    let out = outcome.clone();
    eframe::run_native(
        "glints view",
        options,
        Box::new(move |cc| {
            let app = app::ViewerApp::new(cc, renderer, plan, out).map_err(|e| -> Box<dyn std::error::Error + Send + Sync> { e.into() })?;
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow!("the window could not be opened ({e}); on Linux a display is needed (X11 or Wayland; for a headless machine run it under xvfb-run)"))?;
    outcome.result()
}
