//! GPU kernels of `glints quality`: a method (through its `prepare`/`eval` contract) or the
//! explicit-flake reference (`reference.wgsl`), evaluated over per-pixel surface records.
//! Like `glints_render::probe`, but compiled once and dispatched many times (one pipeline per
//! method and configuration, one dispatch per frame), with the method's textures bound exactly
//! as the renderer binds them (`glints_render::resources`).

use crate::quality::views::{RECORD_VEC4, Record};
use anyhow::{Result, anyhow};
use glints_methods::{MethodInfo, ParamValues};
use glints_render::Gpu;
use glints_render::probe::{ENTRY, HARNESS, PARAMS_DECL, ProbeKernel};

pub const REFERENCE_WGSL: &str = include_str!("reference.wgsl");

/// Unpacks record `i` into `s` (GlintSurface), `wi`, `wo`, `e` (irradiance) and `valid`.
const READ_RECORD: &str = "
fn read_record(i: u32, s: ptr<function, GlintSurface>, wi: ptr<function, vec3f>, e: ptr<function, f32>) -> bool {
    let base = RECORD_VEC4 * i;
    let r0 = probe_in[base];
    let r1 = probe_in[base + 1u];
    let r2 = probe_in[base + 2u];
    (*s).uv = r0.xy;
    (*s).duv_dx = r0.zw;
    (*s).duv_dy = r1.xy;
    (*s).view_dist = r1.z;
    (*s).pos_obj = r2.xyz;
    (*e) = r2.w;
    (*s).dpos_dx = probe_in[base + 3u].xyz;
    (*s).dpos_dy = probe_in[base + 4u].xyz;
    (*s).t = probe_in[base + 5u].xyz;
    (*s).b = probe_in[base + 6u].xyz;
    (*s).n = probe_in[base + 7u].xyz;
    (*s).wo = probe_in[base + 8u].xyz;
    (*wi) = probe_in[base + 9u].xyz;
    (*s).dn = vec4f(probe_in[base + 3u].w, probe_in[base + 4u].w, probe_in[base + 5u].w, probe_in[base + 6u].w);
    (*s).slope_cov = probe_in[base + 13u].xyz;
    return r1.w > 0.5;
}
";

/// Record `i`'s area light (vec4 9's w = 1, vec4s 10-12: the contract's AreaLight in the
/// tangent frame; views.rs): whether it has one. Its `e` is then the light's radiance.
const READ_AREA: &str = "
fn read_area(i: u32, al: ptr<function, AreaLight>) -> bool {
    let base = RECORD_VEC4 * i;
    let a = probe_in[base + 10u];
    let x = probe_in[base + 11u];
    let y = probe_in[base + 12u];
    (*al).center = a.xyz;
    (*al).shape = u32(a.w + 0.5);
    (*al).ex = x.xyz;
    (*al).radius = x.w;
    (*al).ey = y.xyz;
    (*al)._pad = 0.0;
    return probe_in[base + 9u].w > 0.5;
}
";

/// The base material of a quality configuration.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct QMaterial {
    /// Microfacet alpha (x, y) of the distribution the reference and the smooth BRDF use.
    pub alpha: [f32; 2],
    /// 0 = GGX, 1 = Beckmann.
    pub ndf: u32,
    /// Grey F0 of the metal (base colour = F0, metallic 1): one channel is the whole answer.
    pub f0: f32,
    pub seed: u32,
}

impl QMaterial {
    /// The WGSL `Material` with the glint term on, or off (the method's smooth lobe: under an area light its
    /// integrated smooth lobe, e.g. LTC).
    fn wgsl_glints(&self, on: bool) -> String {
        format!("Material(vec3f({f0:?}), 1.0, vec2f({ax:?}, {ay:?}), {ndf}u, 0u, 0.04, {seed}u, {g}u, 0u)", f0 = self.f0, ax = self.alpha[0], ay = self.alpha[1], ndf = self.ndf, seed = self.seed, g = u32::from(on))
    }
}

/// What the reference needs besides the material (see reference.wgsl and docs/quality-method.md).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FlakeParams {
    /// Mean flakes per unit UV area.
    pub lambda: f64,
    /// Std of the flake lobe on the projected disk (unitless).
    pub sigma: f64,
    /// UV cell side (chosen from the footprints, fixed for every view of a configuration).
    pub cell: f64,
    /// Normal bin side on the projected disk.
    pub bin: f64,
    /// Std of the Gaussian pixel filter, pixels.
    pub pixel_sigma: f64,
    /// Footprints wider than this many cells per axis are clipped (counted in the results).
    pub max_cells: i32,
}

