//! The sparkle measure: does a method's image glint inside its smooth lobe's highlight? One
//! implementation for the native contract suite (`tests/gpu/contract.rs`,
//! `sparkles_where_declared`) and the browser test (`crates/glints-web/tests/browser.rs`), which
//! judge the same two renders (the smooth lobe alone, then the method) by the same rule.
//!
//! Images are linear HDR radiance, RGBA with alpha = coverage, row-major, `w × h`.

use glints_methods::{Contract, MethodKind};

/// Rec. 709 luminance of a linear RGB(A) pixel.
pub fn luminance(p: [f32; 4]) -> f32 {
    0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]
}

/// Pixels of `glinty` brighter than twice the plain image's (plus 0.05): its sparkles.
pub fn sparkle_pixels(glinty: &[[f32; 4]], plain: &[[f32; 4]]) -> usize {
    glinty.iter().zip(plain).filter(|(g, p)| luminance(**g) > 2.0 * luminance(**p) + 0.05).count()
}

/// What [`measure`] finds in a (smooth, method) image pair.
#[derive(Clone, Debug, PartialEq)]
pub struct Highlight {
    /// Pixels of the highlight: covered, not on the border, smooth luminance above a quarter of its peak.
    pub pixels: usize,
    /// Mean luminance there: smooth image, method image.
    pub mean_smooth: f64,
    pub mean_method: f64,
    /// High-frequency detail there (mean |pixel − mean of its 4 neighbours| over the mean):
    /// smooth image, method image.
    pub detail_smooth: f64,
    pub detail_method: f64,
    /// Sparkle pixels inside the highlight, in all the image, and outside the lobe (where the
    /// smooth image is below 1 % of its peak), and how many pixels are outside the lobe.
    pub sparkles_in: usize,
    pub sparkles_all: usize,
    pub sparkles_outside: usize,
    pub outside: usize,
}

impl Highlight {
    /// One line for test logs.
    pub fn describe(&self) -> String {
        format!(
            "highlight {} px, mean luminance smooth {:.4} method {:.4} (ratio {:.3}), detail {:.4} vs {:.4}, {} sparkle px in it; {} sparkle px of {} outside the lobe, {} in all",
            self.pixels,
            self.mean_smooth,
            self.mean_method,
            self.mean_method / self.mean_smooth,
            self.detail_smooth,
            self.detail_method,
            self.sparkles_in,
            self.sparkles_outside,
            self.outside,
            self.sparkles_all
        )
    }
}

/// Measures the pair; `Err` when the sizes disagree or the smooth image has no highlight of at
/// least 50 pixels (an unlit or empty image: nothing to judge).
pub fn measure(smooth: &[[f32; 4]], method: &[[f32; 4]], w: usize, h: usize) -> Result<Highlight, String> {
    if smooth.len() != w * h || method.len() != w * h || w < 3 || h < 3 {
        return Err(format!("images of {} and {} pixels for a {w}x{h} measure", smooth.len(), method.len()));
    }
    let la: Vec<f64> = smooth.iter().map(|p| f64::from(luminance(*p))).collect();
    let lb: Vec<f64> = method.iter().map(|p| f64::from(luminance(*p))).collect();
    let peak = la.iter().cloned().fold(0.0, f64::max);
    let inner = |i: usize| i % w > 0 && i % w < w - 1 && i / w > 0 && i / w < h - 1 && smooth[i][3] > 0.0;
    // The highlight: where the smooth image is above a quarter of its peak.
    let idx: Vec<usize> = (0..la.len()).filter(|&i| inner(i) && la[i] > 0.25 * peak).collect();
    if idx.len() < 50 || peak <= 0.0 {
        return Err(format!("a highlight of only {} pixels (peak luminance {peak:.4}): the smooth image is unlit or empty", idx.len()));
    }
    let mean = |l: &[f64]| idx.iter().map(|&i| l[i]).sum::<f64>() / idx.len() as f64;
    let (ma, mb) = (mean(&la), mean(&lb));
    let hf = |l: &[f64], m: f64| idx.iter().map(|&i| (l[i] - 0.25 * (l[i - 1] + l[i + 1] + l[i - w] + l[i + w])).abs()).sum::<f64>() / idx.len() as f64 / m.max(1e-30);
    let outside: Vec<usize> = (0..la.len()).filter(|&i| inner(i) && la[i] < 0.01 * peak).collect();
    let plain_out: Vec<[f32; 4]> = outside.iter().map(|&i| smooth[i]).collect();
    let glint_out: Vec<[f32; 4]> = outside.iter().map(|&i| method[i]).collect();
    Ok(Highlight {
        pixels: idx.len(),
        mean_smooth: ma,
        mean_method: mb,
        detail_smooth: hf(&la, ma),
        detail_method: hf(&lb, mb),
        sparkles_in: idx.iter().filter(|&&i| luminance(method[i]) > 2.0 * luminance(smooth[i]) + 0.05).count(),
        sparkles_all: sparkle_pixels(method, smooth),
        sparkles_outside: sparkle_pixels(&glint_out, &plain_out),
        outside: outside.len(),
    })
}

