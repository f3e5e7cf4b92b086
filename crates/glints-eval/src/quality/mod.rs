//! `glints quality` (SPEC §5): every registered method against an explicit-flake reference on
//! the same inputs. Views (`views`): a large plane and the test model, rasterized on the CPU into
//! per-pixel `GlintSurface` records; kernels (`kernel`): the method through its contract, and
//! the reference (`reference.wgsl`); metrics (`metrics`) on the read-back values; what the
//! reference matches per method (`matching`); the report and images (`report`).
//! Definitions of every number: docs/quality-method.md.

pub mod envq;
pub mod kernel;
pub mod matching;
pub mod metrics;
pub mod report;
pub mod views;

use crate::bench::{Adapter, adapter_of, now_utc};
use anyhow::{Context, Result, anyhow};
use glam::Vec3;
use glints_methods::{MethodInfo, ParamValues};
use glints_methods::reference::Dist;
use glints_render::Renderer;
use kernel::{FlakeParams, Kernel, QMaterial};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;
use views::{Camera, Frame, Light, Smooth};

/// The options of `glints quality`.
#[derive(clap::Args, Clone, Debug)]
pub struct QualityArgs {
    /// Methods to measure (comma-separated ids; default: every registered method).
    #[arg(long, value_delimiter = ',')]
    pub methods: Vec<String>,
    /// Image size WIDTHxHEIGHT of every view (512x512 is sized, by estimate, for a full run of 8 methods in about 5 minutes on an H100).
    #[arg(long, default_value = "512x512", allow_hyphen_values = true)]
    pub size: String,
    /// Results (JSON).
    #[arg(long, default_value = "quality.json")]
    pub json: PathBuf,
    /// Markdown report to write; image grids and plots go next to it as PNGs.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Random inputs per method for the non-finite check (SPEC §5: 10^7; smaller on software adapters).
    #[arg(long, default_value_t = 10_000_000)]
    pub nonfinite_inputs: u64,
    /// Natural log of the flake density per unit UV area given to every method with a log-density parameter (the reference matches the resulting mean).
    #[arg(long, default_value_t = 16.0, allow_negative_numbers = true)]
    pub log_density: f64,
    /// Microfacet alpha of every method's base material and of the reference, in (0, 1] (0.5 is the
    /// default configuration; smaller values give narrower glint lobes, where the curvature within
    /// a pixel aliases them: issue 23's flicker on the curved orbits).
    #[arg(long, default_value_t = ALPHA)]
    pub alpha: f32,
    /// Frames of the slow orbit (temporal stability), 0.15 degrees apart.
    #[arg(long, default_value_t = 8)]
    pub orbit_frames: usize,
    /// Frames of the zoom from 2 to 5 units (scale continuity).
    #[arg(long, default_value_t = 12)]
    pub zoom_frames: usize,
    /// Area-light views (issue 20), comma-separated: `rect:SIZE` (a square rect light SIZE m a side) or `sphere:RADIUS` (m), each in (0, 2], placed where the point light of the still view is (3 m from the view centre, facing it) with the same power (4π × 9 W); per light: energy and glint count of method and reference (results `area`).
    #[arg(long, value_delimiter = ',')]
    pub light: Vec<String>,
    /// Parameter overrides, comma-separated `METHOD.PARAM=VALUE` (e.g. `deliot2023.density_randomization=0`), applied to the method's defaults before the reference is matched (so a changed randomization changes the matched density); the method's log density stays `--log-density`. For probing a cause (issue 19); results record the parameters used.
    #[arg(long = "set", value_delimiter = ',')]
    pub set: Vec<String>,
    /// Environment views (issue 21), comma-separated: `sky` (the default procedural sky with its 0.53° sun, as `glints bench --env sky` adds it), `sky-nosun` (that sky without its sun), `sun-only` (the sun on black), each optionally `@D` (the sun's diameter, degrees, [0.1, 20]); turned so the sun's azimuth is the still plane view's mirror direction. Per method and environment: energy, glint count and flicker (the plane's slow orbit) of the method (its environment shading, glints on and off) and of the explicit-flake reference, against the smooth BRDF integrated over the environment exactly (results `env`).
    #[arg(long, value_delimiter = ',')]
    pub env: Vec<String>,
    /// Measure only the `--env` environments (the plane's orbit frames; no other view, no non-finite check): a short run.
    #[arg(long)]
    pub env_only: bool,
}

/// One `--set` override: (method id, parameter, value).
pub fn parse_set(spec: &str) -> Result<(String, String, f64)> {
    let bad = || anyhow!("--set `{spec}`: give METHOD.PARAM=VALUE, e.g. --set deliot2023.density_randomization=0");
    let (lhs, val) = spec.trim().split_once('=').ok_or_else(bad)?;
    let (id, name) = lhs.trim().split_once('.').ok_or_else(bad)?;
    let v: f64 = val.trim().parse().map_err(|_| bad())?;
    let m = glints_methods::method(id.trim()).map_err(|e| anyhow!("--set `{spec}`: {e}"))?;
    let mut p = m.defaults();
    p.set(name.trim(), v).map_err(|e| anyhow!("--set `{spec}`: {e}"))?;
    Ok((id.trim().to_string(), name.trim().to_string(), v))
}

/// One `--light` spec: (kind, size in metres).
pub fn parse_light(spec: &str) -> Result<(String, f32)> {
    let bad = || anyhow!("--light `{spec}`: give rect:SIZE or sphere:RADIUS in metres, in (0, 2], e.g. --light rect:0.5,sphere:0.25");
    let (kind, size) = spec.trim().split_once(':').ok_or_else(bad)?;
    let size: f32 = size.trim().parse().map_err(|_| bad())?;
    if !matches!(kind, "rect" | "sphere") || !(size.is_finite() && size > 0.0 && size <= 2.0) {
        return Err(bad());
    }
    Ok((kind.to_string(), size))
}

/// `glints quality --light`: one method under one area light on the still plane view.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct AreaResult {
    /// The `--light` spec, e.g. `rect:0.5`.
    pub light: String,
    /// Σ method (glints on) / Σ the smooth BRDF integrated over the light by quadrature.
    pub energy: f64,
    /// Σ method (glints on) / Σ its own glints-off result under the light (its smooth lobe
    /// integrated over the light: LTC where the method has it, docs/quality-method.md).
    pub energy_vs_smooth_lobe: f64,
    /// Σ glints-off / Σ quadrature: the smooth lobe's own integration error.
    pub smooth_lobe_vs_quadrature: f64,
    /// Σ reference / Σ quadrature.
    pub ref_energy: f64,
    pub glints_per_uv: f64,
    pub ref_glints_per_uv: f64,
    pub glint_ratio: f64,
    /// Pixels whose reference sum was estimated from a subset of its flakes (Q_BUDGET).
    pub ref_estimated_pixels: u64,
}

