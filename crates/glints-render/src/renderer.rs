//! The renderer: pipelines per method, scene upload, the forward path and tone mapping.
//!
//! Shading paths are an enum so the deferred path (G-buffer + compute lighting) slots in beside
//! the forward one; both call the same `shade()` of `shaders/scene.wgsl`.

use crate::error::{Error, Result};
use crate::gpu::Gpu;
use crate::gpu_types::{FrameGpu, GBUFFER_BYTES_PER_PIXEL, LightGpu, MATERIAL_TEXEL_BYTES, ObjectGpu, TILE, TileInfoGpu};
use crate::mesh::{MeshKind, Vertex};
use crate::scene::Scene;
use crate::timing::{PassTime, Timer};
use glam::Mat4;
use glints_methods::MethodInfo;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use wgpu::util::DeviceExt;

pub const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
pub const LDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

pub const VIEW_WGSL: &str = include_str!("../shaders/view.wgsl");
pub const LIGHTS_WGSL: &str = include_str!("../shaders/lights.wgsl");
pub const SHADE_WGSL: &str = include_str!("../shaders/shade.wgsl");
pub const RASTER_WGSL: &str = include_str!("../shaders/raster.wgsl");
pub const FORWARD_WGSL: &str = include_str!("../shaders/forward.wgsl");
pub const GBUFFER_LAYOUT_WGSL: &str = include_str!("../shaders/gbuffer_layout.wgsl");
pub const GBUFFER_WGSL: &str = include_str!("../shaders/gbuffer.wgsl");
pub const CLASSIFY_WGSL: &str = include_str!("../shaders/classify.wgsl");
pub const DEFERRED_WGSL: &str = include_str!("../shaders/deferred.wgsl");
pub const CULL_WGSL: &str = include_str!("../shaders/cull.wgsl");
pub const MATERIAL_TEX_WGSL: &str = include_str!("../shaders/material_tex.wgsl");
pub const TONEMAP_WGSL: &str = include_str!("../shaders/tonemap.wgsl");

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum ShadingPath {
    /// Fragment shading in the raster pass (the thesis's path).
    #[default]
    Forward,
    /// Depth prepass, G-buffer raster pass, tile classification, lighting in compute per method.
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
}

impl Default for FrameSettings {
    fn default() -> Self {
        Self { exposure_ev: 0.0, tonemap: ToneMap::Aces, path: ShadingPath::Forward, cull_lights: true }
    }
}

/// Render targets of one size.
pub struct Targets {
    pub width: u32,
    pub height: u32,
    pub hdr: wgpu::Texture,
    pub ldr: wgpu::Texture,
    depth: wgpu::Texture,
    deferred: std::sync::OnceLock<DeferredBuffers>,
    /// Light-culling lists (grown on demand: their size depends on the scene's light count).
    tile_lights: Mutex<Option<Arc<wgpu::Buffer>>>,
    /// Deferred material texels, made on the first textured frame at this size.
    material_texels: std::sync::OnceLock<wgpu::Buffer>,
}

/// The deferred path's per-size buffers (made on its first frame at this size).
struct DeferredBuffers {
    gbuffer: wgpu::Buffer,
    tiles: wgpu::Buffer,
    args: wgpu::Buffer,
    info: TileInfoGpu,
}

/// Methods a deferred frame can classify (one bit each in the tile mask).
const MAX_METHODS: usize = 32;

/// Checks that the deferred G-buffer of this size fits the adapter's storage-buffer limit.
pub fn check_deferred_size(gpu: &Gpu, width: u32, height: u32) -> Result<()> {
    let bytes = u64::from(width) * u64::from(height) * GBUFFER_BYTES_PER_PIXEL;
    let max = gpu.device.limits().max_storage_buffer_binding_size;
    if bytes > max {
        return Err(Error::new(format!(
            "--size {width}x{height} with --path deferred: the G-buffer needs {bytes} bytes, above this adapter's storage-buffer limit of {max}; choose a smaller size or --path forward"
        )));
    }
    Ok(())
}

/// Checks that the adapter's backend can run the deferred path. wgpu's GL backend (GLSL ES)
/// cannot `textureLoad` from depth textures, which the deferred path's passes do, so on GL the
/// pipelines would fail validation with a raw wgpu error; this says so first.
pub fn check_deferred_backend(backend: wgpu::Backend) -> Result<()> {
    if backend == wgpu::Backend::Gl {
        return Err(Error::new(
            "--path deferred: the GL backend has no deferred path (GLSL cannot read depth textures with textureLoad); use --path forward, or another backend (--backend vulkan, metal or dx12)",
        ));
    }
    Ok(())
}

/// Parses a `--size WIDTHxHEIGHT` value; `example` is the size the messages suggest.
pub fn parse_size(s: &str, example: &str) -> Result<(u32, u32)> {
    let bad = || Error::new(format!("--size `{s}`: expected WIDTHxHEIGHT in pixels, e.g. --size {example}"));
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (i64, i64) = (w.trim().parse().map_err(|_| bad())?, h.trim().parse().map_err(|_| bad())?);
    if w <= 0 || h <= 0 {
        return Err(Error::new(format!("--size {s}: width and height must be positive integers (at least 1), e.g. --size {example}")));
    }
    match (u32::try_from(w), u32::try_from(h)) {
        (Ok(w), Ok(h)) => Ok((w, h)),
        _ => Err(Error::new(format!("--size {s}: too large; width and height are at most {}, e.g. --size {example}", u32::MAX))),
    }
}

/// Checks an image size against the adapter (message names the size and the fix).
pub fn check_size(gpu: &Gpu, width: u32, height: u32) -> Result<()> {
    if width == 0 || height == 0 {
        return Err(Error::new(format!("--size {width}x{height}: width and height must be at least 1, e.g. --size 512x512")));
    }
    let max = gpu.device.limits().max_texture_dimension_2d;
    if width > max || height > max {
        return Err(Error::new(format!(
            "--size {width}x{height}: larger than this adapter's maximum texture size {max}x{max}; choose a smaller size"
        )));
    }
    // The HDR readback holds 8 bytes per pixel in one buffer.
    let bytes = u64::from(padded_row(width, 8)) * u64::from(height);
    let max_buf = gpu.device.limits().max_buffer_size;
    if bytes > max_buf {
        return Err(Error::new(format!(
            "--size {width}x{height}: needs a {bytes}-byte readback buffer, above this adapter's limit of {max_buf} bytes; choose a smaller size"
        )));
    }
    Ok(())
}

