//! The `deliot2023` noise texture: precomputed random numbers of the slope cells
//! (Deliot & Belcour 2023, implementation: the binomial draw of a surface cell at a slope
//! cell needs one uniform number, for the "at least one reflecting microfacet" gate, and one
//! standard Gaussian number, for the count of the others; reading them from a texture is much
//! cheaper than hashing and inverting a CDF per light).
//!
//! Layout (what `deliot2023.wgsl` reads with `textureLoad`):
//! * `SIZE` x `SIZE` texels, `LutFormat::Rgba32Uint`, `LutShape::D2`, row-major (y, then x).
//! * The torus of `SIZE`² slope cells has one pair (uniform u in [0, 1), Gaussian g ~ N(0, 1))
//!   per cell. Texel (x, y) holds the pairs of the four cells (x + dx, y + dy) mod `SIZE`,
//!   dx, dy in {0, 1}, so one fetch gives the four corners of a bilinear interpolation and
//!   neighbouring texels agree on the cells they share (the interpolated value is continuous).
//! * Component `c = 2 dx + dy` (00, 01, 10, 11) is one u32: bits 0..16 = f16(u),
//!   bits 16..32 = f16(g), i.e. WGSL `unpack2x16float(word)` returns `vec2f(u, g)`.
//!
//! Random numbers come from SplitMix64 (Steele, Lea, Flood, "Fast splittable pseudorandom
//! number generators", OOPSLA 2014) over a stream seeded with the seed; written here because
//! glints-methods takes no RNG dependency and the stream must never change between versions
//! (the data is reproducible from `--seed` alone). Gaussians use Box–Muller (1958).

use crate::registry::{LutData, LutFormat, LutShape, ResourceDesc};
use half::f16;

/// Width and height of the texture in texels (and of the slope-cell torus).
pub const SIZE: u32 = 512;
/// Seed of the texture the renderer builds itself.
pub const DEFAULT_SEED: u64 = 2023;

/// The resource description registered in `deliot2023::INFO`.
pub const RESOURCE: ResourceDesc = ResourceDesc {
    name: "deliot2023_noise",
    format: LutFormat::Rgba32Uint,
    shape: LutShape::D2,
    generate,
    default_seed: DEFAULT_SEED,
};

pub use crate::rng::SplitMix64;

/// Largest f16 below 1 (1 - 2^-11): a uniform that rounds up to 1.0 is stored as this, so the
/// stored uniforms stay in [0, 1) as the gate `u < P` needs.
const F16_BELOW_ONE: u16 = 0x3BFF;

/// f16 bits of a uniform number, kept below 1.
fn uniform_bits(u: f64) -> u16 {
    let b = f16::from_f64(u).to_bits();
    if f16::from_bits(b).to_f64() >= 1.0 { F16_BELOW_ONE } else { b }
}

/// The per-slope-cell pairs (f16 bits of the uniform, f16 bits of the Gaussian), row-major.
pub fn cells(seed: u64) -> Vec<(u16, u16)> {
    // Mix the seed once so seeds 0, 1, 2, ... start far apart on the SplitMix64 sequence.
    let mut rng = SplitMix64::new(SplitMix64::new(seed).next_u64());
    (0..SIZE * SIZE)
        .map(|_| {
            let u = uniform_bits(rng.next_f64());
            // |g| of Box-Muller is at most sqrt(-2 ln 2^-53) = 8.57, well inside f16's range.
            let g = f16::from_f64(rng.next_gaussian()).to_bits();
            (u, g)
        })
        .collect()
}

/// The texture: see the module documentation for the layout.
pub fn generate(seed: u64) -> LutData {
    let c = cells(seed);
    let at = |x: u32, y: u32| c[((y % SIZE) * SIZE + (x % SIZE)) as usize];
    let mut bytes = Vec::with_capacity((SIZE * SIZE * 16) as usize);
    for y in 0..SIZE {
        for x in 0..SIZE {
            for (dx, dy) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                let (u, g) = at(x + dx, y + dy);
                let word = u32::from(u) | (u32::from(g) << 16);
                bytes.extend_from_slice(&word.to_le_bytes());
            }
        }
    }
    LutData { width: SIZE, height: SIZE, layers: 1, format: LutFormat::Rgba32Uint, shape: LutShape::D2, bytes }
}

