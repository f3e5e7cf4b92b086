//! `glints compare`: every method on the comparison scene, tiled into one labelled image,
//! with a table of per-method GPU time.

use crate::label::{draw_text, text_width};
use anyhow::{Result, anyhow};
use glints_methods::{MethodInfo, outln};
use glints_render::{FrameSettings, Renderer, Scene, Targets};
use std::path::Path;

/// Frames rendered per method for the time column (median); the first is a warm-up.
const TIMED_FRAMES: usize = 5;

/// `env`: environment lighting added to the comparison scene (`--env`), its lights kept.
pub fn run(r: &Renderer, methods: &[&'static MethodInfo], w: u32, h: u32, fs: &FrameSettings, env: Option<&glints_render::env::Environment>, out: &Path) -> Result<()> {
    let cols = (methods.len() as f64).sqrt().ceil().max(1.0) as u32;
    let rows = (methods.len() as u32).div_ceil(cols);
    let scale = if w >= 256 { 2 } else { 1 };
    let bar = 8 * scale + 8;
    let (tw, th) = (w, h + bar);
    let mut sheet = image::RgbaImage::from_pixel(cols * tw, rows * th, image::Rgba([12, 12, 14, 255]));
    let targets = Targets::new(&r.gpu, w, h)?;
    let mut table = Vec::new();
    for (i, m) in methods.iter().enumerate() {
        eprint!("\r[{}/{}] {:<16}", i + 1, methods.len(), m.id);
        let mut scene = Scene::load("compare")?;
        scene.set_method(m, "default")?;
        if let Some(e) = env {
            scene.environment = Some(e.clone());
        }
        let gs = r.upload(&scene)?;
        let mut times = Vec::new();
        for _ in 0..=TIMED_FRAMES {
            times.push(r.render(&gs, &targets, fs)?);
        }
        let mut fwd: Vec<f64> = times[1..].iter().map(|t| t.get(fs.path.lighting_pass()).unwrap_or(f64::NAN)).collect();
        fwd.sort_by(f64::total_cmp);
        let median = fwd[fwd.len() / 2];
        let ldr = r.read_ldr(&targets)?;
        let (x0, y0) = ((i as u32 % cols) * tw, (i as u32 / cols) * th);
        for (k, px) in ldr.iter().enumerate() {
            sheet.put_pixel(x0 + k as u32 % w, y0 + bar + k as u32 / w, image::Rgba(*px));
        }
        let label = format!("{}  {:.2} ms", m.id, median);
        // Smaller text where the tile is too narrow for the label at the bar's scale.
        let s = if text_width(&label, scale) + 8 > w { 1 } else { scale };
        draw_text(&mut sheet, x0 + 4, y0 + 4 + (scale - s) * 4, s, [235, 235, 235, 255], &label);
        table.push((m.id, median));
    }
    eprintln!();
    glints_render::output::save_image(out, &image::DynamicImage::ImageRgba8(sheet), image::ImageFormat::Png).map_err(|e| anyhow!("{e}"))?;
    outln!("wrote {} ({} methods, tiles {w}x{h})", out.display(), methods.len());
    outln!("adapter: {}; {}; path {:?}; median of {TIMED_FRAMES} frames", r.gpu.describe(), crate::timing_label(r), fs.path);
    outln!("{:<16} {:>12}", "method", format!("{} ms", fs.path.lighting_pass()));
    for (id, ms) in table {
        outln!("{id:<16} {ms:>12.3}");
    }
    Ok(())
}
