//! Environment lighting, the GPU half: the textures the shading passes and the background read
//! (`shaders/env_light.wgsl`, `shaders/tonemap.wgsl`), made once per environment at load by
//! compute passes (`shaders/env_prefilter.wgsl`):
//!
//! - `radiance`: the base image ([`crate::env::BASE_W`] × [`crate::env::BASE_H`], Rgba16Float)
//!   and its mip chain down to 2 × 1 (each level the solid-angle-weighted mean of 2 × 2 texels);
//! - `prefiltered`: 2 × [`ENV_LEVELS`] layers of [`PREFILTER_W`] × [`PREFILTER_H`] (layer
//!   ndf × ENV_LEVELS + k, ndf 0 GGX, 1 Beckmann); level k is the radiance convolved with the
//!   NDF lobe of α = (k / (ENV_LEVELS − 1))² at n = v = r (Karis 2013's split sum), by filtered
//!   importance sampling (Křivánek & Colbert 2008) of [`PREFILTER_SAMPLES`] Hammersley points.
//!   Layers rather than a mip chain: a wide lobe's response to a sun still changes over tens of
//!   degrees, which a halved-per-level chain (22° texels at α = 0.64) cut to 20 % errors; 12
//!   levels, because interpolating a sun's peaked response between α levels overshoots
//!   (8 levels: 23 % at α 0.2 on the sun, 12 levels: 16 %); shading reads two layers and
//!   interpolates in √α;
//! - `irradiance`: [`IRRADIANCE_W`] × [`IRRADIANCE_H`], E(n) summed exactly over every texel of
//!   radiance level [`IRRADIANCE_SOURCE_LEVEL`] (64 × 32) — no spherical-harmonics ringing
//!   around a sun;
//! - `dfg`: the split-sum table of `env::dfg_table` (32 × 32, two layers), made on the CPU;
//! - `regions` (issue 21, glints under the environment; bound only for methods with an
//!   environment entry point): the indicator functions of regions 1–3 of the partition
//!   (`env::Regions`; region 0 is 1 − their sum) as an Rgba16Float base image with its own mip
//!   chain, filtered with the NDF exactly as the radiance is (`prefilter`, the same α levels
//!   and layers): texel (r, g, b) = the probability that a microfacet of a mirror-direction-r
//!   lobe reflects region 1, 2, 3. Made once per environment at load with the rest (not per
//!   frame: the partition lives in the environment's frame and rotation is applied at lookup,
//!   so neither rotation nor intensity changes it), and only for scenes that have a material
//!   with glints under the environment (`EnvGpu::new`'s `with_regions`; else a 1 × 1
//!   placeholder). The regions' levels go to `EnvInfo.levels`.
//!
//! Rgba16Float stores at most 65 504: an environment brighter than [`STORE_MAX`] is stored
//! divided by a power of two (`scale`), which the shading multiplies back (EnvInfo.intensity).
//! Memory: radiance 5.6 MB, prefiltered 1.6 MB, irradiance 4 KB, DFG 16 KB; the regions' base
//! image and mips 5.6 MB (kept only while filtering) and their filtered layers 1.6 MB
//! (ARCHITECTURE.md).

use crate::env::{self, Environment, BASE_H, BASE_W, DFG_N};
use crate::error::Result;
use crate::gpu::Gpu;
use glints_methods::reference::Dist;
use half::f16;
use wgpu::util::DeviceExt;

pub const ENV_LEVELS: u32 = 12;
pub const PREFILTER_W: u32 = 128;
pub const PREFILTER_H: u32 = 64;
pub const PREFILTER_SAMPLES: u32 = 512;
pub const IRRADIANCE_W: u32 = 32;
pub const IRRADIANCE_H: u32 = 16;
pub const IRRADIANCE_SOURCE_LEVEL: u32 = 4;
/// Largest radiance stored unscaled (half of f16's maximum, for filtering headroom).
pub const STORE_MAX: f32 = 32768.0;
/// Mip levels of the base radiance map: 1024 × 512 down to 2 × 1.
pub const RADIANCE_LEVELS: u32 = 10;

const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// `EnvInfo` of `shaders/env_common.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct EnvInfoGpu {
    pub rot_cos: f32,
    pub rot_sin: f32,
    pub intensity: f32,
    pub enabled: u32,
    pub max_level: f32,
    pub background: u32,
    pub _p: [u32; 2],
    /// Mean luminance of the environment's regions (`env::Regions::levels`), for glints under
    /// the environment (only their ratios matter: the stored scale and intensity cancel).
    pub levels: [f32; 4],
}

