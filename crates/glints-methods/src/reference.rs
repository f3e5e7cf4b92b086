//! Independent CPU implementations of the microfacet terms, in f64.
//!
//! Written from the formulas (Walter et al. 2007; Heitz 2014), separately from the WGSL, so
//! that probe-kernel tests can compare the shader against something it was not copied from.
//! The error function here is a power series / asymptotic expansion, not the A&S fit the
//! shader uses. Also used by the evaluation code as the smooth-BRDF ground truth.

use std::f64::consts::PI;

pub type V3 = [f64; 3];

pub fn normalize(v: V3) -> V3 {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / l, v[1] / l, v[2] / l]
}

pub fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// erf(x): Maclaurin series for |x| < 3, asymptotic erfc expansion beyond (abs error < 1e-9).
pub fn erf(x: f64) -> f64 {
    let a = x.abs();
    let r = if a < 3.0 {
        let mut term = a; // x^(2n+1) (-1)^n / n!
        let mut sum = a;
        let mut n = 0.0;
        while term.abs() > 1e-17 * sum.abs().max(1e-300) {
            n += 1.0;
            term *= -a * a / n;
            sum += term / (2.0 * n + 1.0);
        }
        sum * 2.0 / PI.sqrt()
    } else {
        let x2 = a * a;
        let series = 1.0 - 1.0 / (2.0 * x2) + 3.0 / (4.0 * x2 * x2) - 15.0 / (8.0 * x2 * x2 * x2) + 105.0 / (16.0 * x2.powi(4));
        1.0 - (-x2).exp() / (a * PI.sqrt()) * series
    };
    r.copysign(x)
}

pub fn d_ggx(h: V3, ax: f64, ay: f64) -> f64 {
    if h[2] <= 0.0 {
        return 0.0;
    }
    let cos2 = h[2] * h[2];
    let tan2_term = (h[0] * h[0] / (ax * ax) + h[1] * h[1] / (ay * ay)) / cos2;
    1.0 / (PI * ax * ay * cos2 * cos2 * (1.0 + tan2_term).powi(2))
}

pub fn d_beckmann(h: V3, ax: f64, ay: f64) -> f64 {
    if h[2] <= 0.0 {
        return 0.0;
    }
    let cos2 = h[2] * h[2];
    let tan2_term = (h[0] * h[0] / (ax * ax) + h[1] * h[1] / (ay * ay)) / cos2;
    (-tan2_term).exp() / (PI * ax * ay * cos2 * cos2)
}

/// alpha along the azimuth of w, times tan(theta).
fn alpha_tan(w: V3, ax: f64, ay: f64) -> f64 {
    let sin2 = 1.0 - w[2] * w[2];
    if sin2 <= 0.0 {
        return 0.0;
    }
    let (c2, s2) = (w[0] * w[0] / sin2, w[1] * w[1] / sin2);
    let alpha = (c2 * ax * ax + s2 * ay * ay).sqrt();
    alpha * sin2.sqrt() / w[2].abs()
}

pub fn lambda_ggx(w: V3, ax: f64, ay: f64) -> f64 {
    let t = alpha_tan(w, ax, ay);
    ((1.0 + t * t).sqrt() - 1.0) / 2.0
}

