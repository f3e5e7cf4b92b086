//! `none` through the method contract (run_method): the two stages give the CPU reference's
//! Cook–Torrance value, and stay finite and non-negative over a grazing/degenerate sweep.

use super::support::gpu;
use glints_methods::reference::{self as r, Dist};
use glints_render::probe;

const BODY: &str = "
fn probe(i: u32) {
    let wi = probe_in[3u * i].xyz;
    let wo = probe_in[3u * i + 1u].xyz;
    let a = probe_in[3u * i + 2u];
    var s: GlintSurface;
    s.uv = vec2f(0.3, 0.7);
    s.duv_dx = vec2f(a.w, 0.0);
    s.duv_dy = vec2f(0.0, a.w);
    s.wo = wo;
    s.seed = 7u;
    let m = Material(vec3f(0.5), 0.0, a.xy, u32(a.z), 0u, 0.04, 7u, 1u, 0u);
    let px = method_prepare(probe_params, s, m);
    probe_out[i] = vec4f(method_eval(probe_params, px, m, wi, wo), 0.0);
}
";

#[test]
fn none_contract_matches_reference_and_is_finite() {
    let g = gpu();
    let m = glints_methods::method("none").unwrap();
    let mut cases = Vec::new();
    for ndf in [0.0f32, 1.0] {
        for alpha in [0.001f32, 0.05, 0.5, 1.0] {
            for ti in [0.0f64, 0.7, 1.5, 89.9f64.to_radians()] {
                for to in [0.0f64, 1.0, 89.9f64.to_radians()] {
                    for duv in [0.0f32, 1e-9, 1e3] {
                        cases.push((r::sph(ti, 0.5), r::sph(to, 2.0), alpha, ndf, duv));
                    }
                }
            }
        }
    }
    let input: Vec<[f32; 4]> = cases
        .iter()
        .flat_map(|(wi, wo, a, n, duv)| [[wi[0] as f32, wi[1] as f32, wi[2] as f32, 0.0], [wo[0] as f32, wo[1] as f32, wo[2] as f32, 0.0], [*a, *a, *n, *duv]])
        .collect();
    let out = probe::run_method(&g, m, &m.defaults(), BODY, &input, cases.len() as u32, 1).unwrap();
    for (k, (wi, wo, a, n, _)) in cases.iter().enumerate() {
        let v = out[k][0] as f64;
        assert!(v.is_finite() && v >= 0.0, "case {k}: {v}");
        let dist = if *n == 1.0 { Dist::Beckmann } else { Dist::Ggx };
        let c = r::specular_cos(dist, *wi, *wo, *a as f64, *a as f64, 0.04);
        // alpha = 0.001 makes D a near-delta whose f32 evaluation differs more; compare where smooth.
        if *a >= 0.05 {
            assert!((v - c).abs() <= 3e-3 * c + 1e-6, "case {k}: gpu {v} cpu {c}");
        }
    }
}

#[test]
fn burley_diffuse_matches_its_formula_and_lambert_at_normal_incidence() {
    // Burley 2012: f_d = albedo/pi (1 + (F90-1)(1-cos_i)^5)(1 + (F90-1)(1-cos_o)^5),
    // F90 = 0.5 + 2 sqrt(alpha) cos_d^2. At wi = wo = n, cos_d = 1 and the factors are 1.
    let g = gpu();
    let body = "
fn probe(i: u32) {
    let wi = probe_in[2u * i].xyz;
    let wo = probe_in[2u * i + 1u].xyz;
    let burley = Material(vec3f(0.5), 0.0, vec2f(0.25), 0u, 1u, 0.04, 0u, 1u, 0u);
    let lambert = Material(vec3f(0.5), 0.0, vec2f(0.25), 0u, 0u, 0.04, 0u, 1u, 0u);
    probe_out[i] = vec4f(diffuse_cos(burley, wi, wo).x, diffuse_cos(lambert, wi, wo).x, 0.0, 0.0);
}";
    let dirs = [(0.0f64, 0.0f64), (1.2, 0.3), (0.5, 1.4)];
    let input: Vec<[f32; 4]> = dirs
        .iter()
        .flat_map(|&(ti, to)| {
            let (a, b) = (r::sph(ti, 0.0), r::sph(to, 2.0));
            [[a[0] as f32, a[1] as f32, a[2] as f32, 0.0], [b[0] as f32, b[1] as f32, b[2] as f32, 0.0]]
        })
        .collect();
    let out = probe::run_common(&g, body, &input, dirs.len() as u32, 1).unwrap();
    for (k, &(ti, to)) in dirs.iter().enumerate() {
        let (wi, wo) = (r::sph(ti, 0.0), r::sph(to, 2.0));
        let h = r::normalize([wi[0] + wo[0], wi[1] + wo[1], wi[2] + wo[2]]);
        let cd = r::dot(wi, h);
        let f90 = 0.5 + 2.0 * 0.25f64.sqrt() * cd * cd;
        let burley = 0.5 / std::f64::consts::PI * (1.0 + (f90 - 1.0) * (1.0 - wi[2]).powi(5)) * (1.0 + (f90 - 1.0) * (1.0 - wo[2]).powi(5)) * wi[2];
        let lambert = 0.5 / std::f64::consts::PI * wi[2];
        assert!((out[k][0] as f64 - burley).abs() < 1e-5, "burley {k}: {} vs {burley}", out[k][0]);
        assert!((out[k][1] as f64 - lambert).abs() < 1e-5, "lambert {k}: {} vs {lambert}", out[k][1]);
    }
    assert!((out[0][0] - out[0][1]).abs() < 1e-6, "Burley != Lambert at normal incidence");
}
