//! The `kica2024` noise texture: Perlin noise precomputed into a periodic 3D texture, the
//! thesis's proposed speed-up for its runtime noise (thesis section 4.3: its method with runtime
//! noise cost 1.77x the frame time without, table 4.5; SPEC §1).
//!
//! Layout (what `kica2024.wgsl` reads with ONE `textureLoad` per noise value and interpolates
//! trilinearly):
//! * `SIZE`³ texels, `LutFormat::Rgba32Uint`, `LutShape::D3`, x fastest, then y, then z.
//! * The noise lattice: value v(x, y, z) = Perlin noise at (x, y, z) / `TEXELS_PER_UNIT` lattice
//!   units, on a lattice that repeats every `PERIOD` = `SIZE` / `TEXELS_PER_UNIT` units, so the
//!   texture tiles.
//! * Texel (x, y, z) holds the 8 corners of the trilinear cell whose lower corner it is,
//!   v(x + dx, y + dy, z + dz) with dx, dy, dz in {0, 1} (indices wrapped modulo `SIZE`), corner
//!   k = dx + 2 dy + 4 dz, as signed 16-bit normalized numbers of v / `RANGE` (WGSL
//!   `unpack2x16snorm`): word j = corners 2j (low half) and 2j + 1 (high half). So one texel
//!   load gives a whole cell (the former `R32Float` layout took 8 loads and 16 integer wraps);
//!   the cost is 4x the memory and a quantization of v to `RANGE` / 32767 = 3.8e-5.
//! * The noise is the function of `wang2016/perlin.wgsl` (Perlin 2002: quintic fade, the 16
//!   padded edge gradients), with the gradient of each of the `PERIOD`³ lattice points drawn
//!   from SplitMix64 over the seed instead of pcg3d: the same distribution, not the same values.
//!
//! 64³ × 16 bytes = 4 MiB (SPEC §4: at most 4 MiB per method).

use crate::registry::{LutData, LutFormat, LutShape, ResourceDesc};
use crate::rng::SplitMix64;

/// Texels per side (the WGSL's `KICA2024_NOISE_SIZE`; a test checks they agree).
pub const SIZE: u32 = 64;
/// Texels per noise lattice unit (the WGSL's `KICA2024_TEXELS_PER_UNIT`): 4 resolves the
/// quintic-faded noise well enough for trilinear interpolation (its features are ~1 unit wide).
pub const TEXELS_PER_UNIT: u32 = 4;
/// Lattice period of the tiling noise, in lattice units.
pub const PERIOD: u32 = SIZE / TEXELS_PER_UNIT;
/// Seed of the texture the renderer builds itself.
pub const DEFAULT_SEED: u64 = 2024;
/// Scale of the stored corners (the WGSL's `KICA2024_NOISE_RANGE`): a texel stores v / RANGE in
/// [-1, 1]. Perlin 2002's 3D noise with these gradients stays within about ±1.04 (tested below,
/// and no value is clamped), so 1.25 leaves a margin and costs 25 % of the 16-bit resolution.
pub const RANGE: f32 = 1.25;

pub const RESOURCE: ResourceDesc = ResourceDesc {
    name: "kica2024_noise",
    format: LutFormat::Rgba32Uint,
    shape: LutShape::D3,
    generate,
    default_seed: DEFAULT_SEED,
};

fn fade(t: f64) -> f64 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// Perlin 2002's gradient `h` (0..15) dotted with the offset.
fn grad(h: u8, x: f64, y: f64, z: f64) -> f64 {
    let u = if h < 8 { x } else { y };
    let v = if h < 4 {
        y
    } else if h == 12 || h == 14 {
        x
    } else {
        z
    };
    (if h & 1 == 0 { u } else { -u }) + (if h & 2 == 0 { v } else { -v })
}

