//! Shared test support: one GPU and renderer for all tests, golden-image comparison with FLIP.

use glints_render::{Gpu, GpuOptions, Renderer};
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

/// The test GPU: Vulkan, requested explicitly (Mesa also ships a GL driver).
pub fn gpu() -> Arc<Gpu> {
    static GPU: OnceLock<Arc<Gpu>> = OnceLock::new();
    GPU.get_or_init(|| {
        let opts = GpuOptions { adapter: std::env::var("GLINTS_TEST_ADAPTER").ok(), ..GpuOptions::vulkan() };
        match Gpu::new(&opts) {
            Ok(g) => {
                eprintln!("test adapter: {}", g.describe());
                Arc::new(g)
            }
            Err(e) => panic!("GPU tests need a Vulkan adapter and found none: {e}"),
        }
    })
    .clone()
}

pub fn renderer() -> &'static Renderer {
    static R: OnceLock<Renderer> = OnceLock::new();
    R.get_or_init(|| Renderer::new(gpu()).expect("renderer"))
}

pub fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// FLIP thresholds for one golden image (from `tests/golden/thresholds.toml`).
#[derive(Debug, Clone, Copy)]
pub struct Thresholds {
    pub mean: f32,
    pub p99: f32,
}

pub fn thresholds(name: &str) -> Thresholds {
    let text = std::fs::read_to_string(golden_dir().join("thresholds.toml")).expect("tests/golden/thresholds.toml");
    let t: toml::Table = toml::from_str(&text).expect("thresholds.toml parses");
    let pick = |tab: &toml::Table, k: &str| tab.get(k).and_then(|v| v.as_float()).map(|v| v as f32);
    let default = t.get("default").and_then(|v| v.as_table()).expect("[default] in thresholds.toml");
    let own = t.get(name).and_then(|v| v.as_table());
    let get = |k: &str| own.and_then(|o| pick(o, k)).or_else(|| pick(default, k)).expect("threshold value");
    Thresholds { mean: get("mean"), p99: get("p99") }
}

/// Compares an sRGB image with `tests/golden/<name>.png` by FLIP. With GLINTS_BLESS=1 the
/// golden is (re)written instead. On failure writes `<name>-actual.png` and `<name>-diff.png`.
pub fn check_golden(name: &str, w: u32, h: u32, rgba: &[[u8; 4]]) {
    if let Err(e) = golden_result(name, w, h, rgba) {
        panic!("{e}");
    }
}

