//! The dictionary of multiscale 1D slope marginals of `chermain2020` (paper §4.2, "dictionary").
//!
//! # What it holds
//!
//! `N` marginals (192), each at `L` levels (16), each sampled at `T` texels (64). Marginal `m`
//! owns ONE list of lobe means `mu_m[0..2^(L-1)]`, importance-sampled from the target: the 1D
//! slope marginal of an isotropic Beckmann distribution of roughness `alpha_dict` (a normal law
//! of standard deviation `alpha_dict / sqrt(2)`, paper eq. 2). Level `l` of marginal `m` is
//!
//! ```text
//! P_{m,l}(x) = 1/2^l * sum_{k < 2^l} 1/2 [ g(x - mu_k) + g(x + mu_k) ],   g = N(0, sigma_lobe)
//! ```
//!
//! the normalized mixture of Gaussian lobes on the FIRST `2^l` means, mirrored (symmetric in x,
//! so only `x >= 0` is stored). Level `l+1` contains every lobe of level `l`: the levels are
//! nested, which is what keeps the LOD transitions of the method from popping (paper §4.3).
//! Level `l` therefore models `2^l` microfacets per axis, i.e. `4^l` per cell in 2D.
//!
//! # Sampling of the means (our design; the paper only asks for importance sampling)
//!
//! * Within one marginal, the first `2^l` means are stratified for EVERY `l`: the uniform
//!   numbers behind them are a hash-based Owen-scrambled base-2 van der Corput sequence
//!   (Owen 1995; hashing as in Burley, "Practical Hash-based Owen Scrambling", JCGT 2020, with
//!   our own multipliers), whose first `2^l` points fall one in each interval of width `2^-l`.
//! * Across marginals, the same scrambled sequence is shifted by a stratified Cranley–Patterson
//!   offset `(m + xi_m) / N`, so at every level the union of all marginals' means is stratified
//!   too. The average of the `N` marginals then equals the target to a fraction of a percent
//!   at every level, which is what the method's convergence to Beckmann rests on (the method
//!   picks marginals uniformly at random).
//! * Means are drawn from a normal law of variance `sigma_t^2 - sigma_lobe^2` (the target
//!   deconvolved by the lobe), so that the lobe mixture has exactly the target's variance, and
//!   truncated so that no lobe leaves the stored range (a marginal whose lobes fell outside
//!   would be zero there and could not be normalized). The truncation removes 1e-4 of the mass.
//!
//! # Storage (the "file format" of `glints lut chermain2020`)
//!
//! Row `l * N + m` = marginal `m` at level `l`, `T` = 64 values per row. Value `i` holds the
//! density (1/slope units) at slope `x_i = i * X / (T - 1)`,
//! `X = 4 alpha_dict / sqrt(2)` (four standard deviations of the target, the range the paper's
//! shader reads). The method interpolates linearly between texels and takes 0 beyond `X`; each
//! stored row is normalized so that exactly this reconstruction integrates to 1 over the real
//! line: `2 h (sum_i P_i - P_0/2 - P_{T-1}/2) = 1`, `h = X / (T - 1)`.
//! On the GPU (and in the exported file) the rows are packed for one read per interpolation
//! (see [`Dictionary::to_lut`]): `Rgba32Float`, 2D texture, width 32, height `L * N` = 3072,
//! texel `j` = values `2j .. 2j + 3` of its row (0 past the end). 32 x 3072 x 16 bytes = 1.5 MiB.

use crate::reference::erf;
use crate::registry::{LutData, LutFormat, LutShape};
use crate::rng::SplitMix64;

/// Number of marginal distributions (paper: 192 = 64 x 3 RGB channels in the authors' files).
pub const N_MARGINALS: usize = 192;
/// Number of levels (level l has 2^l lobes per marginal).
pub const N_LEVELS: usize = 16;
/// Texels per marginal.
pub const N_TEXELS: usize = 64;
/// Roughness the dictionary is built for (alpha_dict of the paper).
pub const DICT_ALPHA: f64 = 0.5;
/// Standard deviation of one lobe, in slope units at alpha_dict.
pub const LOBE_SIGMA: f64 = 0.02;
/// Lobes are evaluated within this many standard deviations (exp(-18) = 1.5e-8 beyond).
const LOBE_CUTOFF: f64 = 6.0;

