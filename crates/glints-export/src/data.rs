//! Precomputed data as images: one OpenEXR file per `ResourceDesc` plus a JSON description.
//!
//! Format choice. Float data (`Rgba32Float`, `R32Float`) is EXR with 32-bit FLOAT channels;
//! unsigned data (`Rgba32Uint`, e.g. deliot2023's noise: eight half floats packed in four u32)
//! is EXR with 32-bit UINT channels. Both are lossless (ZIP), one container for both, and
//! the bits reach the GPU unchanged (the shaders read raw words with `textureLoad`). The
//! channels are R (one channel) or R, G, B, A. Array layers and 3-D slices are stacked
//! vertically: texel (x, y) of layer l is image pixel (x, l * height + y), the first row of the
//! file being y = 0 (EXR's increasing-Y line order). No sampler, no filtering, no mip levels:
//! every method reads its textures with integer texel coordinates at level 0.

use crate::{Error, Result, VERSION};
use exr::prelude::*;
use glints_methods::{LutData, LutFormat, LutShape, MethodInfo, ResourceDesc};
use std::path::Path;

/// Channel names of a format, in texel order.
fn channel_names(f: LutFormat) -> &'static [&'static str] {
    match f {
        LutFormat::R32Float => &["R"],
        LutFormat::Rgba32Float | LutFormat::Rgba32Uint => &["R", "G", "B", "A"],
    }
}

/// The texture's pixels as an EXR file (bytes).
pub fn encode_exr(d: &LutData) -> Result<Vec<u8>> {
    let names = channel_names(d.format);
    let n = names.len();
    let texels = (d.width * d.height * d.layers) as usize;
    if d.bytes.len() != texels * d.format.bytes_per_texel() {
        return Err(Error(format!("data is {} bytes, expected {} for {}x{}x{} {:?}", d.bytes.len(), texels * d.format.bytes_per_texel(), d.width, d.height, d.layers, d.format)));
    }
    let words: Vec<u32> = d.bytes.chunks_exact(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    let channels: SmallVec<[AnyChannel<FlatSamples>; 4]> = names
        .iter()
        .enumerate()
        .map(|(c, name)| {
            let plane = words.iter().skip(c).step_by(n).copied();
            let samples = match d.format {
                LutFormat::Rgba32Uint => FlatSamples::U32(plane.collect()),
                _ => FlatSamples::F32(plane.map(f32::from_bits).collect()),
            };
            AnyChannel::new(*name, samples)
        })
        .collect();
    let size = (d.width as usize, (d.height * d.layers) as usize);
    let layer = Layer::new(size, LayerAttributes::default(), Encoding::SMALL_LOSSLESS, AnyChannels::sort(channels));
    let mut out = std::io::Cursor::new(Vec::new());
    Image::from_layer(layer).write().to_buffered(&mut out).map_err(|e| Error(format!("cannot encode EXR: {e}")))?;
    Ok(out.into_inner())
}

/// Reads an EXR written by [`encode_exr`] back into texel bytes (row-major, layer after layer).
pub fn decode_exr(bytes: &[u8], format: LutFormat) -> Result<Vec<u8>> {
    let img = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_buffered(std::io::Cursor::new(bytes))
        .map_err(|e| Error(format!("cannot read EXR: {e}")))?;
    let chans = &img.layer_data.channel_data.list;
    let names = channel_names(format);
    let planes: Vec<Vec<u32>> = names
        .iter()
        .map(|name| {
            let c = chans.iter().find(|c| c.name.to_string() == *name).ok_or_else(|| Error(format!("EXR lacks channel {name}")))?;
            Ok(match &c.sample_data {
                FlatSamples::U32(v) => v.clone(),
                FlatSamples::F32(v) => v.iter().map(|x| x.to_bits()).collect(),
                FlatSamples::F16(_) => return Err(Error(format!("EXR channel {name} is half float, expected 32-bit"))),
            })
        })
        .collect::<Result<_>>()?;
    let len = planes[0].len();
    let mut out = Vec::with_capacity(len * names.len() * 4);
    for i in 0..len {
        for p in &planes {
            out.extend_from_slice(&p[i].to_le_bytes());
        }
    }
    Ok(out)
}

fn shape_name(s: LutShape) -> &'static str {
    match s {
        LutShape::D2 => "2d",
        LutShape::D2Array => "2d_array",
        LutShape::D3 => "3d",
    }
}