/// The configuration every method is measured in (alpha: `--alpha`'s default).
pub const ALPHA: f32 = 0.5;
pub const NDF_BECKMANN: u32 = 1;
pub const F0: f32 = 0.9;
pub const SEED: u32 = 7;
/// Std of the reference's Gaussian pixel filter, in pixels.
pub const PIXEL_SIGMA: f64 = 0.5;
/// Footprint cells per axis beyond which the reference clips (counted as `ref_clipped_pixels`).
pub const MAX_CELLS: i32 = 64;
/// A glint: value / smooth above this (4x the smooth BRDF).
pub const GLINT_THRESHOLD: f64 = 4.0;
/// Highlight region: smooth value above this fraction of the view's maximum.
pub const HIGHLIGHT_FRACTION: f64 = 0.1;
/// Outliers: the brightest fraction of pixels whose share of the energy is reported (0.01 %).
pub const TOP_FRACTION: f64 = 1e-4;
/// Seam error floor (fraction of the smooth value): keeps a smooth image's seam ratio at 1.
pub const SEAM_FLOOR: f64 = 0.01;

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct MethodResult {
    pub method: String,
    pub matched: matching::Matched,
    /// The method's parameter values used (table order).
    pub params: Vec<(String, f64)>,
    /// Reference parameters (cell and bin sizes, lobe, pixel filter).
    pub reference: FlakeParams,
    pub energy_point: f64,
    pub energy_directional: f64,
    pub ref_energy_point: f64,
    pub ref_energy_directional: f64,
    pub contrast: f64,
    pub ref_contrast: f64,
    pub contrast_ratio: f64,
    pub glints_per_uv: f64,
    pub ref_glints_per_uv: f64,
    pub glint_ratio: f64,
    pub flicker: f64,
    pub ref_flicker: f64,
    pub flicker_ratio: f64,
    /// Flicker of the slow orbit around the sphere and around the test model (curved
    /// surfaces: what geometric glint anti-aliasing addresses; the plane has no curvature).
    #[serde(default)]
    pub flicker_sphere: f64,
    #[serde(default)]
    pub ref_flicker_sphere: f64,
    #[serde(default)]
    pub flicker_sphere_ratio: f64,
    #[serde(default)]
    pub flicker_model: f64,
    #[serde(default)]
    pub ref_flicker_model: f64,
    #[serde(default)]
    pub flicker_model_ratio: f64,
    /// Flicker of the slow orbit around the normal-mapped sphere (`views::Bump::SPHERE`,
    /// filtered per pixel: mean normal and slope covariance, what LEAN mapping gives; issue 23).
    /// The reference sums its flakes at the pixel's mean normal: it does not see the bumps
    /// inside a pixel, so it is not a ground truth here.
    #[serde(default)]
    pub flicker_normal_map: f64,
    #[serde(default)]
    pub ref_flicker_normal_map: f64,
    #[serde(default)]
    pub flicker_normal_map_ratio: f64,
    pub zoom_jump: f64,
    pub ref_zoom_jump: f64,
    pub zoom_ratio: f64,
    /// Region mean (energy) along the zoom: (camera distance, method, reference).
    pub zoom_series: Vec<(f64, f64, f64)>,
    /// Region contrast along the zoom: (camera distance, method, reference) — the other
    /// statistic of the zoom jump (issue 19: which of the two jumps, and where).
    pub zoom_contrast_series: Vec<(f64, f64, f64)>,
    pub periodicity: f64,
    pub ref_periodicity: f64,
    pub seam: f64,
    pub ref_seam: f64,
    pub seam_ratio: f64,
    pub seam_pixels: usize,
    /// Fraction of the point-light view's energy in its brightest 0.01 % of pixels (issue 19).
    #[serde(default)]
    pub top_energy: f64,
    #[serde(default)]
    pub ref_top_energy: f64,
    /// The point-light view's brightest pixel over the smooth lobe's peak radiance.
    #[serde(default)]
    pub peak_to_smooth: f64,
    #[serde(default)]
    pub ref_peak_to_smooth: f64,
    /// 99th and 99.9th percentiles of radiance / smooth inside the highlight (point-light view).
    #[serde(default)]
    pub hl_p99: f64,
    #[serde(default)]
    pub ref_hl_p99: f64,
    #[serde(default)]
    pub hl_p999: f64,
    #[serde(default)]
    pub ref_hl_p999: f64,
    pub nonfinite: u64,
    pub negative: u64,
    pub nonfinite_inputs: u64,
    /// Pixels whose reference footprint was clipped (0 in a sound configuration), over all views.
    pub ref_clipped_pixels: u64,
    /// Pixels whose reference sum was estimated from a subset of its flakes (see reference.wgsl, Q_BUDGET), over all views.
    pub ref_estimated_pixels: u64,
    /// Pixels over all views (the denominator of the two counts above).
    pub pixels: u64,
    /// Image grid (method | reference; rows: point light, pattern view, test model, far zoom).
    pub grid: String,
    /// Under each `--light` area light (empty without the option).
    #[serde(default)]
    pub area: Vec<AreaResult>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct QualityFile {
    pub adapter: Adapter,
    pub size: [u32; 2],
    pub date: String,
    pub command: String,
    pub log_density: f64,
    pub alpha: f32,
    pub ndf: String,
    pub orbit_frames: usize,
    pub zoom_frames: usize,
    pub seconds: f64,
    pub definitions: String,
    pub results: Vec<MethodResult>,
    /// Under each `--env` environment, per method (empty without the option).
    #[serde(default)]
    pub env: Vec<envq::EnvResult>,
}

impl QualityFile {
    /// The file of one run: the adapter, the run's configuration from `a`, its `(orbit, zoom)`
    /// frame counts, the seconds since `start`, and its results.
    #[allow(clippy::too_many_arguments)]
    fn of_run(r: &Renderer, a: &QualityArgs, command: &str, size: [u32; 2], frames: (usize, usize), start: Instant, results: Vec<MethodResult>, env: Vec<envq::EnvResult>) -> Self {
        QualityFile {
            adapter: adapter_of(r),
            size,
            date: now_utc(),
            command: command.into(),
            log_density: a.log_density,
            alpha: a.alpha,
            ndf: "beckmann".into(),
            orbit_frames: frames.0,
            zoom_frames: frames.1,
            seconds: start.elapsed().as_secs_f64(),
            definitions: DEFINITIONS.into(),
            results,
            env,
        }
    }
}

pub const DEFINITIONS: &str = "See docs/quality-method.md. energy: sum of the method's specular radiance over the smooth BRDF's (same NDF, alpha) on the plane (1 = exact). contrast: std/mean of radiance/smooth in the highlight. glints_per_uv: 4-connected components with radiance > 4x smooth per unit UV area. flicker: mean over orbit frame pairs of sum|L_t - L_{t-1} reprojected| / sum max (flicker: the plane; flicker_sphere, flicker_model: orbits around the sphere and the test model; flicker_normal_map: the sphere's orbit with a procedural normal map filtered per pixel, mean normal and slope covariance as LEAN mapping gives). zoom_jump: largest relative change of region mean or contrast between consecutive zoom frames. periodicity: largest autocorrelation of the glint mask (radiance > 3x its 17x17 local mean) away from the origin. seam: relative L1 error to the smooth BRDF near UV seams over far from seams. top_energy: fraction of the point-light view's energy in its brightest 0.01 % of pixels. peak_to_smooth: its brightest pixel over the smooth lobe's peak. hl_p99, hl_p999: 99th and 99.9th percentiles of radiance/smooth in the highlight. env (--env): per method and environment on the plane's still view and orbit, energy = sum of the method's environment shading over the smooth BRDF integrated over the environment exactly, energy_vs_smooth_lobe = over its own glints-off split sum, ref_energy = the mirror-flake reference's, glints against 4x the method's split sum (reference: the exact integral), flicker on the orbit. *_ratio: method over reference.";

/// The views of one run, shared by every method (records do not depend on the method).
pub struct Views {
    pub still_point: Frame,
    pub still_dir: Frame,
    pub orbit: Vec<Frame>,
    pub zoom: Vec<Frame>,
    /// Slow orbits around the sphere and around the test model (same yaw steps as `orbit`).
    pub orbit_sphere: Vec<Frame>,
    pub orbit_model: Vec<Frame>,
    /// The same orbit around the sphere with a procedural normal map filtered per pixel
    /// (`views::Bump::SPHERE`: mean normal + slope covariance, what LEAN mapping gives).
    pub orbit_bumpy: Vec<Frame>,
    pub zoom_dist: Vec<f64>,
    pub pattern: Frame,
    pub seam: Frame,
}

impl Views {
    pub fn all(&self) -> Vec<&Frame> {
        let mut v = vec![&self.still_point, &self.still_dir, &self.pattern, &self.seam];
        v.extend(self.orbit.iter());
        v.extend(self.zoom.iter());
        v.extend(self.orbit_sphere.iter());
        v.extend(self.orbit_model.iter());
        v.extend(self.orbit_bumpy.iter());
        v
    }
}

/// Camera pitch of the plane views (degrees) and the mirror direction of its centre.
const PITCH: f32 = 40.0;
const DIST: f32 = 3.0;
const FOV: f32 = 40.0;

/// `f` over `items` on all CPU cores, results in order.
fn par_map<T: Send, R: Send>(items: Vec<T>, f: impl Fn(T) -> R + Sync) -> Vec<R> {
    let threads = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1).clamp(1, items.len().max(1));
    let per = items.len().div_ceil(threads).max(1);
    let mut chunks: Vec<Vec<T>> = Vec::new();
    let mut it = items.into_iter().peekable();
    while it.peek().is_some() {
        chunks.push(it.by_ref().take(per).collect());
    }
    let f = &f;
    std::thread::scope(|sc| {
        let hs: Vec<_> = chunks.into_iter().map(|c| sc.spawn(move || c.into_iter().map(f).collect::<Vec<R>>())).collect();
        hs.into_iter().flat_map(|h| h.join().expect("a view thread panicked")).collect()
    })
}