/// Whether the renderer shades the environment for a method: as its contract declares
/// (`Lights.environment`; every method does today). The per-frame values are `Frame.env`, not
/// a uniform binding of their own: Mesa 22.3's lavapipe segfaulted drawing the forward
/// pipelines of deliot2023, chermain2020 and kemppinen2025 once group 0 held one more uniform
/// binding, even one the shader never read (ARCHITECTURE.md "Environment lighting").
pub fn env_supported(m: &glints_methods::MethodInfo) -> bool {
    m.contract.lights.shades_environment()
}

/// Whether a method shades glints under the environment (its own `<id>_eval_env`): it then
/// binds the filtered region maps too.
pub fn env_glints(m: &glints_methods::MethodInfo) -> bool {
    m.contract.lights.has_env_entry_point()
}

/// The first group-1 binding of the environment's textures for a method (after its resources):
/// prefiltered, irradiance, DFG.
pub fn env_first_binding(m: &glints_methods::MethodInfo) -> u32 {
    crate::resources::FIRST_RESOURCE_BINDING + m.resources.len() as u32
}

/// Group-1 layout entries of the environment's textures (after the method's resources).
pub fn env_entries(m: &glints_methods::MethodInfo, vis: wgpu::ShaderStages) -> Vec<wgpu::BindGroupLayoutEntry> {
    if !env_supported(m) {
        return Vec::new();
    }
    let b = env_first_binding(m);
    let tex = |binding: u32, dim: wgpu::TextureViewDimension| wgpu::BindGroupLayoutEntry { binding, visibility: vis, ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Float { filterable: false }, view_dimension: dim, multisampled: false }, count: None };
    let mut v = vec![tex(b, wgpu::TextureViewDimension::D2Array), tex(b + 1, wgpu::TextureViewDimension::D2), tex(b + 2, wgpu::TextureViewDimension::D2Array)];
    if env_glints(m) {
        v.push(tex(b + 3, wgpu::TextureViewDimension::D2Array));
    }
    v
}

impl EnvGpu {
    /// Group-1 bind group entries of the environment's textures for a method.
    pub fn entries<'a>(&'a self, m: &glints_methods::MethodInfo) -> Vec<wgpu::BindGroupEntry<'a>> {
        if !env_supported(m) {
            return Vec::new();
        }
        let b = env_first_binding(m);
        let mut v = vec![
            wgpu::BindGroupEntry { binding: b, resource: wgpu::BindingResource::TextureView(&self.prefiltered) },
            wgpu::BindGroupEntry { binding: b + 1, resource: wgpu::BindingResource::TextureView(&self.irradiance) },
            wgpu::BindGroupEntry { binding: b + 2, resource: wgpu::BindingResource::TextureView(&self.dfg) },
        ];
        if env_glints(m) {
            v.push(wgpu::BindGroupEntry { binding: b + 3, resource: wgpu::BindingResource::TextureView(&self.regions) });
        }
        v
    }
}

/// The WGSL of the environment (sources.rs composes it).
pub const ENV_COMMON_WGSL: &str = include_str!("../shaders/env_common.wgsl");
pub const ENV_LIGHT_WGSL: &str = include_str!("../shaders/env_light.wgsl");
pub const ENV_GLINTS_WGSL: &str = include_str!("../shaders/env_glints.wgsl");
pub const ENV_PREFILTER_WGSL: &str = include_str!("../shaders/env_prefilter.wgsl");

/// An environment on the GPU (or the 1 × 1 black placeholder of a scene without one).
pub struct EnvGpu {
    pub radiance: wgpu::TextureView,
    pub prefiltered: wgpu::TextureView,
    pub irradiance: wgpu::TextureView,
    pub dfg: wgpu::TextureView,
    /// The NDF-filtered indicators of regions 1–3 (2 × ENV_LEVELS layers, as `prefiltered`).
    pub regions: wgpu::TextureView,
    /// The regions' levels (`EnvInfo.levels`).
    pub levels: [f32; 4],
    /// Whether `regions` holds the filtered region maps (made only where a scene has a
    /// material with glints under the environment, [`env_glints`]); else a 1 × 1 black
    /// placeholder and `levels` 0 (no method reads them then).
    pub has_regions: bool,
    pub sampler: wgpu::Sampler,
    /// What the stored texels were divided by.
    pub scale: f32,
    pub enabled: bool,
}

