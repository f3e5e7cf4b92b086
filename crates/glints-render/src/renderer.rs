//! The renderer: pipelines per method, scene upload, the forward path and tone mapping.
//!
//! Two shading paths, both calling the same `shade()` of `shaders/shade.wgsl`: forward (the
//! fragment shader shades) and deferred (a visibility buffer, then tile classification and
//! compute lighting per method that rebuilds the attributes from the visible triangle).

use crate::error::{Error, Result};
use crate::gpu::Gpu;
use crate::gpu_types::{FrameGpu, LightGpu, ObjectGpu, TILE, TileInfoGpu};
use crate::mesh::{MeshKind, Vertex};
use crate::scene::Scene;
use crate::timing::{PassTime, Timer};
use glam::Mat4;
use glints_methods::MethodInfo;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use wgpu::util::DeviceExt;

pub const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// What the output bytes are: sRGB-encoded RGBA8 (a texture to show them in has this format).
/// The `ldr` target itself is [`LDR_STORAGE_FORMAT`], written by the compute tone mapper with
/// the encoding done in the shader (sRGB formats cannot be storage textures); copies between
/// the two are allowed (they differ only in sRGB-ness), and `ldr` can be viewed as this format.
pub const LDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
pub const LDR_STORAGE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// The visibility buffer: one id per pixel (`shaders/visibility_layout.wgsl`).
pub const VIS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
/// Bits of the triangle index in a visibility id; the draw index + 1 takes the other 12.
pub const VIS_TRIANGLE_BITS: u32 = 20;
/// Most objects (draws) a deferred frame can name: draw + 1 in 12 bits, 0 = no object.
pub const VIS_MAX_DRAWS: usize = (1 << (32 - VIS_TRIANGLE_BITS)) - 1;
/// Most triangles per mesh a deferred frame can name.
pub const VIS_MAX_TRIANGLES: usize = 1 << VIS_TRIANGLE_BITS;
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

pub const VIEW_WGSL: &str = include_str!("../shaders/view.wgsl");
pub const LIGHTS_WGSL: &str = include_str!("../shaders/lights.wgsl");
pub const SHADE_WGSL: &str = include_str!("../shaders/shade.wgsl");
pub const RASTER_WGSL: &str = include_str!("../shaders/raster.wgsl");
pub const FORWARD_WGSL: &str = include_str!("../shaders/forward.wgsl");
pub const VISIBILITY_LAYOUT_WGSL: &str = include_str!("../shaders/visibility_layout.wgsl");
pub const VISIBILITY_WGSL: &str = include_str!("../shaders/visibility.wgsl");
pub const CLASSIFY_WGSL: &str = include_str!("../shaders/classify.wgsl");
pub const LIGHTING_WGSL: &str = include_str!("../shaders/lighting.wgsl");
pub const TEX_IMPLICIT_WGSL: &str = include_str!("../shaders/tex_implicit.wgsl");
pub const TEX_GRAD_WGSL: &str = include_str!("../shaders/tex_grad.wgsl");
pub const CULL_WGSL: &str = include_str!("../shaders/cull.wgsl");
pub const MATERIAL_TEX_WGSL: &str = include_str!("../shaders/material_tex.wgsl");
pub const TONEMAP_WGSL: &str = include_str!("../shaders/tonemap.wgsl");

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
    /// Depth of both paths' raster pass (Depth32Float); the deferred path binds it to
    /// classification too (for depth-bounded light culling).
    depth: wgpu::Texture,
    deferred: std::sync::OnceLock<DeferredBuffers>,
    /// Light-culling lists (grown on demand: their size depends on the scene's light count).
    tile_lights: Mutex<Option<Arc<wgpu::Buffer>>>,
}

/// The deferred path's per-size targets (made on its first frame at this size).
struct DeferredBuffers {
    /// The visibility buffer (R32Uint, 4 bytes a pixel).
    vis: wgpu::Texture,
    /// Per pipeline slot, the list of tiles it lights ([`slot_count`] lists of `n_tiles` words).
    tiles: wgpu::Buffer,
    /// Per slot, its indirect dispatch (x = tiles listed, 1, 1).
    args: wgpu::Buffer,
    info: TileInfoGpu,
}

