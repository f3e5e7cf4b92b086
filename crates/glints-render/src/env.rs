//! Environment lighting, the CPU half: what an environment is (a procedural sky with a sun, a
//! constant radiance, or an equirectangular HDR file), its radiance image in the environment's
//! own frame, and the split-sum DFG table. The GPU half (mip chain, prefiltered specular,
//! irradiance, bindings) is `env_gpu.rs`; the WGSL is `shaders/env_*.wgsl`.
//!
//! Units: radiance in W/(m² sr) per channel (the unit a directional light's W/m² is the
//! integral of), so an environment and the scene's lights add up. `intensity` multiplies it.
//!
//! The equirectangular mapping (environment frame, +y up; the same in `env_common.wgsl`):
//! φ = atan2(d.x, d.z) ∈ (−π, π], θ = acos(d.y); u = φ / 2π + 0.5, v = θ / π (v = 0 at the
//! zenith, the top row of the image). The centre of the image (u = 0.5) looks along +z.
//! `rotation` turns the environment about +y by that many degrees (counter-clockwise seen from
//! above): a feature at environment direction d appears at world direction R_y(rotation) d.

use crate::error::{Error, Result};
use glam::Vec3;
use glints_methods::reference::{self as r, Dist};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Width and height of the environment's base radiance image (every source is resampled to it;
/// one texel is 0.35°). The prefiltered levels and the irradiance map are built from it.
pub const BASE_W: u32 = 1024;
pub const BASE_H: u32 = 512;
/// Largest environment file accepted, in bytes, and in pixels per side.
pub const MAX_FILE_BYTES: u64 = 512 << 20;
pub const MAX_SIDE: u32 = 16384;

/// The procedural sky (the default environment): a zenith-to-horizon gradient above the
/// horizon, a constant ground below it, and a sun disc. Every radiance is linear RGB,
/// W/(m² sr); the sun is given by the irradiance it delivers to a surface facing it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sky {
    /// Sky radiance straight up. Default [0.25, 0.45, 0.9]; each ≥ 0.
    pub zenith: Vec3,
    /// Sky radiance at the horizon. Default [0.8, 0.85, 0.95]; each ≥ 0.
    pub horizon: Vec3,
    /// Radiance of the ground (every direction below the horizon). Default [0.25, 0.22, 0.2].
    pub ground: Vec3,
    /// Irradiance of the sun on a surface facing it, W/m². Default [3.0, 2.9, 2.7]; each ≥ 0
    /// ([0, 0, 0] = no sun). With the defaults the sun's radiance is ~45 000× the sky's: the
    /// high-contrast case.
    pub sun: Vec3,
    /// Sun elevation above the horizon, degrees, [-90, 90]. Default 35.
    pub sun_elevation_deg: f32,
    /// Sun azimuth, degrees from +z toward +x, any finite value. Default 45.
    pub sun_azimuth_deg: f32,
    /// Angular diameter of the sun disc, degrees, [0.1, 20]. Default 0.53 (the real sun).
    pub sun_diameter_deg: f32,
}

impl Default for Sky {
    fn default() -> Self {
        Self {
            zenith: Vec3::new(0.25, 0.45, 0.9),
            horizon: Vec3::new(0.8, 0.85, 0.95),
            ground: Vec3::new(0.25, 0.22, 0.2),
            sun: Vec3::new(3.0, 2.9, 2.7),
            sun_elevation_deg: 35.0,
            sun_azimuth_deg: 45.0,
            sun_diameter_deg: 0.53,
        }
    }
}

impl Sky {
    /// Every field checked; the message names the field and its range.
    pub fn validate(&self) -> std::result::Result<(), String> {
        for (name, v) in [("zenith", self.zenith), ("horizon", self.horizon), ("ground", self.ground), ("sun", self.sun)] {
            if !v.is_finite() || v.min_element() < 0.0 || v.max_element() > 1e6 {
                return Err(format!("sky {name} {v:?} must be three finite numbers in [0, 1e6] (W/(m² sr); sun: W/m²)"));
            }
        }
        if !(-90.0..=90.0).contains(&self.sun_elevation_deg) {
            return Err(format!("sky sun_elevation {} must be in [-90, 90] degrees", self.sun_elevation_deg));
        }
        if !self.sun_azimuth_deg.is_finite() {
            return Err(format!("sky sun_azimuth {} must be a finite number of degrees", self.sun_azimuth_deg));
        }
        if !(0.1..=20.0).contains(&self.sun_diameter_deg) {
            return Err(format!("sky sun_diameter {} must be in [0.1, 20] degrees", self.sun_diameter_deg));
        }
        Ok(())
    }