/// Shape of a dictionary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DictConfig {
    pub n_marginals: usize,
    pub n_levels: usize,
    pub n_texels: usize,
    pub alpha: f64,
    pub lobe_sigma: f64,
}

impl Default for DictConfig {
    fn default() -> Self {
        Self { n_marginals: N_MARGINALS, n_levels: N_LEVELS, n_texels: N_TEXELS, alpha: DICT_ALPHA, lobe_sigma: LOBE_SIGMA }
    }
}

impl DictConfig {
    /// Standard deviation of the target 1D slope marginal (Beckmann: alpha / sqrt 2).
    pub fn sigma_target(&self) -> f64 {
        self.alpha / std::f64::consts::SQRT_2
    }
    /// Largest stored slope: four standard deviations of the target.
    pub fn slope_max(&self) -> f64 {
        4.0 * self.sigma_target()
    }
    /// Spacing of the texels in slope units.
    pub fn texel_step(&self) -> f64 {
        self.slope_max() / (self.n_texels - 1) as f64
    }
}

/// A generated dictionary: `values[(l * n_marginals + m) * n_texels + i]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Dictionary {
    pub cfg: DictConfig,
    pub values: Vec<f32>,
}

impl Dictionary {
    pub fn row(&self, level: usize, marginal: usize) -> &[f32] {
        let t = self.cfg.n_texels;
        let r = level * self.cfg.n_marginals + marginal;
        &self.values[r * t..(r + 1) * t]
    }

    /// Integral over the real line of the method's reconstruction (mirrored, linear, 0 beyond).
    pub fn integral(&self, level: usize, marginal: usize) -> f64 {
        row_integral(self.row(level, marginal), self.cfg.texel_step())
    }

    /// The GPU texture: `Rgba32Float`, `T / 2` = 32 texels wide, one row per stored row. Texel
    /// `j` of a row holds its values `2j, 2j + 1, 2j + 2, 2j + 3` (0 past the row's end), so
    /// the two values `i, i + 1` of the shader's linear interpolation are one read: `.xy` of
    /// texel `i / 2` for even `i`, `.yz` for odd `i`.
    pub fn to_lut(&self) -> LutData {
        let t = self.cfg.n_texels;
        let w = t.div_ceil(2);
        let rows = self.cfg.n_levels * self.cfg.n_marginals;
        let mut packed = Vec::with_capacity(rows * w * 4);
        for row in self.values.chunks(t) {
            for j in 0..w {
                packed.extend((0..4).map(|c| row.get(2 * j + c).copied().unwrap_or(0.0)));
            }
        }
        LutData {
            width: w as u32,
            height: rows as u32,
            layers: 1,
            format: LutFormat::Rgba32Float,
            shape: LutShape::D2,
            bytes: bytemuck::cast_slice(&packed).to_vec(),
        }
    }
}

fn row_integral(row: &[f32], h: f64) -> f64 {
    let s: f64 = row.iter().map(|&v| f64::from(v)).sum();
    let ends = 0.5 * (f64::from(row[0]) + f64::from(row[row.len() - 1]));
    2.0 * h * (s - ends)
}

/// The `ResourceDesc::generate` entry: the default dictionary from a seed.
pub fn generate(seed: u64) -> LutData {
    generate_with(&DictConfig::default(), seed).to_lut()
}

// ---- random numbers -------------------------------------------------------------------------

