//! Material textures (glTF 2.0 metallic-roughness: base colour, metallic-roughness, normal) on
//! the GPU: group 3 of the forward pass and of deferred lighting (`shaders/material_tex.wgsl`).
//!
//! Every material has a group 3; one without textures binds 1x1 placeholders and flag 0, so the
//! shaders skip the lookups with a uniform branch. Images are RGBA8 with a full mip chain made
//! here (box filter, in linear light for sRGB data), sampled trilinearly with the file's wrap
//! modes. Deferred lighting samples them with `textureSampleGrad` from the analytic UV
//! derivatives of its attribute rebuild, one dispatch per textured material (which binds that
//! material's group 3; `shaders/lighting.wgsl`).

use crate::gpu::Gpu;
use std::sync::Arc;
use wgpu::util::DeviceExt;

/// Bits of `TexInfo.flags` (shaders/material_tex.wgsl).
pub const TEX_BASE_COLOR: u32 = 1;
pub const TEX_METALLIC_ROUGHNESS: u32 = 2;
pub const TEX_NORMAL: u32 = 4;

/// How a texture repeats outside [0, 1] (glTF sampler wrap modes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Wrap {
    #[default]
    Repeat,
    Mirror,
    Clamp,
}

impl Wrap {
    fn address(self) -> wgpu::AddressMode {
        match self {
            Wrap::Repeat => wgpu::AddressMode::Repeat,
            Wrap::Mirror => wgpu::AddressMode::MirrorRepeat,
            Wrap::Clamp => wgpu::AddressMode::ClampToEdge,
        }
    }
}

/// One decoded image: RGBA8, row-major from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct TexImage {
    pub width: u32,
    pub height: u32,
    pub rgba8: Vec<u8>,
    pub wrap: [Wrap; 2],
}

/// The textures of one material. The factors (base colour, metallic, roughness) stay in the
/// material; a texture multiplies its factor, as glTF specifies.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MaterialTextures {
    /// sRGB base colour (alpha ignored).
    pub base_color: Option<Arc<TexImage>>,
    /// Linear; G scales the perceptual roughness (so alpha by G^2, per axis), B the metallic factor.
    pub metallic_roughness: Option<Arc<TexImage>>,
    /// Linear tangent-space normal map (RGB = 0.5 * n + 0.5).
    pub normal: Option<Arc<TexImage>>,
    /// glTF `normalTexture.scale`: multiplies the map's x and y.
    pub normal_scale: f32,
}

impl MaterialTextures {
    pub fn flags(&self) -> u32 {
        (if self.base_color.is_some() { TEX_BASE_COLOR } else { 0 })
            | (if self.metallic_roughness.is_some() { TEX_METALLIC_ROUGHNESS } else { 0 })
            | (if self.normal.is_some() { TEX_NORMAL } else { 0 })
    }
}

/// `TexInfo` of shaders/material_tex.wgsl.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct TexInfoGpu {
    flags: u32,
    normal_scale: f32,
    _p: [u32; 2],
}

/// Layout of group 3: base colour, metallic-roughness, normal, sampler, TexInfo.
pub fn layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    // Forward fragment shader and deferred lighting (compute).
    let f = wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE;
    let tex = |binding| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: f,
        ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Float { filterable: true }, view_dimension: wgpu::TextureViewDimension::D2, multisampled: false },
        count: None,
    };
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("material textures"),
        entries: &[
            tex(0),
            tex(1),
            tex(2),
            wgpu::BindGroupLayoutEntry { binding: 3, visibility: f, ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering), count: None },
            wgpu::BindGroupLayoutEntry { binding: 4, visibility: f, ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, min_binding_size: None }, count: None },
        ],
    })
}

