//! The method contract, checked once for every method: each check reads what the method's
//! `INFO.contract` declares (glints-methods `registry::Contract`) and runs it through probe
//! kernels (the real WGSL, the method's textures bound as the renderer binds them) or renders.
//! A method added with none of its own tests is covered by all of these.
//!
//! Each check is a function `fn(&'static MethodInfo) -> Result<(), String>`; a `#[test]` runs a
//! few of them over [`suite_methods`] (the registry plus the test-only method `testcopy`, a
//! renamed copy of `none` registered here, not in `METHODS`) and fails with `<id>: <check>:
//! <why>` for every failure. `broken_copies_fail_the_check_they_break` shows the checks are not
//! vacuous: broken copies of `none` fail them, named.
//!
//! Per-method test files (`<id>.rs`) keep what is specific to a method (deliot2023's no-pop,
//! zirr2016's grid controls, kemppinen2025's sampling and pdf, chermain2020's dictionary, the
//! sparkle methods' distance bands, the convergence tests in their methods' regimes and with
//! their controls).

use super::support::{DEGENERATE_FOOTPRINTS, EVAL_PROBE, ProbeCase, SWEEP_ANGLES_DEG, footprint, golden_result, gpu, luminance, mean_and_se, random_footprints, probe_input, probe_source, range_end_params, renderer, sparkle_pixels};
use glints_methods::reference::{self as r, Dist};
use glints_methods::rng::SplitMix64;
use glints_methods::{LightSupport, MethodInfo, MethodKind, ParamValues, SmoothLobe, methods};
use glints_render::{FrameSettings, Scene, ShadingPath, probe, sparkle};

/// A contract check: `Err` says what is wrong (the runner adds the method and the check).
pub type Check = fn(&'static MethodInfo) -> Result<(), String>;

/// The registry's methods and the test-only `testcopy`.
pub fn all_suite_methods() -> Vec<&'static MethodInfo> {
    methods().iter().chain(std::iter::once(testcopy())).collect()
}

/// What the suite runs over: [`all_suite_methods`], or only some of them.
pub fn suite_methods() -> Vec<&'static MethodInfo> {
    // GLINTS_CONTRACT_ONLY=<id>,<id>: only those methods (for working on one method; the full
    // suite is the default and what CI runs).
    let only = std::env::var("GLINTS_CONTRACT_ONLY").ok().filter(|v| !v.is_empty());
    let keep = |m: &&'static MethodInfo| only.as_deref().is_none_or(|o| o.split(',').any(|id| id.trim() == m.id));
    let ms: Vec<&'static MethodInfo> = all_suite_methods().into_iter().filter(keep).collect();
    assert!(!ms.is_empty(), "GLINTS_CONTRACT_ONLY={only:?} names no registered method");
    ms
}

/// Runs `checks` over `ms`; one line `<id>: <check>: <why>` per failure.
pub fn failures(ms: &[&'static MethodInfo], checks: &[(&str, Check)]) -> Vec<String> {
    let mut out = Vec::new();
    for &(name, check) in checks {
        for m in ms {
            let t = std::time::Instant::now();
            let res = check(m);
            eprintln!("contract {}: {name}: {} ({:.1} s)", m.id, if res.is_ok() { "ok" } else { "FAILED" }, t.elapsed().as_secs_f64());
            if let Err(e) = res {
                out.push(format!("{}: {name}: {e}", m.id));
            }
        }
    }
    out
}

fn run_suite(checks: &[(&str, Check)]) {
    let ms = suite_methods();
    let f = failures(&ms, checks);
    assert!(f.is_empty(), "{} of {} (method, check) pairs failed:\n{}", f.len(), ms.len() * checks.len(), f.join("\n"));
}

// ---------------------------------------------------------------------------------------
// The test-only methods.

/// A renamed copy of `none`, following ARCHITECTURE.md's steps for a new method (its INFO with
/// a contract, its WGSL with its own prefix, its goldens `testcopy-plane`/`testcopy-sphere`),
/// but registered here instead of in `METHODS`.
pub fn testcopy() -> &'static MethodInfo {
    static M: std::sync::OnceLock<&'static MethodInfo> = std::sync::OnceLock::new();
    M.get_or_init(|| renamed_none("testcopy", &[]).expect("none.wgsl renames"))
}