/// Decodes texel (x, y) into its four (uniform, Gaussian) pairs, components 00, 01, 10, 11.
pub fn texel(d: &LutData, x: u32, y: u32) -> [(f32, f32); 4] {
    let base = ((y * d.width + x) * 16) as usize;
    let mut out = [(0.0, 0.0); 4];
    for (c, o) in out.iter_mut().enumerate() {
        let w = u32::from_le_bytes(d.bytes[base + 4 * c..base + 4 * c + 4].try_into().unwrap());
        *o = (f16::from_bits(w as u16).to_f32(), f16::from_bits((w >> 16) as u16).to_f32());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stats(v: impl Iterator<Item = f64>) -> (f64, f64, f64, f64, usize) {
        let v: Vec<f64> = v.collect();
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
        let min = v.iter().copied().fold(f64::INFINITY, f64::min);
        let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (mean, var, min, max, v.len())
    }

    #[test]
    fn shape_and_size() {
        let d = generate(1);
        assert_eq!((d.width, d.height, d.layers), (512, 512, 1));
        assert_eq!(d.format, LutFormat::Rgba32Uint);
        assert_eq!(d.shape, LutShape::D2);
        assert_eq!(d.bytes.len(), 512 * 512 * 16);
        assert_eq!(d.bytes.len(), (d.width * d.height) as usize * d.format.bytes_per_texel());
    }

    #[test]
    fn deterministic_for_a_seed_and_different_for_another() {
        let a = generate(DEFAULT_SEED);
        let b = generate(DEFAULT_SEED);
        assert!(a.bytes == b.bytes, "same seed must give the same bytes");
        let c = generate(DEFAULT_SEED + 1);
        let same = a.bytes.chunks(4).zip(c.bytes.chunks(4)).filter(|(x, y)| x == y).count();
        // Independent streams agree on a word only by chance (both halves equal): ~never.
        assert!(same < 512 * 512 * 4 / 100, "seed {} and {} share {same} words", DEFAULT_SEED, DEFAULT_SEED + 1);
        // The stream itself is pinned: a change of generator would silently change every render.
        let mut r = SplitMix64::new(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF, "SplitMix64 reference output for seed 0");
    }

    #[test]
    fn uniforms_in_unit_interval_with_mean_half() {
        let d = generate(7);
        let (mean, var, min, max, n) = stats((0..SIZE * SIZE).map(|i| texel(&d, i % SIZE, i / SIZE)[0].0 as f64));
        assert_eq!(n, 262_144);
        assert!(min >= 0.0 && max < 1.0, "uniforms in [0, 1): min {min} max {max}");
        // Standard error of the mean of 262144 U(0,1) values: sqrt(1/12/n) = 5.6e-4; allow 5 sigma.
        assert!((mean - 0.5).abs() < 2.8e-3, "uniform mean {mean}");
        assert!((var - 1.0 / 12.0).abs() < 2e-3, "uniform variance {var} (1/12 = 0.0833)");
        // Fine resolution near 0, where small gate probabilities are decided.
        let below = (0..SIZE * SIZE).filter(|&i| texel(&d, i % SIZE, i / SIZE)[0].0 < 1e-3).count() as f64 / n as f64;
        assert!((below - 1e-3).abs() < 4e-4, "fraction below 1e-3: {below}");
    }

    #[test]
    fn gaussians_standard_normal() {
        let d = generate(7);
        let (mean, var, min, max, _) = stats((0..SIZE * SIZE).map(|i| texel(&d, i % SIZE, i / SIZE)[0].1 as f64));
        // Standard errors for n = 262144: mean 0.002, variance 0.0028; allow ~5 sigma.
        assert!(mean.abs() < 0.01, "gaussian mean {mean}");
        assert!((var - 1.0).abs() < 0.015, "gaussian variance {var}");
        assert!(min < -3.5 && max > 3.5, "tails present: min {min} max {max}");
        let within1 = (0..SIZE * SIZE).filter(|&i| texel(&d, i % SIZE, i / SIZE)[0].1.abs() < 1.0).count() as f64 / 262_144.0;
        assert!((within1 - 0.6827).abs() < 0.005, "P(|g| < 1) = {within1}, normal 0.6827");
    }

    #[test]
    fn neighbouring_texels_share_their_cells() {
        let d = generate(3);
        for (x, y) in [(0, 0), (10, 20), (511, 3), (5, 511), (511, 511)] {
            let t = texel(&d, x, y);
            let right = texel(&d, (x + 1) % SIZE, y);
            let up = texel(&d, x, (y + 1) % SIZE);
            assert_eq!(t[2], right[0], "texel ({x},{y}) 10 = texel right 00");
            assert_eq!(t[3], right[1], "texel ({x},{y}) 11 = texel right 01");
            assert_eq!(t[1], up[0], "texel ({x},{y}) 01 = texel above 00");
            assert_eq!(t[3], up[2], "texel ({x},{y}) 11 = texel above 10");
        }
        // And the cells are not all the same (the packing really holds four cells).
        let t = texel(&d, 100, 100);
        assert!(t[0] != t[1] && t[0] != t[2] && t[0] != t[3]);
    }
}
