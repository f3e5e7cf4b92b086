//! `deliot2023` on the GPU beyond the contract suite (contract.rs: finite sweeps, glints off,
//! sparkles in the highlight, forward = deferred, goldens), probe kernels over the real WGSL
//! with the noise texture bound as the renderer binds it:
//! * convergence: the average over many random footprints approaches the smooth Cook–Torrance
//!   BRDF of the base lobe (CPU reference, `glints_methods::reference`);
//! * no pop: per-pixel values are continuous across LOD, ratio and orientation lattice
//!   boundaries, and the expected value is flat along a footprint-size sweep.

use super::support::{footprint, mean_and_se, random_footprints, params_with, probe_eval, relative_l1 as jump, ProbeCase as Case};
use glints_methods::deliot2023::noise::SplitMix64;
use glints_methods::reference::{self as r, Dist};
use glints_methods::{MethodInfo, ParamValues};

fn with(set: &[(&str, f64)]) -> ParamValues {
    params_with(method(), set)
}

fn method() -> &'static MethodInfo {
    &glints_methods::deliot2023::INFO
}

/// Eval (channel 0; F0 = 1, material seed 7) per case: support::EVAL_PROBE.
fn run(params: &ParamValues, cases: &[Case]) -> Vec<f32> {
    run_on(method(), params, cases)
}

/// [`run`] for another copy of the method (a WGSL variant of the test).
fn run_on(m: &MethodInfo, params: &ParamValues, cases: &[Case]) -> Vec<f32> {
    probe_eval(m, params, cases).iter().map(|v| v[0]).collect()
}

/// Mean of the glint BRDF over `n` random footprints for (wi, wo), with its standard error.
fn footprint_mean(p: &ParamValues, wi: [f64; 3], wo: [f64; 3], alpha: [f32; 2], dist: Dist, n: usize, seed: u64, minor_range: (f32, f32)) -> (f64, f64) {
    let cases: Vec<Case> = random_footprints(n, seed, minor_range, 16.0).into_iter().map(|(uv, fp)| Case { alpha, dist, ..Case::new(wi, wo, uv, fp) }).collect();
    mean_and_se(&run(p, &cases).iter().map(|&v| f64::from(v)).collect::<Vec<_>>())
}

#[test]
fn deliot2023_converges_to_the_smooth_brdf() {
    // SPEC §5: within 2 % of the smooth BRDF of the same distribution and roughness.
    const TOL: f64 = 0.02;
    // Footprints with minor semi-axes 1e-3..3e-2 UV (a 1024..32 px wide unit square): smaller
    // ones hold so few microfacets that the heavy-tailed estimator needs far more samples.
    const N: usize = 1 << 18;
    const MINOR: (f32, f32) = (1e-3, 3e-2);
    let pi = std::f64::consts::PI;
    // (wi, wo, alpha, ndf): on the peak of the lobe, off it, anisotropic, grazing, Beckmann.
    let configs: [([f64; 3], [f64; 3], [f32; 2], Dist); 6] = [
        (r::sph(0.5, pi), r::sph(0.5, 0.0), [0.3, 0.3], Dist::Ggx),
        (r::sph(0.2, pi), r::sph(0.7, 0.3), [0.3, 0.3], Dist::Ggx),
        (r::sph(1.0, 1.0), r::sph(0.3, 2.0), [0.5, 0.5], Dist::Ggx),
        (r::sph(0.6, pi + 0.4), r::sph(0.6, 0.0), [0.15, 0.4], Dist::Ggx),
        (r::sph(1.3, pi), r::sph(1.3, 0.0), [0.3, 0.3], Dist::Ggx),
        (r::sph(0.4, pi), r::sph(0.5, 0.1), [0.3, 0.3], Dist::Beckmann),
    ];
    let mut worst: f64 = 0.0;
    let mut paper_worst: f64 = 0.0;
    for (pset, name) in [(with(&[]), "default"), (with(&[("log_microfacet_density", 20.0), ("microfacet_roughness", 0.02)]), "dense")] {
        for (k, (wi, wo, alpha, dist)) in configs.iter().enumerate() {
            let want = r::specular_cos(*dist, *wi, *wo, f64::from(alpha[0]), f64::from(alpha[1]), 1.0);
            let (got, se) = footprint_mean(&pset, *wi, *wo, *alpha, *dist, N, 11 + k as u64, MINOR);
            let err = (got - want).abs() / want;
            eprintln!("deliot2023 convergence [{name}] config {k}: mean {got:.5} smooth {want:.5} rel. error {:.3} % (std. error {:.3} %)", 100.0 * err, 100.0 * se / want);
            assert!(err < TOL, "[{name}] config {k}: footprint mean {got} vs smooth {want}: {:.2} % > {} %", 100.0 * err, 100.0 * TOL);
            worst = worst.max(err);
        }
    }
    // The paper's count approximation (unbiased_count off) is biased in this regime; the test
    // sees it, so it can fail.
    let paper = with(&[("unbiased_count", 0.0)]);
    for (k, (wi, wo, alpha, dist)) in configs.iter().enumerate().take(2) {
        let want = r::specular_cos(*dist, *wi, *wo, f64::from(alpha[0]), f64::from(alpha[1]), 1.0);
        let (got, _) = footprint_mean(&paper, *wi, *wo, *alpha, *dist, N, 11 + k as u64, MINOR);
        let err = (got - want) / want;
        eprintln!("deliot2023 convergence [paper count approximation] config {k}: mean {got:.5} smooth {want:.5} rel. error {:+.2} %", 100.0 * err);
        paper_worst = paper_worst.max(err.abs());
    }
    eprintln!("deliot2023 convergence: worst rel. error {:.3} % (tolerance {} %); paper approximation {:.2} %", 100.0 * worst, 100.0 * TOL, 100.0 * paper_worst);
    assert!(paper_worst > TOL, "the paper's approximation should be measurably biased here ({paper_worst})");
}


