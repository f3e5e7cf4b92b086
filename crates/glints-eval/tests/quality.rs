//! `glints quality` on the GPU (lavapipe in CI): the explicit-flake reference converges to the
//! smooth BRDF, and the record packing that method and reference share is right.

use glints_eval::quality::kernel::{FlakeParams, Kernel, QMaterial};
use glints_eval::quality::views::{self, Record, Smooth};
use glints_eval::quality::{self, metrics};
use glints_methods::reference::{self as cpu, Dist};
use glints_methods::rng::SplitMix64;
use glints_render::{Gpu, GpuOptions};
use std::sync::{Arc, OnceLock};

fn gpu() -> Arc<Gpu> {
    static GPU: OnceLock<Arc<Gpu>> = OnceLock::new();
    GPU.get_or_init(|| {
        let opts = GpuOptions { adapter: std::env::var("GLINTS_TEST_ADAPTER").ok(), ..GpuOptions::vulkan() };
        Arc::new(Gpu::new(&opts).unwrap_or_else(|e| panic!("GPU tests need a Vulkan adapter and found none: {e}")))
    })
    .clone()
}

/// A record with an isotropic footprint of `duv` UV per pixel at `uv`, directions in the tangent frame.
fn record(uv: [f32; 2], duv: f32, wi: [f64; 3], wo: [f64; 3]) -> Record {
    let mut r = Record::default();
    r.0[0] = [uv[0], uv[1], duv, 0.0];
    r.0[1] = [0.0, duv, 1.0, 1.0];
    r.0[2] = [uv[0], 0.0, uv[1], 1.0];
    r.0[3] = [duv, 0.0, 0.0, 0.0];
    r.0[4] = [0.0, 0.0, duv, 0.0];
    r.0[5] = [1.0, 0.0, 0.0, 0.0];
    r.0[6] = [0.0, 0.0, 1.0, 0.0];
    r.0[7] = [0.0, 1.0, 0.0, 0.0];
    r.0[8] = [wo[0] as f32, wo[1] as f32, wo[2] as f32, 0.0];
    r.0[9] = [wi[0] as f32, wi[1] as f32, wi[2] as f32, 0.0];
    r
}

#[test]
fn reference_footprint_average_converges_to_the_smooth_brdf() {
    // Dense flakes (1e8 per UV², lobe sigma 0.03) under footprints of 0.004 UV: about 2.5e4
    // flakes light each pixel, so the per-pixel noise is ~1 % and the mean over 512 random
    // footprints per direction pair is ~0.05 %. The remaining bias is the lobe's blur of D,
    // (D * g)(h) - D(h) ~ -2 sigma² / alpha² D = -1.4 % at the peak for alpha 0.5 (less off
    // the peak): the tolerance is 2.5 %. Would catch a wrong normalization of the footprint or
    // lobe kernels (their truncation at 3 sigma alone is 1.1 % each), a wrong thinning bound,
    // a wrong Poisson mean, or G2/F/cos terms that differ from the Cook–Torrance model.
    for (ndf, dist) in [(1u32, Dist::Beckmann), (0u32, Dist::Ggx)] {
        let mat = QMaterial { alpha: [0.5, 0.5], ndf, f0: 0.9, seed: 3 };
        let fp = FlakeParams { lambda: 1e8, sigma: 0.03, cell: 0.004, bin: 0.09, pixel_sigma: 0.5, max_cells: 64 };
        let k = Kernel::reference(&gpu(), &mat, &fp).unwrap();
        let mut rng = SplitMix64::new(11);
        for (ti, po, ph) in [(0.5f64, 0.5f64, 0.0f64), (0.9, 0.3, 0.5), (0.3, 1.1, -0.4)] {
            let wi = cpu::sph(ti, ph);
            let wo = cpu::sph(po, ph + std::f64::consts::PI);
            let recs: Vec<Record> = (0..512).map(|_| record([(rng.next_f64() * 50.0 - 25.0) as f32, (rng.next_f64() * 50.0 - 25.0) as f32], 0.004, wi, wo)).collect();
            let out = k.run(&recs).unwrap();
            let mean = out.iter().map(|o| f64::from(o[0])).sum::<f64>() / out.len() as f64;
            let smooth = cpu::specular_cos(dist, wi, wo, 0.5, 0.5, 0.9);
            let est = out.iter().filter(|o| o[3] > 0.5).count();
            eprintln!("{dist:?} wi {ti} wo {po}: reference mean {mean:.5} smooth {smooth:.5} ratio {:.4} (estimated pixels {est})", mean / smooth);
            assert!((mean / smooth - 1.0).abs() < 0.025, "{dist:?} theta_i {ti} theta_o {po}: reference {mean} vs smooth {smooth}");
            assert!(out.iter().all(|o| o[0].is_finite() && o[0] >= 0.0));
        }
    }
}

/// `record` under an area light: the contract's AreaLight (tangent frame) in vec4s 10-12,
/// vec4 9's w = 1, radiance 1.
fn area_record(uv: [f32; 2], duv: f32, wo: [f64; 3], shape: u32, c: [f32; 3], ex: [f32; 3], ey: [f32; 3], radius: f32) -> Record {
    let mut r = record(uv, duv, [0.0, 0.0, 1.0], wo);
    r.0[9][3] = 1.0;
    r.0[10] = [c[0], c[1], c[2], shape as f32];
    r.0[11] = [ex[0], ex[1], ex[2], radius];
    r.0[12] = [ey[0], ey[1], ey[2], 0.0];
    r
}