    /// Unit direction toward the sun (environment frame).
    pub fn sun_dir(&self) -> Vec3 {
        let (e, a) = (self.sun_elevation_deg.to_radians(), self.sun_azimuth_deg.to_radians());
        Vec3::new(e.cos() * a.sin(), e.sin(), e.cos() * a.cos())
    }

    /// Sky and ground radiance without the sun: above the horizon mix(horizon, zenith, y^0.4)
    /// (a gradient that brightens toward the horizon, as a clear sky does), below it ground.
    pub fn sky_radiance(&self, d: Vec3) -> Vec3 {
        if d.y >= 0.0 { self.horizon.lerp(self.zenith, d.y.max(0.0).powf(0.4)) } else { self.ground }
    }

    /// Radiance of the sun disc, W/(m² sr): its irradiance over its solid angle 2π(1 − cos r).
    pub fn sun_radiance(&self) -> Vec3 {
        let rad = (self.sun_diameter_deg as f64 * 0.5).to_radians();
        self.sun / (2.0 * PI * (1.0 - rad.cos())) as f32
    }
}

/// Where an environment's radiance comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum EnvSource {
    Sky(Sky),
    /// The same radiance from every direction (the white furnace), W/(m² sr).
    Constant(Vec3),
    /// An equirectangular `.hdr` (Radiance RGBE) or `.exr` file, linear RGB radiance.
    File(PathBuf),
}

/// A scene's environment (`[environment]` in scene TOML, `--env` on the CLI).
#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    pub source: EnvSource,
    /// Multiplier of the radiance, [0, 1e6], default 1.
    pub intensity: f32,
    /// Turn about +y, degrees, any finite value, default 0.
    pub rotation_deg: f32,
    /// Draw the environment behind the objects (default true); false = the scene's background colour.
    pub background: bool,
}

impl Default for Environment {
    fn default() -> Self {
        Self { source: EnvSource::Sky(Sky::default()), intensity: 1.0, rotation_deg: 0.0, background: true }
    }
}

impl Environment {
    /// `--env` on the CLI: `sky` (the default procedural sky) or a file path.
    pub fn from_arg(arg: &str) -> Result<Self> {
        if arg == "sky" {
            return Ok(Self::default());
        }
        let lower = arg.to_ascii_lowercase();
        if !(lower.ends_with(".hdr") || lower.ends_with(".exr")) {
            return Err(Error::new(format!("--env `{arg}`: use `sky` or an equirectangular .hdr or .exr file")));
        }
        Ok(Self { source: EnvSource::File(PathBuf::from(arg)), ..Self::default() })
    }

    pub fn validate(&self) -> std::result::Result<(), String> {
        if !(self.intensity.is_finite() && (0.0..=1e6).contains(&self.intensity)) {
            return Err(format!("environment intensity {} must be in [0, 1e6]", self.intensity));
        }
        if !self.rotation_deg.is_finite() {
            return Err(format!("environment rotation {} must be a finite number of degrees", self.rotation_deg));
        }
        match &self.source {
            EnvSource::Sky(s) => s.validate(),
            EnvSource::Constant(c) if !c.is_finite() || c.min_element() < 0.0 || c.max_element() > 1e6 => {
                Err(format!("environment constant {c:?} must be three finite numbers in [0, 1e6] W/(m² sr)"))
            }
            _ => Ok(()),
        }
    }

    /// The radiance image, [`BASE_W`] × [`BASE_H`], environment frame, before `intensity`.
    pub fn image(&self) -> Result<EnvImage> {
        self.validate().map_err(Error::new)?;
        match &self.source {
            EnvSource::Constant(c) => Ok(EnvImage { width: BASE_W, height: BASE_H, texels: vec![[c.x, c.y, c.z, 1.0]; (BASE_W * BASE_H) as usize] }),
            EnvSource::Sky(s) => Ok(sky_image(s)),
            EnvSource::File(p) => load_file(p).map(|i| i.resample(BASE_W, BASE_H)),
        }
    }

    /// World direction → environment-frame direction (undoes `rotation`).
    pub fn to_env_frame(&self, d: Vec3) -> Vec3 {
        let (s, c) = self.rotation_deg.to_radians().sin_cos();
        // R_y(-θ): x' = c x - s z, z' = s x + c z.
        Vec3::new(c * d.x - s * d.z, d.y, s * d.x + c * d.z)
    }
}

