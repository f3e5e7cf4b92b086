//! `zirr2016` on the GPU beyond the contract suite (contract.rs: finite sweeps, glints off =
//! smooth Beckmann, goldens, forward = deferred), probe kernels over the real WGSL and renders:
//! * the footprint-averaged result converges to the smooth Beckmann BRDF (the binomial counts
//!   have the right expectation);
//! * no grid artifacts: on a plane seen at an angle and up close, the glint mask's spectrum has
//!   no periodic peak and the glints stay round; both checks fail on deliberately broken
//!   variants of the same WGSL (the authors' sin hash; an isotropic LOD); the same head-on, with
//!   the threshold from random glint masks (controls: a periodic hash; cells stretched along u);
//! * the per-cell count sampler has the binomial's mean and variance on both sides of the
//!   switch to the Gaussian (controls: Poisson variance in either branch);
//! * correlated levels: a lit cell's parent is lit (and not with independent levels);
//! * no pop: per-pixel values are continuous across every discrete choice of the footprint;
//! * determinism, seed decorrelation, every light type on both shading paths.

use super::support::{gpu, luminance, mean_and_se, params_with, probe_eval, renderer, ProbeCase as Case};
use glints_methods::reference::{self as r, Dist};
use glints_methods::rng::SplitMix64;
use glints_methods::{MethodInfo, ParamValues};
use glints_render::{probe, FrameSettings, Scene, ShadingPath};

fn method() -> &'static MethodInfo {
    glints_methods::method("zirr2016").expect("zirr2016 registered")
}

fn with(set: &[(&str, f64)]) -> ParamValues {
    params_with(method(), set)
}


/// A shading point on a Beckmann material (support::ProbeCase), glints on.
fn case(wi: [f64; 3], wo: [f64; 3], uv: [f32; 2], alpha: [f32; 2], (dx, dy): ([f32; 2], [f32; 2]), seed: u32) -> Case {
    Case { dist: Dist::Beckmann, alpha, seed, ..Case::new(wi, wo, uv, (dx, dy)) }
}

/// Eval (channel 0) per case: support::EVAL_PROBE.
fn run_on(m: &MethodInfo, params: &ParamValues, cases: &[Case]) -> Vec<f32> {
    probe_eval(m, params, cases).iter().map(|v| v[0]).collect()
}

fn run(params: &ParamValues, cases: &[Case]) -> Vec<f32> {
    run_on(method(), params, cases)
}

/// A copy of the method whose WGSL has `from` replaced by `to` (a deliberately broken variant
/// for the artifact tests). Panics if `from` is not in the WGSL, so the test cannot silently
/// compare the method with itself after an edit.
fn variant(from: &str, to: &str) -> &'static MethodInfo {
    let m = method();
    assert!(m.wgsl.contains(from), "variant: `{from}` not found in zirr2016.wgsl");
    let src: &'static str = Box::leak(m.wgsl.replacen(from, to, 1).into_boxed_str());
    Box::leak(Box::new(MethodInfo { wgsl: src, ..*m }))
}

/// A footprint with minor width `minor`, ratio `ratio`, major axis at `theta` from +u.
fn footprint(minor: f32, ratio: f32, theta: f32) -> ([f32; 2], [f32; 2]) {
    let (s, c) = theta.sin_cos();
    ([c * minor * ratio, s * minor * ratio], [-s * minor, c * minor])
}

#[test]
fn zirr2016_converges_to_the_smooth_beckmann_brdf() {
    // E[D_glint] = D_l(0) E[k / N] = D_l(0) p = D_g(h): the mean over many random footprints is
    // the smooth Beckmann BRDF. Search cone 0 (its flattening is phenomenological and adds
    // energy by design), no variation, no dynamic-range cap. Catches a biased binomial sampler,
    // a wrong p or a wrong D_l(0); the control below shows it sees a sampler that rounds the
    // trial count up without rescaling p. Density 1e6: 0.25..100 microdetails per cell, the
    // sparse regime where that matters. Measured (lavapipe, 2026-12-14): errors <= 0.5 % with
    // standard errors 0.6-0.9 %; the control +4.2 %.
    let p = with(&[("search_cone", 0.0), ("variation", 0.0), ("dynamic_range", 1e6), ("density", 1e6)]);
    let pi = std::f64::consts::PI;
    let mut rng = SplitMix64::new(17);
    let configs: [([f64; 3], [f64; 3], [f32; 2]); 4] = [
        (r::sph(0.5, pi), r::sph(0.5, 0.0), [0.3, 0.3]),
        (r::sph(0.2, pi), r::sph(0.5, 0.3), [0.3, 0.3]),
        (r::sph(0.9, 1.0), r::sph(0.3, 2.0), [0.5, 0.5]),
        (r::sph(0.6, pi + 0.4), r::sph(0.6, 0.0), [0.15, 0.4]),
    ];
    const N: usize = 1 << 17;
    let rounded = variant("let pt = min(p * n / nt, 1.0);", "let pt = p;");
    for (k, (wi, wo, alpha)) in configs.iter().enumerate() {
        let cases: Vec<Case> = (0..N)
            .map(|_| {
                let uv = [(rng.next_f64() * 64.0) as f32, (rng.next_f64() * 64.0) as f32];
                // Minor width 1e-3..1e-2 UV, ratio 1..4, any orientation.
                let minor = (1e-3f64 * 10f64.powf(rng.next_f64())) as f32;
                let ratio = (4f64.powf(rng.next_f64())) as f32;
                let (dx, dy) = footprint(minor, ratio, (rng.next_f64() * pi) as f32);
                case(*wi, *wo, uv, *alpha, (dx, dy), 5)
            })
            .collect();
        let (mean, se) = mean_and_se(&run(&p, &cases).iter().map(|&v| f64::from(v)).collect::<Vec<_>>());
        let want = r::specular_cos(Dist::Beckmann, *wi, *wo, f64::from(alpha[0]), f64::from(alpha[1]), 1.0);
        let err = (mean - want).abs() / want;
        eprintln!("zirr2016 convergence config {k}: mean {mean:.5} smooth {want:.5} rel. error {:.2} % (std. error {:.2} %)", 100.0 * err, 100.0 * se / want);
        assert!(err < 0.03, "config {k}: footprint mean {mean} vs smooth {want}");
        if k == 0 {
            let biased = run_on(rounded, &p, &cases).iter().map(|&v| f64::from(v)).sum::<f64>() / N as f64;
            eprintln!("zirr2016 convergence config 0, ceil(N) trials without rescaling p: rel. error {:+.2} %", 100.0 * (biased - want) / want);
            assert!((biased - want).abs() / want > 0.03, "control: a biased sampler went unnoticed ({biased} vs {want})");
        }
    }
}

// ---------------------------------------------------------------------------------------
// The per-cell count sampler on its own. `zirr2016_binomial(u, n, p)` draws the count of one
// (surface cell, half-vector cell) from its uniform u [paper: counting process]: the exact
// inverse CDF for N p <= 5, a Gaussian with the binomial's mean and variance past it (the
// dynamic-range cap is applied after it, in eval). Input per item: [u, N, p, 0].
const BINOMIAL_BODY: &str = "
fn probe(i: u32) {
    let a = probe_in[i];
    probe_out[i] = vec4f(zirr2016_binomial(a.x, a.y, a.z), 0.0, 0.0, 0.0);
}
";

