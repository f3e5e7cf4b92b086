//! `chermain2021` on the GPU beyond the contract suite, probe kernels over the real WGSL with its
//! MIP-mapped dictionary bound as the renderer binds it:
//! * without curvature (GlintSurface.dn = 0), or with GGAA off, it IS chermain2020 (same values);
//! * with curvature GGAA changes values (control) but keeps the footprint mean at the smooth
//!   Beckmann BRDF, and makes the value along a slow rotation of the surface change less from
//!   step to step (the aliasing it removes, per pixel);
//! * with a slope correlation the glints converge to the correlated Beckmann lobe, which is
//!   checked against an independent CPU formula.

use super::support::{mean_and_se, params_with, probe_eval, random_footprints, ProbeCase as Case};
use glints_methods::reference::{self as r, Dist};
use glints_methods::{chermain2020, chermain2021, MethodInfo, ParamValues};

fn m21() -> &'static MethodInfo {
    &chermain2021::INFO
}

/// Eval (channel 0) per case on a Beckmann material.
fn run(m: &MethodInfo, p: &ParamValues, cases: &[Case]) -> Vec<f32> {
    let pc: Vec<Case> = cases.iter().map(|c| Case { dist: Dist::Beckmann, ..*c }).collect();
    probe_eval(m, p, &pc).iter().map(|v| v[0]).collect()
}

fn configs() -> Vec<([f64; 3], [f64; 3])> {
    let deg = std::f64::consts::PI / 180.0;
    [(0.0, 0.0, 0.0, 0.0), (30.0, 180.0, 30.0, 0.0), (20.0, 180.0, 45.0, 0.0), (50.0, 90.0, 10.0, 0.0), (60.0, 180.0, 60.0, 0.0), (15.0, 0.0, 35.0, 0.0)]
        .iter()
        .map(|&(ti, pi, to, po)| (r::sph(ti * deg, pi * deg), r::sph(to * deg, po * deg)))
        .collect()
}

/// Cases near the highlight (where glints are) over random footprints, with curvature `dn`.
fn cases(n: usize, seed: u64, minor: (f32, f32), alpha: [f32; 2], dn: [f32; 4]) -> Vec<Case> {
    let fps = random_footprints(n, seed, minor, 4.0);
    let cfg = configs();
    fps.into_iter()
        .enumerate()
        .map(|(k, (uv, d))| {
            let (wi, wo) = cfg[k % cfg.len()];
            Case { alpha, seed: k as u32 * 7 + 1, dn, ..Case::new(wi, wo, uv, d) }
        })
        .collect()
}

const SHARED: [&str; 6] = ["log_density", "levels", "max_anisotropy", "relative_area", "dict_alpha", "density_randomization"];

/// chermain2020's parameters with the same values as chermain2021's `p21`.
fn as_2020(p21: &ParamValues) -> ParamValues {
    let set: Vec<(&str, f64)> = SHARED.iter().map(|&n| (n, p21.get(n).unwrap())).collect();
    params_with(&chermain2020::INFO, &set)
}

#[test]
fn chermain2021_equals_chermain2020_without_curvature_or_with_ggaa_off() {
    // "With no normal map it equals chermain2020 up to the anti-aliasing": on a flat surface
    // (dn = 0) GGAA reads MIP level 0, chermain2020's dictionary bit for bit, through the same
    // cells; with kernel_size 0 the curvature is ignored. Both must give chermain2020's values.
    let curved = [0.03f32, -0.01, 0.02, 0.04];
    let mut worst = 0f64;
    let mut compared = 0;
    for (set, dn) in [(vec![("log_density", 20.0)], [0.0f32; 4]), (vec![("log_density", 14.0), ("relative_area", 0.3)], [0.0; 4]), (vec![("log_density", 20.0), ("kernel_size", 0.0)], curved), (vec![("log_density", 27.0), ("max_anisotropy", 16.0)], [0.0; 4])] {
        let p21 = params_with(m21(), &set);
        let cs = cases(4000, 11, (2e-5, 3e-3), [0.15, 0.25], dn);
        let a = run(m21(), &p21, &cs);
        let b = run(&chermain2020::INFO, &as_2020(&p21), &cs);
        for (x, y) in a.iter().zip(&b) {
            let d = f64::from((x - y).abs()) / f64::from(y.abs()).max(1e-3);
            worst = worst.max(d);
        }
        compared += b.iter().filter(|v| **v > 0.0).count();
    }
    assert!(compared > 8000, "too few non-zero values compared ({compared}): the cases miss the highlight");
    assert!(worst <= 1e-5, "chermain2021 differs from chermain2020 by up to {worst} (relative) without curvature or GGAA");
    // Control: with curvature and GGAA on, the values differ (the comparison can fail).
    let p21 = params_with(m21(), &[("log_density", 20.0)]);
    let cs = cases(4000, 11, (2e-5, 3e-3), [0.15, 0.25], curved);
    let a = run(m21(), &p21, &cs);
    let b = run(&chermain2020::INFO, &as_2020(&p21), &cs);
    let changed = a.iter().zip(&b).filter(|(x, y)| (**x - **y).abs() > 1e-3 * y.abs().max(1e-3)).count();
    assert!(changed > 400, "GGAA changed only {changed} of 4000 values under curvature");
}