pub fn lambda_beckmann(w: V3, ax: f64, ay: f64) -> f64 {
    let t = alpha_tan(w, ax, ay);
    if t == 0.0 {
        return 0.0;
    }
    let a = 1.0 / t;
    (erf(a) - 1.0) / 2.0 + (-a * a).exp() / (2.0 * a * PI.sqrt())
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dist {
    Ggx,
    Beckmann,
}

pub fn d(dist: Dist, h: V3, ax: f64, ay: f64) -> f64 {
    match dist {
        Dist::Ggx => d_ggx(h, ax, ay),
        Dist::Beckmann => d_beckmann(h, ax, ay),
    }
}

pub fn lambda(dist: Dist, w: V3, ax: f64, ay: f64) -> f64 {
    match dist {
        Dist::Ggx => lambda_ggx(w, ax, ay),
        Dist::Beckmann => lambda_beckmann(w, ax, ay),
    }
}

/// Height-correlated Smith G2 (Heitz 2014 eq. 99).
pub fn g2(dist: Dist, wi: V3, wo: V3, ax: f64, ay: f64) -> f64 {
    1.0 / (1.0 + lambda(dist, wi, ax, ay) + lambda(dist, wo, ax, ay))
}

pub fn fresnel_schlick(f0: f64, cos: f64) -> f64 {
    f0 + (1.0 - f0) * (1.0 - cos.clamp(0.0, 1.0)).powi(5)
}

/// Cook–Torrance specular times cos(theta_i), scalar F0.
pub fn specular_cos(dist: Dist, wi: V3, wo: V3, ax: f64, ay: f64, f0: f64) -> f64 {
    if wi[2] <= 0.0 || wo[2] <= 0.0 {
        return 0.0;
    }
    let h = normalize([wi[0] + wo[0], wi[1] + wo[1], wi[2] + wo[2]]);
    d(dist, h, ax, ay) * g2(dist, wi, wo, ax, ay) * fresnel_schlick(f0, dot(wi, h)) / (4.0 * wo[2])
}

/// Direction from spherical angles (radians).
pub fn sph(theta: f64, phi: f64) -> V3 {
    [theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()]
}

/// Integral over the hemisphere of f(w) dw, midpoint rule in (cos theta, phi).
pub fn hemisphere_integral(n_theta: usize, n_phi: usize, f: impl Fn(V3) -> f64) -> f64 {
    let mut s = 0.0;
    for i in 0..n_theta {
        let ct = (i as f64 + 0.5) / n_theta as f64;
        let st = (1.0 - ct * ct).sqrt();
        for j in 0..n_phi {
            let phi = 2.0 * PI * (j as f64 + 0.5) / n_phi as f64;
            s += f([st * phi.cos(), st * phi.sin(), ct]);
        }
    }
    s * 2.0 * PI / (n_theta * n_phi) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn erf_known_values() {
        // Values from tables of the error function.
        for (x, e) in [(0.0, 0.0), (0.5, 0.520_499_877_8), (1.0, 0.842_700_792_9), (2.0, 0.995_322_265_0), (3.5, 0.999_999_256_9)] {
            assert!((erf(x) - e).abs() < 1e-9, "erf({x}) = {} != {e}", erf(x));
            assert!((erf(-x) + e).abs() < 1e-9);
        }
    }

    #[test]
    fn ndfs_are_normalized() {
        // Projected-area normalization: integral of D(h) cos(theta_h) dh = 1.
        for dist in [Dist::Ggx, Dist::Beckmann] {
            for (ax, ay) in [(0.1, 0.1), (0.3, 0.3), (0.5, 0.2), (0.9, 0.9)] {
                let i = hemisphere_integral(4000, 64, |h| d(dist, h, ax, ay) * h[2]);
                assert!((i - 1.0).abs() < 2e-3, "{dist:?} {ax},{ay}: {i}");
            }
        }
    }

    #[test]
    fn smith_g1_satisfies_the_projected_area_identity() {
        // Heitz 2014 eq. 2: integral of G1(wo,h) <wo,h>+ D(h) dh = cos(theta_o), with
        // G1 = 1/(1+Lambda(wo)) for the Smith model (independent of h on the visible side).
        for dist in [Dist::Ggx, Dist::Beckmann] {
            for theta in [0.2f64, 0.8, 1.3] {
                let wo = sph(theta, 0.7);
                let (ax, ay) = (0.4, 0.25);
                let g1 = 1.0 / (1.0 + lambda(dist, wo, ax, ay));
                let i = hemisphere_integral(4000, 128, |h| g1 * dot(wo, h).max(0.0) * d(dist, h, ax, ay));
                assert!((i - wo[2]).abs() < 3e-3 * wo[2].max(0.1), "{dist:?} theta {theta}: {i} vs {}", wo[2]);
            }
        }
    }

    #[test]
    fn white_furnace_bound() {
        // With F = 1 the single-scattering albedo is at most 1, and close to 1 for smooth
        // surfaces at normal incidence (energy lost to multiple scattering grows with alpha).
        for dist in [Dist::Ggx, Dist::Beckmann] {
            for alpha in [0.05, 0.3, 1.0] {
                for theta in [0.0, 0.8, 1.4] {
                    let wo = sph(theta, 0.3);
                    let e = hemisphere_integral(2000, 256, |wi| specular_cos(dist, wi, wo, alpha, alpha, 1.0));
                    assert!(e <= 1.0 + 2e-3, "{dist:?} a={alpha} theta={theta}: albedo {e}");
                    if alpha <= 0.05 && theta == 0.0 {
                        // GGX loses about alpha^2/(1+alpha^2) = 0.25 % of its projected area to
                        // half-vectors past 45 degrees (reflected below the horizon).
                        assert!(e > 0.99, "{dist:?} a={alpha}: albedo {e} too low");
                    }
                }
            }
        }
    }
}
