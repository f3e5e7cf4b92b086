//! `kemppinen2025` on the GPU: probe kernels over the real WGSL (glints_render::probe) and renders.
//! (Finite sweeps, glints off, the light types, forward = deferred in the UV mode and the
//! plane/sphere goldens: the contract suite, contract.rs.)
//! * constant cost: the facets visited per pixel (a counter in `kemppinen2025_ndf`) are bounded
//!   by a constant for tiny and huge footprints;
//! * convergence: the footprint-averaged BRDF is the smooth Cook–Torrance BRDF of the base lobe
//!   (f64 CPU reference, `glints_methods::reference`) within 2 % (SPEC §5), GGX and Beckmann,
//!   isotropic and anisotropic, UV and UV-free;
//! * sampling: chi-square of the sampler's histogram against its pdf, and the pdf integrates
//!   to 1 over the hemisphere;
//! * UV-free: golden (model), forward = deferred, and no seam in the UV-free mode where the model's
//!   UVs have one (while the UV mode shows it).

use super::support::{check_golden, footprint, gpu, luminance, mean_and_se, random_footprints, params_with, probe_input, renderer, ProbeCase as Case, SURFACE_SETUP};
use glints_methods::deliot2023::noise::SplitMix64;
use glints_methods::reference::{self as r, Dist};
use glints_methods::{MethodInfo, ParamValues};
use glints_render::probe;

fn method() -> &'static MethodInfo {
    glints_methods::method("kemppinen2025").expect("kemppinen2025 registered")
}

fn with(set: &[(&str, f64)]) -> ParamValues {
    params_with(method(), set)
}

// Probes: support::SURFACE_SETUP (`surface(i)`, `material(i)`, 7 vec4 per item; material seed 7).
const SETUP: &str = SURFACE_SETUP;

/// Output per item: [eval rgb, facets visited].
const BODY_EVAL: &str = "
fn probe(i: u32) {
    let s = surface(i);
    let m = material(i);
    let wi = probe_in[PROBE_VEC4 * i].xyz;
    let px = method_prepare(probe_params, s, m);
    let e = method_eval(probe_params, px, m, wi, s.wo);
    let n = kemppinen2025_ndf(probe_params, px, m, normalize(wi + s.wo));
    probe_out[i] = vec4f(e, f32(n.visited));
}
";

/// A shading point (support::ProbeCase) with object space the UV plane embedded at z = 0.3, so
/// both modes see the same footprint.
fn case(wi: [f64; 3], wo: [f64; 3], uv: [f32; 2], fp: ([f32; 2], [f32; 2]), alpha: [f32; 2], dist: Dist) -> Case {
    Case { alpha, dist, pos: [uv[0], uv[1], 0.3], ..Case::new(wi, wo, uv, fp) }
}

fn input(cases: &[Case]) -> Vec<[f32; 4]> {
    probe_input(cases)
}

fn run_body(params: &ParamValues, body: &str, cases: &[Case], out_per_item: u32) -> Vec<[f32; 4]> {
    let src = format!("{SETUP}\n{body}");
    probe::run_method(&gpu(), method(), params, &src, &input(cases), cases.len() as u32, out_per_item).unwrap()
}

/// (eval rgb, facets visited) per case.
fn run(params: &ParamValues, cases: &[Case]) -> Vec<([f32; 3], u32)> {
    run_body(params, BODY_EVAL, cases, 1).into_iter().map(|v| ([v[0], v[1], v[2]], v[3] as u32)).collect()
}

#[test]
fn kemppinen2025_cells_visited_are_bounded_whatever_the_footprint() {
    // Footprint minor axes from 1e-9 UV (a pixel far inside one facet cell) to 1e3 UV (the
    // whole texture many times per pixel), isotropic and 1:16. The counter is incremented in the
    // loop that evaluates facets (kemppinen2025_ndf), so a method that walked every cell under
    // the footprint would show counts growing as the footprint squared.
    let (wi, wo) = (r::sph(0.5, std::f64::consts::PI), r::sph(0.5, 0.0));
    let mut cases = Vec::new();
    let sizes: Vec<f32> = (0..=12).map(|k| 10f32.powi(k - 9)).collect();
    for &minor in &sizes {
        for ratio in [1.0f32, 16.0] {
            for k in 0..16 {
                let uv = [0.1 + 0.37 * k as f32, 0.2 + 0.61 * k as f32];
                cases.push(case(wi, wo, uv, footprint(minor, ratio, 0.3 * k as f32), [0.3, 0.3], Dist::Ggx));
            }
        }
    }
    for (mode, pset, bound) in [("UV", with(&[]), glints_methods::kemppinen2025::MAX_FACETS_UV), ("UV-free", with(&[("uv_free", 1.0)]), glints_methods::kemppinen2025::MAX_FACETS_UV_FREE)] {
        let out = run(&pset, &cases);
        let per_size = 32;
        for (si, &minor) in sizes.iter().enumerate() {
            let counts: Vec<u32> = out[si * per_size..(si + 1) * per_size].iter().map(|x| x.1).collect();
            let (lo, hi) = (*counts.iter().min().unwrap(), *counts.iter().max().unwrap());
            eprintln!("kemppinen2025 {mode}: footprint minor {minor:.0e} UV: facets visited {lo}..{hi} (bound {bound})");
            assert!(hi <= bound, "{mode} footprint {minor}: {hi} facets visited > {bound}");
            // One level (at the level clamps) or two, never zero: the work is really done.
            assert!(lo >= bound / 2, "{mode} footprint {minor}: only {lo} facets visited");
        }
        // Tiny and huge footprints cost the same order of work.
        let tiny: u32 = out[..per_size].iter().map(|x| x.1).sum();
        let huge: u32 = out[out.len() - per_size..].iter().map(|x| x.1).sum();
        assert!(huge <= tiny * 2 && tiny <= huge * 2, "{mode}: tiny {tiny} vs huge {huge}");
    }
}