/// Builds the views (CPU rasterization): still (point and directional light), orbit, zoom,
/// top-down pattern view, and the test model (torus knot, UV seams).
pub fn build_views(w: u32, h: u32, orbit_frames: usize, zoom_frames: usize) -> Views {
    // A 16 x 16 plane, 0.5 UV per unit: it fills every plane view.
    let plane = views::big_plane(8.0, 0.5);
    let cam = |yaw: f32, dist: f32| Camera::orbit(Vec3::ZERO, yaw, PITCH, dist, FOV);
    let p = PITCH.to_radians();
    // The light mirrors the camera about the plane normal: the highlight is at the view centre.
    let mirror = Vec3::new(0.0, p.sin(), -p.cos());
    let point = Light::Point { pos: mirror * DIST, intensity: DIST * DIST };
    let dir = Light::Directional { to_light: mirror, irradiance: 1.0 };
    let still_point = views::render_records(&plane, &cam(0.0, DIST), &point, w, h);
    let still_dir = views::render_records(&plane, &cam(0.0, DIST), &dir, w, h);
    // Slow orbit: 0.15 degrees of yaw per frame (about 2 pixels at 512 px, 40 degrees of view).
    let orbit = par_map((0..orbit_frames.max(2)).collect(), |k| views::render_records(&plane, &cam(0.15 * k as f32, DIST), &point, w, h));
    // Zoom out from 2 to 5 units, geometric steps.
    let n = zoom_frames.max(2);
    let zoom_dist: Vec<f64> = (0..n).map(|k| 2.0 * 2.5f64.powf(k as f64 / (n - 1) as f64)).collect();
    let zoom = par_map(zoom_dist.clone(), |d| views::render_records(&plane, &cam(0.0, d as f32), &dir, w, h));
    // Top-down, narrow view, light 10 degrees off the normal.
    let top = Camera { eye: Vec3::new(0.0, 3.0, 0.0), target: Vec3::ZERO, fov_y_deg: 30.0 };
    let top_light = Light::Directional { to_light: Vec3::new(10f32.to_radians().sin(), 10f32.to_radians().cos(), 0.0), irradiance: 1.0 };
    let pattern = views::render_records(&plane, &top, &top_light, w, h);
    // The test model, lit from beside the camera.
    let model = glints_render::mesh::MeshKind::Model.build();
    let mcam = Camera::orbit(Vec3::ZERO, 30.0, 25.0, 3.4, FOV);
    let mlight = Light::Point { pos: mcam.eye + Vec3::new(1.0, 1.5, 0.0), intensity: 12.0 };
    let seam = views::render_records(&model, &mcam, &mlight, w, h);
    // Slow orbits around the curved objects, 0.15 degrees of yaw per frame as on the plane,
    // the point light fixed beside the first frame's camera (the highlight stays in view).
    let curved_orbit = |mesh: &glints_render::mesh::Mesh, dist: f32, bump: Option<&views::Bump>| {
        let first = Camera::orbit(Vec3::ZERO, 30.0, 25.0, dist, FOV);
        let light = Light::Point { pos: first.eye + Vec3::new(1.0, 1.5, 0.0), intensity: 12.0 };
        par_map((0..orbit_frames.max(2)).collect(), |k| views::render_records_bumped(mesh, &Camera::orbit(Vec3::ZERO, 30.0 + 0.15 * k as f32, 25.0, dist, FOV), &light, w, h, bump))
    };
    let sphere = glints_render::mesh::MeshKind::Sphere.build();
    let orbit_sphere = curved_orbit(&sphere, 3.4, None);
    let orbit_model = curved_orbit(&model, 3.4, None);
    let orbit_bumpy = curved_orbit(&sphere, 3.4, Some(&views::Bump::SPHERE));
    Views { still_point, still_dir, orbit, zoom, zoom_dist, pattern, seam, orbit_sphere, orbit_model, orbit_bumpy }
}

/// The still plane view (camera of `still_point`) under a `--light` area light: at the point
/// light's position (mirror of the eye about the normal, DIST from the view centre), facing the
/// centre, with the point light's power 4π DIST² (W).
pub fn area_view(light: &(String, f32), w: u32, h: u32) -> Frame {
    let plane = views::big_plane(8.0, 0.5);
    let p = PITCH.to_radians();
    let mirror = Vec3::new(0.0, p.sin(), -p.cos());
    let power = 4.0 * std::f32::consts::PI * DIST * DIST;
    let l = Light::area(&light.0, light.1, mirror * DIST, Vec3::ZERO, power).expect("checked by parse_light");
    views::render_records(&plane, &Camera::orbit(Vec3::ZERO, 0.0, PITCH, DIST, FOV), &l, w, h)
}

/// Energy and glint count of a method (glints on and off) and the reference under one area
/// light, against the smooth BRDF integrated over the light by quadrature.
fn measure_area(name: &str, f: &Frame, k_on: &Kernel, k_off: &Kernel, k_ref: &Kernel, k_quad: &Kernel) -> Result<AreaResult> {
    let on = channel(&k_on.run(&f.records)?, 1);
    let off = channel(&k_off.run(&f.records)?, 1);
    let rr = k_ref.run(&f.records)?;
    let refv = channel(&rr, 0);
    let quad: Vec<f64> = k_quad.run(&f.records)?.iter().map(|o| f64::from(o[0])).collect();
    let off64: Vec<f64> = off.iter().map(|x| f64::from(*x)).collect();
    let valid = valid_mask(f);
    let hl = metrics::highlight_mask(&quad, &valid, HIGHLIGHT_FRACTION);
    let uv_area: Vec<f32> = f.pixels.iter().map(|p| p.uv_area).collect();
    let (w, h) = (f.width as usize, f.height as usize);
    let (_, glints) = metrics::glint_count(&on, &quad, &hl, &uv_area, w, h, GLINT_THRESHOLD);
    let (_, ref_glints) = metrics::glint_count(&refv, &quad, &hl, &uv_area, w, h, GLINT_THRESHOLD);
    Ok(AreaResult {
        light: name.into(),
        energy: metrics::energy(&on, &quad, &valid),
        energy_vs_smooth_lobe: metrics::energy(&on, &off64, &valid),
        smooth_lobe_vs_quadrature: metrics::energy(&off, &quad, &valid),
        ref_energy: metrics::energy(&refv, &quad, &valid),
        glints_per_uv: glints,
        ref_glints_per_uv: ref_glints,
        glint_ratio: metrics::ratio(glints, ref_glints),
        ref_estimated_pixels: rr.iter().filter(|o| o[3] > 0.5).count() as u64,
    })
}