/// The `k`-th point of a nested-uniform (Owen) scrambled base-2 van der Corput sequence, as
/// 32-bit fixed point in [0, 1).
///
/// The van der Corput point is `reverse_bits(k)`; Owen scrambling flips each of its digits
/// depending only on the digits above it. In the un-reversed domain (the index `k` itself) that
/// is a map where every bit depends only on the bits BELOW it, and `x += c`, `x ^= x * even`
/// are such maps (carries and products only move information upward). So we scramble `k` with
/// them and reverse afterwards (Burley, JCGT 2020, §3). Multipliers and addend come from the seed.
#[derive(Clone, Copy, Debug)]
struct OwenScramble {
    add: u32,
    mul: [u32; 4],
}

impl OwenScramble {
    fn new(rng: &mut SplitMix64) -> Self {
        let mut m = || (((rng.next_u64() >> 32) as u32) & !1) | 2; // even, non-zero
        let mul = [m(), m(), m(), m()];
        Self { add: (rng.next_u64() >> 32) as u32, mul }
    }
    fn point(&self, k: u32) -> u32 {
        let mut x = k.wrapping_add(self.add);
        for &c in &self.mul {
            x ^= x.wrapping_mul(c);
        }
        x.reverse_bits()
    }
}

/// Inverse of the standard normal CDF: P. J. Acklam's rational approximation (2003, relative
/// error < 1.15e-9), with its published coefficients (kept as published, hence the allow).
#[allow(clippy::excessive_precision)]
pub fn inv_normal_cdf(p: f64) -> f64 {
    const A: [f64; 6] = [-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02, 1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00];
    const B: [f64; 5] = [-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02, 6.680131188771972e+01, -1.328068155288572e+01];
    const C: [f64; 6] = [-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00, -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00];
    const D: [f64; 4] = [7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00, 3.754408661907416e+00];
    let p = p.clamp(1e-300, 1.0 - 1e-16);
    let lo = 0.02425;
    if p < lo {
        let q = (-2.0 * p.ln()).sqrt();
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5]) / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    } else if p <= 1.0 - lo {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        -inv_normal_cdf(1.0 - p)
    }
}

fn normal_cdf(z: f64) -> f64 {
    0.5 * (1.0 + erf(z / std::f64::consts::SQRT_2))
}

// ---- generation -----------------------------------------------------------------------------

/// The lobe means of every marginal: `means[m][k]`, `k < 2^(n_levels - 1)`; level `l` uses the
/// first `2^l`. Deterministic from `seed`.
pub fn marginal_means(cfg: &DictConfig, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = SplitMix64::new(seed);
    let scramble = OwenScramble::new(&mut rng);
    let n_means = 1usize << (cfg.n_levels - 1);
    // Means ~ N(0, sigma_mu), sigma_mu^2 = sigma_t^2 - sigma_lobe^2 (deconvolved target), truncated
    // at `z_max` standard deviations so that every lobe centre stays 4 lobe widths inside the range.
    let sigma_t = cfg.sigma_target();
    let sigma_mu = (sigma_t * sigma_t - cfg.lobe_sigma * cfg.lobe_sigma).max(1e-12).sqrt();
    let z_max = (cfg.slope_max() - 4.0 * cfg.lobe_sigma) / sigma_mu;
    let (c_lo, c_hi) = (normal_cdf(-z_max), normal_cdf(z_max));
    // The scrambled van der Corput points, shared by all marginals.
    let base: Vec<f64> = (0..n_means as u32).map(|k| (f64::from(scramble.point(k)) + 0.5) / 4_294_967_296.0).collect();
    (0..cfg.n_marginals)
        .map(|m| {
            let shift = (m as f64 + rng.next_f64()) / cfg.n_marginals as f64;
            base.iter()
                .map(|&b| {
                    let u = (b + shift).fract();
                    sigma_mu * inv_normal_cdf(c_lo + u * (c_hi - c_lo))
                })
                .collect()
        })
        .collect()
}

