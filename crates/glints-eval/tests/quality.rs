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