/// [`check_golden`] as a result: the error names the golden and the FLIP numbers.
pub fn golden_result(name: &str, w: u32, h: u32, rgba: &[[u8; 4]]) -> Result<(), String> {
    let dir = golden_dir();
    let path = dir.join(format!("{name}.png"));
    let rgb: Vec<u8> = rgba.iter().flat_map(|p| [p[0], p[1], p[2]]).collect();
    let img = image::RgbImage::from_raw(w, h, rgb.clone()).ok_or_else(|| format!("golden {name}: {} pixels for {w}x{h}", rgba.len()))?;
    if std::env::var_os("GLINTS_BLESS").is_some() {
        img.save(&path).map_err(|e| format!("golden {name}: cannot write {} ({e})", path.display()))?;
        eprintln!("blessed {}", path.display());
        return Ok(());
    }
    let golden = image::open(&path).map_err(|e| format!("golden {} missing ({e}); run `GLINTS_BLESS=1 scripts/test.sh` to create it", path.display()))?.into_rgb8();
    if golden.dimensions() != (w, h) {
        return Err(format!("golden {name} is {:?}, the image {w}x{h}", golden.dimensions()));
    }
    let reference = nv_flip::FlipImageRgb8::with_data(w, h, golden.as_raw());
    let test = nv_flip::FlipImageRgb8::with_data(w, h, &rgb);
    let err = nv_flip::flip(reference, test, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    let mut pool = nv_flip::FlipPool::from_image(&err);
    let (mean, p99) = (pool.mean(), pool.get_percentile(0.99, true));
    let t = thresholds(name);
    eprintln!("golden {name}: FLIP mean {mean:.5} (max {}), p99 {p99:.5} (max {})", t.mean, t.p99);
    if mean > t.mean || p99 > t.p99 {
        let _ = img.save(dir.join(format!("{name}-actual.png")));
        let diff = err.apply_color_lut(&nv_flip::magma_lut());
        if let Some(d) = image::RgbImage::from_raw(w, h, diff.to_vec()) {
            let _ = d.save(dir.join(format!("{name}-diff.png")));
        }
        return Err(format!("golden {name}: FLIP mean {mean} > {} or p99 {p99} > {}; see {name}-actual.png and {name}-diff.png in {}", t.mean, t.p99, dir.display()));
    }
    Ok(())
}

/// Relative luminance of linear RGB, and the sparkle pixel count (glints_render::sparkle).
pub use glints_render::sparkle::{luminance, sparkle_pixels};

/// A CPU direction plus a fourth component, as a probe input vec4.
pub fn f3(v: [f64; 3], w: f32) -> [f32; 4] {
    [v[0] as f32, v[1] as f32, v[2] as f32, w]
}

/// A method's defaults with some parameters set (panics on a bad name or value: a test bug).
pub fn params_with(m: &glints_methods::MethodInfo, set: &[(&str, f64)]) -> glints_methods::ParamValues {
    let mut p = m.defaults();
    for (k, v) in set {
        p.set(k, *v).unwrap();
    }
    p
}

/// The parameter sets of the finite sweeps: the defaults, every parameter at both ends of its
/// range (the others default), all at min, all at max.
pub fn range_end_params(m: &glints_methods::MethodInfo) -> Vec<glints_methods::ParamValues> {
    let mut sets = vec![m.defaults()];
    let (mut lo, mut hi) = (m.defaults(), m.defaults());
    for d in m.table {
        for v in [d.min, d.max] {
            let mut p = m.defaults();
            p.set(d.name, v).unwrap();
            sets.push(p);
        }
        lo.set(d.name, d.min).unwrap();
        hi.set(d.name, d.max).unwrap();
    }
    sets.push(lo);
    sets.push(hi);
    sets
}

/// `n` random footprints (uv, (duv_dx, duv_dy)): uv uniform in [0, 64)², minor semi-axis
/// log-uniform in `minor_range` (UV per pixel), ratio log-uniform in [1, `max_ratio`], major
/// axis uniform in [0, pi) from +v ([`footprint`]).
pub fn random_footprints(n: usize, seed: u64, minor_range: (f32, f32), max_ratio: f32) -> Vec<([f32; 2], ([f32; 2], [f32; 2]))> {
    let mut rng = glints_methods::rng::SplitMix64::new(seed);
    let (l0, l1) = (minor_range.0.ln(), minor_range.1.ln());
    (0..n)
        .map(|_| {
            let uv = [(rng.next_f64() * 64.0) as f32, (rng.next_f64() * 64.0) as f32];
            let minor = (l0 + (l1 - l0) * rng.next_f64() as f32).exp();
            let ratio = (max_ratio.ln() * rng.next_f64() as f32).exp();
            let theta = (rng.next_f64() * std::f64::consts::PI) as f32;
            (uv, footprint(minor, ratio, theta))
        })
        .collect()
}

/// Mean of `v` and the standard error of the mean (sample variance with n - 1), in f64.
pub fn mean_and_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

/// Relative L1 difference of two sample sets: sum |a - b| over sum (a + b) / 2, in f64.
pub fn relative_l1(a: &[f32], b: &[f32]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (f64::from(*x) - f64::from(*y)).abs()).sum();
    let den: f64 = a.iter().zip(b).map(|(x, y)| 0.5 * (f64::from(*x) + f64::from(*y))).sum();
    num / den.max(1e-30)
}

/// The plane of the light-type tests (SPEC §1: every method glints under point, spot and
/// directional lights), lit by one light of each kind, with `none`.
pub fn light_type_planes() -> Vec<(&'static str, glints_render::Scene)> {
    [
        ("point", "position = [0.0, 2.0, 0.0]\nrange = 50.0"),
        ("spot", "position = [0.0, 2.0, 0.0]\ndirection = [0.0, -1.0, 0.0]\ninner_angle = 20.0\nouter_angle = 30.0"),
        ("directional", "direction = [0.0, -1.0, -0.6]"),
    ]
    .into_iter()
    .map(|(kind, extra)| {
        let text = format!(
            "[camera]\npitch = 60.0\ndistance = 4.0\n[[material]]\nname = \"m\"\nroughness = 0.3\n[[object]]\nmesh = \"plane\"\n[[light]]\ntype = \"{kind}\"\nintensity = 5.0\n{extra}\n"
        );
        (kind, glints_render::Scene::from_toml(&text, "test").unwrap())
    })
    .collect()
}