/// Mean (per channel) of the BRDF over the cases, and the standard error of channel 0.
fn mean_of(p: &ParamValues, cases: &[Case]) -> ([f64; 3], f64) {
    let out = run(p, cases);
    let ch = |c: usize| mean_and_se(&out.iter().map(|(v, _)| f64::from(v[c])).collect::<Vec<_>>());
    let ((m0, se), (m1, _), (m2, _)) = (ch(0), ch(1), ch(2));
    ([m0, m1, m2], se)
}

/// (wi, wo, alpha, ndf) of one convergence configuration.
type Config = ([f64; 3], [f64; 3], [f32; 2], Dist);

#[test]
fn kemppinen2025_converges_to_ggx_and_beckmann() {
    // SPEC §5: the footprint average within 2 % of the smooth BRDF of the same NDF and alpha.
    const TOL: f64 = 0.02;
    const N: usize = 1 << 18;
    // Minor semi-axes 1.5e-3..3e-2 UV at ln N = 14 (1100 facet cells per UV), ratios to 16:
    // levels 3 to 11 and their blends, from a few glints per pixel to nearly smooth. Smaller
    // footprints hold so few facets that the heavy-tailed mean needs far more samples
    // (relative spread 4.7 per pixel at 1e-3, see the per-pixel test).
    const MINOR: (f32, f32) = (1.5e-3, 3e-2);
    let pi = std::f64::consts::PI;
    // (wi, wo, alpha, ndf): peak, off-peak, anisotropic, grazing, for both NDFs.
    let configs: [Config; 8] = [
        (r::sph(0.5, pi), r::sph(0.5, 0.0), [0.3, 0.3], Dist::Ggx),
        (r::sph(0.2, pi), r::sph(0.7, 0.3), [0.3, 0.3], Dist::Ggx),
        (r::sph(0.6, pi + 0.4), r::sph(0.6, 0.0), [0.15, 0.4], Dist::Ggx),
        (r::sph(1.2, pi), r::sph(1.2, 0.0), [0.3, 0.3], Dist::Ggx),
        (r::sph(0.5, pi), r::sph(0.5, 0.0), [0.3, 0.3], Dist::Beckmann),
        (r::sph(0.2, pi), r::sph(0.7, 0.3), [0.3, 0.3], Dist::Beckmann),
        (r::sph(0.6, pi + 0.4), r::sph(0.6, 0.0), [0.15, 0.4], Dist::Beckmann),
        (r::sph(0.7, pi + 0.3), r::sph(0.5, 0.0), [0.5, 0.2], Dist::Beckmann),
    ];
    let mut worst: f64 = 0.0;
    let mut controls = 0;
    // Coloured particles add per-channel variance: twice the samples.
    let sets = [(with(&[]), "UV", N), (with(&[("uv_free", 1.0)]), "UV-free", N), (with(&[("particle_saturation", 1.0), ("microfacet_roughness", 0.005)]), "coloured, sharp", 2 * N)];
    for (pset, name, n) in &sets {
        for (k, (wi, wo, alpha, dist)) in configs.iter().enumerate() {
            if *name != "UV" && k % 2 == 1 {
                continue; // the other modes on half the configurations (time)
            }
            let want = r::specular_cos(*dist, *wi, *wo, f64::from(alpha[0]), f64::from(alpha[1]), 1.0);
            let cases: Vec<Case> = random_footprints(*n, 11 + k as u64, MINOR, 16.0).into_iter().map(|(uv, fp)| case(*wi, *wo, uv, fp, *alpha, *dist)).collect();
            let (got, se) = mean_of(pset, &cases);
            // Control: the other NDF of the same alpha is more than the tolerance away, so the
            // test tells GGX from Beckmann (a method converging to the wrong lobe fails).
            let other = if *dist == Dist::Ggx { Dist::Beckmann } else { Dist::Ggx };
            let wrong = r::specular_cos(other, *wi, *wo, f64::from(alpha[0]), f64::from(alpha[1]), 1.0);
            if (wrong - want).abs() / want > 3.0 * TOL {
                assert!((got[0] - wrong).abs() / wrong > TOL, "[{name}] config {k}: mean {} is also within {TOL} of the other NDF {wrong}", got[0]);
                controls += 1;
            }
            for (c, g) in got.iter().enumerate() {
                let err = (g - want).abs() / want;
                {
                    eprintln!("kemppinen2025 convergence [{name}] config {k} ({dist:?}, alpha {alpha:?}) channel {c}: mean {g:.5} smooth {want:.5} rel. error {:.3} % (std. error {:.3} %)", 100.0 * err, 100.0 * se / want);
                }
                assert!(err < TOL, "[{name}] config {k} channel {c}: footprint mean {g} vs smooth {want}: {:.2} % > {} %", 100.0 * err, 100.0 * TOL);
                worst = worst.max(err);
            }
        }
    }
    eprintln!("kemppinen2025 convergence: worst rel. error {:.3} % (tolerance {} %); {controls} configurations also told GGX from Beckmann", 100.0 * worst, 100.0 * TOL);
    // Near the peak the two NDFs of one alpha nearly agree; off the peak they do not.
    assert!(controls >= 6, "only {controls} configurations where GGX and Beckmann differ enough to check");
}