#[test]
fn deliot2023_no_pop_across_lattice_boundaries() {
    let p = method().defaults();
    let pi = std::f64::consts::PI;
    let (wi, wo) = (r::sph(0.45, pi), r::sph(0.5, 0.05));
    let mut rng = SplitMix64::new(5);
    let uvs: Vec<[f32; 2]> = (0..8192).map(|_| [(rng.next_f64() * 16.0) as f32, (rng.next_f64() * 16.0) as f32]).collect();
    let eval = |minor: f32, ratio: f32, theta: f32| -> Vec<f32> {
        let (dx, dy) = footprint(minor, ratio, theta);
        let cases: Vec<Case> = uvs.iter().map(|&uv| Case::new(wi, wo, uv, (dx, dy))).collect();
        run(&p, &cases)
    };
    let sss = 1.5f32;
    let eps = 1e-4f32;
    let deg = std::f32::consts::PI / 180.0;
    // (what, footprint just below, footprint just above); each pair straddles one boundary.
    let lod_b = 2f32.powi(-8) / sss; // minor * sss = 2^-8 exactly
    let pairs: Vec<(&str, (f32, f32, f32), (f32, f32, f32))> = vec![
        ("LOD level", (lod_b * (1.0 - eps), 1.3, 0.3), (lod_b * (1.0 + eps), 1.3, 0.3)),
        ("LOD level, anisotropic", (lod_b * (1.0 - eps), 5.0, 1.0), (lod_b * (1.0 + eps), 5.0, 1.0)),
        ("ratio 2", (3e-3, 2.0 * (1.0 - eps), 0.5), (3e-3, 2.0 * (1.0 + eps), 0.5)),
        ("ratio 4", (3e-3, 4.0 * (1.0 - eps), 2.0), (3e-3, 4.0 * (1.0 + eps), 2.0)),
        ("angle 22.5 deg at ratio 2.5", (3e-3, 2.5, 22.5 * deg * (1.0 - eps)), (3e-3, 2.5, 22.5 * deg * (1.0 + eps))),
        ("angle 45 deg at ratio 1.5", (3e-3, 1.5, 45.0 * deg * (1.0 - eps)), (3e-3, 1.5, 45.0 * deg * (1.0 + eps))),
        ("angle wrap 180/0 deg at ratio 3", (3e-3, 3.0, std::f32::consts::PI - 1e-4), (3e-3, 3.0, 1e-4)),
        ("angle wrap 180/0 deg at ratio 1.5", (3e-3, 1.5, std::f32::consts::PI - 1e-4), (3e-3, 1.5, 1e-4)),
        // Faces that only a consistent tetrahedral split keeps continuous: the upper edge of the
        // third triangle of a cell, the wrap of the isotropic corner, and the inner face
        // between the second and third triangles (ratio 2.5: x = 1 - y/2 = 0.875).
        ("ratio 4 in the third triangle", (3e-3, 4.0 * (1.0 - eps), 130.5 * deg), (3e-3, 4.0 * (1.0 + eps), 130.5 * deg)),
        ("ratio 2 at the angle wrap", (3e-3, 2.0 * (1.0 - eps), 179.0 * deg), (3e-3, 2.0 * (1.0 + eps), 179.0 * deg)),
        ("inner face at ratio 2.5", (3e-3, 2.5, 64.6875 * deg * (1.0 - eps)), (3e-3, 2.5, 64.6875 * deg * (1.0 + eps))),
    ];
    for (what, a, b) in &pairs {
        let fa = eval(a.0, a.1, a.2);
        let fb = eval(b.0, b.1, b.2);
        let j = jump(&fa, &fb);
        let lit = fa.iter().filter(|&&v| v > 0.0).count();
        eprintln!("deliot2023 no pop: {what}: relative jump {:.4} % ({lit} of {} pixels lit)", 100.0 * j, fa.len());
        assert!(lit > fa.len() / 10, "{what}: too few lit pixels ({lit}) to judge");
        // A pop re-draws the glints: jumps of order 100 %. Continuity leaves ~eps.
        assert!(j < 0.01, "{what}: per-pixel values jump by {:.2} % across the boundary", 100.0 * j);
    }
    // Control: a real change of footprint (factor 1.5) does change the pixels — the metric sees pops.
    let j = jump(&eval(lod_b, 1.3, 0.3), &eval(lod_b * 1.5, 1.3, 0.3));
    assert!(j > 0.1, "control jump only {j}");

    // Expected value along a footprint-size sweep over several LOD levels: flat (no dip or
    // bump at the boundaries), equal to the smooth BRDF.
    let want = r::specular_cos(Dist::Ggx, wi, wo, 0.3, 0.3, 1.0);
    let mut prev: Option<f64> = None;
    let mut worst_step: f64 = 0.0;
    for step in 0..=16 {
        let minor = 2f32.powf(-8.0 + step as f32 * 0.25) / sss;
        let mut sum = 0.0;
        let mut n = 0.0;
        for theta in [0.1f32, 0.9, 1.7, 2.5] {
            let f = eval(minor, 1.7, theta);
            sum += f.iter().map(|&v| f64::from(v)).sum::<f64>();
            n += f.len() as f64;
        }
        let mean = sum / n;
        if let Some(pv) = prev {
            worst_step = worst_step.max((mean - pv).abs() / want);
        }
        assert!((mean - want).abs() / want < 0.05, "footprint {minor}: expected value {mean} vs smooth {want}");
        prev = Some(mean);
    }
    eprintln!("deliot2023 no pop: largest change of the expected value between sweep steps {:.3} % of the smooth value", 100.0 * worst_step);
    assert!(worst_step < 0.05);
}