/// A compiled kernel over records (the renderer's probe kernel, built once per method).
pub struct Kernel {
    gpu: std::sync::Arc<Gpu>,
    kernel: ProbeKernel,
    /// The reference: run in passes (REFERENCE_BODY).
    passes: bool,
}

/// The body of a method kernel: output = (specular f cos * E, same, same, 0) per record;
/// under an area light (∫ f cos dω over it, `method_eval_area`) * L.
fn method_body(mat: &QMaterial, glints: bool) -> String {
    method_probe(
        mat,
        glints,
        "    var al: AreaLight;
    var f: vec3f;
    if read_area(i, &al) {
        f = method_eval_area(probe_params, px, m, al, s.wo);
    } else {
        f = method_eval(probe_params, px, m, wi, s.wo);
    }
    probe_out[i] = vec4f(f * e, 0.0);",
    )
}

/// A method kernel's `probe`: read record `i` (a zero output where it is not one), prepare the
/// method for its surface, then `shade` (WGSL statements over s, wi, e, m, px that write
/// `probe_out[i]`).
fn method_probe(mat: &QMaterial, glints: bool, shade: &str) -> String {
    format!(
        "fn probe(i: u32) {{
    var s: GlintSurface;
    var wi: vec3f;
    var e: f32;
    if !read_record(i, &s, &wi, &e) {{ probe_out[i] = vec4f(0.0); return; }}
    s.seed = {seed}u;
    let m = {m};
    let px = method_prepare(probe_params, s, m);
{shade}
}}",
        seed = mat.seed,
        m = mat.wgsl_glints(glints)
    )
}

/// The body of the reference kernel, one pass (reference.wgsl's Q_ITER_BUDGET: lavapipe's loop
/// cap): input = the records, then one vec4 per record whose x holds the (bin, cell) pair to
/// start from (bits of a u32); output per record = (f cos * E, flakes hit, clipped, estimated;
/// under the environment (∫ f cos L dω, flakes that reflect the sun, clipped, estimated))
/// and (pair to resume from: high 16 bits, low 16 bits, 1 if done, 0). [`Kernel::run`] runs
/// the passes and sums them.
const REFERENCE_BODY: &str = "
fn probe(i: u32) {
    var s: GlintSurface;
    var wi: vec3f;
    var e: f32;
    if !read_record(i, &s, &wi, &e) { probe_out[2u * i] = vec4f(0.0); probe_out[2u * i + 1u] = vec4f(0.0, 0.0, 1.0, 0.0); return; }
    let start = bitcast<u32>(probe_in[RECORD_VEC4 * probe_count.x + i].x);
    var al: AreaLight;
    var r: QPass;
    if QE_ENABLED {
        r = reference_eval_env(s, s.wo, start);
    } else if read_area(i, &al) {
        r = reference_eval_area(s, al, s.wo, start);
    } else {
        r = reference_eval(s, wi, s.wo, start);
    }
    // Under the environment the radiance is the environment's (the record's irradiance is its light's).
    let scale = select(e, 1.0, QE_ENABLED);
    probe_out[2u * i] = vec4f(r.r.x * scale, r.r.y, r.r.z, r.r.w);
    probe_out[2u * i + 1u] = vec4f(f32(r.next >> 16u), f32(r.next & 0xffffu), select(0.0, 1.0, r.next == Q_DONE), 0.0);
}
";