/// The area-light part of `glints quality` alone, for studying it (issue 20; the
/// `area_glint_counts` probe of tests/quality.rs): for each method (default parameters, matched
/// as in [`run`] after the `--set`-style overrides `sets`, views of `orbit_frames` =
/// `zoom_frames` = 2 for the cell size), the still point-light view's glints per UV² (method,
/// reference) and the [`AreaResult`] of every light.
pub fn area_study(gpu: &std::sync::Arc<glints_render::Gpu>, ids: &[&str], w: u32, h: u32, lights: &[&str], log_density: f64, sets: &[&str]) -> Result<Vec<(String, f64, f64, Vec<AreaResult>)>> {
    let sets = sets.iter().map(|s| parse_set(s)).collect::<Result<Vec<_>>>()?;
    let v = build_views(w, h, 2, 2);
    let areas: Vec<(String, Frame)> = lights.iter().map(|l| -> Result<(String, Frame)> { Ok((l.to_string(), area_view(&parse_light(l)?, w, h))) }).collect::<Result<_>>()?;
    let mut out = Vec::new();
    for id in ids {
        let m = glints_methods::method(id).map_err(|e| anyhow!("area_study: {e}"))?;
        let mut p = m.defaults();
        for (sid, name, val) in &sets {
            if sid == m.id {
                p.set(name, *val).map_err(|e| anyhow!("area_study: {sid}.{name}={val}: {e}"))?;
            }
        }
        let matched = matching::matched(m, &mut p, ALPHA, NDF_BECKMANN, log_density);
        let mat = QMaterial { alpha: matched.alpha, ndf: matched.ndf, f0: F0, seed: SEED };
        let fp = flake_params(&matched, &v);
        let km = Kernel::method(gpu, m, &p, &mat)?;
        let k_off = Kernel::method_glints(gpu, m, &p, &mat, false)?;
        let kr = Kernel::reference(gpu, &mat, &fp)?;
        let k_quad = Kernel::smooth_area(gpu, &mat, &fp)?;
        let smooth = Smooth { dist: if matched.ndf == 1 { Dist::Beckmann } else { Dist::Ggx }, alpha: [f64::from(matched.alpha[0]), f64::from(matched.alpha[1])], f0: f64::from(F0) };
        let f = &v.still_point;
        let s_point = views::smooth_values(f, &smooth);
        let hl = metrics::highlight_mask(&s_point, &valid_mask(f), HIGHLIGHT_FRACTION);
        let uv_area: Vec<f32> = f.pixels.iter().map(|p| p.uv_area).collect();
        let (fw, fh) = (f.width as usize, f.height as usize);
        let (_, pm) = metrics::glint_count(&channel(&km.run(&f.records)?, 1), &s_point, &hl, &uv_area, fw, fh, GLINT_THRESHOLD);
        let (_, pr) = metrics::glint_count(&channel(&kr.run(&f.records)?, 0), &s_point, &hl, &uv_area, fw, fh, GLINT_THRESHOLD);
        let res = areas.iter().map(|(name, f)| measure_area(name, f, &km, &k_off, &kr, &k_quad)).collect::<Result<Vec<_>>>()?;
        out.push((m.id.to_string(), pm, pr, res));
    }
    Ok(out)
}

/// Widest 3-sigma footprint box (UV) of a frame's pixels, per pixel.
fn box_widths(f: &Frame) -> Vec<f64> {
    f.records
        .iter()
        .zip(&f.pixels)
        .filter(|(_, p)| p.valid)
        .map(|(r, _)| {
            let (dx, dy) = ([r.0[0][2], r.0[0][3]], [r.0[1][0], r.0[1][1]]);
            let sx = f64::from(dx[0].hypot(dy[0]));
            let sy = f64::from(dx[1].hypot(dy[1]));
            6.0 * PIXEL_SIGMA * sx.max(sy)
        })
        .filter(|x| x.is_finite() && *x > 0.0)
        .collect()
}

/// The reference's cell and bin sizes for a configuration. Bins: 3 lobe stds (at most a
/// quarter of alpha, so D varies little inside one). Cells: half the median footprint box of
/// the still view, made smaller while a (cell, bin) would hold more than 256 flakes on average
/// at D(0), and larger while the 99.5th percentile footprint over every view would span more
/// than MAX_CELLS - 2 cells (only the cost changes with the cell size: the flakes summed are
/// those inside the footprint either way). The same sizes serve every view of a configuration.
pub fn flake_params(m: &matching::Matched, v: &Views) -> FlakeParams {
    // Without the normal-mapped orbit (the sphere's orbit again, added after the others): the
    // cell size, hence the reference's flakes on every view, stays what it was before it.
    let n_all = v.all().len() - v.orbit_bumpy.len();
    flake_params_of(m, &v.still_point, &v.all()[..n_all])
}

/// [`flake_params`] from the still view `still` and the views `views` the cells must serve.
pub fn flake_params_of(m: &matching::Matched, still: &Frame, views: &[&Frame]) -> FlakeParams {
    let sigma = m.lobe_sigma.max(1e-4);
    let amin = f64::from(m.alpha[0].min(m.alpha[1]));
    let bin = (3.0 * sigma).min(amin / 4.0);
    let mut still = box_widths(still);
    still.sort_by(f64::total_cmp);
    let med = still.get(still.len() / 2).copied().unwrap_or(0.01);
    let mut all: Vec<f64> = views.iter().flat_map(|f| box_widths(f)).collect();
    all.sort_by(f64::total_cmp);
    let wide = all.get((all.len() as f64 * 0.995) as usize).copied().unwrap_or(med);
    let d0 = 1.0 / (std::f64::consts::PI * f64::from(m.alpha[0]) * f64::from(m.alpha[1]));
    let cap = (256.0 / (m.lambda * d0 * bin * bin)).sqrt();
    let cell = (0.5 * med).min(cap).max(wide / f64::from(MAX_CELLS - 2)).max(1e-7);
    FlakeParams { lambda: m.lambda, sigma, cell, bin, pixel_sigma: PIXEL_SIGMA, max_cells: MAX_CELLS }
}

/// Bilinear reprojection of `prev` values into `cur`'s pixels (None where `cur`'s surface
/// point is not visible in `prev`: off screen, or another surface in front).
pub fn reproject(prev: &Frame, prev_v: &[f32], cur: &Frame) -> Vec<Option<f32>> {
    let (w, h) = (prev.width as i64, prev.height as i64);
    cur.pixels
        .iter()
        .map(|p| {
            if !p.valid {
                return None;
            }
            let pos = Vec3::from_array(p.pos);
            let (fx, fy) = prev.camera.project(prev.width, prev.height, pos)?;
            let (x, y) = (fx - 0.5, fy - 0.5);
            let (x0, y0) = (x.floor() as i64, y.floor() as i64);
            if x0 < 0 || y0 < 0 || x0 + 1 >= w || y0 + 1 >= h {
                return None;
            }
            let (tx, ty) = (x - x0 as f32, y - y0 as f32);
            let mut acc = 0.0;
            for (dx, dy, wgt) in [(0, 0, (1.0 - tx) * (1.0 - ty)), (1, 0, tx * (1.0 - ty)), (0, 1, (1.0 - tx) * ty), (1, 1, tx * ty)] {
                let i = ((y0 + dy) * w + x0 + dx) as usize;
                let q = prev.pixels[i];
                if !q.valid || (Vec3::from_array(q.pos) - pos).length() > 3.0 * p.dpos.max(1e-6) {
                    return None;
                }
                acc += wgt * prev_v[i];
            }
            Some(acc)
        })
        .collect()
}

/// One channel (green) of the kernel output: the configurations are grey, so it is the value.
fn channel(out: &[[f32; 4]], k: usize) -> Vec<f32> {
    out.iter().map(|o| o[k]).collect()
}

struct Rendered {
    method: Vec<Vec<f32>>,
    reference: Vec<Vec<f32>>,
    clipped: u64,
    estimated: u64,
}