#[test]
fn area_reference_converges_to_the_smooth_brdf_integrated_over_the_light() {
    // Flakes lit by the share K of their lobe inside the emitter's half-vector region
    // (reference_eval_area): at 1e9 flakes per UV² a 0.004-UV footprint holds ~400-2800
    // flakes' worth reflecting a 0.3-1 m light 3 m away (the mean over 512 footprints ~0.3 %
    // noise); the mean must match the smooth BRDF integrated over the light (64² quadrature,
    // Kernel::smooth_area) within 2 %, less the lobe's blur (σ = 0.03 here: measured
    // -1.2..-1.6 %, about -15 σ², also in a Python integration of K). Would catch a wrong
    // Jacobian (the 4 (wo.h) of dω = 4 (wo.h) dω_h: a factor 4 or cos off), a wrong K (its
    // integral over the flakes' normals is the region's area), a wrong ray/emitter test or
    // emitting side, a search box that misses bins (energy lost), or a wrong G2/F.
    let mat = QMaterial { alpha: [0.5, 0.5], ndf: 1, f0: 0.9, seed: 3 };
    let fp = FlakeParams { lambda: 1e9, sigma: 0.03, cell: 0.004, bin: 0.09, pixel_sigma: 0.5, max_cells: 64 };
    let gpu = gpu();
    let k = Kernel::reference(&gpu, &mat, &fp).unwrap();
    let kq = Kernel::smooth_area(&gpu, &mat, &fp).unwrap();
    let mut rng = SplitMix64::new(5);
    let v3 = |v: [f64; 3], s: f64| [(v[0] * s) as f32, (v[1] * s) as f32, (v[2] * s) as f32];
    let mut hits_by_size = Vec::new();
    for (name, ti, po, half) in [("rect", 0.5f64, 0.5f64, 0.3f64), ("rect", 0.9, 0.3, 0.3), ("rect", 0.5, 0.5, 0.15), ("sphere", 0.5, 0.5, 0.3), ("sphere", 0.3, 1.0, 0.5)] {
        let wc = cpu::sph(ti, 0.0);
        let wo = cpu::sph(po, std::f64::consts::PI);
        // Rect facing the shading point: normal -wc, edges perpendicular to it.
        let e1 = cpu::normalize([wc[2], 0.0, -wc[0]]);
        let e2 = [wc[1] * e1[2] - wc[2] * e1[1], wc[2] * e1[0] - wc[0] * e1[2], wc[0] * e1[1] - wc[1] * e1[0]];
        // cross(ex, ey) must point back at the point (-wc): swap if needed.
        let cr = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]];
        let (ex, ey) = if cr[0] * wc[0] + cr[1] * wc[1] + cr[2] * wc[2] < 0.0 { (e1, e2) } else { (e2, e1) };
        let (shape, ex, ey, radius) = if name == "rect" { (0u32, v3(ex, half), v3(ey, half), 0.0) } else { (2u32, [0.0; 3], [0.0; 3], half as f32) };
        let recs: Vec<Record> = (0..512).map(|_| area_record([(rng.next_f64() * 50.0 - 25.0) as f32, (rng.next_f64() * 50.0 - 25.0) as f32], 0.004, wo, shape, v3(wc, 3.0), ex, ey, radius)).collect();
        let out = k.run(&recs).unwrap();
        let q = kq.run(&recs).unwrap();
        let mean = out.iter().map(|o| f64::from(o[0])).sum::<f64>() / out.len() as f64;
        let smooth = q.iter().map(|o| f64::from(o[0])).sum::<f64>() / q.len() as f64;
        let hits = out.iter().map(|o| f64::from(o[1])).sum::<f64>() / out.len() as f64;
        let est = out.iter().filter(|o| o[3] > 0.5).count();
        eprintln!("{name} {half} at {ti}, wo {po}: reference mean {mean:.5e} smooth (quadrature) {smooth:.5e} ratio {:.4}; {hits:.1} flakes per pixel (estimated pixels {est})", mean / smooth);
        assert!(smooth > 0.0 && (mean / smooth - 1.0).abs() < 0.02, "{name} at {ti}/{po}: reference {mean} vs smooth {smooth}");
        assert!(out.iter().all(|o| o[0].is_finite() && o[0] >= 0.0));
        if name == "rect" && ti == 0.5 {
            hits_by_size.push((half, hits));
        }
        // Its back: the same rect turned away (cross(ey, ex)) reflects nothing.
        if name == "rect" {
            let back: Vec<Record> = recs.iter().map(|r| {
                let mut r = *r;
                r.0.swap(11, 12);
                r
            }).collect();
            let b = k.run(&back).unwrap();
            assert!(b.iter().all(|o| o[0] == 0.0 && o[1] == 0.0), "{name}: flakes reflect the back of a one-sided emitter");
        }
    }
    // A rect of twice the side (4x the area, 4x the half-vector region) lights about 4x the
    // flakes: the glint statistics follow the light's size.
    let ratio = hits_by_size[0].1 / hits_by_size[1].1;
    assert!((3.0..5.0).contains(&ratio), "flakes lit: {hits_by_size:?}");
}

/// erf by Abramowitz & Stegun 7.1.26, as the shaders' `erf_approx`.
fn erf_as(x: f64) -> f64 {
    let a = x.abs();
    let t = 1.0 / (1.0 + 0.3275911 * a);
    let poly = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
    x.signum() * (1.0 - poly * (-a * a).exp())
}

/// The share of a sphere light's half-vector region that a flake's lobe covers (reference.wgsl's
/// cap rule, in f64): `u` the flake's mirror direction in the cap's coordinates (|u| <= 1 on the
/// cap), `rot` the principal frame, `sd` the lobe's stds in units of the semi-axes.
fn cpu_cap_share(u: [f64; 2], rot: [f64; 2], sd: [f64; 2]) -> f64 {
    let mut mu = [rot[0] * u[0] + rot[1] * u[1], -rot[1] * u[0] + rot[0] * u[1]];
    let mut sd = sd;
    let smax = sd[0].max(sd[1]);
    let d = (mu[0] * mu[0] + mu[1] * mu[1]).sqrt();
    if d >= 1.0 + 3.5 * smax {
        return 0.0;
    }
    if d <= 1.0 - 3.5 * smax {
        return 1.0;
    }
    if sd[0].min(sd[1]) >= 5.0 {
        let z = [mu[0] / sd[0], mu[1] / sd[1]];
        return (-0.5 * (z[0] * z[0] + z[1] * z[1])).exp() / (2.0 * sd[0] * sd[1]);
    }
    if sd[0] > sd[1] {
        mu.swap(0, 1);
        sd.swap(0, 1);
    }
    let strip = |c: f64, hw: f64, k: f64| if hw * k < 1e-2 { 2.0 * hw * k / std::f64::consts::PI.sqrt() * (-(c * k) * (c * k)).exp() } else { (0.5 * (erf_as((hw - c) * k) + erf_as((hw + c) * k))).max(0.0) };
    let lo = (mu[0] - 3.0 * sd[0]).clamp(-1.0, 1.0).asin();
    let hi = (mu[0] + 3.0 * sd[0]).clamp(-1.0, 1.0).asin();
    if hi <= lo {
        return 0.0;
    }
    let nodes = [(0.1834346424956498, 0.3626837833783620), (0.5255324099163290, 0.3137066458778873), (0.7966664774136267, 0.2223810344533745), (0.9602898564975363, 0.1012285362903763)];
    let mut acc = 0.0;
    for (x, w) in nodes {
        for x in [-x, x] {
            let ph = 0.5 * (lo + hi) + 0.5 * (hi - lo) * x;
            let z = (ph.sin() - mu[0]) / sd[0];
            acc += w * (-0.5 * z * z).exp() / (sd[0] * (2.0 * std::f64::consts::PI).sqrt()) * strip(mu[1], ph.cos(), std::f64::consts::FRAC_1_SQRT_2 / sd[1]) * ph.cos();
        }
    }
    (acc * 0.5 * (hi - lo) / 0.99730020393).clamp(0.0, 1.0)
}

