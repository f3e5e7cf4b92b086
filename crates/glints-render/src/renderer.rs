//! The renderer: pipelines per method, the two shading paths and tone mapping. Its parts:
//! `targets` (render targets and size checks), `upload` (scene on the GPU), `readback`,
//! `bindings` (every bind group layout as data, checked against the WGSL), `sources` (the
//! composed WGSL modules) and `passes/` (one file per pass: cull, forward, visibility,
//! classify, lighting, tonemap). `Renderer::render` is the list of a frame's passes.
//!
//! Two shading paths, both calling the same `shade()` of `shaders/shade.wgsl`: forward (the
//! fragment shader shades) and deferred (a visibility buffer, then tile classification and
//! compute lighting per method that rebuilds the attributes from the visible triangle).

mod bindings;
mod light_stats;
mod passes;
mod readback;
mod sources;
mod targets;
mod upload;

pub use bindings::{layout as bindings_layout, classify as classify_bindings, cull as cull_bindings, frame as frame_bindings, frame_base as frame_base_bindings, lighting as lighting_bindings, lighting_frame as lighting_frame_bindings, material_tex as material_tex_bindings, object as object_bindings, tonemap as tonemap_bindings};
pub use light_stats::{LightStats, light_stats_source};
pub use readback::RenderOutput;
pub use sources::*;
pub use targets::*;
pub use upload::{GpuScene, check_visibility_limits};
pub(crate) use upload::*;

use crate::error::{Error, Result};
use crate::gpu::Gpu;
use crate::gpu_types::{FrameGpu, TILE};
use crate::scene::Scene;
use crate::timing::{PassTime, Timer};
use bindings::{entry, storage_entry, uniform_entry};
use glam::Mat4;
use glints_methods::MethodInfo;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use wgpu::util::DeviceExt;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum ShadingPath {
    /// Fragment shading in the raster pass (the thesis's path).
    #[default]
    Forward,
    /// Visibility buffer (one raster pass), tile classification, lighting in compute per method.
    Deferred,
}

impl ShadingPath {
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "forward" => Ok(Self::Forward),
            "deferred" => Ok(Self::Deferred),
            _ => Err(Error::new(format!("--path `{s}` is unknown; use forward or deferred"))),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Forward => "forward",
            Self::Deferred => "deferred",
        }
    }

    /// The pass whose time is "the lighting pass" of the benchmark goals.
    pub fn lighting_pass(self) -> &'static str {
        match self {
            Self::Forward => "forward",
            Self::Deferred => "lighting",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ToneMap {
    #[default]
    Aces,
    Neutral,
    Clamp,
}

impl ToneMap {
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "aces" => Ok(Self::Aces),
            "neutral" => Ok(Self::Neutral),
            "clamp" => Ok(Self::Clamp),
            _ => Err(Error::new(format!("--tonemap `{s}` is unknown; use aces, neutral or clamp"))),
        }
    }
}

/// Display settings of one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameSettings {
    /// Exposure in stops (EV); the tone mapper sees radiance * 2^EV.
    pub exposure_ev: f32,
    pub tonemap: ToneMap,
    pub path: ShadingPath,
    /// Tiled light culling (default on); off = every pixel loops over every light.
    pub cull_lights: bool,
    /// The breakdown's prepare-only pipelines (`PREPARE_ONLY` of shaders/shade.wgsl,
    /// prepare_only.rs): glinty materials run their full prepare stage but shade every light
    /// with the smooth lobe. Off by default.
    pub prepare_only: bool,
}

impl Default for FrameSettings {
    fn default() -> Self {
        Self { exposure_ev: 0.0, tonemap: ToneMap::Aces, path: ShadingPath::Forward, cull_lights: true, prepare_only: false }
    }
}

/// What one frame returns: the time of each pass.
#[derive(Clone, Debug)]
pub struct FrameTimes {
    pub passes: Vec<PassTime>,
}

impl FrameTimes {
    pub fn get(&self, pass: &str) -> Option<f64> {
        self.passes.iter().find(|p| p.pass == pass).map(|p| p.ms)
    }
    pub fn total_ms(&self) -> f64 {
        self.passes.iter().map(|p| p.ms).sum()
    }
}