/// Random-input check: `count` inputs (16 per kernel item), uv, derivatives, angles, alpha and
/// seeds drawn from a hash; returns (non-finite outputs, negative outputs).
pub fn nonfinite_check(gpu: &std::sync::Arc<glints_render::Gpu>, m: &'static MethodInfo, p: &glints_methods::ParamValues, count: u64, progress: &mut dyn FnMut(f64)) -> Result<(u64, u64)> {
    let body = "
fn nf_u(s: ptr<function, u32>) -> f32 { *s = pcg(*s); return u32_to_unit(*s); }
fn nf_dir(s: ptr<function, u32>) -> vec3f {
    // Uniform on the sphere, with 1 in 8 exactly at or just below the horizon (grazing).
    let z = 2.0 * nf_u(s) - 1.0;
    let ph = 2.0 * PI * nf_u(s);
    let r = sqrt(max(1.0 - z * z, 0.0));
    var d = vec3f(r * cos(ph), r * sin(ph), z);
    let k = nf_u(s);
    if k < 0.0625 { d = normalize(vec3f(d.xy, 1e-6)); } else if k < 0.125 { d = normalize(vec3f(d.xy, 0.0)); }
    return d;
}
fn nf_mag(s: ptr<function, u32>) -> f32 {
    // Log-uniform over 1e-9 .. 1e3, random sign, 1 in 16 exactly zero.
    if nf_u(s) < 0.0625 { return 0.0; }
    let m = exp(mix(log(1e-9), log(1e3), nf_u(s)));
    return select(m, -m, nf_u(s) < 0.5);
}
fn probe(i: u32) {
    var bad = 0.0;
    var neg = 0.0;
    for (var k = 0u; k < 16u; k += 1u) {
        var s = pcg(probe_count.y ^ pcg(i * 16u + k));
        var g: GlintSurface;
        g.uv = vec2f(nf_u(&s), nf_u(&s)) * 2000.0 - 1000.0;
        g.duv_dx = vec2f(nf_mag(&s), nf_mag(&s));
        g.duv_dy = vec2f(nf_mag(&s), nf_mag(&s));
        g.pos_obj = vec3f(nf_u(&s), nf_u(&s), nf_u(&s)) * 200.0 - 100.0;
        g.dpos_dx = vec3f(nf_mag(&s), nf_mag(&s), nf_mag(&s));
        g.dpos_dy = vec3f(nf_mag(&s), nf_mag(&s), nf_mag(&s));
        g.view_dist = abs(nf_mag(&s));
        g.seed = pcg(s);
        g.t = vec3f(1.0, 0.0, 0.0);
        g.b = vec3f(0.0, 1.0, 0.0);
        g.n = vec3f(0.0, 0.0, 1.0);
        g.wo = nf_dir(&s);
        let wi = nf_dir(&s);
        let a = vec2f(mix(0.001, 1.0, nf_u(&s)), mix(0.001, 1.0, nf_u(&s)));
        g.dn = vec4f(nf_mag(&s), nf_mag(&s), nf_mag(&s), nf_mag(&s));
        let m = Material(vec3f(nf_u(&s), nf_u(&s), nf_u(&s)), nf_u(&s), a, select(0u, 1u, nf_u(&s) < 0.5), 0u, 0.04, g.seed, 1u, 0u);
        // A normal map's slope covariance (GlintSurface.slope_cov), any sign and size, 0 in 1 of
        // 16 per component (drawn last: the earlier inputs are as before it existed).
        g.slope_cov = vec3f(nf_mag(&s), nf_mag(&s), nf_mag(&s));
        let px = method_prepare(probe_params, g, m);
        let f = method_eval(probe_params, px, m, wi, g.wo);
        let fin = all(f == f) && all(abs(f) < vec3f(3.0e38));
        if !fin { bad += 1.0; } else if any(f < vec3f(0.0)) { neg += 1.0; }
    }
    probe_out[i] = vec4f(bad, neg, 0.0, 0.0);
}
";
    let k = Kernel::custom(gpu, Some((m, p)), body)?;
    let items_per = 1u64 << 16; // 2^16 items x 16 inputs = 2^20 inputs per dispatch
    let items_total = count.div_ceil(16);
    let (mut bad, mut neg) = (0u64, 0u64);
    let mut done = 0u64;
    let mut chunk = 0u32;
    while done < items_total {
        let n = (items_total - done).min(items_per) as u32;
        // The chunk's salt (probe_count.y) makes every chunk draw other inputs.
        let out = k.run_raw_salted(n, (done as u32).wrapping_mul(0x9e37_79b9) ^ chunk)?;
        for o in &out {
            bad += o[0] as u64;
            neg += o[1] as u64;
        }
        done += u64::from(n);
        chunk += 1;
        progress(done as f64 / items_total as f64);
    }
    Ok((bad, neg))
}

fn render_all(km: &Kernel, kr: &Kernel, frames: &[&Frame], progress: &mut dyn FnMut(f64)) -> Result<Rendered> {
    let mut r = Rendered { method: Vec::new(), reference: Vec::new(), clipped: 0, estimated: 0 };
    for (i, f) in frames.iter().enumerate() {
        let om = km.run(&f.records)?;
        let or = kr.run(&f.records)?;
        r.method.push(channel(&om, 1));
        r.clipped += or.iter().filter(|o| o[2] > 0.5).count() as u64;
        r.estimated += or.iter().filter(|o| o[3] > 0.5).count() as u64;
        r.reference.push(channel(&or, 0));
        progress((i + 1) as f64 / frames.len() as f64);
    }
    Ok(r)
}

fn valid_mask(f: &Frame) -> Vec<bool> {
    f.pixels.iter().map(|p| p.valid).collect()
}

/// Every metric of one method (and of its reference) from the rendered views.
/// The smooth BRDF's values of every frame of `Views::all()`, computed on all CPU cores.
pub fn smooth_all(v: &Views, smooth: &Smooth) -> Vec<Vec<f64>> {
    par_map(v.all(), |f| views::smooth_values(f, smooth))
}

fn measure(v: &Views, r: &Rendered, smooth_v: &[Vec<f64>]) -> MetricsOut {
    // Order of frames in Views::all(): still_point, still_dir, pattern, seam, orbit.., zoom..,
    // orbit_sphere.., orbit_model.., orbit_bumpy..
    let (ip, id, ipat, iseam, io, iz) = (0, 1, 2, 3, 4, 4 + v.orbit.len());
    let ios = iz + v.zoom.len();
    let iom = ios + v.orbit_sphere.len();
    let iob = iom + v.orbit_model.len();
    let s_point = smooth_v[ip].clone();
    let s_dir = smooth_v[id].clone();
    let vm_point = valid_mask(&v.still_point);
    let vm_dir = valid_mask(&v.still_dir);
    let hl = metrics::highlight_mask(&s_point, &vm_point, HIGHLIGHT_FRACTION);
    let area: Vec<f32> = v.still_point.pixels.iter().map(|p| p.uv_area).collect();
    let (w, h) = (v.still_point.width as usize, v.still_point.height as usize);
    let one = |vals: &Vec<Vec<f32>>| -> Single {
        let energy_point = metrics::energy(&vals[ip], &s_point, &vm_point);
        let energy_dir = metrics::energy(&vals[id], &s_dir, &vm_dir);
        let contrast = metrics::contrast(&vals[ip], &s_point, &hl);
        let (_, glints) = metrics::glint_count(&vals[ip], &s_point, &hl, &area, w, h, GLINT_THRESHOLD);
        let orbit_flicker = |frames: &[Frame], first: usize| {
            let changes: Vec<f64> = (1..frames.len()).map(|k| metrics::frame_change(&vals[first + k], &reproject(&frames[k - 1], &vals[first + k - 1], &frames[k]))).collect();
            metrics::flicker(&changes)
        };
        let flicker = orbit_flicker(&v.orbit, io);
        let flicker_sphere = orbit_flicker(&v.orbit_sphere, ios);
        let flicker_model = orbit_flicker(&v.orbit_model, iom);
        let flicker_normal_map = orbit_flicker(&v.orbit_bumpy, iob);
        let mut means = Vec::new();
        let mut contrasts = Vec::new();
        for (k, f) in v.zoom.iter().enumerate() {
            let s = &smooth_v[iz + k];
            let centre: Vec<bool> = f.pixels.iter().enumerate().map(|(i, p)| p.valid && (w / 4..3 * w / 4).contains(&(i % w)) && (h / 4..3 * h / 4).contains(&(i / w))).collect();
            let region = metrics::highlight_mask(s, &centre, HIGHLIGHT_FRACTION);
            means.push(metrics::energy(&vals[iz + k], s, &region));
            contrasts.push(metrics::contrast(&vals[iz + k], s, &region));
        }
        let zoom_jump = metrics::largest_jump(&[means.clone(), contrasts.clone()]);
        let periodicity = metrics::periodicity(&vals[ipat], &valid_mask(&v.pattern), v.pattern.width as usize, v.pattern.height as usize, 8, 3.0, 2);
        let (near, away) = views::seam_masks(&v.seam, 1, 4);
        let seam = seam_ratio_floored(&vals[iseam], &smooth_v[iseam], &near, &away);
        let top_energy = metrics::top_energy_fraction(&vals[ip], &vm_point, TOP_FRACTION);
        let peak = metrics::peak_to_smooth(&vals[ip], &s_point, &vm_point);
        let pct = metrics::normalized_percentiles(&vals[ip], &s_point, &hl, &[0.99, 0.999]);
        Single { energy_point, energy_dir, contrast, glints, flicker, flicker_sphere, flicker_model, flicker_normal_map, zoom_jump, zoom_means: means, zoom_contrasts: contrasts, periodicity, seam, seam_pixels: near.iter().filter(|x| **x).count(), top_energy, peak, p99: pct[0], p999: pct[1] }
    };
    MetricsOut { m: one(&r.method), r: one(&r.reference) }
}

