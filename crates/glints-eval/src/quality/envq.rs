//! `glints quality --env` (issue 21): every measured method and the explicit-flake reference
//! under an environment, on the still plane view and its slow orbit. The method runs its
//! environment shading as the renderer does (`env_shade`: the split sum of its smooth lobe,
//! times its glint factor where it has an environment entry point), with the renderer's
//! environment textures (`EnvGpu`: prefiltered radiance, DFG, filtered region maps); the
//! reference sums mirror flakes reflecting the procedural sky exactly (reference.wgsl "under
//! the environment"); both are divided by the smooth BRDF integrated over the environment
//! exactly (`Kernel::smooth_env`). Definitions: docs/quality-method.md "Under an environment".

use super::kernel::{self, FlakeParams, Kernel, QEnv, QMaterial};
use super::views::Frame;
use super::{GLINT_THRESHOLD, HIGHLIGHT_FRACTION, metrics, reproject};
use anyhow::{Context, Result, anyhow};
use glints_methods::{MethodInfo, ParamValues};
use glints_render::Renderer;
use glints_render::env::{EnvSource, Environment, Sky};
use glints_render::env_gpu::{EnvGpu, EnvInfoGpu};
use serde::{Deserialize, Serialize};

/// Azimuth (degrees, from +z toward +x) of the still plane view's mirror direction: the camera
/// looks from +z (`Camera::orbit` at yaw 0), so its mirror direction points toward -z.
pub const MIRROR_AZIMUTH_DEG: f32 = 180.0;

/// One `--env` spec: `sky` (the default procedural sky with its 0.53° sun, what `glints bench
/// --env sky` adds), `sky-nosun` (the same sky without the sun), `sun-only` (the sun on a black
/// sky); `@D` after it sets the sun's diameter in degrees. The environment is turned about +y
/// so that the sun's azimuth is the still view's mirror direction (the sun's highlight is in
/// view; its elevation, 35°, is 5° below the mirror direction's 40°).
pub fn parse_env(spec: &str) -> Result<Environment> {
    let bad = || anyhow!("--env `{spec}`: give sky, sky-nosun or sun-only, optionally @DIAMETER of the sun in degrees in [0.1, 20] (e.g. --env sky,sky@2,sun-only)");
    let (kind, diam) = match spec.trim().split_once('@') {
        Some((k, d)) => (k.trim(), Some(d.trim().parse::<f32>().map_err(|_| bad())?)),
        None => (spec.trim(), None),
    };
    let mut sky = Sky::default();
    match kind {
        "sky" => {}
        "sky-nosun" => sky.sun = glam::Vec3::ZERO,
        "sun-only" => {
            sky.zenith = glam::Vec3::ZERO;
            sky.horizon = glam::Vec3::ZERO;
            sky.ground = glam::Vec3::ZERO;
        }
        _ => return Err(bad()),
    }
    if let Some(d) = diam {
        if !(d.is_finite() && (0.1..=20.0).contains(&d)) {
            return Err(bad());
        }
        sky.sun_diameter_deg = d;
    }
    let e = Environment { source: EnvSource::Sky(sky), rotation_deg: MIRROR_AZIMUTH_DEG - sky.sun_azimuth_deg, background: false, ..Environment::default() };
    e.validate().map_err(|m| anyhow!("--env `{spec}`: {m}"))?;
    Ok(e)
}

/// One method under one `--env` environment (still plane view and its slow orbit).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EnvResult {
    pub method: String,
    /// The `--env` spec.
    pub env: String,
    /// Σ method (glints on) / Σ the smooth BRDF integrated over the environment exactly.
    pub energy: f64,
    /// Σ method (glints on) / Σ its own glints-off result (its smooth lobe by the split sum).
    pub energy_vs_smooth_lobe: f64,
    /// Σ glints-off / Σ exact: the split sum's own error (`none`: the smooth control).
    pub smooth_lobe_vs_exact: f64,
    /// Σ reference / Σ exact.
    pub ref_energy: f64,
    /// Glints per unit UV area of the highlight (value over 4× the smooth value: the method's
    /// over its split sum, the reference's over the exact integral).
    pub glints_per_uv: f64,
    pub ref_glints_per_uv: f64,
    pub glint_ratio: f64,
    /// Flicker of the slow orbit (the plane's, 0.15° of yaw per frame, the environment fixed).
    pub flicker: f64,
    pub ref_flicker: f64,
    pub flicker_ratio: f64,
    /// Mean over the still view's pixels of the reference's flakes that reflect the sun.
    pub ref_sun_flakes_per_pixel: f64,
    /// Reference pixels (all orbit frames) estimated from a subset of their flakes / clipped.
    pub ref_estimated_pixels: u64,
    pub ref_clipped_pixels: u64,
    /// The environment reference's flake parameters (its normal bins: `kernel::env_flake_params`).
    pub reference: FlakeParams,
}

/// The environments of a run, made once (the GPU textures with the region maps, which any
/// method may read) and shared by every method.
pub struct EnvSetup {
    pub spec: String,
    pub gpu: EnvGpu,
    pub info: EnvInfoGpu,
    pub q: QEnv,
}