/// A CPU copy of `reference_eval_area` (f32 where the shader is, the same hash and draws) for
/// a sphere light and an isotropic footprint: (value, the flakes' summed shares K of the
/// light). The footprint weight, K, G2 and F in f64 (they do not decide which flakes are drawn).
fn cpu_reference_area_sphere(uv: [f32; 2], duv: f32, wo: [f32; 3], c: [f32; 3], radius: f32, mat: &QMaterial, fp: &FlakeParams) -> (f64, f64) {
    fn pcg(v: u32) -> u32 {
        let state = v.wrapping_mul(747796405).wrapping_add(2891336453);
        let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277803737);
        (word >> 22) ^ word
    }
    let next = |st: &mut u32| {
        *st = pcg(*st);
        (*st >> 8) as f32 * (1.0 / 16777216.0)
    };
    let (cell, bin, lambda, alpha) = (fp.cell as f32, fp.bin as f32, fp.lambda as f32, mat.alpha[0]);
    let ndf = |m: [f32; 2]| {
        let z2 = 1.0 - m[0] * m[0] - m[1] * m[1];
        if z2 <= 0.0 { return 0.0f32; }
        let e = (m[0] * m[0] + m[1] * m[1]) / (alpha * alpha) / z2;
        (-e).exp() / (std::f32::consts::PI * alpha * alpha * z2 * z2)
    };
    let dmax = |lo: [f32; 2], hi: [f32; 2]| {
        let near = [0f32.clamp(lo[0], hi[0]), 0f32.clamp(lo[1], hi[1])];
        [near, lo, [hi[0], lo[1]], [lo[0], hi[1]], hi].iter().map(|m| ndf(*m)).fold(0.0f32, f32::max) * 1.05
    };
    let poisson = |mu: f32, st: &mut u32| -> u32 {
        if mu <= 0.0 { return 0; }
        assert!(mu <= 30.0, "the copy has the sequential search only");
        let u = next(st);
        let (mut p, mut k) = ((-mu).exp(), 0u32);
        let mut cdf = p;
        while u > cdf && k < 200 {
            k += 1;
            p *= mu / k as f32;
            cdf += p;
        }
        k
    };
    let hash = |cx: i32, cy: i32, bx: i32, by: i32| {
        let mut h = pcg(mat.seed ^ 0x9e3779b9);
        for v in [cx, cy, bx, by] {
            h = pcg(h ^ v as u32);
        }
        h
    };
    // The footprint (isotropic: a = c = s^2 duv^2 + reg, b = 0).
    let reg = (1e-3 * cell) * (1e-3 * cell);
    let a = (fp.pixel_sigma as f32).powi(2) * duv * duv + reg;
    let ext = 3.0 * a.sqrt();
    let c0 = [((uv[0] - ext) / cell).floor() as i32, ((uv[1] - ext) / cell).floor() as i32];
    let c1 = [((uv[0] + ext) / cell).floor() as i32, ((uv[1] + ext) / cell).floor() as i32];
    // The half-vector box.
    let dot = |x: [f32; 3], y: [f32; 3]| x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
    let dist = dot(c, c).sqrt();
    let beta = (radius / dist).clamp(0.0, 1.0).asin();
    let wc = [c[0] / dist, c[1] / dist, c[2] / dist];
    let th = dot(wc, wo).clamp(-1.0, 1.0).acos() + beta;
    assert!(th < std::f32::consts::PI - 1e-3);
    let hs = [wc[0] + wo[0], wc[1] + wo[1], wc[2] + wo[2]];
    let hl = dot(hs, hs).sqrt();
    let e = beta / (2.0 * (0.5 * th).cos()) * 1.001 + 1e-6 + 3.5 * fp.sigma as f32;
    // The cap's frame and the ellipse of its half vectors (reference_eval_area), in f64.
    let f64v = |v: [f32; 3]| [f64::from(v[0]), f64::from(v[1]), f64::from(v[2])];
    let (wc64, wo64) = (f64v(wc), f64v(wo));
    let d64 = |x: [f64; 3], y: [f64; 3]| x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
    let ow = d64(wo64, wc64);
    let e1 = cpu::normalize([wo64[0] - wc64[0] * ow, wo64[1] - wc64[1] * ow, wo64[2] - wc64[2] * ow]);
    let e2 = [wc64[1] * e1[2] - wc64[2] * e1[1], wc64[2] * e1[0] - wc64[0] * e1[2], wc64[0] * e1[1] - wc64[1] * e1[0]];
    let tb = f64::from(beta).tan();
    let hdisk = |e: [f64; 3], sgn: f64| {
        let w = cpu::normalize([wc64[0] + sgn * tb * e[0], wc64[1] + sgn * tb * e[1], wc64[2] + sgn * tb * e[2]]);
        let h = cpu::normalize([w[0] + wo64[0], w[1] + wo64[1], w[2] + wo64[2]]);
        [h[0], h[1]]
    };
    let sec = |e: [f64; 3]| {
        let (p, m) = (hdisk(e, 1.0), hdisk(e, -1.0));
        [0.5 * (p[0] - m[0]), 0.5 * (p[1] - m[1])]
    };
    let (sa, sb) = (sec(e1), sec(e2));
    let (gp, gq, gr) = (sa[0] * sa[0] + sa[1] * sa[1], sa[0] * sb[0] + sa[1] * sb[1], sb[0] * sb[0] + sb[1] * sb[1]);
    let disc = (0.25 * (gp - gr) * (gp - gr) + gq * gq).sqrt();
    let (s1, s2) = ((0.5 * (gp + gr) + disc).sqrt(), (0.5 * (gp + gr) - disc).max(0.0).sqrt());
    let ang = 0.5 * (2.0 * gq).atan2(gp - gr);
    let (rot, sd) = ([ang.cos(), ang.sin()], [fp.sigma / s1, fp.sigma / s2]);
    let lo_d = [(hs[0] / hl - e).max(-1.0), (hs[1] / hl - e).max(-1.0)];
    let hi_d = [(hs[0] / hl + e).min(1.0), (hs[1] / hl + e).min(1.0)];
    let b0 = [(lo_d[0] / bin).floor() as i32, (lo_d[1] / bin).floor() as i32];
    let b1 = [(hi_d[0] / bin).floor() as i32, (hi_d[1] / bin).floor() as i32];
    let ncb = ((c1[0] - c0[0] + 1) * (c1[1] - c0[1] + 1) * (b1[0] - b0[0] + 1) * (b1[1] - b0[1] + 1)) as u32;
    let kmax = (32768 / ncb.max(1)).max(1);
    let (mut sum, mut hits) = (0.0f64, 0.0f64);
    for bx in b0[0]..=b1[0] {
        for by in b0[1]..=b1[1] {
            let lo = [bx as f32 * bin, by as f32 * bin];
            let dm = dmax(lo, [lo[0] + bin, lo[1] + bin]);
            if dm <= 0.0 { continue; }
            let mu = lambda * cell * cell * bin * bin * dm;
            for cx in c0[0]..=c1[0] {
                for cy in c0[1]..=c1[1] {
                    let mut st = hash(cx, cy, bx, by);
                    let n = poisson(mu, &mut st);
                    let ne = n.min(kmax);
                    let (mut part, mut part_k) = (0.0f64, 0.0f64);
                    for _ in 0..ne {
                        let pu = [(cx as f32 + next(&mut st)) * cell, (cy as f32 + next(&mut st)) * cell];
                        let md = [lo[0] + next(&mut st) * bin, lo[1] + next(&mut st) * bin];
                        let keep = next(&mut st) * dm < ndf(md);
                        let du = [pu[0] - uv[0], pu[1] - uv[1]];
                        let q = (du[0] * du[0] + du[1] * du[1]) / a;
                        if !keep || q >= 9.0 { continue; }
                        let mz = (1.0 - md[0] * md[0] - md[1] * md[1]).max(0.0).sqrt();
                        if mz <= 0.0 { continue; }
                        let m = [md[0], md[1], mz];
                        let om = dot(wo, m);
                        if om <= 0.0 { continue; }
                        let r = [2.0 * om * m[0] - wo[0], 2.0 * om * m[1] - wo[1], 2.0 * om * m[2] - wo[2]];
                        if r[2] <= 0.0 { continue; }
                        let r64 = f64v(r);
                        let rc = d64(r64, wc64);
                        if rc <= 0.0 { continue; }
                        let k = cpu_cap_share([d64(r64, e1) / (rc * tb), d64(r64, e2) / (rc * tb)], rot, sd);
                        if k <= 0.0 { continue; }
                        part += (-0.5 * f64::from(q)).exp() * k * cpu::g2(Dist::Beckmann, r64, wo64, f64::from(alpha), f64::from(alpha)) * cpu::fresnel_schlick(f64::from(mat.f0), f64::from(om)) * f64::from(om) / f64::from(mz);
                        part_k += k;
                    }
                    sum += part * f64::from(n) / f64::from(ne.max(1));
                    hits += part_k * f64::from(n) / f64::from(ne.max(1));
                }
            }
        }
    }
    let norm_k = 1.0 / (2.0 * std::f64::consts::PI * f64::from(a) * 0.98889100346);
    (sum * norm_k / (fp.lambda * wo64[2]), hits)
}