/// The smooth BRDF (the reference's NDF, alpha, F0) integrated over a record's area light by
/// quadrature, times L: a 64 x 64 midpoint grid over the rect (dω = cos θ_l dA / d²), or over
/// the solid angle of the sphere's visible cap (uniform in cos and azimuth about the centre
/// direction, dω = 2π (1 - cos β) / N). Relative error well below 1e-3 for the lights of
/// `glints quality --light` (smooth lobes: α = 0.5); the energy metrics divide by it.
const SMOOTH_AREA_BODY: &str = "
fn probe(i: u32) {
    var s: GlintSurface;
    var wi: vec3f;
    var e: f32;
    var al: AreaLight;
    if !read_record(i, &s, &wi, &e) || !read_area(i, &al) { probe_out[i] = vec4f(0.0); return; }
    let n = 64u;
    var sum = 0.0;
    if al.shape == AREA_SPHERE {
        let d = length(al.center);
        if d <= al.radius { probe_out[i] = vec4f(0.0); return; }
        let wc = al.center / d;
        let cb = sqrt(max(1.0 - al.radius * al.radius / (d * d), 0.0));
        let t = normalize(select(cross(wc, vec3f(0.0, 0.0, 1.0)), cross(wc, vec3f(1.0, 0.0, 0.0)), abs(wc.z) > 0.9));
        let b = cross(wc, t);
        for (var a = 0u; a < n; a += 1u) {
            for (var k = 0u; k < n; k += 1u) {
                let ct = mix(cb, 1.0, (f32(a) + 0.5) / f32(n));
                let st = sqrt(max(1.0 - ct * ct, 0.0));
                let ph = 2.0 * PI * (f32(k) + 0.5) / f32(n);
                let w = ct * wc + st * (cos(ph) * t + sin(ph) * b);
                sum += microfacet_specular_cos(w, s.wo, Q_ALPHA, Q_NDF, vec3f(Q_F0)).x;
            }
        }
        sum *= 2.0 * PI * (1.0 - cb) / f32(n * n);
    } else {
        let nrm = normalize(cross(al.ex, al.ey));
        let da = 4.0 * length(cross(al.ex, al.ey)) / f32(n * n);
        for (var a = 0u; a < n; a += 1u) {
            for (var k = 0u; k < n; k += 1u) {
                let u = 2.0 * (f32(a) + 0.5) / f32(n) - 1.0;
                let v = 2.0 * (f32(k) + 0.5) / f32(n) - 1.0;
                let q = al.center + u * al.ex + v * al.ey;
                let d2 = dot(q, q);
                let w = q / sqrt(d2);
                let cl = -dot(w, nrm);
                if cl <= 0.0 { continue; }
                sum += microfacet_specular_cos(w, s.wo, Q_ALPHA, Q_NDF, vec3f(Q_F0)).x * cl / d2 * da;
            }
        }
    }
    probe_out[i] = vec4f(sum * e, 0.0, 0.0, 0.0);
}
";

/// The environment of `glints quality --env` as the reference and the exact smooth integral
/// see it (issue 21): the procedural sky (glints-render env.rs `Sky`), in one channel (green:
/// the channel every quality metric reads), with the environment's rotation applied to the sun.
/// The sky depends on the direction's height only, so the rotation about +y leaves it alone.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct QEnv {
    /// Sky radiance straight up, at the horizon, and of the ground (W/(m² sr), green).
    pub zenith: f32,
    pub horizon: f32,
    pub ground: f32,
    /// Radiance of the sun disc (0: no sun), its world direction (unit) and the cosine of its
    /// angular radius.
    pub sun_radiance: f32,
    pub sun_dir: [f32; 3],
    pub sun_cos: f32,
}

impl QEnv {
    /// The reference's view of `e` (a procedural sky; intensity applied): an error naming the
    /// source otherwise (the reference evaluates the sky exactly per flake and has no texel
    /// lookup of an image).
    pub fn of(e: &glints_render::env::Environment) -> anyhow::Result<QEnv> {
        let sky = match &e.source {
            glints_render::env::EnvSource::Sky(s) => *s,
            other => return Err(anyhow!("--env: the quality reference evaluates the procedural sky exactly and cannot use {other:?}; use sky, sky-nosun or sun-only")),
        };
        sky.validate().map_err(|m| anyhow!("--env: {m}"))?;
        let k = e.intensity;
        // World = R_y(rotation) env: the inverse of Environment::to_env_frame.
        let (sn, c) = e.rotation_deg.to_radians().sin_cos();
        let d = sky.sun_dir();
        let w = glam::Vec3::new(c * d.x + sn * d.z, d.y, -sn * d.x + c * d.z).normalize();
        let has_sun = sky.sun.max_element() > 0.0;
        Ok(QEnv {
            zenith: sky.zenith.y * k,
            horizon: sky.horizon.y * k,
            ground: sky.ground.y * k,
            sun_radiance: if has_sun { sky.sun_radiance().y * k } else { 0.0 },
            sun_dir: w.to_array(),
            sun_cos: (f64::from(sky.sun_diameter_deg) * 0.5).to_radians().cos() as f32,
        })
    }
}