fn padded_row(width: u32, bpp: u32) -> u32 {
    (width * bpp).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

impl Targets {
    pub fn new(gpu: &Gpu, width: u32, height: u32) -> Result<Self> {
        check_size(gpu, width, height)?;
        let tex = |label, format, usage| {
            gpu.device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        use wgpu::TextureUsages as U;
        Ok(Self {
            width,
            height,
            hdr: tex("hdr", HDR_FORMAT, U::RENDER_ATTACHMENT | U::TEXTURE_BINDING | U::COPY_SRC | U::STORAGE_BINDING),
            ldr: tex("ldr", LDR_FORMAT, U::RENDER_ATTACHMENT | U::COPY_SRC),
            depth: tex("depth", DEPTH_FORMAT, U::RENDER_ATTACHMENT | U::TEXTURE_BINDING),
            deferred: std::sync::OnceLock::new(),
            tile_lights: Mutex::new(None),
            material_texels: std::sync::OnceLock::new(),
        })
    }
}

struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
}

struct GpuMaterial {
    method: &'static MethodInfo,
    glints_on: bool,
    bind_group: wgpu::BindGroup,
    /// Group 3: the material's textures (placeholders without).
    textures: wgpu::BindGroup,
}

/// One method of a scene in the deferred path: its lighting pipeline's group 1.
struct DeferredMethod {
    method: &'static MethodInfo,
    glints_on: bool,
    /// Its list and dispatch slot: [`pipeline_slot`].
    index: u32,
    bind_group: wgpu::BindGroup,
}

struct GpuObject {
    mesh: MeshKind,
    material: usize,
    bind_group: wgpu::BindGroup,
}

/// A scene uploaded to the GPU. Camera and frame settings are set per frame.
pub struct GpuScene {
    frame_buf: wgpu::Buffer,
    light_buf: wgpu::Buffer,
    meshes: HashMap<MeshKind, GpuMesh>,
    materials: Vec<GpuMaterial>,
    objects: Vec<GpuObject>,
    light_count: u32,
    material_method: wgpu::Buffer,
    deferred_methods: Vec<DeferredMethod>,
    /// Some material has textures: the deferred path needs its material texels.
    textured: bool,
    pub scene: Scene,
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
    methods: Mutex<HashMap<&'static str, Arc<MethodGpu>>>,
    object_bgl: wgpu::BindGroupLayout,
    /// Group 3 of the raster passes: material textures (textures.rs).
    tex_bgl: wgpu::BindGroupLayout,
    tonemap_bgl: wgpu::BindGroupLayout,
    tonemap: wgpu::RenderPipeline,
    /// Keyed by (method id, glints on): see [`glints_constants`].
    forward: Mutex<HashMap<(&'static str, bool), Arc<wgpu::RenderPipeline>>>,
    deferred: std::sync::OnceLock<DeferredCore>,
    cull_bgl: wgpu::BindGroupLayout,
    cull: wgpu::ComputePipeline,
    lighting: Mutex<HashMap<(&'static str, bool), Arc<wgpu::ComputePipeline>>>,
    /// One frame at a time uses the timestamp buffers (renders from several threads queue here).
    timer: Mutex<Timer>,
}

/// The method-independent half of the deferred path, built on its first use.
struct DeferredCore {
    gbuf_bgl: wgpu::BindGroupLayout,
    classify_bgl: wgpu::BindGroupLayout,
    light_bgl: wgpu::BindGroupLayout,
    depth: wgpu::RenderPipeline,
    gbuffer: wgpu::RenderPipeline,
    classify: wgpu::ComputePipeline,
}

fn storage_entry(binding: u32, vis: wgpu::ShaderStages, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry { binding, visibility: vis, ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Storage { read_only }, has_dynamic_offset: false, min_binding_size: None }, count: None }
}

fn depth_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry { binding, visibility: wgpu::ShaderStages::COMPUTE, ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Depth, view_dimension: wgpu::TextureViewDimension::D2, multisampled: false }, count: None }
}

fn hdr_storage_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry { binding, visibility: wgpu::ShaderStages::COMPUTE, ty: wgpu::BindingType::StorageTexture { access: wgpu::StorageTextureAccess::WriteOnly, format: HDR_FORMAT, view_dimension: wgpu::TextureViewDimension::D2 }, count: None }
}

fn entry<'a>(binding: u32, resource: wgpu::BindingResource<'a>) -> wgpu::BindGroupEntry<'a> {
    wgpu::BindGroupEntry { binding, resource }
}

fn uniform_entry(binding: u32, vis: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry { binding, visibility: vis, ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, min_binding_size: None }, count: None }
}

/// The forward module of one method: common files, method, adapter, view, lights, light loop,
/// vertex stage, fragment stage.
pub fn forward_source(m: &MethodInfo) -> String {
    glints_methods::shaders::compose(m, &[VIEW_WGSL, LIGHTS_WGSL, SHADE_WGSL, RASTER_WGSL, GBUFFER_LAYOUT_WGSL, MATERIAL_TEX_WGSL, FORWARD_WGSL].join("\n"))
}

/// The deferred lighting module of one method.
pub fn deferred_source(m: &MethodInfo) -> String {
    glints_methods::shaders::compose(m, &[VIEW_WGSL, LIGHTS_WGSL, SHADE_WGSL, GBUFFER_LAYOUT_WGSL, DEFERRED_WGSL].join("\n"))
}

/// The method-independent G-buffer module (depth prepass and G-buffer pass).
pub fn gbuffer_source() -> String {
    [glints_methods::shaders::common(), VIEW_WGSL.into(), LIGHTS_WGSL.into(), RASTER_WGSL.into(), GBUFFER_LAYOUT_WGSL.into(), MATERIAL_TEX_WGSL.into(), GBUFFER_WGSL.into()].join("\n")
}