/// The CPU correlated anisotropic Beckmann BRDF x cos (F = 1): D = P22 / cos^4 with
/// P22(s) = exp(-(tx^2 - 2 rho tx ty + ty^2) / (1 - rho^2)) / (pi ax ay sqrt(1 - rho^2)),
/// t = s / alpha, height-correlated Smith with alpha projected on each direction's azimuth
/// (alpha_phi^2 = ax^2 cx^2 + 2 rho ax ay cx cy + ay^2 cy^2), exact erf.
fn correlated_beckmann(wi: [f64; 3], wo: [f64; 3], ax: f64, ay: f64, rho: f64) -> f64 {
    if wi[2] <= 0.0 || wo[2] <= 0.0 {
        return 0.0;
    }
    let h = r::normalize([wi[0] + wo[0], wi[1] + wo[1], wi[2] + wo[2]]);
    let (tx, ty) = (-h[0] / h[2] / ax, -h[1] / h[2] / ay);
    let q2 = 1.0 - rho * rho;
    let p22 = (-(tx * tx - 2.0 * rho * tx * ty + ty * ty) / q2).exp() / (std::f64::consts::PI * ax * ay * q2.sqrt());
    let d = p22 / h[2].powi(4);
    let lambda = |w: [f64; 3]| {
        let (sx, sy) = (w[0] * ax, w[1] * ay);
        let at = (sx * sx + 2.0 * rho * sx * sy + sy * sy).max(0.0).sqrt() / w[2];
        if at < 1e-9 {
            return 0.0;
        }
        let a = 1.0 / at;
        (0.5 * (r::erf(a) - 1.0) + (-a * a).exp() / (2.0 * a * std::f64::consts::PI.sqrt())).max(0.0)
    };
    d / (1.0 + lambda(wi) + lambda(wo)) / (4.0 * wo[2])
}

#[test]
fn chermain2021_converges_to_the_correlated_beckmann_lobe() {
    // The slope correlation factor (eq. 18): glints on, averaged over many footprints at the
    // authors' 2020 density, equal the smooth lobe of the same correlation; the smooth lobe
    // (glints off) equals an independent CPU formula. Control: the rho = 0 lobe is far from it.
    let (ax, ay, rho) = (0.2f32, 0.35f32, 0.6f64);
    let p = params_with(m21(), &[("log_density", 27.0), ("slope_correlation", rho)]);
    let n = 1 << 14;
    let peak = correlated_beckmann([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], f64::from(ax), f64::from(ay), rho);
    let mut asserted = 0;
    for (k, (wi, wo)) in configs().into_iter().enumerate() {
        let cpu = correlated_beckmann(wi, wo, f64::from(ax), f64::from(ay), rho);
        let cs = cases(n, 100 + k as u64, (2e-4, 1e-2), [ax, ay], [0.0; 4]);
        let cs: Vec<Case> = cs.into_iter().map(|c| Case { wi, wo, ..c }).collect();
        let off: Vec<Case> = cs.iter().take(64).map(|c| Case { glints: false, ..*c }).collect();
        let smooth = f64::from(run(m21(), &p, &off)[0]);
        assert!((smooth - cpu).abs() <= 2e-3 * cpu + 1e-6, "config {k}: glints-off {smooth} vs CPU correlated Beckmann {cpu}");
        let uncorrelated = r::specular_cos(Dist::Beckmann, wi, wo, f64::from(ax), f64::from(ay), 1.0);
        let v: Vec<f64> = run(m21(), &p, &cs).iter().map(|&x| f64::from(x)).collect();
        let (mean, se) = mean_and_se(&v);
        let err = (mean - cpu).abs() / cpu;
        eprintln!("chermain2021 rho {rho} config {k}: mean {mean:.5} vs {cpu:.5} ({:+.2} %, std. error {:.2} %); uncorrelated lobe {uncorrelated:.5}", 100.0 * (mean - cpu) / cpu, 100.0 * se / cpu);
        if cpu < 0.01 * peak {
            // Beyond the dictionary's 4 sigma (chermain2020's README, "tails"): its marginals are
            // 0 there, so far-tail values are not asserted (measured: config 5, at 0.02 % of the
            // peak, -51 %).
            continue;
        }
        asserted += 1;
        assert!(err <= 0.02 + 3.0 * se / cpu, "config {k}: mean {mean} vs {cpu}: {:.2} % (std. error {:.2} %)", 100.0 * err, 100.0 * se / cpu);
        if (uncorrelated - cpu).abs() > 0.2 * cpu {
            assert!((mean - uncorrelated).abs() > 0.1 * cpu, "config {k}: the correlated mean is also the uncorrelated lobe: the control cannot fail");
        }
    }
    assert!(asserted >= 5, "only {asserted} direction pairs inside the lobe");
}

