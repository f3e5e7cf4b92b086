//! `wang2020` on the GPU beyond the contract suite, probe kernels over the real WGSL with its
//! count table bound as the renderer binds it:
//! * with an anisotropic alpha the footprint mean is the anisotropic Beckmann lobe, and the
//!   per-cell rotation is what makes it so with only 16 patterns (control: without it, biased);
//! * beyond 4^8 facets per cell the noise fades toward the smooth lobe, while at the default
//!   density the values do sparkle.

use super::support::{mean_and_se, params_with, probe_eval, random_footprints, wgsl_variant, ProbeCase as Case};
use glints_methods::reference::{self as r, Dist};
use glints_methods::{wang2020, MethodInfo, ParamValues};

fn m20() -> &'static MethodInfo {
    &wang2020::INFO
}

/// Eval (channel 0) per case on a Beckmann material.
fn run(m: &MethodInfo, p: &ParamValues, cases: &[Case]) -> Vec<f64> {
    let pc: Vec<Case> = cases.iter().map(|c| Case { dist: Dist::Beckmann, ..*c }).collect();
    probe_eval(m, p, &pc).iter().map(|v| f64::from(v[0])).collect()
}

fn configs() -> Vec<([f64; 3], [f64; 3])> {
    let deg = std::f64::consts::PI / 180.0;
    [(0.0, 0.0, 0.0, 0.0), (30.0, 180.0, 30.0, 0.0), (20.0, 180.0, 45.0, 0.0), (15.0, 0.0, 35.0, 0.0), (40.0, 90.0, 40.0, 270.0)]
        .iter()
        .map(|&(ti, pi, to, po)| (r::sph(ti * deg, pi * deg), r::sph(to * deg, po * deg)))
        .collect()
}

fn cases(n: usize, seed: u64, minor: (f32, f32), alpha: [f32; 2], wi: [f64; 3], wo: [f64; 3]) -> Vec<Case> {
    random_footprints(n, seed, minor, 4.0).into_iter().enumerate().map(|(k, (uv, d))| Case { alpha, seed: k as u32 * 7 + 1, ..Case::new(wi, wo, uv, d) }).collect()
}

#[test]
fn wang2020_converges_on_anisotropic_alpha_and_needs_its_rotation() {
    let (ax, ay) = (0.2f32, 0.35f32);
    let p = params_with(m20(), &[("log_density", 10.0)]);
    // Control: every cell's pattern unturned. The 16 patterns alone do not average to the NDF at
    // a fixed half vector (few facets per cell at this density), so the mean is biased.
    let unturned = wgsl_variant(m20(), "let theta = 2.0 * PI * u32_to_unit(hv.y);", "let theta = 0.0 * u32_to_unit(hv.y);");
    let n = 1 << 15;
    let mut worst_unturned = 0f64;
    for (k, (wi, wo)) in configs().into_iter().enumerate() {
        let cpu = r::specular_cos(Dist::Beckmann, wi, wo, f64::from(ax), f64::from(ay), 1.0);
        let cs = cases(n, 300 + k as u64, (1e-3, 3e-2), [ax, ay], wi, wo);
        let off: Vec<Case> = cs.iter().take(64).map(|c| Case { glints: false, ..*c }).collect();
        let smooth = run(m20(), &p, &off)[0];
        assert!((smooth - cpu).abs() <= 2e-3 * cpu + 1e-6, "config {k}: glints-off {smooth} vs CPU Beckmann {cpu}");
        let (mean, se) = mean_and_se(&run(m20(), &p, &cs));
        let (mu, seu) = mean_and_se(&run(unturned, &p, &cs));
        eprintln!(
            "wang2020 alpha ({ax}, {ay}) config {k}: mean {mean:.5} vs {cpu:.5} ({:+.2} %, s.e. {:.2} %); unturned {:+.2} % (s.e. {:.2} %)",
            100.0 * (mean / cpu - 1.0),
            100.0 * se / cpu,
            100.0 * (mu / cpu - 1.0),
            100.0 * seu / cpu
        );
        assert!((mean - cpu).abs() <= 0.02 * cpu + 3.0 * se, "config {k}: mean {mean} vs {cpu}");
        if (mu - cpu).abs() > 3.0 * seu {
            worst_unturned = worst_unturned.max((mu / cpu - 1.0).abs());
        }
    }
    assert!(worst_unturned > 0.03, "without the rotation the mean is within {:.2} % everywhere: the control cannot fail", 100.0 * worst_unturned);
}

#[test]
fn wang2020_sparkles_at_the_default_density_and_fades_beyond_level_8() {
    // The same footprints (minor 1-2e-3 UV) at the default density (cells of LOD ~3: 64-256
    // facets, a fraction of one in the tent around h) and at e^32 (LOD ~15: noise x 2^-7).
    let (wi, wo) = configs()[2];
    let cs = cases(4096, 5, (1e-3, 2e-3), [0.3, 0.3], wi, wo);
    let cpu = r::specular_cos(Dist::Beckmann, wi, wo, 0.3, 0.3, 1.0);
    let cv = |ld: f64| {
        let v = run(m20(), &params_with(m20(), &[("log_density", ld)]), &cs);
        let (mean, _) = mean_and_se(&v);
        let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (v.len() as f64 - 1.0)).sqrt();
        (mean, sd / mean)
    };
    let (m16, cv16) = cv(16.0);
    let (m32, cv32) = cv(32.0);
    eprintln!("wang2020: relative std over footprints {cv16:.3} at log density 16, {cv32:.2e} at 32; means {m16:.4} / {m32:.4} vs {cpu:.4}");
    assert!(cv16 > 0.5, "log density 16: values vary by only {cv16} (relative std): no glints");
    assert!(cv32 < 0.02, "log density 32: relative std {cv32}: the noise does not fade beyond level 8");
    assert!((m32 / cpu - 1.0).abs() < 0.01, "log density 32: mean {m32} vs smooth {cpu}");
}
