//! Image files: PNG (sRGB 8-bit, tone-mapped) or EXR (linear float radiance, alpha = coverage),
//! chosen by the file extension.

use crate::error::{Error, Result};
use crate::renderer::RenderOutput;
use std::path::Path;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageKind {
    Png,
    Exr,
}

pub fn kind_of(path: &Path) -> Result<ImageKind> {
    match path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
        Some("png") => Ok(ImageKind::Png),
        Some("exr") => Ok(ImageKind::Exr),
        _ => Err(Error::new(format!("--out {}: unknown image type; end the file name in .png (sRGB 8-bit) or .exr (linear float)", path.display()))),
    }
}

pub use glints_methods::io::{Sink, WriteError, write_atomic, write_bytes_atomic};

/// [`write_atomic`] for the renderer's errors ("writing <path>: <why>").
pub fn write_file<F>(path: &Path, write: F) -> Result<()>
where
    F: FnOnce(&mut Sink) -> std::io::Result<()>,
{
    write_atomic(path, write).map_err(|e| Error::new(e.to_string()))
}

/// Encodes an image into the sink; the encoder's error becomes an I/O error for the message.
fn encode(w: &mut Sink, img: &image::DynamicImage, format: image::ImageFormat) -> std::io::Result<()> {
    img.write_to(w, format).map_err(|e| match e {
        image::ImageError::IoError(e) => e,
        e => std::io::Error::other(e.to_string()),
    })
}

pub fn save_png(path: &Path, w: u32, h: u32, px: &[[u8; 4]]) -> Result<()> {
    let img = image::RgbaImage::from_raw(w, h, px.iter().flatten().copied().collect()).ok_or_else(|| Error::new("image buffer size mismatch"))?;
    save_image(path, &image::DynamicImage::ImageRgba8(img), image::ImageFormat::Png)
}

pub fn save_exr(path: &Path, w: u32, h: u32, px: &[[f32; 4]]) -> Result<()> {
    let img = image::Rgba32FImage::from_raw(w, h, px.iter().flatten().copied().collect()).ok_or_else(|| Error::new("image buffer size mismatch"))?;
    save_image(path, &image::DynamicImage::ImageRgba32F(img), image::ImageFormat::OpenExr)
}

/// Writes any image in the given format through [`write_atomic`] (plots, sheets, screenshots).
pub fn save_image(path: &Path, img: &image::DynamicImage, format: image::ImageFormat) -> Result<()> {
    write_file(path, |w| encode(w, img, format))
}

/// Fails when the folder of an output file does not exist (checked before any rendering).
/// Output *files* (`render --out x.png`, `bench --json`, `--report`, `--screenshot`) need an
/// existing folder; options that name a *folder* (`lut --out`, `export --out`) create it.
pub fn check_out_dir(path: &Path) -> Result<()> {
    if let Some(dir) = path.parent()
        && !dir.as_os_str().is_empty()
        && !dir.is_dir()
    {
        return Err(Error::new(format!("output file {}: folder {} does not exist; create it first", path.display(), dir.display())));
    }
    Ok(())
}

/// Writes the output in the format the extension names.
pub fn save(path: &Path, out: &RenderOutput) -> Result<()> {
    check_out_dir(path)?;
    match kind_of(path)? {
        ImageKind::Png => save_png(path, out.width, out.height, &out.ldr),
        ImageKind::Exr => save_exr(path, out.width, out.height, &out.hdr),
    }
}

/// Reads a linear EXR back (tests, tools).
pub fn load_exr(path: &Path) -> Result<(u32, u32, Vec<[f32; 4]>)> {
    let img = image::open(path).map_err(|e| Error::new(format!("cannot read {}: {e}", path.display())))?.into_rgba32f();
    let (w, h) = img.dimensions();
    Ok((w, h, img.pixels().map(|p| p.0).collect()))
}