/// Half side of the box of the projected-normal disk the environment reference searches
/// (reference.wgsl QE_BOX): Beckmann, tan θ <= 4 alpha (D / D(0) = exp(-16) at its edge, the
/// mass beyond it e^-16 of the whole); GGX, the whole disk (its tails hold 1/17 of the mass
/// beyond tan θ = 4 alpha: nothing can be cut).
pub fn env_normal_box(mat: &QMaterial) -> f32 {
    if mat.ndf != 1 {
        return 1.0;
    }
    let a = mat.alpha[0].max(mat.alpha[1]);
    ((4.0 * a).atan().sin()).min(1.0)
}

/// The flake parameters of the environment reference: those of the configuration with normal
/// bins no smaller than the box over 24 (so at most 24² bins per cell: every bin of the box is
/// visited for every pixel), and no larger than keeps a (cell, bin) below 1024 flakes on
/// average at D(0) (the Poisson draw's cap, reference.wgsl Q_MAX_FLAKES = 4096, is then out of
/// reach). Its realization is not the point-light reference's (other bins hash other flakes),
/// the density, NDF and pixel filter are the same.
pub fn env_flake_params(mat: &QMaterial, fp: &FlakeParams) -> FlakeParams {
    let b = f64::from(env_normal_box(mat));
    let d0 = 1.0 / (std::f64::consts::PI * f64::from(mat.alpha[0]) * f64::from(mat.alpha[1]));
    let cap = (1024.0 / (fp.lambda * fp.cell * fp.cell * d0)).sqrt();
    let bin = fp.bin.max(2.0 * b / 24.0).min(cap).max(1e-6);
    FlakeParams { bin, ..*fp }
}

/// The smooth BRDF (the reference's NDF, alpha, F0) integrated over the environment exactly:
/// the sky by 32 × 32 stratified samples of h with pdf D(h) cos θh (the isotropic alpha
/// sqrt(ax ay); as env.rs split_sum_ab; the sky is smooth, so well below 0.5 % error), the sun
/// by a 16 × 16 midpoint quadrature of its disc (uniform in cos and azimuth about its
/// direction; the disc is far narrower than the lobe). Output (total, sky, sun, 0): what the
/// energy metrics under the environment divide by.
const SMOOTH_ENV_BODY: &str = "
fn qe_world(s: GlintSurface, v: vec3f) -> vec3f { return normalize(s.t * v.x + s.b * v.y + s.n * v.z); }
fn probe(i: u32) {
    var s: GlintSurface;
    var wi: vec3f;
    var e: f32;
    if !read_record(i, &s, &wi, &e) || s.wo.z <= 0.0 { probe_out[i] = vec4f(0.0); return; }
    let wo = s.wo;
    let ag = sqrt(Q_ALPHA.x * Q_ALPHA.y);
    let n = 32u;
    var sky = 0.0;
    for (var a = 0u; a < n; a += 1u) {
        for (var k = 0u; k < n; k += 1u) {
            let u1 = (f32(a) + 0.5) / f32(n);
            let u2 = (f32(k) + 0.5) / f32(n);
            var tan2 = ag * ag * u1 / (1.0 - u1);
            if Q_NDF == 1u { tan2 = -ag * ag * log(1.0 - u1); }
            let ct = 1.0 / sqrt(1.0 + tan2);
            let st = sqrt(max(1.0 - ct * ct, 0.0));
            let ph = 2.0 * PI * u2;
            let h = vec3f(st * cos(ph), st * sin(ph), ct);
            let vh = dot(wo, h);
            if vh <= 0.0 { continue; }
            let w = 2.0 * vh * h - wo;
            if w.z <= 0.0 { continue; }
            let pdf = ndf_eval(h, vec2f(ag), Q_NDF) * ct / (4.0 * vh);
            if !(pdf > 0.0) { continue; }
            sky += microfacet_specular_cos(w, wo, Q_ALPHA, Q_NDF, vec3f(Q_F0)).x / pdf * qe_sky(qe_world(s, w));
        }
    }
    sky /= f32(n * n);
    var sun = 0.0;
    if QE_SUN_L > 0.0 {
        // The sun's direction in the tangent frame, and a frame about it.
        let sd = normalize(vec3f(dot(QE_SUN_DIR, s.t), dot(QE_SUN_DIR, s.b), dot(QE_SUN_DIR, s.n)));
        let t = normalize(select(cross(sd, vec3f(0.0, 0.0, 1.0)), cross(sd, vec3f(1.0, 0.0, 0.0)), abs(sd.z) > 0.9));
        let b = cross(sd, t);
        let m = 16u;
        for (var a = 0u; a < m; a += 1u) {
            for (var k = 0u; k < m; k += 1u) {
                let c = mix(QE_SUN_COS, 1.0, (f32(a) + 0.5) / f32(m));
                let sn = sqrt(max(1.0 - c * c, 0.0));
                let ph = 2.0 * PI * (f32(k) + 0.5) / f32(m);
                let w = c * sd + sn * (cos(ph) * t + sin(ph) * b);
                if w.z <= 0.0 { continue; }
                sun += microfacet_specular_cos(w, wo, Q_ALPHA, Q_NDF, vec3f(Q_F0)).x;
            }
        }
        sun *= QE_SUN_L * 2.0 * PI * (1.0 - QE_SUN_COS) / f32(m * m);
    }
    probe_out[i] = vec4f(sky + sun, sky, sun, 0.0);
}
";