/// [`super::support::wgsl_variant`] of this method.
fn variant(from: &str, to: &str) -> &'static MethodInfo {
    super::support::wgsl_variant(method(), from, to)
}

#[test]
fn deliot2023_closed_gate_skip_is_exact() {
    // The per-light skip of cells whose four gates are provably closed (eval, `gate_bound`)
    // must not change a single value: the method with it vs without it, over random footprints,
    // directions on and off the highlight, both count approximations, few microfacets per cell
    // (density 10: n from 1e-4 to ~20, so both gate branches) and many (density 24), the
    // smallest and large slope cell widths R.
    const SKIP: &str = "if min(min(u.x, u.y), min(u.z, u.w)) >= gate_bound * cell.x { continue; }";
    let without = variant(SKIP, "");
    // Control: the same skip made visible (it adds 1 to the glint sum), so the comparison below
    // is known to run through the skip in many of its cases.
    let marked = variant(SKIP, "if min(min(u.x, u.y), min(u.z, u.w)) >= gate_bound * cell.x { sum += 1.0; continue; }");
    let mut rng = SplitMix64::new(1616);
    let pi = std::f64::consts::PI;
    let sets = [
        with(&[]),
        with(&[("unbiased_count", 0.0)]),
        with(&[("log_microfacet_density", 10.0), ("microfacet_roughness", 0.25)]),
        with(&[("log_microfacet_density", 24.0), ("microfacet_roughness", 0.1)]),
        with(&[("density_randomization", 0.0), ("microfacet_roughness", 0.25)]),
    ];
    for (si, p) in sets.iter().enumerate() {
        let cases: Vec<Case> = random_footprints(4096, 77 + si as u64, (1e-4, 3e-2), 16.0)
            .into_iter()
            .map(|(uv, fp)| {
                // Around the mirror direction (theta_h up to ~0.5 rad) and beyond it.
                let th_o = rng.next_f64() * 1.3;
                let th_i = (th_o + (rng.next_f64() - 0.5) * 1.0).clamp(0.0, 1.5);
                let phi_i = pi + (rng.next_f64() - 0.5) * 0.8;
                let dist = if rng.next_f64() < 0.3 { Dist::Beckmann } else { Dist::Ggx };
                Case { alpha: [0.3, 0.2], dist, ..Case::new(r::sph(th_i, phi_i), r::sph(th_o, 0.0), uv, fp) }
            })
            .collect();
        let a = run(p, &cases);
        let b = run_on(without, p, &cases);
        let c = run_on(marked, p, &cases);
        let mut differ = 0usize;
        let mut skipped = 0usize;
        let mut nonzero = 0usize;
        for i in 0..cases.len() {
            let tol = 1e-6 * a[i].abs().max(b[i].abs());
            if (a[i] - b[i]).abs() > tol {
                differ += 1;
                eprintln!("set {si} case {i}: with skip {} without {} ({:?})", a[i], b[i], cases[i]);
            }
            skipped += usize::from(c[i] != a[i]);
            nonzero += usize::from(a[i] > 0.0);
        }
        eprintln!("deliot2023 closed-gate skip, set {si}: {differ} of {} values differ, skip taken in {skipped}, {nonzero} non-zero", cases.len());
        assert_eq!(differ, 0, "set {si}: the closed-gate skip changed {differ} values");
        // (Set 3, many microfacets per cell, rarely has all four gates provably closed.)
        assert!(skipped > cases.len() / 50, "set {si}: the skip was taken in only {skipped} cases: the comparison does not test it");
        assert!(nonzero > cases.len() / 10, "set {si}: only {nonzero} non-zero values: the cases miss the glints");
    }
}