/// The method-independent tile classification module.
pub fn classify_source() -> String {
    [glints_methods::shaders::common(), VIEW_WGSL.into(), LIGHTS_WGSL.into(), GBUFFER_LAYOUT_WGSL.into(), CLASSIFY_WGSL.into()].join("\n")
}

/// The light-culling module.
pub fn cull_source() -> String {
    [glints_methods::shaders::common(), VIEW_WGSL.into(), LIGHTS_WGSL.into(), CULL_WGSL.into()].join("\n")
}

/// Registry index of a method.
fn method_index(m: &MethodInfo) -> u32 {
    glints_methods::methods().iter().position(|x| x.id == m.id).unwrap_or(0) as u32
}

/// The deferred lighting pipeline of a material's method and glints flag: its bit in the tile
/// masks, its tile list and its indirect dispatch. Glints-on pipelines take the registry index,
/// glints-off pipelines the index plus `MAX_METHODS / 2`.
fn pipeline_slot(m: &MethodInfo, glints_on: bool) -> u32 {
    method_index(m) + if glints_on { 0 } else { (MAX_METHODS / 2) as u32 }
}

/// The pipeline constants of a method's shading pipelines: `GLINTS_ON` of `shaders/shade.wgsl`.
/// A material with glints off is drawn by the method's pipeline specialized with `GLINTS_ON =
/// false`, in which the glint code is dead (the thesis's "CustomLit without glints" is the same
/// shader with its glint keyword off).
fn glints_constants(glints_on: bool) -> [(&'static str, f64); 1] {
    [("GLINTS_ON", if glints_on { 1.0 } else { 0.0 })]
}

fn pipeline_label(kind: &str, m: &MethodInfo, glints_on: bool) -> String {
    format!("{kind}/{}{}", m.id, if glints_on { "" } else { ":off" })
}

impl Renderer {
    pub fn new(gpu: Arc<Gpu>) -> Result<Self> {
        let d = &gpu.device;
        let vf = wgpu::ShaderStages::VERTEX_FRAGMENT | wgpu::ShaderStages::COMPUTE;
        let frame_bgl = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("frame"),
            entries: &[
                uniform_entry(0, vf),
                storage_entry(1, vf, true),
                storage_entry(2, vf, true),
            ],
        });
        let object_bgl = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("object"), entries: &[uniform_entry(0, vf)] });
        let tonemap_bgl = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("tonemap"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::FRAGMENT),
                wgpu::BindGroupLayoutEntry { binding: 1, visibility: wgpu::ShaderStages::FRAGMENT, ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Float { filterable: false }, view_dimension: wgpu::TextureViewDimension::D2, multisampled: false }, count: None },
            ],
        });
        let src = [VIEW_WGSL, TONEMAP_WGSL].join("\n");
        let module = gpu.shader("tonemap", &src)?;
        let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("tonemap"), bind_group_layouts: &[Some(&tonemap_bgl)], immediate_size: 0 });
        let tonemap = d.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("tonemap"),
            layout: Some(&layout),
            vertex: wgpu::VertexState { module: &module, entry_point: Some("vs_main"), compilation_options: Default::default(), buffers: &[] },
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState { module: &module, entry_point: Some("fs_main"), compilation_options: Default::default(), targets: &[Some(LDR_FORMAT.into())] }),
            multiview_mask: None,
            cache: None,
        });
        gpu.check("creating the tone-mapping pipeline")?;
        let cull_bgl = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("cull"), entries: &[storage_entry(0, wgpu::ShaderStages::COMPUTE, false)] });
        let cmod = gpu.shader("cull", &cull_source())?;
        let clayout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("cull"), bind_group_layouts: &[Some(&frame_bgl), Some(&cull_bgl)], immediate_size: 0 });
        let cull = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor { label: Some("cull"), layout: Some(&clayout), module: &cmod, entry_point: Some("cull"), compilation_options: Default::default(), cache: None });
        gpu.check("creating the light-culling pipeline")?;
        let timer = Mutex::new(Timer::new(&gpu));
        let tex_bgl = crate::textures::layout(&gpu.device);
        Ok(Self {
            cull_bgl,
            cull,
            gpu,
            frame_bgl,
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
        let layout = self.gpu.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(m.id), entries: &entries });
        entries[0] = storage_entry(0, wgpu::ShaderStages::COMPUTE, true);
        entries[1] = storage_entry(1, wgpu::ShaderStages::COMPUTE, true);
        let deferred_layout = self.gpu.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(m.id), entries: &entries });
        let views = crate::resources::method_views(&self.gpu, m)?;
        let x = Arc::new(MethodGpu { layout, deferred_layout, views });
        self.methods.lock().unwrap_or_else(|p| p.into_inner()).insert(m.id, x.clone());
        Ok(x)
    }

    /// The forward pipeline of a method, for materials with glints on or off (compiled once,
    /// then cached).
    pub fn forward_pipeline(&self, m: &'static MethodInfo, glints_on: bool) -> Result<Arc<wgpu::RenderPipeline>> {
        if let Some(p) = self.forward.lock().unwrap_or_else(|p| p.into_inner()).get(&(m.id, glints_on)) {
            return Ok(p.clone());
        }
        let d = &self.gpu.device;
        let module = self.gpu.shader(&format!("forward/{}", m.id), &forward_source(m))?;
        let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("forward"),
            bind_group_layouts: &[Some(&self.frame_bgl), Some(&self.method_gpu(m)?.layout), Some(&self.object_bgl), Some(&self.tex_bgl)],
            immediate_size: 0,
        });
        let attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x4];
        let p = d.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(&pipeline_label("forward", m, glints_on)),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout { array_stride: std::mem::size_of::<Vertex>() as u64, step_mode: wgpu::VertexStepMode::Vertex, attributes: &attrs })],
            },
            primitive: wgpu::PrimitiveState { cull_mode: Some(wgpu::Face::Back), ..Default::default() },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: wgpu::PipelineCompilationOptions { constants: &glints_constants(glints_on), ..Default::default() },
                targets: &[Some(HDR_FORMAT.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        self.gpu.check(&format!("creating the forward pipeline `{}`", pipeline_label("forward", m, glints_on)))?;
        let p = Arc::new(p);
        self.forward.lock().unwrap_or_else(|p| p.into_inner()).insert((m.id, glints_on), p.clone());
        Ok(p)
    }

    fn deferred_core(&self) -> Result<&DeferredCore> {
        if let Some(c) = self.deferred.get() {
            return Ok(c);
        }
        let d = &self.gpu.device;
        let c = wgpu::ShaderStages::COMPUTE;
        let gbuf_bgl = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("gbuffer write"), entries: &[storage_entry(0, wgpu::ShaderStages::FRAGMENT, false), storage_entry(1, wgpu::ShaderStages::FRAGMENT, false)] });
        let classify_bgl = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("classify"),
            entries: &[storage_entry(0, c, true), depth_entry(1), storage_entry(2, c, false), storage_entry(3, c, false), hdr_storage_entry(4), storage_entry(5, c, true), uniform_entry(6, c)],
        });
        let light_bgl = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("deferred lighting"),
            entries: &[storage_entry(0, c, true), depth_entry(1), storage_entry(2, c, true), hdr_storage_entry(3), storage_entry(4, c, true), uniform_entry(5, c), storage_entry(6, c, true)],
        });
        let module = self.gpu.shader("gbuffer", &gbuffer_source())?;
        let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("gbuffer"), bind_group_layouts: &[Some(&self.frame_bgl), Some(&gbuf_bgl), Some(&self.object_bgl), Some(&self.tex_bgl)], immediate_size: 0 });
        let attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x4];
        let vbuf = [Some(wgpu::VertexBufferLayout { array_stride: std::mem::size_of::<Vertex>() as u64, step_mode: wgpu::VertexStepMode::Vertex, attributes: &attrs })];
        let raster = |label: &str, write: bool, cmp: wgpu::CompareFunction, fs: Option<wgpu::FragmentState>| {
            d.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState { module: &module, entry_point: Some("vs_main"), compilation_options: Default::default(), buffers: &vbuf },
                primitive: wgpu::PrimitiveState { cull_mode: Some(wgpu::Face::Back), ..Default::default() },
                depth_stencil: Some(wgpu::DepthStencilState { format: DEPTH_FORMAT, depth_write_enabled: Some(write), depth_compare: Some(cmp), stencil: Default::default(), bias: Default::default() }),
                multisample: Default::default(),
                fragment: fs,
                multiview_mask: None,
                cache: None,
            })
        };
        let depth = raster("depth prepass", true, wgpu::CompareFunction::Less, None);
        let gbuffer = raster(
            "gbuffer",
            false,
            wgpu::CompareFunction::Equal,
            Some(wgpu::FragmentState { module: &module, entry_point: Some("fs_gbuffer"), compilation_options: Default::default(), targets: &[] }),
        );
        let cmodule = self.gpu.shader("classify", &classify_source())?;
        let clayout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("classify"), bind_group_layouts: &[Some(&self.frame_bgl), Some(&classify_bgl)], immediate_size: 0 });
        let classify = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor { label: Some("classify"), layout: Some(&clayout), module: &cmodule, entry_point: Some("classify"), compilation_options: Default::default(), cache: None });
        self.gpu.check("creating the deferred pipelines")?;
        let _ = self.deferred.set(DeferredCore { gbuf_bgl, classify_bgl, light_bgl, depth, gbuffer, classify });
        Ok(self.deferred.get().expect("just set"))
    }

    /// The deferred lighting pipeline of a method, for materials with glints on or off
    /// (compiled once, then cached).
    pub fn lighting_pipeline(&self, m: &'static MethodInfo, glints_on: bool) -> Result<Arc<wgpu::ComputePipeline>> {
        if let Some(p) = self.lighting.lock().unwrap_or_else(|p| p.into_inner()).get(&(m.id, glints_on)) {
            return Ok(p.clone());
        }
        let core = self.deferred_core()?;
        let d = &self.gpu.device;
        let module = self.gpu.shader(&format!("deferred/{}", m.id), &deferred_source(m))?;
        let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("deferred lighting"),
            bind_group_layouts: &[Some(&self.frame_bgl), Some(&self.method_gpu(m)?.deferred_layout), Some(&core.light_bgl)],
            immediate_size: 0,
        });
        let p = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(&pipeline_label("deferred", m, glints_on)),
            layout: Some(&layout),
            module: &module,
            entry_point: Some("light_main"),
            compilation_options: wgpu::PipelineCompilationOptions { constants: &glints_constants(glints_on), ..Default::default() },
            cache: None,
        });
        self.gpu.check(&format!("creating the deferred lighting pipeline `{}`", pipeline_label("deferred", m, glints_on)))?;
        let p = Arc::new(p);
        self.lighting.lock().unwrap_or_else(|p| p.into_inner()).insert((m.id, glints_on), p.clone());
        Ok(p)
    }

    /// Uploads a scene: meshes, material and object uniforms, lights.
    pub fn upload(&self, scene: &Scene) -> Result<GpuScene> {
        let d = &self.gpu.device;
        let buf = |label: &str, contents: &[u8], usage| d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage });
        use wgpu::BufferUsages as B;
        let frame_buf = buf("frame", bytemuck::bytes_of(&FrameGpu::zeroed()), B::UNIFORM | B::COPY_DST);
        let mut lights: Vec<LightGpu> = scene.lights.iter().map(LightGpu::from_light).collect();
        let light_count = lights.len() as u32;
        if lights.is_empty() {
            lights.push(bytemuck::Zeroable::zeroed()); // storage buffers cannot be empty
        }
        let light_buf = buf("lights", bytemuck::cast_slice(&lights), B::STORAGE | B::COPY_DST);
        let mut meshes = HashMap::new();
        for o in &scene.objects {
            meshes.entry(o.mesh).or_insert_with(|| {
                let m = scene.mesh_data(o.mesh);
                GpuMesh { vertices: buf("vertices", bytemuck::cast_slice(&m.vertices), B::VERTEX), indices: buf("indices", bytemuck::cast_slice(&m.indices), B::INDEX), count: m.indices.len() as u32 }
            });
        }
        let mut materials = Vec::new();
        for m in &scene.materials {
            m.base.validate().map_err(|e| Error::new(format!("material `{}`: {e}", m.name)))?;
            let mat = buf("material", bytemuck::bytes_of(&m.base.to_gpu(m.glints_on)), B::UNIFORM);
            let params = buf("params", &m.params.to_bytes(), B::UNIFORM);
            let mg = self.method_gpu(m.method)?;
            let mut entries = vec![wgpu::BindGroupEntry { binding: 0, resource: mat.as_entire_binding() }, wgpu::BindGroupEntry { binding: 1, resource: params.as_entire_binding() }];
            entries.extend(mg.views.iter().enumerate().map(|(i, v)| wgpu::BindGroupEntry {
                binding: crate::resources::FIRST_RESOURCE_BINDING + i as u32,
                resource: wgpu::BindingResource::TextureView(v),
            }));
            let bind_group = d.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("material"), layout: &mg.layout, entries: &entries });
            self.forward_pipeline(m.method, m.glints_on)?;
            let textures = crate::textures::bind_group(&self.gpu, &self.tex_bgl, m.textures.as_deref());
            materials.push(GpuMaterial { method: m.method, glints_on: m.glints_on, bind_group, textures });
        }
        // Deferred: every material's data as storage arrays, indexed by the G-buffer's material index.
        let mat_gpu: Vec<glints_methods::MaterialGpu> = scene.materials.iter().map(|m| m.base.to_gpu(m.glints_on)).collect();
        let materials_storage = buf("materials", bytemuck::cast_slice(&mat_gpu), B::STORAGE);
        let mm: Vec<u32> = scene.materials.iter().map(|m| pipeline_slot(m.method, m.glints_on)).collect();
        if scene.materials.iter().any(|m| method_index(m.method) as usize >= MAX_METHODS / 2) {
            return Err(Error::new(format!("the deferred path classifies at most {} methods (each with glints on and off)", MAX_METHODS / 2)));
        }
        let material_method = buf("material method", bytemuck::cast_slice(&mm), B::STORAGE);
        let mut deferred_methods: Vec<DeferredMethod> = Vec::new();
        for m in &scene.materials {
            if deferred_methods.iter().any(|x| x.method.id == m.method.id && x.glints_on == m.glints_on) {
                continue;
            }
            // The glints-on and glints-off pipelines of one method read the same group 1.
            if let Some(twin) = deferred_methods.iter().find(|x| x.method.id == m.method.id) {
                let bind_group = twin.bind_group.clone();
                deferred_methods.push(DeferredMethod { method: m.method, glints_on: m.glints_on, index: pipeline_slot(m.method, m.glints_on), bind_group });
                continue;
            }
            let mg = self.method_gpu(m.method)?;
            // One params slot per material; slots of other methods' materials stay zero (never read).
            let mut bytes = vec![0u8; m.method.params_size.max(16) * scene.materials.len()];
            for (i, other) in scene.materials.iter().enumerate() {
                if other.method.id == m.method.id {
                    let p = other.params.to_bytes();
                    bytes[i * m.method.params_size.max(16)..][..p.len()].copy_from_slice(&p);
                }
            }
            let params = buf("params array", &bytes, B::STORAGE);
            let mut entries = vec![entry(0, materials_storage.as_entire_binding()), entry(1, params.as_entire_binding())];
            entries.extend(mg.views.iter().enumerate().map(|(i, v)| entry(crate::resources::FIRST_RESOURCE_BINDING + i as u32, wgpu::BindingResource::TextureView(v))));
            let bind_group = d.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("deferred material"), layout: &mg.deferred_layout, entries: &entries });
            deferred_methods.push(DeferredMethod { method: m.method, glints_on: m.glints_on, index: pipeline_slot(m.method, m.glints_on), bind_group });
        }
        let mut objects = Vec::new();
        for o in &scene.objects {
            let g = ObjectGpu { model: o.transform.to_cols_array_2d(), normal_mat: o.transform.inverse().transpose().to_cols_array_2d(), material: o.material as u32, _p: [0; 3] };
            let b = buf("object", bytemuck::bytes_of(&g), B::UNIFORM);
            let bind_group = d.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("object"), layout: &self.object_bgl, entries: &[wgpu::BindGroupEntry { binding: 0, resource: b.as_entire_binding() }] });
            objects.push(GpuObject { mesh: o.mesh, material: o.material, bind_group });
        }
        // Fewer pipeline switches: draw objects grouped by pipeline.
        objects.sort_by_key(|o| (materials[o.material].method.id, materials[o.material].glints_on));
        self.gpu.check("uploading the scene")?;
        let textured = scene.materials.iter().any(|m| m.textures.as_ref().is_some_and(|t| t.flags() != 0));
        Ok(GpuScene { frame_buf, light_buf, meshes, materials, objects, light_count, material_method, deferred_methods, textured, scene: scene.clone() })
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
        };
        self.gpu.queue.write_buffer(&s.frame_buf, 0, bytemuck::bytes_of(&frame));
        let d = &self.gpu.device;
        // Light lists: (light count + 1) words per tile.
        let need = u64::from(t.width.div_ceil(TILE) * t.height.div_ceil(TILE)) * (u64::from(s.light_count) + 1) * 4;
        let tile_lights = {
            let mut slot = t.tile_lights.lock().unwrap_or_else(|p| p.into_inner());
            match slot.as_ref() {
                Some(b) if b.size() >= need => b.clone(),
                _ => {
                    let b = Arc::new(d.create_buffer(&wgpu::BufferDescriptor { label: Some("tile lights"), size: need.max(16), usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC, mapped_at_creation: false }));
                    *slot = Some(b.clone());
                    b
                }
            }
        };
        let frame_group = |tiles: &wgpu::Buffer| {
            d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("frame"),
                layout: &self.frame_bgl,
                entries: &[entry(0, s.frame_buf.as_entire_binding()), entry(1, s.light_buf.as_entire_binding()), entry(2, tiles.as_entire_binding())],
            })
        };
        let frame_bg = frame_group(&tile_lights);
        // The cull pass writes the lists, so its group 0 binds a placeholder in their place.
        let placeholder = d.create_buffer(&wgpu::BufferDescriptor { label: Some("no tile lights"), size: 16, usage: wgpu::BufferUsages::STORAGE, mapped_at_creation: false });
        let cull_frame_bg = frame_group(&placeholder);
        let cull_bg = d.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("cull"), layout: &self.cull_bgl, entries: &[entry(0, tile_lights.as_entire_binding())] });
        let n_cull_tiles = t.width.div_ceil(TILE) * t.height.div_ceil(TILE);
        let cull = |enc: &mut wgpu::CommandEncoder, timer: &Timer, i: u32| {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("cull"), timestamp_writes: timer.compute_writes(i) });
            pass.set_pipeline(&self.cull);
            pass.set_bind_group(0, &cull_frame_bg, &[]);
            pass.set_bind_group(1, &cull_bg, &[]);
            pass.dispatch_workgroups(n_cull_tiles.div_ceil(64), 1, 1);
        };
        let hdr_view = t.hdr.create_view(&Default::default());
        let ldr_view = t.ldr.create_view(&Default::default());
        let depth_view = t.depth.create_view(&Default::default());
        let tonemap_bg = self.gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("tonemap"),
            layout: &self.tonemap_bgl,
            entries: &[entry(0, s.frame_buf.as_entire_binding()), entry(1, wgpu::BindingResource::TextureView(&hdr_view))],
        });
        let tonemap = |enc: &mut wgpu::CommandEncoder, timer: &Timer, i: u32| {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("tonemap"),
                color_attachments: &[Some(color_attachment(&ldr_view, wgpu::LoadOp::Clear(wgpu::Color::BLACK)))],
                depth_stencil_attachment: None,
                timestamp_writes: timer.render_writes(i),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.tonemap);
            pass.set_bind_group(0, &tonemap_bg, &[]);
            pass.draw(0..3, 0..1);
        };
        let passes = match settings.path {
            ShadingPath::Forward => {
                let pipelines: Vec<Arc<wgpu::RenderPipeline>> = s.materials.iter().map(|m| self.forward_pipeline(m.method, m.glints_on)).collect::<Result<_>>()?;
                let forward = |enc: &mut wgpu::CommandEncoder, timer: &Timer, i: u32| {
                    let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                        label: Some("forward"),
                        color_attachments: &[Some(color_attachment(&hdr_view, wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT)))],
                        depth_stencil_attachment: Some(depth_attachment(&depth_view, wgpu::LoadOp::Clear(1.0))),
                        timestamp_writes: timer.render_writes(i),
                        occlusion_query_set: None,
                        multiview_mask: None,
                    });
                    pass.set_bind_group(0, &frame_bg, &[]);
                    draw_objects(&mut pass, s, Some(&pipelines));
                };
                let mut passes: Vec<(&'static str, crate::timing::PassFn<'_>)> = vec![("forward", &forward), ("tonemap", &tonemap)];
                if settings.cull_lights {
                    passes.insert(0, ("cull", &cull));
                }
                self.timer.lock().unwrap_or_else(|p| p.into_inner()).run(&self.gpu, &passes)?
            }
            ShadingPath::Deferred => {
                check_deferred_backend(self.gpu.info.backend)?;
                check_deferred_size(&self.gpu, t.width, t.height)?;
                if !self.gpu.device.features().contains(wgpu::Features::SHADER_EARLY_DEPTH_TEST) {
                    return Err(Error::new(format!("--path deferred needs early depth tests in fragment shaders, which {} lacks; use --path forward", self.gpu.describe())));
                }
                let core = self.deferred_core()?;
                let bufs = self.deferred_buffers(t);
                // Reset every method's indirect dispatch to (0, 1, 1) tiles.
                let args: Vec<u32> = (0..MAX_METHODS).flat_map(|_| [0u32, 1, 1]).collect();
                self.gpu.queue.write_buffer(&bufs.args, 0, bytemuck::cast_slice(&args));
                // Material texels: full size for a textured scene, else the 16-byte placeholder
                // (one element: arrayLength tells the shaders not to use it).
                let texel_placeholder;
                let texels = if s.textured {
                    t.material_texels.get_or_init(|| d.create_buffer(&wgpu::BufferDescriptor { label: Some("material texels"), size: u64::from(t.width) * u64::from(t.height) * MATERIAL_TEXEL_BYTES, usage: wgpu::BufferUsages::STORAGE, mapped_at_creation: false }))
                } else {
                    texel_placeholder = d.create_buffer(&wgpu::BufferDescriptor { label: Some("no material texels"), size: MATERIAL_TEXEL_BYTES, usage: wgpu::BufferUsages::STORAGE, mapped_at_creation: false });
                    &texel_placeholder
                };
                let gbuf_bg = d.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("gbuffer write"), layout: &core.gbuf_bgl, entries: &[entry(0, bufs.gbuffer.as_entire_binding()), entry(1, texels.as_entire_binding())] });
                let info_buf = d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("tile info"), contents: bytemuck::bytes_of(&bufs.info), usage: wgpu::BufferUsages::UNIFORM });
                let classify_bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("classify"),
                    layout: &core.classify_bgl,
                    entries: &[
                        entry(0, bufs.gbuffer.as_entire_binding()),
                        entry(1, wgpu::BindingResource::TextureView(&depth_view)),
                        entry(2, bufs.tiles.as_entire_binding()),
                        entry(3, bufs.args.as_entire_binding()),
                        entry(4, wgpu::BindingResource::TextureView(&hdr_view)),
                        entry(5, s.material_method.as_entire_binding()),
                        entry(6, info_buf.as_entire_binding()),
                    ],
                });
                let mut lights = Vec::new();
                for dm in &s.deferred_methods {
                    let info = TileInfoGpu { method: dm.index, ..bufs.info };
                    let ib = d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("tile info"), contents: bytemuck::bytes_of(&info), usage: wgpu::BufferUsages::UNIFORM });
                    let bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("deferred lighting"),
                        layout: &core.light_bgl,
                        entries: &[
                            entry(0, bufs.gbuffer.as_entire_binding()),
                            entry(1, wgpu::BindingResource::TextureView(&depth_view)),
                            entry(2, bufs.tiles.as_entire_binding()),
                            entry(3, wgpu::BindingResource::TextureView(&hdr_view)),
                            entry(4, s.material_method.as_entire_binding()),
                            entry(5, ib.as_entire_binding()),
                            entry(6, texels.as_entire_binding()),
                        ],
                    });
                    lights.push((self.lighting_pipeline(dm.method, dm.glints_on)?, bg, dm));
                }
                let depth = |enc: &mut wgpu::CommandEncoder, timer: &Timer, i: u32| {
                    let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                        label: Some("depth prepass"),
                        color_attachments: &[],
                        depth_stencil_attachment: Some(depth_attachment(&depth_view, wgpu::LoadOp::Clear(1.0))),
                        timestamp_writes: timer.render_writes(i),
                        occlusion_query_set: None,
                        multiview_mask: None,
                    });
                    pass.set_pipeline(&core.depth);
                    pass.set_bind_group(0, &frame_bg, &[]);
                    pass.set_bind_group(1, &gbuf_bg, &[]);
                    draw_objects(&mut pass, s, None);
                };
                let gbuffer = |enc: &mut wgpu::CommandEncoder, timer: &Timer, i: u32| {
                    let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                        label: Some("gbuffer"),
                        color_attachments: &[],
                        depth_stencil_attachment: Some(depth_attachment(&depth_view, wgpu::LoadOp::Load)),
                        timestamp_writes: timer.render_writes(i),
                        occlusion_query_set: None,
                        multiview_mask: None,
                    });
                    pass.set_pipeline(&core.gbuffer);
                    pass.set_bind_group(0, &frame_bg, &[]);
                    pass.set_bind_group(1, &gbuf_bg, &[]);
                    draw_objects(&mut pass, s, None);
                };
                let classify = |enc: &mut wgpu::CommandEncoder, timer: &Timer, i: u32| {
                    let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("classify"), timestamp_writes: timer.compute_writes(i) });
                    pass.set_pipeline(&core.classify);
                    pass.set_bind_group(0, &frame_bg, &[]);
                    pass.set_bind_group(1, &classify_bg, &[]);
                    pass.dispatch_workgroups(bufs.info.tiles_x, bufs.info.n_tiles / bufs.info.tiles_x, 1);
                };
                let lighting = |enc: &mut wgpu::CommandEncoder, timer: &Timer, i: u32| {
                    let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("lighting"), timestamp_writes: timer.compute_writes(i) });
                    pass.set_bind_group(0, &frame_bg, &[]);
                    for (p, bg, dm) in &lights {
                        pass.set_pipeline(p);
                        pass.set_bind_group(1, &dm.bind_group, &[]);
                        pass.set_bind_group(2, bg, &[]);
                        pass.dispatch_workgroups_indirect(&bufs.args, u64::from(dm.index) * 12);
                    }
                };
                let mut passes: Vec<(&'static str, crate::timing::PassFn<'_>)> =
                    vec![("depth", &depth), ("gbuffer", &gbuffer), ("classify", &classify), ("lighting", &lighting), ("tonemap", &tonemap)];
                if settings.cull_lights {
                    passes.insert(2, ("cull", &cull));
                }
                self.timer.lock().unwrap_or_else(|p| p.into_inner()).run(&self.gpu, &passes)?
            }
        };
        Ok(FrameTimes { passes })
    }

    fn deferred_buffers<'t>(&self, t: &'t Targets) -> &'t DeferredBuffers {
        t.deferred.get_or_init(|| {
            let d = &self.gpu.device;
            let tiles_x = t.width.div_ceil(TILE);
            let tiles_y = t.height.div_ceil(TILE);
            let n_tiles = tiles_x * tiles_y;
            use wgpu::BufferUsages as B;
            let mk = |label, size: u64, usage| d.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage, mapped_at_creation: false });
            DeferredBuffers {
                gbuffer: mk("gbuffer", u64::from(t.width) * u64::from(t.height) * GBUFFER_BYTES_PER_PIXEL, B::STORAGE),
                tiles: mk("tile lists", u64::from(n_tiles) * MAX_METHODS as u64 * 4, B::STORAGE),
                args: mk("dispatch args", MAX_METHODS as u64 * 12, B::STORAGE | B::INDIRECT | B::COPY_DST),
                info: TileInfoGpu { n_tiles, tiles_x, width: t.width, height: t.height, method: 0, _p: [0; 3] },
            }
        })
    }

    /// Linear HDR radiance (RGBA, alpha = coverage), row-major from the top.
    pub fn read_hdr(&self, t: &Targets) -> Result<Vec<[f32; 4]>> {
        let raw = self.read_texture(&t.hdr, t.width, t.height, 8)?;
        Ok(raw.chunks_exact(8).map(|px| {
            let h: &[half::f16] = bytemuck::cast_slice(px);
            [h[0].to_f32(), h[1].to_f32(), h[2].to_f32(), h[3].to_f32()]
        }).collect())
    }

    /// The light count of every culling tile after the last culled frame (tests, diagnostics).
    pub fn read_tile_light_counts(&self, t: &Targets, light_count: u32) -> Result<Vec<u32>> {
        let buf = t.tile_lights.lock().unwrap_or_else(|p| p.into_inner()).clone().ok_or_else(|| Error::new("no culled frame rendered yet"))?;
        let read = self.gpu.device.create_buffer(&wgpu::BufferDescriptor { label: Some("tile lights read"), size: buf.size(), usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ, mapped_at_creation: false });
        let mut enc = self.gpu.device.create_command_encoder(&Default::default());
        enc.copy_buffer_to_buffer(&buf, 0, &read, 0, buf.size());
        self.gpu.queue.submit([enc.finish()]);
        read.slice(..).map_async(wgpu::MapMode::Read, |_| {});
        self.gpu.wait()?;
        let words: Vec<u32> = bytemuck::cast_slice(&crate::gpu::mapped(&read)?).to_vec();
        let n = (t.width.div_ceil(TILE) * t.height.div_ceil(TILE)) as usize;
        Ok((0..n).map(|i| words[i * (light_count as usize + 1)]).collect())
    }

    /// Tone-mapped sRGB 8-bit pixels, row-major from the top.
    pub fn read_ldr(&self, t: &Targets) -> Result<Vec<[u8; 4]>> {
        let raw = self.read_texture(&t.ldr, t.width, t.height, 4)?;
        Ok(raw.chunks_exact(4).map(|p| [p[0], p[1], p[2], p[3]]).collect())
    }

    fn read_texture(&self, tex: &wgpu::Texture, w: u32, h: u32, bpp: u32) -> Result<Vec<u8>> {
        let row = padded_row(w, bpp);
        let buf = self.gpu.device.create_buffer(&wgpu::BufferDescriptor { label: Some("readback"), size: u64::from(row) * u64::from(h), usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ, mapped_at_creation: false });
        let mut enc = self.gpu.device.create_command_encoder(&Default::default());
        enc.copy_texture_to_buffer(
            tex.as_image_copy(),
            wgpu::TexelCopyBufferInfo { buffer: &buf, layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(row), rows_per_image: Some(h) } },
            wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        );
        self.gpu.queue.submit([enc.finish()]);
        buf.slice(..).map_async(wgpu::MapMode::Read, |_| {});
        self.gpu.wait()?;
        self.gpu.check("reading the image back")?;
        let data = crate::gpu::mapped(&buf)?;
        let mut out = Vec::with_capacity((w * h * bpp) as usize);
        for y in 0..h as usize {
            let start = y * row as usize;
            out.extend_from_slice(&data[start..start + (w * bpp) as usize]);
        }
        Ok(out)
    }
}