/// (N, p) pairs on both sides of the switch at N p = 5. The exact branch blends the inverse
/// CDFs at the two powers of 0.9 around p (so the count moves continuously with p); at a
/// power of 0.9 it is the plain binomial, so those branches' p are powers of 0.9. High-p
/// pairs are where the binomial variance N p (1 - p) and the Poisson variance N p differ.
const BINOMIAL_CASES: [(f32, f32); 9] = [
    (1000.0, 5.0683e-4), // 0.9^72: N p = 0.51, Poisson-like
    (1.0, 0.478297),     // 0.9^7: N p = 0.48, a Bernoulli (variance 0.25, Poisson 0.48)
    (100.0, 0.0309023),  // 0.9^33: N p = 3.1
    (4.0, 0.729),        // 0.9^3: N p = 2.9, variance 0.79 (Poisson 2.9)
    (6.0, 0.81),         // 0.9^2: N p = 4.86, just below the switch, variance 0.92
    (1000.0, 0.0051),    // N p = 5.1: just past the switch, Gaussian
    (40.0, 0.5),         // N p = 20, variance 10 (Poisson 20)
    (10000.0, 0.002),    // N p = 20, p small
    (1000.0, 0.5),       // N p = 500, variance 250
];

/// Sample mean and variance of the sampler of `m` at each of `BINOMIAL_CASES`, `n` uniforms each.
fn binomial_moments(m: &MethodInfo, n: usize) -> Vec<(f64, f64)> {
    let mut rng = SplitMix64::new(23);
    let input: Vec<[f32; 4]> = BINOMIAL_CASES
        .iter()
        .flat_map(|&(nn, p)| (0..n).map(|_| [rng.next_f64() as f32, nn, p, 0.0]).collect::<Vec<_>>())
        .collect();
    let out = probe::run_method(&gpu(), m, &method().defaults(), BINOMIAL_BODY, &input, input.len() as u32, 1).unwrap();
    out.chunks(n)
        .map(|c| {
            let mean = c.iter().map(|v| f64::from(v[0])).sum::<f64>() / n as f64;
            let var = c.iter().map(|v| (f64::from(v[0]) - mean).powi(2)).sum::<f64>() / (n as f64 - 1.0);
            (mean, var)
        })
        .collect()
}

