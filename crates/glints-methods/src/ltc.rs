//! Linearly transformed cosines (Heitz, Dupuy, Hill & Neubelt, "Real-Time Polygonal-Light
//! Shading with Linearly Transformed Cosines", SIGGRAPH 2016): our own fitter of the LTC tables
//! for the isotropic Cook–Torrance lobe (GGX and Beckmann, height-correlated Smith, Schlick
//! Fresnel) of `common/microfacet.wgsl`, and the table as the shaders read it.
//!
//! For a view direction wo = (sin θ, 0, cos θ) and roughness α, the normalized lobe
//! f(ω) = f_s(ω, wo) cos θ_ω / n (F = 1; n = ∫ f_s cos dω, the directional albedo) is
//! approximated by D(ω) = D_o(M⁻¹ω / |M⁻¹ω|) |det M⁻¹| / |M⁻¹ω|³ with D_o = max(z, 0)/π, so the
//! integral of the lobe over a polygon is n × the clipped cosine integral of the polygon
//! transformed by M⁻¹ (`common/ltc.wgsl`). M = R(φ) S with R a rotation by φ in the xz-plane
//! (the lobe's axis) and S = [[p0, 0, p2], [0, p1, 0], [0, 0, 1]] (widths and skew): 4 numbers
//! per (θ, α), found by Nelder–Mead minimizing Heitz's L3 error ∫ |f − D|³ dω, estimated with
//! fixed Hammersley points drawn from both f (NDF sampling) and D (balance heuristic), so the
//! fit is deterministic: the same numbers on every machine and run. Each cell starts from its
//! neighbour's fit (rougher first), as Heitz et al. do.
//!
//! Fresnel (Heitz et al. §4.3 with Schlick): ∫ f_s cos F dω = F0 · A + B with
//! A = ∫ f_s cos (1 − (1 − ω·h)⁵) dω and B = ∫ f_s cos (1 − ω·h)⁵ dω (F = 1 in f_s), so
//! n = A + B; both are stored.
//!
//! Anisotropic alpha: the table is isotropic; the shader uses α = √(αx αy) (the geometric
//! mean, which keeps the NDF's peak value D(n) = 1/(π αx αy)), an approximation stated in
//! ARCHITECTURE "Area lights".

use crate::reference::{self as r, Dist, V3};
use crate::registry::{LutData, LutFormat, LutShape};
use std::f64::consts::PI;

/// Table size: LTC_N view angles × LTC_N roughnesses, per NDF.
pub const LTC_N: usize = 32;
/// Smallest α the table holds; below it the shader uses this α's fit (the lobe is then a
/// little wider than the material's; see docs/ltc.md).
pub const LTC_ALPHA_MIN: f64 = 0.01;
/// Largest view angle the table is fitted at: cos θ ≥ this (grazing views use the last row).
pub const LTC_COS_MIN: f64 = 1e-3;
/// Half the points per strategy of the shader's sampled residual (`LTC_CV_HALF` of
/// `common/ltc.wgsl`, which a test keeps equal): the LTC is the control variate of the
/// integral, the residual ∫ (f − n D) over the light is estimated from 2 CV_HALF points over
/// the light and as many from the LTC (MIS; a Hammersley set and its mirror image). Chosen on
/// the issue's sweep, checked on a held-out one (docs/ltc.md).
pub const CV_HALF: usize = 12;
/// The edge band over which the LTC points' MIS weight fades to 0 (`LTC_CV_FADE`).
pub const CV_FADE: f64 = 0.1;
/// Hammersley points per distribution in the fitting objective.
const FIT_SAMPLES: usize = 256;
/// Points for the albedo integrals A and B (NDF sampling).
const ALBEDO_SAMPLES: usize = 4096;

/// Row t of the table: u = t / (N − 1) = √(1 − cos θ) (dense near grazing, as in Heitz et al.).
pub fn row_cos(t: usize) -> f64 {
    let u = t as f64 / (LTC_N - 1) as f64;
    (1.0 - u * u).max(LTC_COS_MIN)
}

/// Column a of the table: v = a / (N − 1), α = α_min + (1 − α_min) v².
pub fn col_alpha(a: usize) -> f64 {
    let v = a as f64 / (LTC_N - 1) as f64;
    LTC_ALPHA_MIN + (1.0 - LTC_ALPHA_MIN) * v * v
}

/// One fitted cell: M⁻¹ normalized to m22 = 1 (m00, m02, m11, m20; the other entries are 0),
/// the albedo parts A and B, and the fit's L3 objective.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LtcCell {
    pub minv: [f64; 4],
    pub a: f64,
    pub b: f64,
    pub err: f64,
    /// The fitted parameters (φ, ln p0, ln p1, p2): the next cell's start.
    pub x: [f64; 4],
}

type M3 = [[f64; 3]; 3];

fn mul(m: &M3, v: V3) -> V3 {
    [m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2], m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2], m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2]]
}

fn len(v: V3) -> f64 {
    r::dot(v, v).sqrt()
}

/// M (row-major) from the parameters.
fn m_of(x: &[f64; 4]) -> M3 {
    let (s, c) = x[0].sin_cos();
    let (p0, p1, p2) = (x[1].exp(), x[2].exp(), x[3]);
    // R = [X' Y' Z'] with X' = (c, 0, −s), Z' = (s, 0, c); M = R S.
    [[c * p0, 0.0, c * p2 + s], [0.0, p1, 0.0], [-s * p0, 0.0, -s * p2 + c]]
}