/// Judges a measure by what the contract declares:
/// - `sparkles_in_highlight`: high-frequency detail in the highlight above 3 × the smooth
///   image's + 0.002 (measured 8× for shopf's sparse stars to 300× for deliot2023, 1× for
///   `none`), and, with `energy` (linear images of a method with the SPEC §5 energy goal), the
///   mean highlight luminance within 15 % of the smooth lobe's (one image of glint noise);
/// - else a physically based method shows exactly its smooth lobe (no sparkle pixel), and a
///   sparkle effect shows sparkles somewhere (its own lobe);
/// - `no_sparkles_outside_lobe`: sparkle pixels on at most 1 % of the pixels outside the lobe.
pub fn judge(c: &Contract, m: &Highlight, energy: bool) -> Result<(), String> {
    if c.sparkles_in_highlight {
        if m.detail_method <= 3.0 * m.detail_smooth + 0.002 {
            return Err(format!("no sparkles in the highlight ({} sparkle pixels; high-frequency detail {:.4} vs smooth {:.4})", m.sparkles_in, m.detail_method, m.detail_smooth));
        }
        if energy && c.energy_goal && (m.mean_method / m.mean_smooth - 1.0).abs() > 0.15 {
            return Err(format!("mean highlight luminance {:.4} vs smooth lobe {:.4} (more than 15 % apart)", m.mean_method, m.mean_smooth));
        }
    } else if matches!(c.kind, MethodKind::PhysicallyBased(_)) && m.sparkles_all > 0 {
        return Err(format!("{} sparkle pixels from a method that declares none", m.sparkles_all));
    } else if matches!(c.kind, MethodKind::Sparkle { .. }) && m.sparkles_all == 0 {
        return Err("a sparkle effect without a single sparkle pixel".into());
    }
    if c.no_sparkles_outside_lobe && m.sparkles_outside * 100 > m.outside {
        return Err(format!("{} sparkle pixels of {} where the smooth lobe is below 1 % of its peak", m.sparkles_outside, m.outside));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lit disc (a smooth highlight) on a 64² image; `spots` puts bright single pixels in it.
    fn disc(spots: bool) -> Vec<[f32; 4]> {
        (0..64 * 64)
            .map(|i| {
                let (x, y) = ((i % 64) as f32 - 32.0, (i / 64) as f32 - 32.0);
                let l = (1.0 - (x * x + y * y) / 400.0).max(0.0);
                let s = if spots && (i % 7 == 0) && l > 0.3 { 3.0 } else { 0.0 };
                [l + s, l + s, l + s, 1.0]
            })
            .collect()
    }

    #[test]
    fn spots_in_the_highlight_are_sparkles_and_a_smooth_copy_is_not() {
        // Would catch a measure that always (or never) finds sparkles, or a judge that ignores it.
        let glinty = glints_methods::method("deliot2023").unwrap();
        let none = glints_methods::baseline();
        let smooth = disc(false);
        let same = measure(&smooth, &smooth, 64, 64).unwrap();
        assert_eq!((same.sparkles_all, same.sparkles_in), (0, 0), "{}", same.describe());
        assert!(judge(&glinty.contract, &same, false).unwrap_err().contains("no sparkles"));
        assert!(judge(&none.contract, &same, false).is_ok());
        let spotted = measure(&smooth, &disc(true), 64, 64).unwrap();
        assert!(spotted.sparkles_in > 50 && spotted.detail_method > 10.0 * spotted.detail_smooth, "{}", spotted.describe());
        assert!(judge(&glinty.contract, &spotted, false).is_ok());
        assert!(judge(&none.contract, &spotted, false).unwrap_err().contains("declares none"));
    }

    #[test]
    fn an_unlit_image_has_no_highlight_to_judge() {
        let dark = vec![[0.0, 0.0, 0.0, 1.0]; 64 * 64];
        assert!(measure(&dark, &dark, 64, 64).unwrap_err().contains("unlit or empty"));
        assert!(measure(&dark, &dark[..10], 64, 64).is_err());
    }
}