/// Linear RGB radiance, row-major from the top (v = 0, the zenith), alpha 1.
#[derive(Clone, Debug)]
pub struct EnvImage {
    pub width: u32,
    pub height: u32,
    pub texels: Vec<[f32; 4]>,
}

/// Direction of the centre of texel (x, y) of a w × h equirectangular image.
pub fn texel_dir(x: f64, y: f64, w: u32, h: u32) -> Vec3 {
    let phi = ((x + 0.5) / w as f64 - 0.5) * 2.0 * PI;
    let theta = (y + 0.5) / h as f64 * PI;
    Vec3::new((theta.sin() * phi.sin()) as f32, theta.cos() as f32, (theta.sin() * phi.cos()) as f32)
}

/// (u, v) of a direction, as in `env_common.wgsl`.
pub fn dir_uv(d: Vec3) -> (f32, f32) {
    let d = d.normalize();
    (d.x.atan2(d.z) / (2.0 * std::f32::consts::PI) + 0.5, d.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI)
}

impl EnvImage {
    /// Solid angle of one texel of row y, sr.
    pub fn texel_solid_angle(&self, y: u32) -> f64 {
        let (t0, t1) = (y as f64 / self.height as f64 * PI, (y + 1) as f64 / self.height as f64 * PI);
        2.0 * PI / self.width as f64 * (t0.cos() - t1.cos())
    }

    /// Nearest-texel radiance in direction d (environment frame).
    pub fn lookup(&self, d: Vec3) -> Vec3 {
        let (u, v) = dir_uv(d);
        let x = ((u * self.width as f32) as i64).rem_euclid(self.width as i64) as usize;
        let y = ((v * self.height as f32) as usize).min(self.height as usize - 1);
        let t = self.texels[y * self.width as usize + x];
        Vec3::new(t[0], t[1], t[2])
    }

    /// Resampled to w × h: the mean of the source texels whose centres fall in each target
    /// texel where the source is larger, bilinear (wrapping in u) where it is smaller.
    pub fn resample(&self, w: u32, h: u32) -> EnvImage {
        if (self.width, self.height) == (w, h) {
            return self.clone();
        }
        let (sw, sh) = (self.width as usize, self.height as usize);
        let at = |x: usize, y: usize| self.texels[y * sw + x];
        let mut out = Vec::with_capacity((w * h) as usize);
        for y in 0..h as usize {
            for x in 0..w as usize {
                let mut acc = [0f64; 3];
                if sw >= w as usize && sh >= h as usize {
                    let (x0, x1) = (x * sw / w as usize, ((x + 1) * sw / w as usize).max(x * sw / w as usize + 1));
                    let (y0, y1) = (y * sh / h as usize, ((y + 1) * sh / h as usize).max(y * sh / h as usize + 1));
                    for sy in y0..y1 {
                        for sx in x0..x1 {
                            let t = at(sx, sy);
                            (0..3).for_each(|c| acc[c] += t[c] as f64);
                        }
                    }
                    let n = ((x1 - x0) * (y1 - y0)) as f64;
                    out.push([(acc[0] / n) as f32, (acc[1] / n) as f32, (acc[2] / n) as f32, 1.0]);
                } else {
                    let fx = (x as f64 + 0.5) * sw as f64 / w as f64 - 0.5;
                    let fy = ((y as f64 + 0.5) * sh as f64 / h as f64 - 0.5).clamp(0.0, sh as f64 - 1.0);
                    let (ix, iy) = (fx.floor(), fy.floor());
                    let (tx, ty) = (fx - ix, fy - iy);
                    let xa = (ix as i64).rem_euclid(sw as i64) as usize;
                    let xb = (xa + 1) % sw;
                    let ya = iy as usize;
                    let yb = (ya + 1).min(sh - 1);
                    for c in 0..3 {
                        let top = at(xa, ya)[c] as f64 * (1.0 - tx) + at(xb, ya)[c] as f64 * tx;
                        let bot = at(xa, yb)[c] as f64 * (1.0 - tx) + at(xb, yb)[c] as f64 * tx;
                        acc[c] = top * (1.0 - ty) + bot * ty;
                    }
                    out.push([acc[0] as f32, acc[1] as f32, acc[2] as f32, 1.0]);
                }
            }
        }
        EnvImage { width: w, height: h, texels: out }
    }
}