/// Texture formats of the data in the common APIs.
fn api_formats(f: LutFormat) -> serde_json::Value {
    let (vk, dxgi, gl, mtl, unity) = match f {
        LutFormat::R32Float => ("VK_FORMAT_R32_SFLOAT", "DXGI_FORMAT_R32_FLOAT", "GL_R32F", "MTLPixelFormatR32Float", "RFloat"),
        LutFormat::Rgba32Float => ("VK_FORMAT_R32G32B32A32_SFLOAT", "DXGI_FORMAT_R32G32B32A32_FLOAT", "GL_RGBA32F", "MTLPixelFormatRGBA32Float", "RGBAFloat"),
        LutFormat::Rgba32Uint => ("VK_FORMAT_R32G32B32A32_UINT", "DXGI_FORMAT_R32G32B32A32_UINT", "GL_RGBA32UI", "MTLPixelFormatRGBA32Uint", "GraphicsFormat.R32G32B32A32_UInt"),
    };
    serde_json::json!({ "vulkan": vk, "dxgi": dxgi, "opengl": gl, "metal": mtl, "unity": unity })
}

/// What the texels mean: the `//` comment right above the texture's declaration in the
/// method's WGSL (the single place it is written), or a pointer to the WGSL when there is none.
fn meaning(m: &MethodInfo, r: &ResourceDesc) -> String {
    let lines: Vec<&str> = m.wgsl.lines().collect();
    let decl = lines.iter().position(|l| l.contains("var ") && l.contains(&format!(" {}:", r.name)));
    let mut text = Vec::new();
    if let Some(d) = decl {
        for l in lines[..d].iter().rev() {
            match l.trim().strip_prefix("//") {
                Some(c) => text.push(c.trim()),
                None => break,
            }
        }
    }
    text.reverse();
    if text.is_empty() { format!("see the comments on `{}` in crates/glints-methods/src/{}/{}.wgsl", r.name, m.id, m.id) } else { text.join(" ") }
}

/// The fields every exported texture's JSON shares (container, sizes, format, channels, sampling);
/// `describe` and `describe_ltc` add what the texels mean and where they bind.
fn texel_fields(d: &LutData) -> serde_json::Map<String, serde_json::Value> {
    let uint = d.format == LutFormat::Rgba32Uint;
    let mut m = serde_json::Map::new();
    for (k, v) in [
        ("container", serde_json::json!("OpenEXR, ZIP compression (lossless)")),
        ("width", d.width.into()),
        ("height", d.height.into()),
        ("layers", d.layers.into()),
        ("shape", shape_name(d.shape).into()),
        ("format", format!("{:?}", d.format).into()),
        ("channels", serde_json::json!(channel_names(d.format))),
        ("channel_type", if uint { "uint32 (EXR UINT): raw 32-bit words" } else { "float32 (EXR FLOAT)" }.into()),
        ("texel_bytes", d.format.bytes_per_texel().into()),
        ("api_formats", serde_json::json!(api_formats(d.format))),
        ("sampling", "integer texel coordinates at mip level 0 only (WGSL textureLoad, GLSL texelFetch, HLSL Load, MSL read): no sampler, no filtering, no mip chain".into()),
    ] {
        m.insert(k.into(), v);
    }
    m
}

/// `own` (an object) with the shared texel fields added.
fn with_texel_fields(mut own: serde_json::Value, d: &LutData) -> serde_json::Value {
    if let Some(o) = own.as_object_mut() {
        o.extend(texel_fields(d));
    }
    own
}

/// The JSON description of one exported texture.
pub fn describe(m: &MethodInfo, index: usize, r: &ResourceDesc, d: &LutData, seed: u64, file: &str) -> serde_json::Value {
    let own = serde_json::json!({
        "generated_by": format!("glints-export {VERSION} (`glints export`); regenerate rather than edit"),
        "method": m.id,
        "resource": r.name,
        "meaning": meaning(m, r),
        "file": file,
        "seed": seed,
        "layout": "texel (x, y) of layer/slice l is EXR pixel (x, l * height + y); the file's first row is y = 0",
        "wgsl_binding": { "group": 1, "binding": 2 + index, "declaration": format!("see `{}` in the method's WGSL", r.name) },
    });
    with_texel_fields(own, d)
}