/// Seam ratio with an error floor of SEAM_FLOOR of the smooth value per pixel.
fn seam_ratio_floored(v: &[f32], s: &[f64], near: &[bool], away: &[bool]) -> f64 {
    let err = |m: &[bool]| {
        let (mut a, mut b) = (0.0, 0.0);
        for i in 0..v.len() {
            if m[i] {
                a += (f64::from(v[i]) - s[i]).abs() + SEAM_FLOOR * s[i];
                b += s[i];
            }
        }
        if b > 0.0 { a / b } else { f64::NAN }
    };
    err(near) / err(away)
}

struct Single {
    energy_point: f64,
    energy_dir: f64,
    contrast: f64,
    glints: f64,
    flicker: f64,
    flicker_sphere: f64,
    flicker_model: f64,
    flicker_normal_map: f64,
    zoom_jump: f64,
    zoom_means: Vec<f64>,
    zoom_contrasts: Vec<f64>,
    periodicity: f64,
    seam: f64,
    seam_pixels: usize,
    top_energy: f64,
    peak: f64,
    p99: f64,
    p999: f64,
}

struct MetricsOut {
    m: Single,
    r: Single,
}

/// A simple progress bar on stderr.
struct Progress {
    start: Instant,
    total: usize,
}

impl Progress {
    fn show(&self, step: usize, frac: f64, what: &str) {
        let done = (step as f64 + frac.clamp(0.0, 1.0)) / self.total.max(1) as f64;
        let width = 40;
        let filled = ((done * width as f64) as usize).min(width);
        let el = self.start.elapsed().as_secs_f64();
        let eta = if done > 0.01 { format!(", ETA {:.0}s", el / done * (1.0 - done)) } else { String::new() };
        eprint!("\r\x1b[2K[{}{}] {:.0}% {what} ({el:.0}s{eta})", "#".repeat(filled), "-".repeat(width - filled), 100.0 * done);
        let _ = std::io::stderr().flush();
    }
}

/// The methods of these options, in registry order.
pub fn plan(a: &QualityArgs) -> Result<Vec<&'static MethodInfo>> {
    crate::bench::parse_size(&a.size).map_err(|e| anyhow!("{e}"))?;
    if !a.log_density.is_finite() || !(0.0..=30.0).contains(&a.log_density) {
        return Err(anyhow!("--log-density {}: give a natural log of flakes per unit UV area in [0, 30] (the reference enumerates flakes; 16 is the default)", a.log_density));
    }
    if !(a.alpha.is_finite() && a.alpha > 0.0 && a.alpha <= 1.0) {
        return Err(anyhow!("--alpha {}: give a microfacet alpha in (0, 1] (0.5 is the default configuration)", a.alpha));
    }
    if a.nonfinite_inputs == 0 {
        return Err(anyhow!("--nonfinite-inputs 0: give at least 1 (SPEC §5 asks for 10000000)"));
    }
    if a.orbit_frames < 2 || a.zoom_frames < 2 {
        return Err(anyhow!("--orbit-frames and --zoom-frames need at least 2 frames (they measure frame-to-frame change)"));
    }
    for l in &a.light {
        parse_light(l)?;
    }
    for s in &a.set {
        parse_set(s)?;
    }
    for e in &a.env {
        envq::parse_env(e)?;
    }
    if a.env_only && a.env.is_empty() {
        return Err(anyhow!("--env-only measures the --env environments: give at least one, e.g. --env sky"));
    }
    let ms: Vec<&'static MethodInfo> = if a.methods.is_empty() {
        glints_methods::methods().iter().collect()
    } else {
        a.methods.iter().map(|id| glints_methods::method(id.trim()).map_err(|e| anyhow!("--methods: {e}"))).collect::<Result<_>>()?
    };
    for s in &a.set {
        let (id, _, _) = parse_set(s)?;
        if !ms.iter().any(|m| m.id == id) {
            return Err(anyhow!("--set `{s}`: {id} is not measured in this run (add it to --methods)"));
        }
    }
    Ok(ms)
}

/// The smooth lobe a cache of smooth-BRDF images is for: NDF and alpha.
type SmoothKey = (Dist, [f32; 2]);