/// The sky at [`BASE_W`] × [`BASE_H`]. Texels the sun disc may touch are supersampled 8 × 8,
/// so the disc's energy is kept however small it is against a texel.
pub fn sky_image(s: &Sky) -> EnvImage {
    let (w, h) = (BASE_W, BASE_H);
    let sun_dir = s.sun_dir();
    let cos_r = ((s.sun_diameter_deg as f64 * 0.5).to_radians()).cos();
    let has_sun = s.sun.max_element() > 0.0;
    // A texel is at most ~0.5° across its diagonal at the equator; test a margin of 1°.
    let near = ((s.sun_diameter_deg as f64 * 0.5 + 1.0).to_radians()).cos() as f32;
    let mut texels = Vec::with_capacity((w * h) as usize);
    // (texel index, fraction of its sub-samples inside the disc).
    let mut covered: Vec<(usize, f64)> = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let d = texel_dir(x as f64, y as f64, w, h);
            let l = s.sky_radiance(d);
            if has_sun && d.dot(sun_dir) > near {
                let n = 8;
                let mut inside = 0;
                for j in 0..n {
                    for i in 0..n {
                        let dd = texel_dir(x as f64 + (i as f64 + 0.5) / n as f64 - 0.5, y as f64 + (j as f64 + 0.5) / n as f64 - 0.5, w, h);
                        if dd.dot(sun_dir) as f64 >= cos_r {
                            inside += 1;
                        }
                    }
                }
                if inside > 0 {
                    covered.push(((y * w + x) as usize, inside as f64 / (n * n) as f64));
                }
            }
            texels.push([l.x, l.y, l.z, 1.0]);
        }
    }
    let img = EnvImage { width: w, height: h, texels: Vec::new() };
    if has_sun && covered.is_empty() {
        // A disc between sub-samples: the nearest texel takes it whole.
        let (u, v) = dir_uv(sun_dir);
        let (x, y) = (((u * w as f32) as u32).min(w - 1), ((v * h as f32) as u32).min(h - 1));
        covered.push(((y * w + x) as usize, 1.0));
    }
    // Counting sub-samples misjudges the disc's area by a few per cent: scale the disc's
    // radiance so that its irradiance on a surface facing it is exactly `sun` (energy kept).
    let total: f64 = covered.iter().map(|&(i, f)| f * img.texel_solid_angle(i as u32 / w) * (texel_dir((i as u32 % w) as f64, (i as u32 / w) as f64, w, h).dot(sun_dir) as f64).max(0.0)).sum();
    if total > 0.0 {
        for &(i, f) in &covered {
            let l = s.sun * (f / total) as f32;
            for c in 0..3 {
                texels[i][c] += l[c];
            }
        }
    }
    EnvImage { width: w, height: h, texels }
}

/// Reads an equirectangular `.hdr` or `.exr` file, treating it as hostile: the size on disk,
/// the dimensions and the decoder's allocation are bounded before decoding; the image must be
/// twice as wide as high, and every texel finite and non-negative.
pub fn load_file(path: &Path) -> Result<EnvImage> {
    let name = path.display();
    let meta = std::fs::metadata(path).map_err(|e| Error::new(format!("environment file {name}: cannot be read ({e}); check the path")))?;
    if !meta.is_file() {
        return Err(Error::new(format!("environment file {name}: is not a regular file")));
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(Error::new(format!("environment file {name}: {} bytes is more than the {MAX_FILE_BYTES} accepted; use a smaller map", meta.len())));
    }
    let lower = name.to_string().to_ascii_lowercase();
    let format = if lower.ends_with(".hdr") {
        image::ImageFormat::Hdr
    } else if lower.ends_with(".exr") {
        image::ImageFormat::OpenExr
    } else {
        return Err(Error::new(format!("environment file {name}: use an equirectangular .hdr or .exr file")));
    };
    let file = std::fs::File::open(path).map_err(|e| Error::new(format!("environment file {name}: cannot be read ({e})")))?;
    let mut reader = image::ImageReader::with_format(std::io::BufReader::new(file), format);
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_SIDE);
    limits.max_image_height = Some(MAX_SIDE);
    limits.max_alloc = Some(2 << 30);
    reader.limits(limits);
    let img = reader.decode().map_err(|e| Error::new(format!("environment file {name}: cannot be decoded ({e}); it must be a valid {} image of at most {MAX_SIDE} pixels a side", if format == image::ImageFormat::Hdr { "Radiance .hdr" } else { "OpenEXR" })))?;
    let (w, h) = (img.width(), img.height());
    if h == 0 || w != 2 * h {
        return Err(Error::new(format!("environment file {name}: {w} × {h} is not equirectangular; the map must be twice as wide as high (e.g. 2048 × 1024)")));
    }
    let rgba = img.into_rgba32f();
    let mut texels = Vec::with_capacity((w * h) as usize);
    for (i, p) in rgba.pixels().enumerate() {
        let c = [p.0[0], p.0[1], p.0[2]];
        if c.iter().any(|v| !v.is_finite() || *v < 0.0 || *v > 1e9) {
            return Err(Error::new(format!("environment file {name}: pixel ({}, {}) is {c:?}; radiance must be finite, non-negative and at most 1e9", i as u32 % w, i as u32 / w)));
        }
        texels.push([c[0], c[1], c[2], 1.0]);
    }
    Ok(EnvImage { width: w, height: h, texels })
}