#[test]
fn area_reference_does_not_depend_on_its_neighbours_in_the_workgroup() {
    // The energy fault of docs/quality-method.md: the same area-light records gave 0.95 of the
    // quadrature dispatched one per call and 0.40 when 16 shared a workgroup (fine normal bins,
    // a large light). Cause: llvmpipe's cap of 65535 loop iterations per invocation over all
    // its loops, counted per SIMD vector (reference.wgsl, Q_ITER_BUDGET); the reference now runs
    // in passes below it. Each pixel's value must depend on its own record only: 16 records
    // together (one workgroup of 64 lanes, 16 busy) and each alone, bit for bit; each must light
    // the flakes a CPU copy of the reference lights, by their summed shares K of the light
    // (before the fix: 0.47 and 0.71 of them);
    // and the batch's mean must be near the quadrature (the CPU copy: 1.011).
    let mat = QMaterial { alpha: [0.5, 0.5], ndf: 1, f0: 0.9, seed: 3 };
    // deliot2023's fine bins (0.006, ~1150 bins under this light) at 1e9 flakes per UV².
    let fp = FlakeParams { lambda: 1e9, sigma: 0.0024, cell: 0.004, bin: 0.006, pixel_sigma: 0.5, max_cells: 64 };
    let gpu = gpu();
    let k = Kernel::reference(&gpu, &mat, &fp).unwrap();
    let kq = Kernel::smooth_area(&gpu, &mat, &fp).unwrap();
    let wc = cpu::sph(0.5, 0.0);
    let wo = cpu::sph(0.5, std::f64::consts::PI);
    let c = [(wc[0] * 3.0) as f32, (wc[1] * 3.0) as f32, (wc[2] * 3.0) as f32];
    let mut rng = SplitMix64::new(9);
    let recs: Vec<Record> = (0..16).map(|_| area_record([(rng.next_f64() * 50.0 - 25.0) as f32, (rng.next_f64() * 50.0 - 25.0) as f32], 0.004, wo, 2, c, [0.0; 3], [0.0; 3], 0.5)).collect();
    let together = k.run(&recs).unwrap();
    let alone: Vec<[f32; 4]> = recs.iter().flat_map(|r| k.run(std::slice::from_ref(r)).unwrap()).collect();
    let q = kq.run(&recs).unwrap();
    let sum = |v: &[[f32; 4]]| v.iter().map(|o| f64::from(o[0])).sum::<f64>();
    let smooth = sum(&q);
    eprintln!("area reference over the quadrature: together {:.4}, alone {:.4}; flakes per pixel {:.1}", sum(&together) / smooth, sum(&alone) / smooth, together.iter().map(|o| f64::from(o[1])).sum::<f64>() / 16.0);
    let wo32 = [wo[0] as f32, wo[1] as f32, wo[2] as f32];
    let cpu: Vec<(f64, f64)> = recs.iter().map(|r| cpu_reference_area_sphere([r.0[0][0], r.0[0][1]], 0.004, wo32, c, 0.5, &mat, &fp)).collect();
    let cpu_sum = cpu.iter().map(|x| x.0).sum::<f64>();
    eprintln!("CPU copy over the quadrature: {:.4}; flakes per pixel {:.1}", cpu_sum / smooth, cpu.iter().map(|x| f64::from(x.1)).sum::<f64>() / 16.0);
    for (i, (a, b)) in together.iter().zip(&alone).enumerate() {
        assert_eq!(a, b, "record {i}: together {a:?}, alone {b:?}");
        // The same flakes as the CPU copy (f32 rounding may flip a flake on an edge).
        let (h, hc) = (f64::from(a[1]), f64::from(cpu[i].1));
        assert!((h - hc).abs() <= 2.0 + 0.002 * hc, "record {i}: the GPU lit {h} flakes, the CPU copy {hc}: flakes are lost");
    }
    // 16 pixels of ~2500 lit flakes each: the mean's noise is ~1 %; 5 % catches a lost third.
    assert!((sum(&together) / smooth - 1.0).abs() < 0.05, "together {} alone {} quadrature {smooth}", sum(&together), sum(&alone));
}