#[test]
fn kemppinen2025_large_footprints_are_the_smooth_brdf_per_pixel() {
    // Convergence under increasing surface area (the paper's claim): one pixel covering many
    // facets is already the smooth value, not only the average of many pixels.
    let pi = std::f64::consts::PI;
    let (wi, wo) = (r::sph(0.4, pi), r::sph(0.5, 0.2));
    for dist in [Dist::Ggx, Dist::Beckmann] {
        let want = r::specular_cos(dist, wi, wo, 0.3, 0.3, 1.0);
        let mut prev_cv = f64::INFINITY;
        for minor in [1e-3f32, 1e-2, 1e-1, 1.0] {
            let cases: Vec<Case> = (0..2048).map(|k| case(wi, wo, [0.37 * k as f32, 0.11 * k as f32], footprint(minor, 1.5, 0.2 * k as f32), [0.3, 0.3], dist)).collect();
            let out = run(&method().defaults(), &cases);
            let v: Vec<f64> = out.iter().map(|x| f64::from(x.0[0]) / want).collect();
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            let cv = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
            eprintln!("kemppinen2025 {dist:?} footprint {minor} UV: per-pixel value / smooth: mean {mean:.4}, spread {cv:.4}");
            // The spread falls as the footprint grows.
            assert!(cv < prev_cv, "{dist:?}: spread {cv} did not fall below {prev_cv} at footprint {minor}");
            prev_cv = cv;
            if minor >= 1.0 {
                assert!(cv < 0.02 && (mean - 1.0).abs() < 0.02, "{dist:?}: large footprint not smooth (mean {mean}, spread {cv})");
            }
        }
    }
}

/// One pixel (item 0's surface) for every item: the sampler with uniforms hashed from the
/// item index. Output per item: [y of h in the angular square, pdf_h, pdf_wi], [wi, wo . h].
const BODY_SAMPLE: &str = "
fn probe(i: u32) {
    let s = surface(0u);
    let m = material(0u);
    let px = method_prepare(probe_params, s, m);
    let a = pcg3d(vec3u(i, 0x1234567u, 0x89ABCDEu));
    let b = pcg3d(a ^ vec3u(0x5bd1e995u, 0x27d4eb2du, 0x165667b1u));
    let u = vec4f(u32_to_unit(a.x), u32_to_unit(a.y), u32_to_unit(a.z), u32_to_unit(b.x));
    let smp = kemppinen2025_sample(probe_params, px, m, s.wo, u, vec2f(u32_to_unit(b.y), u32_to_unit(b.z)));
    let y = kemppinen2025_to_square(smp.h, m.alpha, m.ndf);
    probe_out[2u * i] = vec4f(y, smp.pdf_h, smp.pdf_wi);
    probe_out[2u * i + 1u] = vec4f(smp.wi, dot(s.wo, smp.h));
}
";

/// The sampler's pdf per unit square area on a g x g midpoint grid of the angular square
/// (item i -> cell (i % g, i / g); g is probe_in[PROBE_VEC4].x, the vec4 after item 0).
const BODY_PDF_SQUARE: &str = "
fn probe(i: u32) {
    let s = surface(0u);
    let m = material(0u);
    let px = method_prepare(probe_params, s, m);
    let g = u32(probe_in[PROBE_VEC4].x);
    let y = (vec2f(f32(i % g), f32(i / g)) + 0.5) / f32(g);
    probe_out[i] = vec4f(kemppinen2025_pdf_square(probe_params, px, m, y), 0.0, 0.0, 0.0);
}
";