/// Mean and variance of clamp(Y, 0, hi), Y ~ Normal(mu, sd^2) (trapezoid rule over +-8 sd).
fn clamped_normal(mu: f64, sd: f64, hi: f64) -> (f64, f64) {
    let (steps, dz) = (16_000, 16.0 / 16_000.0);
    let (mut m1, mut m2) = (0.0, 0.0);
    for i in 0..=steps {
        let z = -8.0 + f64::from(i) * dz;
        let w = (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt() * dz * if i == 0 || i == steps { 0.5 } else { 1.0 };
        let x = (mu + sd * z).clamp(0.0, hi);
        m1 += w * x;
        m2 += w * x * x;
    }
    (m1, m2 - m1 * m1)
}

/// Largest deviation of the sample mean and variance from the binomial's N p and N p (1 - p)
/// over the cases, in units of its tolerance (printed per case with `label`). Tolerance: 5
/// standard errors, of the mean sqrt(V / n) and of the variance sqrt((mu4 - V^2) / n),
/// mu4 = V (1 + 3 (N - 2) p q) the binomial's fourth central moment; in the Gaussian branch plus
/// the approximation's own, known error: the clamp at 0 (and N) of the Gaussian, computed in
/// closed form (only just past the switch is it visible: N p = 5.1 has 1.2 % of the Gaussian
/// below 0, so the variance is ~2 % low). Returns (worst deviation / tolerance, worst in se).
fn binomial_z(label: &str, moments: &[(f64, f64)], n: usize) -> (f64, f64) {
    let (mut worst, mut worst_se) = (0.0f64, 0.0f64);
    for (&(nn, p), &(mean, var)) in BINOMIAL_CASES.iter().zip(moments) {
        let (nn, p) = (f64::from(nn), f64::from(p));
        let (mu, v) = (nn * p, nn * p * (1.0 - p));
        let mu4 = v * (1.0 + 3.0 * (nn - 2.0) * p * (1.0 - p));
        let (se_m, se_v) = ((v / n as f64).sqrt(), ((mu4 - v * v).max(1e-12) / n as f64).sqrt());
        // 5.0: ZIRR2016_GAUSS_MEAN, the switch to the Gaussian.
        let (bm, bv) = if mu > 5.0 {
            let (cm, cv) = clamped_normal(mu, v.sqrt(), nn);
            ((cm - mu).abs(), (cv - v).abs())
        } else {
            (0.0, 0.0)
        };
        let (zm, zv) = ((mean - mu).abs() / se_m, (var - v).abs() / se_v);
        eprintln!("zirr2016 binomial {label} N {nn} p {p:.5}: mean {mean:.4} (N p {mu:.4}, {zm:.1} se, clamp bias {bm:.4}) variance {var:.4} (N p q {v:.4}, {zv:.1} se, clamp bias {bv:.4})");
        worst = worst.max((mean - mu).abs() / (5.0 * se_m + bm)).max((var - v).abs() / (5.0 * se_v + bv));
        worst_se = worst_se.max(zm).max(zv);
    }
    (worst, worst_se)
}

#[test]
fn zirr2016_binomial_sampler_matches_the_binomial_law() {
    // 2^17 uniforms per pair: the tolerance is 5 standard errors of the mean and of the
    // variance (a correct sampler exceeds it with probability ~1e-6 per moment; the uniforms are
    // seeded, so the result is reproducible). Catches a wrong mean or variance in either branch
    // (a Poisson law, a wrong Gaussian scale, a lost 1 - p) and the clamp biting inside the range.
    const N: usize = 1 << 17;
    let z = binomial_z("ours", &binomial_moments(method(), N), N);
    // Control 1: the Gaussian branch with the Poisson variance N p (no 1 - p).
    let gauss = variant("let sd = sqrt(mean * (1.0 - p));", "let sd = sqrt(mean);");
    let z_gauss = binomial_z("Poisson-variance Gaussian", &binomial_moments(gauss, N), N);
    // Control 2: the exact branch drawing a Poisson law of the same mean (capped at N).
    let pois = variant_all(&[
        ("var pk = vec2f(exp(n * zirr2016_log1m(min(p.x, 0.999999))), exp(n * zirr2016_log1m(p.y)));", "var pk = exp(-n * p);"),
        ("pk = select(pk, pk * (fac * r), live);", "pk = select(pk, pk * (n * p / (f32(i) + 1.0)), live);"),
    ]);
    let z_pois = binomial_z("Poisson exact branch", &binomial_moments(pois, N), N);
    eprintln!("zirr2016 binomial: worst deviation / tolerance: ours {:.2} ({:.1} se), Poisson-variance Gaussian {:.1} ({:.1} se), Poisson exact branch {:.1} ({:.1} se)", z.0, z.1, z_gauss.0, z_gauss.1, z_pois.0, z_pois.1);
    // Measured (lavapipe, 2026-12-14): ours 0.53 x the tolerance (worst: N p = 5.1, variance
    // 5.4 se low, the clamp at 0 predicted); Poisson-variance Gaussian 51.9 x (260 se);
    // Poisson exact branch 80.9 x (405 se).
    assert!(z.0 < 1.0, "the count sampler's mean or variance is off the binomial law ({:.2} x the tolerance)", z.0);
    assert!(z_gauss.0 > 1.0, "control: a Gaussian with the Poisson variance went unnoticed ({:.2} x the tolerance)", z_gauss.0);
    assert!(z_pois.0 > 1.0, "control: a Poisson exact branch went unnoticed ({:.2} x the tolerance)", z_pois.0);
}

// ---------------------------------------------------------------------------------------
// Grid artifacts. A plane seen at an angle and up close under a distant light and an
// orthographic view: every pixel has the same footprint (minor width S, ratio R, major axis
// along v) and the same (wi, wo), and pixel (x, y) sits at uv0 + x duv_dx + y duv_dy. The UV
// grid is then affine in the image, so any periodic repetition of glints in UV is a sharp
// peak of the image spectrum, and glint shapes can be measured in pixels.

const IMG: usize = 128;
const S: f32 = 1.3e-4; // UV per pixel across (close-up: cells of 2^-13 .. 2^-12 UV)
const R: f32 = 4.0; // footprint ratio: a plane at acos(1/4) = 75.5 degrees from the normal

fn probe_image(m: &MethodInfo, p: &ParamValues, seed: u32, lod_ratio: f32) -> Vec<f32> {
    let pi = std::f64::consts::PI;
    let (dx, dy) = ([S, 0.0], [0.0, S * lod_ratio]);
    let cases: Vec<Case> = (0..IMG * IMG)
        .map(|i| {
            let (x, y) = ((i % IMG) as f32, (i / IMG) as f32);
            let uv = [0.37 + x * dx[0] + y * dy[0], 0.61 + x * dx[1] + y * dy[1]];
            case(r::sph(0.45, pi), r::sph(0.5, 0.05), uv, [0.3, 0.3], (dx, dy), seed)
        })
        .collect();
    run_on(m, p, &cases)
}

/// Glint mask: pixels above 3 times the image mean (the smooth level is ~1x the mean).
fn mask(img: &[f32]) -> Vec<bool> {
    let mean = img.iter().map(|&v| f64::from(v)).sum::<f64>() / img.len() as f64;
    img.iter().map(|&v| f64::from(v) > 3.0 * mean).collect()
}

/// Largest periodogram bin of the (mean-free) mask divided by the mean of the 9x9 bins around
/// it (the local spectral level). For a mask without periodic structure P(f) / S(f) is
/// exponentially distributed: its maximum over 16 000 bins is ~ln(16 000) = 10. A pattern that
/// repeats in UV concentrates power in a few bins: ratios in the hundreds.
fn spectral_peak(m: &[bool]) -> (f64, (usize, usize)) {
    let n = IMG;
    let mean = m.iter().filter(|&&b| b).count() as f64 / m.len() as f64;
    let tw: Vec<(f64, f64)> = (0..n).map(|k| (2.0 * std::f64::consts::PI * k as f64 / n as f64).sin_cos()).collect();
    // Separable DFT: rows, then columns.
    let mut re = vec![0.0f64; n * n];
    let mut im = vec![0.0f64; n * n];
    for y in 0..n {
        for f in 0..n {
            let (mut a, mut b) = (0.0, 0.0);
            for x in 0..n {
                let v = f64::from(u8::from(m[y * n + x])) - mean;
                let (s, c) = tw[(f * x) % n];
                a += v * c;
                b -= v * s;
            }
            re[y * n + f] = a;
            im[y * n + f] = b;
        }
    }
    let mut pw = vec![0.0f64; n * n];
    for fx in 0..n {
        for fy in 0..n {
            let (mut a, mut b) = (0.0, 0.0);
            for y in 0..n {
                let (s, c) = tw[(fy * y) % n];
                let (xr, xi) = (re[y * n + fx], im[y * n + fx]);
                a += xr * c + xi * s;
                b += xi * c - xr * s;
            }
            pw[fy * n + fx] = a * a + b * b;
        }
    }
    let mut best = (0.0, (0, 0));
    for fy in 0..n {
        for fx in 0..n {
            // Skip the lowest frequencies (|f| <= 2 bins): the mask's mean-level drift.
            let d = |f: usize| f.min(n - f);
            if d(fx) <= 2 && d(fy) <= 2 {
                continue;
            }
            let mut sum = 0.0;
            for oy in -4i64..=4 {
                for ox in -4i64..=4 {
                    if ox != 0 || oy != 0 {
                        let (qx, qy) = ((fx as i64 + ox).rem_euclid(n as i64) as usize, (fy as i64 + oy).rem_euclid(n as i64) as usize);
                        sum += pw[qy * n + qx];
                    }
                }
            }
            let ratio = pw[fy * n + fx] / (sum / 80.0).max(1e-30);
            if ratio > best.0 {
                best = (ratio, (fx, fy));
            }
        }
    }
    best
}

/// Aspect ratios of the glints: 4-connected components of the mask, sqrt of the ratio of the
/// eigenvalues of their pixel covariance (each pixel a unit square: + 1/12 per axis).
fn aspects(m: &[bool], w: usize, h: usize) -> Vec<f64> {
    let mut seen = vec![false; m.len()];
    let mut out = Vec::new();
    for start in 0..m.len() {
        if !m[start] || seen[start] {
            continue;
        }
        let mut stack = vec![start];
        seen[start] = true;
        let mut pts = Vec::new();
        while let Some(i) = stack.pop() {
            let (x, y) = (i % w, i / w);
            pts.push((x as f64, y as f64));
            let mut push = |j: usize| {
                if m[j] && !seen[j] {
                    seen[j] = true;
                    stack.push(j);
                }
            };
            if x > 0 { push(i - 1); }
            if x + 1 < w { push(i + 1); }
            if y > 0 { push(i - w); }
            if y + 1 < h { push(i + w); }
        }
        let n = pts.len() as f64;
        let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
        let sxx = pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>() / n + 1.0 / 12.0;
        let syy = pts.iter().map(|p| (p.1 - my).powi(2)).sum::<f64>() / n + 1.0 / 12.0;
        let sxy = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / n;
        let t = 0.5 * (sxx + syy);
        let dd = (0.25 * (sxx - syy).powi(2) + sxy * sxy).sqrt();
        out.push(((t + dd) / (t - dd)).sqrt());
    }
    out
}

/// Writes a probe image to `dir/name` (sqrt tone map, white at 8 times the mean), for looking
/// at with `ZIRR2016_DUMP=<dir>`.
fn save_probe_image(dir: &std::ffi::OsStr, name: &str, v: &[f32]) {
    let mean = v.iter().sum::<f32>() / v.len() as f32;
    let px: Vec<u8> = v.iter().map(|&x| ((x / (8.0 * mean)).min(1.0).sqrt() * 255.0) as u8).collect();
    image::GrayImage::from_raw(IMG as u32, IMG as u32, px).unwrap().save(std::path::Path::new(dir).join(name)).unwrap();
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The authors' cell hash, put in place of ours: odd part of each index (i >> findLSB(i)),
/// no level, n = i + 1549 j, fract(sin(mod(n, 3.14)) * 753.5453123).
const AUTHORS_HASH: &str = "let oi = i >> min(countTrailingZeros(bitcast<u32>(i)), 31u);
    let oj = j >> min(countTrailingZeros(bitcast<u32>(j)), 31u);
    let nn = f32(oi + 1549 * oj);
    let hh = fract(sin(nn - 3.14 * floor(nn / 3.14)) * 753.5453123);
    return u32(hh * 4294967040.0);";
const OUR_HASH: &str = "return pcg3d(vec3u(bitcast<u32>(ci), bitcast<u32>(cj), pcg(bitcast<u32>(cl) ^ pcg(material_seed)))).x;";

#[test]
fn zirr2016_no_grid_artifacts_up_close_at_an_angle() {
    // Dense glints (the thesis could not get dense glints without the grid showing): 3e8
    // microdetails per UV² put ~5 in a fine cell of this close-up.
    let p = with(&[("density", 3e8)]);
    let ours = probe_image(method(), &p, 1, R);
    let m_ours = mask(&ours);
    let lit = m_ours.iter().filter(|&&b| b).count();
    assert!(lit > 500, "only {lit} glint pixels in the close-up: nothing to judge");
    let (peak, at) = spectral_peak(&m_ours);
    let mut a = aspects(&m_ours, IMG, IMG);
    let (n_glints, med) = (a.len(), median(&mut a));
    let p90 = a[a.len() * 9 / 10];
    eprintln!("zirr2016 close-up: {lit} glint pixels, {n_glints} glints, spectral peak {peak:.1} x local level at {at:?}, aspect median {med:.2} p90 {p90:.2}");

    // Control 1: the authors' hash (repeats every 157 cells, and shares seeds between the cells
    // i, 2i, 4i of one level) puts glints on a lattice: sharp spectral peaks.
    let authors = variant(OUR_HASH, AUTHORS_HASH);
    let m_auth = mask(&probe_image(authors, &p, 1, R));
    let (peak_auth, at_auth) = spectral_peak(&m_auth);
    eprintln!("zirr2016 close-up, authors' hash: spectral peak {peak_auth:.1} x local level at {at_auth:?}");

    // ZIRR2016_DUMP=<dir> writes the three probe images (ours, isotropic LOD, authors' hash).
    // Control 2: an isotropic LOD (cells as wide as the footprint's long axis, as with a
    // max-of-derivatives mip choice) stretches every glint over ~R pixels across the view.
    let iso = variant("let w = max(sig2, sig1 / ZIRR2016_MAX_ANISO);", "let w = sig1;");
    let img_iso = probe_image(iso, &p, 1, R);
    let m_iso = mask(&img_iso);
    if let Some(dir) = std::env::var_os("ZIRR2016_DUMP") {
        let save = |name: &str, v: &[f32]| save_probe_image(&dir, name, v);
        save("ours.png", &ours);
        save("iso.png", &img_iso);
        save("authors.png", &probe_image(authors, &p, 1, R));
    }
    let mut ai = aspects(&m_iso, IMG, IMG);
    let med_iso = median(&mut ai);
    let p90_iso = ai[ai.len() * 9 / 10];
    eprintln!("zirr2016 close-up, isotropic LOD: {} glints, aspect median {med_iso:.2} p90 {p90_iso:.2}", ai.len());

    // Bounds between what ours measures and what the broken variants measure (see the log).
    assert!(peak < 25.0, "glint mask has a periodic peak {peak} x the local spectral level at {at:?}");
    assert!(peak_auth > 30.0, "the authors' hash should show a lattice peak (got {peak_auth}): the spectral test is blind");
    // Measured (lavapipe, 2026-12-14): ours peak 10.7, aspect median 1.0, p90 2.0 (a 2x1 px glint
    // is 2.0); authors' hash peak 44.5; isotropic LOD median 2.0, p90 5.0. Under the null
    // hypothesis (no periodicity) P(peak > 30) ~ 16 000 e^-30 ~ 1e-9.
    assert!(med < 1.5 && p90 < 2.5, "glints stretched: aspect median {med}, p90 {p90}");
    assert!(med_iso > 1.8 && p90_iso > 3.0, "the isotropic-LOD variant should stretch glints (aspect median {med_iso}, p90 {p90_iso}): the aspect test is blind");
}

/// The same plane seen head-on (view along the normal, orthographic: an isotropic footprint of
/// S x S UV). `point`: under a point light 1 unit above the image centre, the image 1 unit
/// wide: wi, hence the half vector, changes across the image, and the smooth highlight falls
/// to ~1/3 at the corners (Beckmann, alpha 0.3, h 18 degrees off the normal); otherwise a
/// distant light along the normal (h = n in every pixel). Pixels are `pitch` x S apart in UV
/// (1: one footprint per pixel; below 1 the glints are resolved over several pixels).
fn probe_image_head_on(m: &MethodInfo, p: &ParamValues, seed: u32, point: bool, pitch: f32) -> Vec<f32> {
    let cases: Vec<Case> = (0..IMG * IMG)
        .map(|i| {
            let (x, y) = ((i % IMG) as f32, (i / IMG) as f32);
            let pos = [(f64::from(x) + 0.5) / IMG as f64 - 0.5, (f64::from(y) + 0.5) / IMG as f64 - 0.5];
            let l = if point { [-pos[0], -pos[1], 1.0] } else { [0.0, 0.0, 1.0] };
            let len = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
            let uv = [0.37 + x * S * pitch, 0.61 + y * S * pitch];
            case([l[0] / len, l[1] / len, l[2] / len], [0.0, 0.0, 1.0], uv, [0.3, 0.3], ([S, 0.0], [0.0, S]), seed)
        })
        .collect();
    run_on(m, p, &cases)
}

/// Glint mask of an image whose smooth level varies: pixels above 3 times their local mean
/// (the 17 x 17 box around them, cut at the image border), so the highlight's shape is
/// divided out and only the glints remain.
fn mask_local(img: &[f32]) -> Vec<bool> {
    const RAD: usize = 8;
    (0..IMG * IMG)
        .map(|i| {
            let (x, y) = (i % IMG, i / IMG);
            let (mut sum, mut cnt) = (0.0f64, 0.0f64);
            for yy in y.saturating_sub(RAD)..(y + RAD + 1).min(IMG) {
                for xx in x.saturating_sub(RAD)..(x + RAD + 1).min(IMG) {
                    sum += f64::from(img[yy * IMG + xx]);
                    cnt += 1.0;
                }
            }
            f64::from(img[i]) > 3.0 * sum / cnt
        })
        .collect()
}

#[test]
fn zirr2016_no_grid_artifacts_head_on() {
    // The head-on counterpart of the test above (the cell grid is then axis-aligned with the
    // image and every footprint is isotropic): the spectral peak must stay below what random
    // glints of the same density reach, and glints must be round. Catches a hash whose seeds
    // repeat over a level (the control below) and an LOD that stretches cells at normal
    // incidence.
    let p = with(&[("density", 3e8)]);
    let ours = probe_image_head_on(method(), &p, 1, true, 1.0);
    let m_ours = mask_local(&ours);
    let lit = m_ours.iter().filter(|&&b| b).count();
    assert!(lit > 500, "only {lit} glint pixels head-on: nothing to judge");
    let (peak, at) = spectral_peak(&m_ours);

    // Threshold from random glints: masks of independent random pixels of the same density
    // have no periodicity; the 99th percentile of their peak statistic over 100 masks.
    let dens = lit as f64 / (IMG * IMG) as f64;
    let mut rng = SplitMix64::new(41);
    let mut null: Vec<f64> = (0..100)
        .map(|_| spectral_peak(&(0..IMG * IMG).map(|_| rng.next_f64() < dens).collect::<Vec<_>>()).0)
        .collect();
    null.sort_by(f64::total_cmp);
    let (null_med, thr) = (null[50], null[98]);
    eprintln!("zirr2016 head-on: {lit} glint pixels, spectral peak {peak:.1} x local level at {at:?} (random masks of density {dens:.3}: median {null_med:.1}, 99th percentile {thr:.1})");

    // Control: seeds that repeat every 8 cells of a level (a periodic hash) put glints on a
    // lattice. For information, the authors' hash (see above) head-on.
    let periodic = variant("let ci = i >> t;\n    let cj = j >> t;", "let ci = (i >> t) & 7;\n    let cj = (j >> t) & 7;");
    let (peak_per, at_per) = spectral_peak(&mask_local(&probe_image_head_on(periodic, &p, 1, true, 1.0)));
    let (peak_auth, at_auth) = spectral_peak(&mask_local(&probe_image_head_on(variant(OUR_HASH, AUTHORS_HASH), &p, 1, true, 1.0)));
    eprintln!("zirr2016 head-on: period-8 hash peak {peak_per:.1} at {at_per:?}; authors' hash peak {peak_auth:.1} at {at_auth:?}");

    // Shapes: at one footprint per pixel a glint is 1-3 pixels, too few to have a shape (a 2x1
    // glint measures 2.0 whatever the method), so they are measured on the same plane sampled
    // 4 times finer (pitch S / 4, same footprint), where a glint spans several pixels. The light
    // is distant there: under the point light the half vector sweeps across the image and a
    // glint is cut off where its half-vector cell ends (straight edges along the paraboloid
    // lattice, thin slivers in the mask), which is the method's view-dependent counting
    // [paper: half-vector cells], not the footprint's shape that this check is about.
    let fine_img = probe_image_head_on(method(), &p, 1, false, 0.25);
    let fine = mask_local(&fine_img);
    // ZIRR2016_DUMP=<dir> writes the two head-on images and the fine mask.
    if let Some(dir) = std::env::var_os("ZIRR2016_DUMP") {
        let save = |name: &str, v: &[f32]| save_probe_image(&dir, name, v);
        save("head-on.png", &ours);
        save("head-on-fine.png", &fine_img);
        save("head-on-fine-mask.png", &fine.iter().map(|&b| if b { 8.0 } else { 0.0 }).collect::<Vec<f32>>());
    }
    let mut a = aspects(&fine, IMG, IMG);
    let (n_glints, med) = (a.len(), median(&mut a));
    let p90 = a[a.len() * 9 / 10];
    // Control: cells 4 times wider along u than along v (an LOD that stretches cells at normal
    // incidence) stretch every glint along u.
    let wide = variant("let q = pos / cell - 0.5;", "let q = pos / (cell * vec2f(4.0, 1.0)) - 0.5;");
    let mut aw = aspects(&mask_local(&probe_image_head_on(wide, &p, 1, false, 0.25)), IMG, IMG);
    let med_wide = median(&mut aw);
    eprintln!("zirr2016 head-on, 4x finer sampling: {n_glints} glints, aspect median {med:.2} p90 {p90:.2}; cells 4x wide along u: {} glints, aspect median {med_wide:.2}", aw.len());

    // Measured (lavapipe, 2026-12-14): peak 10.1, random masks median 9.8, 99th percentile
    // 14.4; period-8 hash 25.7 (the authors' hash 14.7); aspect median 1.13, p90 1.56; cells
    // 4x wide along u: median 5.88.
    assert!(peak < thr, "head-on glint mask has a periodic peak {peak} x the local spectral level at {at:?} (random glints: 99th percentile {thr})");
    assert!(peak_per > thr, "a period-8 hash should show a lattice peak head-on (got {peak_per}, threshold {thr}): the spectral test is blind");
    assert!(n_glints > 30, "only {n_glints} glints in the fine head-on image: nothing to judge");
    assert!(med < 1.3 && p90 < 2.0, "glints elongated at normal incidence: aspect median {med}, p90 {p90}");
    assert!(med_wide > 1.8, "cells stretched 4x along u should stretch the glints (aspect median {med_wide}): the aspect test is blind");
}

// ---------------------------------------------------------------------------------------
// Renders.

/// Sparkle pixels: covered, and brighter than twice the mean of their 4 neighbours plus a
/// floor (a smooth highlight has ratio ~1 everywhere; a glint stands out from its neighbours).
fn sparkles(hdr: &[[f32; 4]], w: usize, h: usize) -> Vec<bool> {
    let l: Vec<f32> = hdr.iter().map(|p| luminance(*p)).collect();
    let mut out = vec![false; l.len()];
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let i = y * w + x;
            let nb = 0.25 * (l[i - 1] + l[i + 1] + l[i - w] + l[i + w]);
            out[i] = hdr[i][3] > 0.0 && l[i] > 2.0 * nb + 0.02;
        }
    }
    out
}