#[test]
fn area_reference_of_a_tiny_light_is_the_point_light_reference() {
    // The reference's flakes keep their lobe under area lights (reference.wgsl: each reflects
    // the share K of its lobe inside the emitter's half-vector region), so as a light shrinks
    // far below the lobe its image must become the point-light reference's of the light's
    // centre times the solid angle, glint for glint (issue 20's must-show (i), for the
    // reference). Sparse flakes (2e5 per UV², lobe 0.01) over 64 x 64 footprints of 0.004 UV:
    // most pixels black, a few bright. Lights of angular radius 1e-3 at 3 m: their half-vector
    // region is ~20x narrower than the lobe, so K = A_H g(h - m) up to ~(size / lobe)² ≈ 0.3 %;
    // the point reference truncates its lobe at 3 std and renormalizes (1.1 %), the area one
    // reaches 3.5 std: per pixel within 3 % + a tail flake's share, summed within 2 %. Mirror
    // flakes (the reference before) light ~(1/20)² as many flakes: almost every pixel black.
    let mat = QMaterial { alpha: [0.5, 0.5], ndf: 1, f0: 0.9, seed: 5 };
    let fp = FlakeParams { lambda: 2e5, sigma: 0.01, cell: 0.004, bin: 0.03, pixel_sigma: 0.5, max_cells: 64 };
    let k = Kernel::reference(&gpu(), &mat, &fp).unwrap();
    let wc = cpu::sph(0.4, 0.0);
    let wo = cpu::sph(0.4, std::f64::consts::PI);
    let c = [(wc[0] * 3.0) as f32, (wc[1] * 3.0) as f32, (wc[2] * 3.0) as f32];
    let grid = |i: usize| [(i % 64) as f32 * 0.004, (i / 64) as f32 * 0.004];
    let point: Vec<Record> = (0..4096).map(|i| record(grid(i), 0.004, wc, wo)).collect();
    let p = k.run(&point).unwrap();
    let lit = p.iter().filter(|o| o[0] > 0.0).count();
    assert!(lit > 200 && lit < 3800, "the point-light reference lights {lit} of 4096 pixels: not a sparse glint image");
    let peak = p.iter().map(|o| f64::from(o[0])).fold(0.0, f64::max);
    let half = 3e-3f64;
    // Rect facing the point (normal -wc), half-edges of `half`.
    let e1 = cpu::normalize([wc[2], 0.0, -wc[0]]);
    let e2 = [wc[1] * e1[2] - wc[2] * e1[1], wc[2] * e1[0] - wc[0] * e1[2], wc[0] * e1[1] - wc[1] * e1[0]];
    let cr = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]];
    let (ex, ey) = if cr[0] * wc[0] + cr[1] * wc[1] + cr[2] * wc[2] < 0.0 { (e1, e2) } else { (e2, e1) };
    let v3 = |v: [f64; 3]| [(v[0] * half) as f32, (v[1] * half) as f32, (v[2] * half) as f32];
    let beta = (half / 3.0).asin();
    for (name, shape, omega) in [("sphere", 2u32, 2.0 * std::f64::consts::PI * (1.0 - beta.cos())), ("rect", 0u32, 4.0 * half * half / 9.0)] {
        let recs: Vec<Record> = (0..4096).map(|i| area_record(grid(i), 0.004, wo, shape, c, if shape == 0 { v3(ex) } else { [0.0; 3] }, if shape == 0 { v3(ey) } else { [0.0; 3] }, half as f32)).collect();
        let a = k.run(&recs).unwrap();
        let (mut sa, mut sp, mut bad, mut both) = (0.0f64, 0.0f64, 0usize, 0usize);
        for (x, y) in a.iter().zip(&p) {
            let (va, vp) = (f64::from(x[0]), f64::from(y[0]) * omega);
            sa += va;
            sp += vp;
            if (va - vp).abs() > 0.03 * vp + 0.02 * peak * omega {
                bad += 1;
            }
            if va > 0.0 && vp > 0.0 {
                both += 1;
            }
        }
        eprintln!("{name} of angular radius {beta:.1e}: area / point reference x solid angle {:.4}; {bad} pixels differ; {both} of the point's {lit} lit pixels lit", sa / sp);
        assert!((sa / sp - 1.0).abs() < 0.02, "{name}: area reference {sa} vs point reference x solid angle {sp}");
        assert!(bad <= 4096 / 100, "{name}: {bad} pixels differ from the point-light reference");
        assert!(both * 100 >= lit * 98, "{name}: {both} of {lit} glint pixels of the point light are lit");
    }
}

#[test]
fn reference_is_deterministic_and_sparse_flakes_give_glints() {
    // At 2e5 flakes per UV² and lobe 0.01, a footprint of 0.004 UV holds ~0.2 flakes in the
    // lobe: most pixels are black and a few bright (contrast well above 1), and the same input
    // gives the same output (the flakes come from a hash, nothing random at run time).
    let mat = QMaterial { alpha: [0.5, 0.5], ndf: 1, f0: 0.9, seed: 5 };
    let fp = FlakeParams { lambda: 2e5, sigma: 0.01, cell: 0.004, bin: 0.03, pixel_sigma: 0.5, max_cells: 64 };
    let k = Kernel::reference(&gpu(), &mat, &fp).unwrap();
    let wi = cpu::sph(0.4, 0.0);
    let wo = cpu::sph(0.4, std::f64::consts::PI);
    let recs: Vec<Record> = (0..4096).map(|i| record([(i % 64) as f32 * 0.004, (i / 64) as f32 * 0.004], 0.004, wi, wo)).collect();
    let a = k.run(&recs).unwrap();
    let b = k.run(&recs).unwrap();
    assert_eq!(a, b);
    let v: Vec<f32> = a.iter().map(|o| o[0]).collect();
    let c = metrics::contrast(&v, &vec![1.0; v.len()], &vec![true; v.len()]);
    let black = v.iter().filter(|x| **x == 0.0).count();
    eprintln!("sparse reference: contrast {c:.3}, {black} of 4096 black");
    assert!(c > 2.0, "contrast {c}");
    assert!(black > 2048 && black < 4096, "{black} black pixels");
}

#[test]
fn none_through_the_quality_kernel_is_the_cpu_smooth_brdf() {
    // `none` is the smooth Cook–Torrance BRDF; through the same records as the reference its
    // image must equal the CPU reference per pixel (point and directional light, plane views).
    // Would catch a wrong record layout (wi/wo swapped, irradiance lost, tangent frame wrong).
    let v = quality::build_views(48, 48, 2, 2);
    let m = glints_methods::method("none").unwrap();
    let mat = QMaterial { alpha: [0.5, 0.5], ndf: 1, f0: 0.9, seed: 1 };
    let k = Kernel::method(&gpu(), m, &m.defaults(), &mat).unwrap();
    let smooth = Smooth { dist: Dist::Beckmann, alpha: [0.5, 0.5], f0: 0.9 };
    for f in [&v.still_point, &v.still_dir, &v.seam] {
        let out = k.run(&f.records).unwrap();
        let vals: Vec<f32> = out.iter().map(|o| o[1]).collect();
        let s = views::smooth_values(f, &smooth);
        let mask: Vec<bool> = f.pixels.iter().map(|p| p.valid).collect();
        assert!(mask.iter().filter(|x| **x).count() > 500, "the view shows the surface");
        let e = metrics::energy(&vals, &s, &mask);
        let worst = vals.iter().zip(&s).map(|(a, b)| (f64::from(*a) - b).abs() / (b + 1e-3)).fold(0.0, f64::max);
        eprintln!("none vs CPU smooth: energy {e:.6}, worst relative pixel {worst:.2e}");
        assert!((e - 1.0).abs() < 1e-3 && worst < 1e-2, "energy {e}, worst {worst}");
    }
    // The views: the light mirrors the camera about the plane, so the view centre is inside the
    // point-light highlight (its maximum moves toward the light with 1/d²).
    let s = views::smooth_values(&v.still_point, &smooth);
    let smax = s.iter().copied().fold(0.0, f64::max);
    assert!(s[24 * 48 + 24] > 0.3 * smax, "centre {} of max {smax}", s[24 * 48 + 24]);
    // The test model view has UV seams to measure.
    let (near, away) = views::seam_masks(&v.seam, 1, 4);
    assert!(near.iter().filter(|x| **x).count() > 20 && away.iter().filter(|x| **x).count() > 100);
}

