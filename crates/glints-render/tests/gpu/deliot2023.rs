//! `deliot2023` through the method contract, on the GPU (probe kernels over the real WGSL,
//! with the noise texture bound as the renderer binds it):
//! * finite and non-negative over grazing angles, degenerate and extreme UV derivatives and
//!   every parameter at the ends of its range;
//! * convergence: the average over many random footprints approaches the smooth Cook–Torrance
//!   BRDF of the base lobe (CPU reference, `glints_methods::reference`);
//! * no pop: per-pixel values are continuous across LOD, ratio and orientation lattice
//!   boundaries, and the expected value is flat along a footprint-size sweep.

use super::support::{f3, gpu, params_with, relative_l1 as jump, DEGENERATE_FOOTPRINTS, SWEEP_ANGLES_DEG};

fn with(set: &[(&str, f64)]) -> ParamValues {
    params_with(method(), set)
}
use glints_methods::deliot2023::noise::SplitMix64;
use glints_methods::reference::{self as r, Dist};
use glints_methods::{MethodInfo, ParamValues};
use glints_render::probe;

/// Input per item (4 vec4): [wi, ndf], [wo, glints on], [uv, alpha x, alpha y], [duv_dx, duv_dy].
/// Base colour 1, metallic 1: F0 = 1, so Fresnel is 1 and the output is D G2 / (4 cos_o).
const BODY: &str = "
fn probe(i: u32) {
    let a = probe_in[4u * i];
    let b = probe_in[4u * i + 1u];
    let c = probe_in[4u * i + 2u];
    let d = probe_in[4u * i + 3u];
    var s: GlintSurface;
    s.uv = c.xy;
    s.duv_dx = d.xy;
    s.duv_dy = d.zw;
    s.wo = b.xyz;
    s.seed = 7u;
    s.n = vec3f(0.0, 0.0, 1.0);
    let m = Material(vec3f(1.0), 1.0, c.zw, u32(a.w), 0u, 0.04, 7u, u32(b.w), 0u);
    let px = method_prepare(probe_params, s, m);
    probe_out[i] = vec4f(method_eval(probe_params, px, m, a.xyz, b.xyz), 0.0);
}
";

#[derive(Clone, Copy, Debug)]
struct Case {
    wi: [f64; 3],
    wo: [f64; 3],
    uv: [f32; 2],
    alpha: [f32; 2],
    dist: Dist,
    glints: bool,
    dx: [f32; 2],
    dy: [f32; 2],
}


fn method() -> &'static MethodInfo {
    glints_methods::method("deliot2023").expect("deliot2023 registered")
}

fn run(params: &ParamValues, cases: &[Case]) -> Vec<f32> {
    let input: Vec<[f32; 4]> = cases
        .iter()
        .flat_map(|c| {
            [
                f3(c.wi, if c.dist == Dist::Beckmann { 1.0 } else { 0.0 }),
                f3(c.wo, if c.glints { 1.0 } else { 0.0 }),
                [c.uv[0], c.uv[1], c.alpha[0], c.alpha[1]],
                [c.dx[0], c.dx[1], c.dy[0], c.dy[1]],
            ]
        })
        .collect();
    let out = probe::run_method(&gpu(), method(), params, BODY, &input, cases.len() as u32, 1).unwrap();
    out.iter().map(|v| v[0]).collect()
}


/// A footprint with minor semi-axis `minor`, ratio `ratio`, major axis at `theta` from +v.
fn footprint(minor: f32, ratio: f32, theta: f32) -> ([f32; 2], [f32; 2]) {
    let (s, c) = theta.sin_cos();
    ([-s * minor * ratio, c * minor * ratio], [c * minor, s * minor])
}