/// pdf_h over the hemisphere on an n x n midpoint grid in (cos theta, phi) (n = probe_in[PROBE_VEC4].x).
const BODY_PDF_H: &str = "
fn probe(i: u32) {
    let s = surface(0u);
    let m = material(0u);
    let px = method_prepare(probe_params, s, m);
    let n = u32(probe_in[PROBE_VEC4].x);
    let ct = (f32(i % n) + 0.5) / f32(n);
    let phi = 2.0 * PI * (f32(i / n) + 0.5) / f32(n);
    let st = sqrt(max(1.0 - ct * ct, 0.0));
    let h = vec3f(st * cos(phi), st * sin(phi), ct);
    probe_out[i] = vec4f(kemppinen2025_pdf_h(probe_params, px, m, h), 0.0, 0.0, 0.0);
}
";

/// Chi-square statistic of observed counts against expected ones, merging bins whose
/// expectation is below 5 into one; returns (statistic, degrees of freedom).
fn chi_square(obs: &[f64], exp: &[f64]) -> (f64, usize) {
    let (mut chi, mut bins, mut lo_o, mut lo_e) = (0.0, 0usize, 0.0, 0.0);
    for (o, e) in obs.iter().zip(exp) {
        if *e < 5.0 {
            lo_o += o;
            lo_e += e;
        } else {
            chi += (o - e).powi(2) / e;
            bins += 1;
        }
    }
    if lo_e > 0.0 {
        chi += (lo_o - lo_e).powi(2) / lo_e;
        bins += 1;
    }
    (chi, bins - 1)
}

#[test]
fn kemppinen2025_sampler_matches_its_pdf_and_the_pdf_integrates_to_one() {
    // A glinty pixel: footprint 3e-3 UV (level 3), facets of 0.02 rad, whose sampling disks
    // (1/32 to 1/8 of the square) are many integration cells wide; GGX and Beckmann, isotropic
    // and anisotropic, UV and UV-free.
    let pi = std::f64::consts::PI;
    let wo = r::sph(0.5, 0.3);
    const M: u32 = 1 << 19;
    const B: usize = 16; // histogram bins per side of the angular square
    const G: usize = 512; // integration points per side
    for (alpha, dist, uv_free) in [([0.3f32, 0.3], Dist::Ggx, 0.0), ([0.15, 0.4], Dist::Beckmann, 0.0), ([0.3, 0.3], Dist::Beckmann, 1.0)] {
        let p = with(&[("microfacet_roughness", 0.02), ("uv_free", uv_free)]);
        let mut c = case(r::sph(0.5, pi), wo, [0.4, 0.6], footprint(3e-3, 1.5, 0.4), alpha, dist);
        c.dpx[2] = 0.0;
        let tag = format!("{dist:?} alpha {alpha:?} uv_free {uv_free}");
        // Probe input: item 0's surface, and the grid size at the vec4 after it (PROBE_VEC4).
        let with_grid = |g: usize| -> Vec<[f32; 4]> {
            let mut v = input(&[c]);
            v.push([g as f32, 0.0, 0.0, 0.0]);
            v
        };
        let gpu = gpu();
        let run_grid = |body: &str, g: usize, count: u32| -> Vec<[f32; 4]> {
            probe::run_method(&gpu, method(), &p, &format!("{SETUP}\n{body}"), &with_grid(g), count, 1).unwrap()
        };
        // 1. The pdf integrates to 1: over the square (per unit area) and over the hemisphere.
        let sq: Vec<f64> = run_grid(BODY_PDF_SQUARE, G, (G * G) as u32).iter().map(|v| f64::from(v[0])).collect();
        let total_sq = sq.iter().sum::<f64>() / (G * G) as f64;
        const NH: usize = 512;
        let hemi = run_grid(BODY_PDF_H, NH, (NH * NH) as u32);
        let total_h = hemi.iter().map(|v| f64::from(v[0])).sum::<f64>() * 2.0 * pi / (NH * NH) as f64;
        eprintln!("kemppinen2025 sampler [{tag}]: pdf integral over the square {total_sq:.5}, over the hemisphere {total_h:.5}");
        assert!((total_sq - 1.0).abs() < 3e-3, "[{tag}] pdf integrates to {total_sq} over the square");
        assert!((total_h - 1.0).abs() < 1e-2, "[{tag}] pdf_h integrates to {total_h} over the hemisphere");
        // 2. Histogram of samples against the pdf integrated over each bin.
        let out = probe::run_method(&gpu, method(), &p, &format!("{SETUP}\n{BODY_SAMPLE}"), &input(&[c]), M, 2).unwrap();
        let mut obs = vec![0.0f64; B * B];
        let mut glinty = 0usize;
        for k in 0..M as usize {
            let (a, b) = (out[2 * k], out[2 * k + 1]);
            assert!(a.iter().chain(b.iter()).all(|x| x.is_finite()), "[{tag}] sample {k}: {a:?} {b:?}");
            assert!(a[2] > 0.0, "[{tag}] sample {k} has pdf 0");
            let bx = ((a[0] * B as f32) as usize).min(B - 1);
            let by = ((a[1] * B as f32) as usize).min(B - 1);
            obs[by * B + bx] += 1.0;
            // pdf of wi = pdf of h / (4 wo.h) where wi is above the horizon, else 0.
            if b[2] > 0.0 && b[3] > 0.0 {
                let want = a[2] / (4.0 * b[3]);
                assert!((a[3] - want).abs() <= 1e-4 * want, "[{tag}] sample {k}: pdf_wi {} vs {want}", a[3]);
            } else {
                assert_eq!(a[3], 0.0);
            }
            glinty += usize::from(a[2] > 0.0);
        }
        assert_eq!(glinty, M as usize);
        let s = G / B;
        let mut exp = vec![0.0f64; B * B];
        for (i, v) in sq.iter().enumerate() {
            let (x, y) = (i % G, i / G);
            exp[(y / s) * B + x / s] += v / (G * G) as f64 * f64::from(M) / total_sq;
        }
        let (chi, dof) = chi_square(&obs, &exp);
        // Wilson–Hilferty: the 1 - 1e-6 quantile of chi-square(dof) is about dof + 6.9 sqrt(2 dof) for dof ~ 250.
        let limit = dof as f64 + 6.9 * (2.0 * dof as f64).sqrt();
        // Control: the smooth lobe's pdf (uniform in the square) must be rejected at the same
        // level (p < 1e-6), so the sampler really follows the facets and the test can tell.
        let flat = vec![f64::from(M) / (B * B) as f64; B * B];
        let (chi_flat, _) = chi_square(&obs, &flat);
        eprintln!("kemppinen2025 sampler [{tag}]: chi-square {chi:.1} (dof {dof}, limit {limit:.1}); against the smooth lobe {chi_flat:.0}");
        assert!(chi < limit, "[{tag}] histogram does not follow the pdf: chi-square {chi} > {limit} (dof {dof})");
        assert!(chi_flat > limit, "[{tag}] sampler indistinguishable from the smooth lobe ({chi_flat})");
    }
}