/// `none` renamed to `id` (`none_` -> `<id>_`, `NoneParams`/`NonePixel` -> `<Id>Params`/`<Id>Pixel`),
/// then each `(from, to)` replaced (each `from` must be present: a broken copy that silently
/// equals the original would prove nothing).
fn renamed_none(id: &'static str, edits: &[(&str, &str)]) -> Result<&'static MethodInfo, String> {
    let none = glints_methods::baseline();
    let cap = format!("{}{}", id[..1].to_uppercase(), &id[1..]);
    let mut wgsl = none.wgsl.replace("none_", &format!("{id}_")).replace("NoneParams", &format!("{cap}Params")).replace("NonePixel", &format!("{cap}Pixel"));
    for (from, to) in edits {
        if !wgsl.contains(from) {
            return Err(format!("`{from}` is not in none.wgsl any more: update the broken copy `{id}`"));
        }
        wgsl = wgsl.replace(from, to);
    }
    let leak = |s: String| -> &'static str { Box::leak(s.into_boxed_str()) };
    let mut contract = none.contract;
    contract.thesis_column = None;
    Ok(Box::leak(Box::new(MethodInfo {
        id,
        title: "test-only copy of `none`",
        wgsl: leak(wgsl),
        params_struct: leak(format!("{cap}Params")),
        pixel_struct: leak(format!("{cap}Pixel")),
        contract,
        ..*none
    })))
}

// ---------------------------------------------------------------------------------------
// Probes: support::ProbeCase (every GlintSurface field set) through support::EVAL_PROBE.

type Case = ProbeCase;

/// The method's eval (rgb) per case, for each parameter set, from one compiled kernel.
fn eval_sets(m: &MethodInfo, sets: &[ParamValues], cases: &[Case]) -> Result<Vec<Vec<[f32; 3]>>, String> {
    let g = gpu();
    let k = probe::method_kernel(&g, m, &sets[0], &probe_source(EVAL_PROBE)).map_err(|e| format!("probe kernel does not build: {e}"))?;
    let inp = probe_input(cases);
    let mut out = Vec::new();
    for p in sets {
        k.set_params(&g, p).map_err(|e| e.to_string())?;
        let v = k.dispatch(&g, &inp, cases.len() as u32, 1, 0).map_err(|e| e.to_string())?;
        out.push(v.iter().map(|x| [x[0], x[1], x[2]]).collect());
    }
    Ok(out)
}

fn eval(m: &MethodInfo, p: &ParamValues, cases: &[Case]) -> Result<Vec<[f32; 3]>, String> {
    Ok(eval_sets(m, std::slice::from_ref(p), cases)?.remove(0))
}

/// The CPU smooth lobe of a method for a material of NDF `dist`, F0 = 1.
fn smooth_cos(m: &MethodInfo, dist: Dist, wi: [f64; 3], wo: [f64; 3], alpha: [f32; 2]) -> f64 {
    let d = match m.contract.smooth {
        SmoothLobe::MaterialNdf => dist,
        SmoothLobe::Beckmann => Dist::Beckmann,
    };
    r::specular_cos(d, wi, wo, f64::from(alpha[0]), f64::from(alpha[1]), 1.0)
}

// ---------------------------------------------------------------------------------------
// The checks.

/// The method's module (common files + its WGSL + adapter) parses and validates with naga.
fn wgsl_validates(m: &'static MethodInfo) -> Result<(), String> {
    let src = glints_methods::shaders::compose(m, "");
    let module = naga::front::wgsl::parse_str(&src).map_err(|e| format!("WGSL does not parse:\n{}", e.emit_to_string(&src)))?;
    // unpack2x16float needs SHADER_FLOAT16_IN_FLOAT32, which wgpu grants on every downlevel-compliant adapter.
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::SHADER_FLOAT16_IN_FLOAT32)
        .validate(&module)
        .map_err(|e| format!("WGSL does not validate:\n{}", e.emit_to_string(&src)))?;
    Ok(())
}

