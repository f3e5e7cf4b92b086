//! Material textures (glTF 2.0 metallic-roughness: base colour, metallic-roughness, normal) on
//! the GPU: group 3 of the forward pass and of deferred lighting (`shaders/material_tex.wgsl`).
//!
//! Every material has a group 3; one without textures binds 1x1 placeholders and flag 0, so the
//! shaders skip the lookups with a uniform branch. Images are RGBA8 with a full mip chain made
//! here (box filter, in linear light for sRGB data), sampled trilinearly with the file's wrap
//! modes. A normal map also gets its LEAN moments (`lean_moments`: the slopes' first and second
//! moments with their own mip chain, bindings 5 and 6), from which `tex_sample` returns the
//! normal map's slope covariance over the pixel (`GlintSurface.slope_cov`; issue 23). Deferred lighting samples them with `textureSampleGrad` from the analytic UV
//! derivatives of its attribute rebuild, one dispatch per textured material (which binds that
//! material's group 3; `shaders/lighting.wgsl`).

use crate::gpu::Gpu;
use std::sync::Arc;
use wgpu::util::DeviceExt;

/// Bits of `TexInfo.flags` (shaders/material_tex.wgsl).
pub const TEX_BASE_COLOR: u32 = 1;
pub const TEX_METALLIC_ROUGHNESS: u32 = 2;
pub const TEX_NORMAL: u32 = 4;
/// The LEAN moments of the normal map are bound (bindings 5, 6): `tex_sample` returns the
/// normal map's filtered slope covariance. Set with [`TEX_NORMAL`].
pub const TEX_LEAN: u32 = 8;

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
            | (if self.normal.is_some() { TEX_NORMAL | TEX_LEAN } else { 0 })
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

/// Layout of group 3 (the table is `renderer::bindings::material_tex`).
pub fn layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    crate::renderer::bindings_layout(device, "material textures", &crate::renderer::material_tex_bindings())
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

/// Largest |slope| component a normal-map texel contributes to its LEAN moments: an n_z near 0
/// (tex_sample floors it at 1e-3, so up to 1000 x `normal_scale`) would overflow f16 in s^2.
/// 64 is a normal 89.1 degrees from the surface's: far beyond any real bump.
pub const LEAN_SLOPE_MAX: f32 = 64.0;

/// The tangent-space slope (-n_x/n_z, -n_y/n_z) of one normal-map texel (RGB = 0.5 n + 0.5),
/// with glTF's `normalTexture.scale` on x and y and n_z floored as tex_sample floors it
/// (shaders/material_tex.wgsl), each component clamped to +-[`LEAN_SLOPE_MAX`]. Slope units
/// (tan of the tilt along the tangent / bitangent). A non-finite scale counts as 1 (the glTF
/// loader refuses one; this is the last line of defence).
pub fn normal_texel_slope(rgb: [u8; 3], scale: f32) -> [f32; 2] {
    let c = |v: u8| f32::from(v) / 255.0 * 2.0 - 1.0;
    let scale = if scale.is_finite() { scale } else { 1.0 };
    let z = c(rgb[2]).max(1e-3);
    [-c(rgb[0]) * scale / z, -c(rgb[1]) * scale / z].map(|v| v.clamp(-LEAN_SLOPE_MAX, LEAN_SLOPE_MAX))
}

/// One MIP level of a normal map's LEAN moments (Olano & Baker 2010, "LEAN mapping", I3D;
/// Chermain et al. 2021 §6). Per texel, means over the texels of level 0 it covers of
/// `m1` = (s_x, s_y, s_x^2, s_y^2) and `m2` = s_x s_y, where s = slope - `LeanMoments::shift`.
#[derive(Clone, Debug, PartialEq)]
pub struct LeanLevel {
    pub width: u32,
    pub height: u32,
    pub m1: Vec<[f32; 4]>,
    pub m2: Vec<f32>,
}

impl LeanLevel {
    /// The slope covariance (var_x, var_y, cov_xy) at texel i, in slope^2: E[s s^T] - E[s] E[s]^T,
    /// variances clamped at 0 (what tex_sample computes from the filtered texels).
    pub fn covariance(&self, i: usize) -> [f32; 3] {
        let m = self.m1[i];
        [(m[2] - m[0] * m[0]).max(0.0), (m[3] - m[1] * m[1]).max(0.0), self.m2[i] - m[0] * m[1]]
    }
}

/// A normal map's LEAN moments with their full MIP chain (level 0 at the map's size, down to
/// 1x1). The mean of moments is the moment of the union, so a level is the plain 2x2 average
/// of the one above (odd sizes clamp the last row/column, as [`mip_chain`] does), and the
/// sampler's trilinear filtering of them is again a (weighted) mean of moments: that is LEAN
/// mapping's point. The moments are about `shift`, the map's mean slope (a constant: the
/// covariance the shader forms does not change, and the f16 storage loses less to
/// cancellation where a whole map is tilted).
#[derive(Clone, Debug, PartialEq)]
pub struct LeanMoments {
    pub shift: [f32; 2],
    pub levels: Vec<LeanLevel>,
}

