//! The pre-filtered facet-count table of `wang2020` (README.md "Table").
//!
//! Discrete stochastic microfacets (Jakob et al. 2014) are a finite set of facet normals per
//! surface patch; the BRDF counts the facets of the pixel footprint whose normals fall in a
//! small region around the half vector. Wang, Deng & Holzschuch 2020 make that query a lookup
//! in precomputed, pre-filtered counts. Ours: for `PATTERNS` facet sets ("patterns") and for
//! each level `j` of a footprint hierarchy (a set of `4^j` facets: the facets of a surface
//! cell of LOD `j`), the number of facets in each bin of a `BINS` x `BINS` grid over the
//! normalized slope `r = slope / alpha` (the Beckmann NDF of alpha = 1 in slope space is the
//! normal distribution of std 1/sqrt 2 per axis), plus, per level, the radial profile that
//! makes the shader's estimate exact in expectation.
//!
//! # Facets
//!
//! Facet radii |r| come from the Beckmann radial CDF F(rho) = 1 - exp(-rho^2), truncated at
//! `RHO_MAX` (mass 1 - F(RHO_MAX) = 2.2e-4 of the NDF is dropped): u = F(rho) uniform in
//! [0, F(RHO_MAX)). For each level the `PATTERNS * 4^j` values of u are jointly stratified
//! (one per stratum of equal width, jittered, strata dealt to the patterns by a random
//! permutation), so that the union over the patterns follows the radial distribution closely
//! even at 1 facet per pattern; azimuths are uniform. Each level's facets are drawn
//! independently of the others' (no nesting: see the README's deviations).
//!
//! # Radial profile
//!
//! The shader turns each cell's pattern by a random angle and divides the tent-interpolated
//! count at the rotated r by `A_j(|r|)`, the count averaged over all patterns and all angles at
//! that radius. Over the cells' random pattern and angle that quotient has expectation exactly
//! 1 wherever `A_j > 0`, whatever the patterns hold; where `A_j` falls below the smooth
//! expectation (radii no pattern's few facets reach) the shader divides by that expectation and
//! adds the missing share as a smooth floor (wang2020.wgsl `wang2020_ratio`), also of
//! expectation 1. So the footprint average is the smooth Beckmann lobe (`A_j` is sampled at
//! `PROFILE` radii, linear in between: the only approximation, checked by
//! `profile_is_the_angular_mean`).
//!
//! # Storage (`glints lut wang2020`)
//!
//! `R32Float`, 2D array, `BINS` x `ROWS` texels, `PATTERNS` layers. Rows `j * BINS + y`
//! (j = 0 .. LEVELS - 1) hold level j's counts (x = column, bin centres at
//! r = -R_EXTENT + (i + 0.5) * BIN_WIDTH); rows `LEVELS * BINS + 2 j` and `+ 1` hold `A_j` at
//! radii `m * RHO_MAX / (PROFILE - 1)`, m = 0 .. 127 (row = m / 64, column m % 64), the same in
//! every layer. 64 x 594 x 16 x 4 B = 2.32 MiB.

use crate::registry::{LutData, LutFormat, LutShape};
use crate::rng::SplitMix64;

/// Facet sets per level (texture layers; a cell picks one by its hash).
pub const PATTERNS: usize = 16;
/// Levels of the footprint hierarchy: level j has 4^j facets (1 .. 65536).
pub const LEVELS: usize = 9;
/// Bins per axis of the slope grid.
pub const BINS: usize = 64;
/// The grid covers r in [-R_EXTENT, R_EXTENT]^2 (r = slope / alpha).
pub const R_EXTENT: f64 = 3.0;
/// Bin width in r.
pub const BIN_WIDTH: f64 = 2.0 * R_EXTENT / BINS as f64;
/// Largest facet radius |r|: one bin inside the grid, so the tent filter never reads past it.
pub const RHO_MAX: f64 = 2.9;
/// Samples of each level's radial profile.
pub const PROFILE: usize = 128;
/// Texture rows: the levels' count grids, then two profile rows per level.
pub const ROWS: usize = LEVELS * BINS + 2 * LEVELS;
/// Angles of the numerical angular mean of the profile.
const ANGLES: usize = 1024;