/// Its WGSL parameter struct has the Rust table's offsets and size (tests/gpu/layout.rs).
fn params_layout(m: &'static MethodInfo) -> Result<(), String> {
    let src = glints_render::renderer::forward_source(m);
    let module = naga::front::wgsl::parse_str(&src).map_err(|e| format!("forward module does not parse:\n{}", e.emit_to_string(&src)))?;
    let rust: Vec<(&str, usize)> = m.table.iter().map(|d| (d.name, d.offset)).collect();
    super::layout::check_struct(&module, m.params_struct, m.params_size, &rust)?;
    if m.params_size % 16 != 0 {
        return Err(format!("params struct size {} is not a multiple of 16", m.params_size));
    }
    Ok(())
}

/// Presets parse, stay in range and round-trip; the contract data names real parameters.
fn presets_and_contract_data(m: &'static MethodInfo) -> Result<(), String> {
    m.check_presets()?;
    m.check_contract_data()
}

/// Finite and non-negative over grazing angles, the degenerate footprints, extreme
/// positions and view distances, both NDFs and three roughnesses, for the defaults, every
/// parameter at both ends of its range, all at min, all at max, and every preset.
fn finite_and_non_negative(m: &'static MethodInfo) -> Result<(), String> {
    let mut sets = range_end_params(m);
    for name in m.preset_names() {
        sets.push(m.preset(name).map_err(|e| e.to_string())?);
    }
    let view_dists = [0.0f32, 1e-6, 0.5, 3.0, 1e4, 1e30];
    let positions = [[0.3f32, -0.2, 0.0], [1e4, -3e3, 7.0], [-1e7, 1e7, 1e7]];
    let mut cases = Vec::new();
    for dist in [Dist::Ggx, Dist::Beckmann] {
        for alpha in [[0.001f32, 0.001], [0.05, 0.3], [1.0, 1.0]] {
            for (i, &ti) in SWEEP_ANGLES_DEG.iter().enumerate() {
                for &to in &[0.0f64, 45.0, 89.9] {
                    for (k, &(dx, dy)) in DEGENERATE_FOOTPRINTS.iter().enumerate() {
                        let uv = [[0.3f32, 0.7], [-123.4, 77.7], [1e4, -3e3]][k % 3];
                        let mut c = Case::new(r::sph(ti.to_radians(), 0.4 + k as f64), r::sph(to.to_radians(), 2.0), uv, (dx, dy));
                        c.dist = dist;
                        c.alpha = alpha;
                        c.view_dist = view_dists[(i + k) % view_dists.len()];
                        if (i + k) % 4 == 3 {
                            c.pos = positions[(i + 2 * k) % 3];
                        }
                        if k >= 7 {
                            // Far beyond any clamp in object space as well.
                            c.dpx = [dx[0], 0.0, dx[1]];
                            c.dpy = [0.0, dy[1], -dy[0]];
                        }
                        c.seed = (i * 31 + k) as u32;
                        // Curvature (GlintSurface.dn): none, ordinary, huge, absurd.
                        c.dn = [[0.0; 4], [0.01, -0.02, 0.005, 0.03], [40.0, -7.0, 3.0, 90.0], [1e30, -1e30, 1e30, 0.0]][(i + 2 * k) % 4];
                        cases.push(c);
                    }
                }
            }
        }
    }
    // Specular directions exactly (h = n, the NDF maximum), below-horizon lights, glints off,
    // over many points of a plane (the sparkle grids are sparse).
    let mut rng = SplitMix64::new(3);
    for &t in &SWEEP_ANGLES_DEG {
        for _ in 0..64 {
            let uv = [(rng.next_f64() * 2.0) as f32, (rng.next_f64() * 2.0) as f32];
            let fp = footprint(1e-3, 1.0, 0.0);
            cases.push(Case::new(r::sph(t.to_radians(), std::f64::consts::PI), r::sph(t.to_radians(), 0.0), uv, fp));
            cases.push(Case::new([0.0, 0.6, -0.8], r::sph(t.to_radians(), 0.0), uv, fp));
            cases.push(Case { glints: false, ..Case::new(r::sph(t.to_radians(), 1.0), r::sph(t.to_radians(), 0.0), uv, fp) });
        }
    }
    let mut nonzero = 0usize;
    for (p, out) in sets.iter().zip(eval_sets(m, &sets, &cases)?) {
        for (k, v) in out.iter().enumerate() {
            if !v.iter().all(|c| c.is_finite() && *c >= 0.0) {
                return Err(format!("params {:?}: case {k} {:?} gives {v:?}", p.values, cases[k]));
            }
            nonzero += usize::from(v[0] > 0.0);
        }
    }
    // Not vacuous: the sweep does light the surface.
    if nonzero * 20 < sets.len() * cases.len() {
        return Err(format!("only {nonzero} of {} outputs are non-zero: the sweep says little", sets.len() * cases.len()));
    }
    Ok(())
}

