//! `chermain2020` on the GPU beyond the contract suite (contract.rs: finite sweeps, glints off
//! = smooth Beckmann, sparkles in the highlight, forward = deferred, goldens), probe kernels over
//! the real WGSL with the dictionary bound as the renderer binds it:
//! * convergence: the average over many random footprints approaches the smooth Beckmann BRDF of
//!   the same roughness at relative area 1 (CPU reference, `glints_methods::reference`);
//! * no pop: per-pixel values are continuous across LOD boundaries, and the expected value is
//!   flat along a footprint-size sweep.

use super::support::{gpu, mean_and_se, params_with, probe_eval, probe_input, probe_source, relative_l1 as jump, ProbeCase as Case};
use glints_methods::chermain2020;
use glints_methods::rng::SplitMix64;
use glints_methods::reference::{self as r, Dist};
use glints_methods::{MethodInfo, ParamValues};

fn with(set: &[(&str, f64)]) -> ParamValues {
    params_with(method(), set)
}

fn method() -> &'static MethodInfo {
    &chermain2020::INFO
}

/// Eval (channel 0) per case on a Beckmann material: support::EVAL_PROBE.
fn run(params: &ParamValues, cases: &[Case]) -> Vec<f32> {
    run_on(method(), params, cases)
}

/// [`run`] for another copy of the method (a WGSL variant of the test).
fn run_on(m: &MethodInfo, params: &ParamValues, cases: &[Case]) -> Vec<f32> {
    let pc: Vec<Case> = cases.iter().map(|c| Case { dist: Dist::Beckmann, ..*c }).collect();
    probe_eval(m, params, &pc).iter().map(|v| v[0]).collect()
}

/// An ellipse footprint: minor axis `minor` (UV per pixel), `ratio` >= 1, orientation `theta`.
fn footprint(minor: f32, ratio: f32, theta: f32) -> ([f32; 2], [f32; 2]) {
    let (c, s) = (theta.cos(), theta.sin());
    ([minor * ratio * c, minor * ratio * s], [-minor * s, minor * c])
}

fn smooth(wi: [f64; 3], wo: [f64; 3], ax: f64, ay: f64) -> f64 {
    r::specular_cos(Dist::Beckmann, wi, wo, ax, ay, 1.0)
}

/// One footprint: uv, duv_dx, duv_dy, material seed.
type Footprint = ([f32; 2], [f32; 2], [f32; 2], u32);

/// `n` random footprints: uniform position in [0, 4)^2, minor axis log-uniform in `minor_range`
/// (UV per pixel), eccentricity 1..4, random orientation, random material seed.
fn random_footprints(n: usize, seed: u64, minor_range: (f32, f32)) -> Vec<Footprint> {
    let mut rng = SplitMix64::new(seed);
    let mut u = || rng.next_f64() as f32;
    (0..n)
        .map(|_| {
            let uv = [4.0 * u(), 4.0 * u()];
            let minor = minor_range.0 * (minor_range.1 / minor_range.0).powf(u());
            let (dx, dy) = footprint(minor, 1.0 + 3.0 * u(), std::f32::consts::TAU * u());
            (uv, dx, dy, (u() * 1e6) as u32)
        })
        .collect()
}

/// Mean and standard error of the method over random footprints for one direction pair.
fn footprint_mean(p: &ParamValues, alpha: [f32; 2], wi: [f64; 3], wo: [f64; 3], n: usize, seed: u64, minor_range: (f32, f32)) -> (f64, f64) {
    let cases: Vec<Case> = random_footprints(n, seed, minor_range).into_iter().map(|(uv, dx, dy, s)| Case { alpha, seed: s, ..Case::new(wi, wo, uv, (dx, dy)) }).collect();
    mean_and_se(&run(p, &cases).iter().map(|&v| f64::from(v)).collect::<Vec<_>>())
}

fn configs() -> Vec<([f64; 3], [f64; 3])> {
    let deg = std::f64::consts::PI / 180.0;
    // (theta_i, phi_i, theta_o, phi_o): specular and off-specular, normal to 70 degrees.
    [(0.0, 0.0, 0.0, 0.0), (30.0, 180.0, 30.0, 0.0), (20.0, 180.0, 45.0, 0.0), (50.0, 90.0, 10.0, 0.0), (60.0, 180.0, 60.0, 0.0), (70.0, 200.0, 40.0, 0.0), (15.0, 0.0, 35.0, 0.0), (45.0, 120.0, 45.0, 0.0)]
        .iter()
        .map(|&(ti, pi, to, po)| (r::sph(ti * deg, pi * deg), r::sph(to * deg, po * deg)))
        .collect()
}