/// Periodic Perlin noise at `p` (lattice units) with gradient numbers `g` (`PERIOD`³, x fastest).
pub fn perlin_periodic(g: &[u8], p: [f64; 3]) -> f64 {
    let n = PERIOD as i64;
    let c = p.map(f64::floor);
    let f = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
    let w = f.map(fade);
    let at = |dx: i64, dy: i64, dz: i64| {
        let ix = (c[0] as i64 + dx).rem_euclid(n);
        let iy = (c[1] as i64 + dy).rem_euclid(n);
        let iz = (c[2] as i64 + dz).rem_euclid(n);
        let h = g[((iz * n + iy) * n + ix) as usize];
        grad(h, f[0] - dx as f64, f[1] - dy as f64, f[2] - dz as f64)
    };
    let lerp = |a: f64, b: f64, t: f64| a + (b - a) * t;
    let x00 = lerp(at(0, 0, 0), at(1, 0, 0), w[0]);
    let x10 = lerp(at(0, 1, 0), at(1, 1, 0), w[0]);
    let x01 = lerp(at(0, 0, 1), at(1, 0, 1), w[0]);
    let x11 = lerp(at(0, 1, 1), at(1, 1, 1), w[0]);
    lerp(lerp(x00, x10, w[1]), lerp(x01, x11, w[1]), w[2])
}

/// The lattice's gradient numbers for a seed (one of 16 per lattice point).
pub fn gradients(seed: u64) -> Vec<u8> {
    // Mix the seed once so seeds 0, 1, 2, ... start far apart on the SplitMix64 sequence.
    let mut rng = SplitMix64::new(SplitMix64::new(seed).next_u64());
    (0..PERIOD * PERIOD * PERIOD).map(|_| (rng.next_u64() >> 60) as u8).collect()
}

/// The noise lattice v(x, y, z) (`SIZE`³ values, x fastest), before packing.
pub fn values(seed: u64) -> Vec<f32> {
    let g = gradients(seed);
    let t = f64::from(TEXELS_PER_UNIT);
    let mut v = Vec::with_capacity((SIZE * SIZE * SIZE) as usize);
    for z in 0..SIZE {
        for y in 0..SIZE {
            for x in 0..SIZE {
                v.push(perlin_periodic(&g, [f64::from(x) / t, f64::from(y) / t, f64::from(z) / t]) as f32);
            }
        }
    }
    v
}

/// One corner as WGSL's `pack2x16snorm` stores it: round(clamp(v / RANGE, -1, 1) · 32767).
fn snorm16(v: f32) -> u32 {
    u32::from((((v / RANGE).clamp(-1.0, 1.0) * 32767.0).round() as i16) as u16)
}

/// The 8 corners of the cell at texel (x, y, z), decoded (what the shader interpolates).
pub fn texel_corners(bytes: &[u8], x: u32, y: u32, z: u32) -> [f32; 8] {
    let at = (((z * SIZE + y) * SIZE + x) * 16) as usize;
    let mut out = [0.0; 8];
    for (k, c) in out.iter_mut().enumerate() {
        let w = u32::from_le_bytes(bytes[at + 4 * (k / 2)..at + 4 * (k / 2) + 4].try_into().unwrap_or([0; 4]));
        let half = ((w >> (16 * (k % 2))) & 0xffff) as u16 as i16;
        // unpack2x16snorm: max(i / 32767, -1).
        *c = (f32::from(half) / 32767.0).max(-1.0) * RANGE;
    }
    out
}