/// Size of the split-sum DFG table per NDF: cos θo along x, √α along y (texel centres at
/// (i + 0.5) / DFG_N).
pub const DFG_N: usize = 32;

/// The split-sum environment BRDF (Karis 2013, "Real Shading in Unreal Engine 4"): for the
/// renderer's specular lobe (D G2 F / 4 cos θo, height-correlated Smith, Schlick's Fresnel),
/// ∫ f_s cos θi dωi = F0 A + B, with A = S(1) − S(0), B = S(0) where S(F0) is that integral.
/// Rows: √α = (j + 0.5) / DFG_N; columns: cos θo = (i + 0.5) / DFG_N; [A, B] per texel.
/// Integrated by stratified importance sampling of D(h) cos θh (32 × 32 strata per texel),
/// with the CPU reference terms of `glints_methods::reference`.
pub fn dfg_table(dist: Dist) -> Vec<[f32; 2]> {
    let mut out = Vec::with_capacity(DFG_N * DFG_N);
    for j in 0..DFG_N {
        let sa = (j as f64 + 0.5) / DFG_N as f64;
        let alpha = (sa * sa).max(1e-4);
        for i in 0..DFG_N {
            let cos_o = (i as f64 + 0.5) / DFG_N as f64;
            let (a, b) = split_sum_ab(dist, alpha, cos_o, 32);
            out.push([a as f32, b as f32]);
        }
    }
    out
}

/// A and B of [`dfg_table`] at one (α, cos θo), n × n strata.
pub fn split_sum_ab(dist: Dist, alpha: f64, cos_o: f64, n: usize) -> (f64, f64) {
    let wo = [(1.0 - cos_o * cos_o).max(0.0).sqrt(), 0.0, cos_o];
    let (mut s1, mut s0) = (0.0, 0.0);
    for a in 0..n {
        for b in 0..n {
            let (u1, u2) = ((a as f64 + 0.5) / n as f64, (b as f64 + 0.5) / n as f64);
            // Sample h with pdf D(h) cos θh: GGX tan²θ = α² u/(1−u); Beckmann tan²θ = −α² ln(1−u).
            let tan2 = match dist {
                Dist::Ggx => alpha * alpha * u1 / (1.0 - u1),
                Dist::Beckmann => -alpha * alpha * (1.0 - u1).ln(),
            };
            let ct = 1.0 / (1.0 + tan2).sqrt();
            let st = (1.0 - ct * ct).max(0.0).sqrt();
            let phi = 2.0 * PI * u2;
            let hv = [st * phi.cos(), st * phi.sin(), ct];
            let vh = r::dot(wo, hv);
            if vh <= 0.0 {
                continue;
            }
            let wi = [2.0 * vh * hv[0] - wo[0], 2.0 * vh * hv[1] - wo[1], 2.0 * vh * hv[2] - wo[2]];
            if wi[2] <= 0.0 {
                continue;
            }
            // pdf(wi) = D(h) cos θh / (4 (wo·h)).
            let pdf = r::d(dist, hv, alpha, alpha) * ct / (4.0 * vh);
            if pdf <= 0.0 {
                continue;
            }
            s1 += r::specular_cos(dist, wi, wo, alpha, alpha, 1.0) / pdf;
            s0 += r::specular_cos(dist, wi, wo, alpha, alpha, 0.0) / pdf;
        }
    }
    let m = (n * n) as f64;
    ((s1 - s0) / m, s0 / m)
}

/// Number of regions of near-constant radiance the environment is split into for glints under
/// the environment (issue 21; Kneiphof & Klein 2025; `ENV_REGIONS` of the methods'
/// `common/env_regions.wgsl`, which a test checks).
pub const REGIONS: usize = 4;
/// Bins of the log-luminance histogram the partition clusters.
const REGION_BINS: usize = 256;