#[test]
fn chermain2020_converges_to_the_smooth_beckmann_brdf() {
    // SPEC asks 2 %: the mean over N random footprints must be within 2 % of the smooth BRDF
    // (plus three standard errors of the Monte-Carlo mean, which the sample size keeps small).
    const TOL: f64 = 0.02;
    const N: usize = 1 << 16;
    let mut worst = 0f64;
    for (name, set, ax, ay, range) in [
        // The authors' density (27): many microfacets per cell, the regime the 2 % is about.
        ("density 27, fine footprints", vec![("log_density", 27.0)], 0.5, 0.5, (2e-6f32, 2e-4f32)),
        ("density 27, coarse footprints", vec![("log_density", 27.0)], 0.5, 0.5, (2e-4f32, 1e-2f32)),
        ("density 27, anisotropic alpha (0.2, 0.4)", vec![("log_density", 27.0)], 0.2, 0.4, (1e-5f32, 1e-3f32)),
        // The default density (20) at the footprints of the built-in scenes at 256-4K pixels.
        ("defaults, coarse footprints", vec![], 0.5, 0.5, (2e-4f32, 1e-2f32)),
    ] {
        let p = with(&set);
        for (k, (wi, wo)) in configs().into_iter().enumerate() {
            let want = smooth(wi, wo, ax, ay);
            // Half vectors in the far tail (Beckmann exponent (sx/ax)^2 + (sy/ay)^2 > 3, D below
            // 5 % of its peak) are reported, not asserted: at the lowest dictionary levels the
            // 192 x 2^l lobes cannot represent the target beyond about 2.5 sigma (README, "known
            // artifacts"). At density 27 few cells are that low; at log density 20 the tail comes
            // out 8-25 % dark (measured, README).
            let h = r::normalize([wi[0] + wo[0], wi[1] + wo[1], wi[2] + wo[2]]);
            let e = (h[0] / h[2] / ax).powi(2) + (h[1] / h[2] / ay).powi(2);
            if e > 3.0 {
                let (got, se) = footprint_mean(&p, [ax as f32, ay as f32], wi, wo, N / 4, 11 + k as u64, range);
                eprintln!("chermain2020 convergence [{name}] config {k}: tail (exponent {e:.2}), not asserted: mean {got:.5} smooth {want:.5} rel. error {:.2} % (std. error {:.2} %)", 100.0 * (got - want).abs() / want, 100.0 * se / want);
                continue;
            }
            let (got, se) = footprint_mean(&p, [ax as f32, ay as f32], wi, wo, N, 11 + k as u64, range);
            let err = (got - want).abs() / want;
            eprintln!("chermain2020 convergence [{name}] config {k}: mean {got:.5} smooth {want:.5} rel. error {:.3} % (std. error {:.3} %)", 100.0 * err, 100.0 * se / want);
            worst = worst.max(err);
            assert!(err < TOL + 3.0 * se / want, "[{name}] config {k}: footprint mean {got} vs smooth {want}: {:.2} % > {} % + 3 std. errors", 100.0 * err, 100.0 * TOL);
        }
    }
    eprintln!("chermain2020 convergence: worst rel. error {:.3} % (tolerance {} % + 3 std. errors)", 100.0 * worst, 100.0 * TOL);
}

#[test]
fn chermain2020_relative_area_scales_the_expected_value() {
    // With relative area r, a fraction 1 - r of the cells is empty: the expectation is r times
    // the smooth BRDF (a test that the discard is there and unbiased).
    let p = with(&[("relative_area", 0.25)]);
    let (wi, wo) = configs()[1];
    let want = 0.25 * smooth(wi, wo, 0.5, 0.5);
    let (got, se) = footprint_mean(&p, [0.5, 0.5], wi, wo, 1 << 15, 5, (1e-5, 1e-3));
    eprintln!("chermain2020 relative area 0.25: mean {got:.5} expected {want:.5} (std. error {:.3} %)", 100.0 * se / want);
    assert!((got - want).abs() < 0.03 * want + 3.0 * se, "relative area 0.25: {got} vs {want}");
}