#[test]
fn golden_kemppinen2025_uv_free_model() {
    // The UV-free mode on the test model (torus knot with UV seams), 160x160 (the default
    // preset on plane and sphere: contract.rs, `goldens`).
    use glints_render::{FrameSettings, Scene};
    let r = renderer();
    for (scene_name, golden, set) in [("model", "kemppinen2025-model-uvfree", vec![("uv_free", 1.0)])] {
        let mut scene = Scene::load(scene_name).unwrap();
        scene.set_method(method(), "default").unwrap();
        for m in scene.materials.iter_mut().filter(|m| m.glinty) {
            for (k, v) in &set {
                m.params.set(k, *v).unwrap();
            }
        }
        let o = r.render_scene(&scene, 160, 160, &FrameSettings::default()).unwrap();
        assert!(o.hdr.iter().all(|p| p.iter().all(|c| c.is_finite() && *c >= 0.0)), "{golden}: non-finite or negative radiance");
        check_golden(golden, 160, 160, &o.ldr);
    }
}

#[test]
fn kemppinen2025_uv_free_has_no_seam_where_the_uvs_have_one() {
    // A synthetic UV seam on a flat strip: the object-space position runs continuously along
    // each line, the UV jumps in the middle (u + 17.31, v from 0.5 to 2.9: unrelated cells on
    // the two sides, as where the torus knot's u = 8 meets u = 0). Samples 0.3 filter stds
    // apart share most facets, so consecutive values are strongly correlated; across a seam
    // the UV mode draws the two sides from unrelated facets and the correlation collapses —
    // the glints end on a line. The UV-free mode places facets by position: pairs across the
    // seam are as correlated as the others. Statistic: Pearson correlation of log(value /
    // smooth + 0.05) over consecutive pairs crossing the seam vs all other consecutive pairs.
    let pi = std::f64::consts::PI;
    let (wi, wo) = (r::sph(0.4, pi), r::sph(0.45, 0.1));
    let smooth = r::specular_cos(Dist::Ggx, wi, wo, 0.3, 0.3, 1.0);
    const LINES: usize = 2048;
    const PER: usize = 32; // samples per line; the seam is between samples 15 and 16
    let minor = 2e-3f32; // footprint: filter std 0.7 x 2e-3 UV
    let step = 0.3 * 0.7 * minor;
    let mut cases = Vec::with_capacity(LINES * PER);
    for l in 0..LINES {
        // Each line starts elsewhere on the grid, so the seam meets every position in a cell.
        let y0 = 0.013 * l as f32;
        let x0 = 0.5 + 0.05 * (0.618_034 * l as f32).fract();
        for k in 0..PER {
            let x = x0 + step * k as f32;
            let uv = if k < PER / 2 { [x, 0.5 + y0] } else { [x + 17.31, 2.9 + y0] };
            let mut c = case(wi, wo, uv, footprint(minor, 1.0, 0.0), [0.3, 0.3], Dist::Ggx);
            c.pos = [x, y0, 0.3];
            cases.push(c);
        }
    }
    let mut res = Vec::new();
    for (name, set) in [("UV", vec![]), ("UV-free", vec![("uv_free", 1.0)])] {
        let out = run(&with(&set), &cases);
        let f = |i: usize| (f64::from(out[i].0[0]) / smooth + 0.05).ln();
        let corr = |pairs: &[(usize, usize)]| -> f64 {
            let n = pairs.len() as f64;
            let (ma, mb) = (pairs.iter().map(|p| f(p.0)).sum::<f64>() / n, pairs.iter().map(|p| f(p.1)).sum::<f64>() / n);
            let cov = pairs.iter().map(|p| (f(p.0) - ma) * (f(p.1) - mb)).sum::<f64>() / n;
            let va = pairs.iter().map(|p| (f(p.0) - ma).powi(2)).sum::<f64>() / n;
            let vb = pairs.iter().map(|p| (f(p.1) - mb).powi(2)).sum::<f64>() / n;
            cov / (va * vb).sqrt().max(1e-30)
        };
        let across: Vec<(usize, usize)> = (0..LINES).map(|l| (l * PER + PER / 2 - 1, l * PER + PER / 2)).collect();
        let beside: Vec<(usize, usize)> = (0..LINES).flat_map(|l| (0..PER - 1).filter(|&k| k != PER / 2 - 1).map(move |k| (l * PER + k, l * PER + k + 1))).collect();
        let (ca, cb) = (corr(&across), corr(&beside));
        let z = (ca.atanh() - cb.atanh()) / (1.0 / (across.len() as f64 - 3.0) + 1.0 / (beside.len() as f64 - 3.0)).sqrt();
        eprintln!("kemppinen2025 seam [{name}]: consecutive-sample correlation across the seam {ca:.3} ({} pairs), elsewhere {cb:.3} ({} pairs); difference {z:.1} standard errors", across.len(), beside.len());
        res.push((ca, cb, z));
    }
    let (uv, free) = (res[0], res[1]);
    // Measured (lavapipe): UV across 0.05 vs elsewhere 0.97; UV-free 0.971 vs 0.975. The pairs
    // within a line overlap, so the Fisher z overstates the significance of small differences;
    // the bounds are on the correlations themselves.
    // The UV mode shows the seam (so the statistic can see one).
    assert!(uv.1 - uv.0 > 0.5, "UV mode: no visible seam (across {}, elsewhere {}, {} s.e.)", uv.0, uv.1, uv.2);
    // The UV-free mode has none: within 0.05 of the correlation elsewhere (a tenth of the drop above).
    assert!((free.1 - free.0).abs() < 0.05 && free.1 > 0.5, "UV-free mode: a seam (across {}, elsewhere {}, {} s.e.)", free.0, free.1, free.2);
}