/// Writes `<stem>.exr` (the texels) and `<stem>.json` (`describe` given the EXR's file name) into
/// `dir`, each to a temporary name renamed on success; returns both file names.
fn write_texture(dir: &Path, stem: &str, d: &LutData, describe: impl FnOnce(&str) -> serde_json::Value) -> Result<[String; 2]> {
    let exr_name = format!("{stem}.exr");
    let json_name = format!("{stem}.json");
    let exr = encode_exr(d)?;
    let json = serde_json::to_string_pretty(&describe(&exr_name)).map_err(|e| Error(e.to_string()))? + "\n";
    for (name, bytes) in [(&exr_name, exr), (&json_name, json.into_bytes())] {
        glints_methods::io::write_bytes_atomic(&dir.join(name), &bytes).map_err(|e| Error(e.to_string()))?;
    }
    Ok([exr_name, json_name])
}

/// Writes every texture of `m` as `<id>-<resource>.exr` + `.json` into `dir`; returns the file names.
pub fn export_resources(m: &MethodInfo, seed: Option<u64>, dir: &Path) -> Result<Vec<String>> {
    let mut written = Vec::new();
    for (i, r) in m.resources.iter().enumerate() {
        let seed = seed.unwrap_or(r.default_seed);
        let d = (r.generate)(seed);
        written.extend(write_texture(dir, &format!("{}-{}", m.id, r.name), &d, |file| describe(m, i, r, &d, seed, file))?);
    }
    Ok(written)
}

/// Base name of the exported LTC table (`ltc-table.exr` + `ltc-table.json`).
pub const LTC_NAME: &str = "ltc-table";

/// The JSON description of the LTC table (`glints_methods::ltc`, docs/ltc.md): what the
/// texels are, how the shader indexes them, and where the exported kernel binds it.
pub fn describe_ltc(d: &LutData, file: &str) -> serde_json::Value {
    let (group, binding) = glints_methods::shaders::LTC_BINDING_KERNEL;
    let n = glints_methods::ltc::LTC_N;
    let own = serde_json::json!({
        "generated_by": format!("glints-export {VERSION} (`glints export`); the table is `glints lut ltc`'s fit (crates/glints-methods/data/ltc-table.glut); regenerate rather than edit"),
        "resource": "ltc_table",
        "meaning": format!("linearly transformed cosines (Heitz et al. 2016) fitted to the smooth Cook-Torrance lobe (height-correlated Smith, Schlick Fresnel; docs/ltc.md): layer 2*ndf (ndf 0 GGX, 1 Beckmann) = (m00, m02, m11, m20) of M^-1 (m22 = 1, other entries 0) in the lobe frame (wo in the xz-plane), layer 2*ndf + 1 = (A, B, 0, 0) with the integral of f_s cos over the hemisphere = F0 A + B. Column x: x / {m} = sqrt((alpha - {amin}) / (1 - {amin})); row y: y / {m} = sqrt(1 - cos(theta_o)). Read with integer texel coordinates and interpolated bilinearly by the shader itself (ltc_lookup in common/ltc.wgsl).", m = n - 1, amin = glints_methods::ltc::LTC_ALPHA_MIN),
        "file": file,
        "layout": "texel (x, y) of layer l is EXR pixel (x, l * height + y); the file's first row is y = 0",
        "wgsl_binding": { "group": group, "binding": binding, "declaration": "var ltc_table: texture_2d_array<f32> (the exported file declares it; an engine binding its own texture defines ltc_fetch(layer, ix, iy) instead)" },
    });
    with_texel_fields(own, d)
}

