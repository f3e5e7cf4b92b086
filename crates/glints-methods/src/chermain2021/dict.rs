//! The MIP-mapped dictionary of `chermain2021` (Chermain et al. 2021, §4 "GGAA": the slope
//! distributions filtered by the pixel's footprint in slope space through the MIP map of each
//! 1D marginal).
//!
//! # What it holds
//!
//! Level 0 is `chermain2020`'s dictionary, unchanged (the same generator, seed and rows:
//! [`crate::chermain2020::dict`]): 192 marginals x 16 levels, 64 values at slopes
//! `i * h`, `h = X / 63`, `X = 4 alpha_dict / sqrt 2`, the shader's reconstruction mirrored,
//! linear between values and 0 from value 63 on.
//!
//! MIP level `k` = 1 .. 6 of a row is that reconstruction `p` filtered by a box of width
//! `h_k = 2^k h`, sampled every `h_k` from slope 0:
//!
//! ```text
//! v_k[i] = 1/h_k * integral of p over [i h_k - h_k/2, i h_k + h_k/2],   i = 0 .. N_k
//! ```
//!
//! The box's edges fall on multiples of `h` (k >= 1), where `p` is linear in between, so each
//! value is an exact sum of trapezoids of the level-0 values (no quadrature error). The filtered
//! marginal reaches `X + h_k / 2`: level `k` has `N_k = ceil(63 / 2^k + 1/2)` values before its
//! first zero (`MIP_COUNTS`). The shader reads level `k` at `f / 2^k` (f: level-0 texel
//! coordinate), linear between values, 0 from `N_k` on, and blends two levels linearly by the
//! fractional LOD (trilinear filtering by hand, with `textureLoad`: no sampler to bind). Each
//! level's row is rescaled so that exactly this reconstruction integrates to 1 (the box keeps the
//! mass; the rescale removes the linear interpolation's error, below 0.3 % before it).
//!
//! # Storage (`glints lut chermain2021`)
//!
//! `Rgba32Float`, 2D, one row per (level, marginal) as in chermain2020 (`l * 192 + m`, 3072
//! rows), 68 texels wide: MIP level `k` occupies texels `MIP_OFFSETS[k] ..` and texel `j` of it
//! holds its values `2j .. 2j + 3` (0 past the end), so one linear interpolation is one read
//! (`.xy` or `.yz`), as in chermain2020. Level 0 = texels 0..32 (exactly chermain2020's packed
//! row), level 1 = 32..48, 2 = 48..57, 3 = 57..62, 4 = 62..65, 5 = 65..67, 6 = 67.
//! 68 x 3072 x 16 B = 3.19 MiB (chermain2020's: 1.5 MiB).

use crate::chermain2020::dict::{self as d20, DictConfig, Dictionary};
use crate::registry::{LutData, LutFormat, LutShape};

/// MIP levels stored (0 = unfiltered .. 6 = a box of 64 texels, wider than the marginal's range).
pub const MIP_LEVELS: usize = 7;
/// Values of MIP level k before its first zero, N_k (the shader's range test; chermain2021.wgsl
/// `ch21_mip`). Level 0: chermain2020's 63 (values 0..62 and the interpolation to value 63).
pub const MIP_COUNTS: [usize; MIP_LEVELS] = [63, 32, 17, 9, 5, 3, 2];
/// First texel of each MIP level in a row (chermain2021.wgsl `ch21_mip`).
pub const MIP_OFFSETS: [usize; MIP_LEVELS] = [0, 32, 48, 57, 62, 65, 67];
/// Texels per row.
pub const WIDTH: usize = 68;

/// Texels MIP level k needs: one per pair of values, for interpolation starts 0 .. N_k - 1.
fn mip_texels(k: usize) -> usize {
    ((MIP_COUNTS[k] - 1) >> 1) + 1
}

/// The level-0 reconstruction's mean over the unit interval [j, j + 1] (texel units, mirrored:
/// j < 0 is the interval [-j - 1, -j]); 0 from texel 63 on, as in the shader.
fn segment(row: &[f32], j: i64) -> f64 {
    let j = if j < 0 { -j - 1 } else { j } as usize;
    if j + 1 >= row.len() {
        return 0.0;
    }
    0.5 * (f64::from(row[j]) + f64::from(row[j + 1]))
}