use bytemuck::Zeroable;

fn color_attachment(view: &wgpu::TextureView, load: wgpu::LoadOp<wgpu::Color>) -> wgpu::RenderPassColorAttachment<'_> {
    wgpu::RenderPassColorAttachment { view, depth_slice: None, resolve_target: None, ops: wgpu::Operations { load, store: wgpu::StoreOp::Store } }
}

fn depth_attachment(view: &wgpu::TextureView, load: wgpu::LoadOp<f32>) -> wgpu::RenderPassDepthStencilAttachment<'_> {
    wgpu::RenderPassDepthStencilAttachment { view, depth_ops: Some(wgpu::Operations { load, store: wgpu::StoreOp::Store }), stencil_ops: None }
}

/// Draws every object; with `pipelines`, switches pipeline and material bind group per material.
fn draw_objects(pass: &mut wgpu::RenderPass<'_>, s: &GpuScene, pipelines: Option<&[Arc<wgpu::RenderPipeline>]>) {
    let mut current: Option<usize> = None;
    for o in &s.objects {
        if current != Some(o.material) {
            if let Some(p) = pipelines {
                pass.set_pipeline(&p[o.material]);
                pass.set_bind_group(1, &s.materials[o.material].bind_group, &[]);
            }
            pass.set_bind_group(3, &s.materials[o.material].textures, &[]);
            current = Some(o.material);
        }
        let mesh = &s.meshes[&o.mesh];
        pass.set_bind_group(2, &o.bind_group, &[]);
        pass.set_vertex_buffer(0, mesh.vertices.slice(..));
        pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..mesh.count, 0, 0..1);
    }
}