/// Frame-to-frame change of a rotating curved surface, per footprint: the light turns by
/// `step` radians a frame about the tangent frame's y axis (the half vector's slope moves by
/// about step / 2 in x), on a surface of curvature dn = (`curv`, 0, 0, `curv`) per pixel. With
/// step = 2 curv the slope moves per frame as much as across one pixel: the frames sample the
/// slope as coarsely as the pixels do, which is where point reads alias. Returns
/// sum |v_t - v_{t-1}| / sum max(v_t, v_{t-1}) over all footprints and frame pairs, and the mean.
fn rotation_flicker(p: &ParamValues, curv: f32, step: f64, frames: usize) -> (f64, f64) {
    let n = 2048;
    let base: Vec<([f32; 2], ([f32; 2], [f32; 2]))> = random_footprints(n, 9, (3e-4, 1e-3), 2.0);
    let wo = r::sph(0.5, 0.0);
    let mut all = Vec::new();
    for f in 0..frames {
        // Mirror of wo, turned by f * step about y in the tangent frame (the object rotating).
        let a = f as f64 * step;
        let wi0 = [-wo[0], -wo[1], wo[2]];
        let wi = r::normalize([wi0[0] * a.cos() + wi0[2] * a.sin(), wi0[1], -wi0[0] * a.sin() + wi0[2] * a.cos()]);
        let cs: Vec<Case> = base.iter().enumerate().map(|(k, &(uv, d))| Case { alpha: [0.2, 0.2], seed: k as u32, dn: [curv, 0.0, 0.0, curv], ..Case::new(wi, wo, uv, d) }).collect();
        all.push(run(m21(), p, &cs));
    }
    let (mut num, mut den, mut sum) = (0f64, 0f64, 0f64);
    for f in 1..frames {
        for k in 0..n {
            let (a, b) = (f64::from(all[f - 1][k]), f64::from(all[f][k]));
            num += (a - b).abs();
            den += a.max(b);
            sum += b;
        }
    }
    (num / den.max(1e-30), sum / ((frames - 1) * n) as f64)
}

#[test]
fn chermain2021_ggaa_steadies_a_slow_rotation_and_keeps_the_mean() {
    // Curvature 0.03 rad per pixel at alpha 0.2: the slope footprint is 0.03 x (0.5 / 0.2) x
    // 63 / X = 3.3 dictionary texels (a lobe is sigma 0.9 texels wide), and the slope moves as
    // much per frame (step = 2 curv): the point reads (kernel 0, chermain2020) jump from lobe
    // to lobe while the filtered reads average over what the pixel covers.
    let on = params_with(m21(), &[("log_density", 16.0)]);
    let off = params_with(m21(), &[("log_density", 16.0), ("kernel_size", 0.0)]);
    let (f_on, m_on) = rotation_flicker(&on, 0.03, 0.06, 6);
    let (f_off, m_off) = rotation_flicker(&off, 0.03, 0.06, 6);
    eprintln!("chermain2021 rotation flicker: GGAA {f_on:.4} (mean {m_on:.5}), off {f_off:.4} (mean {m_off:.5})");
    // Measured on lavapipe: 0.511 vs 0.752 (0.68x).
    assert!(f_on < 0.8 * f_off, "GGAA flicker {f_on} is not clearly below the unfiltered {f_off}");
    // The filter keeps the energy (each MIP level integrates to 1).
    assert!((m_on - m_off).abs() <= 0.05 * m_off, "GGAA changed the mean from {m_off} to {m_on}");
}