fn scene_with(name: &str) -> Scene {
    let mut scene = Scene::load(name).unwrap();
    scene.set_method(method(), "default").unwrap();
    scene
}

#[test]
fn zirr2016_is_deterministic() {
    // Two renders of the same scene are bit-identical (no uninitialized cell slots, no
    // order-dependent sums): a glint method that flickers between identical frames is broken.
    let r = renderer();
    let scene = scene_with("plane");
    let a = r.render_scene(&scene, 96, 96, &FrameSettings::default()).unwrap();
    let b = r.render_scene(&scene, 96, 96, &FrameSettings::default()).unwrap();
    assert!(a.hdr.iter().any(|p| luminance(*p) > 0.0));
    assert!(a.hdr == b.hdr, "two renders of the same frame differ");
}

#[test]
fn zirr2016_seed_decorrelates_objects() {
    // Two material seeds give different glint masks: their overlap is about what two
    // independent masks of this density share. The same seed gives the same mask (overlap 1),
    // which is what a seed that never reaches the hash would give.
    let r = renderer();
    let (w, h) = (256usize, 256usize);
    let masks: Vec<Vec<bool>> = [1u32, 2, 1]
        .iter()
        .map(|&seed| {
            let mut scene = scene_with("plane");
            scene.set_seed(seed);
            let o = r.render_scene(&scene, w as u32, h as u32, &FrameSettings::default()).unwrap();
            sparkles(&o.hdr, w, h)
        })
        .collect();
    let count = |m: &[bool]| m.iter().filter(|&&b| b).count();
    let both = |a: &[bool], b: &[bool]| a.iter().zip(b).filter(|(x, y)| **x && **y).count();
    let (n1, n2) = (count(&masks[0]), count(&masks[1]));
    let overlap = both(&masks[0], &masks[1]) as f64 / n1.min(n2) as f64;
    let same = both(&masks[0], &masks[2]) as f64 / n1 as f64;
    eprintln!("zirr2016 seeds: {n1} and {n2} sparkles, overlap {:.3} (same seed {same:.3})", overlap);
    assert!(n1 > 100 && n2 > 100, "too few sparkles to compare ({n1}, {n2})");
    assert!(same == 1.0, "the same seed must give the same glints");
    assert!(overlap < 0.2, "seeds 1 and 2 share {:.0} % of their glints", 100.0 * overlap);
}

