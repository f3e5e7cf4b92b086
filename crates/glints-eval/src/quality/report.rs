//! The Markdown report of `glints quality`, its image grids (method | reference) and plots.

use super::{QualityFile, Views};
use anyhow::Result;
use font8x8::UnicodeFonts;
use image::{Rgb, RgbImage};
use std::fmt::Write as _;
use std::path::Path;

fn srgb(x: f64) -> u8 {
    let x = x.clamp(0.0, 1.0);
    let y = if x <= 0.003_130_8 { 12.92 * x } else { 1.055 * x.powf(1.0 / 2.4) - 0.055 };
    (y * 255.0).round() as u8
}

fn label(img: &mut RgbImage, x: u32, y: u32, s: &str) {
    for (i, ch) in s.chars().enumerate() {
        let g = font8x8::BASIC_FONTS.get(ch).unwrap_or([0; 8]);
        for (row, bits) in g.iter().enumerate() {
            for col in 0..8 {
                let (px, py) = (x + 8 * i as u32 + col, y + row as u32);
                if bits >> col & 1 == 1 && px < img.width() && py < img.height() {
                    img.put_pixel(px, py, Rgb([255, 255, 255]));
                }
            }
        }
    }
}

/// Writes `<stem>-<id>.png`: rows point-light plane, top-down pattern view, test model, far
/// zoom; columns method, reference. Exposure per row: the smooth BRDF's maximum in that view
/// maps to 1 - 1/e (display = 1 - exp(-L / max smooth)). Returns the file name.
pub fn grid_png(dir: &Path, stem: &str, id: &str, v: &Views, method: &[Vec<f32>], reference: &[Vec<f32>], smooth: &[Vec<f64>]) -> Result<String> {
    let last = 4 + v.orbit.len() + v.zoom.len() - 1;
    let rows: [(usize, &str); 4] = [(0, "point light"), (2, "top-down"), (3, "test model"), (last, "far zoom")];
    let (w, h) = (v.still_point.width, v.still_point.height);
    let strip = 12;
    let mut img = RgbImage::new(2 * w + 2, 4 * (h + strip));
    for (r, (k, name)) in rows.iter().enumerate() {
        let smax = smooth[*k].iter().copied().fold(0.0, f64::max).max(1e-12);
        let y0 = r as u32 * (h + strip);
        for (c, vals) in [&method[*k], &reference[*k]].iter().enumerate() {
            let x0 = c as u32 * (w + 2);
            for y in 0..h {
                for x in 0..w {
                    let val = f64::from(vals[(y * w + x) as usize]);
                    let g = srgb(1.0 - (-val / smax).exp());
                    img.put_pixel(x0 + x, y0 + strip + y, Rgb([g, g, g]));
                }
            }
            let text = format!("{} {name}", if c == 0 { id } else { "reference" });
            let fit = ((w.saturating_sub(4)) / 8) as usize; // 8 px per character, within the tile
            label(&mut img, x0 + 2, y0 + 2, &text.chars().take(fit).collect::<String>());
        }
    }
    let file = format!("{stem}-{id}.png");
    let path = dir.join(&file);
    glints_render::output::save_image(&path, &image::DynamicImage::ImageRgb8(img), image::ImageFormat::Png)?;
    Ok(file)
}

fn num(x: f64) -> String {
    if !x.is_finite() {
        "n/a".into()
    } else if x == 0.0 {
        "0".into()
    } else if x.abs() >= 1e4 || x.abs() < 1e-3 {
        format!("{x:.3e}")
    } else {
        format!("{x:.4}")
    }
}

fn pass(ok: bool) -> &'static str {
    if ok { "yes" } else { "**no**" }
}

/// SPEC §5: the energy goal applies to the methods whose contract says so (`energy_goal`).
pub fn energy_goal_methods() -> Vec<&'static str> {
    glints_methods::methods().iter().filter(|m| m.contract.energy_goal).map(|m| m.id).collect()
}

fn has_energy_goal(id: &str) -> bool {
    glints_methods::method(id).is_ok_and(|m| m.contract.energy_goal)
}