/// The LEAN moments of a normal map (RGBA8, linear; `scale` = glTF `normalTexture.scale`).
pub fn lean_moments(img: &TexImage, scale: f32) -> LeanMoments {
    let n = img.width as usize * img.height as usize;
    let slopes: Vec<[f32; 2]> = (0..n).map(|i| normal_texel_slope([img.rgba8[4 * i], img.rgba8[4 * i + 1], img.rgba8[4 * i + 2]], scale)).collect();
    // Mean slope in f64 (the shift; any constant is correct, the mean is the best for f16).
    let sum = slopes.iter().fold([0f64; 2], |a, s| [a[0] + f64::from(s[0]), a[1] + f64::from(s[1])]);
    let shift = [(sum[0] / n.max(1) as f64) as f32, (sum[1] / n.max(1) as f64) as f32];
    let mut m1 = Vec::with_capacity(n);
    let mut m2 = Vec::with_capacity(n);
    for s in &slopes {
        let (x, y) = (s[0] - shift[0], s[1] - shift[1]);
        m1.push([x, y, x * x, y * y]);
        m2.push(x * y);
    }
    let mut levels = vec![LeanLevel { width: img.width, height: img.height, m1, m2 }];
    while let Some(l) = levels.last().filter(|l| l.width > 1 || l.height > 1) {
        let (nw, nh) = ((l.width / 2).max(1), (l.height / 2).max(1));
        let (w, h) = (l.width as usize, l.height as usize);
        let mut m1 = Vec::with_capacity(nw as usize * nh as usize);
        let mut m2 = Vec::with_capacity(nw as usize * nh as usize);
        for y in 0..nh as usize {
            for x in 0..nw as usize {
                let (mut a, mut b) = ([0f32; 4], 0f32);
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    let j = (2 * y + dy).min(h - 1) * w + (2 * x + dx).min(w - 1);
                    for c in 0..4 {
                        a[c] += l.m1[j][c] * 0.25;
                    }
                    b += l.m2[j] * 0.25;
                }
                m1.push(a);
                m2.push(b);
            }
        }
        levels.push(LeanLevel { width: nw, height: nh, m1, m2 });
    }
    LeanMoments { shift, levels }
}