#[test]
fn zirr2016_every_light_type_on_both_paths() {
    // Point, spot and directional lights, each placed so that its mirror highlight on the
    // plane is in view, on the forward and the deferred path: finite, non-negative, sparkles
    // present (and none with `none`: the sparkle detector is not fooled by a smooth
    // highlight), and the same sparkles on both paths.
    let r = renderer();
    let (w, h) = (160usize, 160usize);
    let lights = [
        ("point", "position = [0.0, 3.1, -4.4]\nintensity = 120.0\nrange = 200.0"),
        ("spot", "position = [0.0, 3.1, -4.4]\ndirection = [0.0, -0.576, 0.817]\nintensity = 120.0\nrange = 200.0\ninner_angle = 20.0\nouter_angle = 30.0"),
        ("directional", "direction = [0.0, -0.576, 0.817]\nintensity = 4.0"),
    ];
    for (kind, extra) in lights {
        let text = format!(
            "[camera]\npitch = 35.0\ndistance = 4.5\n[[material]]\nname = \"m\"\nbase_color = [0.04, 0.045, 0.06]\nroughness = 0.15\nseed = 1\n\
             [[object]]\nmesh = \"plane\"\nscale = 2.0\n[[light]]\ntype = \"{kind}\"\n{extra}\n"
        );
        let mut scene = Scene::from_toml(&text, kind).unwrap();
        let smooth = r.render_scene(&scene, w as u32, h as u32, &FrameSettings::default()).unwrap();
        let n_smooth = sparkles(&smooth.hdr, w, h).iter().filter(|&&b| b).count();
        scene.set_method(method(), "default").unwrap();
        let mut lum = Vec::new();
        for path in [ShadingPath::Forward, ShadingPath::Deferred] {
            let o = r.render_scene(&scene, w as u32, h as u32, &FrameSettings { path, ..Default::default() }).unwrap();
            assert!(o.hdr.iter().all(|p| p.iter().all(|c| c.is_finite() && *c >= 0.0)), "{kind} {path:?}: non-finite or negative radiance");
            let n = sparkles(&o.hdr, w, h).iter().filter(|&&b| b).count();
            eprintln!("zirr2016 {kind} light, {path:?}: {n} sparkle pixels (none: {n_smooth})");
            assert!(n >= 30, "{kind} light, {path:?}: only {n} sparkles");
            lum.push(o.hdr.iter().map(|p| f64::from(luminance(*p))).collect::<Vec<f64>>());
        }
        assert!(n_smooth <= 2, "{kind}: `none` shows {n_smooth} sparkles: the detector is not specific");
        let l1 = lum[0].iter().zip(&lum[1]).map(|(a, b)| (a - b).abs()).sum::<f64>() / lum[0].iter().sum::<f64>();
        eprintln!("zirr2016 {kind} light: forward vs deferred relative L1 {l1:.2e}");
        // Re-drawn sparkles give L1 of order 1; measured 1.8e-5 (visibility buffer, 2026-12-16).
        assert!(l1 < 0.02, "{kind}: forward and deferred differ (relative L1 {l1})");
    }
}