#[test]
fn nonfinite_check_counts_bad_outputs() {
    // A broken copy of `none` whose eval returns log(wi.z): NaN below the horizon, -Inf at it,
    // negative above it. The random inputs put wi below the horizon about half the time (and 1
    // in 16 exactly on it), so about half the outputs are non-finite and almost all the others
    // negative; the real `none` gives none of either. Would catch a check that never counts
    // (a NaN test that is always false in the shader, lost counts across chunks).
    let broken = include_str!("../../glints-methods/src/none/none.wgsl").replace("return microfacet_specular_cos(wi, wo, m.alpha, m.ndf, px.f0);", "return vec3f(log(wi.z));");
    assert!(broken.contains("log(wi.z)"), "none.wgsl changed: update this test");
    let bad_info: &'static glints_methods::MethodInfo = Box::leak(Box::new(glints_methods::MethodInfo { wgsl: Box::leak(broken.into_boxed_str()), ..glints_methods::none::INFO }));
    let n = 3 * (1 << 20) / 2; // two chunks, the second one partial
    let (bad, neg) = quality::nonfinite_check(&gpu(), bad_info, &bad_info.defaults(), n, &mut |_| {}).unwrap();
    let total = n.div_ceil(16) * 16;
    eprintln!("broken none: {bad} non-finite, {neg} negative of {total}");
    assert!((bad as f64 / total as f64 - 0.5).abs() < 0.03, "{bad} non-finite of {total}");
    assert!(neg as f64 > 0.4 * total as f64, "{neg} negative of {total}");
    let none = glints_methods::method("none").unwrap();
    assert_eq!(quality::nonfinite_check(&gpu(), none, &none.defaults(), 1 << 16, &mut |_| {}).unwrap(), (0, 0));
}

// ---- under the environment (issue 21) ----

/// The procedural sky for the environment tests: the default sky with a 5° sun at 50° of
/// elevation, turned 45° (sun azimuth 90°): the mirror direction of `ENV_WO` about the normal of
/// `record`'s frame (world (0.565, 0.825, 0): elevation 55.6°, azimuth 90°) is 5.6° from the sun.
fn env_sky(sun: bool, rotation: f32) -> glints_render::env::Environment {
    use glints_render::env::{EnvSource, Environment, Sky};
    let mut sky = Sky { sun_elevation_deg: 50.0, sun_diameter_deg: 5.0, ..Sky::default() };
    if !sun {
        sky.sun = glam::Vec3::ZERO;
    }
    Environment { source: EnvSource::Sky(sky), rotation_deg: rotation, background: false, ..Environment::default() }
}

/// Outgoing direction (tangent frame) of the environment tests: 0.6 rad from the normal.
fn env_wo() -> [f64; 3] {
    cpu::sph(0.6, std::f64::consts::PI)
}

/// The CPU's ∫ f cos L dω for `record`'s frame (t = x, b = z, n = y of the world) under `e`:
/// the sky by a midpoint rule in (cos θ, φ) of the hemisphere, the sun by a gnomonic grid of
/// its disc (dω = dA / (1 + x² + y²)^{3/2}), the radiance from env.rs (`to_env_frame`,
/// `Sky::sky_radiance`, `Sky::sun_radiance`), green channel. Independent of the shader's code.
fn cpu_env_integral(e: &glints_render::env::Environment, wo: [f64; 3]) -> (f64, f64) {
    let glints_render::env::EnvSource::Sky(sky) = &e.source else { unreachable!() };
    let world = |v: [f64; 3]| glam::Vec3::new(v[0] as f32, v[2] as f32, v[1] as f32);
    let f = |wi: [f64; 3]| cpu::specular_cos(Dist::Beckmann, wi, wo, 0.5, 0.5, 0.9);
    let sky_part = cpu::hemisphere_integral(1500, 600, |wi| f(wi) * f64::from(sky.sky_radiance(e.to_env_frame(world(wi))).y));
    if sky.sun.max_element() <= 0.0 {
        return (sky_part, 0.0);
    }
    // World sun direction: the inverse (transpose) of to_env_frame applied to the sun's.
    let sd = sky.sun_dir();
    let ws = glam::Vec3::new(e.to_env_frame(glam::Vec3::X).dot(sd), e.to_env_frame(glam::Vec3::Y).dot(sd), e.to_env_frame(glam::Vec3::Z).dot(sd));
    let tan_r = (f64::from(sky.sun_diameter_deg) * 0.5).to_radians().tan();
    let (e1, e2) = {
        let a = if ws.y.abs() < 0.9 { glam::Vec3::Y } else { glam::Vec3::X };
        let e1 = ws.cross(a).normalize();
        (e1, ws.cross(e1))
    };
    let n = 400;
    let mut sun_part = 0.0;
    for i in 0..n {
        for j in 0..n {
            let x = tan_r * (2.0 * (i as f64 + 0.5) / n as f64 - 1.0);
            let y = tan_r * (2.0 * (j as f64 + 0.5) / n as f64 - 1.0);
            if x * x + y * y > tan_r * tan_r {
                continue;
            }
            let d = (ws + e1 * x as f32 + e2 * y as f32).normalize();
            // World (x, y, z) -> the record's tangent frame (t = x, b = z, n = y).
            let wi = [f64::from(d.x), f64::from(d.z), f64::from(d.y)];
            if wi[2] <= 0.0 {
                continue;
            }
            let da = (2.0 * tan_r / n as f64).powi(2) / (1.0 + x * x + y * y).powf(1.5);
            sun_part += f(wi) * f64::from(sky.sun_radiance().y) * da;
        }
    }
    (sky_part, sun_part)
}