/// The texture: see the module documentation for the layout.
pub fn generate(seed: u64) -> LutData {
    let v = values(seed);
    let n = SIZE as usize;
    let mut bytes = Vec::with_capacity(n * n * n * 16);
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let corner = |k: usize| v[(((z + (k >> 2)) % n) * n + (y + ((k >> 1) & 1)) % n) * n + (x + (k & 1)) % n];
                for j in 0..4 {
                    let w = snorm16(corner(2 * j)) | (snorm16(corner(2 * j + 1)) << 16);
                    bytes.extend_from_slice(&w.to_le_bytes());
                }
            }
        }
    }
    LutData { width: SIZE, height: SIZE, layers: SIZE, format: LutFormat::Rgba32Uint, shape: LutShape::D3, bytes }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deterministic_seeded_and_within_4_mib() {
        let a = generate(7);
        // Same seed, same bytes (the file `glints lut kica2024 --seed 7` writes is reproducible).
        assert_eq!(a, generate(7));
        // Another seed, another texture (catches a generator that ignores its seed).
        let b = generate(8);
        let same = a.bytes.chunks(2).zip(b.bytes.chunks(2)).filter(|(x, y)| x == y).count();
        assert!(same < a.bytes.len() / 2 / 10, "{same} equal corners between seeds 7 and 8");
        assert_eq!(a.bytes.len(), 64 * 64 * 64 * 16);
        assert!(a.bytes.len() <= 4 << 20);
    }

    #[test]
    fn values_are_perlin_noise_and_the_texture_tiles() {
        let v = values(DEFAULT_SEED);
        // Zero at lattice points (every TEXELS_PER_UNIT-th texel on all three axes): Perlin's property.
        let s = SIZE as usize;
        for z in (0..s).step_by(TEXELS_PER_UNIT as usize) {
            for x in (0..s).step_by(TEXELS_PER_UNIT as usize) {
                assert_eq!(v[(z * s + 8) * s + x], 0.0);
            }
        }
        // Bounded by Perlin's 3D range (|n| <= ~1.04 for this gradient set), mean near 0, spread not
        // tiny; below RANGE, so packing clamps nothing.
        let max = v.iter().fold(0f32, |m, x| m.max(x.abs()));
        let mean = v.iter().map(|&x| f64::from(x)).sum::<f64>() / v.len() as f64;
        let sd = (v.iter().map(|&x| (f64::from(x) - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
        assert!(max <= 1.1 && max < RANGE && max > 0.5, "max |noise| {max}");
        assert!(mean.abs() < 0.02 && sd > 0.1, "mean {mean} sd {sd}");
        // Periodic: the noise one period further is the same (the texture tiles seamlessly).
        let g = gradients(3);
        let p = [1.3, 7.7, 15.2];
        let q = [p[0] + f64::from(PERIOD), p[1] - f64::from(PERIOD), p[2] + 2.0 * f64::from(PERIOD)];
        assert!((perlin_periodic(&g, p) - perlin_periodic(&g, q)).abs() < 1e-12);
    }

    #[test]
    fn each_texel_holds_its_cells_eight_corners() {
        // Texel (x, y, z) corner k = v(x + (k & 1), y + (k >> 1 & 1), z + (k >> 2)), wrapped, to
        // the 16-bit step; checked at interior texels, at the wrap on every axis and at a random
        // sample. A layout with x and z swapped, or without the wrap, fails (the corners differ
        // by up to the noise's range; the step is 3.8e-5).
        let v = values(DEFAULT_SEED);
        let d = generate(DEFAULT_SEED);
        let s = SIZE;
        let at = |x: u32, y: u32, z: u32| v[(((z % s) * s + y % s) * s + x % s) as usize];
        let mut texels = vec![(0, 0, 0), (1, 2, 3), (s - 1, 5, 9), (7, s - 1, 2), (4, 4, s - 1), (s - 1, s - 1, s - 1)];
        let mut r = SplitMix64::new(11);
        texels.extend((0..500).map(|_| ((r.next_u64() % 64) as u32, (r.next_u64() % 64) as u32, (r.next_u64() % 64) as u32)));
        let step = RANGE / 32767.0;
        let mut worst = 0f32;
        for (x, y, z) in texels {
            let c = texel_corners(&d.bytes, x, y, z);
            for (k, &ck) in c.iter().enumerate() {
                let k = k as u32;
                let want = at(x + (k & 1), y + ((k >> 1) & 1), z + (k >> 2));
                worst = worst.max((ck - want).abs());
                assert!((ck - want).abs() <= 0.5 * step + 1e-7, "texel ({x}, {y}, {z}) corner {k}: {ck} vs {want}");
            }
        }
        assert!(worst > 0.0, "no rounding at all: are the corners really 16-bit?");
    }
}
