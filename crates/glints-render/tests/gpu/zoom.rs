//! Scale continuity probes (issue 19; SPEC §5 "zoom jump"): the statistics of a method's pixel
//! values over many random UVs, as the footprint grows continuously. `glints quality` measures
//! the zoom jump on an image region (region mean and contrast between consecutive zoom frames);
//! this isolates the same thing per method without the image: one footprint size at a time,
//! 8192 random positions (the same positions at every size), on the quality configuration's
//! material (Beckmann α 0.5, log density 16 per UV²), near the highlight.
//!
//! A physical flake surface (the quality reference) has a contrast that falls as 1/(footprint
//! width) (the flake count grows with the footprint area) and a constant mean: between sizes
//! 2^(1/12) apart the contrast changes by 5.6 %. A method whose level of detail switches or
//! blends badly shows a contrast that oscillates or steps with log2 of the footprint.

use super::support::{params_with, probe_eval, ProbeCase as Case};
use glints_methods::reference::{self as r, Dist};
use glints_methods::rng::SplitMix64;
use glints_methods::MethodInfo;

/// Footprint sizes: minor widths 2^(-10 + k/12), k = 0..=STEPS (4 octaves), ratio 1.3 (a plane
/// seen at 40°, as in the zoom view).
pub const STEPS: usize = 48;

/// (minor width, mean, contrast, largest value over the mean) of eval over `n` random UVs per
/// footprint size.
pub fn sweep(m: &MethodInfo, set: &[(&str, f64)], n: usize) -> Vec<(f64, f64, f64, f64)> {
    let p = params_with(m, set);
    let mut rng = SplitMix64::new(19);
    let uvs: Vec<[f32; 2]> = (0..n).map(|_| [(rng.next_f64() * 16.0) as f32, (rng.next_f64() * 16.0) as f32]).collect();
    let (wi, wo) = (r::sph(0.75, std::f64::consts::PI + 0.1), r::sph(0.7, 0.0));
    let mut cases = Vec::with_capacity(n * (STEPS + 1));
    for k in 0..=STEPS {
        let minor = 2f32.powf(-10.0 + k as f32 / 12.0);
        let (dx, dy) = super::support::footprint(minor, 1.3, 0.0);
        for &uv in &uvs {
            let c = Case::new(wi, wo, uv, (dx, dy));
            cases.push(Case { dist: Dist::Beckmann, alpha: [0.5, 0.5], pos: [uv[0] * 2.0, uv[1] * 2.0, 0.0], dpx: [dx[0] * 2.0, dx[1] * 2.0, 0.0], dpy: [dy[0] * 2.0, dy[1] * 2.0, 0.0], ..c });
        }
    }
    // In runs of at most 2^18 items (the adapter's storage binding limit).
    let out: Vec<[f32; 3]> = cases.chunks(1 << 18).flat_map(|c| probe_eval(m, &p, c)).collect();
    (0..=STEPS)
        .map(|k| {
            let v: Vec<f64> = out[k * n..(k + 1) * n].iter().map(|x| f64::from(x[0])).collect();
            let mean = v.iter().sum::<f64>() / n as f64;
            let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n as f64;
            let peak = v.iter().cloned().fold(0.0, f64::max);
            (2f64.powf(-10.0 + k as f64 / 12.0), mean, if mean > 0.0 { var.sqrt() / mean } else { 0.0 }, if mean > 0.0 { peak / mean } else { 0.0 })
        })
        .collect()
}

/// Largest relative change of the mean or the contrast between consecutive sizes.
pub fn largest_step(s: &[(f64, f64, f64, f64)]) -> (f64, usize) {
    let mut best = (0.0, 0);
    for t in 1..s.len() {
        let j = ((s[t].1 / s[t - 1].1 - 1.0).abs()).max((s[t].2 / s[t - 1].2 - 1.0).abs());
        if j > best.0 {
            best = (j, t);
        }
    }
    best
}

fn print(id: &str, s: &[(f64, f64, f64, f64)]) {
    for (t, x) in s.iter().enumerate() {
        let j = if t > 0 { ((x.1 / s[t - 1].1 - 1.0).abs()).max((x.2 / s[t - 1].2 - 1.0).abs()) } else { 0.0 };
        eprintln!("{id}: log2 minor {:+.3}  mean {:.4}  contrast {:.4}  contrast*w/w0 {:.4}  peak/mean {:8.1}  step {:.3}", x.0.log2(), x.1, x.2, x.2 * x.0 / s[0].0, x.3, j);
    }
}

const E16: f64 = 8886110.520507872; // e^16: the quality configuration's density per UV²