/// Runs `glints quality`.
pub fn run(r: &Renderer, a: &QualityArgs, command: &str) -> Result<QualityFile> {
    let ms = plan(a)?;
    let (w, h) = crate::bench::parse_size(&a.size)?;
    glints_render::renderer::check_size(&r.gpu, w, h)?;
    if let Some(rp) = &a.report {
        glints_render::output::check_out_dir(rp)?;
    }
    glints_render::output::check_out_dir(&a.json)?;
    if a.env_only {
        return run_env_only(r, a, &ms, command, w, h);
    }
    let start = Instant::now();
    let prog = Progress { start, total: 1 + 2 * ms.len() };
    prog.show(0, 0.0, "rasterizing the views");
    let v = build_views(w, h, a.orbit_frames, a.zoom_frames);
    let frames = v.all();
    let area_views: Vec<(String, Frame)> = a.light.iter().map(|l| -> Result<(String, Frame)> { Ok((l.trim().to_string(), area_view(&parse_light(l)?, w, h))) }).collect::<Result<_>>()?;
    let out_dir = a.report.as_ref().and_then(|p| p.parent().map(|d| d.to_path_buf())).unwrap_or_else(|| a.json.parent().map(|d| d.to_path_buf()).unwrap_or_default());
    let stem = a.report.as_ref().or(Some(&a.json)).and_then(|p| p.file_stem()).map(|s| s.to_string_lossy().to_string()).unwrap_or_else(|| "quality".into());
    let mut results = Vec::new();
    let mut smooth_cache: Option<(SmoothKey, Vec<Vec<f64>>)> = None;
    let envs = if a.env.is_empty() { Vec::new() } else {
        prog.show(0, 0.0, "preparing the environments");
        envq::setup(r, &a.env)?
    };
    let mut env_results = Vec::new();
    for (k, m) in ms.iter().enumerate() {
        let (p, matched, mat) = configure(m, a)?;
        let fp = flake_params(&matched, &v);
        let smooth = Smooth { dist: if matched.ndf == 1 { Dist::Beckmann } else { Dist::Ggx }, alpha: [f64::from(matched.alpha[0]), f64::from(matched.alpha[1])], f0: f64::from(F0) };
        let step = 1 + 2 * k;
        prog.show(step, 0.0, &format!("{}: compiling", m.id));
        let km = Kernel::method(&r.gpu, m, &p, &mat).with_context(|| format!("method {}", m.id))?;
        let kr = Kernel::reference(&r.gpu, &mat, &fp).context("the reference kernel")?;
        let rendered = render_all(&km, &kr, &frames, &mut |f| prog.show(step, f, &format!("{}: views and reference", m.id)))?;
        let (bad, neg) = nonfinite_check(&r.gpu, m, &p, a.nonfinite_inputs, &mut |f| prog.show(step + 1, f, &format!("{}: {} random inputs", m.id, a.nonfinite_inputs)))?;
        // All methods usually share one smooth BRDF: computed once per distinct (NDF, alpha).
        let key = (smooth.dist, matched.alpha);
        if smooth_cache.as_ref().is_none_or(|(k, _)| *k != key) {
            prog.show(step, 1.0, &format!("{}: smooth BRDF", m.id));
            smooth_cache = Some((key, smooth_all(&v, &smooth)));
        }
        let sv = &smooth_cache.as_ref().map(|c| &c.1).expect("just filled");
        let mo = measure(&v, &rendered, sv);
        let area = if area_views.is_empty() {
            Vec::new()
        } else {
            prog.show(step, 1.0, &format!("{}: area lights", m.id));
            let k_off = Kernel::method_glints(&r.gpu, m, &p, &mat, false).with_context(|| format!("method {} (glints off)", m.id))?;
            let k_quad = Kernel::smooth_area(&r.gpu, &mat, &fp).context("the smooth area-light kernel")?;
            area_views.iter().map(|(name, f)| measure_area(name, f, &km, &k_off, &kr, &k_quad)).collect::<Result<Vec<_>>>()?
        };
        if !envs.is_empty() {
            prog.show(step, 1.0, &format!("{}: environments", m.id));
            env_results.extend(measure_envs(r, m, &p, &matched, &mat, &envs, &v.orbit)?);
        }
        let grid = report::grid_png(&out_dir, &stem, m.id, &v, &rendered.method, &rendered.reference, sv)?;
        results.push(MethodResult {
            method: m.id.into(),
            params: m.table.iter().map(|d| (d.name.to_string(), p.get(d.name).unwrap_or(f64::NAN))).collect(),
            reference: fp,
            energy_point: mo.m.energy_point,
            energy_directional: mo.m.energy_dir,
            ref_energy_point: mo.r.energy_point,
            ref_energy_directional: mo.r.energy_dir,
            contrast: mo.m.contrast,
            ref_contrast: mo.r.contrast,
            contrast_ratio: metrics::ratio(mo.m.contrast, mo.r.contrast),
            glints_per_uv: mo.m.glints,
            ref_glints_per_uv: mo.r.glints,
            glint_ratio: metrics::ratio(mo.m.glints, mo.r.glints),
            flicker: mo.m.flicker,
            ref_flicker: mo.r.flicker,
            flicker_ratio: metrics::ratio(mo.m.flicker, mo.r.flicker),
            flicker_sphere: mo.m.flicker_sphere,
            ref_flicker_sphere: mo.r.flicker_sphere,
            flicker_sphere_ratio: metrics::ratio(mo.m.flicker_sphere, mo.r.flicker_sphere),
            flicker_model: mo.m.flicker_model,
            ref_flicker_model: mo.r.flicker_model,
            flicker_model_ratio: metrics::ratio(mo.m.flicker_model, mo.r.flicker_model),
            flicker_normal_map: mo.m.flicker_normal_map,
            ref_flicker_normal_map: mo.r.flicker_normal_map,
            flicker_normal_map_ratio: metrics::ratio(mo.m.flicker_normal_map, mo.r.flicker_normal_map),
            zoom_jump: mo.m.zoom_jump,
            ref_zoom_jump: mo.r.zoom_jump,
            zoom_ratio: metrics::ratio(mo.m.zoom_jump, mo.r.zoom_jump),
            zoom_series: v.zoom_dist.iter().zip(mo.m.zoom_means.iter().zip(&mo.r.zoom_means)).map(|(d, (a, b))| (*d, *a, *b)).collect(),
            zoom_contrast_series: v.zoom_dist.iter().zip(mo.m.zoom_contrasts.iter().zip(&mo.r.zoom_contrasts)).map(|(d, (a, b))| (*d, *a, *b)).collect(),
            periodicity: mo.m.periodicity,
            ref_periodicity: mo.r.periodicity,
            seam: mo.m.seam,
            ref_seam: mo.r.seam,
            seam_ratio: metrics::ratio(mo.m.seam, mo.r.seam),
            seam_pixels: mo.m.seam_pixels,
            top_energy: mo.m.top_energy,
            ref_top_energy: mo.r.top_energy,
            peak_to_smooth: mo.m.peak,
            ref_peak_to_smooth: mo.r.peak,
            hl_p99: mo.m.p99,
            ref_hl_p99: mo.r.p99,
            hl_p999: mo.m.p999,
            ref_hl_p999: mo.r.p999,
            nonfinite: bad,
            negative: neg,
            nonfinite_inputs: a.nonfinite_inputs.div_ceil(16) * 16,
            ref_clipped_pixels: rendered.clipped,
            ref_estimated_pixels: rendered.estimated,
            pixels: frames.iter().map(|f| f.pixels.len() as u64).sum(),
            grid,
            matched,
            area,
        });
    }
    eprintln!("\r\x1b[2K{} methods measured in {:.0}s", ms.len(), start.elapsed().as_secs_f64());
    let file = QualityFile::of_run(r, a, command, [w, h], (v.orbit.len(), v.zoom.len()), start, results, env_results);
    write_file(file, a)
}

/// The method's parameters for the run's configuration (`--set` applied, then matched), what
/// the reference matches, and the base material.
fn configure(m: &'static MethodInfo, a: &QualityArgs) -> Result<(ParamValues, matching::Matched, QMaterial)> {
    let mut p = m.defaults();
    for (id, name, val) in a.set.iter().map(|s| parse_set(s)).collect::<Result<Vec<_>>>()? {
        if id == m.id {
            p.set(&name, val).map_err(|e| anyhow!("--set {id}.{name}={val}: {e}"))?;
        }
    }
    let matched = matching::matched(m, &mut p, a.alpha, NDF_BECKMANN, a.log_density);
    let mat = QMaterial { alpha: matched.alpha, ndf: matched.ndf, f0: F0, seed: SEED };
    Ok((p, matched, mat))
}

/// The plane's slow orbit of `build_views` alone (frame 0 the still view): the views under
/// an environment.
pub fn plane_orbit(w: u32, h: u32, frames: usize) -> Vec<Frame> {
    let plane = views::big_plane(8.0, 0.5);
    let p = PITCH.to_radians();
    let point = Light::Point { pos: Vec3::new(0.0, p.sin(), -p.cos()) * DIST, intensity: DIST * DIST };
    par_map((0..frames.max(2)).collect(), |k| views::render_records(&plane, &Camera::orbit(Vec3::ZERO, 0.15 * k as f32, PITCH, DIST, FOV), &point, w, h))
}

/// One method under every environment of the run, on the plane's orbit `orbit`. The reference's
/// cells are chosen for these frames alone (`flake_params_of`), so a full run and an
/// `--env-only` run measure the same flakes.
fn measure_envs(r: &Renderer, m: &'static MethodInfo, p: &ParamValues, matched: &matching::Matched, mat: &QMaterial, envs: &[envq::EnvSetup], orbit: &[Frame]) -> Result<Vec<envq::EnvResult>> {
    let frames: Vec<&Frame> = orbit.iter().collect();
    let fp = flake_params_of(matched, &orbit[0], &frames);
    envs.iter().map(|e| envq::measure(&r.gpu, m, p, mat, &fp, e, orbit)).collect()
}