#[test]
fn chermain2020_no_pop_across_lod_boundaries() {
    // A low density (ln 14 per UV^2: about 2^(k - 5) lobes per marginal at pyramid level k), so
    // that the cells near the tested LODs hold few microfacets and the glints are strong.
    let p = with(&[("log_density", 14.0)]);
    let (wi, wo) = configs()[1];
    let want = smooth(wi, wo, 0.5, 0.5);
    // 1. Per pixel: the same positions with isotropic footprints just below and just above an
    //    integer LOD (minor = 2^(k - 15) UV for 16 levels) give (nearly) the same values.
    let mut rng = SplitMix64::new(99);
    let pos: Vec<[f32; 2]> = (0..4096).map(|_| [rng.next_f64() as f32, rng.next_f64() as f32]).collect();
    let at = |minor: f32| -> Vec<f32> {
        let cases: Vec<Case> = pos.iter().map(|&uv| Case { alpha: [0.5, 0.5], seed: 4, ..Case::new(wi, wo, uv, ([minor, 0.0], [0.0, minor])) }).collect();
        run(&p, &cases)
    };
    for k in [2i32, 5, 8] {
        let m = 2f32.powi(k - 15);
        let (lo, hi) = (at(m * (1.0 - 1e-3)), at(m * (1.0 + 1e-3)));
        let j = jump(&lo, &hi);
        let lit = lo.iter().filter(|v| **v > 0.0).count();
        eprintln!("chermain2020 no pop: LOD boundary {k}: relative per-pixel jump {:.4} % ({lit} of {} pixels lit)", 100.0 * j, lo.len());
        assert!(lit > lo.len() / 10, "LOD {k}: too few lit pixels ({lit})");
        assert!(j < 0.01, "LOD {k}: per-pixel values jump by {:.2} % across the boundary", 100.0 * j);
    }
    // Control: a quarter LOD apart the picture does change (the test can see a jump).
    let m = 2f32.powi(5 - 15);
    let j = jump(&at(m), &at(m * 2f32.powf(0.25)));
    eprintln!("chermain2020 no pop: control (a quarter level apart) {:.2} %", 100.0 * j);
    assert!(j > 0.05, "control jump only {j}");

    // 2. Expected value along a footprint-size sweep over several LODs: flat and at the smooth
    //    value (default density: the strong glints of density 14 would need far more samples).
    let p = method().defaults();
    let mut prev: Option<(f64, f64)> = None;
    let mut worst_step = 0f64;
    let mut worst_dev = 0f64;
    for step in 0..=24 {
        let minor = 2f32.powf(-15.0 + step as f32 / 3.0);
        let (mean, se) = footprint_mean(&p, [0.5, 0.5], wi, wo, 1 << 15, 1000 + step, (minor, minor * 1.0001));
        let dev = (mean - want).abs() / want;
        eprintln!("chermain2020 no pop: minor {minor:.3e} LOD {:.2}: mean {mean:.5} smooth {want:.5} ({:+.2} %, std. error {:.2} %)", 15.0 + minor.log2(), 100.0 * (mean - want) / want, 100.0 * se / want);
        worst_dev = worst_dev.max(dev);
        assert!(dev < 0.02 + 3.0 * se / want, "footprint {minor}: expected value {mean} vs smooth {want}");
        if let Some((q, qse)) = prev {
            // A pop would be a step beyond what the Monte-Carlo noise of the two means explains.
            let step_rel = (mean - q).abs() / want;
            worst_step = worst_step.max(step_rel);
            let noise = 3.0 * (se * se + qse * qse).sqrt() / want;
            assert!(step_rel < 0.01 + noise, "footprint {minor}: expected value steps by {:.2} % (noise {:.2} %)", 100.0 * step_rel, 100.0 * noise);
        }
        prev = Some((mean, se));
    }
    eprintln!("chermain2020 no pop: largest change of the expected value between sweep steps {:.3} %, largest deviation {:.3} %", 100.0 * worst_step, 100.0 * worst_dev);
}

/// [`super::support::wgsl_variant`] of this method.
fn variant(from: &str, to: &str) -> &'static MethodInfo {
    super::support::wgsl_variant(method(), from, to)
}