/// Level j's facets of every pattern, (rx, ry) each, by pattern.
pub fn facets(seed: u64, j: usize) -> Vec<Vec<[f64; 2]>> {
    let n = 1usize << (2 * j);
    let total = n * PATTERNS;
    let mut rng = SplitMix64::new(seed ^ (0x5741_4E47_3230_3230u64.wrapping_mul(j as u64 + 1)));
    // A random permutation of the strata (Fisher–Yates).
    let mut strata: Vec<usize> = (0..total).collect();
    for i in (1..total).rev() {
        let k = (rng.next_u64() % (i as u64 + 1)) as usize;
        strata.swap(i, k);
    }
    let u_max = 1.0 - (-RHO_MAX * RHO_MAX).exp();
    let mut out = vec![Vec::with_capacity(n); PATTERNS];
    for (i, &s) in strata.iter().enumerate() {
        let u = (s as f64 + rng.next_f64()) / total as f64 * u_max;
        let rho = (-(1.0 - u).ln()).sqrt().min(RHO_MAX);
        let phi = std::f64::consts::TAU * rng.next_f64();
        out[i % PATTERNS].push([rho * phi.cos(), rho * phi.sin()]);
    }
    out
}

/// Counts per bin, row-major (y * BINS + x).
pub fn histogram(f: &[[f64; 2]]) -> Vec<f64> {
    let mut h = vec![0.0; BINS * BINS];
    for r in f {
        let x = ((r[0] + R_EXTENT) / BIN_WIDTH).floor() as usize;
        let y = ((r[1] + R_EXTENT) / BIN_WIDTH).floor() as usize;
        h[y.min(BINS - 1) * BINS + x.min(BINS - 1)] += 1.0;
    }
    h
}

/// The shader's tent (bilinear) interpolation of a count grid at r; 0 outside.
pub fn tent(h: &[f64], r: [f64; 2]) -> f64 {
    let x = (r[0] + R_EXTENT) / BIN_WIDTH - 0.5;
    let y = (r[1] + R_EXTENT) / BIN_WIDTH - 0.5;
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let mut v = 0.0;
    for (dy, wy) in [(0, 1.0 - fy), (1, fy)] {
        for (dx, wx) in [(0, 1.0 - fx), (1, fx)] {
            let (ix, iy) = (x0 as i64 + dx, y0 as i64 + dy);
            if (0..BINS as i64).contains(&ix) && (0..BINS as i64).contains(&iy) {
                v += wx * wy * h[iy as usize * BINS + ix as usize];
            }
        }
    }
    v
}

/// Radius of profile sample m.
pub fn profile_radius(m: usize) -> f64 {
    m as f64 * RHO_MAX / (PROFILE - 1) as f64
}

/// A_j: the tent count averaged over the patterns and over angles, at each profile radius.
pub fn profile(hists: &[Vec<f64>]) -> Vec<f64> {
    (0..PROFILE)
        .map(|m| {
            let rho = profile_radius(m);
            let mut s = 0.0;
            for h in hists {
                for a in 0..ANGLES {
                    let phi = std::f64::consts::TAU * (a as f64 + 0.5) / ANGLES as f64;
                    s += tent(h, [rho * phi.cos(), rho * phi.sin()]);
                }
            }
            s / (ANGLES * hists.len()) as f64
        })
        .collect()
}