#[test]
fn zirr2016_levels_are_correlated() {
    // A coarse cell shares its random numbers with its lower-left child [paper: coherent noise],
    // so a glint of the child is also a glint of its parent: as the level blend moves from the
    // fine to the coarse level, glints stay where they are instead of being re-drawn.
    // Isotropic footprints of exactly 2^l and 2^(l+1) UV select one level each (blend weight
    // 0 for the other), and a tap at a cell centre reads that cell alone: F = child (2i, 2j) at
    // level l, C = parent (i, j) at level l + 1. With correlated levels P(C lit | F lit) ~ 1;
    // with independent levels it is P(C lit). Control: the same WGSL without the corner
    // canonicalization (t = 0: every level seeded on its own) must show the difference.
    let pi = std::f64::consts::PI;
    let level = -10i32;
    let c = 2f32.powi(level);
    let cells = 64usize;
    let probe = |m: &MethodInfo, fine: bool| -> Vec<bool> {
        let size = if fine { c } else { 2.0 * c };
        let cases: Vec<Case> = (0..cells * cells)
            .map(|k| {
                let (i, j) = ((k % cells) as f32 + 40.0, (k / cells) as f32 + 17.0);
                let uv = if fine { [(2.0 * i + 0.5) * c, (2.0 * j + 0.5) * c] } else { [(i + 0.5) * 2.0 * c, (j + 0.5) * 2.0 * c] };
                case(r::sph(0.3, pi), r::sph(0.3, 0.0), uv, [0.15, 0.15], ([size, 0.0], [0.0, size]), 9)
            })
            .collect();
        run_on(m, &method().defaults(), &cases).iter().map(|&v| v > 0.0).collect()
    };
    let stats = |m: &MethodInfo| -> (f64, f64, usize) {
        let (f, co) = (probe(m, true), probe(m, false));
        let nf = f.iter().filter(|&&b| b).count();
        let both = f.iter().zip(&co).filter(|(a, b)| **a && **b).count();
        let pc = co.iter().filter(|&&b| b).count() as f64 / co.len() as f64;
        (both as f64 / nf.max(1) as f64, pc, nf)
    };
    let (given, pc, nf) = stats(method());
    let independent = variant(
        "let t = min(min(countTrailingZeros(bitcast<u32>(i)), countTrailingZeros(bitcast<u32>(j))), 31u);",
        "let t = 0u;",
    );
    let (given_ind, pc_ind, _) = stats(independent);
    eprintln!("zirr2016 levels: {nf} lit children; P(parent lit | child lit) {given:.3}, P(parent lit) {pc:.3}; independent levels: {given_ind:.3} vs {pc_ind:.3}");
    assert!(nf > 100, "only {nf} lit children: nothing to judge");
    assert!(pc < 0.7, "parents lit too often ({pc}) for the test to discriminate");
    assert!(given > 0.95, "a lit child's parent is lit only {:.1} % of the time", 100.0 * given);
    assert!(given_ind < pc_ind + 0.1, "control: independent levels should not be correlated ({given_ind} vs {pc_ind})");
}