/// One shading point of the probe kernels (contract.rs and the per-method tests): directions
/// in the tangent frame, the material's NDF, alpha and glints flag, the UV footprint, the
/// object-space position and its derivatives, the view distance and the material seed.
#[derive(Clone, Copy, Debug)]
pub struct ProbeCase {
    pub wi: [f64; 3],
    pub wo: [f64; 3],
    pub dist: glints_methods::reference::Dist,
    pub glints: bool,
    pub uv: [f32; 2],
    pub alpha: [f32; 2],
    pub dx: [f32; 2],
    pub dy: [f32; 2],
    pub pos: [f32; 3],
    pub dpx: [f32; 3],
    pub dpy: [f32; 3],
    pub view_dist: f32,
    pub seed: u32,
    /// GlintSurface.dn: the unit normal's screen derivatives in the tangent frame.
    pub dn: [f32; 4],
}

impl ProbeCase {
    /// The UV plane embedded in object space at z = 0 (position (uv, 0), derivatives (duv, 0): UV
    /// and object-space methods see the same footprint), GGX of alpha 0.3, glints on, view
    /// distance 3, material seed 7.
    pub fn new(wi: [f64; 3], wo: [f64; 3], uv: [f32; 2], (dx, dy): ([f32; 2], [f32; 2])) -> Self {
        ProbeCase {
            wi,
            wo,
            dist: glints_methods::reference::Dist::Ggx,
            glints: true,
            uv,
            alpha: [0.3, 0.3],
            dx,
            dy,
            pos: [uv[0], uv[1], 0.0],
            dpx: [dx[0], dx[1], 0.0],
            dpy: [dy[0], dy[1], 0.0],
            view_dist: 3.0,
            seed: 7,
            dn: [0.0; 4],
        }
    }
}

/// `surface(i)` and `material(i)` of item i of [`probe_input`] (8 vec4 per item, `PROBE_VEC4`): [wi, ndf],
/// [wo, glints on], [uv, alpha x, alpha y], [duv_dx, duv_dy], [pos_obj, view distance],
/// [dpos_dx, material seed], [dpos_dy, -], dn. Tangent frame = identity; base colour 1, metallic 1
/// (F0 = 1: Fresnel is 1 and eval is D G2 / (4 cos_o) for a microfacet lobe).
pub const SURFACE_SETUP: &str = "
const PROBE_VEC4: u32 = 8u;
fn surface(i: u32) -> GlintSurface {
    var s: GlintSurface;
    let c = probe_in[PROBE_VEC4 * i + 2u];
    let d = probe_in[PROBE_VEC4 * i + 3u];
    let e = probe_in[PROBE_VEC4 * i + 4u];
    let f = probe_in[PROBE_VEC4 * i + 5u];
    s.uv = c.xy;
    s.duv_dx = d.xy;
    s.duv_dy = d.zw;
    s.pos_obj = e.xyz;
    s.dpos_dx = f.xyz;
    s.dpos_dy = probe_in[PROBE_VEC4 * i + 6u].xyz;
    s.view_dist = e.w;
    s.seed = u32(f.w);
    s.t = vec3f(1.0, 0.0, 0.0);
    s.b = vec3f(0.0, 1.0, 0.0);
    s.n = vec3f(0.0, 0.0, 1.0);
    s.wo = probe_in[PROBE_VEC4 * i + 1u].xyz;
    s.dn = probe_in[PROBE_VEC4 * i + 7u];
    return s;
}
fn material(i: u32) -> Material {
    let a = probe_in[PROBE_VEC4 * i];
    let b = probe_in[PROBE_VEC4 * i + 1u];
    let c = probe_in[PROBE_VEC4 * i + 2u];
    return Material(vec3f(1.0), 1.0, c.zw, u32(a.w), 0u, 0.04, u32(probe_in[PROBE_VEC4 * i + 5u].w), u32(b.w), 0u);
}
";