#[test]
fn deliot2023_finite_and_non_negative_everywhere() {
    // Every parameter at both ends of its range (others default), all at min, all at max.
    let sets = super::support::range_end_params(method());

    let mut cases = Vec::new();
    for dist in [Dist::Ggx, Dist::Beckmann] {
        for alpha in [[0.001f32, 0.001], [0.05, 0.3], [1.0, 1.0]] {
            for &ti in &SWEEP_ANGLES_DEG {
                for &to in &[0.0f64, 45.0, 89.9] {
                    for (k, &(dx, dy)) in DEGENERATE_FOOTPRINTS.iter().enumerate() {
                        let uv = [[0.3f32, 0.7], [-123.4, 77.7], [1e4, -3e3]][k % 3];
                        cases.push(Case { wi: r::sph(ti.to_radians(), 0.4 + k as f64), wo: r::sph(to.to_radians(), 2.0), uv, alpha, dist, glints: true, dx, dy });
                    }
                }
            }
        }
    }
    // Specular directions exactly (h = n, the NDF maximum) and below-horizon lights.
    for &t in &SWEEP_ANGLES_DEG {
        let (dx, dy) = footprint(1e-3, 1.0, 0.0);
        cases.push(Case { wi: r::sph(t.to_radians(), std::f64::consts::PI), wo: r::sph(t.to_radians(), 0.0), uv: [0.5, 0.5], alpha: [0.3, 0.3], dist: Dist::Ggx, glints: true, dx, dy });
        cases.push(Case { wi: [0.0, 0.6, -0.8], wo: r::sph(t.to_radians(), 0.0), uv: [0.5, 0.5], alpha: [0.3, 0.3], dist: Dist::Ggx, glints: true, dx, dy });
    }
    let mut nonzero = 0usize;
    for p in &sets {
        let out = run(p, &cases);
        for (k, v) in out.iter().enumerate() {
            assert!(v.is_finite() && *v >= 0.0, "params {:?}: case {k} {:?} gives {v}", p.values, cases[k]);
            nonzero += usize::from(*v > 0.0);
        }
    }
    // Not vacuous: glints do appear in the sweep.
    assert!(nonzero > cases.len() / 20, "only {nonzero} non-zero outputs");
}

#[test]
fn deliot2023_glints_off_is_the_smooth_brdf() {
    let mut cases = Vec::new();
    for ti in [0.0f64, 0.5, 1.2, 1.5] {
        for to in [0.1f64, 0.9, 1.4] {
            let (dx, dy) = footprint(2e-3, 3.0, 0.7);
            cases.push(Case { wi: r::sph(ti, 0.3), wo: r::sph(to, 2.9), uv: [0.2, 0.9], alpha: [0.2, 0.4], dist: Dist::Ggx, glints: false, dx, dy });
        }
    }
    let out = run(&method().defaults(), &cases);
    for (k, c) in cases.iter().enumerate() {
        let want = r::specular_cos(c.dist, c.wi, c.wo, 0.2, 0.4, 1.0);
        let got = f64::from(out[k]);
        assert!((got - want).abs() <= 3e-3 * want + 1e-6, "case {k}: {got} vs smooth {want}");
    }
}

/// Random footprints: uv uniform over a wide area, minor axis log-uniform, ratio log-uniform
/// in [1, 16], orientation uniform.
fn random_footprints(n: usize, seed: u64, minor_range: (f32, f32)) -> Vec<([f32; 2], [f32; 2], [f32; 2])> {
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .map(|_| {
            let uv = [(rng.next_f64() * 64.0) as f32, (rng.next_f64() * 64.0) as f32];
            let (l0, l1) = (minor_range.0.ln(), minor_range.1.ln());
            let minor = (l0 + (l1 - l0) * rng.next_f64() as f32).exp();
            let ratio = (16f32.ln() * rng.next_f64() as f32).exp();
            let theta = (rng.next_f64() * std::f64::consts::PI) as f32;
            let (dx, dy) = footprint(minor, ratio, theta);
            (uv, dx, dy)
        })
        .collect()
}