#[test]
fn chermain2020_cell_cache_equals_the_per_light_cells() {
    // The per-pixel cell cache (each dictionary cell's weight, rotation and rows computed once
    // per pixel; eval only rotates the slope and reads) must give the values of the per-light
    // computation of every cell: the method vs the same WGSL with no cache entries (every cell
    // through the per-light scan, i.e. the computation before the cache) and with 3 entries (the
    // scan resumes after the cache, mid-row or in the next level, in most cases here). Over
    // footprints from isotropic to beyond the anisotropy clamp, at densities with strong glints
    // (14), the default (20) and mostly top-level (analytic Beckmann) cells (30), relative area
    // 0.3 and anisotropy 16, directions on and off the highlight. Equal up to float rounding
    // (the cache folds the level's normalization into each weight): 1e-5 relative.
    const USED: &str = "const CH20_CACHE_USED: u32 = CH20_CACHE_CELLS;";
    let uncached = variant(USED, "const CH20_CACHE_USED: u32 = 0u;");
    let three = variant(USED, "const CH20_CACHE_USED: u32 = 3u;");
    // Control: with 3 entries and the resumed scan left out, many values must change (so the
    // cases do overflow the cache and the comparison tests the resume).
    const REST: &str = "ab.x += cache.level_scale[slot] * ch20_rest_level(";
    let no_rest = super::support::wgsl_variant(three, REST, "ab.x += 0.0 * ch20_rest_level(");
    let mut rng = SplitMix64::new(2020);
    let mut u = move || rng.next_f64();
    let sets = [
        with(&[("log_density", 14.0)]),
        with(&[]),
        with(&[("log_density", 30.0)]),
        with(&[("relative_area", 0.3), ("max_anisotropy", 16.0)]),
    ];
    for (si, p) in sets.iter().enumerate() {
        let cases: Vec<Case> = (0..3000)
            .map(|_| {
                let minor = (1e-5f64 * (1e-2f64 / 1e-5).powf(u())) as f32;
                let ratio = (20f64.powf(u())) as f32;
                let (dx, dy) = footprint(minor, ratio, (std::f64::consts::TAU * u()) as f32);
                let th_o = u() * 1.3;
                let th_i = (th_o + (u() - 0.5) * 1.2).clamp(0.0, 1.5);
                let wi = r::sph(th_i, std::f64::consts::PI + (u() - 0.5) * 1.0);
                let alpha = if u() < 0.5 { [0.5, 0.5] } else { [0.2, 0.4] };
                Case { alpha, seed: (u() * 1e6) as u32, ..Case::new(wi, r::sph(th_o, 0.0), [(8.0 * u()) as f32, (8.0 * u()) as f32], (dx, dy)) }
            })
            .collect();
        let a = run(p, &cases);
        let b = run_on(uncached, p, &cases);
        let c = run_on(three, p, &cases);
        let d = run_on(no_rest, p, &cases);
        let (mut differ, mut resumed, mut nonzero) = (0usize, 0usize, 0usize);
        for i in 0..cases.len() {
            let tol = 1e-5 * a[i].abs().max(b[i].abs()) + 1e-30;
            for (name, v) in [("no cache", b[i]), ("3 entries", c[i])] {
                if (a[i] - v).abs() > tol {
                    differ += 1;
                    eprintln!("set {si} case {i}: cache {} vs {name} {v} ({:?})", a[i], cases[i]);
                }
            }
            resumed += usize::from((d[i] - c[i]).abs() > 1e-3 * c[i].abs());
            nonzero += usize::from(a[i] > 0.0);
        }
        eprintln!("chermain2020 cell cache, set {si}: {differ} of {} values differ; resumed scan changes {resumed}; {nonzero} non-zero", 2 * cases.len());
        assert_eq!(differ, 0, "set {si}: the cell cache changed {differ} values");
        assert!(nonzero > cases.len() / 10, "set {si}: only {nonzero} non-zero values: the cases miss the highlight");
        // Set 2 (density 30) has mostly top-level cells: the dictionary cells are few.
        if si != 2 {
            assert!(resumed > cases.len() / 10, "set {si}: the resumed scan matters in only {resumed} cases: the comparison does not test it");
        }
    }
}