/// The partition of an environment into [`REGIONS`] regions of near-constant radiance, made
/// once per environment at load (`EnvGpu::new`), in the environment's own frame (rotation turns
/// it with the radiance at lookup, so it never changes with the rotation).
///
/// How: the luminance Y = 0.2126 R + 0.7152 G + 0.0722 B of every base texel, its natural log
/// in a 256-bin histogram over the image's range, and a 1-D k-means (Lloyd, 4 clusters,
/// initialised at the 1/8, 3/8, 5/8, 7/8 quantiles, until stable, at most 100 rounds) of the
/// *occupied* bins, each bin counting once whatever its solid angle. Counting bins rather than
/// steradians is what keeps a sun its own region: a 0.53° sun is 5e-6 of the sphere but one
/// or two bins far above the sky's, so it becomes the top cluster, and the sky's and ground's
/// range is split among the other three (the default sky: ground, horizon band, upper sky,
/// sun). Region k holds the texels whose log luminance lies between the midpoints of the
/// cluster centres; regions are ordered by luminance (0 darkest). An image whose luminance
/// spans less than 1 % is one region (no glints: every microfacet sees the same radiance).
/// Each region's level is its mean luminance weighted by solid angle.
#[derive(Clone, Debug, PartialEq)]
pub struct Regions {
    /// Region of every base texel (row-major, as the image), 0..REGIONS.
    pub index: Vec<u8>,
    /// Mean luminance of each region (solid-angle weighted; 0 for an empty region), the
    /// image's units (W/(m² sr)) before `intensity`.
    pub levels: [f32; REGIONS],
    /// Solid angle of each region, sr (sums to 4π).
    pub solid_angle: [f64; REGIONS],
    /// Upper log-luminance bound of regions 0..REGIONS-1 (ln of W/(m² sr)); +inf where unused.
    pub thresholds: [f64; REGIONS - 1],
}

/// Luminance of linear RGB (ITU-R BT.709 weights).
pub fn luminance(t: [f32; 4]) -> f64 {
    0.2126 * t[0] as f64 + 0.7152 * t[1] as f64 + 0.0722 * t[2] as f64
}

