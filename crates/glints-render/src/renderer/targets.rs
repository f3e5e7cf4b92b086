//! The render targets of one size: HDR, output, depth, and the deferred path's visibility
//! buffer and tile lists; the size checks.

use super::NO_MATERIAL;
use crate::error::{Error, Result};
use crate::gpu::Gpu;
use crate::gpu_types::{TILE, TileInfoGpu};
use std::sync::{Arc, Mutex};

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


/// Render targets of one size.
pub struct Targets {
    pub width: u32,
    pub height: u32,
    pub hdr: wgpu::Texture,
    pub ldr: wgpu::Texture,
    /// Depth of both paths' raster pass (Depth32Float); the deferred path binds it to
    /// classification too (for depth-bounded light culling).
    pub(crate) depth: wgpu::Texture,
    deferred: std::sync::OnceLock<DeferredBuffers>,
    /// Light-culling lists (grown on demand: their size depends on the scene's light count).
    pub(crate) tile_lights: Mutex<Option<Arc<wgpu::Buffer>>>,
}

/// The deferred path's per-size targets (made on its first frame at this size).
pub(crate) struct DeferredBuffers {
    /// The visibility buffer (R32Uint, 4 bytes a pixel).
    pub(crate) vis: wgpu::Texture,
    /// Per pipeline slot, the list of tiles it lights ([`slot_count`] lists of `n_tiles` words).
    pub(crate) tiles: wgpu::Buffer,
    /// Per slot, its indirect dispatch (x = tiles listed, 1, 1).
    pub(crate) args: wgpu::Buffer,
    pub(crate) info: TileInfoGpu,
}

/// Lighting pipeline slots of the deferred path: one per (registry method, glints on/off), and
/// two for each of the at most `HYBRID_MAX` hybrids a program makes (`glints_methods::hybrid`,
/// after the registry's). Classification's per-tile bit set has `slot_count().div_ceil(32)`
/// words (composed into classify.wgsl), so the registry may hold any number of methods.
pub fn slot_count() -> usize {
    2 * (glints_methods::methods().len() + glints_methods::hybrid::HYBRID_MAX)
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

pub(crate) fn padded_row(width: u32, bpp: u32) -> u32 {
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

    /// The deferred path's targets at this size, made on its first frame.
    pub(crate) fn deferred(&self, d: &wgpu::Device) -> &DeferredBuffers {
        let t = self;
        t.deferred.get_or_init(|| {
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