/// Lighting pipeline slots of the deferred path: one per (registry method, glints on/off).
/// Classification's per-tile bit set has `slot_count().div_ceil(32)` words (composed into
/// classify.wgsl), so the registry may hold any number of methods.
pub fn slot_count() -> usize {
    2 * glints_methods::methods().len()
}

/// Bytes of the deferred tile lists at this size: one word per tile per slot.
fn tile_list_bytes(width: u32, height: u32) -> u64 {
    u64::from(width.div_ceil(TILE) * height.div_ceil(TILE)) * slot_count() as u64 * 4
}

/// Checks that the deferred path's buffers of this size fit the adapter's storage-buffer
/// limit. Its only per-size buffer is the tile lists (a word per 16x16 tile per pipeline slot,
/// 1.8 MB at 3840x2160): any size whose image fits the adapter does.
pub fn check_deferred_size(gpu: &Gpu, width: u32, height: u32) -> Result<()> {
    let bytes = tile_list_bytes(width, height);
    let max = gpu.device.limits().max_storage_buffer_binding_size;
    if bytes > max {
        return Err(Error::new(format!(
            "--size {width}x{height} with --path deferred: the tile lists need {bytes} bytes, above this adapter's storage-buffer limit of {max}; choose a smaller size or --path forward"
        )));
    }
    Ok(())
}

/// Checks a scene against the visibility buffer's limits (`VIS_MAX_DRAWS` objects,
/// `VIS_MAX_TRIANGLES` triangles per mesh) and the storage-buffer limit for the scene's
/// geometry, which deferred lighting reads. The message names the limit and what to do.
pub fn check_visibility_limits(draws: usize, max_triangles: usize, geometry_bytes: u64, max_binding: u64) -> Result<()> {
    if draws > VIS_MAX_DRAWS {
        return Err(Error::new(format!(
            "--path deferred: the scene has {draws} objects, more than the {VIS_MAX_DRAWS} the visibility buffer can name ({} bits of draw index); merge objects or use --path forward",
            32 - VIS_TRIANGLE_BITS
        )));
    }
    if max_triangles > VIS_MAX_TRIANGLES {
        return Err(Error::new(format!(
            "--path deferred: a mesh of the scene has {max_triangles} triangles, more than the {VIS_MAX_TRIANGLES} the visibility buffer can name ({VIS_TRIANGLE_BITS} bits of triangle index); split the mesh or use --path forward"
        )));
    }
    if geometry_bytes > max_binding {
        return Err(Error::new(format!(
            "--path deferred: the scene's vertices and indices take {geometry_bytes} bytes, above this adapter's storage-buffer limit of {max_binding}, which deferred lighting reads them through; use a smaller scene or --path forward"
        )));
    }
    Ok(())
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
            ldr: gpu.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("ldr"),
                size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: LDR_STORAGE_FORMAT,
                usage: U::STORAGE_BINDING | U::TEXTURE_BINDING | U::COPY_SRC,
                view_formats: &[LDR_FORMAT],
            }),
            depth: tex("depth", DEPTH_FORMAT, U::RENDER_ATTACHMENT | U::TEXTURE_BINDING),
            deferred: std::sync::OnceLock::new(),
            tile_lights: Mutex::new(None),
        })
    }
}

/// A mesh's place in the scene geometry buffer.
struct GpuMesh {
    /// First index, counted from the start of the index region.
    first_index: u32,
    base_vertex: u32,
    count: u32,
}

struct GpuMaterial {
    method: &'static MethodInfo,
    glints_on: bool,
    bind_group: wgpu::BindGroup,
    /// Group 3: the material's textures (placeholders without).
    textures: wgpu::BindGroup,
}

/// One (method, glints on) of a scene in the deferred path: its lighting pipeline's group 1
/// and its dispatches.
struct DeferredMethod {
    method: &'static MethodInfo,
    glints_on: bool,
    /// Its list and dispatch slot: [`pipeline_slot`].
    index: u32,
    bind_group: wgpu::BindGroup,
    /// One dispatch over the slot's tiles per entry: `(TileInfo.material, the material whose
    /// group 3 it binds)`. Untextured materials share one (NO_MATERIAL, placeholders); each
    /// textured material has its own, which binds its textures.
    dispatches: Vec<(u32, usize)>,
}

