//! A method's precomputed textures on the GPU (group 1, binding 2 and up) and the material
//! bind group layout that includes them. Used by the passes and by the probe harness, so a
//! probe sees exactly the data the renderer binds.

use crate::error::{Error, Result};
use crate::gpu::Gpu;
use glints_methods::{LutData, LutFormat, LutShape, MethodInfo, ResourceDesc};
use wgpu::util::DeviceExt;

/// First binding of a method's textures in group 1 (0 = Material, 1 = method params).
pub const FIRST_RESOURCE_BINDING: u32 = 2;

fn sample_type(f: LutFormat) -> wgpu::TextureSampleType {
    match f {
        LutFormat::Rgba32Uint => wgpu::TextureSampleType::Uint,
        LutFormat::Rgba32Float | LutFormat::R32Float => wgpu::TextureSampleType::Float { filterable: false },
    }
}

fn view_dim(s: LutShape) -> wgpu::TextureViewDimension {
    match s {
        LutShape::D2 => wgpu::TextureViewDimension::D2,
        LutShape::D2Array => wgpu::TextureViewDimension::D2Array,
        LutShape::D3 => wgpu::TextureViewDimension::D3,
    }
}

fn texture_format(f: LutFormat) -> wgpu::TextureFormat {
    match f {
        LutFormat::Rgba32Float => wgpu::TextureFormat::Rgba32Float,
        LutFormat::R32Float => wgpu::TextureFormat::R32Float,
        LutFormat::Rgba32Uint => wgpu::TextureFormat::Rgba32Uint,
    }
}

/// Layout entry of resource `i` of a method.
pub fn resource_entry(r: &ResourceDesc, i: usize, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding: FIRST_RESOURCE_BINDING + i as u32,
        visibility,
        ty: wgpu::BindingType::Texture { sample_type: sample_type(r.format), view_dimension: view_dim(r.shape), multisampled: false },
        count: None,
    }
}

/// Layout entry of the LTC table of area lights (`glints_methods::ltc::table()`, read by
/// `common/ltc.wgsl` through the composer's `ltc_fetch`).
pub fn ltc_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Float { filterable: false }, view_dimension: wgpu::TextureViewDimension::D2Array, multisampled: false },
        count: None,
    }
}

/// The LTC table uploaded (64 KB: 32 × 32 × 4 layers of RGBA32F), as a view.
pub fn ltc_view(gpu: &Gpu) -> Result<wgpu::TextureView> {
    let d = glints_methods::ltc::table().map_err(Error::new)?;
    let tex = gpu.device.create_texture_with_data(
        &gpu.queue,
        &wgpu::TextureDescriptor {
            label: Some("ltc table"),
            size: wgpu::Extent3d { width: d.width, height: d.height, depth_or_array_layers: d.layers },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba32Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        &d.bytes,
    );
    gpu.check("uploading the LTC table")?;
    Ok(tex.create_view(&wgpu::TextureViewDescriptor { dimension: Some(wgpu::TextureViewDimension::D2Array), ..Default::default() }))
}

/// Uploads generated data as a texture; checks it against what the method declared.
pub fn upload_lut(gpu: &Gpu, m: &MethodInfo, r: &ResourceDesc, d: &LutData) -> Result<wgpu::Texture> {
    let what = format!("`{}` data `{}`", m.id, r.name);
    if d.format != r.format || d.shape != r.shape {
        return Err(Error::new(format!("{what}: format {:?}/{:?}, expected {:?}/{:?}; regenerate it with `glints lut {}`", d.format, d.shape, r.format, r.shape, m.id)));
    }
    let expect = d.width as usize * d.height as usize * d.layers as usize * d.format.bytes_per_texel();
    if d.bytes.len() != expect || d.width == 0 || d.height == 0 || d.layers == 0 {
        return Err(Error::new(format!("{what}: {} bytes for {}x{}x{}, expected {expect}; regenerate it with `glints lut {}`", d.bytes.len(), d.width, d.height, d.layers, m.id)));
    }
    let lim = gpu.device.limits();
    if d.shape == LutShape::D2Array && d.layers > lim.max_texture_array_layers {
        return Err(Error::new(format!("{what}: {} layers exceed this adapter's limit {}", d.layers, lim.max_texture_array_layers)));
    }
    let dimension = if d.shape == LutShape::D3 { wgpu::TextureDimension::D3 } else { wgpu::TextureDimension::D2 };
    let tex = gpu.device.create_texture_with_data(
        &gpu.queue,
        &wgpu::TextureDescriptor {
            label: Some(r.name),
            size: wgpu::Extent3d { width: d.width, height: d.height, depth_or_array_layers: d.layers },
            mip_level_count: 1,
            sample_count: 1,
            dimension,
            format: texture_format(d.format),
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        &d.bytes,
    );
    gpu.check(&format!("uploading {what}"))?;
    Ok(tex)
}

/// The texture views of all of a method's resources, generated from their default seeds.
pub fn method_views(gpu: &Gpu, m: &MethodInfo) -> Result<Vec<wgpu::TextureView>> {
    m.resources
        .iter()
        .map(|r| {
            let data = (r.generate)(r.default_seed);
            let tex = upload_lut(gpu, m, r, &data)?;
            Ok(tex.create_view(&wgpu::TextureViewDescriptor { dimension: Some(view_dim(r.shape)), ..Default::default() }))
        })
        .collect()
}