/// A rendered image pair and its pass times.
pub struct RenderOutput {
    pub width: u32,
    pub height: u32,
    pub hdr: Vec<[f32; 4]>,
    pub ldr: Vec<[u8; 4]>,
    pub times: FrameTimes,
}

impl Renderer {
    /// Uploads, renders once and reads both images back.
    pub fn render_scene(&self, scene: &Scene, width: u32, height: u32, settings: &FrameSettings) -> Result<RenderOutput> {
        let targets = Targets::new(&self.gpu, width, height)?;
        let s = self.upload(scene)?;
        let times = self.render(&s, &targets, settings)?;
        Ok(RenderOutput { width, height, hdr: self.read_hdr(&targets)?, ldr: self.read_ldr(&targets)?, times })
    }
}

#[cfg(test)]
mod io_checks {
    use super::*;

    #[test]
    fn check_deferred_backend_refuses_gl() {
        // Issue 15, point 9: on GL the deferred pipelines fail wgpu's validation with a raw
        // error; the check must refuse GL by name, say what to use, and let the others through.
        let e = check_deferred_backend(wgpu::Backend::Gl).unwrap_err().0;
        assert!(e.contains("GL backend has no deferred path") && e.contains("--path forward") && e.contains("--backend vulkan"), "{e}");
        for b in [wgpu::Backend::Vulkan, wgpu::Backend::Metal, wgpu::Backend::Dx12] {
            assert!(check_deferred_backend(b).is_ok(), "{b:?} refused");
        }
    }

    #[test]
    fn sizes_parse_and_bad_ones_say_why() {
        assert_eq!(parse_size("640x360", "512x512").unwrap(), (640, 360));
        assert_eq!(parse_size(" 8 X 4 ", "512x512").unwrap(), (8, 4));
        let e = parse_size("-5x10", "512x512").unwrap_err().0;
        assert_eq!(e, "--size -5x10: width and height must be positive integers (at least 1), e.g. --size 512x512");
        assert!(parse_size("0x4", "512x512").unwrap_err().0.contains("positive integers"));
        assert!(parse_size("big", "512x512").unwrap_err().0.contains("expected WIDTHxHEIGHT"));
        assert!(parse_size("1.5x2", "512x512").unwrap_err().0.contains("expected WIDTHxHEIGHT"));
        assert!(parse_size("99999999999x2", "512x512").unwrap_err().0.contains("too large"));
    }
}