/// The body of a method kernel under the environment: its environment shading as the renderer
/// runs it (`env_shade` of env_light.wgsl: the split sum of its smooth lobe times its glint
/// factor `env_glints` where it has an environment entry point; a metal, so no diffuse),
/// output (RGB, 0).
fn method_env_body(mat: &QMaterial, glints: bool) -> String {
    method_probe(mat, glints, "    probe_out[i] = vec4f(env_shade(s, m, probe_params, px), 0.0);")
}

pub fn reference_constants(mat: &QMaterial, f: &FlakeParams) -> String {
    reference_constants_env(mat, f, None)
}

/// The reference's constants, with the environment's (`QE_*`, reference.wgsl "under the
/// environment") where `env` is given; without one they are zero and QE_ENABLED false.
pub fn reference_constants_env(mat: &QMaterial, f: &FlakeParams, env: Option<&QEnv>) -> String {
    let e = env.copied().unwrap_or(QEnv { zenith: 0.0, horizon: 0.0, ground: 0.0, sun_radiance: 0.0, sun_dir: [0.0, 1.0, 0.0], sun_cos: 1.0 });
    let env_consts = format!(
        "const QE_ENABLED: bool = {};\nconst QE_ZENITH: f32 = {:e};\nconst QE_HORIZON: f32 = {:e};\nconst QE_GROUND: f32 = {:e};\nconst QE_SUN_L: f32 = {:e};\nconst QE_SUN_DIR: vec3f = vec3f({:?}, {:?}, {:?});\nconst QE_SUN_COS: f32 = {:?};\nconst QE_BOX: f32 = {:?};\n",
        env.is_some(),
        e.zenith,
        e.horizon,
        e.ground,
        e.sun_radiance,
        e.sun_dir[0],
        e.sun_dir[1],
        e.sun_dir[2],
        e.sun_cos,
        env_normal_box(mat)
    );
    env_consts + &format!(
        "const Q_LAMBDA: f32 = {:e};\nconst Q_CELL: f32 = {:e};\nconst Q_BIN: f32 = {:e};\nconst Q_SIGMA: f32 = {:e};\nconst Q_ALPHA: vec2f = vec2f({:?}, {:?});\nconst Q_NDF: u32 = {}u;\nconst Q_F0: f32 = {:?};\nconst Q_SEED: u32 = {}u;\nconst Q_PIX_SIGMA: f32 = {:?};\nconst Q_MAX_CELLS: i32 = {};\n",
        f.lambda as f32, f.cell as f32, f.bin as f32, f.sigma as f32, mat.alpha[0], mat.alpha[1], mat.ndf, mat.f0, mat.seed, f.pixel_sigma as f32, f.max_cells
    )
}

impl Kernel {
    /// A method's kernel over records.
    pub fn method(gpu: &std::sync::Arc<Gpu>, m: &'static MethodInfo, p: &ParamValues, mat: &QMaterial) -> Result<Kernel> {
        Self::method_glints(gpu, m, p, mat, true)
    }

    /// A method's kernel with its glint term on or off (off: its smooth lobe).
    pub fn method_glints(gpu: &std::sync::Arc<Gpu>, m: &'static MethodInfo, p: &ParamValues, mat: &QMaterial, glints: bool) -> Result<Kernel> {
        let src = format!(
            "{}\nconst RECORD_VEC4: u32 = {RECORD_VEC4}u;\n{HARNESS}\n{PARAMS_DECL}{READ_RECORD}{READ_AREA}\n{}\n{ENTRY}",
            glints_render::probe::method_prelude(m),
            method_body(mat, glints)
        );
        Self::build(gpu, &src, Some((m, p)))
    }

