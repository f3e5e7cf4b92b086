//! Area lights (issue 20, shading side): the geometry helpers of `common/area.wgsl` against
//! CPU quadrature over the emitter, and the adapter's `method_eval_area` in the small-light
//! limit (the point-light result).

use super::support::gpu;
use glints_methods::reference::{self as r, Dist, V3};
use glints_render::probe;

/// An emitter in the tangent frame, as `AreaLight` (shape 0 rect, 1 disk, 2 sphere).
#[derive(Clone, Copy, Debug)]
pub struct Light {
    pub shape: u32,
    pub center: V3,
    pub ex: V3,
    pub ey: V3,
    pub radius: f64,
}

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn cross(a: V3, b: V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn len(a: V3) -> f64 {
    r::dot(a, a).sqrt()
}

impl Light {
    /// A rect of half-sizes (hx, hy) at `center`, facing `toward` (roughly), edges rotated by `rot`.
    pub fn rect(center: V3, normal: V3, hx: f64, hy: f64, rot: f64) -> Light {
        let (u, v) = basis(r::normalize(normal));
        let ex = scale(add(scale(u, rot.cos()), scale(v, rot.sin())), hx);
        let ey = scale(add(scale(u, -rot.sin()), scale(v, rot.cos())), hy);
        Light { shape: 0, center, ex, ey, radius: 0.0 }
    }
    pub fn disk(center: V3, normal: V3, radius: f64) -> Light {
        let (u, v) = basis(r::normalize(normal));
        Light { shape: 1, center, ex: scale(u, radius), ey: scale(v, radius), radius }
    }
    pub fn sphere(center: V3, radius: f64) -> Light {
        Light { shape: 2, center, ex: [0.0; 3], ey: [0.0; 3], radius }
    }
    /// Three vec4s: (center, shape), (ex, radius), (ey, 0).
    pub fn pack(&self) -> [[f32; 4]; 3] {
        let f = |v: V3, w: f32| [v[0] as f32, v[1] as f32, v[2] as f32, w];
        [f(self.center, f32::from_bits(self.shape)), f(self.ex, self.radius as f32), f(self.ey, 0.0)]
    }

    /// ∫ over the emitter's solid angle of g(ω) dω (back side and, by g, the horizon excluded):
    /// midpoint quadrature over the rect/disk area (dω = cos θ_l dA / d²) or over the sphere's
    /// cone of directions, `n` × `n` cells.
    pub fn integrate(&self, n: usize, g: impl Fn(V3) -> f64) -> f64 {
        let mut s = 0.0;
        match self.shape {
            2 => {
                let d = len(self.center);
                let w = scale(self.center, 1.0 / d);
                let cmax = (1.0 - (self.radius / d).powi(2)).max(0.0).sqrt();
                let (u, v) = basis(w);
                // Uniform in cos over [cmax, 1] and in azimuth: dω = dcos dφ.
                for i in 0..n {
                    let c = 1.0 - (1.0 - cmax) * (i as f64 + 0.5) / n as f64;
                    let sn = (1.0 - c * c).max(0.0).sqrt();
                    for j in 0..4 * n {
                        let p = 2.0 * std::f64::consts::PI * (j as f64 + 0.5) / (4 * n) as f64;
                        let dir = add(add(scale(w, c), scale(u, sn * p.cos())), scale(v, sn * p.sin()));
                        s += g(dir);
                    }
                }
                s * (1.0 - cmax) * 2.0 * std::f64::consts::PI / (4 * n * n) as f64
            }
            _ => {
                let nl = cross(self.ex, self.ey);
                let area4 = len(nl) * 4.0;
                let nl = r::normalize(nl);
                if r::dot(self.center, nl) >= 0.0 {
                    return 0.0;
                }
                let mut cnt = 0usize;
                for i in 0..n {
                    for j in 0..n {
                        let a = -1.0 + 2.0 * (i as f64 + 0.5) / n as f64;
                        let b = -1.0 + 2.0 * (j as f64 + 0.5) / n as f64;
                        if self.shape == 1 && a * a + b * b > 1.0 {
                            continue;
                        }
                        cnt += 1;
                        let p = add(self.center, add(scale(self.ex, a), scale(self.ey, b)));
                        let d2 = r::dot(p, p);
                        let dir = scale(p, 1.0 / d2.sqrt());
                        s += g(dir) * (-r::dot(dir, nl)) / d2;
                    }
                }
                // Area per cell: rect 4|ex||ey| / n²; the disk's cells are the same size.
                let _ = cnt;
                s * area4 / (n * n) as f64
            }
        }
    }
}

fn basis(n: V3) -> (V3, V3) {
    let a = if n[0].abs() > 0.9 { [0.0, 1.0, 0.0] } else { [1.0, 0.0, 0.0] };
    let u = r::normalize(cross(a, n));
    (u, cross(n, u))
}

/// WGSL reading light k from probe_in[3k..3k+3].
pub const READ_LIGHT: &str = "
fn probe_light(k: u32) -> AreaLight {
    let a = probe_in[k];
    let b = probe_in[k + 1u];
    let c = probe_in[k + 2u];
    return AreaLight(a.xyz, bitcast<u32>(a.w), b.xyz, b.w, c.xyz, 0.0);
}
";

fn cos_pos(w: V3) -> f64 {
    w[2].max(0.0)
}

/// A set of emitters: above, tilted, straddling the horizon, near and far, and back-facing.
pub fn lights() -> Vec<Light> {
    vec![
        Light::rect([0.0, 0.0, 1.0], [0.0, 0.0, -1.0], 0.5, 0.3, 0.2),
        Light::rect([0.4, -0.2, 0.6], [-0.3, 0.2, -1.0], 0.8, 0.8, 0.7),
        Light::rect([1.0, 0.0, 0.1], [-1.0, 0.0, 0.0], 0.5, 0.4, 0.0),
        Light::rect([2.0, 1.0, 3.0], [-0.5, -0.2, -1.0], 0.05, 0.02, 1.0),
        Light::rect([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], 0.5, 0.5, 0.0),
        Light::disk([0.0, 0.3, 1.0], [0.0, -0.2, -1.0], 0.6),
        Light::disk([1.0, 0.0, 0.05], [-1.0, 0.0, 0.2], 0.5),
        Light::disk([0.5, 0.5, 2.0], [0.0, 0.0, -1.0], 0.1),
        Light::sphere([0.0, 0.0, 2.0], 1.0),
        Light::sphere([1.5, 0.0, 0.2], 0.6),
        Light::sphere([0.3, 0.4, 3.0], 0.05),
    ]
}

#[test]
fn area_form_factor_and_solid_angle_match_quadrature_over_the_emitter() {
    let ls = lights();
    let input: Vec<[f32; 4]> = ls.iter().flat_map(|l| l.pack()).collect();
    let body = format!("{READ_LIGHT}\nfn probe(i: u32) {{ let l = probe_light(3u * i); probe_out[i] = vec4f(area_form_factor(l), area_solid_angle(l), 0.0, 0.0); }}");
    let out = probe::run_common(&gpu(), &body, &input, ls.len() as u32, 1).unwrap();
    for (k, l) in ls.iter().enumerate() {
        let ff = l.integrate(400, cos_pos);
        let om = l.integrate(400, |_| 1.0);
        let (g_ff, g_om) = (out[k][0] as f64, out[k][1] as f64);
        // Rects are exact (quadrature error only); the disk's 16-gon and the sphere's
        // silhouette 16-gon are within 0.5 %.
        let tol = if l.shape == 0 { 2e-3 } else { 5e-3 };
        assert!((g_ff - ff).abs() <= tol * ff + 1e-6, "light {k} {l:?}: form factor gpu {g_ff} quadrature {ff}");
        if l.shape == 0 && r::dot(l.center, cross(l.ex, l.ey)) >= 0.0 {
            assert_eq!(g_ff, 0.0, "light {k}: the back of a rect gives 0");
        }
        // The solid angle is not clipped to the horizon.
        assert!((g_om - om).abs() <= tol * om + 1e-6, "light {k} {l:?}: solid angle gpu {g_om} quadrature {om}");
    }
    // Not vacuous: the set holds lights straddling the horizon (cos-weighted < solid angle × max cos).
    assert!(out.iter().any(|o| o[0] > 0.0 && o[0] < 0.5 * o[1]));
}

/// WGSL: method_eval_area of light 3i.. and the point-light result eval(wc) × Ω, glints off and on.
pub const BODY_SMALL: &str = "
fn probe(i: u32) {
    let l = probe_light(4u * i);
    let q = probe_in[4u * i + 3u];
    let wo = q.xyz;
    let ndf = u32(q.w);
    var s: GlintSurface;
    s.uv = vec2f(0.37, 0.61) + 0.01 * f32(i);
    s.duv_dx = vec2f(2e-4, 0.0);
    s.duv_dy = vec2f(0.0, 2e-4);
    s.pos_obj = vec3f(s.uv, 0.0);
    s.dpos_dx = vec3f(2e-4, 0.0, 0.0);
    s.dpos_dy = vec3f(0.0, 2e-4, 0.0);
    s.view_dist = 1.0;
    s.t = vec3f(1.0, 0.0, 0.0);
    s.b = vec3f(0.0, 1.0, 0.0);
    s.n = vec3f(0.0, 0.0, 1.0);
    s.wo = wo;
    s.seed = 7u + i;
    for (var g = 0u; g < 2u; g++) {
        let m = Material(vec3f(0.9, 0.6, 0.3), 1.0, vec2f(0.2), ndf, 0u, 0.04, 7u, g, 0u);
        let px = method_prepare(probe_params, s, m);
        let area = method_eval_area(probe_params, px, m, l, wo);
        let wc = normalize(l.center);
        let pt = method_eval(probe_params, px, m, wc, wo) * area_solid_angle(l);
        probe_out[4u * i + 2u * g] = vec4f(area, 0.0);
        probe_out[4u * i + 2u * g + 1u] = vec4f(pt, 0.0);
    }
}
";

#[test]
fn a_tiny_area_light_gives_the_point_light_result_for_every_method() {
    // Issue 20 "must show": as the light shrinks (1e-4 of its distance), method_eval_area tends
    // to <id>_eval at the light's direction times its solid angle (the point light of the same
    // intensity), glints off and on; p99.9 of the relative difference <= 0.02.
    let mut cases = Vec::new();
    for (k, c) in [[0.2, 0.1, 1.0], [-0.5, 0.3, 0.8], [0.0, 0.0, 1.0], [0.7, -0.4, 0.5]].iter().enumerate() {
        let wo = r::normalize([-c[0] + 0.05 * k as f64, -c[1], c[2]]);
        let d = len(*c);
        let s = 1e-4 * d;
        for ndf in [0.0, 1.0] {
            for l in [Light::rect(*c, scale(*c, -1.0), s, 0.7 * s, 0.3), Light::disk(*c, scale(*c, -1.0), s), Light::sphere(*c, s)] {
                cases.push((l, wo, ndf));
            }
        }
    }
    let input: Vec<[f32; 4]> = cases.iter().flat_map(|(l, wo, ndf)| { let p = l.pack(); [p[0], p[1], p[2], [wo[0] as f32, wo[1] as f32, wo[2] as f32, *ndf as f32]] }).collect();
    for m in glints_methods::methods() {
        let out = probe::run_method(&gpu(), m, &m.defaults(), &format!("{READ_LIGHT}\n{BODY_SMALL}"), &input, cases.len() as u32, 4).unwrap();
        let mut rel = Vec::new();
        let mut lit = 0;
        for k in 0..cases.len() {
            for g in 0..2 {
                let a = out[4 * k + 2 * g];
                let p = out[4 * k + 2 * g + 1];
                for c in 0..3 {
                    assert!(a[c].is_finite() && a[c] >= 0.0, "{}: case {k} glints {g}: {a:?}", m.id);
                    let (a, p) = (a[c] as f64, p[c] as f64);
                    if p > 0.0 {
                        lit += 1;
                    }
                    rel.push((a - p).abs() / p.max(a).max(1e-12));
                }
            }
        }
        assert!(lit > rel.len() / 4, "{}: the point-light results are mostly 0 ({lit} of {}): the test sees nothing", m.id, rel.len());
        rel.sort_by(f64::total_cmp);
        let p999 = rel[((rel.len() as f64 * 0.999) as usize).min(rel.len() - 1)];
        assert!(p999 <= 0.02, "{}: p99.9 relative difference of a 1e-4 area light to its point light {p999}", m.id);
    }
}

/// WGSL: `none`'s method_eval_area (glints off) of light 4i.. for wo, α, ndf in probe_in[4i + 3].
const BODY_NONE: &str = "
fn probe(i: u32) {
    let l = probe_light(5u * i);
    let q = probe_in[5u * i + 3u];
    let e = probe_in[5u * i + 4u];
    var s: GlintSurface;
    s.wo = q.xyz;
    let m = Material(vec3f(0.9, 0.6, 0.3), 1.0, vec2f(e.x), u32(e.y), 0u, 0.04, 7u, 0u, 0u);
    let px = method_prepare(probe_params, s, m);
    probe_out[i] = vec4f(method_eval_area(probe_params, px, m, l, q.xyz), 0.0);
}
";

/// `none`'s area eval against quadrature of the CPU Cook–Torrance over the emitter: the
/// relative errors, one per case, with the case's description.
pub fn none_area_errors(cases: &[(Light, V3, f64, u32)]) -> Vec<(f64, String)> {
    let m = glints_methods::method("none").unwrap();
    let input: Vec<[f32; 4]> = cases
        .iter()
        .flat_map(|(l, wo, a, ndf)| {
            let p = l.pack();
            [p[0], p[1], p[2], [wo[0] as f32, wo[1] as f32, wo[2] as f32, 0.0], [*a as f32, *ndf as f32, 0.0, 0.0]]
        })
        .collect();
    let out = probe::run_method(&gpu(), m, &m.defaults(), &format!("{READ_LIGHT}\n{BODY_NONE}"), &input, cases.len() as u32, 1).unwrap();
    let f0 = [0.9, 0.6, 0.3];
    cases
        .iter()
        .enumerate()
        .map(|(k, (l, wo, a, ndf))| {
            let dist = if *ndf == 1 { Dist::Beckmann } else { Dist::Ggx };
            let mut worst = 0.0f64;
            let mut desc = String::new();
            for c in 0..3 {
                let want = l.integrate(600, |w| r::specular_cos(dist, w, *wo, *a, *a, f0[c]));
                let got = out[k][c] as f64;
                assert!(got.is_finite() && got >= 0.0, "case {k}: {got}");
                let e = (got - want).abs() / want.max(1e-6);
                if e >= worst {
                    worst = e;
                    desc = format!("{dist:?} alpha {a} wo {wo:.3?} light {:?} r {:.2} at {:.2?}: ltc {got:.5} quadrature {want:.5}", l.shape, l.radius, l.center);
                }
            }
            (worst, desc)
        })
        .collect()
}

#[test]
fn none_under_area_lights_matches_brute_force_integration() {
    // Issue 20: the smooth lobe under an area light (LTC, common/ltc.wgsl) against midpoint
    // quadrature of the CPU Cook–Torrance (reference.rs) over the emitter, rect / disk / sphere,
    // GGX / Beckmann, three roughnesses and three view angles, lights at the mirror direction
    // and beside it, up to grazing.
    let mut cases = Vec::new();
    for ndf in [0u32, 1] {
        for a in [0.1, 0.3, 0.6] {
            for deg in [0.0f64, 40.0, 70.0] {
                let t = deg.to_radians();
                let wo = [t.sin(), 0.0, t.cos()];
                let mirror = [-t.sin(), 0.0, t.cos()];
                for (k, off) in [0.0f64, 0.35].iter().enumerate() {
                    let dir = r::normalize([mirror[0] + off, 0.2 * off, mirror[2]]);
                    let c = scale(dir, 2.0);
                    let size = [0.6, 1.5][k];
                    cases.push((Light::rect(c, scale(dir, -1.0), size, 0.6 * size, 0.4), wo, a, ndf));
                    cases.push((Light::disk(c, scale(dir, -1.0), size), wo, a, ndf));
                    cases.push((Light::sphere(c, 0.6 * size), wo, a, ndf));
                }
            }
        }
    }
    let errs = none_area_errors(&cases);
    let mut sorted: Vec<_> = errs.iter().collect();
    sorted.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (e, d) in sorted.iter().take(8) {
        eprintln!("{:.2} %  {d}", 100.0 * e);
    }
    // The LTC alone (the table, before the sampled residual of ltc.wgsl) measured GGX mean
    // 3.6 %, worst 26 %; Beckmann mean 10.4 %, worst 32 % here, and fails the bounds below.
    // With the residual (LTC_CV_HALF = 12: 24 + 24 points; the f64 mirror in ltc.rs reads GGX
    // 0.39 % / 2.7 %, Beckmann 0.93 % / 7.1 %): issue 20's 1 % mean, and the stated worst 8 %.
    for (ndf, name, mean_max, worst_max) in [(0, "GGX", 0.01, 0.08), (1, "Beckmann", 0.01, 0.08)] {
        let e: Vec<f64> = errs.iter().zip(&cases).filter(|(_, c)| c.3 == ndf).map(|(e, _)| e.0).collect();
        let mean = e.iter().sum::<f64>() / e.len() as f64;
        let worst = e.iter().cloned().fold(0.0, f64::max);
        eprintln!("{name}: mean relative error {:.2} %, worst {:.2} % over {} cases", 100.0 * mean, 100.0 * worst, e.len());
        assert!(mean <= mean_max && worst <= worst_max, "{name}: mean {:.2} % (bound {:.1} %), worst {:.2} % (bound {:.0} %)", 100.0 * mean, 100.0 * mean_max, 100.0 * worst, 100.0 * worst_max);
    }
    // Near normal view (θo ≤ 40°) and GGX the fit is much closer.
    let near: Vec<f64> = errs.iter().zip(&cases).filter(|(_, c)| c.3 == 0 && c.1[2] > 0.7).map(|(e, _)| e.0).collect();
    let near_mean = near.iter().sum::<f64>() / near.len() as f64;
    eprintln!("GGX, θo <= 40°: mean {:.2} %, worst {:.2} %", 100.0 * near_mean, 100.0 * near.iter().cloned().fold(0.0, f64::max));
}

#[test]
fn representative_point_fallback_energy_is_measured_for_the_physically_based_methods() {
    // The adapter's fallback (LightSupport::RepresentativePoint) for the physically based glint
    // methods: the mean over random footprints (the method's own convergence regime and
    // parameters) of method_eval_area under square rects at the mirror direction, against the
    // LTC smooth integral. By construction the mean is the LTC integral × (the method's own
    // point-light convergence at the representative direction), so it must lie within the
    // method's convergence tolerance + 1 %. The numbers are the measured bias in the contracts.
    use super::support::{params_with, probe_input, probe_source, random_footprints, ProbeCase};
    let pi = std::f64::consts::PI;
    let wo = r::sph(0.5, 0.0);
    for m in glints_methods::methods() {
        let glints_methods::MethodKind::PhysicallyBased(cv) = m.contract.kind else { continue };
        if m.id == "none" || m.contract.lights.has_area_entry_point() {
            continue;
        }
        let p = params_with(m, cv.params);
        for half in [0.1f64, 0.4] {
            let c = [-2.0 * wo[0], -2.0 * wo[1], 2.0 * wo[2]];
            let l = Light::rect(c, scale(c, -1.0), half, half, 0.0);
            let pk = l.pack();
            let light = format!(
                "AreaLight(vec3f({:?}, {:?}, {:?}), AREA_RECT, vec3f({:?}, {:?}, {:?}), 0.0, vec3f({:?}, {:?}, {:?}), 0.0)",
                pk[0][0], pk[0][1], pk[0][2], pk[1][0], pk[1][1], pk[1][2], pk[2][0], pk[2][1], pk[2][2]
            );
            let body = format!(
                "fn probe(i: u32) {{ let s = surface(i); let m = material(i); let px = method_prepare(probe_params, s, m); let l = {light};
                 probe_out[i] = vec4f(method_eval_area(probe_params, px, m, l, s.wo).x, area_smooth_specular(l, s.wo, m.alpha, {ndf}, vec3f(1.0)).x, 0.0, 0.0); }}",
                ndf = if m.contract.smooth == glints_methods::SmoothLobe::Beckmann { "NDF_BECKMANN" } else { "m.ndf" }
            );
            let cases: Vec<ProbeCase> = random_footprints(1 << 16, 31, cv.minor_uv, 4.0).into_iter().map(|(uv, fp)| ProbeCase::new(r::sph(0.5, pi), wo, uv, fp)).collect();
            let out = probe::run_method(&gpu(), m, &p, &probe_source(&body), &probe_input(&cases), cases.len() as u32, 1).unwrap();
            let vals: Vec<f64> = out.iter().map(|v| f64::from(v[0])).collect();
            assert!(vals.iter().all(|v| v.is_finite() && *v >= 0.0), "{}: non-finite or negative", m.id);
            let mean = vals.iter().sum::<f64>() / vals.len() as f64;
            let smooth = f64::from(out[0][1]);
            let bias = (mean - smooth) / smooth;
            eprintln!("{} representative point, rect half-size {half}: footprint mean {mean:.5} LTC {smooth:.5} bias {:+.2} %", m.id, 100.0 * bias);
            assert!(bias.abs() <= cv.tolerance + 0.01, "{}: half {half}: bias {:.2} % beyond its convergence tolerance {} % + 1 %", m.id, 100.0 * bias, 100.0 * cv.tolerance);
        }
    }
}

