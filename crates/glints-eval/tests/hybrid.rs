//! Hybrid near/far glints (issue 24), must show: no pop along `glints quality`'s zoom through
//! the band. The hybrid's zoom jump is at most 1.5x the reference's, and its region mean changes
//! per zoom step by at most 2 % more than the near method's alone. A control with a far method
//! made far brighter than the near one and a band of one step fails both (the checks can fail).
//!
//! The pair: kemppinen2025 near (the one method whose own zoom jump meets 1.5x: 1.45x here),
//! kica2024 far (the thesis's method, cheap), its sparkle brightness matched by hand to the near
//! method's contrast at the band's end (`far_glitter_strength` = 12: region contrast 0.06 and
//! +3.7 % energy, measured; the parameters cannot give it, hybrid/README.md), dithered band.
//! Measured at 64x64 on lavapipe (2026-12-17): jump 0.228 vs the reference's 0.163 (1.40x); the
//! same with `mix`: 0.269 (1.65x, the two overlaid patterns lower the contrast mid-band).

use glints_eval::quality::{self, ZoomSweep};
use glints_methods::hybrid;
use glints_render::{Gpu, GpuOptions, Renderer};
use std::sync::Arc;

const SIZE: u32 = 64;
const FRAMES: usize = 8;
const LOG_DENSITY: f64 = 16.0;

fn renderer() -> Renderer {
    let opts = GpuOptions { adapter: std::env::var("GLINTS_TEST_ADAPTER").ok(), ..GpuOptions::vulkan() };
    let gpu = Arc::new(Gpu::new(&opts).unwrap_or_else(|e| panic!("GPU tests need a Vulkan adapter and found none: {e}")));
    Renderer::new(gpu).unwrap()
}

/// Largest per-step excess of the hybrid's relative mean change over the near method's.
fn mean_step_excess(h: &ZoomSweep, n: &ZoomSweep) -> f64 {
    (1..h.means.len()).map(|k| (h.means[k] / h.means[k - 1] - 1.0).abs() - (n.means[k] / n.means[k - 1] - 1.0).abs()).fold(f64::MIN, f64::max)
}

/// Sets the band from the microfacets per pixel of zoom frame `a` to frame `b` (the region's
/// mean UV area per pixel times the band's density), and `extra`.
fn band(a: usize, b: usize, extra: &'static [(&'static str, f64)]) -> impl Fn(&mut glints_methods::ParamValues, &[f64]) -> anyhow::Result<()> {
    move |p, area| {
        let rho = p.get("band_density").unwrap();
        hybrid::set_band(p, rho * area[a], rho * area[b]).map_err(anyhow::Error::msg)?;
        for (k, v) in extra {
            p.set(k, *v)?;
        }
        Ok(())
    }
}

#[test]
fn zoom_through_the_band_has_no_pop() {
    let r = renderer();
    let id = "kemppinen2025+kica2024";
    let h = glints_methods::method(id).unwrap();
    let (near, _) = hybrid::parts(h).unwrap();
    let n = quality::zoom_sweep(&r, near, SIZE, SIZE, FRAMES, LOG_DENSITY, &|_, _| Ok(())).unwrap();
    // The band from the second zoom frame's microfacet count to the next-to-last's: frame 0 is
    // near only, the last far only, six steps cross the band.
    let matched: &[(&str, f64)] = &[("far_glitter_strength", 12.0), ("band_blend", 1.0)];
    let hy = quality::zoom_sweep(&r, h, SIZE, SIZE, FRAMES, LOG_DENSITY, &band(1, FRAMES - 2, matched)).unwrap();
    let rho = hy.params.iter().find(|(k, _)| k == "band_density").unwrap().1;
    let counts: Vec<f64> = hy.region_uv_area.iter().map(|a| a * rho).collect();
    eprintln!("microfacets per pixel along the zoom: {counts:?}");
    eprintln!("near {}: means {:.4?}, zoom jump {:.4} (reference {:.4})", near.id, n.means, n.zoom_jump, n.ref_zoom_jump);
    eprintln!("hybrid {id}: means {:.4?}, contrasts {:.4?}, zoom jump {:.4} (reference {:.4})", hy.means, hy.contrasts, hy.zoom_jump, hy.ref_zoom_jump);
    assert!(counts.windows(2).all(|w| w[1] > w[0]), "the zoom does not increase the count: {counts:?}");
    let excess = mean_step_excess(&hy, &n);
    eprintln!("hybrid: zoom jump / reference {:.3} (goal <= 1.5); mean change per step beyond the near method's: {:+.4} (goal <= 0.02)", hy.zoom_jump / hy.ref_zoom_jump, excess);
    assert!(hy.zoom_jump <= 1.5 * hy.ref_zoom_jump, "zoom jump {} > 1.5 x the reference's {}", hy.zoom_jump, hy.ref_zoom_jump);
    assert!(excess <= 0.02, "the hybrid's mean changes by {excess} more than {}'s in a zoom step", near.id);

    // Control: the far method at its default brightness (glitter strength 1000: 4x the smooth
    // energy) and a band of one step (frames 3 to 4): a pop, which both checks see.
    let pop = quality::zoom_sweep(&r, h, SIZE, SIZE, FRAMES, LOG_DENSITY, &band(3, 4, &[])).unwrap();
    let excess_pop = mean_step_excess(&pop, &n);
    eprintln!("control (bright far, one-step band): means {:.4?}, zoom jump {:.4} (reference {:.4}), excess {:+.4}", pop.means, pop.zoom_jump, pop.ref_zoom_jump, excess_pop);
    assert!(excess_pop > 0.02, "the control's pop is not seen by the mean check ({excess_pop})");
    assert!(pop.zoom_jump > 1.5 * pop.ref_zoom_jump, "the control's pop is not seen by the zoom jump ({} vs {})", pop.zoom_jump, pop.ref_zoom_jump);
}