impl EnvGpu {
    /// The uniform for a frame: the environment's rotation, intensity and background flag.
    pub fn info(&self, e: Option<&Environment>) -> EnvInfoGpu {
        let (s, c) = e.map_or(0.0, |e| e.rotation_deg).to_radians().sin_cos();
        EnvInfoGpu {
            rot_cos: c,
            rot_sin: s,
            intensity: e.map_or(0.0, |e| e.intensity) * self.scale,
            enabled: u32::from(self.enabled && e.is_some()),
            max_level: (ENV_LEVELS - 1) as f32,
            background: u32::from(self.enabled && e.is_some_and(|e| e.background)),
            _p: [0; 2],
            levels: self.levels,
        }
    }

    /// 1 × 1 black textures: bound where a scene has no environment (EnvInfo.enabled = 0).
    pub fn placeholder(gpu: &Gpu) -> EnvGpu {
        let d = &gpu.device;
        let black = [f16::ZERO; 4];
        let tex = |label: &str, layers: u32| {
            let data: Vec<[f16; 4]> = vec![black; layers as usize];
            d.create_texture_with_data(
                &gpu.queue,
                &wgpu::TextureDescriptor { label: Some(label), size: wgpu::Extent3d { width: 1, height: 1, depth_or_array_layers: layers }, mip_level_count: 1, sample_count: 1, dimension: wgpu::TextureDimension::D2, format: FORMAT, usage: wgpu::TextureUsages::TEXTURE_BINDING, view_formats: &[] },
                wgpu::util::TextureDataOrder::LayerMajor,
                bytemuck::cast_slice(&data),
            )
        };
        let array = |t: &wgpu::Texture| t.create_view(&wgpu::TextureViewDescriptor { dimension: Some(wgpu::TextureViewDimension::D2Array), ..Default::default() });
        let radiance = tex("env radiance (none)", 1).create_view(&Default::default());
        let prefiltered = array(&tex("env prefiltered (none)", 2 * ENV_LEVELS));
        let irradiance = tex("env irradiance (none)", 1).create_view(&Default::default());
        let dfg = array(&tex("env dfg (none)", 2));
        let regions = array(&tex("env regions (none)", 2 * ENV_LEVELS));
        EnvGpu { radiance, prefiltered, irradiance, dfg, regions, levels: [0.0; 4], has_regions: false, sampler: sampler(gpu), scale: 1.0, enabled: false }
    }