#[test]
fn area_entry_points_keep_the_ltc_energy_and_light_more_footprints_with_size() {
    // Issue 20 for chermain2020, zirr2016 and kemppinen2025 (their own `<id>_eval_area`): the
    // mean over random footprints (the method's convergence regime and parameters) under square
    // rects and spheres at the mirror direction equals the LTC smooth integral within the
    // method's convergence tolerance + 1 % (the lights over the half-vector switch: half-size
    // 0.1 and 0.4 at distance 2); glints off is the LTC integral; and the share of tiny
    // footprints that reflect rises with the light's size (more microfacets in the larger
    // half-vector region), from the point-light-like 0.002 up.
    use super::support::{params_with, probe_input, probe_source, random_footprints, ProbeCase};
    let pi = std::f64::consts::PI;
    let wo = r::sph(0.5, 0.0);
    let c = [-2.0 * wo[0], -2.0 * wo[1], 2.0 * wo[2]];
    let wgsl = |l: &Light| {
        let pk = l.pack();
        format!(
            "AreaLight(vec3f({:?}, {:?}, {:?}), {}u, vec3f({:?}, {:?}, {:?}), {:?}, vec3f({:?}, {:?}, {:?}), 0.0)",
            pk[0][0], pk[0][1], pk[0][2], l.shape, pk[1][0], pk[1][1], pk[1][2], pk[1][3], pk[2][0], pk[2][1], pk[2][2]
        )
    };
    for id in ["chermain2020", "zirr2016", "kemppinen2025"] {
        let m = glints_methods::method(id).unwrap();
        assert!(m.contract.lights.has_area_entry_point(), "{id} declares its own area entry point");
        let glints_methods::MethodKind::PhysicallyBased(cv) = m.contract.kind else { panic!("{id} is physically based") };
        let p = params_with(m, cv.params);
        let ndf = if m.contract.smooth == glints_methods::SmoothLobe::Beckmann { "NDF_BECKMANN" } else { "m.ndf" };
        let mut share = Vec::new();
        for half in [0.002f64, 0.02, 0.1, 0.4] {
            let lights = [Light::rect(c, scale(c, -1.0), half, half, 0.0), Light::sphere(c, half)];
            for (li, l) in lights.iter().enumerate() {
                let body = format!(
                    "fn probe(i: u32) {{ let s = surface(i); let m = material(i); let px = method_prepare(probe_params, s, m); let l = {};
                     probe_out[i] = vec4f(method_eval_area(probe_params, px, m, l, s.wo).x, area_smooth_specular(l, s.wo, m.alpha, {ndf}, vec3f(1.0)).x, 0.0, 0.0); }}",
                    wgsl(l)
                );
                if half >= 0.1 {
                    let mut cases: Vec<ProbeCase> = random_footprints(1 << 16, 31, cv.minor_uv, 4.0).into_iter().map(|(uv, fp)| ProbeCase::new(r::sph(0.5, pi), wo, uv, fp)).collect();
                    let out = probe::run_method(&gpu(), m, &p, &probe_source(&body), &probe_input(&cases), cases.len() as u32, 1).unwrap();
                    let vals: Vec<f64> = out.iter().map(|v| f64::from(v[0])).collect();
                    assert!(vals.iter().all(|v| v.is_finite() && *v >= 0.0), "{id}: non-finite or negative");
                    let mean = vals.iter().sum::<f64>() / vals.len() as f64;
                    let smooth = f64::from(out[0][1]);
                    let bias = (mean - smooth) / smooth;
                    eprintln!("{id} eval_area {} half-size {half}: footprint mean {mean:.5} LTC {smooth:.5} bias {:+.2} %", ["rect", "sphere"][li], 100.0 * bias);
                    assert!(bias.abs() <= cv.tolerance + 0.01, "{id}: {l:?}: bias {:.2} % beyond its convergence tolerance {} % + 1 %", 100.0 * bias, 100.0 * cv.tolerance);
                    for c in cases.iter_mut().take(64) {
                        c.glints = false;
                    }
                    let off = probe::run_method(&gpu(), m, &p, &probe_source(&body), &probe_input(&cases[..64]), 64, 1).unwrap();
                    for o in &off {
                        assert!((o[0] - o[1]).abs() <= 1e-5 * o[1].abs().max(1e-12), "{id}: glints off {} vs LTC {}", o[0], o[1]);
                    }
                }
                if li == 0 {
                    // Few microfacets in view: tiny footprints (minor axis 1e-5 to 1e-4 UV).
                    let tiny: Vec<ProbeCase> = random_footprints(1 << 14, 23, (1e-5, 1e-4), 4.0).into_iter().map(|(uv, fp)| ProbeCase::new(r::sph(0.5, pi), wo, uv, fp)).collect();
                    let t = probe::run_method(&gpu(), m, &p, &probe_source(&body), &probe_input(&tiny), tiny.len() as u32, 1).unwrap();
                    let v: Vec<f64> = t.iter().map(|v| f64::from(v[0])).collect();
                    let (mean, _) = super::support::mean_and_se(&v);
                    let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
                    share.push((v.iter().filter(|x| **x > 0.0).count() as f64 / v.len() as f64, sd / mean.max(1e-30)));
                }
            }
        }
        eprintln!("{id}: tiny footprints, rect half-sizes 0.002, 0.02, 0.1, 0.4: (share that reflects, relative std of the value) {share:?}");
        // More microfacets reflect under a larger light: the share that reflects does not fall,
        // and the values get steadier (their relative spread falls) once the half-vector region
        // exceeds the point-light cap. The representative-point fallback
        // fails this: its spread is the point light's at every size.
        assert!(share[3].0 >= share[0].0 && share[2].0 >= share[1].0 - 0.01 && share[3].0 >= share[2].0, "{id}: the reflecting share falls with the light's size: {share:?}");
        // (Below its switch a method keeps the point light's pattern: zirr2016 up to one
        // microdetail lobe, half-size 0.1 here; so only the largest light must be steadier.)
        assert!(share[3].1 < share[2].1 && share[3].1 < 0.9 * share[0].1 && share[2].1 <= 1.05 * share[0].1 && share[1].1 <= 1.05 * share[0].1, "{id}: the values do not get steadier with the light's size: {share:?}");
    }
}