/// A `n` x `n` normal map: a checkerboard of single texels alternating between the normals `a`
/// and `b` (RGB bytes), so every MIP level from 1 up holds both half and half.
fn checker_normal_map(n: u32, a: [u8; 3], b: [u8; 3]) -> std::sync::Arc<glints_render::textures::MaterialTextures> {
    use glints_render::textures::{MaterialTextures, TexImage};
    let mut rgba8 = Vec::with_capacity((n * n * 4) as usize);
    for y in 0..n {
        for x in 0..n {
            let c = if (x + y) % 2 == 0 { a } else { b };
            rgba8.extend_from_slice(&[c[0], c[1], c[2], 255]);
        }
    }
    let img = std::sync::Arc::new(TexImage { width: n, height: n, rgba8, wrap: Default::default() });
    std::sync::Arc::new(MaterialTextures { normal: Some(img), normal_scale: 1.0, ..Default::default() })
}

/// Mean luminance of the covered pixels of each `k` x `k` block (blocks with no covered pixel
/// are left out), and the image's mean over covered pixels.
fn block_means(o: &glints_render::RenderOutput, w: usize, k: usize) -> (Vec<f64>, f64) {
    let h = o.hdr.len() / w;
    let mut blocks = Vec::new();
    for by in (0..h).step_by(k) {
        for bx in (0..w).step_by(k) {
            let (mut s, mut c) = (0f64, 0usize);
            for y in by..(by + k).min(h) {
                for x in bx..(bx + k).min(w) {
                    let p = o.hdr[y * w + x];
                    if p[3] > 0.0 {
                        s += f64::from(super::support::luminance(p));
                        c += 1;
                    }
                }
            }
            if c > 0 {
                blocks.push(s / c as f64);
            }
        }
    }
    let (s, c) = o.hdr.iter().filter(|p| p[3] > 0.0).fold((0f64, 0usize), |(s, c), p| (s + f64::from(super::support::luminance(*p)), c + 1));
    (blocks, s / c.max(1) as f64)
}

/// Median over blocks of |a - b| / max(a, b, 5 % of the brighter image's brightest block).
fn block_difference(a: &[f64], b: &[f64]) -> f64 {
    let top = a.iter().chain(b).cloned().fold(0f64, f64::max);
    let mut d: Vec<f64> = a.iter().zip(b).map(|(x, y)| (x - y).abs() / x.max(*y).max(0.05 * top)).collect();
    d.sort_by(f64::total_cmp);
    d[d.len() / 2]
}