impl EnvImage {
    /// The region partition of this image (see [`Regions`]).
    pub fn regions(&self) -> Regions {
        // ln Y, with black texels one step below the darkest non-black one (ln 0 is -inf).
        let lum: Vec<f64> = self.texels.iter().map(|&t| luminance(t).max(0.0)).collect();
        let min_pos = lum.iter().copied().filter(|&y| y > 0.0).fold(f64::INFINITY, f64::min);
        let floor = if min_pos.is_finite() { (min_pos * 0.5).ln() } else { 0.0 };
        let logs: Vec<f64> = lum.iter().map(|&y| if y > 0.0 { y.ln() } else { floor }).collect();
        let (lo, hi) = logs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        let mut thresholds = [f64::INFINITY; REGIONS - 1];
        if hi - lo > 0.01f64.ln_1p() {
            let width = (hi - lo) / REGION_BINS as f64;
            let bin = |x: f64| (((x - lo) / width) as usize).min(REGION_BINS - 1);
            let mut occupied = [false; REGION_BINS];
            for &x in &logs {
                occupied[bin(x)] = true;
            }
            let pts: Vec<f64> = (0..REGION_BINS).filter(|&b| occupied[b]).map(|b| lo + (b as f64 + 0.5) * width).collect();
            let mut centres: Vec<f64> = (0..REGIONS).map(|k| pts[((2 * k + 1) * pts.len() / (2 * REGIONS)).min(pts.len() - 1)]).collect();
            for _ in 0..100 {
                let mut sum = vec![0.0; REGIONS];
                let mut cnt = vec![0usize; REGIONS];
                for &x in &pts {
                    let k = (0..REGIONS).min_by(|&a, &b| (x - centres[a]).abs().total_cmp(&(x - centres[b]).abs())).unwrap_or(0);
                    sum[k] += x;
                    cnt[k] += 1;
                }
                let next: Vec<f64> = (0..REGIONS).map(|k| if cnt[k] > 0 { sum[k] / cnt[k] as f64 } else { centres[k] }).collect();
                if next == centres {
                    break;
                }
                centres = next;
            }
            centres.sort_by(f64::total_cmp);
            centres.dedup();
            for k in 0..centres.len().saturating_sub(1) {
                thresholds[k] = 0.5 * (centres[k] + centres[k + 1]);
            }
        }
        let index: Vec<u8> = logs.iter().map(|&x| thresholds.iter().filter(|&&t| x > t).count() as u8).collect();
        let mut levels = [0f64; REGIONS];
        let mut solid_angle = [0f64; REGIONS];
        for y in 0..self.height {
            let dw = self.texel_solid_angle(y);
            for x in 0..self.width {
                let i = (y * self.width + x) as usize;
                let k = index[i] as usize;
                levels[k] += lum[i] * dw;
                solid_angle[k] += dw;
            }
        }
        let levels = std::array::from_fn(|k| if solid_angle[k] > 0.0 { (levels[k] / solid_angle[k]) as f32 } else { 0.0 });
        Regions { index, levels, solid_angle, thresholds }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regions_put_the_sun_alone_and_split_the_sky() {
        // The default sky: the sun disc is the brightest region on its own (its solid angle
        // within a texel ring of the disc's 2π(1 − cos r)), the other three hold sky and ground.
        let s = Sky::default();
        let img = sky_image(&s);
        let r = img.regions();
        assert_eq!(r.index.len(), img.texels.len());
        let sun_omega = 2.0 * PI * (1.0 - (s.sun_diameter_deg as f64 * 0.5).to_radians().cos());
        assert!(r.solid_angle[3] > 0.3 * sun_omega && r.solid_angle[3] < 3.0 * sun_omega, "sun region {} sr vs the disc's {sun_omega}", r.solid_angle[3]);
        assert!(r.levels[3] as f64 > 1000.0 * r.levels[2] as f64, "levels {:?}", r.levels);
        for k in 0..3 {
            assert!(r.solid_angle[k] > 0.05, "region {k} is empty: {:?}", r.solid_angle);
            assert!(r.levels[k] < r.levels[k + 1], "levels not increasing: {:?}", r.levels);
        }
        let total: f64 = r.solid_angle.iter().sum();
        assert!((total / (4.0 * PI) - 1.0).abs() < 1e-6);
        // The direction toward the sun is in the sun region.
        let (u, v) = dir_uv(s.sun_dir());
        let (x, y) = ((u * img.width as f32) as usize, (v * img.height as f32) as usize);
        assert_eq!(r.index[y * img.width as usize + x], 3);
        // Without the sun the four regions share the sky and ground.
        let flat = sky_image(&Sky { sun: Vec3::ZERO, ..s }).regions();
        assert!(flat.solid_angle.iter().all(|&w| w > 0.05), "{:?}", flat.solid_angle);
        assert!(flat.levels[3] < 2.0 * s.horizon.max_element(), "{:?}", flat.levels);
    }

    #[test]
    fn region_count_agrees_with_the_methods_wgsl() {
        assert!(glints_methods::shaders::ENV_REGIONS_WGSL.contains(&format!("const ENV_REGIONS: u32 = {REGIONS}u;")));
    }

    #[test]
    fn a_constant_environment_is_one_region() {
        let img = EnvImage { width: 64, height: 32, texels: vec![[0.5, 0.5, 0.5, 1.0]; 64 * 32] };
        let r = img.regions();
        assert!(r.index.iter().all(|&k| k == 0));
        assert!((r.levels[0] - 0.5).abs() < 1e-6 && r.levels[1..].iter().all(|&l| l == 0.0), "{:?}", r.levels);
        assert!(r.thresholds.iter().all(|t| t.is_infinite()));
        // Black everywhere: one region of level 0 (the shading then shows no glints).
        let black = EnvImage { width: 8, height: 4, texels: vec![[0.0, 0.0, 0.0, 1.0]; 32] }.regions();
        assert_eq!(black.levels, [0.0; REGIONS]);
    }

    #[test]
    fn dfg_matches_a_quadrature_of_the_brdf() {
        // Midpoint quadrature in (cos θ, φ) of the same lobe, at a rough α where it converges.
        for dist in [Dist::Ggx, Dist::Beckmann] {
            for (alpha, cos_o) in [(0.5, 0.9), (0.3, 0.5)] {
                let wo = [(1.0f64 - cos_o * cos_o).sqrt(), 0.0, cos_o];
                let q1 = r::hemisphere_integral(800, 800, |wi| r::specular_cos(dist, wi, wo, alpha, alpha, 1.0));
                let q0 = r::hemisphere_integral(800, 800, |wi| r::specular_cos(dist, wi, wo, alpha, alpha, 0.0));
                let (a, b) = split_sum_ab(dist, alpha, cos_o, 32);
                assert!(((a + b) - q1).abs() < 0.01 * q1, "{dist:?} α {alpha} cos {cos_o}: A+B {} vs {q1}", a + b);
                assert!((b - q0).abs() < 0.01 * q1, "{dist:?} α {alpha} cos {cos_o}: B {b} vs {q0}");
                // White furnace bound.
                assert!(a + b <= 1.0 + 1e-3);
            }
        }
    }

    #[test]
    fn sky_image_holds_the_sun_irradiance() {
        let s = Sky { zenith: Vec3::ZERO, horizon: Vec3::ZERO, ground: Vec3::ZERO, ..Sky::default() };
        let img = sky_image(&s);
        // Irradiance on a surface facing the sun = the sun's (the disc is small: cos ≈ 1).
        let sd = s.sun_dir();
        let mut e = 0.0f64;
        for y in 0..img.height {
            let dw = img.texel_solid_angle(y);
            for x in 0..img.width {
                let t = img.texels[(y * img.width + x) as usize];
                let d = texel_dir(x as f64, y as f64, img.width, img.height);
                e += t[0] as f64 * dw * d.dot(sd).max(0.0) as f64;
            }
        }
        assert!((e - s.sun.x as f64).abs() < 0.02 * s.sun.x as f64, "sun irradiance {e} vs {}", s.sun.x);
    }

    #[test]
    fn mapping_round_trips_and_rotation_turns_about_up() {
        for (x, y) in [(0.0, 10.0), (511.0, 255.0), (1000.0, 400.0)] {
            let d = texel_dir(x, y, BASE_W, BASE_H);
            let (u, v) = dir_uv(d);
            assert!((u * BASE_W as f32 - 0.5 - x as f32).abs() < 0.01 && (v * BASE_H as f32 - 0.5 - y as f32).abs() < 0.01);
        }
        let e = Environment { rotation_deg: 90.0, ..Environment::default() };
        // Rotated by +90° about +y, what was at +z (env) is seen at +x (world).
        let back = e.to_env_frame(Vec3::X);
        assert!((back - Vec3::Z).length() < 1e-5, "{back}");
    }

    #[test]
    fn hostile_files_are_refused_with_their_reason() {
        let dir = std::env::temp_dir().join(format!("glints-env-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let garbage = dir.join("garbage.hdr");
        std::fs::write(&garbage, b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 999999999 +X 999999999\n").unwrap();
        let e = load_file(&garbage).unwrap_err().to_string();
        assert!(e.contains("garbage.hdr") && e.contains("cannot be decoded"), "{e}");
        let missing = load_file(&dir.join("missing.exr")).unwrap_err().to_string();
        assert!(missing.contains("cannot be read"), "{missing}");
        assert!(Environment::from_arg("x.png").unwrap_err().to_string().contains(".hdr or .exr"));
        // A valid but square EXR: not equirectangular.
        let sq = dir.join("square.exr");
        let img = image::Rgba32FImage::from_pixel(8, 8, image::Rgba([1.0, 1.0, 1.0, 1.0]));
        img.save_with_format(&sq, image::ImageFormat::OpenExr).unwrap();
        let e = load_file(&sq).unwrap_err().to_string();
        assert!(e.contains("twice as wide"), "{e}");
        // A valid 2:1 EXR loads and resamples to the base size, keeping a constant constant.
        let ok = dir.join("ok.exr");
        image::Rgba32FImage::from_pixel(16, 8, image::Rgba([0.5, 1.0, 2.0, 1.0])).save_with_format(&ok, image::ImageFormat::OpenExr).unwrap();
        let img = load_file(&ok).unwrap().resample(BASE_W, BASE_H);
        assert_eq!((img.width, img.height), (BASE_W, BASE_H));
        assert!(img.texels.iter().all(|t| (t[2] - 2.0).abs() < 1e-5));
        // A valid Radiance .hdr loads too (RGBE rounding: within 1 %).
        let hdr = dir.join("ok.hdr");
        let px = vec![image::Rgb([0.25f32, 4.0, 100.0]); 16 * 8];
        let f = std::fs::File::create(&hdr).unwrap();
        image::codecs::hdr::HdrEncoder::new(f).encode(&px, 16, 8).unwrap();
        let img = load_file(&hdr).unwrap();
        assert_eq!((img.width, img.height), (16, 8));
        assert!(img.texels.iter().all(|t| (t[1] - 4.0).abs() < 0.04 && (t[2] - 100.0).abs() < 1.0), "{:?}", img.texels[0]);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