/// Writes the LTC table as `ltc-table.exr` + `.json` into `dir` (for the methods whose export
/// uses it: `glints_methods::shaders::uses_ltc`); returns the file names.
pub fn export_ltc_table(dir: &Path) -> Result<Vec<String>> {
    let d = glints_methods::ltc::table().map_err(Error)?;
    Ok(write_texture(dir, LTC_NAME, &d, |file| describe_ltc(&d, file))?.to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every registered texture survives EXR bit for bit, and its JSON states the sizes.
    /// Would catch: a lossy channel type (half, or float for the uint noise), a wrong channel
    /// order or layer stacking, a description that disagrees with the data.
    #[test]
    fn every_resource_round_trips_through_exr_and_is_described() {
        let mut seen = 0;
        for m in glints_methods::methods() {
            for (i, r) in m.resources.iter().enumerate() {
                let d = (r.generate)(r.default_seed);
                let exr = encode_exr(&d).unwrap();
                assert_eq!(&exr[..4], &[0x76, 0x2f, 0x31, 0x01], "{}: not an EXR file", r.name);
                let back = decode_exr(&exr, d.format).unwrap();
                assert!(back == d.bytes, "{}/{}: EXR round trip changed the texels", m.id, r.name);
                let j = describe(m, i, r, &d, r.default_seed, "x.exr");
                assert_eq!(j["width"], d.width);
                assert_eq!(j["height"], d.height);
                assert_eq!(j["layers"], d.layers);
                assert_eq!(j["wgsl_binding"]["binding"], 2 + i);
                assert!(j["meaning"].as_str().is_some_and(|s| s.len() > 20), "{}: no meaning", r.name);
                seen += 1;
            }
        }
        assert!(seen >= 2, "expected at least chermain2020's dictionary and deliot2023's noise");
    }

    /// A uint texture keeps words that are NaN patterns as floats (a float path would not).
    #[test]
    fn uint_words_are_kept_exactly() {
        let words: [u32; 8] = [0, 1, 0x7fc0_0001, 0xffff_ffff, 0x8000_0000, 0x3c00_3c00, 12345678, 0x7f80_0000];
        let d = LutData { width: 2, height: 1, layers: 1, format: LutFormat::Rgba32Uint, shape: LutShape::D2, bytes: words.iter().flat_map(|w| w.to_le_bytes()).collect() };
        let back = decode_exr(&encode_exr(&d).unwrap(), d.format).unwrap();
        assert_eq!(back, d.bytes);
    }

    #[test]
    fn wrong_sized_data_is_an_error() {
        let d = LutData { width: 2, height: 2, layers: 1, format: LutFormat::R32Float, shape: LutShape::D2, bytes: vec![0; 12] };
        let e = encode_exr(&d).unwrap_err().to_string();
        assert!(e.contains("12 bytes") && e.contains("expected 16"), "{e}");
    }

    /// The LTC table survives EXR bit for bit and its JSON gives the kernel's binding and the
    /// shader's parametrization. Would catch: a lossy or reordered export of the table, or a
    /// description whose binding or size disagrees with the composer's.
    #[test]
    fn the_ltc_table_round_trips_and_is_described() {
        let d = glints_methods::ltc::table().unwrap();
        let back = decode_exr(&encode_exr(&d).unwrap(), d.format).unwrap();
        assert!(back == d.bytes, "EXR round trip changed the LTC table");
        let j = describe_ltc(&d, "ltc-table.exr");
        let (g, b) = glints_methods::shaders::LTC_BINDING_KERNEL;
        assert_eq!((j["wgsl_binding"]["group"].as_u64(), j["wgsl_binding"]["binding"].as_u64()), (Some(u64::from(g)), Some(u64::from(b))));
        assert_eq!((j["width"].as_u64(), j["height"].as_u64(), j["layers"].as_u64()), (Some(32), Some(32), Some(4)));
        assert!(j["meaning"].as_str().is_some_and(|s| s.contains("sqrt(1 - cos(theta_o))")));
        // The exported kernel source declares the table where the JSON says.
        let m = glints_methods::method("deliot2023").unwrap();
        assert!(glints_methods::shaders::uses_ltc(m));
        assert!(crate::source(m).contains(&format!("@group({g}) @binding({b}) var ltc_table: texture_2d_array<f32>;")));
        let dir = std::env::temp_dir().join(format!("glints-ltc-export-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let names = export_ltc_table(&dir).unwrap();
        let exr = std::fs::read(dir.join(&names[0])).unwrap();
        assert_eq!(decode_exr(&exr, d.format).unwrap(), d.bytes);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