#[test]
fn kemppinen2025_uv_free_model_image_does_not_depend_on_its_uvs() {
    // The test model (torus knot, UV seams where the tube and the knot close), rendered in the
    // UV-free mode with its own UVs and with UVs remapped (u -> 3.7 - 0.6 u, v -> fract(v + 1/2),
    // which also cuts a new seam along the middle of the tube): the images must be the same,
    // so nothing in that mode can draw a seam where the UVs have one. The UV mode, the control,
    // changes (the check can see a UV dependence).
    use glints_render::mesh::MeshKind;
    use glints_render::{FrameSettings, Scene};
    let r = renderer();
    let mut remapped = MeshKind::Model.build();
    for v in &mut remapped.vertices {
        v.uv = [3.7 - 0.6 * v.uv[0], (v.uv[1] + 0.5).fract()];
    }
    let remapped = std::sync::Arc::new(remapped);
    let mut diffs = Vec::new();
    for (name, set) in [("UV-free", vec![("uv_free", 1.0)]), ("UV", vec![])] {
        let mut scene = Scene::load("model").unwrap();
        scene.set_method(method(), "default").unwrap();
        for m in scene.materials.iter_mut().filter(|m| m.glinty) {
            for (k, v) in &set {
                m.params.set(k, *v).unwrap();
            }
        }
        let a = r.render_scene(&scene, 200, 200, &FrameSettings::default()).unwrap();
        let mut other = scene.clone();
        other.meshes.push(remapped.clone());
        for o in &mut other.objects {
            o.mesh = MeshKind::Imported(other.meshes.len() as u32 - 1);
        }
        let b = r.render_scene(&other, 200, 200, &FrameSettings::default()).unwrap();
        let la: Vec<f32> = a.hdr.iter().map(|p| luminance(*p)).collect();
        let lb: Vec<f32> = b.hdr.iter().map(|p| luminance(*p)).collect();
        let d = super::support::relative_l1(&la, &lb);
        eprintln!("kemppinen2025 model [{name}]: relative L1 between original and remapped UVs {d:.2e}");
        diffs.push(d);
    }
    assert!(diffs[0] < 1e-4, "UV-free image changes with the UVs ({})", diffs[0]);
    assert!(diffs[1] > 0.05, "control: the UV mode should change with the UVs ({})", diffs[1]);
}