/// With glints off (`Material.glints = 0`) the method is exactly its smooth lobe (CPU
/// reference, 0.3 % for f32), both NDFs, anisotropic alpha, grazing directions.
fn glints_off_is_smooth(m: &'static MethodInfo) -> Result<(), String> {
    let mut cases = Vec::new();
    for ti in [0.0f64, 0.5, 1.2, 1.5] {
        for to in [0.1f64, 0.9, 1.4] {
            for dist in [Dist::Ggx, Dist::Beckmann] {
                let mut c = Case::new(r::sph(ti, 0.3), r::sph(to, 2.9), [0.2, 0.9], footprint(2e-3, 3.0, 0.7));
                c.glints = false;
                c.dist = dist;
                c.alpha = [0.2, 0.4];
                cases.push(c);
            }
        }
    }
    let out = eval(m, &m.defaults(), &cases)?;
    for (k, c) in cases.iter().enumerate() {
        let want = smooth_cos(m, c.dist, c.wi, c.wo, c.alpha);
        for got in out[k] {
            let got = f64::from(got);
            if (got - want).abs() > 3e-3 * want + 1e-6 {
                return Err(format!("case {k} ({:?}, wi {:?}, wo {:?}): {got} with glints off vs smooth lobe {want}", c.dist, c.wi, c.wo));
            }
        }
    }
    Ok(())
}

/// Physically based methods: the mean over random footprints (the method's declared regime)
/// is its smooth lobe within its declared tolerance plus three standard errors of the mean, at
/// a specular and an off-specular pair with the material's GGX, and at the specular pair with
/// Beckmann (a method that forces Beckmann must do so whatever the material says).
fn converges_to_smooth_lobe(m: &'static MethodInfo) -> Result<(), String> {
    let MethodKind::PhysicallyBased(cv) = m.contract.kind else {
        eprintln!("contract {}: convergence not applicable (a sparkle effect claims none)", m.id);
        return Ok(());
    };
    let mut p = m.defaults();
    for (k, v) in cv.params {
        p.set(k, *v).map_err(|e| e.to_string())?;
    }
    let pi = std::f64::consts::PI;
    let configs = [(r::sph(0.5, pi), r::sph(0.5, 0.0), Dist::Ggx), (r::sph(0.2, pi), r::sph(0.7, 0.3), Dist::Ggx), (r::sph(0.5, pi), r::sph(0.5, 0.0), Dist::Beckmann)];
    for (k, &(wi, wo, dist)) in configs.iter().enumerate() {
        let mut seeds = SplitMix64::new(100 + k as u64);
        let cases: Vec<Case> = random_footprints(cv.samples as usize, 11 + k as u64, cv.minor_uv, 4.0)
            .into_iter()
            .map(|(uv, fp)| Case { dist, seed: (seeds.next_f64() * 1e6) as u32, ..Case::new(wi, wo, uv, fp) })
            .collect();
        let out = eval(m, &p, &cases)?;
        let want = smooth_cos(m, dist, wi, wo, [0.3, 0.3]);
        for ch in 0..3 {
            let (mean, se) = mean_and_se(&out.iter().map(|v| f64::from(v[ch])).collect::<Vec<_>>());
            let err = (mean - want).abs() / want;
            if ch == 0 {
                eprintln!("contract {}: convergence config {k} ({dist:?}): mean {mean:.5} smooth {want:.5} rel. error {:.3} % (std. error {:.3} %, tolerance {} %)", m.id, 100.0 * err, 100.0 * se / want, 100.0 * cv.tolerance);
            }
            if err > cv.tolerance + 3.0 * se / want {
                return Err(format!("config {k} ({dist:?}) channel {ch}: footprint mean {mean} vs smooth lobe {want}: {:.2} % > {} % + 3 std. errors ({:.2} %)", 100.0 * err, 100.0 * cv.tolerance, 300.0 * se / want));
            }
        }
    }
    Ok(())
}