/// `TileInfo.material` of a dispatch over the slot's untextured materials (visibility_layout.wgsl).
const NO_MATERIAL: u32 = u32::MAX;
/// Bit 31 of a `material_method` word: the material has textures (visibility_layout.wgsl).
const MATERIAL_TEXTURED: u32 = 1 << 31;

struct GpuObject {
    mesh: MeshKind,
    material: usize,
    bind_group: wgpu::BindGroup,
}

/// The scene's meshes in one buffer: vertices (`Vertex`, 48 bytes), then indices (u32),
/// bound as vertex and index buffers by the raster passes and as storage by deferred lighting.
struct Geometry {
    buffer: wgpu::Buffer,
    /// Byte offset of the index region.
    index_offset: u64,
}

/// A scene uploaded to the GPU. Camera and frame settings are set per frame.
pub struct GpuScene {
    frame_buf: wgpu::Buffer,
    light_buf: wgpu::Buffer,
    meshes: HashMap<MeshKind, GpuMesh>,
    geometry: Geometry,
    materials: Vec<GpuMaterial>,
    /// In draw order (grouped by pipeline); `ObjectGpu::draw` is the index here.
    objects: Vec<GpuObject>,
    /// Every object's `ObjectGpu`, in draw order (deferred classification and lighting).
    objects_storage: wgpu::Buffer,
    light_count: u32,
    /// Per material: its pipeline slot, | MATERIAL_TEXTURED (visibility_layout.wgsl).
    material_method: wgpu::Buffer,
    deferred_methods: Vec<DeferredMethod>,
    /// Why this scene cannot take the deferred path (visibility-buffer limits), if so:
    /// found at upload, returned by a deferred frame.
    deferred_refusal: Option<Error>,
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
    tonemap: wgpu::ComputePipeline,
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
    classify_bgl: wgpu::BindGroupLayout,
    light_bgl: wgpu::BindGroupLayout,
    visibility: wgpu::RenderPipeline,
    classify: wgpu::ComputePipeline,
}

fn storage_entry(binding: u32, vis: wgpu::ShaderStages, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry { binding, visibility: vis, ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Storage { read_only }, has_dynamic_offset: false, min_binding_size: None }, count: None }
}

fn depth_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry { binding, visibility: wgpu::ShaderStages::COMPUTE, ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Depth, view_dimension: wgpu::TextureViewDimension::D2, multisampled: false }, count: None }
}

fn storage_texture_entry(binding: u32, format: wgpu::TextureFormat) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry { binding, visibility: wgpu::ShaderStages::COMPUTE, ty: wgpu::BindingType::StorageTexture { access: wgpu::StorageTextureAccess::WriteOnly, format, view_dimension: wgpu::TextureViewDimension::D2 }, count: None }
}

fn hdr_storage_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    storage_texture_entry(binding, HDR_FORMAT)
}

fn texture_entry(binding: u32, sample_type: wgpu::TextureSampleType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry { binding, visibility: wgpu::ShaderStages::COMPUTE, ty: wgpu::BindingType::Texture { sample_type, view_dimension: wgpu::TextureViewDimension::D2, multisampled: false }, count: None }
}

fn entry<'a>(binding: u32, resource: wgpu::BindingResource<'a>) -> wgpu::BindGroupEntry<'a> {
    wgpu::BindGroupEntry { binding, resource }
}

fn uniform_entry(binding: u32, vis: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry { binding, visibility: vis, ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, min_binding_size: None }, count: None }
}

/// The forward module of one method: common files, method, adapter, view, lights, light loop,
/// vertex stage, material textures, fragment stage.
pub fn forward_source(m: &MethodInfo) -> String {
    glints_methods::shaders::compose(m, &[VIEW_WGSL, LIGHTS_WGSL, SHADE_WGSL, RASTER_WGSL, MATERIAL_TEX_WGSL, TEX_IMPLICIT_WGSL, FORWARD_WGSL].join("\n"))
}

/// The deferred lighting module of one method (attribute rebuild, textures, light loop).
pub fn deferred_source(m: &MethodInfo) -> String {
    glints_methods::shaders::compose(m, &[VIEW_WGSL, LIGHTS_WGSL, SHADE_WGSL, VISIBILITY_LAYOUT_WGSL, MATERIAL_TEX_WGSL, TEX_GRAD_WGSL, LIGHTING_WGSL].join("\n"))
}