/// The UV-free pixel at item 0's position twice: once with the tangent frame (t, b) = (x, y)
/// and UV uv, once with the frame turned by angle probe_in[7].x about n and UV shifted, the
/// directions expressed in each frame. Output: [eval in frame 1, eval in frame 2].
const BODY_FRAMES: &str = "
fn probe(i: u32) {
    var s = surface(i);
    let m = material(i);
    let wi = probe_in[PROBE_VEC4 * i].xyz;
    s.n = vec3f(0.0, 0.0, 1.0);
    s.t = vec3f(1.0, 0.0, 0.0);
    s.b = vec3f(0.0, 1.0, 0.0);
    let e1 = method_eval(probe_params, method_prepare(probe_params, s, m), m, wi, s.wo);
    let a = 0.3 + 0.7 * f32(i);
    let c = cos(a);
    let sn = sin(a);
    var s2 = s;
    s2.t = vec3f(c, sn, 0.0);
    s2.b = vec3f(-sn, c, 0.0);
    s2.uv = s.uv + vec2f(0.37, 5.0);
    // A direction's coordinates in the turned frame.
    let w2 = vec3f(c * wi.x + sn * wi.y, -sn * wi.x + c * wi.y, wi.z);
    s2.wo = vec3f(c * s.wo.x + sn * s.wo.y, -sn * s.wo.x + c * s.wo.y, s.wo.z);
    let e2 = method_eval(probe_params, method_prepare(probe_params, s2, m), m, w2, s2.wo);
    probe_out[2u * i] = vec4f(e1, 0.0);
    probe_out[2u * i + 1u] = vec4f(e2, 0.0);
}
";

#[test]
fn kemppinen2025_uv_free_ignores_uvs_and_tangent_frame() {
    // The UV-free mode must give the same glints whatever the UV and the tangent frame's turn
    // about the normal (isotropic roughness); the UV mode must not (control).
    let pi = std::f64::consts::PI;
    let mut rng = SplitMix64::new(3);
    let cases: Vec<Case> = (0..4096)
        .map(|_| {
            let uv = [(rng.next_f64() * 8.0) as f32, (rng.next_f64() * 8.0) as f32];
            let wi = r::sph(0.3 + 0.4 * rng.next_f64(), pi + rng.next_f64() - 0.5);
            case(wi, r::sph(0.5, 0.1), uv, footprint(4e-3, 1.3, 0.5), [0.3, 0.3], Dist::Ggx)
        })
        .collect();
    for (name, set, same) in [("UV-free", vec![("uv_free", 1.0)], true), ("UV", vec![], false)] {
        let out = run_body(&with(&set), BODY_FRAMES, &cases, 2);
        let a: Vec<f32> = out.iter().step_by(2).map(|v| v[0]).collect();
        let b: Vec<f32> = out.iter().skip(1).step_by(2).map(|v| v[0]).collect();
        let j = super::support::relative_l1(&a, &b);
        eprintln!("kemppinen2025 [{name}]: relative L1 between frames/UVs {j:.4}");
        if same {
            assert!(j < 1e-3, "{name}: glints depend on the UV or the tangent frame ({j})");
        } else {
            assert!(j > 0.3, "{name}: control — UV mode should re-draw the glints ({j})");
        }
    }
}

#[test]
fn kemppinen2025_uv_free_forward_equals_deferred() {
    // Same glints on both shading paths in the UV-free mode (the UV mode, its default: contract.rs):
    // the deferred attribute rebuild must give the position, its derivatives and the frame precisely enough for
    // the grid cells (re-drawn glints give relative L1 of order 1). Compared on linear
    // luminance over pixels both paths cover.
    use glints_render::{FrameSettings, Scene, ShadingPath};
    let r = renderer();
    for name in ["plane", "sphere"] {
        for (mode, set) in [("UV-free", vec![("uv_free", 1.0)])] {
            let mut scene = Scene::load(name).unwrap();
            scene.set_method(method(), "default").unwrap();
            for m in scene.materials.iter_mut().filter(|m| m.glinty) {
                for (k, v) in &set {
                    m.params.set(k, *v).unwrap();
                }
            }
            let f = r.render_scene(&scene, 160, 160, &FrameSettings { path: ShadingPath::Forward, ..Default::default() }).unwrap();
            let d = r.render_scene(&scene, 160, 160, &FrameSettings { path: ShadingPath::Deferred, ..Default::default() }).unwrap();
            let (mut num, mut den) = (0.0f64, 0.0f64);
            for (a, b) in f.hdr.iter().zip(&d.hdr) {
                if a[3] > 0.0 && b[3] > 0.0 {
                    num += f64::from((luminance(*a) - luminance(*b)).abs());
                    den += f64::from(luminance(*a));
                }
            }
            let l1 = num / den.max(1e-30);
            eprintln!("kemppinen2025 {name} [{mode}]: forward vs deferred relative L1 {l1:.2e}");
            assert!(d.hdr.iter().all(|p| p.iter().all(|c| c.is_finite() && *c >= 0.0)));
            // Measured (lavapipe, 2026-12-14): L1 <= 6.6e-4 (sphere, UV). Bound ~8x that.
            assert!(l1 < 0.005, "{name} [{mode}]: forward and deferred differ (L1 {l1})");
        }
    }
}