fn scene_with(m: &'static MethodInfo, name: &str) -> Result<Scene, String> {
    let mut scene = Scene::load(name).map_err(|e| e.to_string())?;
    scene.set_method(m, "default").map_err(|e| e.to_string())?;
    Ok(scene)
}

fn render(scene: &Scene, w: u32, h: u32, path: ShadingPath) -> Result<glints_render::RenderOutput, String> {
    let o = renderer().render_scene(scene, w, h, &FrameSettings { path, ..Default::default() }).map_err(|e| e.to_string())?;
    if let Some((i, p)) = o.hdr.iter().enumerate().find(|(_, p)| !p.iter().all(|c| c.is_finite() && *c >= 0.0)) {
        return Err(format!("{path:?} render: pixel {i} is {p:?} (non-finite or negative)"));
    }
    Ok(o)
}

/// The same image on both shading paths (plane and sphere, 160²): relative L1 of luminance
/// below 2 % and under 0.5 % of the covered pixels more than 5 % apart (re-drawn sparkles
/// differ in most sparkle pixels, L1 of order 0.5).
fn forward_equals_deferred(m: &'static MethodInfo) -> Result<(), String> {
    for name in ["plane", "sphere"] {
        let scene = scene_with(m, name)?;
        let f = render(&scene, 160, 160, ShadingPath::Forward)?;
        let d = render(&scene, 160, 160, ShadingPath::Deferred)?;
        let (mut diff, mut lum, mut differ, mut covered) = (0.0f64, 0.0f64, 0usize, 0usize);
        for (a, b) in f.hdr.iter().zip(&d.hdr) {
            if a[3] > 0.0 && b[3] > 0.0 {
                let (la, lb) = (f64::from(luminance(*a)), f64::from(luminance(*b)));
                diff += (la - lb).abs();
                lum += la;
                covered += 1;
                differ += usize::from((la - lb).abs() > 0.05 * la.max(lb) + 1e-3);
            }
        }
        let l1 = diff / lum.max(1e-30);
        eprintln!("contract {} {name}: forward vs deferred relative L1 {l1:.2e}, {differ} of {covered} pixels differ by > 5 %", m.id);
        if !(l1 < 0.02 && differ * 200 < covered) {
            return Err(format!("{name}: forward and deferred differ (relative L1 {l1}, {differ} of {covered} pixels by > 5 %)"));
        }
    }
    Ok(())
}