    /// Builds an environment's textures: the image on the CPU, then the mip chain, the
    /// prefiltered levels and the irradiance map by compute passes (one submission); with
    /// `regions`, also the region partition and its filtered maps (the same chain again).
    pub fn new(gpu: &Gpu, e: &Environment, with_regions: bool) -> Result<EnvGpu> {
        let img = e.image()?;
        let peak = img.texels.iter().flat_map(|t| t[..3].iter().copied()).fold(0f32, f32::max);
        let scale = if peak > STORE_MAX { 2f32.powf((peak / STORE_MAX).log2().ceil()) } else { 1.0 };
        let d = &gpu.device;
        use wgpu::TextureUsages as U;
        let base_data: Vec<[f16; 4]> = img.texels.iter().map(|t| [f16::from_f32(t[0] / scale), f16::from_f32(t[1] / scale), f16::from_f32(t[2] / scale), f16::ONE]).collect();
        // The region partition (env.rs) and its indicators: one-hot in r, g, b for regions 1-3.
        let regions = if with_regions { img.regions() } else { crate::env::Regions { index: vec![0; img.texels.len()], levels: [0.0; 4], solid_angle: [0.0; 4], thresholds: [f64::INFINITY; 3] } };
        let region_data: Vec<[f16; 4]> = regions.index.iter().map(|&k| std::array::from_fn(|c| if c == 3 || (k as usize) == c + 1 { f16::ONE } else { f16::ZERO })).collect();
        let base_tex = |label: &str, data: &[[f16; 4]]| {
            let t = d.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d { width: BASE_W, height: BASE_H, depth_or_array_layers: 1 },
                mip_level_count: RADIANCE_LEVELS,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: FORMAT,
                usage: U::TEXTURE_BINDING | U::STORAGE_BINDING | U::COPY_DST,
                view_formats: &[],
            });
            gpu.queue.write_texture(
                wgpu::TexelCopyTextureInfo { texture: &t, mip_level: 0, origin: wgpu::Origin3d::ZERO, aspect: wgpu::TextureAspect::All },
                bytemuck::cast_slice(data),
                wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(BASE_W * 8), rows_per_image: Some(BASE_H) },
                wgpu::Extent3d { width: BASE_W, height: BASE_H, depth_or_array_layers: 1 },
            );
            t
        };
        let layers_tex = |label: &str| {
            d.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d { width: PREFILTER_W, height: PREFILTER_H, depth_or_array_layers: 2 * ENV_LEVELS },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: FORMAT,
                usage: U::TEXTURE_BINDING | U::STORAGE_BINDING,
                view_formats: &[],
            })
        };
        let radiance_tex = base_tex("env radiance", &base_data);
        let pre_tex = layers_tex("env prefiltered");
        // The region textures only where they are wanted (else a 1 × 1 placeholder, below).
        let (region_tex, reg_pre_tex) = if with_regions { (base_tex("env regions base", &region_data), layers_tex("env regions filtered")) } else { (black_layers(gpu, "env regions (none)", 1), black_layers(gpu, "env regions (none)", 2 * ENV_LEVELS)) };
        let irr_tex = d.create_texture(&wgpu::TextureDescriptor {
            label: Some("env irradiance"),
            size: wgpu::Extent3d { width: IRRADIANCE_W, height: IRRADIANCE_H, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: U::TEXTURE_BINDING | U::STORAGE_BINDING,
            view_formats: &[],
        });
        // view.wgsl for the EnvInfo struct that env_common.wgsl's mapping takes (structs only, no bindings).
        let src = [crate::renderer::VIEW_WGSL, crate::env_gpu::ENV_COMMON_WGSL, ENV_PREFILTER_WGSL].join("\n");
        let module = gpu.shader("env prefilter", &src)?;
        let pipe = |entry: &str| d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor { label: Some(entry), layout: None, module: &module, entry_point: Some(entry), compilation_options: Default::default(), cache: None });
        let (down, pre, irr) = (pipe("downsample"), pipe("prefilter"), pipe("irradiance"));
        let samp = sampler(gpu);
        let level_view = |t: &wgpu::Texture, mip: u32, layer: u32| {
            t.create_view(&wgpu::TextureViewDescriptor { dimension: Some(wgpu::TextureViewDimension::D2), base_mip_level: mip, mip_level_count: Some(1), base_array_layer: layer, array_layer_count: Some(1), ..Default::default() })
        };
        let radiance_all = radiance_tex.create_view(&Default::default());
        let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("env prefilter") });
        let mut keep = Vec::new();
        // The same chain for the radiance and for the region indicators: the mip chain, one
        // level after the other, then the prefiltered levels of both NDFs.
        let chains: &[(&wgpu::Texture, &wgpu::Texture)] = if with_regions { &[(&radiance_tex, &pre_tex), (&region_tex, &reg_pre_tex)] } else { &[(&radiance_tex, &pre_tex)] };
        for &(src_tex, dst_tex) in chains {
            for k in 1..RADIANCE_LEVELS {
                let (sv, dv) = (level_view(src_tex, k - 1, 0), level_view(src_tex, k, 0));
                let bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("env downsample"),
                    layout: &down.get_bind_group_layout(0),
                    entries: &[wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&sv) }, wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&dv) }],
                });
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("env downsample"), timestamp_writes: None });
                pass.set_pipeline(&down);
                pass.set_bind_group(0, &bg, &[]);
                pass.dispatch_workgroups((BASE_W >> k).max(1).div_ceil(8), (BASE_H >> k).max(1).div_ceil(8), 1);
            }
            let src_all = src_tex.create_view(&Default::default());
            for ndf in 0..2u32 {
                for k in 0..ENV_LEVELS {
                    let alpha = (k as f32 / (ENV_LEVELS - 1) as f32).powi(2);
                    let w = PREFILTER_W;
                    // A mirror reads the base level whose texels match this level's.
                    let mirror_lod = (BASE_W as f32 / w as f32).log2();
                    let info: [u32; 4] = [alpha.to_bits(), ndf, PREFILTER_SAMPLES, mirror_lod.to_bits()];
                    let ub = d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("env prefilter info"), contents: bytemuck::cast_slice(&info), usage: wgpu::BufferUsages::UNIFORM });
                    let dv = level_view(dst_tex, 0, ndf * ENV_LEVELS + k);
                    let bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("env prefilter"),
                        layout: &pre.get_bind_group_layout(0),
                        entries: &[
                            wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&src_all) },
                            wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::Sampler(&samp) },
                            wgpu::BindGroupEntry { binding: 4, resource: wgpu::BindingResource::TextureView(&dv) },
                            wgpu::BindGroupEntry { binding: 5, resource: ub.as_entire_binding() },
                        ],
                    });
                    {
                        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("env prefilter"), timestamp_writes: None });
                        pass.set_pipeline(&pre);
                        pass.set_bind_group(0, &bg, &[]);
                        pass.dispatch_workgroups(w.div_ceil(8), PREFILTER_H.div_ceil(8), 1);
                    }
                    keep.push(ub);
                }
            }
        }
        // The irradiance map.
        let lvl = d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("env irradiance level"), contents: bytemuck::cast_slice(&[IRRADIANCE_SOURCE_LEVEL, 0, 0, 0]), usage: wgpu::BufferUsages::UNIFORM });
        let irr_view = irr_tex.create_view(&Default::default());
        let bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("env irradiance"),
            layout: &irr.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&radiance_all) },
                wgpu::BindGroupEntry { binding: 6, resource: wgpu::BindingResource::TextureView(&irr_view) },
                wgpu::BindGroupEntry { binding: 7, resource: lvl.as_entire_binding() },
            ],
        });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("env irradiance"), timestamp_writes: None });
            pass.set_pipeline(&irr);
            pass.set_bind_group(0, &bg, &[]);
            pass.dispatch_workgroups(IRRADIANCE_W.div_ceil(8), IRRADIANCE_H.div_ceil(8), 1);
        }
        gpu.queue.submit([enc.finish()]);
        gpu.check("preparing the environment (mip chain, prefiltered specular, irradiance, filtered regions)")?;
        let dfg = dfg_texture(gpu);
        let array = |t: &wgpu::Texture| t.create_view(&wgpu::TextureViewDescriptor { dimension: Some(wgpu::TextureViewDimension::D2Array), ..Default::default() });
        Ok(EnvGpu { radiance: radiance_all, prefiltered: array(&pre_tex), irradiance: irr_view, dfg: array(&dfg), regions: array(&reg_pre_tex), levels: regions.levels, has_regions: with_regions, sampler: samp, scale, enabled: true })
    }
}