/// WGSL: method_eval_area of light 5i.. (probe_in[5i + 3] = (wo, ndf), [5i + 4] = (alpha, UV
/// derivative per pixel, glints, 0)) on a surface of that footprint.
const BODY_HOSTILE: &str = "
fn probe(i: u32) {
    let l = probe_light(5u * i);
    let q = probe_in[5u * i + 3u];
    let e = probe_in[5u * i + 4u];
    var s: GlintSurface;
    s.uv = vec2f(0.37, 0.61) + 0.013 * f32(i % 97u);
    s.duv_dx = vec2f(e.y, 0.3 * e.y);
    s.duv_dy = vec2f(-0.2 * e.y, 0.5 * e.y);
    s.pos_obj = vec3f(s.uv, 0.0);
    s.dpos_dx = vec3f(s.duv_dx, 0.0);
    s.dpos_dy = vec3f(s.duv_dy, 0.0);
    s.view_dist = 1.0;
    s.t = vec3f(1.0, 0.0, 0.0);
    s.b = vec3f(0.0, 1.0, 0.0);
    s.n = vec3f(0.0, 0.0, 1.0);
    s.wo = q.xyz;
    s.seed = 11u + i;
    let m = Material(vec3f(0.9, 0.6, 0.3), 1.0, vec2f(e.x, 0.7 * e.x), u32(q.w), 0u, 0.04, 7u, u32(e.z), 0u);
    let px = method_prepare(probe_params, s, m);
    probe_out[i] = vec4f(method_eval_area(probe_params, px, m, l, q.xyz), 0.0);
}
";