/// MIP level k >= 1 of one level-0 row: `N_k + 1` values (the last one 0), normalized so that
/// the shader's reconstruction integrates to 1 over slopes (`h`: level-0 texel step in slope units).
pub fn filtered_row(row: &[f32], k: usize, h: f64) -> Vec<f32> {
    assert!((1..MIP_LEVELS).contains(&k));
    let s = 1i64 << k;
    let half = s / 2;
    let n = MIP_COUNTS[k];
    let mut v: Vec<f64> = (0..=n as i64).map(|i| (i * s - half..i * s + half).map(|j| segment(row, j)).sum::<f64>() / s as f64).collect();
    // The box reaches past value N_k - 1 by less than one step: value N_k is 0 by construction.
    debug_assert!(v[n] == 0.0);
    v[n] = 0.0;
    let integral = reconstruction_integral(&v, s as f64) * h;
    if integral > 0.0 {
        for x in &mut v {
            *x /= integral;
        }
    }
    v.into_iter().map(|x| x as f32).collect()
}

/// Integral over the real line of the mirrored linear interpolation of `v` (values `step`
/// level-0 texels apart), 0 after the last value, in level-0 texel units.
fn reconstruction_integral(v: &[f64], step: f64) -> f64 {
    let s: f64 = v.iter().sum();
    2.0 * step * (s - 0.5 * v[0] - 0.5 * v[v.len() - 1])
}

/// The dictionary with its MIP levels, as stored.
pub struct MipDictionary {
    pub base: Dictionary,
    /// `mips[k - 1][row]`: MIP level k (1..=6) of stored row `row` (`l * 192 + m`).
    pub mips: Vec<Vec<Vec<f32>>>,
}

impl MipDictionary {
    pub fn new(base: Dictionary) -> Self {
        let t = base.cfg.n_texels;
        assert_eq!(t, 64, "the MIP layout is for 64 values a row");
        let h = base.cfg.texel_step();
        let mips = (1..MIP_LEVELS).map(|k| base.values.chunks(t).map(|r| filtered_row(r, k, h)).collect()).collect();
        Self { base, mips }
    }

    /// Values of MIP level k of row `row` (level 0: the 64 stored values).
    pub fn level(&self, k: usize, row: usize) -> &[f32] {
        if k == 0 {
            let t = self.base.cfg.n_texels;
            &self.base.values[row * t..(row + 1) * t]
        } else {
            &self.mips[k - 1][row]
        }
    }

    /// The shader's reading of MIP level k of row `row` at level-0 texel coordinate `f >= 0`
    /// (the CPU twin of chermain2021.wgsl `ch21_mip_read`).
    pub fn read(&self, k: usize, row: usize, f: f64) -> f64 {
        let g = f / (1u64 << k) as f64;
        if !(g < MIP_COUNTS[k] as f64) {
            return 0.0;
        }
        let v = self.level(k, row);
        let i = g.floor() as usize;
        let w = g - i as f64;
        let at = |j: usize| v.get(j).map_or(0.0, |&x| f64::from(x));
        at(i) * (1.0 - w) + at(i + 1) * w
    }

    /// The GPU texture (layout in the module doc).
    pub fn to_lut(&self) -> LutData {
        let rows = self.base.cfg.n_levels * self.base.cfg.n_marginals;
        let mut packed = vec![0f32; rows * WIDTH * 4];
        for row in 0..rows {
            for k in 0..MIP_LEVELS {
                let v = self.level(k, row);
                for j in 0..mip_texels(k) {
                    let texel = row * WIDTH + MIP_OFFSETS[k] + j;
                    for c in 0..4 {
                        packed[4 * texel + c] = v.get(2 * j + c).copied().unwrap_or(0.0);
                    }
                }
            }
        }
        LutData { width: WIDTH as u32, height: rows as u32, layers: 1, format: LutFormat::Rgba32Float, shape: LutShape::D2, bytes: bytemuck::cast_slice(&packed).to_vec() }
    }
}