    /// The smooth BRDF integrated over each record's area light by quadrature (0 for records
    /// without one).
    pub fn smooth_area(gpu: &std::sync::Arc<Gpu>, mat: &QMaterial, f: &FlakeParams) -> Result<Kernel> {
        let src = format!(
            "{}\n{}\nconst RECORD_VEC4: u32 = {RECORD_VEC4}u;\n{HARNESS}\n{READ_RECORD}{READ_AREA}\n{SMOOTH_AREA_BODY}\n{ENTRY}",
            glints_methods::shaders::common(),
            reference_constants(mat, f)
        );
        Self::build(gpu, &src, None)
    }

    /// The explicit-flake reference kernel over records.
    pub fn reference(gpu: &std::sync::Arc<Gpu>, mat: &QMaterial, f: &FlakeParams) -> Result<Kernel> {
        let mut k = Self::build(gpu, &reference_source(&reference_constants(mat, f), REFERENCE_BODY), None)?;
        k.passes = true;
        Ok(k)
    }

    /// The explicit-flake reference under the environment `env` (reference.wgsl
    /// `reference_eval_env`); `f` as [`env_flake_params`] makes it.
    pub fn reference_env(gpu: &std::sync::Arc<Gpu>, mat: &QMaterial, f: &FlakeParams, env: &QEnv) -> Result<Kernel> {
        let mut k = Self::build(gpu, &reference_source(&reference_constants_env(mat, f, Some(env)), REFERENCE_BODY), None)?;
        k.passes = true;
        Ok(k)
    }

    /// The smooth BRDF integrated over the environment exactly (SMOOTH_ENV_BODY): per record
    /// (total, sky, sun, 0).
    pub fn smooth_env(gpu: &std::sync::Arc<Gpu>, mat: &QMaterial, f: &FlakeParams, env: &QEnv) -> Result<Kernel> {
        Self::build(gpu, &reference_source(&reference_constants_env(mat, f, Some(env)), SMOOTH_ENV_BODY), None)
    }

    /// A method's environment shading over records (glints on or off), with the environment's
    /// textures `eg` bound as the renderer binds them and its per-frame values `info`
    /// (`EnvGpu::info`) compiled in.
    pub fn method_env(gpu: &std::sync::Arc<Gpu>, m: &'static MethodInfo, p: &ParamValues, mat: &QMaterial, glints: bool, eg: &glints_render::env_gpu::EnvGpu, info: &glints_render::env_gpu::EnvInfoGpu) -> Result<Kernel> {
        if !glints_render::env_gpu::env_supported(m) {
            return Err(anyhow!("{} does not shade the environment (its contract's Lights.environment)", m.id));
        }
        let src = format!(
            "{}\nconst RECORD_VEC4: u32 = {RECORD_VEC4}u;\n{HARNESS}\n{PARAMS_DECL}{READ_RECORD}{READ_AREA}\n{}\n{}\n{ENTRY}",
            glints_render::probe::method_prelude(m),
            glints_render::renderer::probe_env_source(m, info),
            method_env_body(mat, glints)
        );
        let kernel = ProbeKernel::new_with_env(gpu, &src, Some((m, p)), Some(eg)).map_err(|e| anyhow!("building a quality kernel under the environment: {e}"))?;
        Ok(Kernel { gpu: gpu.clone(), kernel, passes: false })
    }