/// Writes the report and its plots next to it; returns the number of images referenced.
pub fn write(f: &QualityFile, path: &Path) -> Result<usize> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let stem = path.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_else(|| "quality".into());
    let mut s = String::new();
    writeln!(s, "# Image quality (glints quality)\n")?;
    writeln!(s, "Adapter: **{}** ({}, {}). Size {}x{} per view; {} orbit frames, {} zoom frames; {:.0} s. {}.\n", f.adapter.name, f.adapter.backend, f.adapter.driver, f.size[0], f.size[1], f.orbit_frames, f.zoom_frames, f.seconds, f.date)?;
    writeln!(s, "Configuration: Beckmann/base alpha {}, grey metal F0 0.9, log density {} per unit UV area given to every method with a log-density parameter; the reference matches each method's mean density (log-normal randomization: exp(mu + s²/2)). Definitions: docs/quality-method.md. Command: `{}`\n", f.alpha, f.log_density, f.command)?;
    if f.results.is_empty() {
        // `--env-only`: the environments alone.
        env_section(&mut s, f)?;
        glints_render::output::write_bytes_atomic(path, s.as_bytes())?;
        return Ok(0);
    }
    writeln!(s, "## Energy (footprint average over the smooth BRDF; goal within 2 % for {})\n", energy_goal_methods().join(", "))?;
    writeln!(s, "| method | point light | directional | reference (point / dir.) | goal met |\n|---|---|---|---|---|")?;
    for r in &f.results {
        let goal = if has_energy_goal(&r.method) { pass((r.energy_point - 1.0).abs() <= 0.02 && (r.energy_directional - 1.0).abs() <= 0.02).to_string() } else { "(no goal)".into() };
        writeln!(s, "| {} | {} | {} | {} / {} | {goal} |", r.method, num(r.energy_point), num(r.energy_directional), num(r.ref_energy_point), num(r.ref_energy_directional))?;
    }
    writeln!(s, "\n## Contrast and glint count (reference at matched density)\n")?;
    writeln!(s, "| method | contrast | reference | ratio | glints / UV² | reference | ratio | reference density (1/UV²) | match |\n|---|---|---|---|---|---|---|---|---|")?;
    for r in &f.results {
        writeln!(s, "| {} | {} | {} | {} | {} | {} | {} | {} | {} |", r.method, num(r.contrast), num(r.ref_contrast), num(r.contrast_ratio), num(r.glints_per_uv), num(r.ref_glints_per_uv), num(r.glint_ratio), num(r.matched.lambda), r.matched.source)?;
    }
    writeln!(s, "\n## Temporal stability and scale continuity\n")?;
    writeln!(s, "| method | flicker | reference | ratio (goal ≤ 1.2) | zoom jump | reference | ratio (goal ≤ 1.5) |\n|---|---|---|---|---|---|---|")?;
    for r in &f.results {
        writeln!(s, "| {} | {} | {} | {} {} | {} | {} | {} {} |", r.method, num(r.flicker), num(r.ref_flicker), num(r.flicker_ratio), pass(r.flicker_ratio <= 1.2), num(r.zoom_jump), num(r.ref_zoom_jump), num(r.zoom_ratio), pass(r.zoom_ratio <= 1.5))?;
    }
    writeln!(s, "\n## Outliers and the bright tail (point-light view; issue 19)\n")?;
    writeln!(s, "| method | energy in brightest 0.01 % | reference | peak / smooth peak | reference | in-highlight p99 / smooth | reference | p99.9 / smooth | reference |\n|---|---|---|---|---|---|---|---|---|")?;
    for r in &f.results {
        writeln!(s, "| {} | {} | {} | {} | {} | {} | {} | {} | {} |", r.method, num(r.top_energy), num(r.ref_top_energy), num(r.peak_to_smooth), num(r.ref_peak_to_smooth), num(r.hl_p99), num(r.ref_hl_p99), num(r.hl_p999), num(r.ref_hl_p999))?;
    }
    writeln!(s, "\nFlicker on curved surfaces (slow orbits around the sphere and the test model; geometric glint anti-aliasing acts here, the plane is flat):\n")?;
    writeln!(s, "| method | sphere | reference | ratio | model | reference | ratio | normal-mapped sphere | reference (unfiltered) |\n|---|---|---|---|---|---|---|---|---|")?;
    for r in &f.results {
        writeln!(s, "| {} | {} | {} | {} | {} | {} | {} | {} | {} |", r.method, num(r.flicker_sphere), num(r.ref_flicker_sphere), num(r.flicker_sphere_ratio), num(r.flicker_model), num(r.ref_flicker_model), num(r.flicker_model_ratio), num(r.flicker_normal_map), num(r.ref_flicker_normal_map))?;
    }
    writeln!(s, "\n## Patterns, seams, non-finite outputs\n")?;
    writeln!(s, "| method | periodicity | reference | seam error ratio | reference | seam pixels | non-finite / negative | inputs | goal met (0 non-finite) |\n|---|---|---|---|---|---|---|---|---|")?;
    for r in &f.results {
        writeln!(s, "| {} | {} | {} | {} | {} | {} | {} / {} | {} | {} |", r.method, num(r.periodicity), num(r.ref_periodicity), num(r.seam), num(r.ref_seam), r.seam_pixels, r.nonfinite, r.negative, r.nonfinite_inputs, pass(r.nonfinite == 0 && r.negative == 0 && r.nonfinite_inputs >= 10_000_000))?;
    }
    writeln!(s, "\nReference pixels clipped (footprint wider than {} cells) / estimated from a subset of their flakes, of all pixels of all views: {}.\n", super::MAX_CELLS, f.results.iter().map(|r| format!("{} {} / {} of {}", r.method, r.ref_clipped_pixels, r.ref_estimated_pixels, r.pixels)).collect::<Vec<_>>().join(", "))?;
    if f.results.iter().any(|r| !r.area.is_empty()) {
        writeln!(s, "## Under area lights (`--light`; goal: energy within 2 % of the smooth lobe under the light for {}, glint ratio within 0.5–2)\n", energy_goal_methods().join(", "))?;
        writeln!(s, "| method | light | energy / smooth lobe (goal met) | energy / quadrature | smooth lobe / quadrature | reference / quadrature | glints / UV² | reference | ratio | reference pixels estimated |\n|---|---|---|---|---|---|---|---|---|---|")?;
        for r in &f.results {
            for a in &r.area {
                let goal = if has_energy_goal(&r.method) { pass((a.energy_vs_smooth_lobe - 1.0).abs() <= 0.02).to_string() } else { "(no goal)".into() };
                writeln!(s, "| {} | {} | {} {goal} | {} | {} | {} | {} | {} | {} {} | {} |", r.method, a.light, num(a.energy_vs_smooth_lobe), num(a.energy), num(a.smooth_lobe_vs_quadrature), num(a.ref_energy), num(a.glints_per_uv), num(a.ref_glints_per_uv), num(a.glint_ratio), pass((0.5..=2.0).contains(&a.glint_ratio)), a.ref_estimated_pixels)?;
            }
        }
        writeln!(s)?;
    }
    env_section(&mut s, f)?;
    let mut images = 0;
    writeln!(s, "## Plots\n")?;
    let groups: Vec<String> = f.results.iter().map(|r| r.method.clone()).collect();
    let bars = |v: fn(&super::MethodResult) -> f64| f.results.iter().map(|r| Some(v(r)).filter(|x| x.is_finite())).collect::<Vec<_>>();
    let ratios = format!("{stem}-ratios.png");
    crate::plot::bars(&dir.join(&ratios), "method over reference (1 = like the reference)", "ratio", &groups, &["contrast".into(), "glints".into(), "flicker".into(), "zoom jump".into()], &[bars(|r| r.contrast_ratio), bars(|r| r.glint_ratio), bars(|r| r.flicker_ratio), bars(|r| r.zoom_ratio)])?;
    writeln!(s, "![ratios]({ratios})\n")?;
    let energy = format!("{stem}-energy.png");
    crate::plot::bars(&dir.join(&energy), "energy over the smooth BRDF (goal 1 +- 0.02)", "ratio", &groups, &["point".into(), "directional".into(), "reference point".into()], &[bars(|r| r.energy_point), bars(|r| r.energy_directional), bars(|r| r.ref_energy_point)])?;
    writeln!(s, "![energy]({energy})\n")?;
    let zoom = format!("{stem}-zoom.png");
    let mut series = Vec::new();
    for r in &f.results {
        series.push((r.method.clone(), r.zoom_series.iter().map(|z| (z.0, z.1)).collect::<Vec<_>>()));
        series.push((format!("{} ref", r.method), r.zoom_series.iter().map(|z| (z.0, z.2)).collect::<Vec<_>>()));
    }
    crate::plot::lines(&dir.join(&zoom), "region mean / smooth along the zoom", "camera distance", "ratio", &series, false)?;
    writeln!(s, "![zoom]({zoom})\n")?;
    images += 3;
    writeln!(s, "## Images (method | reference; rows: point-light plane, top-down plane, test model, far zoom)\n")?;
    for r in &f.results {
        writeln!(s, "### {}\n\n![{}]({})\n\nReference: {} ({}); density {} /UV² (x{} for randomization), lobe sigma {}.\n", r.method, r.method, r.grid, r.matched.source, r.matched.note, num(r.matched.lambda), num(r.matched.mean_factor), num(r.matched.lobe_sigma))?;
        images += 1;
    }
    glints_render::output::write_bytes_atomic(path, s.as_bytes())?;
    Ok(images)
}