#[test]
fn own_area_entry_points_are_finite_and_non_negative_for_hostile_lights() {
    // The methods with their own eval_area (deliot2023, chermain2020, zirr2016, kemppinen2025):
    // finite and >= 0 at every parameter's range ends, for lights tiny (1e-7 of their distance),
    // huge (1e3 at distance 1), touching the point, enclosing it (sphere), degenerate (zero
    // edge), far (1e6), grazing and below the horizon, with zero / 1e-12 / 2e-4 / 1 / 1e9 UV
    // derivatives, views to 89.9°, alpha 0.001 to 1, GGX and Beckmann, glints on and off.
    use super::support::range_end_params;
    let mut ls = lights();
    ls.extend([
        Light::rect([0.1, 0.0, 1.0], [0.0, 0.0, -1.0], 1e-7, 1e-7, 0.3),
        Light::sphere([0.0, 0.2, 1.0], 1e-7),
        Light::rect([0.0, 0.0, 1.0], [0.0, 0.0, -1.0], 1e3, 1e3, 0.0),
        Light::disk([0.0, 0.0, 1e-6], [0.0, 0.0, -1.0], 0.5),
        Light::sphere([0.0, 0.0, 0.5], 2.0),
        Light::rect([0.3, 0.0, 1.0], [0.0, 0.0, -1.0], 0.0, 0.4, 0.0),
        Light::rect([1e6, 0.0, 1e6], [-1.0, 0.0, -1.0], 10.0, 10.0, 0.0),
        Light::rect([1.0, 0.0, -0.5], [-1.0, 0.0, 0.5], 0.5, 0.5, 0.0),
        Light::sphere([1.0, 0.0, -0.1], 0.2),
        Light::disk([-2.0, 0.0, 0.01], [1.0, 0.0, 0.0], 0.3),
    ]);
    let mut input = Vec::new();
    let mut n = 0u32;
    for l in &ls {
        for deg in [0.0f64, 60.0, 89.9] {
            let t = deg.to_radians();
            let wo = [t.sin(), 0.0, t.cos()];
            for (a, d, ndf, g) in [(0.001, 0.0, 0.0, 1.0), (0.2, 1e-12, 1.0, 1.0), (0.2, 2e-4, 0.0, 1.0), (1.0, 1.0, 1.0, 1.0), (0.5, 1e9, 0.0, 1.0), (0.3, 2e-4, 1.0, 0.0)] {
                let p = l.pack();
                input.extend([p[0], p[1], p[2], [wo[0] as f32, wo[1] as f32, wo[2] as f32, ndf], [a, d, g, 0.0]]);
                n += 1;
            }
        }
    }
    for id in ["deliot2023", "chermain2020", "zirr2016", "kemppinen2025"] {
        let m = glints_methods::method(id).unwrap();
        for (k, p) in range_end_params(m).iter().enumerate() {
            let out = probe::run_method(&gpu(), m, p, &format!("{READ_LIGHT}\n{BODY_HOSTILE}"), &input, n, 1).unwrap();
            for (i, o) in out.iter().enumerate() {
                for c in 0..3 {
                    assert!(o[c].is_finite() && o[c] >= 0.0, "{id}: parameter set {k}, case {i} (light {:?}): {o:?}", ls[i / 18]);
                }
            }
        }
    }
}