#[test]
fn kemppinen2025_offsets_in_hash_units_change_nothing() {
    // Eval takes each facet's offsets in units of 2^-24 cell (the hash words' top 24 bits as
    // they are, the pixel's offsets times 2^24, the quadratic forms' matrices times 2^-48):
    // powers of two, so every product and sum is the former one scaled and rounds the same.
    // Against the former form (positions and directions through u32_to_unit, unscaled: the
    // variant below), over random footprints and light/view pairs, UV and UV-free, GGX and
    // Beckmann, plain and coloured particles: every output the same to 1e-5 (relative).
    // Control: a wrong scale (2^23 for the offsets) changes most glinting outputs.
    let m = method();
    let variant = |subs: &[(&str, &str)]| -> &'static MethodInfo {
        let mut src = m.wgsl.to_string();
        for (from, to) in subs {
            assert!(src.contains(from), "variant: `{from}` not found in kemppinen2025.wgsl");
            src = src.replace(from, to);
        }
        let src: &'static str = Box::leak(src.into_boxed_str());
        Box::leak(Box::new(MethodInfo { wgsl: src, ..*m }))
    };
    let former = variant(&[
        ("const KEMPPINEN2025_Q: f32 = 16777216.0;", "const KEMPPINEN2025_Q: f32 = 1.0;"),
        ("const KEMPPINEN2025_Q2_INV: f32 = 3.552713678800501e-15;", "const KEMPPINEN2025_Q2_INV: f32 = 1.0;"),
        ("vec2f(b.xy >> vec2u(8u))", "vec2f(u32_to_unit(b.x), u32_to_unit(b.y))"),
        ("vec3f(b >> vec3u(8u))", "vec3f(u32_to_unit(b.x), u32_to_unit(b.y), u32_to_unit(b.z))"),
        ("vec2f(c.xy >> vec2u(8u))", "vec2f(u32_to_unit(c.x), u32_to_unit(c.y))"),
    ]);
    let wrong = variant(&[("const KEMPPINEN2025_Q: f32 = 16777216.0;", "const KEMPPINEN2025_Q: f32 = 8388608.0;")]);
    let run_on = |mi: &MethodInfo, p: &ParamValues, cases: &[Case]| -> Vec<[f32; 4]> {
        probe::run_method(&gpu(), mi, p, &format!("{SETUP}\n{BODY_EVAL}"), &input(cases), cases.len() as u32, 1).unwrap()
    };
    let pi = std::f64::consts::PI;
    let mut cases = Vec::new();
    for (k, dist) in [Dist::Ggx, Dist::Beckmann].into_iter().enumerate() {
        cases.extend(random_footprints(2048, 40 + k as u64, (1e-4, 1e-2), 16.0).into_iter().map(|(uv, fp)| case(r::sph(0.4, pi), r::sph(0.45, 0.1), uv, fp, [0.2, 0.2], dist)));
        cases.extend(random_footprints(1024, 50 + k as u64, (1e-5, 1e-3), 16.0).into_iter().map(|(uv, fp)| case(r::sph(0.6, pi + 0.2), r::sph(0.5, 0.0), uv, fp, [0.3, 0.15], dist)));
    }
    let sets = vec![with(&[]), with(&[("uv_free", 1.0)]), with(&[("particle_saturation", 0.8)]), with(&[("uv_free", 1.0), ("particle_saturation", 0.5)])];
    let differ = |a: &[[f32; 4]], b: &[[f32; 4]]| a.iter().zip(b).filter(|(x, y)| (0..3).any(|c| (x[c] - y[c]).abs() > 1e-5 * y[c].abs() + 1e-30)).count();
    let (mut nonzero, mut changed, mut control, mut total) = (0usize, 0usize, 0usize, 0usize);
    for p in &sets {
        let (a, b, c) = (run_on(m, p, &cases), run_on(former, p, &cases), run_on(wrong, p, &cases));
        nonzero += b.iter().filter(|v| v[0] > 0.0).count();
        changed += differ(&a, &b);
        control += differ(&c, &b);
        total += a.len();
    }
    eprintln!("kemppinen2025 offsets in hash units: {total} outputs, {nonzero} non-zero, {changed} differ from the former form; wrong scale: {control} differ");
    assert!(nonzero > total / 2, "only {nonzero} non-zero outputs: nothing to compare");
    assert_eq!(changed, 0, "{changed} of {total} outputs differ from the former arithmetic");
    assert!(control > nonzero / 10, "control: a wrong scale changed only {control} outputs");
}