/// Probe body: (eval_area glints as the case says, the LTC smooth integral) under `light`
/// (WGSL `AreaLight(...)` expression), per case.
fn area_body(light: &str) -> String {
    format!(
        "fn probe(i: u32) {{
    let s = surface(i);
    let m = material(i);
    let px = method_prepare(probe_params, s, m);
    let l = {light};
    probe_out[i] = vec4f(method_eval_area(probe_params, px, m, l, s.wo).x, area_smooth_specular(l, s.wo, m.alpha, m.ndf, vec3f(1.0)).x, 0.0, 0.0);
}}"
    )
}

/// A square rect light of half-size `half` at distance 2 along the mirror direction of wo.
fn mirror_rect(wo: [f64; 3], half: f64) -> String {
    let c = [-2.0 * wo[0], -2.0 * wo[1], 2.0 * wo[2]];
    // Edges ⟂ the direction, ex × ey toward the point.
    let d = r::normalize(c);
    let u = r::normalize([d[2], 0.0, -d[0]]);
    let v = [d[1] * u[2] - d[2] * u[1], d[2] * u[0] - d[0] * u[2], d[0] * u[1] - d[1] * u[0]];
    format!(
        "AreaLight(vec3f({:?}, {:?}, {:?}), AREA_RECT, vec3f({:?}, {:?}, {:?}), 0.0, vec3f({:?}, {:?}, {:?}), 0.0)",
        c[0] as f32, c[1] as f32, c[2] as f32, (u[0] * half) as f32, (u[1] * half) as f32, (u[2] * half) as f32, (-v[0] * half) as f32, (-v[1] * half) as f32, (-v[2] * half) as f32
    )
}

