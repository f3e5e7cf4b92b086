//! The WGSL microfacet terms (common/microfacet.wgsl) against the independent CPU versions
//! (glints_methods::reference), through probe kernels; and the GPU white furnace.

use super::support::gpu;
use glints_methods::reference::{self as r, Dist};
use glints_render::probe;

/// One input: wi (xyz), wo (xyz), alpha (x, y), ndf.
fn inputs() -> Vec<([f64; 3], [f64; 3], f64, f64, Dist)> {
    let mut v = Vec::new();
    for dist in [Dist::Ggx, Dist::Beckmann] {
        for (ax, ay) in [(0.02, 0.02), (0.1, 0.3), (0.5, 0.5), (1.0, 0.7)] {
            for ti in [0.0, 0.5, 1.0, 1.4, 1.55] {
                for to in [0.1, 0.7, 1.3] {
                    for pi in [0.0, 1.0, 2.5] {
                        v.push((r::sph(ti, pi), r::sph(to, 0.4), ax, ay, dist));
                    }
                }
            }
        }
    }
    v
}

const BODY: &str = "
fn probe(i: u32) {
    let wi = probe_in[3u * i].xyz;
    let wo = probe_in[3u * i + 1u].xyz;
    let a = probe_in[3u * i + 2u];
    let alpha = a.xy;
    let ndf = u32(a.z);
    let h = normalize(wi + wo);
    probe_out[2u * i] = vec4f(ndf_eval(h, alpha, ndf), smith_lambda(wi, alpha, ndf), smith_g2(wi, wo, alpha, ndf), 0.0);
    probe_out[2u * i + 1u] = vec4f(microfacet_specular_cos(wi, wo, alpha, ndf, vec3f(0.04)), fresnel_schlick(vec3f(0.04), dot(wi, h)).x);
}
";

fn close(gpu: f64, cpu: f64, rel: f64, abs: f64) -> bool {
    (gpu - cpu).abs() <= rel * cpu.abs() + abs
}

#[test]
fn wgsl_microfacet_matches_cpu_reference() {
    let g = gpu();
    let cases = inputs();
    let f = |v: [f64; 3], w: f64| [v[0] as f32, v[1] as f32, v[2] as f32, w as f32];
    let input: Vec<[f32; 4]> = cases
        .iter()
        .flat_map(|(wi, wo, ax, ay, d)| [f(*wi, 0.0), f(*wo, 0.0), [*ax as f32, *ay as f32, if *d == Dist::Beckmann { 1.0 } else { 0.0 }, 0.0]])
        .collect();
    let out = probe::run_common(&g, BODY, &input, cases.len() as u32, 2).unwrap();
    let mut checked = 0;
    for (k, (wi, wo, ax, ay, d)) in cases.iter().enumerate() {
        let h = r::normalize([wi[0] + wo[0], wi[1] + wo[1], wi[2] + wo[2]]);
        let (gd, gl, gg) = (out[2 * k][0] as f64, out[2 * k][1] as f64, out[2 * k][2] as f64);
        let gs = out[2 * k + 1][0] as f64;
        let cd = r::d(*d, h, *ax, *ay);
        let cl = r::lambda(*d, *wi, *ax, *ay);
        let cg = r::g2(*d, *wi, *wo, *ax, *ay);
        let cs = r::specular_cos(*d, *wi, *wo, *ax, *ay, 0.04);
        // f32 and the A&S erf fit (1.5e-7 abs) against f64: 2e-3 relative; tiny values absolute.
        assert!(close(gd, cd, 2e-3, 1e-6), "{d:?} D: gpu {gd} cpu {cd} (case {k})");
        assert!(close(gl, cl, 2e-3, 1e-5), "{d:?} Lambda: gpu {gl} cpu {cl} (case {k})");
        assert!(close(gg, cg, 2e-3, 1e-6), "{d:?} G2: gpu {gg} cpu {cg} (case {k})");
        assert!(close(gs, cs, 3e-3, 1e-6), "{d:?} spec: gpu {gs} cpu {cs} (case {k})");
        checked += 1;
    }
    assert_eq!(checked, cases.len());
}

#[test]
fn wgsl_white_furnace() {
    // Integrate the shader's specular * cos over the hemisphere of wi with F = 1: the albedo
    // must be <= 1 (no energy created) and equal the CPU integral of the reference.
    let g = gpu();
    let (nt, np) = (512u32, 128u32);
    let body = format!(
        "
fn probe(i: u32) {{
    let it = i / {np}u;
    let ip = i % {np}u;
    let ct = (f32(it) + 0.5) / {nt}.0;
    let st = sqrt(1.0 - ct * ct);
    let phi = 6.283185307 * (f32(ip) + 0.5) / {np}.0;
    let wi = vec3f(st * cos(phi), st * sin(phi), ct);
    let wo = probe_in[0].xyz;
    let a = probe_in[1];
    probe_out[i] = vec4f(microfacet_specular_cos(wi, wo, a.xy, u32(a.z), vec3f(1.0)), 0.0);
}}"
    );
    for (dist, ndf) in [(Dist::Ggx, 0.0), (Dist::Beckmann, 1.0)] {
        for alpha in [0.1f32, 0.5, 1.0] {
            for theta in [0.0f64, 1.0, 1.45] {
                let wo = r::sph(theta, 0.3);
                let input = [[wo[0] as f32, wo[1] as f32, wo[2] as f32, 0.0], [alpha, alpha, ndf, 0.0]];
                let out = probe::run_common(&g, &body, &input, nt * np, 1).unwrap();
                let sum: f64 = out.iter().map(|v| v[0] as f64).sum::<f64>() * 2.0 * std::f64::consts::PI / f64::from(nt * np);
                let cpu = r::hemisphere_integral(nt as usize, np as usize, |wi| r::specular_cos(dist, wi, wo, alpha as f64, alpha as f64, 1.0));
                assert!(sum <= 1.0 + 2e-3, "{dist:?} alpha {alpha} theta {theta}: albedo {sum} > 1");
                assert!((sum - cpu).abs() < 2e-3 * cpu.max(0.05), "{dist:?} alpha {alpha} theta {theta}: gpu {sum} cpu {cpu}");
            }
        }
    }
}