/// Where the contract says so: the method sparkles inside its smooth lobe's highlight (plane,
/// sphere, 160²: high-frequency detail, the mean |pixel - mean of its 4 neighbours| over the
/// highlight's mean, above 3 times the smooth image's plus 0.002; measured 8x (shopf's sparse
/// stars) to 300x (deliot2023), 1x for `none`), methods with
/// the energy goal with the smooth lobe's mean radiance in the highlight (15 %: one image of
/// glint noise), and sparkle pixels on at most 1 % of the pixels where its smooth lobe is below
/// 1 % of its peak (a lobe's tail still holds a few glints). A physically based method that
/// does not claim sparkles renders its smooth lobe (no sparkle pixel at all); a sparkle effect
/// that does not claim them in the highlight shows them somewhere (its own lobe).
fn sparkles_where_declared(m: &'static MethodInfo) -> Result<(), String> {
    let c = &m.contract;
    let (w, h) = (160usize, 160usize);
    for name in ["plane", "sphere"] {
        let mut smooth = scene_with(glints_methods::baseline(), name)?;
        if c.smooth == SmoothLobe::Beckmann {
            for mat in smooth.materials.iter_mut().filter(|x| x.glinty) {
                mat.base.ndf = glints_methods::Ndf::Beckmann;
            }
        }
        let mut glinty = smooth.clone();
        glinty.set_method(m, "default").map_err(|e| e.to_string())?;
        let a = render(&smooth, w as u32, h as u32, ShadingPath::Forward)?;
        let b = render(&glinty, w as u32, h as u32, ShadingPath::Forward)?;
        // The measure and the rule are glints_render::sparkle's, shared with the browser test.
        let x = sparkle::measure(&a.hdr, &b.hdr, w, h).map_err(|e| format!("{name}: {e} (scene changed?)"))?;
        eprintln!("contract {} {name}: {}", m.id, x.describe());
        sparkle::judge(c, &x, true).map_err(|e| format!("{name}: {e}"))?;
    }
    Ok(())
}

/// Every light type the contract supports lights the method on both paths (the planes of
/// support::light_type_planes, 128²): finite, lit, and with sparkles where it sparkles.
fn supported_lights(m: &'static MethodInfo) -> Result<(), String> {
    let supported: Vec<&str> = m.contract.lights.all().iter().filter(|(_, s)| *s == LightSupport::PerLightEval).map(|(n, _)| *n).collect();
    let planes = super::support::light_type_planes();
    for kind in &supported {
        let Some((_, plain)) = planes.iter().find(|(k, _)| k == kind) else {
            return Err(format!("light type `{kind}` is declared supported but the suite has no scene for it: add one to support::light_type_planes"));
        };
        for path in [ShadingPath::Forward, ShadingPath::Deferred] {
            let base = render(plain, 128, 128, path)?;
            let mut s = plain.clone();
            s.set_method(m, "default").map_err(|e| e.to_string())?;
            let o = render(&s, 128, 128, path)?;
            let lit = o.hdr.iter().filter(|p| luminance(**p) > 1e-4).count();
            let n = sparkle_pixels(&o.hdr, &base.hdr);
            eprintln!("contract {} {kind} {path:?}: {lit} lit pixels, {n} sparkle pixels", m.id);
            if lit < 100 {
                return Err(format!("{kind} light, {path:?}: only {lit} lit pixels"));
            }
            if (m.contract.sparkles_in_highlight || matches!(m.contract.kind, MethodKind::Sparkle { .. })) && n < 3 {
                return Err(format!("{kind} light, {path:?}: only {n} sparkle pixels"));
            }
        }
    }
    Ok(())
}