#[test]
fn env_exact_integral_matches_the_cpu_and_follows_the_rotation() {
    // The denominator of every energy under the environment (Kernel::smooth_env: the sky by
    // stratified importance sampling of D, the sun by a quadrature of its disc) against a CPU
    // integral of the same BRDF over env.rs's own sky (other quadratures, the rotation through
    // Environment::to_env_frame), sky and sun apart, within 1 % (measured on lavapipe: within
    // 0.2 % for 4 directions and rotations). Would catch a wrong tangent
    // to world mapping, a rotation of the wrong sign, a wrong sun radiance or disc, or a wrong
    // pdf. And the sun matters: turned 180° further (the sun 74° from the mirror direction), the integral changes by far more than the
    // tolerances of the tests below (so they would catch a mis-rotated reference).
    use glints_eval::quality::kernel::QEnv;
    let gpu = gpu();
    let mat = QMaterial { alpha: [0.5, 0.5], ndf: 1, f0: 0.9, seed: 3 };
    let fp = FlakeParams { lambda: 1e6, sigma: 0.03, cell: 0.01, bin: 0.09, pixel_sigma: 0.5, max_cells: 64 };
    let mut totals = Vec::new();
    for (rot, wo) in [(45.0f32, env_wo()), (45.0, cpu::sph(0.3, 2.0)), (-30.0, cpu::sph(1.1, 0.7)), (225.0, env_wo())] {
        let e = env_sky(true, rot);
        let k = Kernel::smooth_env(&gpu, &mat, &fp, &QEnv::of(&e).unwrap()).unwrap();
        let out = k.run(&[record([0.3, 0.4], 0.004, [0.0, 0.0, 1.0], wo)]).unwrap()[0];
        let (sky, sun) = cpu_env_integral(&e, wo);
        eprintln!("exact env integral, rotation {rot}°, wo {wo:?}: GPU sky {:.5} sun {:.5}; CPU sky {sky:.5} sun {sun:.5}", out[1], out[2]);
        assert!((f64::from(out[1]) / sky - 1.0).abs() < 0.01, "sky: GPU {} vs CPU {sky}", out[1]);
        assert!((f64::from(out[2]) - sun).abs() < 0.01 * (sun + sky), "sun: GPU {} vs CPU {sun}", out[2]);
        assert!((f64::from(out[0]) - f64::from(out[1] + out[2])).abs() < 1e-5 * f64::from(out[0]));
        totals.push(out[0]);
    }
    assert!(totals[3] < 0.7 * totals[0], "turning the sun away from the mirror direction left the integral at {} of {}", totals[3], totals[0]);
}

#[test]
fn env_reference_converges_to_the_environment_integral_and_the_split_sum() {
    // Mirror flakes reflecting the environment exactly (reference_eval_env), dense (3e8 per UV²:
    // ~7500 flakes in a 0.004-UV footprint, the sky's a Q_BUDGET subset, the sun's bins whole:
    // 80 flakes per pixel reflect the 5° sun) over 1024 random footprints: the mean must match
    // the smooth BRDF integrated over the environment (Kernel::smooth_env, checked against the
    // CPU above) within 2 % under sun + sky (measured on lavapipe 1.0016) and within 1 % under
    // the sky alone (measured 0.9995); under the sky
    // alone also the split sum of `none` (the renderer's prefiltered environment and DFG
    // table, as the renderer shades it) within 2 % (the split sum's own error on a smooth sky,
    // ≤ 2 % in tests/gpu/env.rs of glints-render; measured here 1.0080). The environment turned
    // 180° further must
    // NOT match (a reference that ignored the environment's rotation would). Would catch a
    // wrong Jacobian, a wrong tangent to world mapping, a sun of the wrong size or radiance,
    // a normal box that misses flakes (energy lost), or a radiance lookup that ignores the
    // environment.
    use glints_eval::quality::kernel::{QEnv, env_flake_params};
    let gpu = gpu();
    let mat = QMaterial { alpha: [0.5, 0.5], ndf: 1, f0: 0.9, seed: 3 };
    let fp = env_flake_params(&mat, &FlakeParams { lambda: 3e8, sigma: 0.03, cell: 0.004, bin: 0.09, pixel_sigma: 0.5, max_cells: 64 });
    let mut rng = SplitMix64::new(17);
    // The records carry another light's irradiance (2.5): under the environment it must not
    // scale anything (the views' records hold their point light's).
    let recs: Vec<Record> = (0..1024)
        .map(|_| {
            let mut r = record([(rng.next_f64() * 50.0 - 25.0) as f32, (rng.next_f64() * 50.0 - 25.0) as f32], 0.004, [0.0, 0.0, 1.0], env_wo());
            r.0[2][3] = 2.5;
            r
        })
        .collect();
    let mean = |k: &Kernel, c: usize| {
        let out = k.run(&recs).unwrap();
        assert!(out.iter().all(|o| o[c].is_finite() && o[c] >= 0.0));
        (out.iter().map(|o| f64::from(o[c])).sum::<f64>() / out.len() as f64, out.iter().map(|o| f64::from(o[1])).sum::<f64>() / out.len() as f64, out.iter().filter(|o| o[3] > 0.5).count())
    };
    for (sun, tol) in [(true, 0.02), (false, 0.01)] {
        let e = env_sky(sun, 45.0);
        let q = QEnv::of(&e).unwrap();
        let (r, sun_flakes, est) = mean(&Kernel::reference_env(&gpu, &mat, &fp, &q).unwrap(), 0);
        let (x, _, _) = mean(&Kernel::smooth_env(&gpu, &mat, &fp, &q).unwrap(), 0);
        eprintln!("env reference (sun {sun}): mean {r:.5} exact {x:.5} ratio {:.4}; {sun_flakes:.1} sun flakes per pixel (estimated pixels {est}; bin {:.4})", r / x, fp.bin);
        assert!((r / x - 1.0).abs() < tol, "sun {sun}: reference {r} vs the exact integral {x}");
        if sun {
            // λ × the footprint's cells × the sun's share of the normals (D(h) × its half-vector
            // disc): about 80; a subset (Q_BUDGET) of the sun's bins would give far fewer.
            assert!(sun_flakes > 40.0, "only {sun_flakes} flakes per pixel reflect the sun: its bins are not summed whole");
            let turned = QEnv::of(&env_sky(true, 225.0)).unwrap();
            let (r2, _, _) = mean(&Kernel::reference_env(&gpu, &mat, &fp, &turned).unwrap(), 0);
            assert!((r2 / x - 1.0).abs() > 0.2, "the reference under the turned environment still matches the unturned integral ({r2} vs {x})");
        } else {
            assert_eq!(sun_flakes, 0.0, "flakes reflect a sun that is not there");
            let none = glints_methods::method("none").unwrap();
            let eg = glints_render::env_gpu::EnvGpu::new(&gpu, &e, false).unwrap();
            let km = Kernel::method_env(&gpu, none, &none.defaults(), &mat, false, &eg, &eg.info(Some(&e))).unwrap();
            let (split, _, _) = mean(&km, 1);
            eprintln!("env reference (sky): split sum of none {split:.5}, reference / split sum {:.4}", r / split);
            assert!((r / split - 1.0).abs() < 0.02, "reference {r} vs the split sum {split}");
        }
    }
}