fn srgb_to_linear(c: u8) -> f32 {
    let c = f32::from(c) / 255.0;
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

fn linear_to_srgb(l: f32) -> u8 {
    let c = if l <= 0.003_130_8 { l * 12.92 } else { 1.055 * l.powf(1.0 / 2.4) - 0.055 };
    (c.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// The mip chain of an RGBA8 image down to 1x1: each level the 2x2 box average of the one above
/// (odd sizes clamp the last row/column), in linear light when `srgb` (colour channels only).
pub fn mip_chain(width: u32, height: u32, rgba8: &[u8], srgb: bool) -> Vec<(u32, u32, Vec<u8>)> {
    let to_lin = |c: u8, ch: usize| if srgb && ch < 3 { srgb_to_linear(c) } else { f32::from(c) / 255.0 };
    let from_lin = |l: f32, ch: usize| if srgb && ch < 3 { linear_to_srgb(l) } else { (l.clamp(0.0, 1.0) * 255.0 + 0.5) as u8 };
    let mut levels = vec![(width, height, rgba8.to_vec())];
    while let Some((w, h, data)) = levels.last().filter(|(w, h, _)| *w > 1 || *h > 1) {
        let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
        let (w, h) = (*w as usize, *h as usize);
        let mut next = vec![0u8; nw as usize * nh as usize * 4];
        for y in 0..nh as usize {
            for x in 0..nw as usize {
                for ch in 0..4 {
                    let mut s = 0.0;
                    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        let (sx, sy) = ((2 * x + dx).min(w - 1), (2 * y + dy).min(h - 1));
                        s += to_lin(data[(sy * w + sx) * 4 + ch], ch);
                    }
                    next[(y * nw as usize + x) * 4 + ch] = from_lin(s / 4.0, ch);
                }
            }
        }
        levels.push((nw, nh, next));
    }
    levels
}

fn upload(gpu: &Gpu, label: &str, img: &TexImage, srgb: bool) -> wgpu::TextureView {
    let levels = mip_chain(img.width, img.height, &img.rgba8, srgb);
    let format = if srgb { wgpu::TextureFormat::Rgba8UnormSrgb } else { wgpu::TextureFormat::Rgba8Unorm };
    let data: Vec<u8> = levels.iter().flat_map(|(_, _, d)| d.iter().copied()).collect();
    let tex = gpu.device.create_texture_with_data(
        &gpu.queue,
        &wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d { width: img.width, height: img.height, depth_or_array_layers: 1 },
            mip_level_count: levels.len() as u32,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::MipMajor,
        &data,
    );
    tex.create_view(&Default::default())
}

fn placeholder(gpu: &Gpu, label: &str, rgba: [u8; 4], srgb: bool) -> wgpu::TextureView {
    upload(gpu, label, &TexImage { width: 1, height: 1, rgba8: rgba.to_vec(), wrap: [Wrap::Repeat; 2] }, srgb)
}

/// Group 3 of one material (placeholders where it has no texture).
pub fn bind_group(gpu: &Gpu, layout: &wgpu::BindGroupLayout, t: Option<&MaterialTextures>) -> wgpu::BindGroup {
    let none = MaterialTextures::default();
    let t = t.unwrap_or(&none);
    // Placeholders: white base colour and metallic-roughness (factor x 1), flat normal.
    let base = t.base_color.as_deref().map_or_else(|| placeholder(gpu, "no base colour", [255; 4], true), |i| upload(gpu, "base colour", i, true));
    let mr = t.metallic_roughness.as_deref().map_or_else(|| placeholder(gpu, "no metallic-roughness", [255; 4], false), |i| upload(gpu, "metallic-roughness", i, false));
    let normal = t.normal.as_deref().map_or_else(|| placeholder(gpu, "no normal map", [128, 128, 255, 255], false), |i| upload(gpu, "normal map", i, false));
    // One sampler per material: glTF gives each texture its own, but one material's textures
    // share a wrap mode in practice; the base colour's (else the first present) is used.
    let wrap = [&t.base_color, &t.metallic_roughness, &t.normal].into_iter().flatten().next().map_or([Wrap::Repeat; 2], |i| i.wrap);
    let sampler = gpu.device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("material textures"),
        address_mode_u: wrap[0].address(),
        address_mode_v: wrap[1].address(),
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        mipmap_filter: wgpu::MipmapFilterMode::Linear,
        ..Default::default()
    });
    let info = TexInfoGpu { flags: t.flags(), normal_scale: t.normal_scale, _p: [0; 2] };
    let buf = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("tex info"), contents: bytemuck::bytes_of(&info), usage: wgpu::BufferUsages::UNIFORM });
    gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("material textures"),
        layout,
        entries: &[
            wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&base) },
            wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&mr) },
            wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&normal) },
            wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::Sampler(&sampler) },
            wgpu::BindGroupEntry { binding: 4, resource: buf.as_entire_binding() },
        ],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mip_chain_reaches_1x1_and_averages() {
        // 4x2 image: left half black, right half white (linear data).
        let mut img = Vec::new();
        for _y in 0..2 {
            for x in 0..4 {
                let v = if x < 2 { 0 } else { 255 };
                img.extend_from_slice(&[v, v, v, 255]);
            }
        }
        let l = mip_chain(4, 2, &img, false);
        assert_eq!(l.iter().map(|(w, h, _)| (*w, *h)).collect::<Vec<_>>(), vec![(4, 2), (2, 1), (1, 1)]);
        assert_eq!(&l[1].2[..4], &[0, 0, 0, 255]);
        assert_eq!(&l[1].2[4..8], &[255, 255, 255, 255]);
        // The 1x1 level is the mean: 0.5 linear -> 128 as linear data.
        assert_eq!(l[2].2[0], 128);
        // As sRGB data the mean is taken in linear light: 0.5 linear is sRGB 188, not 128.
        let s = mip_chain(4, 2, &img, true);
        assert_eq!(s[2].2[0], 188);
        assert_eq!(s[2].2[3], 255, "alpha is linear");
    }

    #[test]
    fn flags_follow_the_textures() {
        let img = Arc::new(TexImage { width: 1, height: 1, rgba8: vec![0; 4], wrap: [Wrap::Repeat; 2] });
        let mut t = MaterialTextures::default();
        assert_eq!(t.flags(), 0);
        t.normal = Some(img.clone());
        assert_eq!(t.flags(), TEX_NORMAL);
        t.base_color = Some(img);
        assert_eq!(t.flags(), TEX_NORMAL | TEX_BASE_COLOR);
    }
}