#[test]
fn deliot2023_under_area_lights_converges_to_the_ltc_smooth_lobe_and_sparkles_more_with_size() {
    // Kneiphof & Klein 2024 on deliot2023 (eval_area): glints off = the LTC smooth integral;
    // glints on, the mean over many random footprints is within 2 % of it (the LTC regime,
    // lights over one slope cell); the share of footprints that reflect (non-zero) rises with
    // the light's size.
    let p = with(&[]);
    let pi = std::f64::consts::PI;
    let wo = r::sph(0.5, 0.0);
    let mut lit_share = Vec::new();
    for half in [0.002, 0.02, 0.1, 0.4] {
        let light = mirror_rect(wo, half);
        let mut cases: Vec<Case> = random_footprints(1 << 16, 21, (1e-3, 3e-2), 16.0).into_iter().map(|(uv, fp)| Case::new(r::sph(0.5, pi), wo, uv, fp)).collect();
        let src = glints_render::probe::run_method(&super::support::gpu(), method(), &p, &super::support::probe_source(&area_body(&light)), &super::support::probe_input(&cases), cases.len() as u32, 1).unwrap();
        let vals: Vec<f64> = src.iter().map(|v| f64::from(v[0])).collect();
        let smooth = f64::from(src[0][1]);
        assert!(vals.iter().all(|v| v.is_finite() && *v >= 0.0));
        let (mean, se) = mean_and_se(&vals);
        // The share of reflecting footprints, where few microfacets are in view (tiny footprints).
        let tiny: Vec<Case> = random_footprints(1 << 14, 23, (1e-5, 1e-4), 4.0).into_iter().map(|(uv, fp)| Case::new(r::sph(0.5, pi), wo, uv, fp)).collect();
        let t = glints_render::probe::run_method(&super::support::gpu(), method(), &p, &super::support::probe_source(&area_body(&light)), &super::support::probe_input(&tiny), tiny.len() as u32, 1).unwrap();
        let share = t.iter().filter(|v| v[0] > 0.0).count() as f64 / t.len() as f64;
        eprintln!("deliot2023 area half {half}: mean {mean:.5} (se {se:.5}) LTC smooth {smooth:.5}, reflecting share {share:.4}");
        if half >= 0.1 {
            assert!((mean - smooth).abs() < 0.02 * smooth, "half {half}: footprint mean {mean} vs LTC {smooth}");
        }
        lit_share.push(share);
        // Glints off: exactly the LTC smooth integral.
        for c in cases.iter_mut().take(64) {
            c.glints = false;
        }
        let off = glints_render::probe::run_method(&super::support::gpu(), method(), &p, &super::support::probe_source(&area_body(&light)), &super::support::probe_input(&cases[..64]), 64, 1).unwrap();
        for o in &off {
            assert!((o[0] - o[1]).abs() <= 1e-6 * o[1].abs().max(1e-12), "glints off {} vs LTC {}", o[0], o[1]);
        }
    }
    for w in lit_share.windows(2) {
        assert!(w[1] > w[0], "the reflecting share does not rise with the light's size: {lit_share:?}");
    }
}

#[test]
fn deliot2023_unbiased_rescale_is_bounded_at_small_counts() {
    // Issue 19: are deliot2023's rare extreme pixels near the camera (up to ~1240x the smooth
    // peak) a blow-up of `unbiased_count`'s rescale k = N p / E[approximate count] where the
    // expected approximate count is tiny? Probe `deliot2023_counts` itself: with the gate open
    // (u = 0) and the Gaussian at its mean (g = 0) it returns (1 + clamp(mu, 0, N - 1)) k,
    // mu = max(N - 1, 0) p, so k is read back exactly. Over N = 1e-3 .. 1e6 and p = 1e-6 .. 0.25
    // (the slope cell's hit probability is at most microfacet_roughness <= 0.25), k stays in
    // [0.75, 1]: for N < 1 the gate is N p and k = 1 exactly (no rescale at all where the
    // outliers live); above, E[approximate] >= N p (the gate + Gaussian over-counts, up to +33 %)
    // so k <= 1. The rescale never amplifies a count: the extreme pixels are 1/N-sized fractions
    // of cells with few microfacets (see docs/quality.md), not the rescale.
    use glints_render::probe;
    const BODY: &str = "
fn probe(i: u32) {
    let a = probe_in[i];
    let n = a.x;
    let p = a.y;
    let x = deliot2023_counts(vec4f(0.0), vec4f(0.0), n, p, deliot2023_log1m(p), true);
    let mu = max(n - 1.0, 0.0) * p;
    probe_out[i] = vec4f(x.x / (1.0 + min(mu, max(n - 1.0, 0.0))), x.y, 0.0, 0.0);
}
";
    let mut input = Vec::new();
    for i in 0..=90 {
        for j in 0..=54 {
            let n = 10f32.powf(-3.0 + i as f32 / 10.0);
            let p = 10f32.powf(-6.0 + j as f32 / 10.0).min(0.25);
            input.push([n, p, 0.0, 0.0]);
        }
    }
    let m = method();
    let out = probe::run_method(&super::support::gpu(), m, &m.defaults(), BODY, &input, input.len() as u32, 1).unwrap();
    let (mut lo, mut hi) = ((f32::INFINITY, 0.0, 0.0), (0.0f32, 0.0, 0.0));
    for (a, o) in input.iter().zip(&out) {
        let k = o[0];
        assert!(k.is_finite(), "k not finite at N {} p {}", a[0], a[1]);
        if a[0] < 1.0 {
            assert!((k - 1.0).abs() < 1e-5, "N {} < 1: k = {k}, expected exactly 1 (no rescale)", a[0]);
        }
        if k < lo.0 { lo = (k, a[0], a[1]); }
        if k > hi.0 { hi = (k, a[0], a[1]); }
    }
    eprintln!("deliot2023 rescale k: min {:.4} (N {:.3e}, p {:.1e}), max {:.6} (N {:.3e}, p {:.1e}) over {} (N, p)", lo.0, lo.1, lo.2, hi.0, hi.1, hi.2, input.len());
    assert!(lo.0 > 0.74 && hi.0 < 1.0 + 1e-4, "rescale outside [0.74, 1]: {lo:?} {hi:?}");
}