/// Goldens `<id>-plane` and `<id>-sphere` (160², default preset), thresholds from
/// tests/golden/thresholds.toml.
fn goldens(m: &'static MethodInfo) -> Result<(), String> {
    for name in ["plane", "sphere"] {
        let o = render(&scene_with(m, name)?, 160, 160, ShadingPath::Forward)?;
        golden_result(&format!("{}-{name}", m.id), 160, 160, &o.ldr)?;
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// The suite: a few tests, each a group of checks over every method.

const STATIC: [(&str, Check); 3] = [("wgsl_validates", wgsl_validates), ("params_layout", params_layout), ("presets_and_contract_data", presets_and_contract_data)];

#[test]
fn contract_wgsl_layout_and_presets() {
    run_suite(&STATIC);
}

#[test]
fn contract_finite_and_non_negative() {
    run_suite(&[("finite_and_non_negative", finite_and_non_negative)]);
}

#[test]
fn contract_glints_off_is_smooth() {
    run_suite(&[("glints_off_is_smooth", glints_off_is_smooth)]);
}

#[test]
fn contract_converges_to_smooth_lobe() {
    run_suite(&[("converges_to_smooth_lobe", converges_to_smooth_lobe)]);
}

#[test]
fn contract_forward_equals_deferred() {
    run_suite(&[("forward_equals_deferred", forward_equals_deferred)]);
}

#[test]
fn contract_sparkles_where_declared() {
    run_suite(&[("sparkles_where_declared", sparkles_where_declared)]);
}

#[test]
fn contract_supported_lights() {
    run_suite(&[("supported_lights", supported_lights)]);
}

#[test]
fn contract_goldens() {
    run_suite(&[("goldens", goldens)]);
}

#[test]
fn the_suite_covers_every_method_and_the_test_only_one() {
    let ids: Vec<_> = all_suite_methods().iter().map(|m| m.id).collect();
    assert_eq!(ids.len(), methods().len() + 1, "{ids:?}");
    assert!(ids.contains(&"testcopy") && ids.contains(&"kica2024") && ids.contains(&"shopf"), "{ids:?}");
    // `testcopy` is not in the registry: the suite, not `METHODS`, registers it.
    assert!(glints_methods::method("testcopy").is_err());
}

#[test]
fn broken_copies_fail_the_check_they_break() {
    // A copy whose eval is log(wi.z): NaN below the horizon, -inf at it, negative below
    // wi.z = 1; a copy whose glints-off branch is 10 % too bright; a copy whose glints-on
    // result is 10 % too bright (glints off exact); a copy that does not parse.
    let eval = "return microfacet_specular_cos(wi, wo, m.alpha, m.ndf, px.f0);";
    let nan = renamed_none("testnan", &[(eval, "return vec3f(log(wi.z));")]).unwrap();
    let off = renamed_none("testoff", &[(eval, "return microfacet_specular_cos(wi, wo, m.alpha, m.ndf, px.f0) * select(1.0, 1.1, m.glints == 0u);")]).unwrap();
    let biased = renamed_none("testbias", &[(eval, "return microfacet_specular_cos(wi, wo, m.alpha, m.ndf, px.f0) * select(1.0, 1.1, m.glints != 0u);")]).unwrap();
    let unparsable = renamed_none("testparse", &[(eval, "return vec3f(wi;")]).unwrap();
    let cases: [(&'static MethodInfo, &str, Check); 4] = [
        (nan, "finite_and_non_negative", finite_and_non_negative),
        (off, "glints_off_is_smooth", glints_off_is_smooth),
        (biased, "converges_to_smooth_lobe", converges_to_smooth_lobe),
        (unparsable, "wgsl_validates", wgsl_validates),
    ];
    for (m, name, check) in cases {
        let f = failures(&[m], &[(name, check)]);
        eprintln!("broken copy {}: {f:?}", m.id);
        assert_eq!(f.len(), 1, "{}: the broken copy passes `{name}`", m.id);
        assert!(f[0].starts_with(&format!("{}: {name}: ", m.id)), "{}", f[0]);
    }
    // The checks a copy does not break it passes: the failures above are specific.
    assert!(failures(&[off], &[("finite_and_non_negative", finite_and_non_negative), ("converges_to_smooth_lobe", converges_to_smooth_lobe)]).is_empty());
    assert!(failures(&[biased], &[("glints_off_is_smooth", glints_off_is_smooth)]).is_empty());
    // The golden check catches the 10 % brighter image (its goldens are testcopy's, renamed).
    let g = failures(&[biased], &[("goldens", goldens_as_testcopy)]);
    assert!(g.len() == 1 && g[0].contains("goldens: golden testcopy-plane"), "{g:?}");
}

/// `goldens` against testcopy's images, for a broken copy (which has none of its own).
fn goldens_as_testcopy(m: &'static MethodInfo) -> Result<(), String> {
    if std::env::var_os("GLINTS_BLESS").is_some() {
        return Err("GLINTS_BLESS is set: the broken copy is not compared (and must not be blessed)".into());
    }
    for name in ["plane", "sphere"] {
        let o = render(&scene_with(m, name)?, 160, 160, ShadingPath::Forward)?;
        golden_result(&format!("testcopy-{name}"), 160, 160, &o.ldr)?;
    }
    Ok(())
}