#[test]
fn chermain2021_lean_normal_map_equals_the_widened_roughness() {
    // LEAN mapping (paper §6): a normal map far finer than a pixel, a checkerboard of two
    // normals tilted toward (+x, +y) and (-x, -y) (slopes s_a = (-0.265, -0.265), s_b =
    // (0.257, 0.257)), averages to a flat normal at every MIP level from 1 on, and its slope
    // covariance there is var_x = var_y = cov_xy = ((s_a - s_b) / 2)^2 = v. chermain2021 adds it
    // to the material's (alpha^2 / 2, alpha^2 / 2, 0): alpha' = sqrt(alpha^2 + 2 v) on both
    // axes and the correlation rho' = v / (alpha^2 / 2 + v). So the normal-mapped plane must
    // look like the unmapped plane with roughness alpha' and slope_correlation rho': per 8x8
    // block and over the image. chermain2020, which sees only the (flat) filtered normal, and
    // the unwidened plane must not.
    use glints_render::textures::normal_texel_slope;
    use glints_render::{FrameSettings, Scene, ShadingPath};
    let r = super::support::renderer();
    let (ca, cb) = ([160u8, 160, 250], [96u8, 96, 250]);
    let (sa, sb) = (normal_texel_slope(ca, 1.0), normal_texel_slope(cb, 1.0));
    let v = f64::from((sa[0] - sb[0]) / 2.0).powi(2);
    assert_eq!(sa[0], sa[1]);
    let alpha = 0.1f64;
    let alpha_w = (alpha * alpha + 2.0 * v).sqrt();
    let rho_w = v / (0.5 * alpha * alpha + v);
    assert!(alpha_w > 3.0 * alpha && rho_w > 0.5, "the test's bumps must widen and correlate the lobe clearly ({alpha_w}, {rho_w})");
    // 1024^2 texels over the plane's UV square: at 128 px some 8 texels a pixel, MIP level >= 1
    // on every pixel (where the checkerboard's filtered covariance is exact).
    let mapped = checker_normal_map(1024, ca, cb);
    let scene = |id: &str, a: f64, rho: f64, tex: bool| {
        let mut s = Scene::load("plane").unwrap();
        s.set_method(glints_methods::method(id).unwrap(), "default").unwrap();
        for m in &mut s.materials {
            m.base.base_color = [0.9, 0.9, 0.9];
            m.base.metallic = 1.0;
            m.base.alpha = [a as f32; 2];
            if rho != 0.0 {
                m.params.set("slope_correlation", rho).unwrap();
            }
            m.textures = tex.then(|| mapped.clone());
        }
        s
    };
    let (w, k) = (128usize, 8usize);
    let go = |s: &Scene, path| r.render_scene(s, w as u32, w as u32, &FrameSettings { path, ..Default::default() }).unwrap();
    let lean_f = go(&scene("chermain2021", alpha, 0.0, true), ShadingPath::Forward);
    let lean_d = go(&scene("chermain2021", alpha, 0.0, true), ShadingPath::Deferred);
    let wide = go(&scene("chermain2021", alpha_w, rho_w, false), ShadingPath::Forward);
    let wide_uncorr = go(&scene("chermain2021", alpha_w, 0.0, false), ShadingPath::Forward);
    let narrow = go(&scene("chermain2021", alpha, 0.0, false), ShadingPath::Forward);
    let ch20 = go(&scene("chermain2020", alpha, 0.0, true), ShadingPath::Forward);
    for (what, o) in [("forward", &lean_f), ("deferred", &lean_d)] {
        assert!(o.hdr.iter().all(|p| p.iter().all(|c| c.is_finite() && *c >= 0.0)), "{what}: non-finite or negative radiance on the normal-mapped plane");
    }
    let (b_lean, m_lean) = block_means(&lean_f, w, k);
    let (b_lean_d, _) = block_means(&lean_d, w, k);
    let (b_wide, m_wide) = block_means(&wide, w, k);
    let (b_uncorr, _) = block_means(&wide_uncorr, w, k);
    let (b_narrow, m_narrow) = block_means(&narrow, w, k);
    let (b_ch20, m_ch20) = block_means(&ch20, w, k);
    let d_wide = block_difference(&b_lean, &b_wide);
    let d_paths = block_difference(&b_lean, &b_lean_d);
    let d_uncorr = block_difference(&b_lean, &b_uncorr);
    let d_narrow = block_difference(&b_lean, &b_narrow);
    let d_ch20 = block_difference(&b_ch20, &b_wide);
    eprintln!(
        "LEAN: alpha 0.1 -> alpha' {alpha_w:.4}, rho' {rho_w:.4}; image means: mapped {m_lean:.5}, widened {m_wide:.5}, unmapped {m_narrow:.5}, chermain2020 mapped {m_ch20:.5}; \
         median block difference: mapped vs widened {d_wide:.4}, forward vs deferred {d_paths:.4}, mapped vs widened without rho {d_uncorr:.4}, mapped vs unmapped {d_narrow:.4}, chermain2020 mapped vs widened {d_ch20:.4}"
    );
    // Tolerances: the mapped plane's filtered normal is tilted by the checkerboard's mean slope
    // (-0.004 per axis: 8-bit 128 is not 0) and its moments are f16 (5e-4 relative); the glint
    // cells are the same. So block means within 5 % (median) and the image mean within 2 %.
    assert!(d_wide < 0.05, "normal-mapped chermain2021 differs from the widened roughness by {d_wide} (median block)");
    assert!((m_lean - m_wide).abs() < 0.02 * m_wide, "image mean {m_lean} vs widened {m_wide}");
    assert!(d_paths < 0.05, "forward and deferred differ by {d_paths} (median block) on the normal-mapped plane");
    // Controls (the comparison can fail): the widened lobe without its correlation, the
    // unwidened plane, and chermain2020 on the same normal map are all far from it.
    for (what, d) in [("the widened lobe without rho", d_uncorr), ("the unmapped alpha-0.1 plane", d_narrow), ("chermain2020 on the normal map", d_ch20)] {
        assert!(d > 3.0 * d_wide.max(0.02), "{what} is not far from the normal-mapped plane ({d} vs {d_wide})");
    }
}