    /// Any kernel: `body` defines `fn probe(i: u32)` after the common files (and the method).
    pub fn custom(gpu: &std::sync::Arc<Gpu>, method: Option<(&'static MethodInfo, &ParamValues)>, body: &str) -> Result<Kernel> {
        let (prelude, pd) = match method {
            Some((m, _)) => (glints_render::probe::method_prelude(m), PARAMS_DECL),
            None => (glints_methods::shaders::common(), ""),
        };
        let src = format!("{prelude}\n{HARNESS}\n{pd}{body}\n{ENTRY}");
        Self::build(gpu, &src, method)
    }

    fn build(gpu: &std::sync::Arc<Gpu>, src: &str, method: Option<(&'static MethodInfo, &ParamValues)>) -> Result<Kernel> {
        let kernel = ProbeKernel::new(gpu, src, method).map_err(|e| anyhow!("building a quality kernel: {e}"))?;
        Ok(Kernel { gpu: gpu.clone(), kernel, passes: false })
    }

    /// Runs over `count` items with `input` as probe_in; returns one vec4 per item.
    pub fn run_raw(&self, input: &[[f32; 4]], count: u32) -> Result<Vec<[f32; 4]>> {
        self.dispatch(input, count, 0)
    }

    /// Runs over `count` items without input; `salt` is `probe_count.y` (random-input kernels).
    pub fn run_raw_salted(&self, count: u32, salt: u32) -> Result<Vec<[f32; 4]>> {
        self.dispatch(&[], count, salt)
    }

    fn dispatch(&self, input: &[[f32; 4]], count: u32, salt: u32) -> Result<Vec<[f32; 4]>> {
        let out = self.kernel.dispatch(&self.gpu, input, count, 1, salt).map_err(|e| anyhow!("{e}; use a smaller --size"))?;
        Ok(out[..count as usize].to_vec())
    }

    /// Evaluates every record, in chunks that fit the storage binding limit (the reference in
    /// passes until every record is done: see REFERENCE_BODY).
    pub fn run(&self, records: &[Record]) -> Result<Vec<[f32; 4]>> {
        let lim = self.gpu.device.limits().max_storage_buffer_binding_size as usize;
        let per = (lim / ((RECORD_VEC4 as usize + 2) * 16)).clamp(1, 1 << 20);
        let mut out = Vec::with_capacity(records.len());
        for chunk in records.chunks(per) {
            if self.passes {
                out.extend(self.run_passes(chunk)?);
            } else {
                let flat: Vec<[f32; 4]> = chunk.iter().flat_map(|r| r.0).collect();
                out.extend(self.run_raw(&flat, chunk.len() as u32)?);
            }
        }
        Ok(out)
    }

    /// The reference's passes over `records`: each pass re-dispatches the records not done,
    /// from where they stopped, and adds value and flake count (clipped and estimated: any pass).
    fn run_passes(&self, records: &[Record]) -> Result<Vec<[f32; 4]>> {
        let mut acc = vec![[0.0f32; 4]; records.len()];
        let mut todo: Vec<(usize, u32)> = (0..records.len()).map(|i| (i, 0u32)).collect();
        // A pass does at least one (bin, cell) pair per record; far more passes than any
        // configuration needs (a record of 1e7 pairs takes ~3000) means something is wrong.
        for _ in 0..100_000 {
            if todo.is_empty() {
                return Ok(acc);
            }
            let mut flat: Vec<[f32; 4]> = todo.iter().flat_map(|(i, _)| records[*i].0).collect();
            flat.extend(todo.iter().map(|(_, start)| [f32::from_bits(*start), 0.0, 0.0, 0.0]));
            let n = todo.len() as u32;
            let out = self.kernel.dispatch(&self.gpu, &flat, n, 2, 0).map_err(|e| anyhow!("{e}; use a smaller --size"))?;
            let mut next = Vec::new();
            for (k, (i, start)) in todo.iter().enumerate() {
                let (r, p) = (out[2 * k], out[2 * k + 1]);
                let a = &mut acc[*i];
                a[0] += r[0];
                a[1] += r[1];
                a[2] = a[2].max(r[2]);
                a[3] = a[3].max(r[3]);
                if p[2] < 0.5 {
                    let resume = ((p[0] as u32) << 16) | p[1] as u32;
                    if resume <= *start {
                        return Err(anyhow!("the reference made no progress on a record (pair {start}); this is a bug"));
                    }
                    next.push((*i, resume));
                }
            }
            todo = next;
        }
        Err(anyhow!("the reference did not finish within 100000 passes; use a smaller --log-density or --size"))
    }
}

/// A kernel over the reference's WGSL (reference.wgsl with its constants, the record harness)
/// whose per-record body is `body` (the flake reference, or the exact environment integral).
fn reference_source(constants: &str, body: &str) -> String {
    format!(
        "{}\n{constants}\n{REFERENCE_WGSL}\nconst RECORD_VEC4: u32 = {RECORD_VEC4}u;\n{HARNESS}\n{READ_RECORD}{READ_AREA}\n{body}\n{ENTRY}",
        glints_methods::shaders::common()
    )
}