/// The `ResourceDesc::generate` entry: chermain2020's dictionary for `seed`, MIP-mapped.
pub fn generate(seed: u64) -> LutData {
    MipDictionary::new(d20::generate_with(&DictConfig::default(), seed)).to_lut()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dict(seed: u64) -> MipDictionary {
        MipDictionary::new(d20::generate_with(&DictConfig::default(), seed))
    }

    #[test]
    fn layout_constants_agree() {
        for k in 1..MIP_LEVELS {
            assert_eq!(MIP_OFFSETS[k], MIP_OFFSETS[k - 1] + mip_texels(k - 1), "offset of level {k}");
            // N_k = ceil(63 / 2^k + 1/2): the box around value N_k starts at or after texel 63.
            assert_eq!(MIP_COUNTS[k], (63.0 / (1u64 << k) as f64 + 0.5).ceil() as usize, "count of level {k}");
        }
        assert_eq!(MIP_OFFSETS[MIP_LEVELS - 1] + mip_texels(MIP_LEVELS - 1), WIDTH);
        let lut = generate(2020);
        assert_eq!((lut.width, lut.height), (68, 3072));
        assert!(lut.bytes.len() <= 4 << 20, "{} bytes: over the 4 MiB budget", lut.bytes.len());
    }

    #[test]
    fn level_zero_is_chermain2020s_dictionary_bit_for_bit() {
        // With no filtering chermain2021 reads exactly chermain2020's texels.
        let a = generate(2020);
        let b = d20::generate(2020);
        let (wa, wb) = (a.width as usize * 16, b.width as usize * 16);
        for r in 0..b.height as usize {
            assert_eq!(&a.bytes[r * wa..r * wa + wb], &b.bytes[r * wb..(r + 1) * wb], "row {r}");
        }
    }

    #[test]
    fn every_mip_level_integrates_to_one_and_is_the_box_filtered_marginal() {
        let d = dict(3);
        let rows = 16 * 192;
        let mut worst = 0f64;
        for row in (0..rows).step_by(7) {
            let base = d.level(0, row);
            for k in 1..MIP_LEVELS {
                let v = d.level(k, row);
                assert!(v.iter().all(|x| x.is_finite() && *x >= 0.0), "row {row} level {k}");
                // Integral of the shader's reconstruction, by fine quadrature of `read`.
                let n = 20_000;
                let top = 130.0;
                let h = top / n as f64;
                let integral = 2.0 * h * (0..n).map(|i| d.read(k, row, (i as f64 + 0.5) * h)).sum::<f64>() * d.base.cfg.texel_step();
                worst = worst.max((integral - 1.0).abs());
                // Independent check of one value: the box mean of the level-0 reconstruction
                // by quadrature (not by the trapezoid sums of `filtered_row`).
                let s = (1u64 << k) as f64;
                let i = 1.0;
                let m = 4000;
                let lo = i * s - s / 2.0;
                let mean = (0..m).map(|j| d.read(0, row, (lo + (j as f64 + 0.5) * s / m as f64).abs())).sum::<f64>() / m as f64;
                let full: f64 = {
                    let s_unnorm: Vec<f64> = (0..=MIP_COUNTS[k] as i64).map(|ii| ((ii * s as i64 - s as i64 / 2)..(ii * s as i64 + s as i64 / 2)).map(|j| segment(base, j)).sum::<f64>() / s).collect();
                    reconstruction_integral(&s_unnorm, s) * d.base.cfg.texel_step()
                };
                let stored = f64::from(v[1]) * full;
                assert!((stored - mean).abs() <= 1e-4 * mean.max(1e-3), "row {row} level {k}: value 1 is {stored}, box mean {mean}");
            }
        }
        assert!(worst < 2e-4, "worst |integral - 1| = {worst}");
    }

    #[test]
    fn deterministic_for_a_seed() {
        assert_eq!(generate(5).bytes, generate(5).bytes);
        assert_ne!(generate(5).bytes, generate(6).bytes);
    }
}