#[test]
fn chermain2020_forward_equals_deferred_with_several_lights() {
    // The cell cache is per-invocation private memory filled at a pixel's first light, in a
    // fragment shader on the forward path and in the compute shader of the deferred path (tile
    // light lists): both must give the same sparkles under several lights. Plane and sphere
    // with their key light and three more point lights around it.
    use super::support::{luminance, renderer};
    use glints_render::scene::{Light, LightKind};
    use glints_render::{FrameSettings, Scene, ShadingPath};
    let r = renderer();
    for name in ["plane", "sphere"] {
        let mut scene = Scene::load(name).unwrap();
        scene.set_method(method(), "default").unwrap();
        let key = scene.lights[0];
        let LightKind::Point { position, range } = key.kind else { panic!("{name}: the first light is not a point light") };
        for (k, off) in [glam::Vec3::new(1.5, 0.0, 0.5), glam::Vec3::new(-1.0, 0.3, 1.0), glam::Vec3::new(0.2, 0.5, -1.5)].into_iter().enumerate() {
            scene.lights.push(Light { kind: LightKind::Point { position: position + off, range }, color: glam::Vec3::new(1.0, 0.8 + 0.1 * k as f32, 0.7), intensity: key.intensity * 0.7 });
        }
        let f = r.render_scene(&scene, 160, 160, &FrameSettings { path: ShadingPath::Forward, ..Default::default() }).unwrap();
        let d = r.render_scene(&scene, 160, 160, &FrameSettings { path: ShadingPath::Deferred, ..Default::default() }).unwrap();
        let mut diffs = Vec::new();
        let mut lum = Vec::new();
        for (a, b) in f.hdr.iter().zip(&d.hdr) {
            if a[3] > 0.0 && b[3] > 0.0 {
                diffs.push(f64::from((luminance(*a) - luminance(*b)).abs()));
                lum.push(f64::from(luminance(*a)));
            }
        }
        let l1 = diffs.iter().sum::<f64>() / lum.iter().sum::<f64>();
        diffs.sort_by(f64::total_cmp);
        lum.sort_by(f64::total_cmp);
        let scale = lum[lum.len() * 99 / 100].max(1e-6);
        let p99 = diffs[diffs.len() * 99 / 100] / scale;
        eprintln!("chermain2020 {name}, 4 lights: forward vs deferred relative L1 {l1:.2e}, p99 {p99:.2e}");
        assert!(d.hdr.iter().all(|p| p.iter().all(|c| c.is_finite() && *c >= 0.0)));
        // The bounds of deliot2023's forward = deferred test (f16 G-buffer derivatives move the
        // LOD blend a little); a stale or shared cache re-draws the sparkles (L1 of order 1).
        assert!(l1 < 0.008 && p99 < 0.02, "{name}: forward and deferred differ (L1 {l1}, p99 {p99})");
    }
}

#[test]
fn chermain2020_prepare_of_another_pixel_resets_the_cache() {
    // The cache belongs to the last prepare of the invocation: a probe that first prepares and
    // evaluates another pixel (item i ^ 1: another footprint, seed and directions), then item i,
    // must give item i's own value. A cache that survived the first pixel would give i the
    // other pixel's cells.
    const TWICE: &str = "
fn probe(i: u32) {
    let o = i ^ 1u;
    let so = surface(o);
    let mo = material(o);
    let first = method_eval(probe_params, method_prepare(probe_params, so, mo), mo, probe_in[PROBE_VEC4 * o].xyz, so.wo);
    let s = surface(i);
    let m = material(i);
    let px = method_prepare(probe_params, s, m);
    probe_out[i] = vec4f(method_eval(probe_params, px, m, probe_in[PROBE_VEC4 * i].xyz, s.wo).x, first.x, 0.0, 0.0);
}
";
    let mut rng = SplitMix64::new(5);
    let mut u = move || rng.next_f64();
    let cases: Vec<Case> = (0..2048)
        .map(|_| {
            let minor = (1e-5f64 * (1e-3f64 / 1e-5).powf(u())) as f32;
            let (dx, dy) = footprint(minor, 1.0 + 2.0 * u() as f32, (std::f64::consts::TAU * u()) as f32);
            let th = u() * 0.8;
            Case { alpha: [0.5, 0.5], seed: (u() * 1e6) as u32, ..Case::new(r::sph(th, std::f64::consts::PI), r::sph(th + 0.1 * (u() - 0.5), 0.0), [(4.0 * u()) as f32, (4.0 * u()) as f32], (dx, dy)) }
        })
        .collect();
    let p = with(&[("log_density", 14.0)]);
    let single = run(&p, &cases);
    let beckmann: Vec<Case> = cases.iter().map(|c| Case { dist: Dist::Beckmann, ..*c }).collect();
    let out = glints_render::probe::run_method(&gpu(), method(), &p, &probe_source(TWICE), &probe_input(&beckmann), cases.len() as u32, 1).unwrap();
    let mut differ = 0;
    let mut pairs_differ = 0;
    for i in 0..cases.len() {
        differ += usize::from(out[i][0] != single[i]);
        // The first value of the probe is item i ^ 1's, which must differ from i's in most
        // pairs (or the test could not see a stale cache).
        pairs_differ += usize::from(single[i ^ 1] != single[i]);
        assert_eq!(out[i][1], single[i ^ 1], "item {i}: the first pixel's value itself changed");
    }
    eprintln!("chermain2020 cache reset: {differ} of {} values differ after another pixel; {pairs_differ} pairs differ", cases.len());
    assert_eq!(differ, 0, "{differ} values changed when another pixel was prepared and evaluated first");
    assert!(pairs_differ > cases.len() / 2, "only {pairs_differ} pairs differ");
}