#[test]
fn zirr2016_continuous_in_the_footprint() {
    // No pop: per-pixel values on both sides of every place where the footprint's discrete
    // choices change are (nearly) the same. Catches a tap count that jumps with the footprint
    // length, taps that follow the (undefined) major axis of an isotropic footprint, and a level
    // that is sampled differently as the fine and as the coarse level of the blend.
    use super::support::relative_l1;
    let pi = std::f64::consts::PI;
    let p = method().defaults();
    let mut rng = SplitMix64::new(23);
    let uvs: Vec<[f32; 2]> = (0..8192).map(|_| [(rng.next_f64() * 16.0) as f32, (rng.next_f64() * 16.0) as f32]).collect();
    let eval = |minor: f32, ratio: f32, theta: f32| -> Vec<f32> {
        let (dx, dy) = footprint(minor, ratio, theta);
        let cases: Vec<Case> = uvs.iter().map(|&uv| case(r::sph(0.45, pi), r::sph(0.5, 0.05), uv, [0.15, 0.15], (dx, dy), 4)).collect();
        run(&p, &cases)
    };
    let eps = 1e-4f32;
    let m = 2f32.powi(-9); // minor width exactly at a level boundary
    let mid = m * 1.37; // between boundaries
    // (label, footprint on one side, on the other), a footprint as (minor, ratio, theta).
    type Footprint = (f32, f32, f32);
    let pairs: Vec<(&str, Footprint, Footprint)> = vec![
        ("level boundary", (m * (1.0 - eps), 1.0, 0.3), (m * (1.0 + eps), 1.0, 0.3)),
        ("level boundary, ratio 2.5", (m * (1.0 - eps), 2.5, 1.1), (m * (1.0 + eps), 2.5, 1.1)),
        ("first extra taps (ratio 1)", (mid, 1.0, 0.7), (mid, 1.0 + eps, 0.7)),
        ("second extra taps (ratio 3)", (mid, 3.0 * (1.0 - eps), 0.7), (mid, 3.0 * (1.0 + eps), 0.7)),
        ("anisotropy limit (ratio 4)", (mid, 4.0 * (1.0 - eps), 2.0), (mid, 4.0 * (1.0 + eps), 2.0)),
        ("isotropic axis flip", (mid, 1.0 + eps, 0.0), (mid, 1.0 + eps, std::f32::consts::FRAC_PI_2)),
    ];
    for (what, a, b) in &pairs {
        let (fa, fb) = (eval(a.0, a.1, a.2), eval(b.0, b.1, b.2));
        let lit = fa.iter().filter(|&&v| v > 0.0).count();
        let j = relative_l1(&fa, &fb);
        eprintln!("zirr2016 no pop: {what}: relative jump {:.4} % ({lit} of {} pixels lit)", 100.0 * j, fa.len());
        assert!(lit > fa.len() / 20, "{what}: too few lit pixels ({lit})");
        // A pop re-draws glints: jumps of order 100 %. Continuity leaves ~eps.
        assert!(j < 0.01, "{what}: per-pixel values jump by {:.2} %", 100.0 * j);
    }
    // Control: a real change of footprint (1.5x) changes the pixels: the metric sees pops.
    let j = relative_l1(&eval(mid, 1.5, 0.3), &eval(mid * 1.5, 1.5, 0.3));
    eprintln!("zirr2016 no pop: control (footprint x1.5): relative change {:.1} %", 100.0 * j);
    assert!(j > 0.1, "control jump only {j}");
}

/// Parameter sets (glints dense and sparse) and random footprints and light/view pairs around
/// the highlight, shared by the exactness tests of eval's shortcuts.
fn exactness_cases() -> (Vec<ParamValues>, Vec<Case>) {
    let m = method();
    let mut sets = vec![
        m.defaults(),
        with(&[("variation", 0.0)]),
        with(&[("density", 1e8), ("search_cone", 0.0)]),
        with(&[("density", 1e4), ("micro_roughness", 0.5)]),
    ];
    for pre in ["thesis", "authors"] {
        sets.push(m.preset(pre).unwrap());
    }
    let pi = std::f64::consts::PI;
    let mut rng = SplitMix64::new(31);
    const N: usize = 1 << 13;
    let cases: Vec<Case> = (0..N)
        .map(|_| {
            let uv = [(rng.next_f64() * 16.0) as f32, (rng.next_f64() * 16.0) as f32];
            // Minor width 1e-4..1e-2 UV (0.05 .. 500 microdetails per cell by default), ratio 1..6.
            let minor = (1e-4f64 * 100f64.powf(rng.next_f64())) as f32;
            let ratio = (6f64.powf(rng.next_f64())) as f32;
            let (dx, dy) = footprint(minor, ratio, (rng.next_f64() * pi) as f32);
            // Light and view mirrored about the normal, perturbed: h within ~0.3 rad of n.
            let t = rng.next_f64() * 1.2;
            let ph = rng.next_f64() * 2.0 * pi;
            let wi = r::sph(t + 0.3 * (rng.next_f64() - 0.5), ph + pi + 0.6 * (rng.next_f64() - 0.5));
            let alpha = [[0.15f32, 0.15], [0.3, 0.1], [0.05, 0.05]][rng.next_u64() as usize % 3];
            case(wi, r::sph(t, ph), uv, alpha, (dx, dy), 9)
        })
        .collect();
    (sets, cases)
}

#[test]
fn zirr2016_zero_count_shortcut_changes_nothing() {
    // Eval stops a cell after its hash when its uniform lies below a bound on P(count = 0)
    // (zirr2016_zero_below, once per level and light, and again in the sampler): an exact
    // shortcut. Here the method is compared with itself with the shortcut off, on random
    // footprints and light/view pairs around the highlight for several parameter sets, glints
    // dense and sparse: every output must be the same (to float rounding; the arithmetic of the
    // cells that are not skipped is unchanged). Control: the bound without its factor 1 / 0.9
    // (the trial probability's rounding up to a power of 0.9) skips cells that do glint.
    const SHORTCUT: &str = "return 1.0 - ZIRR2016_ZERO_SLACK * (bound / ZIRR2016_P_STEP) - ZIRR2016_ZERO_ABS;";
    let off = variant(SHORTCUT, "return -1.0;");
    let loose = variant(SHORTCUT, "return 1.0 - bound;");
    let (sets, cases) = exactness_cases();
    const N: usize = 1 << 13;
    let (mut nonzero, mut loose_diff) = (0usize, 0usize);
    for p in &sets {
        let (a, b, c) = (run(p, &cases), run_on(off, p, &cases), run_on(loose, p, &cases));
        for k in 0..N {
            assert!((a[k] - b[k]).abs() <= 1e-5 * b[k].abs() + 1e-30, "params {:?}: case {k} {:?}: {} with the shortcut, {} without", p.values, cases[k], a[k], b[k]);
            nonzero += usize::from(b[k] > 0.0);
            loose_diff += usize::from((c[k] - b[k]).abs() > 1e-5 * b[k].abs() + 1e-30);
        }
    }
    eprintln!("zirr2016 zero-count shortcut: {} sets x {N} cases, {nonzero} non-zero, all equal; a bound without 1 / 0.9 changes {loose_diff}", sets.len());
    assert!(nonzero > sets.len() * N / 20, "only {nonzero} non-zero outputs: nothing to compare");
    assert!(loose_diff > 0, "control: a too-high bound went unnoticed");
}

