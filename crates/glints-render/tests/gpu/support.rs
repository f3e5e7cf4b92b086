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
    let dir = golden_dir();
    let path = dir.join(format!("{name}.png"));
    let rgb: Vec<u8> = rgba.iter().flat_map(|p| [p[0], p[1], p[2]]).collect();
    let img = image::RgbImage::from_raw(w, h, rgb.clone()).unwrap();
    if std::env::var_os("GLINTS_BLESS").is_some() {
        img.save(&path).unwrap();
        eprintln!("blessed {}", path.display());
        return;
    }
    let golden = image::open(&path)
        .unwrap_or_else(|e| panic!("golden {} missing ({e}); run `GLINTS_BLESS=1 scripts/test.sh` to create it", path.display()))
        .into_rgb8();
    assert_eq!(golden.dimensions(), (w, h), "golden {name} has another size");
    let reference = nv_flip::FlipImageRgb8::with_data(w, h, golden.as_raw());
    let test = nv_flip::FlipImageRgb8::with_data(w, h, &rgb);
    let err = nv_flip::flip(reference, test, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    let mut pool = nv_flip::FlipPool::from_image(&err);
    let (mean, p99) = (pool.mean(), pool.get_percentile(0.99, true));
    let t = thresholds(name);
    eprintln!("golden {name}: FLIP mean {mean:.5} (max {}), p99 {p99:.5} (max {})", t.mean, t.p99);
    if mean > t.mean || p99 > t.p99 {
        img.save(dir.join(format!("{name}-actual.png"))).unwrap();
        let diff = err.apply_color_lut(&nv_flip::magma_lut());
        image::RgbImage::from_raw(w, h, diff.to_vec()).unwrap().save(dir.join(format!("{name}-diff.png"))).unwrap();
        panic!("golden {name}: FLIP mean {mean} > {} or p99 {p99} > {}; see {name}-actual.png and {name}-diff.png in {}", t.mean, t.p99, dir.display());
    }
}

/// Relative luminance of linear RGB.
pub fn luminance(p: [f32; 4]) -> f32 {
    0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]
}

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

/// Pixels of `glinty` brighter than twice the plain image's (plus 0.05): its sparkles.
pub fn sparkle_pixels(glinty: &[[f32; 4]], plain: &[[f32; 4]]) -> usize {
    glinty.iter().zip(plain).filter(|(g, p)| luminance(**g) > 2.0 * luminance(**p) + 0.05).count()
}

/// Probe body shared by the footprint-based method tests (chermain2020, zirr2016): input per
/// item (4 vec4) [wi, material seed], [wo, glints on], [uv, alpha x, alpha y],
/// [duv_dx, duv_dy]; base colour 1, metallic 1, so F0 = 1 and Fresnel is 1 (the output is
/// D G2 / (4 cos_o)).
pub const UV_FOOTPRINT_PROBE: &str = "
fn probe(i: u32) {
    let a = probe_in[4u * i];
    let b = probe_in[4u * i + 1u];
    let c = probe_in[4u * i + 2u];
    let d = probe_in[4u * i + 3u];
    var s: GlintSurface;
    s.uv = c.xy;
    s.duv_dx = d.xy;
    s.duv_dy = d.zw;
    s.wo = b.xyz;
    s.seed = u32(a.w);
    s.n = vec3f(0.0, 0.0, 1.0);
    let m = Material(vec3f(1.0), 1.0, c.zw, 1u, 0u, 0.04, u32(a.w), u32(b.w), 0u);
    let px = method_prepare(probe_params, s, m);
    probe_out[i] = vec4f(method_eval(probe_params, px, m, a.xyz, b.xyz), 0.0);
}
";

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