fn inverse(m: &M3) -> (M3, f64) {
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    let i = 1.0 / det;
    (
        [
            [(m[1][1] * m[2][2] - m[1][2] * m[2][1]) * i, (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * i, (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * i],
            [(m[1][2] * m[2][0] - m[1][0] * m[2][2]) * i, (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * i, (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * i],
            [(m[1][0] * m[2][1] - m[1][1] * m[2][0]) * i, (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * i, (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * i],
        ],
        det,
    )
}

/// The LTC density D(ω) for M⁻¹ (and |det M⁻¹|).
fn ltc_pdf(minv: &M3, det_inv: f64, w: V3) -> f64 {
    let l = mul(minv, w);
    let n = len(l);
    let z = l[2] / n;
    if z <= 0.0 {
        return 0.0;
    }
    z / PI * det_inv.abs() / (n * n * n)
}

fn radical_inverse(mut i: u32) -> f64 {
    i = i.reverse_bits();
    f64::from(i) / 4_294_967_296.0
}

/// Point k of the n-point Hammersley set in [0, 1)².
fn hammersley(k: usize, n: usize) -> (f64, f64) {
    ((k as f64 + 0.5) / n as f64, radical_inverse(k as u32))
}

/// An NDF-distributed half vector (pdf D(h) cos θ_h) from (u1, u2), isotropic α.
fn sample_h(dist: Dist, alpha: f64, u1: f64, u2: f64) -> V3 {
    let tan2 = match dist {
        Dist::Ggx => alpha * alpha * u1 / (1.0 - u1).max(1e-300),
        Dist::Beckmann => -alpha * alpha * (1.0 - u1).max(1e-300).ln(),
    };
    let ct = 1.0 / (1.0 + tan2).sqrt();
    let st = (1.0 - ct * ct).max(0.0).sqrt();
    let p = 2.0 * PI * u2;
    [st * p.cos(), st * p.sin(), ct]
}

fn reflect(wo: V3, h: V3) -> V3 {
    let d = 2.0 * r::dot(wo, h);
    [d * h[0] - wo[0], d * h[1] - wo[1], d * h[2] - wo[2]]
}

/// Density of ω under NDF sampling of h and reflection of wo.
fn brdf_pdf(dist: Dist, alpha: f64, wo: V3, w: V3) -> f64 {
    let s = [w[0] + wo[0], w[1] + wo[1], w[2] + wo[2]];
    if len(s) < 1e-12 {
        return 0.0;
    }
    let h = r::normalize(s);
    let oh = r::dot(wo, h).abs().max(1e-12);
    r::d(dist, h, alpha, alpha) * h[2] / (4.0 * oh)
}

fn lobe(dist: Dist, alpha: f64, wo: V3, w: V3) -> f64 {
    r::specular_cos(dist, w, wo, alpha, alpha, 1.0)
}

/// A and B of the module doc for one (θ, α), by NDF sampling.
pub fn albedo(dist: Dist, cos_o: f64, alpha: f64) -> (f64, f64) {
    let wo = [(1.0 - cos_o * cos_o).sqrt(), 0.0, cos_o];
    let (mut a, mut b) = (0.0, 0.0);
    for k in 0..ALBEDO_SAMPLES {
        let (u1, u2) = hammersley(k, ALBEDO_SAMPLES);
        let h = sample_h(dist, alpha, u1, u2);
        let w = reflect(wo, h);
        if w[2] <= 0.0 {
            continue;
        }
        let p = brdf_pdf(dist, alpha, wo, w);
        if p <= 0.0 {
            continue;
        }
        let f = lobe(dist, alpha, wo, w) / p;
        let w5 = (1.0 - r::dot(w, h).clamp(0.0, 1.0)).powi(5);
        a += f * (1.0 - w5);
        b += f * w5;
    }
    (a / ALBEDO_SAMPLES as f64, b / ALBEDO_SAMPLES as f64)
}

/// Heitz's L3 objective of parameters x for the lobe normalized by `norm`.
fn objective(dist: Dist, alpha: f64, wo: V3, norm: f64, x: &[f64; 4]) -> f64 {
    let m = m_of(x);
    let (minv, det) = inverse(&m);
    if !det.is_finite() || det.abs() < 1e-12 {
        return f64::INFINITY;
    }
    let det_inv = 1.0 / det;
    let mut e = 0.0;
    for k in 0..FIT_SAMPLES {
        let (u1, u2) = hammersley(k, FIT_SAMPLES);
        // From the lobe.
        let w = reflect(wo, sample_h(dist, alpha, u1, u2));
        let add = |w: V3| {
            let f = lobe(dist, alpha, wo, w) / norm;
            let d = ltc_pdf(&minv, det_inv, w);
            let p = brdf_pdf(dist, alpha, wo, w) + d;
            if p > 0.0 { (f - d).abs().powi(3) / p } else { 0.0 }
        };
        e += add(w);
        // From the LTC: a cosine-distributed direction through M.
        let rr = u1.sqrt();
        let p = 2.0 * PI * u2;
        let c = [rr * p.cos(), rr * p.sin(), (1.0 - u1).max(0.0).sqrt()];
        let wl = r::normalize(mul(&m, c));
        e += add(wl);
    }
    e / FIT_SAMPLES as f64
}

/// Nelder–Mead (standard coefficients) from x0 with initial step `step`, `iters` iterations.
fn nelder_mead(f: impl Fn(&[f64; 4]) -> f64, x0: [f64; 4], step: f64, iters: usize) -> ([f64; 4], f64) {
    let mut s: Vec<([f64; 4], f64)> = (0..5)
        .map(|i| {
            let mut x = x0;
            if i > 0 {
                x[i - 1] += step;
            }
            (x, f(&x))
        })
        .collect();
    for _ in 0..iters {
        s.sort_by(|a, b| a.1.total_cmp(&b.1));
        if (s[4].1 - s[0].1).abs() <= 1e-10 * s[0].1.abs().max(1e-30) {
            break;
        }
        let mut c = [0.0; 4];
        for p in &s[..4] {
            for j in 0..4 {
                c[j] += p.0[j] / 4.0;
            }
        }
        let along = |t: f64| {
            let mut x = [0.0; 4];
            for j in 0..4 {
                x[j] = c[j] + t * (s[4].0[j] - c[j]);
            }
            x
        };
        let xr = along(-1.0);
        let fr = f(&xr);
        if fr < s[0].1 {
            let xe = along(-2.0);
            let fe = f(&xe);
            s[4] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < s[3].1 {
            s[4] = (xr, fr);
        } else {
            let xc = if fr < s[4].1 { along(-0.5) } else { along(0.5) };
            let fc = f(&xc);
            if fc < s[4].1.min(fr) {
                s[4] = (xc, fc);
            } else {
                let best = s[0].0;
                for p in s.iter_mut().skip(1) {
                    for j in 0..4 {
                        p.0[j] = best[j] + 0.5 * (p.0[j] - best[j]);
                    }
                    p.1 = f(&p.0);
                }
            }
        }
    }
    s.sort_by(|a, b| a.1.total_cmp(&b.1));
    (s[0].0, s[0].1)
}

/// Fits one cell from the start `x0`.
pub fn fit_cell(dist: Dist, cos_o: f64, alpha: f64, x0: [f64; 4]) -> LtcCell {
    let wo = [(1.0 - cos_o * cos_o).sqrt(), 0.0, cos_o];
    let (a, b) = albedo(dist, cos_o, alpha);
    let norm = (a + b).max(1e-30);
    let (x, err) = nelder_mead(|x| objective(dist, alpha, wo, norm, x), x0, 0.05, 400);
    let (minv, _) = inverse(&m_of(&x));
    let s = minv[2][2];
    LtcCell { minv: [minv[0][0] / s, minv[0][2] / s, minv[1][1] / s, minv[2][0] / s], a, b, err, x }
}

/// The whole table of one NDF, cell [t][a] at index t * LTC_N + a. Deterministic.
pub fn fit_table(dist: Dist) -> Vec<LtcCell> {
    let mut cells = vec![None; LTC_N * LTC_N];
    let mut start_row = [0.0, 0.0, 0.0, 0.0]; // the cosine lobe: φ = 0, p0 = p1 = 1, p2 = 0
    for t in 0..LTC_N {
        let c = row_cos(t);
        let mut x0 = start_row;
        for a in (0..LTC_N).rev() {
            let cell = fit_cell(dist, c, col_alpha(a), x0);
            x0 = cell.x;
            if a == LTC_N - 1 {
                start_row = cell.x;
            }
            cells[t * LTC_N + a] = Some(cell);
        }
    }
    cells.into_iter().map(|c| c.expect("every cell fitted")).collect()
}

/// Texels as `common/ltc.wgsl` reads them: a 2D array LTC_N (α) × LTC_N (θ) × 4 layers,
/// layer 2·ndf = (m00, m02, m11, m20) of M⁻¹, layer 2·ndf + 1 = (A, B, 0, 0); ndf 0 GGX, 1 Beckmann.
pub fn table_data(ggx: &[LtcCell], beckmann: &[LtcCell]) -> LutData {
    let mut bytes = Vec::with_capacity(LTC_N * LTC_N * 4 * 16);
    for cells in [ggx, beckmann] {
        for layer in 0..2 {
            for c in cells {
                let v = if layer == 0 { c.minv } else { [c.a, c.b, 0.0, 0.0] };
                for x in v {
                    bytes.extend_from_slice(&(x as f32).to_le_bytes());
                }
            }
        }
    }
    LutData { width: LTC_N as u32, height: LTC_N as u32, layers: 4, format: LutFormat::Rgba32Float, shape: LutShape::D2Array, bytes }
}

/// Both NDFs' fitted tables.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    pub ggx: Vec<LtcCell>,
    pub beckmann: Vec<LtcCell>,
}

/// Name of the file `glints lut ltc` writes (and the committed copy, `glints-methods/data/`).
pub const FILE_NAME: &str = "ltc-table.glut";

/// The committed table (written by `glints lut ltc --out crates/glints-methods/data`; a test
/// checks that the fitter reproduces its cells).
const COMMITTED: &[u8] = include_bytes!("../data/ltc-table.glut");

/// Fits both tables (GGX and Beckmann on two threads). Deterministic.
pub fn fit() -> Fit {
    std::thread::scope(|s| {
        let g = s.spawn(|| fit_table(Dist::Ggx));
        let beckmann = fit_table(Dist::Beckmann);
        Fit { ggx: g.join().unwrap_or_else(|_| fit_table(Dist::Ggx)), beckmann }
    })
}

impl Fit {
    pub fn data(&self) -> LutData {
        table_data(&self.ggx, &self.beckmann)
    }
}

/// The table the renderer binds: the committed file, checked (size, format, finite values).
pub fn table() -> Result<LutData, String> {
    let f = crate::lut::decode(COMMITTED).map_err(|e| format!("the committed LTC table ({FILE_NAME}) is broken: {e}; regenerate it with `glints lut ltc --out crates/glints-methods/data`"))?;
    let d = f.data;
    let want = (LTC_N as u32, LTC_N as u32, 4, LutFormat::Rgba32Float, LutShape::D2Array);
    if (d.width, d.height, d.layers, d.format, d.shape) != want || f.method != "ltc" {
        return Err(format!("the committed LTC table ({FILE_NAME}) is {}x{}x{} {:?} for `{}`, not {LTC_N}x{LTC_N}x4 Rgba32Float for `ltc`; regenerate it with `glints lut ltc --out crates/glints-methods/data`", d.width, d.height, d.layers, d.format, f.method));
    }
    if d.bytes.chunks_exact(4).any(|b| !f32::from_le_bytes([b[0], b[1], b[2], b[3]]).is_finite()) {
        return Err(format!("the committed LTC table ({FILE_NAME}) holds a non-finite value; regenerate it with `glints lut ltc --out crates/glints-methods/data`"));
    }
    Ok(d)
}

/// The cells of one NDF (0 GGX, 1 Beckmann) read back from table data (as f32, like the GPU).
pub fn cells_of(d: &LutData, ndf: usize) -> Vec<LtcCell> {
    let f = |layer: usize, i: usize, c: usize| {
        let o = ((layer * LTC_N * LTC_N + i) * 4 + c) * 4;
        f64::from(f32::from_le_bytes([d.bytes[o], d.bytes[o + 1], d.bytes[o + 2], d.bytes[o + 3]]))
    };
    (0..LTC_N * LTC_N).map(|i| LtcCell { minv: [f(2 * ndf, i, 0), f(2 * ndf, i, 1), f(2 * ndf, i, 2), f(2 * ndf, i, 3)], a: f(2 * ndf + 1, i, 0), b: f(2 * ndf + 1, i, 1), err: 0.0, x: [0.0; 4] }).collect()
}

/// The bilinear lookup of `common/ltc.wgsl`'s `ltc_lookup`, on the CPU.
pub fn lookup(cells: &[LtcCell], cos_o: f64, alpha: f64) -> LtcCell {
    let n1 = (LTC_N - 1) as f64;
    let fy = (1.0 - cos_o).clamp(0.0, 1.0).sqrt() * n1;
    let fx = ((alpha - LTC_ALPHA_MIN) / (1.0 - LTC_ALPHA_MIN)).clamp(0.0, 1.0).sqrt() * n1;
    let (x0, y0) = ((fx as usize).min(LTC_N - 2), (fy as usize).min(LTC_N - 2));
    let (tx, ty) = ((fx - x0 as f64).clamp(0.0, 1.0), (fy - y0 as f64).clamp(0.0, 1.0));
    let at = |x: usize, y: usize| &cells[y * LTC_N + x];
    let mix = |a: f64, b: f64, t: f64| a + (b - a) * t;
    let bil = |g: &dyn Fn(&LtcCell) -> f64| mix(mix(g(at(x0, y0)), g(at(x0 + 1, y0)), tx), mix(g(at(x0, y0 + 1)), g(at(x0 + 1, y0 + 1)), tx), ty);
    LtcCell { minv: [bil(&|c| c.minv[0]), bil(&|c| c.minv[1]), bil(&|c| c.minv[2]), bil(&|c| c.minv[3])], a: bil(&|c| c.a), b: bil(&|c| c.b), err: 0.0, x: [0.0; 4] }
}

/// The fitting error against numerical integration of the lobe, as a Markdown table: for each
/// NDF, α and view angle θo, |relative error| of the looked-up LTC's integral over caps of
/// half-angle 5°, 15°, 45° around the mirror direction (QMC, 2¹⁶ points per cap), and of A + B
/// against a 400 × 400 hemisphere midpoint rule (which itself under-resolves α < 0.1).
pub fn error_table(fit: &Fit) -> String {
    let mut s = String::from("| NDF | α | θo | cap 5° | cap 15° | cap 45° | albedo A+B |\n|---|---|---|---|---|---|---|\n");
    for (name, dist, cells) in [("GGX", Dist::Ggx, &fit.ggx), ("Beckmann", Dist::Beckmann, &fit.beckmann)] {
        for alpha in [0.05, 0.1, 0.25, 0.5, 1.0] {
            for deg in [0.0f64, 30.0, 60.0, 80.0] {
                let c = deg.to_radians().cos();
                let cell = lookup(cells, c, alpha);
                let st = (1.0 - c * c).sqrt();
                let mut e = [0.0; 3];
                for (k, half) in [5.0f64, 15.0, 45.0].iter().enumerate() {
                    let (b, l) = cap_error(dist, c, alpha, &cell, [-st, 0.0, c], half.to_radians(), 1 << 16);
                    e[k] = 100.0 * ((l - b) / b).abs();
                }
                let wo = [st, 0.0, c];
                let q = r::hemisphere_integral(400, 400, |w| lobe(dist, alpha, wo, w));
                let alb = 100.0 * ((cell.a + cell.b - q) / q).abs();
                s += &format!("| {name} | {alpha} | {deg}° | {:.1} % | {:.1} % | {:.1} % | {alb:.2} % |\n", e[0], e[1], e[2]);
            }
        }
    }
    s
}

/// ∫ over the cap of half-angle `half` around direction `axis` of the lobe (F = 1) and of its
/// LTC (norm × LTC probability), by QMC over the cap's solid angle: the fitting error table.
pub fn cap_error(dist: Dist, cos_o: f64, alpha: f64, cell: &LtcCell, axis: V3, half: f64, n: usize) -> (f64, f64) {
    let wo = [(1.0 - cos_o * cos_o).sqrt(), 0.0, cos_o];
    let minv = [[cell.minv[0], 0.0, cell.minv[1]], [0.0, cell.minv[2], 0.0], [cell.minv[3], 0.0, 1.0]];
    let det = cell.minv[2] * (cell.minv[0] - cell.minv[1] * cell.minv[3]);
    let axis = r::normalize(axis);
    let u = r::normalize(if axis[0].abs() > 0.9 { [0.0, 1.0, 0.0] } else { [1.0, 0.0, 0.0] });
    let u = r::normalize([u[1] * axis[2] - u[2] * axis[1], u[2] * axis[0] - u[0] * axis[2], u[0] * axis[1] - u[1] * axis[0]]);
    let v = [axis[1] * u[2] - axis[2] * u[1], axis[2] * u[0] - axis[0] * u[2], axis[0] * u[1] - axis[1] * u[0]];
    let cmin = half.cos();
    let (mut sb, mut sl) = (0.0, 0.0);
    for k in 0..n {
        let (u1, u2) = hammersley(k, n);
        let c = 1.0 - (1.0 - cmin) * u1;
        let s = (1.0 - c * c).max(0.0).sqrt();
        let p = 2.0 * PI * u2;
        let w = [axis[0] * c + s * (p.cos() * u[0] + p.sin() * v[0]), axis[1] * c + s * (p.cos() * u[1] + p.sin() * v[1]), axis[2] * c + s * (p.cos() * u[2] + p.sin() * v[2])];
        sb += lobe(dist, alpha, wo, w);
        sl += ltc_pdf(&minv, det, w);
    }
    let omega = 2.0 * PI * (1.0 - cmin) / n as f64;
    (sb * omega, sl * omega * (cell.a + cell.b))
}

/// ∫ cos θ dω (sr) over the spherical polygon `verts` (seen from the origin, any winding),
/// clipped to z ≥ 0: Lambert's / Arvo's edge sum, as `area_poly_cos_integral` of
/// `common/area.wgsl` does in f32 (here f64, for the fitter's tests and error tables).
pub fn poly_cos_integral(verts: &[V3]) -> f64 {
    let edge = |a: V3, b: V3| {
        let c = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
        let s = len(c);
        if s < 1e-300 { 0.0 } else { s.atan2(r::dot(a, b)) * c[2] / s }
    };
    let n = verts.len();
    let (mut sum, mut exit_p, mut entry_p, mut crossings) = (0.0, [0.0; 3], [0.0; 3], 0);
    for i in 0..n {
        let (a, b) = (verts[(i + n - 1) % n], verts[i]);
        let (au, bu) = (a[2] >= 0.0, b[2] >= 0.0);
        if au && bu {
            sum += edge(a, b);
        } else if au != bu {
            let t = a[2] / (a[2] - b[2]);
            let x = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), 0.0];
            if au {
                sum += edge(a, x);
                exit_p = x;
            } else {
                sum += edge(x, b);
                entry_p = x;
            }
            crossings += 1;
        }
    }
    if crossings >= 2 {
        sum += edge(exit_p, entry_p);
    }
    0.5 * sum.abs()
}

/// The probability mass of a cell's LTC over the polygon `verts` (tangent frame, z = normal)
/// for the view `wo`: the polygon turned so that wo's azimuth is +x (the table's frame),
/// mapped by M⁻¹, clipped to the cosine's horizon, cosine-integrated, over π (ltc.wgsl's
/// `ltc_light_mass`).
pub fn poly_mass(cell: &LtcCell, wo: V3, verts: &[V3]) -> f64 {
    let l = (wo[0] * wo[0] + wo[1] * wo[1]).sqrt();
    let (c, s) = if l > 1e-12 { (wo[0] / l, wo[1] / l) } else { (1.0, 0.0) };
    let m = &cell.minv;
    let t: Vec<V3> = verts
        .iter()
        .map(|v| {
            let (x, y, z) = (c * v[0] + s * v[1], -s * v[0] + c * v[1], v[2]);
            [m[0] * x + m[1] * z, m[2] * y, m[3] * x + z]
        })
        .collect();
    (poly_cos_integral(&t) / PI).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_committed_table_is_what_the_fitter_makes() {
        // Deterministic: refitting the first row (normal view, every α, each cell from its
        // rougher neighbour, as fit_table does) reproduces the committed numbers to f32
        // rounding. The full refit is `glints lut ltc`.
        let d = table().unwrap_or_else(|e| panic!("{e}"));
        for (ndf, dist) in [(0, Dist::Ggx), (1, Dist::Beckmann)] {
            let cells = cells_of(&d, ndf);
            let mut x0 = [0.0; 4];
            for a in (0..LTC_N).rev() {
                let fresh = fit_cell(dist, row_cos(0), col_alpha(a), x0);
                x0 = fresh.x;
                let c = cells[a];
                for k in 0..4 {
                    assert!((fresh.minv[k] - c.minv[k]).abs() <= 1e-5 * c.minv[k].abs().max(1.0), "{dist:?} cell (0, {a}) entry {k}: refit {} committed {}", fresh.minv[k], c.minv[k]);
                }
                assert!((fresh.a - c.a).abs() <= 1e-6 && (fresh.b - c.b).abs() <= 1e-6, "{dist:?} cell (0, {a}): albedo");
            }
        }
    }

    #[test]
    fn albedo_matches_a_hemisphere_quadrature() {
        // A + B is the directional albedo ∫ f_s cos dω (F = 1); a dense midpoint rule agrees.
        for (dist, c, al) in [(Dist::Ggx, 0.9, 0.5), (Dist::Beckmann, 0.5, 0.3), (Dist::Ggx, 0.2, 0.8)] {
            let wo = [(1.0f64 - c * c).sqrt(), 0.0, c];
            let q = r::hemisphere_integral(800, 800, |w| lobe(dist, al, wo, w));
            let (a, b) = albedo(dist, c, al);
            assert!(((a + b) - q).abs() < 5e-3 * q, "{dist:?} cos {c} alpha {al}: {} vs {q}", a + b);
            assert!(b > 0.0 && b < 0.2 * a, "the Schlick part is small: A {a} B {b}");
        }
    }

    #[test]
    fn a_fitted_cell_matches_the_lobe_over_caps() {
        // One cell fitted from a start near the lobe: over caps around the lobe's peak the LTC's
        // integral is within 5 % of the lobe's for GGX, 20 % for Beckmann (measured 9 % and
        // 16 % at caps of 17° and 34°: Beckmann's exponential tail is what a transformed cosine
        // fits worst; the table's full error: docs/ltc.md).
        for (dist, c, al) in [(Dist::Ggx, 0.8, 0.4), (Dist::Beckmann, 0.6, 0.25)] {
            let cell = fit_cell(dist, c, al, [-(c as f64).acos(), (al as f64).ln(), (al as f64).ln(), 0.0]);
            let s = (1.0 - c * c).sqrt();
            for half in [0.3f64, 0.6, 1.2] {
                let (b, l) = cap_error(dist, c, al, &cell, [-s, 0.0, c], half, 1 << 16);
                let tol = if dist == Dist::Ggx { 0.05 } else { 0.2 };
                assert!((l - b).abs() < tol * b, "{dist:?} cos {c} alpha {al} cap {half}: ltc {l} lobe {b}");
            }
            // A bad fit is caught: the identity (cosine) LTC is far off for this lobe.
            let bad = LtcCell { minv: [1.0, 0.0, 1.0, 0.0], ..cell };
            let (b, l) = cap_error(dist, c, al, &bad, [-s, 0.0, c], 0.3, 1 << 16);
            assert!((l - b).abs() > 0.2 * b, "the control: {l} vs {b}");
        }
    }
}

/// Tests over real emitters (rects, disks, spheres): the LTC alone and with its sampled
/// residual (`common/ltc.wgsl`'s `ltc_residual`, mirrored here in f64) against quadrature.
#[cfg(test)]
mod area_tests {
    use super::*;
    fn cr(a: V3, b: V3) -> V3 {
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    }
    fn basis(n: V3) -> (V3, V3) {
        let a = if n[0].abs() > 0.9 { [0.0, 1.0, 0.0] } else { [1.0, 0.0, 0.0] };
        let u = r::normalize(cr(a, n));
        (u, cr(n, u))
    }
    fn ax(c: V3, u: V3, v: V3, a: f64, b: f64) -> V3 {
        [c[0] + a * u[0] + b * v[0], c[1] + a * u[1] + b * v[1], c[2] + a * u[2] + b * v[2]]
    }
    /// (polygon, quadrature of g over the emitter)
    struct Em { poly: Vec<V3>, c: V3, u: V3, v: V3, shape: u32, r: f64 }
    fn rect(c: V3, normal: V3, hx: f64, hy: f64, rot: f64) -> Em {
        let (u0, v0) = basis(r::normalize(normal));
        let u = [hx * (u0[0] * rot.cos() + v0[0] * rot.sin()), hx * (u0[1] * rot.cos() + v0[1] * rot.sin()), hx * (u0[2] * rot.cos() + v0[2] * rot.sin())];
        let v = [hy * (-u0[0] * rot.sin() + v0[0] * rot.cos()), hy * (-u0[1] * rot.sin() + v0[1] * rot.cos()), hy * (-u0[2] * rot.sin() + v0[2] * rot.cos())];
        let poly = vec![ax(c, u, v, -1.0, -1.0), ax(c, u, v, 1.0, -1.0), ax(c, u, v, 1.0, 1.0), ax(c, u, v, -1.0, 1.0)];
        Em { poly, c, u, v, shape: 0, r: 0.0 }
    }
    fn disk_poly(c: V3, u: V3, v: V3) -> Vec<V3> {
        let k = 1.0130016;
        (0..16).map(|i| { let t = 2.0 * PI * i as f64 / 16.0; ax(c, u, v, k * t.cos(), k * t.sin()) }).collect()
    }
    fn disk(c: V3, normal: V3, rad: f64) -> Em {
        let (u, v) = basis(r::normalize(normal));
        let (u, v) = ([u[0] * rad, u[1] * rad, u[2] * rad], [v[0] * rad, v[1] * rad, v[2] * rad]);
        Em { poly: disk_poly(c, u, v), c, u, v, shape: 1, r: rad }
    }
    fn sphere(c: V3, rad: f64) -> Em {
        let d2 = r::dot(c, c);
        let d = d2.sqrt();
        let cc = [c[0] * (1.0 - rad * rad / d2), c[1] * (1.0 - rad * rad / d2), c[2] * (1.0 - rad * rad / d2)];
        let rs = rad * (d2 - rad * rad).sqrt() / d;
        let (u, v) = basis([-c[0] / d, -c[1] / d, -c[2] / d]);
        let (u, v) = ([u[0] * rs, u[1] * rs, u[2] * rs], [v[0] * rs, v[1] * rs, v[2] * rs]);
        Em { poly: disk_poly(cc, u, v), c, u, v, shape: 2, r: rad }
    }
    fn integrate(e: &Em, n: usize, g: impl Fn(V3) -> f64) -> f64 {
        let mut s = 0.0;
        if e.shape == 2 {
            let d = len(e.c);
            let w = [e.c[0] / d, e.c[1] / d, e.c[2] / d];
            let cmax = (1.0 - (e.r / d).powi(2)).max(0.0).sqrt();
            let (u, v) = basis(w);
            for i in 0..n {
                let c = 1.0 - (1.0 - cmax) * (i as f64 + 0.5) / n as f64;
                let sn = (1.0 - c * c).max(0.0).sqrt();
                for j in 0..4 * n {
                    let p = 2.0 * PI * (j as f64 + 0.5) / (4 * n) as f64;
                    s += g(ax([w[0] * c, w[1] * c, w[2] * c], u, v, sn * p.cos(), sn * p.sin()));
                }
            }
            return s * (1.0 - cmax) * 2.0 * PI / (4 * n * n) as f64;
        }
        let nl = cr(e.u, e.v);
        let area4 = len(nl) * 4.0;
        let nl = r::normalize(nl);
        if r::dot(e.c, nl) >= 0.0 { return 0.0; }
        for i in 0..n {
            for j in 0..n {
                let a = -1.0 + 2.0 * (i as f64 + 0.5) / n as f64;
                let b = -1.0 + 2.0 * (j as f64 + 0.5) / n as f64;
                if e.shape == 1 && a * a + b * b > 1.0 { continue; }
                let p = ax(e.c, e.u, e.v, a, b);
                let d2 = r::dot(p, p);
                let dir = r::normalize(p);
                s += g(dir) * (-r::dot(dir, nl)) / d2;
            }
        }
        s * area4 / (n * n) as f64
    }
    /// The issue's sweep (as tests/gpu/area.rs): GGX and Beckmann, α 0.1 / 0.3 / 0.6, θo
    /// 0° / 40° / 70°, a rect, a disk and a sphere at distance 2 at the mirror direction (size
    /// `sizes[0]`) and `off` beside it (size `sizes[1]`); other arguments make held-out sweeps.
    fn sweep(alphas: [f64; 3], degs: [f64; 3], sizes: [f64; 2], off: f64) -> Vec<(u32, f64, V3, Em)> {
        let mut cases = Vec::new();
        for ndf in [0u32, 1] {
            for a in alphas {
                for deg in degs {
                    let t = deg.to_radians();
                    let wo = [t.sin(), 0.0, t.cos()];
                    let mirror = [-t.sin(), 0.0, t.cos()];
                    for (k, off) in [0.0f64, off].iter().enumerate() {
                        let dir = r::normalize([mirror[0] + off, 0.2 * off, mirror[2]]);
                        let c = [2.0 * dir[0], 2.0 * dir[1], 2.0 * dir[2]];
                        let nd = [-dir[0], -dir[1], -dir[2]];
                        let size = sizes[k];
                        cases.push((ndf, a, wo, rect(c, nd, size, 0.6 * size, 0.4)));
                        cases.push((ndf, a, wo, disk(c, nd, size)));
                        cases.push((ndf, a, wo, sphere(c, 0.6 * size)));
                    }
                }
            }
        }
        cases
    }
    fn hit(e: &Em, w: V3) -> bool {
        if e.shape == 2 {
            let tc = r::dot(e.c, w);
            return tc > 0.0 && r::dot(e.c, e.c) - tc * tc <= e.r * e.r;
        }
        let n = cr(e.u, e.v);
        let (dn, cn) = (r::dot(w, n), r::dot(e.c, n));
        if cn >= 0.0 || dn >= 0.0 { return false; }
        let t = cn / dn;
        let q = [w[0] * t - e.c[0], w[1] * t - e.c[1], w[2] * t - e.c[2]];
        if e.shape == 0 { r::dot(q, e.u).abs() <= r::dot(e.u, e.u) && r::dot(q, e.v).abs() <= r::dot(e.v, e.v) } else { r::dot(q, q) <= r::dot(e.u, e.u) }
    }
    /// The solid-angle pdf of uniform light sampling at the hit and the edge fade (ltc.wgsl's
    /// area_sample_hit; None: miss).
    fn light_pdf(e: &Em, w: V3) -> Option<(f64, f64)> {
        if !hit(e, w) { return None; }
        let fade = |rho: f64| ((1.0 - rho) / CV_FADE).clamp(0.0, 1.0);
        if e.shape == 2 {
            let d = len(e.c);
            let cmax = (1.0 - (e.r / d).powi(2)).max(0.0).sqrt();
            let rho = (1.0 - r::dot(e.c, w) / d) / (1.0 - cmax);
            return Some((1.0 / (2.0 * PI * (1.0 - cmax)), fade(rho)));
        }
        let n = cr(e.u, e.v);
        let ln = len(n);
        let t = r::dot(e.c, n) / r::dot(w, n);
        let area = if e.shape == 0 { 4.0 * ln } else { PI * ln };
        let cosl = (r::dot(w, n) / ln).abs();
        let q = [w[0] * t - e.c[0], w[1] * t - e.c[1], w[2] * t - e.c[2]];
        let s = if e.shape == 0 { fade(r::dot(q, e.u).abs() / r::dot(e.u, e.u)) * fade(r::dot(q, e.v).abs() / r::dot(e.v, e.v)) } else { fade((r::dot(q, q) / r::dot(e.u, e.u)).sqrt()) };
        Some((t * t / (area * cosl), s))
    }
    /// ltc.wgsl's area_sample_at: (direction, solid-angle pdf, edge fade) from u, no ray test.
    fn light_at(e: &Em, u1: f64, u2: f64) -> Option<(V3, f64, f64)> {
        let fade = |rho: f64| ((1.0 - rho) / CV_FADE).clamp(0.0, 1.0);
        if e.shape == 2 {
            let d = len(e.c);
            let w = [e.c[0] / d, e.c[1] / d, e.c[2] / d];
            let cmax = (1.0 - (e.r / d).powi(2)).max(0.0).sqrt();
            let (bu, bv) = basis(w);
            let c = 1.0 - (1.0 - cmax) * u1;
            let sn = (1.0 - c * c).max(0.0).sqrt();
            let p = 2.0 * PI * u2;
            return Some((ax([w[0] * c, w[1] * c, w[2] * c], bu, bv, sn * p.cos(), sn * p.sin()), 1.0 / (2.0 * PI * (1.0 - cmax)), fade(u1)));
        }
        let (a, b, f) = if e.shape == 0 {
            let (a, b) = (2.0 * u1 - 1.0, 2.0 * u2 - 1.0);
            (a, b, fade(a.abs()) * fade(b.abs()))
        } else {
            let rr = u1.sqrt();
            let p = 2.0 * PI * u2;
            (rr * p.cos(), rr * p.sin(), fade(rr))
        };
        let q = ax(e.c, e.u, e.v, a, b);
        let d2 = r::dot(q, q);
        let w = r::normalize(q);
        let n = cr(e.u, e.v);
        let ln = len(n);
        let dn = r::dot(w, n);
        if r::dot(e.c, n) >= 0.0 || dn >= 0.0 { return None; }
        let area = if e.shape == 0 { 4.0 * ln } else { PI * ln };
        Some((w, d2 * ln / (area * -dn), f))
    }
    /// The f64 mirror of ltc.wgsl's area_smooth_specular on the LTC path: n P + the residual
    /// by MIS of 2 h points over the light and 2 h from the LTC (h = 0: the LTC alone).
    fn mis(cell: &LtcCell, dist: Dist, a: f64, f0: f64, wo: V3, e: &Em, h: usize) -> f64 {
        let n = f0 * cell.a + cell.b;
        let p = poly_mass(cell, wo, &e.poly);
        let minv = [[cell.minv[0], 0.0, cell.minv[1]], [0.0, cell.minv[2], 0.0], [cell.minv[3], 0.0, 1.0]];
        let (m, det) = inverse(&minv);
        let l = (wo[0] * wo[0] + wo[1] * wo[1]).sqrt();
        let (c, s) = if l > 1e-12 { (wo[0] / l, wo[1] / l) } else { (1.0, 0.0) };
        let to_lobe = |w: V3| [c * w[0] + s * w[1], -s * w[0] + c * w[1], w[2]];
        let pd = |w: V3| ltc_pdf(&minv, det, to_lobe(w));
        let gf = |w: V3| r::specular_cos(dist, w, wo, a, a, f0) - n * pd(w);
        let ns = (2 * h) as f64;
        let mut acc = 0.0;
        for k in 0..2 * h {
            let (u1, u2) = hammersley(k % h, h);
            let (l1, l2) = if k >= h { (u2, u1) } else { (u1, u2) };
            if let Some((w, pl, sf)) = light_at(e, l1, l2) {
                let p = pd(w);
                acc += gf(w) * (1.0 - sf * p / (pl + p)) / (ns * pl);
            }
            let u2 = if k >= h { 1.0 - u2 } else { u2 };
            let rr = u1.sqrt();
            let ph = 2.0 * PI * u2;
            let cd = [rr * ph.cos(), rr * ph.sin(), (1.0 - u1).max(0.0).sqrt()];
            let wl = r::normalize(mul(&m, cd));
            let w = [c * wl[0] - s * wl[1], s * wl[0] + c * wl[1], wl[2]];
            if let Some((pl, sf)) = light_pdf(e, w) {
                acc += gf(w) * sf / (ns * (pl + pd(w)));
            }
        }
        n * p + acc
    }
    /// Mean and worst (over cases; worst over F0 0.9 / 0.6 / 0.3 per case) relative error per
    /// NDF of the LTC alone (`nl = nd = 0`) or with its residual, against 300² quadrature.
    fn errors(cases: &[(u32, f64, V3, Em)], h: usize) -> [(f64, f64); 2] {
        let d = table().unwrap_or_else(|e| panic!("{e}"));
        let tabs = [cells_of(&d, 0), cells_of(&d, 1)];
        let mut errs = [Vec::new(), Vec::new()];
        for (ndf, a, wo, e) in cases {
            let dist = if *ndf == 1 { Dist::Beckmann } else { Dist::Ggx };
            let cl = lookup(&tabs[*ndf as usize], wo[2], *a);
            let mut worst = 0.0f64;
            for f0 in [0.9, 0.6, 0.3] {
                let q = integrate(e, 300, |w| r::specular_cos(dist, w, *wo, *a, *a, f0));
                let l = mis(&cl, dist, *a, f0, *wo, e, h).max(0.0);
                worst = worst.max((l - q).abs() / q.max(1e-6));
            }
            errs[*ndf as usize].push(worst);
        }
        errs.map(|e| (e.iter().sum::<f64>() / e.len() as f64, e.iter().cloned().fold(0.0, f64::max)))
    }

    #[test]
    fn the_sampled_residual_brings_the_ltc_within_1_percent_over_the_sweep() {
        // Issue 20: the smooth lobe under an area light within 1 % of brute force. The table's
        // LTC alone misses it (measured GGX mean 3.56 %, worst 26.4 %; Beckmann 10.40 %, 32.3 %:
        // the same numbers as the shader on lavapipe, so the shader reads the table right and
        // the error is the fit's), with the residual sampled as ltc.wgsl does it meets it
        // (measured GGX 0.39 % / 2.7 %, Beckmann 0.93 % / 7.1 %; held out 0.65 % / 3.2 % and
        // 1.55 % / 8.9 %). A held-out sweep (other
        // roughnesses, views, sizes, offset) checks that CV_HALF was not tuned to the sweep.
        let issue = sweep([0.1, 0.3, 0.6], [0.0, 40.0, 70.0], [0.6, 1.5], 0.35);
        let held = sweep([0.05, 0.2, 0.45], [20.0, 55.0, 80.0], [0.4, 1.0], 0.2);
        let alone = errors(&issue, 0);
        let with = errors(&issue, CV_HALF);
        let held_with = errors(&held, CV_HALF);
        for (k, name) in [(0, "GGX"), (1, "Beckmann")] {
            eprintln!("{name}: LTC alone mean {:.2} % worst {:.2} %; with its residual mean {:.2} % worst {:.2} %; held-out sweep mean {:.2} % worst {:.2} %", 100.0 * alone[k].0, 100.0 * alone[k].1, 100.0 * with[k].0, 100.0 * with[k].1, 100.0 * held_with[k].0, 100.0 * held_with[k].1);
            assert!(alone[k].0 > 0.03, "{name}: the LTC alone is within {:.2} %: the control is not seeing the fit's error", 100.0 * alone[k].0);
            assert!(with[k].0 <= 0.01 && with[k].1 <= 0.08, "{name}: mean {:.2} % (goal 1 %), worst {:.2} % (stated 8 %)", 100.0 * with[k].0, 100.0 * with[k].1);
            assert!(held_with[k].0 <= 0.02 && held_with[k].1 <= 0.10, "{name} held out: mean {:.2} %, worst {:.2} %", 100.0 * held_with[k].0, 100.0 * held_with[k].1);
        }
    }

    #[test]
    fn sharp_lobes_under_large_lights() {
        // The softbox scene's materials (roughness 0.2: α 0.04) and sharper: below the issue's
        // sweep. The LTC alone and with its residual against quadrature.
        let cases = sweep([0.02, 0.04, 0.08], [0.0, 40.0, 70.0], [0.6, 1.5], 0.35);
        let (alone, with) = (errors(&cases, 0), errors(&cases, CV_HALF));
        for (k, name) in [(0, "GGX"), (1, "Beckmann")] {
            eprintln!("{name} α 0.02-0.08: LTC alone mean {:.2} % worst {:.2} %; with its residual mean {:.2} % worst {:.2} %", 100.0 * alone[k].0, 100.0 * alone[k].1, 100.0 * with[k].0, 100.0 * with[k].1);
            assert!(with[k].0 < alone[k].0, "{name}: the residual makes sharp lobes worse");
        }
    }

    #[test]
    fn the_quality_configuration_is_the_fit_and_the_residual_removes_it() {
        // `glints quality --light rect:1` and `sphere:0.5` read LTC / quadrature = 0.8993 for
        // both (docs/quality-method.md; both lights subtend the same 0.167 rad half-angle). One
        // configuration of that view, its centre pixel: Beckmann α 0.5 (the quality material),
        // θo 50° (its 40° camera pitch), the light 3 m away at the mirror direction, F0 0.9.
        // The LTC alone is off by 9 % here (measured 1.094 rect, 1.102 sphere: the fitted
        // density's shape, the table's cell read exactly as the shader reads it, whose albedo
        // A + B matches quadrature to 0.1 %), and the view's sum mixes such errors of both
        // signs into 0.899; no constant factor is missing (it would show at every light, and the
        // small-light path, which bypasses the table, reads 0.9999). The residual removes it.
        let t = 50f64.to_radians();
        let wo = [t.sin(), 0.0, t.cos()];
        let c = [-3.0 * t.sin(), 0.0, 3.0 * t.cos()];
        let nd = [t.sin(), 0.0, -t.cos()];
        let (dist, a) = (Dist::Beckmann, 0.5);
        let d = table().unwrap_or_else(|e| panic!("{e}"));
        let cl = lookup(&cells_of(&d, 1), t.cos(), a);
        for e in [rect(c, nd, 0.5, 0.5, 0.0), sphere(c, 0.5)] {
            let q = integrate(&e, 300, |w| r::specular_cos(dist, w, wo, a, a, 0.9));
            let alone = (0.9 * cl.a + cl.b) * poly_mass(&cl, wo, &e.poly) / q;
            let with = mis(&cl, dist, a, 0.9, wo, &e, CV_HALF) / q;
            eprintln!("shape {}: LTC alone / quadrature {alone:.4}, with the residual {with:.4}", e.shape);
            assert!((alone - 1.0).abs() > 0.05, "shape {}: the LTC alone {alone}: the control does not see the fit's error", e.shape);
            assert!((with - 1.0).abs() < 0.01, "shape {}: with the residual {with}", e.shape);
        }
    }

    #[test]
    fn the_shader_uses_the_same_point_sets() {
        let w = crate::shaders::LTC_WGSL;
        assert!(w.contains(&format!("const LTC_CV_HALF: u32 = {CV_HALF}u;")), "common/ltc.wgsl's LTC_CV_HALF differs from ltc::CV_HALF");
        assert!(w.contains(&format!("const LTC_CV_FADE: f32 = {CV_FADE:?};")), "common/ltc.wgsl's LTC_CV_FADE differs from ltc::CV_FADE");
    }
}