/// Probe body: item i's eval (rgb) at its wi.
pub const EVAL_PROBE: &str = "
fn probe(i: u32) {
    let s = surface(i);
    let m = material(i);
    let px = method_prepare(probe_params, s, m);
    probe_out[i] = vec4f(method_eval(probe_params, px, m, probe_in[PROBE_VEC4 * i].xyz, s.wo), 0.0);
}
";

/// [`SURFACE_SETUP`] + a probe body using it.
pub fn probe_source(body: &str) -> String {
    format!("{SURFACE_SETUP}\n{body}")
}

/// The probe input of [`SURFACE_SETUP`].
pub fn probe_input(cases: &[ProbeCase]) -> Vec<[f32; 4]> {
    use glints_methods::reference::Dist;
    cases
        .iter()
        .flat_map(|c| {
            [
                f3(c.wi, if c.dist == Dist::Beckmann { 1.0 } else { 0.0 }),
                f3(c.wo, if c.glints { 1.0 } else { 0.0 }),
                [c.uv[0], c.uv[1], c.alpha[0], c.alpha[1]],
                [c.dx[0], c.dx[1], c.dy[0], c.dy[1]],
                [c.pos[0], c.pos[1], c.pos[2], c.view_dist],
                [c.dpx[0], c.dpx[1], c.dpx[2], c.seed as f32],
                [c.dpy[0], c.dpy[1], c.dpy[2], 0.0],
                c.dn,
            ]
        })
        .collect()
}

/// The method's eval (rgb) per case ([`EVAL_PROBE`]); panics on a kernel error (a test bug).
pub fn probe_eval(m: &glints_methods::MethodInfo, p: &glints_methods::ParamValues, cases: &[ProbeCase]) -> Vec<[f32; 3]> {
    let out = glints_render::probe::run_method(&gpu(), m, p, &probe_source(EVAL_PROBE), &probe_input(cases), cases.len() as u32, 1).unwrap_or_else(|e| panic!("{}: {e}", m.id));
    out.iter().map(|v| [v[0], v[1], v[2]]).collect()
}

/// A footprint with minor semi-axis `minor`, ratio `ratio`, major axis at `theta` from +v.
pub fn footprint(minor: f32, ratio: f32, theta: f32) -> ([f32; 2], [f32; 2]) {
    let (s, c) = theta.sin_cos();
    ([-s * minor * ratio, c * minor * ratio], [c * minor, s * minor])
}

/// Polar angles (degrees) of the finite-and-non-negative sweeps: head-on to 0.1 deg from grazing.
pub const SWEEP_ANGLES_DEG: [f64; 7] = [0.0, 30.0, 60.0, 80.0, 85.0, 89.0, 89.9];

/// UV footprints (duv_dx, duv_dy) of the finite-and-non-negative sweeps, from zero through
/// singular and extremely anisotropic to far beyond every clamp.
pub const DEGENERATE_FOOTPRINTS: [([f32; 2], [f32; 2]); 9] = [
    ([0.0, 0.0], [0.0, 0.0]),          // zero
    ([1e-12, 0.0], [0.0, 1e-12]),      // tiny
    ([1e-6, 3e-7], [-2e-7, 1e-6]),     // small
    ([1e-3, 0.0], [0.0, 1e-3]),        // ordinary
    ([1e-3, 1e-3], [2e-3, 2e-3]),      // singular (parallel derivatives)
    ([0.1, 0.0], [0.0, 1e-7]),         // extreme anisotropy
    ([3.0, -1.0], [0.5, 2.0]),         // huge
    ([1e9, 1e9], [-1e9, 1e9]),         // beyond the clamp
    ([1e30, 0.0], [0.0, 1e30]),        // absurd
];

/// A copy of method `m` whose WGSL has the first `from` replaced by `to` (a test's variant or
/// control). Panics if `from` is not in the WGSL, so a test cannot silently compare the method
/// with itself after an edit of the shader.
pub fn wgsl_variant(m: &'static glints_methods::MethodInfo, from: &str, to: &str) -> &'static glints_methods::MethodInfo {
    assert!(m.wgsl.contains(from), "variant of {}: `{from}` not found in its WGSL", m.id);
    let src: &'static str = Box::leak(m.wgsl.replacen(from, to, 1).into_boxed_str());
    Box::leak(Box::new(glints_methods::MethodInfo { wgsl: src, ..*m }))
}