/// max/min of contrast x footprint width over the sweep: 1 for a contrast exactly 1/w (a flake
/// surface), larger where the contrast stalls, dips or steps with the level of detail.
pub fn contrast_w_spread(s: &[(f64, f64, f64, f64)]) -> f64 {
    let cw: Vec<f64> = s.iter().map(|x| x.2 * x.0).collect();
    cw.iter().cloned().fold(0.0, f64::max) / cw.iter().cloned().fold(f64::INFINITY, f64::min)
}

/// The 1/w law's change between consecutive sizes: 1 - 2^(-1/12).
const PHYSICAL_STEP: f64 = 0.0561;

#[test]
fn zirr2016_level_blend_keeps_the_contrast_near_one_over_the_footprint() {
    // Issue 19 asked whether zirr2016's zoom jump (4.2x the reference's on the GPU at 512²)
    // comes from its level of detail: two levels of the 2^k grid blended linearly, each a
    // fraction of its own cell's count (two nearly independent estimates averaged, so the
    // variance dips between levels). Measured here (lavapipe): the dip exists but is small
    // (contrast x footprint within a factor 1.225 over 4 octaves, largest per-step change 0.082,
    // 1.5x the 1/w law's; asserted with margin for other adapters: 1.3 and 1.8x), so
    // the level blend is not what makes a 4x jump; without the blend (control: the fine level
    // alone) the contrast halves at every level boundary. Count multiplier off (variation 0),
    // so its heavy tail does not hide the level structure.
    use super::support::wgsl_variant;
    let z = glints_methods::method("zirr2016").unwrap();
    let set = [("density", E16), ("variation", 0.0)];
    let s = sweep(z, &set, 32768);
    let ctl = sweep(wgsl_variant(z, "let lt = lod - l0;", "let lt = 0.0;"), &set, 32768);
    print("zirr2016", &s);
    let (sp, st) = (contrast_w_spread(&s), largest_step(&s));
    let (cp, ct) = (contrast_w_spread(&ctl), largest_step(&ctl));
    eprintln!("zirr2016: contrast x w spread {sp:.3}, largest step {:.3} (1/w law {PHYSICAL_STEP}); no blend (control): spread {cp:.3}, largest step {:.3}", st.0, ct.0);
    assert!(ct.0 > 0.3, "control: no pop at the level boundaries without the blend ({:.3})", ct.0);
    assert!(sp < 1.3, "contrast x footprint spread {sp:.3} over 4 octaves (1 = exactly 1/w)");
    assert!(st.0 < 1.8 * PHYSICAL_STEP, "largest step {:.3} at size {} (1/w law {PHYSICAL_STEP})", st.0, st.1);
}

#[test]
fn deliot2023_zoom_jumps_come_from_the_density_randomization() {
    // Issue 19 (deliot2023 zoom jump 2.2x the reference's at 512² on the GPU, 5.9x at 128² on
    // lavapipe, where one zoom frame's region contrast jumps 0.56 -> 0.86 -> 0.34): the cause is
    // isolated by switching the per-cell log-normal density off at the same mean density. With
    // it (sigma 2, the default), a cell from the low tail (G ~ -3: e^-6 of the median density)
    // holds N ~ 1 microfacet where the median cell holds hundreds, and one hit shows 1/(N p) of
    // the mean (the binomial law is right for such a cell: P(hit) = N p, value 1/N); every LOD
    // level and grid of the tetrahedral blend re-draws the cells' densities, so these rare
    // single-pixel spikes appear and vanish along a zoom and dominate the contrast estimate.
    // Without it the statistics follow the footprint like a flake surface.
    let d = glints_methods::method("deliot2023").unwrap();
    let mean_log = glints_methods::deliot2023::effective_mean_density(16.0, 2.0).ln();
    let s2 = sweep(d, &[("log_microfacet_density", 16.0)], 16384);
    let s0 = sweep(d, &[("log_microfacet_density", mean_log), ("density_randomization", 0.0)], 16384);
    print("deliot2023 sigma 2", &s2);
    print("deliot2023 sigma 0", &s0);
    let (j2, j0) = (largest_step(&s2), largest_step(&s0));
    let peak = |s: &[(f64, f64, f64, f64)]| s.iter().map(|x| x.3).fold(0.0, f64::max);
    let (p2, p0) = (peak(&s2), peak(&s0));
    eprintln!("deliot2023: largest step sigma 2 {:.3} at {}, sigma 0 (same mean density e^{mean_log:.2}) {:.3} at {}; 1/w law {PHYSICAL_STEP}; largest value / mean: sigma 2 {p2:.0}, sigma 0 {p0:.0}", j2.0, j2.1, j0.0, j0.1);
    assert!(j0.0 < 2.0 * PHYSICAL_STEP, "without randomization the largest step is {:.3}", j0.0);
    assert!(j2.0 > 1.5 * j0.0 && p2 > 3.0 * p0, "randomization no longer the cause: steps {:.3} vs {:.3}, peaks {p2:.0} vs {p0:.0}", j2.0, j0.0);
}
