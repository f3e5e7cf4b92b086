//! Area lights (issue 20, shading side): the geometry helpers of `common/area.wgsl` against
//! CPU quadrature over the emitter, and the adapter's `method_eval_area` in the small-light
//! limit (the point-light result).

use super::support::gpu;
use glints_methods::reference::{self as r, V3};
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