/// `glints quality --env-only`: the environments alone.
fn run_env_only(r: &Renderer, a: &QualityArgs, ms: &[&'static MethodInfo], command: &str, w: u32, h: u32) -> Result<QualityFile> {
    let start = Instant::now();
    let prog = Progress { start, total: 1 + ms.len() };
    prog.show(0, 0.0, "rasterizing the orbit, preparing the environments");
    let orbit = plane_orbit(w, h, a.orbit_frames);
    let envs = envq::setup(r, &a.env)?;
    let mut env_results = Vec::new();
    for (k, m) in ms.iter().enumerate() {
        prog.show(1 + k, 0.0, &format!("{}: environments", m.id));
        let (p, matched, mat) = configure(m, a)?;
        env_results.extend(measure_envs(r, m, &p, &matched, &mat, &envs, &orbit)?);
    }
    eprintln!("\r\x1b[2K{} methods measured under {} environments in {:.0}s", ms.len(), envs.len(), start.elapsed().as_secs_f64());
    let file = QualityFile::of_run(r, a, command, [w, h], (orbit.len(), 0), start, Vec::new(), env_results);
    write_file(file, a)
}

/// Writes the JSON (and the report) of a run.
fn write_file(file: QualityFile, a: &QualityArgs) -> Result<QualityFile> {
    let (w, h) = (file.size[0], file.size[1]);
    glints_render::output::write_bytes_atomic(&a.json, serde_json::to_string_pretty(&file)?.as_bytes())?;
    glints_methods::outln!("wrote {} ({} methods, {}x{}, {})", a.json.display(), file.results.len(), w, h, file.adapter.name);
    if let Some(rp) = &a.report {
        let n = report::write(&file, rp)?;
        glints_methods::outln!("wrote {} with {n} images", rp.display());
    }
    Ok(file)
}

/// `glints quality`'s zoom sweep alone (the `zoom_jump` metric and its region means), for one
/// method with its parameters adjusted by `adjust` after the configuration's matching: what the
/// hybrid's no-pop check (issue 24) compares between a near method and its hybrid.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ZoomSweep {
    pub method: String,
    /// Camera distance of each zoom frame (units).
    pub dist: Vec<f64>,
    /// Region mean over the smooth BRDF, per frame: method and reference.
    pub means: Vec<f64>,
    pub ref_means: Vec<f64>,
    /// Region contrast (std/mean of radiance over the smooth BRDF), per frame: method and reference.
    pub contrasts: Vec<f64>,
    pub ref_contrasts: Vec<f64>,
    /// Mean UV area of one pixel in the region, per frame (UV²): the band's measure is the
    /// density times it.
    pub region_uv_area: Vec<f64>,
    /// The zoom jump (largest relative change of region mean or contrast between consecutive
    /// frames) of the method and of the reference.
    pub zoom_jump: f64,
    pub ref_zoom_jump: f64,
    /// The method's parameter values used (table order).
    pub params: Vec<(String, f64)>,
}

/// Runs the zoom sweep of `glints quality` (`frames` frames from 2 to 5 units, `w` x `h`) for
/// method `m` at `log_density`, its parameters matched as `glints quality` matches them, then
/// changed by `adjust` (which sees the region's UV area per pixel of every frame).
pub fn zoom_sweep(r: &Renderer, m: &'static MethodInfo, w: u32, h: u32, frames: usize, log_density: f64, adjust: &dyn Fn(&mut ParamValues, &[f64]) -> Result<()>) -> Result<ZoomSweep> {
    if frames < 2 {
        return Err(anyhow!("zoom sweep: {frames} frames; give at least 2 (it measures frame-to-frame change)"));
    }
    glints_render::renderer::check_size(&r.gpu, w, h)?;
    let v = build_views(w, h, 2, frames);
    let mut p = m.defaults();
    let matched = matching::matched(m, &mut p, ALPHA, NDF_BECKMANN, log_density);
    let mat = QMaterial { alpha: matched.alpha, ndf: matched.ndf, f0: F0, seed: SEED };
    let fp = flake_params(&matched, &v);
    let smooth = Smooth { dist: if matched.ndf == 1 { Dist::Beckmann } else { Dist::Ggx }, alpha: [f64::from(matched.alpha[0]), f64::from(matched.alpha[1])], f0: f64::from(F0) };
    let (wu, hu) = (w as usize, h as usize);
    let regions: Vec<(Vec<f64>, Vec<bool>)> = v
        .zoom
        .iter()
        .map(|f| {
            let s = views::smooth_values(f, &smooth);
            let centre: Vec<bool> = f.pixels.iter().enumerate().map(|(i, p)| p.valid && (wu / 4..3 * wu / 4).contains(&(i % wu)) && (hu / 4..3 * hu / 4).contains(&(i / wu))).collect();
            let region = metrics::highlight_mask(&s, &centre, HIGHLIGHT_FRACTION);
            (s, region)
        })
        .collect();
    let uv_area: Vec<f64> = v
        .zoom
        .iter()
        .zip(&regions)
        .map(|(f, (_, reg))| {
            let (a, n) = f.pixels.iter().zip(reg).filter(|(_, r)| **r).fold((0.0, 0usize), |(a, n), (p, _)| (a + f64::from(p.uv_area), n + 1));
            if n > 0 { a / n as f64 } else { f64::NAN }
        })
        .collect();
    adjust(&mut p, &uv_area)?;
    let km = Kernel::method(&r.gpu, m, &p, &mat).with_context(|| format!("method {}", m.id))?;
    let kr = Kernel::reference(&r.gpu, &mat, &fp).context("the reference kernel")?;
    let zf: Vec<&Frame> = v.zoom.iter().collect();
    let rendered = render_all(&km, &kr, &zf, &mut |_| {})?;
    let series = |vals: &Vec<Vec<f32>>| {
        let (mut means, mut contrasts) = (Vec::new(), Vec::new());
        for (k, (s, region)) in regions.iter().enumerate() {
            means.push(metrics::energy(&vals[k], s, region));
            contrasts.push(metrics::contrast(&vals[k], s, region));
        }
        let jump = metrics::largest_jump(&[means.clone(), contrasts.clone()]);
        (means, contrasts, jump)
    };
    let (means, contrasts, zoom_jump) = series(&rendered.method);
    let (ref_means, ref_contrasts, ref_zoom_jump) = series(&rendered.reference);
    Ok(ZoomSweep {
        method: m.id.into(),
        dist: v.zoom_dist.clone(),
        means,
        ref_means,
        contrasts,
        ref_contrasts,
        region_uv_area: uv_area,
        zoom_jump,
        ref_zoom_jump,
        params: m.table.iter().map(|d| (d.name.to_string(), p.get(d.name).unwrap_or(f64::NAN))).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reprojection_follows_the_surface() {
        // A view-independent value (the surface's u coordinate) reprojected from orbit frame 0
        // into frame 3 (0.45 degrees of yaw, about half a pixel of motion at 64 px) must equal frame 3's own u:
        // bilinear interpolation of a function linear on the plane is exact up to perspective
        // (a few thousandths of a pixel's UV step here). Would catch a wrong projection (y flip,
        // half-pixel offset, aspect) or a wrong camera basis.
        let v = build_views(64, 48, 4, 2);
        let (a, b) = (&v.orbit[0], &v.orbit[3]);
        let ua: Vec<f32> = a.pixels.iter().map(|p| p.uv[0]).collect();
        let r = reproject(a, &ua, b);
        let mut n = 0;
        for (p, q) in b.pixels.iter().zip(&r) {
            if let Some(u) = q {
                assert!((u - p.uv[0]).abs() < 0.05 * p.duv, "reprojected u {u} vs {} (pixel step {})", p.uv[0], p.duv);
                n += 1;
            }
        }
        assert!(n > 64 * 48 * 3 / 4, "only {n} pixels reprojected");
        // The same frame onto itself is the identity.
        let same = reproject(a, &ua, a);
        assert!(same.iter().zip(&ua).all(|(s, u)| s.is_none_or(|s| (s - u).abs() < 1e-4 * (1.0 + u.abs()))));
    }

    #[test]
    fn plane_views_cover_the_image_and_derivatives_match_neighbours() {
        // Every pixel of the plane views sees the plane, and duv_dx is the UV step to the right
        // neighbour (same plane): catches a rasterizer that misses pixels or wrong derivatives.
        let v = build_views(32, 32, 2, 2);
        for f in [&v.still_point, &v.pattern, v.zoom.last().unwrap()] {
            assert!(f.pixels.iter().all(|p| p.valid));
            for y in 0..32 {
                for x in 0..31 {
                    let (p, q) = (f.pixels[y * 32 + x], f.pixels[y * 32 + x + 1]);
                    let d = f.records[y * 32 + x].0[0];
                    let (du, dv) = (q.uv[0] - p.uv[0], q.uv[1] - p.uv[1]);
                    assert!((du - d[2]).abs() < 1e-4 && (dv - d[3]).abs() < 1e-4, "({x},{y}): step {du},{dv} vs derivative {},{}", d[2], d[3]);
                }
            }
        }
    }
}