/// The table, deterministic in `seed` (`glints lut wang2020 --seed N`).
pub fn generate(seed: u64) -> LutData {
    let mut texels = vec![0f32; BINS * ROWS * PATTERNS];
    for j in 0..LEVELS {
        let hists: Vec<Vec<f64>> = facets(seed, j).iter().map(|f| histogram(f)).collect();
        let prof = profile(&hists);
        for (k, h) in hists.iter().enumerate() {
            let layer = &mut texels[k * BINS * ROWS..(k + 1) * BINS * ROWS];
            for (i, &c) in h.iter().enumerate() {
                layer[j * BINS * BINS + i] = c as f32;
            }
            for (m, &a) in prof.iter().enumerate() {
                layer[(LEVELS * BINS + 2 * j) * BINS + m] = a as f32;
            }
        }
    }
    LutData { width: BINS as u32, height: ROWS as u32, layers: PATTERNS as u32, format: LutFormat::R32Float, shape: LutShape::D2Array, bytes: bytemuck::cast_slice(&texels).to_vec() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn size_and_determinism() {
        let a = generate(2020);
        assert_eq!(a.bytes.len(), BINS * ROWS * PATTERNS * 4);
        assert!(a.bytes.len() <= 4 << 20, "{} bytes: over the 4 MiB budget", a.bytes.len());
        assert_eq!(a, generate(2020));
        assert_ne!(a.bytes, generate(7).bytes);
    }

    #[test]
    fn every_level_holds_4_to_the_j_facets_per_pattern() {
        let t = generate(2020);
        let v: &[f32] = bytemuck::cast_slice(&t.bytes);
        for k in 0..PATTERNS {
            for j in 0..LEVELS {
                let s: f64 = v[k * BINS * ROWS + j * BINS * BINS..][..BINS * BINS].iter().map(|&c| f64::from(c)).sum();
                assert_eq!(s, (1u64 << (2 * j)) as f64, "pattern {k} level {j}");
            }
        }
    }

    #[test]
    fn facets_follow_beckmann_radially() {
        // The union over the patterns at level 5 (16 x 1024 facets): the share with |r| < rho is
        // F(rho) / F(RHO_MAX) (stratified: within 1/total of it).
        let f: Vec<[f64; 2]> = facets(2020, 5).into_iter().flatten().collect();
        let u_max = 1.0 - (-RHO_MAX * RHO_MAX).exp();
        for rho in [0.3f64, 0.7, 1.0, 1.5, 2.2] {
            let share = f.iter().filter(|r| (r[0] * r[0] + r[1] * r[1]).sqrt() < rho).count() as f64 / f.len() as f64;
            let want = (1.0 - (-rho * rho).exp()) / u_max;
            assert!((share - want).abs() < 2.0 / f.len() as f64, "rho {rho}: {share} vs {want}");
        }
    }

    #[test]
    fn profile_is_the_angular_mean_and_the_smooth_density_for_many_facets() {
        // The profile's linear interpolation at a radius between samples against the angular
        // mean there (the shader's only approximation), and at level 8 against the expected
        // count of a bin, 4^8 * p(r) * BIN_WIDTH^2 (p: the Beckmann slope density of alpha 1).
        for j in [2usize, 8] {
            let hists: Vec<Vec<f64>> = facets(2020, j).iter().map(|f| histogram(f)).collect();
            let prof = profile(&hists);
            let n = (1u64 << (2 * j)) as f64;
            for &rho in &[0.05f64, 0.4, 0.83, 1.31, 2.0] {
                let x = rho / RHO_MAX * (PROFILE - 1) as f64;
                let m = x.floor() as usize;
                let lin = prof[m] + (x - m as f64) * (prof[m + 1] - prof[m]);
                let exact: f64 = hists.iter().map(|h| (0..ANGLES).map(|a| {
                    let phi = std::f64::consts::TAU * (a as f64 + 0.5) / ANGLES as f64;
                    tent(h, [rho * phi.cos(), rho * phi.sin()])
                }).sum::<f64>()).sum::<f64>() / (ANGLES * PATTERNS) as f64;
                assert!((lin / exact - 1.0).abs() < 0.03, "level {j} rho {rho}: interpolated {lin} vs mean {exact}");
                if j == 8 && rho < 1.5 {
                    let smooth = n * (-rho * rho).exp() / std::f64::consts::PI * BIN_WIDTH * BIN_WIDTH;
                    assert!((exact / smooth - 1.0).abs() < 0.05, "rho {rho}: profile {exact} vs smooth {smooth}");
                }
            }
        }
    }
}
