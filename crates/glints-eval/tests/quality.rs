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
    // Mirror flakes lit when their mirror direction hits the emitter (reference_eval_area):
    // at 1e9 flakes per UV² a 0.004-UV footprint holds ~300 flakes reflecting a 0.6 m rect 3 m
    // away (per-pixel noise ~6 %, the mean over 512 footprints ~0.3 %); there is no lobe blur
    // under an area light, so the mean must match the smooth BRDF integrated over the light
    // (64² quadrature, Kernel::smooth_area) within 2 %. Would catch a wrong Jacobian (the
    // 4 (wo.h) of dω = 4 (wo.h) dω_h: a factor 4 or cos off), a wrong ray/emitter test or
    // emitting side, a half-vector search box that misses bins (energy lost), or a wrong G2/F.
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

/// A CPU copy of `reference_eval_area` (f32 where the shader is, the same hash and draws) for
/// a sphere light and an isotropic footprint: (value, flakes that reflect the light). The
/// footprint weight, G2 and F in f64 (they do not decide which flakes count).
fn cpu_reference_area_sphere(uv: [f32; 2], duv: f32, wo: [f32; 3], c: [f32; 3], radius: f32, mat: &QMaterial, fp: &FlakeParams) -> (f64, u32) {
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
    let e = beta / (2.0 * (0.5 * th).cos()) * 1.001 + 1e-6;
    let lo_d = [(hs[0] / hl - e).max(-1.0), (hs[1] / hl - e).max(-1.0)];
    let hi_d = [(hs[0] / hl + e).min(1.0), (hs[1] / hl + e).min(1.0)];
    let b0 = [(lo_d[0] / bin).floor() as i32, (lo_d[1] / bin).floor() as i32];
    let b1 = [(hi_d[0] / bin).floor() as i32, (hi_d[1] / bin).floor() as i32];
    let ncb = ((c1[0] - c0[0] + 1) * (c1[1] - c0[1] + 1) * (b1[0] - b0[0] + 1) * (b1[1] - b0[1] + 1)) as u32;
    let kmax = (32768 / ncb.max(1)).max(1);
    let (mut sum, mut hits) = (0.0f64, 0u32);
    let wo64 = [f64::from(wo[0]), f64::from(wo[1]), f64::from(wo[2])];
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
                    let mut part = 0.0f64;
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
                        let tc = dot(c, r);
                        if r[2] <= 0.0 || tc <= 0.0 || dot(c, c) - tc * tc > radius * radius { continue; }
                        let r64 = [f64::from(r[0]), f64::from(r[1]), f64::from(r[2])];
                        part += (-0.5 * f64::from(q)).exp() * cpu::g2(Dist::Beckmann, r64, wo64, f64::from(alpha), f64::from(alpha)) * cpu::fresnel_schlick(f64::from(mat.f0), f64::from(om)) * f64::from(om) / f64::from(mz);
                        hits += 1;
                    }
                    sum += part * f64::from(n) / f64::from(ne.max(1));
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
    // the flakes a CPU copy of the reference lights (before the fix: 0.47 and 0.71 of them);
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
    let cpu: Vec<(f64, u32)> = recs.iter().map(|r| cpu_reference_area_sphere([r.0[0][0], r.0[0][1]], 0.004, wo32, c, 0.5, &mat, &fp)).collect();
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