/// Mean of the glint BRDF over `n` random footprints for (wi, wo), with its standard error.
fn footprint_mean(p: &ParamValues, wi: [f64; 3], wo: [f64; 3], alpha: [f32; 2], dist: Dist, n: usize, seed: u64, minor_range: (f32, f32)) -> (f64, f64) {
    let cases: Vec<Case> = random_footprints(n, seed, minor_range).into_iter().map(|(uv, dx, dy)| Case { wi, wo, uv, alpha, dist, glints: true, dx, dy }).collect();
    let out = run(p, &cases);
    let nf = out.len() as f64;
    let mean = out.iter().map(|&v| f64::from(v)).sum::<f64>() / nf;
    let var = out.iter().map(|&v| (f64::from(v) - mean).powi(2)).sum::<f64>() / (nf - 1.0);
    (mean, (var / nf).sqrt())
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
        let cases: Vec<Case> = uvs.iter().map(|&uv| Case { wi, wo, uv, alpha: [0.3, 0.3], dist: Dist::Ggx, glints: true, dx, dy }).collect();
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

#[test]
fn deliot2023_sparkles_inside_the_highlight_with_its_mean_radiance() {
    use super::support::{luminance, renderer};
    use glints_render::{FrameSettings, Scene};
    let r = renderer();
    for name in ["plane", "sphere"] {
        let mut smooth = Scene::load(name).unwrap();
        smooth.set_method(glints_methods::method("none").unwrap(), "default").unwrap();
        let mut glinty = smooth.clone();
        glinty.set_method(method(), "default").unwrap();
        let (w, h) = (256, 256);
        let a = r.render_scene(&smooth, w, h, &FrameSettings::default()).unwrap();
        let b = r.render_scene(&glinty, w, h, &FrameSettings::default()).unwrap();
        let la: Vec<f64> = a.hdr.iter().map(|p| f64::from(luminance(*p))).collect();
        let lb: Vec<f64> = b.hdr.iter().map(|p| f64::from(luminance(*p))).collect();
        let peak = la.iter().cloned().fold(0.0, f64::max);
        // The highlight: where the smooth image is above a quarter of its peak.
        let idx: Vec<usize> = (0..la.len()).filter(|&i| la[i] > 0.25 * peak).collect();
        assert!(idx.len() > 200, "{name}: highlight of only {} pixels", idx.len());
        let ma = idx.iter().map(|&i| la[i]).sum::<f64>() / idx.len() as f64;
        let mb = idx.iter().map(|&i| lb[i]).sum::<f64>() / idx.len() as f64;
        // Sparkles: the glinty pixels spread far more than the smooth ones around their mean.
        let cv = |l: &[f64], m: f64| (idx.iter().map(|&i| (l[i] - m).powi(2)).sum::<f64>() / idx.len() as f64).sqrt() / m;
        let (ca, cb) = (cv(&la, ma), cv(&lb, mb));
        eprintln!("deliot2023 {name}: highlight {} px, mean luminance none {ma:.4} deliot2023 {mb:.4} (ratio {:.3}), spread {ca:.3} vs {cb:.3}", idx.len(), mb / ma);
        assert!(cb > 2.0 * ca + 0.2, "{name}: no sparkles (relative spread {cb} vs smooth {ca})");
        // Mean radiance over the highlight: expectation equal (convergence test); here one image, so
        // glint noise and the diffuse share allow 10 %.
        assert!((mb / ma - 1.0).abs() < 0.10, "{name}: mean highlight luminance {mb} vs none {ma}");
    }
}

#[test]
fn deliot2023_forward_equals_deferred() {
    // The same sparkles in the same places on both shading paths: the deferred attribute rebuild
    // (lighting.wgsl) must give the UV, its derivatives and the tangent frame precisely enough for the footprint, the grids and
    // the slope cells. Compared on linear luminance over pixels both paths cover.
    use super::support::{luminance, renderer};
    use glints_render::{FrameSettings, Scene, ShadingPath};
    let r = renderer();
    for name in ["plane", "sphere"] {
        for aniso in [false, true] {
            let mut scene = Scene::load(name).unwrap();
            scene.set_method(method(), "default").unwrap();
            if aniso {
                for m in &mut scene.materials {
                    m.base.alpha = [0.05, 0.4];
                }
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
            eprintln!("deliot2023 {name} (anisotropic {aniso}): forward vs deferred relative L1 {l1:.2e}, p99 {p99:.2e}");
            assert!(d.hdr.iter().all(|p| p.iter().all(|c| c.is_finite() && *c >= 0.0)));
            // Measured (lavapipe, 2026-12-16, visibility buffer): L1 <= 4.6e-5, p99 <= 1.4e-4
            // (the G-buffer's f16 derivatives gave 1.5e-3 and 3.8e-3). Re-drawn sparkles (a wrong frame, UV
            // precision loss) give L1 of order 1. Bounds ~5x the measurement.
            assert!(l1 < 0.008 && p99 < 0.02, "{name}: forward and deferred differ (L1 {l1}, p99 {p99})");
        }
    }
}