/// A copy of the method with every (from, to) replaced once (each `from` must be present).
fn variant_all(subs: &[(&str, &str)]) -> &'static MethodInfo {
    let m = method();
    let mut src = m.wgsl.to_string();
    for (from, to) in subs {
        assert!(src.contains(from), "variant: `{from}` not found in zirr2016.wgsl");
        src = src.replacen(from, to, 1);
    }
    let src: &'static str = Box::leak(src.into_boxed_str());
    Box::leak(Box::new(MethodInfo { wgsl: src, ..*m }))
}

#[test]
fn zirr2016_fused_binomial_equals_two_inverse_cdfs() {
    // The sampler draws both inverse CDFs (at p_hi and p_lo) in one loop. Against the former
    // form, one inverse CDF at a time (its text below), every output is the same (to rounding;
    // the operations per lane are the same). Control: the two probabilities swapped in the
    // fused call change the outputs (the comparison sees the sampler).
    const OLD_ICDF: &str = "
fn zirr2016_binomial_icdf(u: f32, n: f32, p: f32) -> f32 {
    if p >= 0.999999 { return n; }
    var pk = exp(n * zirr2016_log1m(p));
    var cdf = pk;
    let r = p / (1.0 - p);
    var k = 0.0;
    for (var i = 0u; i < ZIRR2016_MAX_K; i++) {
        if u < cdf { break; }
        pk *= max(n - k, 0.0) / (k + 1.0) * r;
        k += 1.0;
        cdf += pk;
    }
    return min(k, n);
}
";
    const HEAD: &str = "fn zirr2016_binomial_icdf2(";
    const CALL: &str = "let k = zirr2016_binomial_icdf2(u, nt, vec2f(p_hi, p_lo));";
    let old_head = format!("{OLD_ICDF}\n{HEAD}");
    let separate = variant_all(&[(HEAD, old_head.as_str()), (CALL, "let k = vec2f(zirr2016_binomial_icdf(u, nt, p_hi), zirr2016_binomial_icdf(u, nt, p_lo));")]);
    let swapped = variant_all(&[(CALL, "let k = zirr2016_binomial_icdf2(u, nt, vec2f(p_lo, p_hi));")]);
    let (sets, cases) = exactness_cases();
    let differ = |a: &[f32], b: &[f32]| a.iter().zip(b).filter(|(x, y)| (*x - *y).abs() > 1e-5 * y.abs() + 1e-30).count();
    let (mut nonzero, mut changed, mut control) = (0usize, 0usize, 0usize);
    for p in &sets {
        let (a, b, c) = (run(p, &cases), run_on(separate, p, &cases), run_on(swapped, p, &cases));
        nonzero += b.iter().filter(|&&v| v > 0.0).count();
        changed += differ(&a, &b);
        control += differ(&c, &b);
    }
    eprintln!("zirr2016 fused binomial: {} sets x {} cases, {nonzero} non-zero, {changed} differ from two inverse CDFs; p swapped: {control} differ", sets.len(), cases.len());
    assert!(nonzero > sets.len() * cases.len() / 20, "only {nonzero} non-zero outputs: nothing to compare");
    assert_eq!(changed, 0, "the fused sampler changes {changed} outputs");
    assert!(control > nonzero / 100, "control: swapping p_hi and p_lo changed only {control} outputs");
}

#[test]
fn zirr2016_integer_lattice_and_threshold_match_the_float_forms() {
    // Eval finds a cell's half-vector cell in 16.16 fixed point, (floor(hp 65536) + offset bits)
    // >> 16, and tests the zero-count shortcut on the hash's integer top 24 bits. Against the
    // float forms they replace (floor(hp + offset / 65536) and u32_to_unit(x) < bound): the
    // integer test is exact, so only the lattice may differ, where the f32 sum hp + offset rounds
    // across a cell edge (about 1 in 10^5 cells here). Control: the lattice without its per-cell
    // offset changes most glinting outputs (the comparison sees a changed lattice).
    const LATTICE: &str = "let cone = (hq + vec2i(i32(seed & 0xffffu), i32(seed >> 16u))) >> vec2u(16u);";
    const FLOAT_LATTICE: &str = "let cone = vec2i(clamp(floor(hp + vec2f(f32(seed & 0xffffu), f32(seed >> 16u)) * (1.0 / 65536.0)), vec2f(-ZIRR2016_INDEX_MAX), vec2f(ZIRR2016_INDEX_MAX)));";
    const THRESHOLD: &str = "if (hv.x >> 8u) < select(zero_below_q.y, zero_below_q.x, fine) { continue; }";
    const FLOAT_THRESHOLD: &str = "if u32_to_unit(hv.x) < select(zero_below.y, zero_below.x, fine) { continue; }";
    let m = method();
    let float_forms = {
        let a = variant(LATTICE, FLOAT_LATTICE);
        assert!(a.wgsl.contains(THRESHOLD));
        let src: &'static str = Box::leak(a.wgsl.replacen(THRESHOLD, FLOAT_THRESHOLD, 1).into_boxed_str());
        &*Box::leak(Box::new(MethodInfo { wgsl: src, ..*m }))
    };
    let no_offset = variant(LATTICE, "let cone = hq >> vec2u(16u);");
    let (sets, cases) = exactness_cases();
    let differ = |a: &[f32], b: &[f32]| a.iter().zip(b).filter(|(x, y)| (*x - *y).abs() > 1e-5 * y.abs() + 1e-30).count();
    let (mut nonzero, mut changed, mut control, mut total) = (0usize, 0usize, 0usize, 0usize);
    for p in &sets {
        let (a, b, c) = (run(p, &cases), run_on(float_forms, p, &cases), run_on(no_offset, p, &cases));
        nonzero += b.iter().filter(|&&v| v > 0.0).count();
        changed += differ(&a, &b);
        control += differ(&c, &b);
        total += a.len();
    }
    eprintln!(
        "zirr2016 integer lattice and threshold vs float forms: {} sets, {total} outputs, {nonzero} non-zero, {changed} differ; without the lattice offset {control} differ",
        sets.len()
    );
    assert!(nonzero > total / 20, "only {nonzero} non-zero outputs: nothing to compare");
    assert!(changed * 1000 <= total, "{changed} of {total} outputs differ from the float forms (only rounding-edge cells may)");
    assert!(control * 10 > nonzero, "control: dropping the lattice offset changed only {control} of {nonzero} outputs");
}