/// The two moments textures of group 3 (bindings 5 and 6): Rgba16Float (s_x, s_y, s_x^2, s_y^2)
/// and R16Float s_x s_y, each with the full MIP chain of [`lean_moments`]. f16 keeps 11 bits:
/// a variance is good to about 5e-4 of the second moment (e.g. 1e-4 slope^2 at slope 0.5
/// about the map's mean, an alpha of 0.014), which the shader's clamp keeps non-negative.
fn upload_lean(gpu: &Gpu, lm: &LeanMoments) -> (wgpu::TextureView, wgpu::TextureView) {
    let l0 = &lm.levels[0];
    let size = wgpu::Extent3d { width: l0.width, height: l0.height, depth_or_array_layers: 1 };
    let mk = |label: &str, format: wgpu::TextureFormat, data: &[u8]| {
        gpu.device
            .create_texture_with_data(
                &gpu.queue,
                &wgpu::TextureDescriptor { label: Some(label), size, mip_level_count: lm.levels.len() as u32, sample_count: 1, dimension: wgpu::TextureDimension::D2, format, usage: wgpu::TextureUsages::TEXTURE_BINDING, view_formats: &[] },
                wgpu::util::TextureDataOrder::MipMajor,
                data,
            )
            .create_view(&Default::default())
    };
    let h = half::f16::from_f32;
    let d1: Vec<half::f16> = lm.levels.iter().flat_map(|l| l.m1.iter().flat_map(|m| m.map(h))).collect();
    let d2: Vec<half::f16> = lm.levels.iter().flat_map(|l| l.m2.iter().map(|&v| h(v))).collect();
    (mk("LEAN moments", wgpu::TextureFormat::Rgba16Float, bytemuck::cast_slice(&d1)), mk("LEAN cross moment", wgpu::TextureFormat::R16Float, bytemuck::cast_slice(&d2)))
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
    // LEAN moments of the normal map (zeros without one: no covariance; the flag skips them).
    let lean = t.normal.as_deref().map(|i| upload_lean(gpu, &lean_moments(i, t.normal_scale)));
    let (lean1, lean2) = lean.unwrap_or_else(|| upload_lean(gpu, &LeanMoments { shift: [0.0; 2], levels: vec![LeanLevel { width: 1, height: 1, m1: vec![[0.0; 4]], m2: vec![0.0] }] }));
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
    let buf = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("tex info"), contents: bytemuck::bytes_of(&info), usage: wgpu::BufferUsages::STORAGE });
    gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("material textures"),
        layout,
        entries: &[
            wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&base) },
            wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&mr) },
            wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(&normal) },
            wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::Sampler(&sampler) },
            wgpu::BindGroupEntry { binding: 4, resource: buf.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 5, resource: wgpu::BindingResource::TextureView(&lean1) },
            wgpu::BindGroupEntry { binding: 6, resource: wgpu::BindingResource::TextureView(&lean2) },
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

    /// An RGBA8 map whose texel (x, y) is `f(x, y)` (RGB).
    fn normal_map(w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 3]) -> TexImage {
        let mut rgba8 = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let c = f(x, y);
                rgba8.extend_from_slice(&[c[0], c[1], c[2], 255]);
            }
        }
        TexImage { width: w, height: h, rgba8, wrap: [Wrap::Repeat; 2] }
    }

    #[test]
    fn normal_texel_slope_is_minus_xy_over_z() {
        // (200, 90, 220): n = (0.5686, -0.2941, 0.7255) (unnormalized is fine: slopes are ratios).
        let s = normal_texel_slope([200, 90, 220], 1.0);
        let n = [200.0f32 / 255.0 * 2.0 - 1.0, 90.0 / 255.0 * 2.0 - 1.0, 220.0 / 255.0 * 2.0 - 1.0];
        assert!((s[0] + n[0] / n[2]).abs() < 1e-6 && (s[1] + n[1] / n[2]).abs() < 1e-6, "{s:?}");
        // The scale multiplies x and y, so the slope.
        let s2 = normal_texel_slope([200, 90, 220], 2.0);
        assert!((s2[0] - 2.0 * s[0]).abs() < 1e-6);
        // Grazing and non-finite inputs stay finite and bounded.
        for (rgb, k) in [([255, 128, 0], 1.0), ([0, 0, 128], 1e30), ([200, 90, 220], f32::NAN)] {
            let s = normal_texel_slope(rgb, k);
            assert!(s.iter().all(|v| v.is_finite() && v.abs() <= LEAN_SLOPE_MAX), "{rgb:?} x {k}: {s:?}");
        }
    }

    #[test]
    fn lean_moments_of_a_constant_slope_have_zero_covariance_at_every_level() {
        // A tilted, constant map of odd size (5x3: the clamped 2x2 average at every level).
        let lm = lean_moments(&normal_map(5, 3, |_, _| [200, 90, 220]), 1.5);
        assert_eq!(lm.levels.iter().map(|l| (l.width, l.height)).collect::<Vec<_>>(), vec![(5, 3), (2, 1), (1, 1)]);
        let s = normal_texel_slope([200, 90, 220], 1.5);
        assert!((lm.shift[0] - s[0]).abs() < 1e-6 && (lm.shift[1] - s[1]).abs() < 1e-6, "shift {:?} vs slope {s:?}", lm.shift);
        for (k, l) in lm.levels.iter().enumerate() {
            for i in 0..l.m1.len() {
                let c = l.covariance(i);
                assert!(c.iter().all(|v| v.abs() < 1e-9), "level {k} texel {i}: covariance {c:?}");
            }
        }
    }

    #[test]
    fn lean_moments_of_a_two_slope_checkerboard_have_its_variance_at_the_coarse_level() {
        // 8x8 map, squares of 2x2 texels alternating between slopes a and b. Level 1 (4x4)
        // still sees one slope per texel: covariance 0 (a mean of variances would say so too;
        // a variance of means as well). Level 2 (2x2) and coarser average a and b half and
        // half: var = ((a - b) / 2)^2 per axis and cov = (a_x - b_x)(a_y - b_y) / 4. A MIP chain of
        // the normals or of the slopes alone would report 0 there.
        let (ca, cb) = ([200u8, 150, 230], [70u8, 100, 235]);
        let lm = lean_moments(&normal_map(8, 8, |x, y| if ((x / 2) + (y / 2)) % 2 == 0 { ca } else { cb }), 1.0);
        let (a, b) = (normal_texel_slope(ca, 1.0), normal_texel_slope(cb, 1.0));
        let want = [((a[0] - b[0]) / 2.0).powi(2), ((a[1] - b[1]) / 2.0).powi(2), (a[0] - b[0]) * (a[1] - b[1]) / 4.0];
        assert!(want[0] > 0.1 && want[2].abs() > 0.01, "the test's slopes differ too little: {want:?}");
        assert_eq!(lm.levels.len(), 4);
        for i in 0..16 {
            let c = lm.levels[1].covariance(i);
            assert!(c.iter().all(|v| v.abs() < 1e-6), "level 1 texel {i}: {c:?}");
        }
        for k in 2..4 {
            for i in 0..lm.levels[k].m1.len() {
                let c = lm.levels[k].covariance(i);
                for j in 0..3 {
                    assert!((c[j] - want[j]).abs() < 1e-5 * want[0], "level {k} texel {i}: covariance {c:?}, expected {want:?}");
                }
            }
        }
    }

    #[test]
    fn flags_follow_the_textures() {
        let img = Arc::new(TexImage { width: 1, height: 1, rgba8: vec![0; 4], wrap: [Wrap::Repeat; 2] });
        let mut t = MaterialTextures::default();
        assert_eq!(t.flags(), 0);
        t.normal = Some(img.clone());
        assert_eq!(t.flags(), TEX_NORMAL | TEX_LEAN);
        t.base_color = Some(img);
        assert_eq!(t.flags(), TEX_NORMAL | TEX_LEAN | TEX_BASE_COLOR);
    }
}