/// A 1 × 1 black Rgba16Float texture of `layers` layers (placeholders).
fn black_layers(gpu: &Gpu, label: &str, layers: u32) -> wgpu::Texture {
    let data: Vec<[f16; 4]> = vec![[f16::ZERO; 4]; layers as usize];
    gpu.device.create_texture_with_data(
        &gpu.queue,
        &wgpu::TextureDescriptor { label: Some(label), size: wgpu::Extent3d { width: 1, height: 1, depth_or_array_layers: layers }, mip_level_count: 1, sample_count: 1, dimension: wgpu::TextureDimension::D2, format: FORMAT, usage: wgpu::TextureUsages::TEXTURE_BINDING, view_formats: &[] },
        wgpu::util::TextureDataOrder::LayerMajor,
        bytemuck::cast_slice(&data),
    )
}

/// Linear filtering and mipmaps; repeat across the u seam, clamp at the poles.
fn sampler(gpu: &Gpu) -> wgpu::Sampler {
    gpu.device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("env"),
        address_mode_u: wgpu::AddressMode::Repeat,
        address_mode_v: wgpu::AddressMode::ClampToEdge,
        address_mode_w: wgpu::AddressMode::ClampToEdge,
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        mipmap_filter: wgpu::MipmapFilterMode::Linear,
        ..Default::default()
    })
}

/// The DFG table as a two-layer texture (GGX, Beckmann), made once per process.
fn dfg_texture(gpu: &Gpu) -> wgpu::Texture {
    static TABLE: std::sync::OnceLock<Vec<[f16; 4]>> = std::sync::OnceLock::new();
    let data = TABLE.get_or_init(|| {
        let mut v = Vec::with_capacity(2 * DFG_N * DFG_N);
        for dist in [Dist::Ggx, Dist::Beckmann] {
            v.extend(env::dfg_table(dist).iter().map(|ab| [f16::from_f32(ab[0]), f16::from_f32(ab[1]), f16::ZERO, f16::ONE]));
        }
        v
    });
    gpu.device.create_texture_with_data(
        &gpu.queue,
        &wgpu::TextureDescriptor {
            label: Some("env dfg"),
            size: wgpu::Extent3d { width: DFG_N as u32, height: DFG_N as u32, depth_or_array_layers: 2 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        bytemuck::cast_slice(data),
    )
}