#[test]
fn deliot2023_env_sun_energy_pooled_over_surface_realizations() {
    // Issue 21 step 3: deliot2023's energy under the 0.53° sun (its glints against its own
    // split sum), image by image over 48 realizations of the surface's cells (the plane's still
    // view at 64², its UVs shifted by a different offset each time: other cells, other noise),
    // under the sun alone and under sun + sky. If the image-level deficit of 1-2 % seen in
    // glints-render's env_glints tests were a bias, the pooled ratio would stay below 1 by more
    // than its standard error; if it is the heavy tail of sparse sun counts, single images fall
    // mostly below 1 (median < mean) while the pooled ratio is 1 within its error. Asserted:
    // the pooled ratio within 2 % (the must-show) and within 4 standard errors of 1 (a bias
    // larger than the noise fails); the distribution is printed for docs/quality.md. Measured
    // on lavapipe (pooled; mean ± standard error; median; images below 1 of 48):
    //   α 0.2, quality density:   sun 1.0003 ± 0.0016, median 0.9986, 26; sun + sky 0.9992 ± 0.0011, 0.9988, 28
    //   α 0.5, quality density:   sun 1.0017 ± 0.0011, median 1.0021, 21; sun + sky 0.9994 ± 0.0006, 0.9997, 25
    //   α 0.15, defaults, UV/8:   sun 0.9929 ± 0.0136, median 0.9782, 29 (range 0.836–1.264);
    //                             sun + sky 0.9936 ± 0.0088, median 0.9891, 25
    // so no bias beyond the noise; where footprints hold few sun microfacets the images scatter
    // by ~9 % and most fall below the mean (the heavy tail).
    use glints_eval::quality::{envq, matching};
    use glints_render::env_gpu::EnvGpu;
    let gpu = gpu();
    let m = glints_methods::method("deliot2023").unwrap();
    let frame = quality::plane_orbit(64, 64, 2).swap_remove(0);
    // (alpha, the quality configuration's density (else the method's defaults), UV scale):
    // the last is glints-render's env_glints scene (α 0.15, defaults) with footprints of its
    // size (~0.002 UV per pixel: the 64² plane's UVs scaled by 1/8), where the deficit was seen.
    for (alpha, configured, scale) in [(0.2f32, true, 1.0f32), (0.5, true, 1.0), (0.15, false, 0.125)] {
        let mut p = m.defaults();
        let mat = if configured {
            let matched = matching::matched(m, &mut p, alpha, 1, 16.0);
            QMaterial { alpha: matched.alpha, ndf: matched.ndf, f0: 0.9, seed: 7 }
        } else {
            QMaterial { alpha: [alpha, alpha], ndf: 0, f0: 0.9, seed: 7 }
        };
        for spec in ["sun-only", "sky"] {
            let e = envq::parse_env(spec).unwrap();
            let eg = EnvGpu::new(&gpu, &e, true).unwrap();
            let info = eg.info(Some(&e));
            let on = Kernel::method_env(&gpu, m, &p, &mat, true, &eg, &info).unwrap();
            let off = Kernel::method_env(&gpu, m, &p, &mat, false, &eg, &info).unwrap();
            let (mut ratios, mut sum_on, mut sum_off) = (Vec::new(), 0.0, 0.0);
            for k in 0..48 {
                let recs: Vec<Record> = frame
                    .records
                    .iter()
                    .map(|r| {
                        let mut r = *r;
                        // uv and its derivatives (vec4 0: uv, duv_dx; vec4 1: duv_dy).
                        for c in 0..4 {
                            r.0[0][c] *= scale;
                        }
                        r.0[1][0] *= scale;
                        r.0[1][1] *= scale;
                        r.0[0][0] += 7.31 * k as f32;
                        r.0[0][1] += 3.77 * k as f32;
                        r
                    })
                    .collect();
                let a: f64 = on.run(&recs).unwrap().iter().map(|o| f64::from(o[1])).sum();
                let b: f64 = off.run(&recs).unwrap().iter().map(|o| f64::from(o[1])).sum();
                assert!(a.is_finite() && b > 0.0, "{spec} α {alpha}: sums {a} {b}");
                ratios.push(a / b);
                sum_on += a;
                sum_off += b;
            }
            let n = ratios.len() as f64;
            let mean = ratios.iter().sum::<f64>() / n;
            let se = (ratios.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt() / n.sqrt();
            let mut sorted = ratios.clone();
            sorted.sort_by(f64::total_cmp);
            let median = 0.5 * (sorted[23] + sorted[24]);
            let below = ratios.iter().filter(|r| **r < 1.0).count();
            let pooled = sum_on / sum_off;
            eprintln!("deliot2023 {spec} α {alpha} (configured {configured}, UV × {scale}): pooled {pooled:.4}, mean of 48 images {mean:.4} ± {se:.4}, median {median:.4}, {below} of 48 below 1, range {:.4}–{:.4}", sorted[0], sorted[47]);
            assert!((pooled - 1.0).abs() < 0.02, "{spec} α {alpha}: pooled energy {pooled}");
            assert!((mean - 1.0).abs() < 4.0 * se + 1e-4, "{spec} α {alpha}: mean {mean} ± {se}: a bias beyond the noise");
        }
    }
}

#[test]
#[ignore = "a measurement (minutes on lavapipe): GLINTS_AREA_SIZE (default 128), GLINTS_AREA_METHODS, GLINTS_AREA_LIGHTS, GLINTS_AREA_SET (METHOD.PARAM=VALUE;...), GLINTS_AREA_LOG_DENSITY (16)"]
fn area_glint_counts() {
    // The area-light part of `glints quality` alone (issue 20's glint-count ratio): prints,
    // per method, the still point-light view's glints per UV² and, per light, energy and
    // glints of method and reference. Checks only that every number is finite.
    let size: u32 = std::env::var("GLINTS_AREA_SIZE").ok().and_then(|s| s.parse().ok()).unwrap_or(128);
    let methods = std::env::var("GLINTS_AREA_METHODS").unwrap_or_else(|_| "chermain2020,deliot2023,kemppinen2025".into());
    let lights = std::env::var("GLINTS_AREA_LIGHTS").unwrap_or_else(|_| "rect:0.1,rect:0.5,rect:1.0,sphere:0.05,sphere:0.25,sphere:0.5".into());
    let ids: Vec<&str> = methods.split(',').collect();
    let ls: Vec<&str> = lights.split(',').collect();
    let sets = std::env::var("GLINTS_AREA_SET").unwrap_or_default();
    let sets: Vec<&str> = sets.split(';').filter(|s| !s.trim().is_empty()).collect();
    let log_density: f64 = std::env::var("GLINTS_AREA_LOG_DENSITY").ok().and_then(|s| s.parse().ok()).unwrap_or(16.0);
    let t = std::time::Instant::now();
    println!("| method | light | energy / LTC | energy / quadrature | reference / quadrature | glints / UV² | reference | ratio |");
    println!("|---|---|---|---|---|---|---|---|");
    // One method at a time, so the table grows as it runs.
    for id in &ids {
        let out = quality::area_study(&gpu(), &[id], size, size, &ls, log_density, &sets).unwrap();
        let (id, pm, pr, res) = &out[0];
        println!("| {id} | point (still view) | — | — | — | {pm:.1} | {pr:.1} | {:.3} |", pm / pr);
        for a in res {
            println!("| {id} | {} | {:.4} | {:.4} | {:.4} | {:.1} | {:.1} | {:.3} |", a.light, a.energy_vs_smooth_lobe, a.energy, a.ref_energy, a.glints_per_uv, a.ref_glints_per_uv, a.glint_ratio);
            assert!(a.energy.is_finite() && a.ref_energy.is_finite() && a.glints_per_uv.is_finite() && a.ref_glints_per_uv.is_finite());
        }
    }
    println!("{size}x{size}, log density {log_density}, set {sets:?}: {:.0} s", t.elapsed().as_secs_f64());
}