/// Builds a dictionary (see the module docs).
pub fn generate_with(cfg: &DictConfig, seed: u64) -> Dictionary {
    assert!(cfg.n_levels >= 1 && cfg.n_levels <= 24 && cfg.n_texels >= 2 && cfg.n_marginals >= 1);
    let means = marginal_means(cfg, seed);
    let (t, h, s) = (cfg.n_texels, cfg.texel_step(), cfg.lobe_sigma);
    let inv2s2 = 1.0 / (2.0 * s * s);
    let reach = (LOBE_CUTOFF * s / h).ceil() as i64;
    let mut values = vec![0f32; cfg.n_levels * cfg.n_marginals * t];
    for (m, mu) in means.iter().enumerate() {
        let mut acc = vec![0f64; t];
        let mut added = 0usize;
        for l in 0..cfg.n_levels {
            // Add the lobes 2^(l-1) .. 2^l - 1 (level 0: lobe 0): the nesting of the levels.
            let upto = 1usize << l;
            for &c in &mu[added..upto] {
                for centre in [c, -c] {
                    let i0 = (centre / h).round() as i64;
                    for i in (i0 - reach).max(0)..=(i0 + reach).min(t as i64 - 1) {
                        let d = i as f64 * h - centre;
                        acc[i as usize] += (-d * d * inv2s2).exp();
                    }
                }
            }
            added = upto;
            // Normalize the reconstruction the method reads (mirrored, linear, 0 beyond X).
            let sum: f64 = acc.iter().sum::<f64>() - 0.5 * (acc[0] + acc[t - 1]);
            let norm = 1.0 / (2.0 * h * sum);
            let row = &mut values[(l * cfg.n_marginals + m) * t..][..t];
            for (v, a) in row.iter_mut().zip(&acc) {
                *v = (a * norm) as f32;
            }
        }
    }
    Dictionary { cfg: *cfg, values }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dict(seed: u64) -> Dictionary {
        generate_with(&DictConfig::default(), seed)
    }

    #[test]
    fn every_marginal_integrates_to_one_at_every_level() {
        let d = dict(1);
        let mut worst = 0f64;
        for l in 0..N_LEVELS {
            for m in 0..N_MARGINALS {
                let row = d.row(l, m);
                assert!(row.iter().all(|v| v.is_finite() && *v >= 0.0), "level {l} marginal {m}: negative or non-finite texel");
                worst = worst.max((d.integral(l, m) - 1.0).abs());
            }
        }
        // f32 storage of 64 values: relative rounding 6e-8 each.
        assert!(worst < 1e-5, "worst |integral - 1| = {worst}");
    }

    #[test]
    fn levels_are_nested() {
        // Level l+1 = (level l + 2^l new lobes) / 2: with normalizations within 1e-4 of the
        // mixture weights, 2 P_{l+1} - P_l is the density of the new lobes, never negative.
        // Independently drawn levels would fail this at the sparse low levels.
        let d = dict(7);
        let peak = |l: usize, m: usize| d.row(l, m).iter().cloned().fold(0f32, f32::max);
        for m in 0..N_MARGINALS {
            for l in 0..N_LEVELS - 1 {
                let (a, b) = (d.row(l, m), d.row(l + 1, m));
                let tol = 2e-3 * peak(l, m);
                for i in 0..N_TEXELS {
                    assert!(2.0 * b[i] - a[i] >= -tol, "marginal {m}: level {} drops below level {l} at texel {i}: {} vs {}", l + 1, b[i], a[i]);
                }
            }
        }
        // And the stored rows are the mixtures of the first 2^l means (independent evaluation:
        // every lobe, no cutoff).
        let cfg = DictConfig::default();
        let means = marginal_means(&cfg, 7);
        for (m, l) in [(0usize, 0usize), (5, 3), (77, 6), (191, 9)] {
            let h = cfg.texel_step();
            let raw: Vec<f64> = (0..N_TEXELS)
                .map(|i| {
                    let x = i as f64 * h;
                    means[m][..1 << l].iter().map(|&c| (-(x - c).powi(2) / (2.0 * LOBE_SIGMA * LOBE_SIGMA)).exp() + (-(x + c).powi(2) / (2.0 * LOBE_SIGMA * LOBE_SIGMA)).exp()).sum()
                })
                .collect();
            let z = 2.0 * h * (raw.iter().sum::<f64>() - 0.5 * (raw[0] + raw[N_TEXELS - 1]));
            for (i, r) in raw.iter().enumerate() {
                let want = r / z;
                let got = f64::from(d.row(l, m)[i]);
                assert!((got - want).abs() <= 1e-5 * (1.0 + want), "marginal {m} level {l} texel {i}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn bit_identical_for_a_seed_different_for_another() {
        let a = generate(42);
        let b = generate(42);
        assert_eq!(a.bytes, b.bytes);
        let c = generate(43);
        assert_ne!(a.bytes, c.bytes);
        // Not just a few bytes: most rows differ (a packed row: 32 texels of 16 bytes).
        let t = a.width as usize * 16;
        let differ = a.bytes.chunks(t).zip(c.bytes.chunks(t)).filter(|(x, y)| x != y).count();
        assert!(differ > N_LEVELS * N_MARGINALS * 9 / 10, "only {differ} rows differ");
        assert!(a.bytes.len() <= 4 << 20);
        assert_eq!((a.width, a.height), (32, 3072));
    }

    #[test]
    fn packed_texture_gives_both_interpolation_texels_in_one_read() {
        // The shader reads texel i / 2 of row r and takes .xy (even i) or .yz (odd i) as the
        // stored values i and i + 1, for every i in 0..T-1 (texel coordinate f in [0, 63)).
        let d = dict(5);
        let lut = d.to_lut();
        assert_eq!(lut.format, LutFormat::Rgba32Float);
        let texels: Vec<f32> = lut.bytes.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
        let w = lut.width as usize;
        assert_eq!(texels.len(), w * 4 * lut.height as usize);
        for l in 0..N_LEVELS {
            for m in 0..N_MARGINALS {
                let row = d.row(l, m);
                let r = l * N_MARGINALS + m;
                for i in 0..N_TEXELS - 1 {
                    let t = &texels[(r * w + i / 2) * 4..][..4];
                    let (v0, v1) = if i % 2 == 0 { (t[0], t[1]) } else { (t[1], t[2]) };
                    assert_eq!((v0.to_bits(), v1.to_bits()), (row[i].to_bits(), row[i + 1].to_bits()), "level {l} marginal {m} texel {i}");
                }
            }
        }
    }

    #[test]
    fn average_of_the_marginals_is_the_target() {
        // The method picks marginals uniformly: its expectation is the dictionary's average,
        // which must be the Beckmann marginal N(0, alpha/sqrt 2) at every level. Error relative
        // to the target's peak; at the lowest levels the 192 x 2^l lobes cannot resolve the
        // tails beyond about 2.8 sigma (stratified), hence the looser bound there.
        let d = dict(3);
        let cfg = d.cfg;
        let st = cfg.sigma_target();
        let peak = 1.0 / (st * (2.0 * std::f64::consts::PI).sqrt());
        for l in 0..N_LEVELS {
            let mut worst = 0f64;
            for i in 0..N_TEXELS {
                let x = i as f64 * cfg.texel_step();
                let avg: f64 = (0..N_MARGINALS).map(|m| f64::from(d.row(l, m)[i])).sum::<f64>() / N_MARGINALS as f64;
                let target = peak * (-x * x / (2.0 * st * st)).exp();
                worst = worst.max((avg - target).abs() / peak);
            }
            eprintln!("level {l}: max |average - target| / peak = {worst:.5}");
            let tol = match l { 0 => 0.1, 1 | 2 => 0.04, 3..=5 => 0.02, _ => 0.01 };
            assert!(worst < tol, "level {l}: average deviates from the target by {worst} of its peak (tolerance {tol})");
        }
    }

    #[test]
    fn inverse_normal_cdf_inverts_the_cdf() {
        for p in [1e-6, 0.01, 0.2, 0.5, 0.7, 0.99, 1.0 - 1e-6] {
            let z = inv_normal_cdf(p);
            // The reference erf has an absolute error below 1e-9.
            assert!((normal_cdf(z) - p).abs() < 3e-9, "p {p}: z {z}");
        }
    }
}