/// The method-independent visibility module (the deferred path's raster pass). It needs
/// `@builtin(primitive_index)`, whose enable directive must open the module.
pub fn visibility_source() -> String {
    ["enable primitive_index;".into(), glints_methods::shaders::common(), VIEW_WGSL.into(), LIGHTS_WGSL.into(), RASTER_WGSL.into(), VISIBILITY_LAYOUT_WGSL.into(), VISIBILITY_WGSL.into()].join("\n")
}

/// The method-independent tile classification module, with its bit set sized for
/// [`slot_count`] slots.
pub fn classify_source() -> String {
    let words = format!("// Words of the per-tile set of lighting slots (renderer.rs `slot_count`).\nconst SLOT_WORDS: u32 = {}u;", slot_count().div_ceil(32));
    [glints_methods::shaders::common(), VIEW_WGSL.into(), LIGHTS_WGSL.into(), VISIBILITY_LAYOUT_WGSL.into(), words, CLASSIFY_WGSL.into()].join("\n")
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
/// sets, its tile list and its indirect dispatch: 2 x registry index, + 1 for glints off
/// (below [`slot_count`]).
fn pipeline_slot(m: &MethodInfo, glints_on: bool) -> u32 {
    2 * method_index(m) + u32::from(!glints_on)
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
            entries: &[uniform_entry(0, wgpu::ShaderStages::COMPUTE), texture_entry(1, wgpu::TextureSampleType::Float { filterable: false }), storage_texture_entry(2, LDR_STORAGE_FORMAT)],
        });
        let src = [VIEW_WGSL, TONEMAP_WGSL].join("\n");
        let module = gpu.shader("tonemap", &src)?;
        let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("tonemap"), bind_group_layouts: &[Some(&tonemap_bgl)], immediate_size: 0 });
        let tonemap = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor { label: Some("tonemap"), layout: Some(&layout), module: &module, entry_point: Some("tonemap"), compilation_options: Default::default(), cache: None });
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
        if !self.gpu.device.features().contains(wgpu::Features::PRIMITIVE_INDEX) {
            return Err(Error::new(format!(
                "--path deferred needs the triangle index in fragment shaders (primitive-index), which {} lacks; use --path forward",
                self.gpu.describe()
            )));
        }
        let d = &self.gpu.device;
        let c = wgpu::ShaderStages::COMPUTE;
        let uint = wgpu::TextureSampleType::Uint;
        let classify_bgl = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("classify"),
            entries: &[texture_entry(0, uint), depth_entry(1), storage_entry(2, c, false), storage_entry(3, c, false), hdr_storage_entry(4), storage_entry(5, c, true), uniform_entry(6, c), storage_entry(7, c, true)],
        });
        let light_bgl = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("deferred lighting"),
            entries: &[texture_entry(0, uint), storage_entry(1, c, true), hdr_storage_entry(2), storage_entry(3, c, true), uniform_entry(4, c), storage_entry(5, c, true), storage_entry(6, c, true)],
        });
        let module = self.gpu.shader("visibility", &visibility_source())?;
        let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("visibility"), bind_group_layouts: &[Some(&self.frame_bgl), None, Some(&self.object_bgl)], immediate_size: 0 });
        // Positions only: the first 12 bytes of each `Vertex`.
        let attrs = wgpu::vertex_attr_array![0 => Float32x3];
        let vbuf = [Some(wgpu::VertexBufferLayout { array_stride: std::mem::size_of::<Vertex>() as u64, step_mode: wgpu::VertexStepMode::Vertex, attributes: &attrs })];
        let visibility = d.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("visibility"),
            layout: Some(&layout),
            vertex: wgpu::VertexState { module: &module, entry_point: Some("vs_vis"), compilation_options: Default::default(), buffers: &vbuf },
            primitive: wgpu::PrimitiveState { cull_mode: Some(wgpu::Face::Back), ..Default::default() },
            depth_stencil: Some(wgpu::DepthStencilState { format: DEPTH_FORMAT, depth_write_enabled: Some(true), depth_compare: Some(wgpu::CompareFunction::Less), stencil: Default::default(), bias: Default::default() }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState { module: &module, entry_point: Some("fs_vis"), compilation_options: Default::default(), targets: &[Some(VIS_FORMAT.into())] }),
            multiview_mask: None,
            cache: None,
        });
        let cmodule = self.gpu.shader("classify", &classify_source())?;
        let clayout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("classify"), bind_group_layouts: &[Some(&self.frame_bgl), Some(&classify_bgl)], immediate_size: 0 });
        let classify = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor { label: Some("classify"), layout: Some(&clayout), module: &cmodule, entry_point: Some("classify"), compilation_options: Default::default(), cache: None });
        self.gpu.check("creating the deferred pipelines")?;
        let _ = self.deferred.set(DeferredCore { classify_bgl, light_bgl, visibility, classify });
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
            bind_group_layouts: &[Some(&self.frame_bgl), Some(&self.method_gpu(m)?.deferred_layout), Some(&core.light_bgl), Some(&self.tex_bgl)],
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
        // Every mesh the objects use, once, in one geometry buffer: vertices, then indices.
        let mut meshes = HashMap::new();
        let mut vertices: Vec<Vertex> = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let mut max_triangles = 0usize;
        for o in &scene.objects {
            if let std::collections::hash_map::Entry::Vacant(e) = meshes.entry(o.mesh) {
                let m = scene.mesh_data(o.mesh);
                max_triangles = max_triangles.max(m.indices.len() / 3);
                e.insert(GpuMesh { first_index: indices.len() as u32, base_vertex: vertices.len() as u32, count: m.indices.len() as u32 });
                vertices.extend_from_slice(&m.vertices);
                indices.extend_from_slice(&m.indices);
            }
        }
        if vertices.is_empty() {
            vertices.push(Vertex::zeroed()); // buffers cannot be empty
        }
        let index_offset = std::mem::size_of_val(vertices.as_slice()) as u64;
        let mut geo_bytes: Vec<u8> = bytemuck::cast_slice(&vertices).to_vec();
        geo_bytes.extend_from_slice(bytemuck::cast_slice(&indices));
        let geometry = Geometry { buffer: buf("geometry", &geo_bytes, B::VERTEX | B::INDEX | B::STORAGE), index_offset };
        let deferred_refusal = check_visibility_limits(scene.objects.len(), max_triangles, geo_bytes.len() as u64, d.limits().max_storage_buffer_binding_size).err();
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
        let textured: Vec<bool> = scene.materials.iter().map(|m| m.textures.as_ref().is_some_and(|t| t.flags() != 0)).collect();
        // Deferred: every material's data as storage arrays, indexed by the object's material.
        let mat_gpu: Vec<glints_methods::MaterialGpu> = scene.materials.iter().map(|m| m.base.to_gpu(m.glints_on)).collect();
        let materials_storage = buf("materials", bytemuck::cast_slice(&mat_gpu), B::STORAGE);
        let mut mm: Vec<u32> = scene.materials.iter().zip(&textured).map(|(m, &t)| pipeline_slot(m.method, m.glints_on) | if t { MATERIAL_TEXTURED } else { 0 }).collect();
        if mm.is_empty() {
            mm.push(0); // storage buffers cannot be empty
        }
        let material_method = buf("material method", bytemuck::cast_slice(&mm), B::STORAGE);
        let mut deferred_methods: Vec<DeferredMethod> = Vec::new();
        for (mi, m) in scene.materials.iter().enumerate() {
            // This material's dispatch: its own if textured, else its slot's untextured one.
            let dispatch = if textured[mi] { (mi as u32, mi) } else { (NO_MATERIAL, mi) };
            if let Some(x) = deferred_methods.iter_mut().find(|x| x.method.id == m.method.id && x.glints_on == m.glints_on) {
                if !x.dispatches.iter().any(|(k, _)| *k == dispatch.0) {
                    x.dispatches.push(dispatch);
                }
                continue;
            }
            // The glints-on and glints-off pipelines of one method read the same group 1.
            if let Some(twin) = deferred_methods.iter().find(|x| x.method.id == m.method.id) {
                let bind_group = twin.bind_group.clone();
                deferred_methods.push(DeferredMethod { method: m.method, glints_on: m.glints_on, index: pipeline_slot(m.method, m.glints_on), bind_group, dispatches: vec![dispatch] });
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
            deferred_methods.push(DeferredMethod { method: m.method, glints_on: m.glints_on, index: pipeline_slot(m.method, m.glints_on), bind_group, dispatches: vec![dispatch] });
        }
        // Draw order: grouped by pipeline (fewer switches); an object's draw index is its place here.
        let mut order: Vec<usize> = (0..scene.objects.len()).collect();
        order.sort_by_key(|&i| {
            let m = &materials[scene.objects[i].material];
            (m.method.id, m.glints_on)
        });
        let mut objects = Vec::new();
        let mut object_gpu = Vec::new();
        for (draw, &i) in order.iter().enumerate() {
            let o = &scene.objects[i];
            let mesh = &meshes[&o.mesh];
            let g = ObjectGpu {
                model: o.transform.to_cols_array_2d(),
                normal_mat: o.transform.inverse().transpose().to_cols_array_2d(),
                material: o.material as u32,
                draw: draw as u32,
                index_word: (index_offset / 4) as u32 + mesh.first_index,
                base_vertex: mesh.base_vertex,
            };
            let b = buf("object", bytemuck::bytes_of(&g), B::UNIFORM);
            let bind_group = d.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("object"), layout: &self.object_bgl, entries: &[wgpu::BindGroupEntry { binding: 0, resource: b.as_entire_binding() }] });
            objects.push(GpuObject { mesh: o.mesh, material: o.material, bind_group });
            object_gpu.push(g);
        }
        if object_gpu.is_empty() {
            object_gpu.push(ObjectGpu::zeroed()); // storage buffers cannot be empty
        }
        let objects_storage = buf("objects", bytemuck::cast_slice(&object_gpu), B::STORAGE);
        self.gpu.check("uploading the scene")?;
        Ok(GpuScene { frame_buf, light_buf, meshes, geometry, materials, objects, objects_storage, light_count, material_method, deferred_methods, deferred_refusal, scene: scene.clone() })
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
            entries: &[entry(0, s.frame_buf.as_entire_binding()), entry(1, wgpu::BindingResource::TextureView(&hdr_view)), entry(2, wgpu::BindingResource::TextureView(&ldr_view))],
        });
        let tonemap = |enc: &mut wgpu::CommandEncoder, timer: &Timer, i: u32| {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("tonemap"), timestamp_writes: timer.compute_writes(i) });
            pass.set_pipeline(&self.tonemap);
            pass.set_bind_group(0, &tonemap_bg, &[]);
            pass.dispatch_workgroups(t.width.div_ceil(16), t.height.div_ceil(16), 1);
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
                check_deferred_size(&self.gpu, t.width, t.height)?;
                if let Some(e) = &s.deferred_refusal {
                    return Err(e.clone());
                }
                let core = self.deferred_core()?;
                let bufs = self.deferred_buffers(t);
                let vis_view = bufs.vis.create_view(&Default::default());
                // Reset every slot's indirect dispatch to (0, 1, 1) tiles.
                let args: Vec<u32> = (0..slot_count()).flat_map(|_| [0u32, 1, 1]).collect();
                self.gpu.queue.write_buffer(&bufs.args, 0, bytemuck::cast_slice(&args));
                let info_buf = d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("tile info"), contents: bytemuck::bytes_of(&bufs.info), usage: wgpu::BufferUsages::UNIFORM });
                let classify_bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("classify"),
                    layout: &core.classify_bgl,
                    entries: &[
                        entry(0, wgpu::BindingResource::TextureView(&vis_view)),
                        entry(1, wgpu::BindingResource::TextureView(&depth_view)),
                        entry(2, bufs.tiles.as_entire_binding()),
                        entry(3, bufs.args.as_entire_binding()),
                        entry(4, wgpu::BindingResource::TextureView(&hdr_view)),
                        entry(5, s.material_method.as_entire_binding()),
                        entry(6, info_buf.as_entire_binding()),
                        entry(7, s.objects_storage.as_entire_binding()),
                    ],
                });
                // Per dispatch: pipeline, group 1 (the method's), group 2 (its slot and
                // material), group 3 (the material's textures), slot.
                let mut lights = Vec::new();
                for dm in &s.deferred_methods {
                    let pipeline = self.lighting_pipeline(dm.method, dm.glints_on)?;
                    for &(material, tex_of) in &dm.dispatches {
                        let info = TileInfoGpu { method: dm.index, material, ..bufs.info };
                        let ib = d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("tile info"), contents: bytemuck::bytes_of(&info), usage: wgpu::BufferUsages::UNIFORM });
                        let bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
                            label: Some("deferred lighting"),
                            layout: &core.light_bgl,
                            entries: &[
                                entry(0, wgpu::BindingResource::TextureView(&vis_view)),
                                entry(1, bufs.tiles.as_entire_binding()),
                                entry(2, wgpu::BindingResource::TextureView(&hdr_view)),
                                entry(3, s.material_method.as_entire_binding()),
                                entry(4, ib.as_entire_binding()),
                                entry(5, s.objects_storage.as_entire_binding()),
                                entry(6, s.geometry.buffer.as_entire_binding()),
                            ],
                        });
                        lights.push((pipeline.clone(), bg, dm, tex_of));
                    }
                }
                let visibility = |enc: &mut wgpu::CommandEncoder, timer: &Timer, i: u32| {
                    let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                        label: Some("visibility"),
                        color_attachments: &[Some(color_attachment(&vis_view, wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT)))],
                        depth_stencil_attachment: Some(depth_attachment(&depth_view, wgpu::LoadOp::Clear(1.0))),
                        timestamp_writes: timer.render_writes(i),
                        occlusion_query_set: None,
                        multiview_mask: None,
                    });
                    pass.set_pipeline(&core.visibility);
                    pass.set_bind_group(0, &frame_bg, &[]);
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
                    for (p, bg, dm, tex_of) in &lights {
                        pass.set_pipeline(p);
                        pass.set_bind_group(1, &dm.bind_group, &[]);
                        pass.set_bind_group(2, bg, &[]);
                        pass.set_bind_group(3, &s.materials[*tex_of].textures, &[]);
                        pass.dispatch_workgroups_indirect(&bufs.args, u64::from(dm.index) * 12);
                    }
                };
                let mut passes: Vec<(&'static str, crate::timing::PassFn<'_>)> = vec![("visibility", &visibility), ("classify", &classify), ("lighting", &lighting), ("tonemap", &tonemap)];
                if settings.cull_lights {
                    passes.insert(1, ("cull", &cull));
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
                vis: d.create_texture(&wgpu::TextureDescriptor {
                    label: Some("visibility"),
                    size: wgpu::Extent3d { width: t.width, height: t.height, depth_or_array_layers: 1 },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: VIS_FORMAT,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                }),
                tiles: mk("tile lists", tile_list_bytes(t.width, t.height), B::STORAGE),
                args: mk("dispatch args", slot_count() as u64 * 12, B::STORAGE | B::INDIRECT | B::COPY_DST),
                info: TileInfoGpu { n_tiles, tiles_x, width: t.width, height: t.height, method: 0, material: NO_MATERIAL, _p: [0; 2] },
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

/// Draws every object from the scene geometry buffer. With `pipelines` (forward), switches
/// pipeline, material group 1 and textures group 3 per material; without (visibility pass,
/// whose pipeline is set), only the object's group 2.
fn draw_objects(pass: &mut wgpu::RenderPass<'_>, s: &GpuScene, pipelines: Option<&[Arc<wgpu::RenderPipeline>]>) {
    if s.objects.is_empty() {
        return;
    }
    let mut current: Option<usize> = None;
    pass.set_vertex_buffer(0, s.geometry.buffer.slice(..s.geometry.index_offset));
    pass.set_index_buffer(s.geometry.buffer.slice(s.geometry.index_offset..), wgpu::IndexFormat::Uint32);
    for o in &s.objects {
        if let Some(p) = pipelines
            && current != Some(o.material)
        {
            pass.set_pipeline(&p[o.material]);
            pass.set_bind_group(1, &s.materials[o.material].bind_group, &[]);
            pass.set_bind_group(3, &s.materials[o.material].textures, &[]);
            current = Some(o.material);
        }
        let mesh = &s.meshes[&o.mesh];
        pass.set_bind_group(2, &o.bind_group, &[]);
        pass.draw_indexed(mesh.first_index..mesh.first_index + mesh.count, mesh.base_vertex as i32, 0..1);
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