/// What the renderer keeps per method: its group-1 layout and its precomputed textures.
pub struct MethodGpu {
    /// Forward: Material and params as uniforms, then the textures.
    pub layout: wgpu::BindGroupLayout,
    /// Deferred: every material's Material and params as storage arrays, then the textures.
    pub deferred_layout: wgpu::BindGroupLayout,
    pub views: Vec<wgpu::TextureView>,
}

pub struct Renderer {
    pub gpu: Arc<Gpu>,
    frame_bgl: wgpu::BindGroupLayout,
    /// The last environment made (a re-upload of the same scene reuses it) and the
    /// placeholder of scenes without one (env_gpu.rs).
    env_cache: Mutex<Option<(crate::env::EnvSource, Arc<crate::env_gpu::EnvGpu>)>>,
    env_none: Arc<crate::env_gpu::EnvGpu>,
    /// The LTC table of area lights (frame group, binding 3).
    ltc_view: wgpu::TextureView,
    methods: Mutex<HashMap<&'static str, Arc<MethodGpu>>>,
    object_bgl: wgpu::BindGroupLayout,
    /// Group 3 of the raster passes: material textures (textures.rs).
    tex_bgl: wgpu::BindGroupLayout,
    tonemap_bgl: wgpu::BindGroupLayout,
    tonemap: wgpu::ComputePipeline,
    /// Keyed by (method id, glints on, prepare only): see [`glints_constants`].
    /// Keyed by (method id, glints on, prepare only, with the environment's code).
    forward: Mutex<HashMap<(&'static str, bool, bool, bool), Arc<wgpu::RenderPipeline>>>,
    deferred: std::sync::OnceLock<DeferredCore>,
    /// Light culling: forward (frustum, cones) and deferred (also the tiles' depth bounds).
    cull: crate::cull::CullPipelines,
    lighting: Mutex<HashMap<(&'static str, bool, bool, bool), Arc<wgpu::ComputePipeline>>>,
    /// One frame at a time uses the timestamp buffers (renders from several threads queue here).
    timer: Mutex<Timer>,
}

/// The method-independent half of the deferred path, built on its first use.
struct DeferredCore {
    classify_bgl: wgpu::BindGroupLayout,
    /// Group 0 of the lighting pipelines: [`bindings::lighting_frame`] (Frame as storage).
    light_frame_bgl: wgpu::BindGroupLayout,
    light_bgl: wgpu::BindGroupLayout,
    visibility: wgpu::RenderPipeline,
    classify: wgpu::ComputePipeline,
    /// Light culling with the tiles' depth bounds (crate::cull).
    cull: wgpu::ComputePipeline,
}


/// The pipeline constants of a method's shading pipelines: `GLINTS_ON` of `shaders/shade.wgsl`.
/// A material with glints off is drawn by the method's pipeline specialized with `GLINTS_ON =
/// false`, in which the glint code is dead (the thesis's "CustomLit without glints" is the same
/// shader with its glint keyword off).
/// `PREPARE_ONLY` is the breakdown's variant (prepare_only.rs).
fn glints_constants(glints_on: bool, prepare_only: bool) -> [(&'static str, f64); 2] {
    [("GLINTS_ON", if glints_on { 1.0 } else { 0.0 }), ("PREPARE_ONLY", if prepare_only { 1.0 } else { 0.0 })]
}

fn pipeline_label(kind: &str, m: &MethodInfo, glints_on: bool) -> String {
    format!("{kind}/{}{}", m.id, if glints_on { "" } else { ":off" })
}

impl Renderer {
    pub fn new(gpu: Arc<Gpu>) -> Result<Self> {
        let d = &gpu.device;
        let frame_bgl = bindings::layout(d, "frame", &bindings::frame());
        let env_none = Arc::new(crate::env_gpu::EnvGpu::placeholder(&gpu));
        let ltc_view = crate::resources::ltc_view(&gpu)?;
        let object_bgl = bindings::layout(d, "object", &bindings::object());
        let tonemap_bgl = bindings::layout(d, "tonemap", &bindings::tonemap());
        let tonemap = passes::tonemap::pipeline(&gpu, &tonemap_bgl)?;
        let cull = crate::cull::CullPipelines::new(&gpu, &frame_bgl)?;
        let timer = Mutex::new(Timer::new(&gpu));
        let tex_bgl = crate::textures::layout(&gpu.device);
        Ok(Self {
            cull,
            gpu,
            frame_bgl,
            env_cache: Mutex::new(None),
            env_none,
            ltc_view,
            methods: Mutex::new(HashMap::new()),
            object_bgl,
            tex_bgl,
            tonemap_bgl,
            tonemap,
            forward: Mutex::new(HashMap::new()),
            deferred: std::sync::OnceLock::new(),
            lighting: Mutex::new(HashMap::new()),
            timer,
        })
    }

    pub fn timing_source(&self) -> crate::timing::TimingSource {
        self.timer.lock().unwrap_or_else(|p| p.into_inner()).source()
    }

    /// A method's group-1 layout (Material, params, its textures) and textures, built once.
    pub fn method_gpu(&self, m: &'static MethodInfo) -> Result<Arc<MethodGpu>> {
        if let Some(x) = self.methods.lock().unwrap_or_else(|p| p.into_inner()).get(m.id) {
            return Ok(x.clone());
        }
        let vf = wgpu::ShaderStages::VERTEX_FRAGMENT | wgpu::ShaderStages::COMPUTE;
        let mut entries = vec![uniform_entry(0, vf), uniform_entry(1, vf)];
        entries.extend(m.resources.iter().enumerate().map(|(i, r)| crate::resources::resource_entry(r, i, vf)));
        entries.extend(crate::env_gpu::env_entries(m, vf));
        let layout = self.gpu.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(m.id), entries: &entries });
        entries[0] = storage_entry(0, wgpu::ShaderStages::COMPUTE, true);
        entries[1] = storage_entry(1, wgpu::ShaderStages::COMPUTE, true);
        let deferred_layout = self.gpu.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(m.id), entries: &entries });
        let views = crate::resources::method_views(&self.gpu, m)?;
        let x = Arc::new(MethodGpu { layout, deferred_layout, views });
        self.methods.lock().unwrap_or_else(|p| p.into_inner()).insert(m.id, x.clone());
        Ok(x)
    }

    /// The method-independent half of the deferred path, built on its first use.
    fn deferred_core(&self) -> Result<&DeferredCore> {
        if let Some(c) = self.deferred.get() {
            return Ok(c);
        }
        check_deferred_backend(self.gpu.info.backend)?;
        if !self.gpu.device.features().contains(wgpu::Features::PRIMITIVE_INDEX) {
            return Err(Error::new(format!(
                "--path deferred needs the triangle index in fragment shaders (primitive-index), which {} lacks; use --path forward",
                self.gpu.describe()
            )));
        }
        let d = &self.gpu.device;
        let classify_bgl = bindings::layout(d, "classify", &bindings::classify());
        let light_frame_bgl = bindings::layout(d, "deferred lighting frame", &bindings::lighting_frame());
        let light_bgl = bindings::layout(d, "deferred lighting", &bindings::lighting());
        let visibility = passes::visibility::pipeline(self)?;
        let classify = passes::classify::pipeline(self, &classify_bgl)?;
        let cull = self.cull.deferred_pipeline(&self.gpu)?;
        self.gpu.check("creating the deferred pipelines")?;
        let _ = self.deferred.set(DeferredCore { classify_bgl, light_frame_bgl, light_bgl, visibility, classify, cull });
        Ok(self.deferred.get().expect("just set"))
    }

    /// Group 0 of a frame: the Frame uniform, the lights and the light lists `tiles`.
    fn frame_group(&self, s: &GpuScene, tiles: &wgpu::Buffer) -> wgpu::BindGroup {
        self.frame_group_in(&self.frame_bgl, s, tiles)
    }

    /// [`Self::frame_group`] in `layout` ([`bindings::frame`] or [`bindings::lighting_frame`]).
    fn frame_group_in(&self, layout: &wgpu::BindGroupLayout, s: &GpuScene, tiles: &wgpu::Buffer) -> wgpu::BindGroup {
        self.gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame"),
            layout,
            entries: &[
                entry(0, s.frame_buf.as_entire_binding()),
                entry(1, s.light_buf.as_entire_binding()),
                entry(2, tiles.as_entire_binding()),
                entry(glints_methods::shaders::LTC_BINDING_RENDER.1, wgpu::BindingResource::TextureView(&self.ltc_view)),
            ],
        })
    }

    /// The environment's textures for a scene: the placeholder without one, else the cached
    /// one if the source is the same as last time, else made now (env_gpu.rs).
    /// `regions`: the scene has a material with glints under the environment, which needs the
    /// filtered region maps (a cached environment without them is made again with them).
    pub(crate) fn env_gpu(&self, e: Option<&crate::env::Environment>, regions: bool) -> Result<Arc<crate::env_gpu::EnvGpu>> {
        let Some(e) = e else { return Ok(self.env_none.clone()) };
        let mut cache = self.env_cache.lock().unwrap_or_else(|p| p.into_inner());
        if let Some((src, g)) = cache.as_ref() {
            if *src == e.source && (g.has_regions || !regions) {
                return Ok(g.clone());
            }
        }
        let g = Arc::new(crate::env_gpu::EnvGpu::new(&self.gpu, e, regions)?);
        *cache = Some((e.source.clone(), g.clone()));
        Ok(g)
    }

    /// Renders one frame of the scene's camera into `targets`; returns the pass times.
    pub fn render(&self, s: &GpuScene, t: &Targets, settings: &FrameSettings) -> Result<FrameTimes> {
        let cam = &s.scene.camera;
        let aspect = t.width as f32 / t.height as f32;
        let vp: Mat4 = cam.proj(aspect) * cam.view();
        let frame = FrameGpu {
            view_proj: vp.to_cols_array_2d(),
            inv_view_proj: vp.inverse().to_cols_array_2d(),
            eye: cam.eye().into(),
            light_count: s.light_count,
            viewport: [t.width as f32, t.height as f32],
            exposure: 2f32.powf(settings.exposure_ev),
            tonemap: settings.tonemap as u32,
            background: s.scene.background.into(),
            cull_tiles_x: if settings.cull_lights { t.width.div_ceil(TILE) } else { 0 },
            env: s.env.info(s.scene.environment.as_ref()),
        };
        self.gpu.queue.write_buffer(&s.frame_buf, 0, bytemuck::bytes_of(&frame));
        let lists = passes::cull::light_lists(self, s, t);
        let frame_bg = self.frame_group(s, &lists);
        if settings.path == ShadingPath::Deferred {
            check_deferred_backend(self.gpu.info.backend)?;
        }
        let cull = passes::cull::Cull::new(self, s, t, &lists, settings.path == ShadingPath::Deferred)?;
        let tonemap = passes::tonemap::Tonemap::new(self, s, t);
        let cull = |e: &mut wgpu::CommandEncoder, tm: &Timer, i: u32| cull.record(e, tm, i);
        let tonemap = |e: &mut wgpu::CommandEncoder, tm: &Timer, i: u32| tonemap.record(e, tm, i);
        let run = |mut passes: Vec<(&'static str, crate::timing::PassFn<'_>)>| {
            if !settings.cull_lights {
                passes.retain(|(name, _)| *name != "cull");
            }
            self.timer.lock().unwrap_or_else(|p| p.into_inner()).run(&self.gpu, &passes)
        };
        let passes = match settings.path {
            ShadingPath::Forward => {
                let forward = passes::forward::Forward::new(self, s, t, &frame_bg, settings.prepare_only)?;
                let forward = |e: &mut wgpu::CommandEncoder, tm: &Timer, i: u32| forward.record(e, tm, i);
                run(vec![("cull", &cull), ("forward", &forward), ("tonemap", &tonemap)])?
            }
            ShadingPath::Deferred => {
                check_deferred_size(&self.gpu, t.width, t.height)?;
                if let Some(e) = &s.deferred_refusal {
                    return Err(e.clone());
                }
                let core = self.deferred_core()?;
                let bufs = t.deferred(&self.gpu.device);
                let visibility = passes::visibility::Visibility::new(&core.visibility, s, t, &bufs.vis, &frame_bg);
                let classify = passes::classify::Classify::new(self, s, t, bufs, &frame_bg)?;
                let light_frame_bg = self.frame_group_in(&core.light_frame_bgl, s, &lists);
                let lighting = passes::lighting::Lighting::new(self, s, t, bufs, &light_frame_bg, settings.prepare_only)?;
                let visibility = |e: &mut wgpu::CommandEncoder, tm: &Timer, i: u32| visibility.record(e, tm, i);
                let classify = |e: &mut wgpu::CommandEncoder, tm: &Timer, i: u32| classify.record(e, tm, i);
                let lighting = |e: &mut wgpu::CommandEncoder, tm: &Timer, i: u32| lighting.record(e, tm, i);
                run(vec![("visibility", &visibility), ("cull", &cull), ("classify", &classify), ("lighting", &lighting), ("tonemap", &tonemap)])?
            }
        };
        Ok(FrameTimes { passes })
    }
}