/// Parses and uploads every `--env` environment.
pub fn setup(r: &Renderer, specs: &[String]) -> Result<Vec<EnvSetup>> {
    specs
        .iter()
        .map(|spec| {
            let e = parse_env(spec)?;
            let q = QEnv::of(&e)?;
            let gpu = EnvGpu::new(&r.gpu, &e, true).map_err(|x| anyhow!("--env `{spec}`: {x}"))?;
            let info = gpu.info(Some(&e));
            Ok(EnvSetup { spec: spec.trim().to_string(), gpu, info, q })
        })
        .collect()
}

/// One channel (green) of kernel outputs.
fn green(out: &[[f32; 4]], k: usize) -> Vec<f32> {
    out.iter().map(|o| o[k]).collect()
}

/// Method `m` (parameters `p`, material `mat`) and the reference (`fp`: the configuration's
/// flake parameters) under `env`, on the orbit frames `orbit` (frame 0 the still view).
pub fn measure(gpu: &std::sync::Arc<glints_render::Gpu>, m: &'static MethodInfo, p: &ParamValues, mat: &QMaterial, fp: &FlakeParams, env: &EnvSetup, orbit: &[Frame]) -> Result<EnvResult> {
    if orbit.len() < 2 {
        return Err(anyhow!("the environment views need at least 2 orbit frames (flicker)"));
    }
    let efp = kernel::env_flake_params(mat, fp);
    let k_on = Kernel::method_env(gpu, m, p, mat, true, &env.gpu, &env.info).with_context(|| format!("{} under {}", m.id, env.spec))?;
    let k_off = Kernel::method_env(gpu, m, p, mat, false, &env.gpu, &env.info).with_context(|| format!("{} (glints off) under {}", m.id, env.spec))?;
    let k_ref = Kernel::reference_env(gpu, mat, &efp, &env.q).context("the environment reference kernel")?;
    let k_smooth = Kernel::smooth_env(gpu, mat, &efp, &env.q).context("the exact environment integral kernel")?;
    let f0 = &orbit[0];
    let valid: Vec<bool> = f0.pixels.iter().map(|q| q.valid).collect();
    let exact: Vec<f64> = k_smooth.run(&f0.records)?.iter().map(|o| f64::from(o[0])).collect();
    let off: Vec<f64> = green(&k_off.run(&f0.records)?, 1).iter().map(|x| f64::from(*x)).collect();
    let (mut on, mut refs) = (Vec::new(), Vec::new());
    let (mut est, mut clip, mut sun_flakes) = (0u64, 0u64, 0.0);
    for (k, f) in orbit.iter().enumerate() {
        on.push(green(&k_on.run(&f.records)?, 1));
        let rr = k_ref.run(&f.records)?;
        est += rr.iter().filter(|o| o[3] > 0.5).count() as u64;
        clip += rr.iter().filter(|o| o[2] > 0.5).count() as u64;
        if k == 0 {
            let n = valid.iter().filter(|v| **v).count().max(1);
            sun_flakes = rr.iter().zip(&valid).filter(|(_, v)| **v).map(|(o, _)| f64::from(o[1])).sum::<f64>() / n as f64;
        }
        refs.push(green(&rr, 0));
    }
    let hl = metrics::highlight_mask(&exact, &valid, HIGHLIGHT_FRACTION);
    let uv_area: Vec<f32> = f0.pixels.iter().map(|q| q.uv_area).collect();
    let (w, h) = (f0.width as usize, f0.height as usize);
    let (_, glints) = metrics::glint_count(&on[0], &off, &hl, &uv_area, w, h, GLINT_THRESHOLD);
    let (_, ref_glints) = metrics::glint_count(&refs[0], &exact, &hl, &uv_area, w, h, GLINT_THRESHOLD);
    let flicker = |vals: &Vec<Vec<f32>>| {
        let changes: Vec<f64> = (1..orbit.len()).map(|k| metrics::frame_change(&vals[k], &reproject(&orbit[k - 1], &vals[k - 1], &orbit[k]))).collect();
        metrics::flicker(&changes)
    };
    let off32: Vec<f32> = off.iter().map(|x| *x as f32).collect();
    let (fl, rfl) = (flicker(&on), flicker(&refs));
    Ok(EnvResult {
        method: m.id.into(),
        env: env.spec.clone(),
        energy: metrics::energy(&on[0], &exact, &valid),
        energy_vs_smooth_lobe: metrics::energy(&on[0], &off, &valid),
        smooth_lobe_vs_exact: metrics::energy(&off32, &exact, &valid),
        ref_energy: metrics::energy(&refs[0], &exact, &valid),
        glints_per_uv: glints,
        ref_glints_per_uv: ref_glints,
        glint_ratio: metrics::ratio(glints, ref_glints),
        flicker: fl,
        ref_flicker: rfl,
        flicker_ratio: metrics::ratio(fl, rfl),
        ref_sun_flakes_per_pixel: sun_flakes,
        ref_estimated_pixels: est,
        ref_clipped_pixels: clip,
        reference: efp,
    })
}