/// The `--env` table (nothing without environments).
fn env_section(s: &mut String, f: &QualityFile) -> Result<()> {
    if f.env.is_empty() {
        return Ok(());
    }
    writeln!(s, "## Under environments (`--env`; the still plane view and its slow orbit; goal: energy within 2 % of the smooth lobe for methods with an environment entry point, glint ratio within 0.5–2)\n")?;
    writeln!(s, "Every value is over the smooth BRDF integrated over the environment exactly, except \"/ smooth lobe\": over the method's own glints-off result (its split sum).\n")?;
    writeln!(s, "| method | environment | energy / smooth lobe | energy / exact | smooth lobe / exact | reference / exact | glints / UV² | reference | ratio | flicker | reference | ratio | reference sun flakes / pixel | reference pixels estimated / clipped |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")?;
    for e in &f.env {
        writeln!(s, "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} / {} |", e.method, e.env, num(e.energy_vs_smooth_lobe), num(e.energy), num(e.smooth_lobe_vs_exact), num(e.ref_energy), num(e.glints_per_uv), num(e.ref_glints_per_uv), num(e.glint_ratio), num(e.flicker), num(e.ref_flicker), num(e.flicker_ratio), num(e.ref_sun_flakes_per_pixel), e.ref_estimated_pixels, e.ref_clipped_pixels)?;
    }
    writeln!(s)?;
    Ok(())
}