/// Probe body: deliot2023's environment entry point (Kneiphof & Klein 2025) for fixed region
/// probabilities and levels (WGSL vec4f expressions), per case.
fn env_body(prob: &str, level: &str) -> String {
    format!(
        "fn probe(i: u32) {{
    let s = surface(i);
    let m = material(i);
    let px = method_prepare(probe_params, s, m);
    probe_out[i] = vec4f(method_eval_env(probe_params, px, m, EnvRegions({prob}, {level}), s.wo), 0.0, 0.0, 0.0);
}}"
    )
}

#[test]
fn deliot2023_env_glint_factor_has_mean_one() {
    // The environment entry point's factor G on the split sum has expectation 1 over random
    // footprints (with `unbiased_count`): a wide sky (every region wide), a sun of 2e-4 of the
    // lobe's microfacets 1e5 times brighter than the sky (the sparse, heavy-tailed case the
    // renders show 1-2 % low), and one region alone (G = 1 exactly). Glints off: exactly 1.
    let p = with(&[]);
    let pi = std::f64::consts::PI;
    let wo = r::sph(0.5, 0.0);
    let cases_of = |n: usize, seed: u64| -> Vec<Case> { random_footprints(n, seed, (1e-3, 3e-2), 16.0).into_iter().map(|(uv, fp)| Case::new(r::sph(0.5, pi), wo, uv, fp)).collect() };
    let cases = cases_of(1 << 16, 31);
    let run_env = |prob: &str, level: &str, cases: &[Case]| -> Vec<f64> {
        let src = glints_render::probe::run_method(&super::support::gpu(), method(), &p, &super::support::probe_source(&env_body(prob, level)), &super::support::probe_input(cases), cases.len() as u32, 1).unwrap();
        src.iter().map(|v| f64::from(v[0])).collect()
    };
    for (name, prob, level) in [
        ("sky", "vec4f(0.1, 0.3, 0.4, 0.2)", "vec4f(0.2, 0.5, 0.8, 1.0)"),
        ("sun", "vec4f(0.05, 0.35, 0.5998, 2e-4)", "vec4f(0.2, 0.5, 0.8, 8e4)"),
        ("mid", "vec4f(0.25, 0.25, 0.4, 0.1)", "vec4f(0.0, 1.0, 0.0, 30.0)"),
    ] {
        let v = run_env(prob, level, &cases);
        assert!(v.iter().all(|x| x.is_finite() && *x >= 0.0), "{name}: a non-finite or negative factor");
        let (mean, se) = mean_and_se(&v);
        let spread = v.iter().filter(|x| (**x - 1.0).abs() > 0.5).count();
        eprintln!("deliot2023 env factor {name}: mean {mean:.5} (se {se:.5}), {spread} of {} footprints off by more than 0.5", v.len());
        assert!((mean - 1.0).abs() < 0.02_f64.max(4.0 * se), "{name}: mean glint factor {mean} (se {se}), expected 1");
        if name == "sun" {
            assert!(spread > 100, "the sun region does not sparkle: {spread} footprints off by > 0.5");
        }
    }
    // One region: every microfacet sees the same radiance, G = 1 in every footprint.
    let one = run_env("vec4f(0.0, 1.0, 0.0, 0.0)", "vec4f(0.3, 0.6, 0.9, 1.2)", &cases[..4096]);
    assert!(one.iter().all(|x| (x - 1.0).abs() < 1e-4), "one region: factors {:?}", &one[..8]);
    // Glints off: exactly 1.
    let mut off = cases[..256].to_vec();
    off.iter_mut().for_each(|c| c.glints = false);
    assert!(run_env("vec4f(0.05, 0.35, 0.5998, 2e-4)", "vec4f(0.2, 0.5, 0.8, 8e4)", &off).iter().all(|x| *x == 1.0));
}
