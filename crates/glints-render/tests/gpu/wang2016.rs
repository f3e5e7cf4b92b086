//! The sparkle-grid methods `wang2016`, `kica2024` and `shopf` through the method contract, on
//! the GPU (probe kernels over the real WGSL, kica2024's noise texture bound as the renderer
//! binds it), and rendered:
//! * deterministic, no mask with glints off (finite sweeps, glints off = the smooth lobe,
//!   goldens, light types, forward = deferred: the contract suite, contract.rs);
//! * per light, the eval is the documented formula of the prepared mask (CPU Ward lobe);
//! * the material seed decorrelates objects; the distance bands keep the sparkle size on screen
//!   and blend without a jump; the EWA-like stretch lengthens sparkles along the footprint;
//! * kica2024: runtime noise and the noise texture give sparkles of the same statistics.

use super::support::{f3, gpu, luminance, params_with, renderer, sparkle_pixels};
use glints_methods::reference::{self as r, Dist};
use glints_methods::rng::SplitMix64;
use glints_methods::{MethodInfo, ParamValues};
use glints_render::{FrameSettings, Scene, probe};

const IDS: [&str; 3] = ["wang2016", "kica2024", "shopf"];

fn method(id: &str) -> &'static MethodInfo {
    glints_methods::method(id).unwrap_or_else(|e| panic!("{e}"))
}

/// Input per item (5 vec4): [wi, glints on], [wo, view distance], [pos_obj, alpha],
/// [dpos_dx, seed], [dpos_dy, unused]. Base colour 1, metallic 1 (F0 = 1), GGX.
/// Output: [eval.rgb, the prepared sparkle mask].
fn body(m: &MethodInfo) -> String {
    let mask = if m.id == "shopf" { "px.glitter" } else { "px.mask" };
    format!(
        "
fn probe(i: u32) {{
    let a = probe_in[5u * i];
    let b = probe_in[5u * i + 1u];
    let c = probe_in[5u * i + 2u];
    let d = probe_in[5u * i + 3u];
    let e = probe_in[5u * i + 4u];
    var s: GlintSurface;
    s.uv = c.xy;
    s.duv_dx = vec2f(1e-3, 0.0);
    s.duv_dy = vec2f(0.0, 1e-3);
    s.pos_obj = c.xyz;
    s.dpos_dx = d.xyz;
    s.dpos_dy = e.xyz;
    s.view_dist = b.w;
    s.seed = u32(d.w);
    s.wo = b.xyz;
    s.t = vec3f(1.0, 0.0, 0.0);
    s.b = vec3f(0.0, 1.0, 0.0);
    s.n = vec3f(0.0, 0.0, 1.0);
    let m = Material(vec3f(1.0), 1.0, vec2f(c.w), 0u, 0u, 0.04, u32(d.w), u32(a.w), 0u);
    let px = method_prepare(probe_params, s, m);
    probe_out[i] = vec4f(method_eval(probe_params, px, m, a.xyz, b.xyz), {mask});
}}
"
    )
}

#[derive(Clone, Copy, Debug)]
struct Case {
    wi: [f64; 3],
    wo: [f64; 3],
    glints: bool,
    dist: f32,
    pos: [f32; 3],
    alpha: f32,
    dx: [f32; 3],
    dy: [f32; 3],
    seed: u32,
}

impl Case {
    /// A plane z = 0 seen at 45 degrees from 3 units, lit from the mirror direction, pixel 2 mm.
    fn at(pos: [f32; 3]) -> Self {
        let pi = std::f64::consts::PI;
        Case { wi: r::sph(0.7, pi), wo: r::sph(0.7, 0.0), glints: true, dist: 3.0, pos, alpha: 0.3, dx: [2e-3, 0.0, 0.0], dy: [0.0, 2e-3, 0.0], seed: 1 }
    }
}

/// Runs prepare + eval; returns [eval rgb, mask] per case.
fn run(m: &MethodInfo, p: &ParamValues, cases: &[Case]) -> Vec<[f32; 4]> {
    let input: Vec<[f32; 4]> = cases
        .iter()
        .flat_map(|c| {
            [
                f3(c.wi, if c.glints { 1.0 } else { 0.0 }),
                f3(c.wo, c.dist),
                [c.pos[0], c.pos[1], c.pos[2], c.alpha],
                [c.dx[0], c.dx[1], c.dx[2], c.seed as f32],
                [c.dy[0], c.dy[1], c.dy[2], 0.0],
            ]
        })
        .collect();
    probe::run_method(&gpu(), m, p, &body(m), &input, cases.len() as u32, 1).unwrap()
}

fn masks(m: &MethodInfo, p: &ParamValues, cases: &[Case]) -> Vec<f32> {
    run(m, p, cases).iter().map(|v| v[3]).collect()
}

/// `n` random points on the plane z = 0 in [0, side)², with the case's other fields.
fn plane_points(n: usize, seed: u64, side: f64, base: Case) -> Vec<Case> {
    let mut rng = SplitMix64::new(seed);
    (0..n).map(|_| Case { pos: [(rng.next_f64() * side) as f32, (rng.next_f64() * side) as f32, 0.0], ..base }).collect()
}

#[test]
fn sparkle_methods_deterministic_and_no_mask_with_glints_off() {
    // (That glints off is the smooth lobe itself: contract.rs, `glints_off_is_smooth`.)
    let cases = plane_points(4096, 9, 2.0, Case::at([0.0; 3]));
    let off: Vec<Case> = cases.iter().map(|c| Case { glints: false, ..*c }).collect();
    for id in IDS {
        let m = method(id);
        let a = run(m, &m.defaults(), &cases);
        let b = run(m, &m.defaults(), &cases);
        // Bit-identical re-runs (would catch reading uninitialized or racy data).
        assert!(a.iter().zip(&b).all(|(x, y)| x.map(f32::to_bits) == y.map(f32::to_bits)), "{id}: two runs differ");
        assert!(a.iter().any(|v| v[3] > 0.0), "{id}: no sparkle mask at all in {} points", cases.len());
        for v in run(m, &m.defaults(), &off) {
            assert_eq!(v[3], 0.0, "{id}: mask with glints off");
        }
    }
}

/// Ward 1992 eq. 5a times cos_i (independent CPU code): rho_s / (4 pi ax ay sqrt(ci co)) exp(-tan^2 term) ci.
fn ward_cos(wi: [f64; 3], wo: [f64; 3], ax: f64, ay: f64) -> f64 {
    if wi[2] <= 0.0 || wo[2] <= 0.0 {
        return 0.0;
    }
    let h = [wi[0] + wo[0], wi[1] + wo[1], wi[2] + wo[2]];
    // The exponent is invariant to the length of h: no need to normalize.
    let e = ((h[0] / ax).powi(2) + (h[1] / ay).powi(2)) / (h[2] * h[2]);
    0.045 / (4.0 * std::f64::consts::PI * ax * ay * (wi[2] * wo[2]).sqrt()) * (-e).exp() * wi[2]
}

#[test]
fn sparkle_methods_eval_is_the_documented_formula_of_the_mask() {
    // Per light, the output is a fixed function of the prepared mask (README): a wrong lobe,
    // a missing strength or a tint would show here. Lights over a range of directions.
    let pi = std::f64::consts::PI;
    let mut cases = Vec::new();
    for (k, c) in plane_points(3000, 21, 2.0, Case::at([0.0; 3])).into_iter().enumerate() {
        let wi = r::sph(0.1 + 1.3 * (k % 7) as f64 / 6.0, pi + 0.3 * (k % 5) as f64);
        cases.push(Case { wi, wo: r::sph(0.2 + 0.15 * (k % 4) as f64, 0.1), ..c });
    }
    for id in IDS {
        let m = method(id);
        let p = m.defaults();
        let s = p.get("glitter_strength").unwrap();
        let out = run(m, &p, &cases);
        let mut lit = 0;
        for (c, v) in cases.iter().zip(&out) {
            let spec = r::specular_cos(Dist::Ggx, c.wi, c.wo, 0.3, 0.3, 1.0);
            let mask = f64::from(v[3]);
            let want = match id {
                "wang2016" => spec * (1.0 + s * mask),
                "kica2024" => spec + s * mask * ward_cos(c.wi, c.wo, 0.5, 0.5),
                _ => {
                    let refl = [-c.wo[0], -c.wo[1], c.wo[2]];
                    let d = (refl[0] * c.wi[0] + refl[1] * c.wi[1] + refl[2] * c.wi[2]).max(0.0);
                    spec + s * mask * d.powf(p.get("lobe_exponent").unwrap())
                }
            };
            lit += usize::from(mask > 0.0);
            for &c_out in &v[..3] {
                let got = f64::from(c_out);
                assert!((got - want).abs() <= 3e-3 * want + 1e-6, "{id}: {got} vs {want} (mask {mask}, case {c:?})");
            }
        }
        assert!(lit > 10, "{id}: only {lit} sparkling cases");
    }
}

/// Pearson correlation of two sample sets.
fn correlation(a: &[f32], b: &[f32]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().map(|&x| f64::from(x)).sum::<f64>() / n, b.iter().map(|&x| f64::from(x)).sum::<f64>() / n);
    let cov: f64 = a.iter().zip(b).map(|(&x, &y)| (f64::from(x) - ma) * (f64::from(y) - mb)).sum();
    let va: f64 = a.iter().map(|&x| (f64::from(x) - ma).powi(2)).sum();
    let vb: f64 = b.iter().map(|&y| (f64::from(y) - mb).powi(2)).sum();
    cov / (va * vb).sqrt().max(1e-30)
}

#[test]
fn sparkle_methods_seed_decorrelates_objects() {
    // Two objects with the same positions and different seeds: unrelated sparkles (correlation
    // near 0) of the same density; the same seed: the same sparkles. Points on a fine lattice so
    // neighbouring samples share sparkles and the correlation of a copy is clearly 1.
    let base = Case::at([0.0; 3]);
    let pts: Vec<Case> = (0..16384).map(|i| Case { pos: [(i % 128) as f32 * 2.5e-3, (i / 128) as f32 * 2.5e-3, 0.0], ..base }).collect();
    for id in IDS {
        let m = method(id);
        let p = m.defaults();
        let a = masks(m, &p, &pts);
        let same = masks(m, &p, &pts);
        let other: Vec<Case> = pts.iter().map(|c| Case { seed: 2, ..*c }).collect();
        let b = masks(m, &p, &other);
        let far: Vec<Case> = pts.iter().map(|c| Case { seed: 1_000_003, ..*c }).collect();
        let f = masks(m, &p, &far);
        let (cab, caf, cself) = (correlation(&a, &b), correlation(&a, &f), correlation(&a, &same));
        let cover = |v: &[f32]| v.iter().filter(|&&x| x > 0.0).count() as f64 / v.len() as f64;
        eprintln!("{id}: correlation seed 1 vs 2 {cab:.4}, vs 1000003 {caf:.4}, self {cself}; coverage {:.4} {:.4} {:.4}", cover(&a), cover(&b), cover(&f));
        assert!(cself > 0.999);
        // 16384 samples: the standard error of a correlation of independent fields is about
        // 1/sqrt(effective samples); neighbours share sparkles, so allow 0.1.
        assert!(cab.abs() < 0.1 && caf.abs() < 0.1, "{id}: seeds correlate ({cab}, {caf})");
        assert!(cover(&a) > 0.002, "{id}: almost no sparkles ({})", cover(&a));
        // The same statistics: coverage within 30 % (shopf: ~80 sparkle hits per set, +-11 %).
        for c in [cover(&b), cover(&f)] {
            assert!((c / cover(&a) - 1.0).abs() < 0.3, "{id}: coverage {c} vs {}", cover(&a));
        }
    }
}

/// Mean length (object units) of the runs where the mask is > 0 along a line from `start` in
/// direction `dir` with step `step`, over `n` samples, and the number of runs.
fn runs(m: &MethodInfo, p: &ParamValues, base: Case, start: [f32; 3], dir: [f32; 3], step: f32, n: usize) -> (f64, usize) {
    let cases: Vec<Case> = (0..n)
        .map(|i| Case { pos: [start[0] + dir[0] * step * i as f32, start[1] + dir[1] * step * i as f32, start[2] + dir[2] * step * i as f32], ..base })
        .collect();
    let v = masks(m, p, &cases);
    let (mut count, mut len, mut inside) = (0usize, 0usize, false);
    for &x in &v {
        if x > 0.0 {
            len += 1;
            if !inside {
                count += 1;
            }
        }
        inside = x > 0.0;
    }
    (len as f64 * f64::from(step) / count.max(1) as f64, count)
}

#[test]
fn distance_bands_keep_the_sparkle_size_on_screen() {
    // Wang & Bowles: the grid is scaled with the view distance (bands of ratio 1.3, blended), so
    // a sparkle's size in object units grows like the distance and its size on screen stays put.
    // Measured as the mean length of sparkle runs along lines, over distance, for both methods
    // that have bands; a grid without distance scaling (shopf) changes by the full factor 64.
    for id in ["wang2016", "kica2024", "shopf"] {
        let m = method(id);
        let p = m.defaults();
        let mut per_z = Vec::new();
        for z in [0.5f32, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0] {
            let base = Case { dist: z, ..Case::at([0.0; 3]) };
            // Step 1/4000 of the distance: a sparkle (radius ~ z/1100 at the defaults) spans ~7 steps.
            let step = z / 4000.0;
            let (mut total, mut count) = (0.0, 0usize);
            for line in 0..8 {
                let (l, c) = runs(m, &p, base, [0.013 * line as f32 * z, 0.37 * z, 0.0], [1.0, 0.0, 0.0], step, 16384);
                total += l * c as f64;
                count += c;
            }
            let mean = total / count.max(1) as f64;
            eprintln!("{id}: z {z}: {count} sparkle runs, mean length {mean:.5} = {:.5} z", mean / f64::from(z));
            per_z.push(mean / f64::from(z));
        }
        let (lo, hi) = per_z.iter().fold((f64::MAX, 0f64), |(a, b), &x| (a.min(x), b.max(x)));
        if id == "shopf" {
            // Fixed grid: the relative size falls by ~ the distance range (a check that the
            // measure sees the difference).
            assert!(hi / lo > 8.0, "shopf: relative size ratio {} (expected a fixed object-space size)", hi / lo);
        } else {
            // Within a band the object-space size is fixed while z grows by 1.3, and blending two
            // bands mixes two sizes: allow 1.6.
            assert!(hi / lo < 1.6, "{id}: sparkle size relative to distance varies by {} over z 0.5..32", hi / lo);
        }
    }
}

#[test]
fn distance_bands_blend_without_a_jump() {
    // Across a band boundary (z = 1.3^k) the masks change continuously: just below and just
    // above give almost the same sparkles (a hard switch between bands changes every sparkle:
    // relative L1 of order 1). Reference: the change over a 5 % step of z inside a band.
    for id in ["wang2016", "kica2024"] {
        let m = method(id);
        for scales in [0.0, 1.0] {
            let p = if id == "kica2024" { params_with(m, &[("scale_levels", scales)]) } else { m.defaults() };
            let z0 = 1.3f32.powi(5); // a boundary of wang2016's bands (kica2024 with scales: a blend-weight knot)
            let at = |z: f32| masks(m, &p, &plane_points(8192, 77, 0.5, Case { dist: z, ..Case::at([0.0; 3]) }));
            let below = at(z0 * (1.0 - 1e-4));
            let above = at(z0 * (1.0 + 1e-4));
            let step = at(z0 * 1.05);
            let across = super::support::relative_l1(&below, &above);
            let inside = super::support::relative_l1(&above, &step);
            eprintln!("{id} (scales {scales}): relative L1 across the band boundary {across:.2e}, over a 5 % step {inside:.3}");
            assert!(across < 0.01, "{id}: masks jump across the band boundary ({across})");
            assert!(inside > 10.0 * across, "{id}: masks do not change with distance at all ({inside})");
        }
    }
}

#[test]
fn anisotropy_stretches_sparkles_along_the_footprint() {
    // EWA-like stretch: a footprint twice as long along y as along x (a grazing view) stretches
    // the sparkles along y by up to 2x; along x they keep their length. Smaller sparkles
    // (size 0.005, radius 0.16 cells) so the stretched ones mostly stay inside their cell.
    let m = method("wang2016");
    let base = Case { dx: [2e-3, 0.0, 0.0], dy: [0.0, 4e-3, 0.0], ..Case::at([0.0; 3]) };
    let off = params_with(m, &[("sparkle_size", 0.005), ("anisotropy", 0.0)]);
    let on = params_with(m, &[("sparkle_size", 0.005), ("anisotropy", 1.0)]);
    let mean = |p: &ParamValues, dir: [f32; 3]| {
        let (mut t, mut c) = (0.0, 0usize);
        for line in 0..16 {
            let start = if dir[0] > 0.0 { [0.0, 0.011 * line as f32, 0.0] } else { [0.011 * line as f32, 0.0, 0.0] };
            let (l, n) = runs(m, p, base, start, dir, 1e-4, 16384);
            t += l * n as f64;
            c += n;
        }
        t / c.max(1) as f64
    };
    let along = mean(&on, [0.0, 1.0, 0.0]) / mean(&off, [0.0, 1.0, 0.0]);
    let across = mean(&on, [1.0, 0.0, 0.0]) / mean(&off, [1.0, 0.0, 0.0]);
    eprintln!("wang2016 anisotropy: run length ratio on/off along the major axis {along:.3}, along the minor axis {across:.3}");
    // Ideal 2.0 along (less where the cell clips a stretched sparkle), 1.0 across.
    assert!(along > 1.4 && along < 2.2, "along the major axis: {along}");
    assert!((across - 1.0).abs() < 0.15, "along the minor axis: {across}");
}

#[test]
fn kica2024_runtime_noise_and_noise_texture_agree_in_statistics() {
    // The texture is a different realisation of the same noise (other gradients, trilinear
    // between 4 samples per lattice unit), so single sparkles differ but their statistics must
    // not: coverage (fraction of points inside a sparkle) and the mean mask, over 2^17 points at
    // three distances, within 5 % (each estimate's relative standard error is ~1 %: ~5000
    // sparkles per set). Also their values differ (the texture is really used).
    let m = method("kica2024");
    let rt = params_with(m, &[("noise_source", 0.0)]);
    let tx = params_with(m, &[("noise_source", 1.0)]);
    for z in [1.0f32, 3.0, 10.0] {
        let pts = plane_points(1 << 17, 5 + z as u64, f64::from(z), Case { dist: z, ..Case::at([0.0; 3]) });
        let a = masks(m, &rt, &pts);
        let b = masks(m, &tx, &pts);
        let stats = |v: &[f32]| (v.iter().filter(|&&x| x > 0.0).count() as f64 / v.len() as f64, v.iter().map(|&x| f64::from(x)).sum::<f64>() / v.len() as f64);
        let ((ca, ma), (cb, mb)) = (stats(&a), stats(&b));
        let corr = correlation(&a, &b);
        eprintln!(
            "kica2024 z {z}: coverage runtime {ca:.4} texture {cb:.4} ({:+.2} %), mean mask {ma:.5} {mb:.5} ({:+.2} %), correlation {corr:.3}",
            100.0 * (cb / ca - 1.0),
            100.0 * (mb / ma - 1.0)
        );
        assert!((cb / ca - 1.0).abs() < 0.05, "z {z}: coverage {cb} (texture) vs {ca} (runtime)");
        assert!((mb / ma - 1.0).abs() < 0.05, "z {z}: mean mask {mb} (texture) vs {ma} (runtime)");
        assert!(corr < 0.5, "z {z}: texture and runtime noise give the same sparkles ({corr}): is the texture read?");
    }
}

#[test]
fn kica2024_noise_texture_is_one_load_of_the_trilinear_lattice() {
    // The shader's texture noise (one textureLoad of a texel holding its cell's 8 corners, then
    // trilinear) against the CPU's trilinear interpolation of the unpacked lattice
    // (noise::values of the renderer's seed), at 4096 points over several periods, negative
    // coordinates and texel corners included. Tolerance 1e-4: the 16-bit step of the corners is
    // 3.8e-5, f32 rounding of the wrap ~1e-5; a wrong corner order or wrap gives errors of the
    // noise's own size (~0.1-1).
    use glints_methods::kica2024::noise;
    let m = method("kica2024");
    let body = "
fn probe(i: u32) {
    probe_out[i] = vec4f(kica2024_noise_texture(probe_in[i].xyz), 0.0, 0.0, 0.0);
}
";
    let mut rng = SplitMix64::new(404);
    let mut pts: Vec<[f32; 4]> = (0..4096).map(|_| [(rng.next_f64() * 80.0 - 40.0) as f32, (rng.next_f64() * 80.0 - 40.0) as f32, (rng.next_f64() * 80.0 - 40.0) as f32, 0.0]).collect();
    // Texel corners (f = 0 exactly) and the period's edges.
    pts.extend([[0.0, 0.0, 0.0, 0.0], [16.0, -16.0, 32.0, 0.0], [15.75, 0.25, -0.25, 0.0], [-1e-3, 15.999, 7.5, 0.0]]);
    let out = probe::run_method(&gpu(), m, &m.defaults(), body, &pts, pts.len() as u32, 1).unwrap();
    let v = noise::values(noise::DEFAULT_SEED);
    let n = noise::SIZE as i64;
    let at = |x: i64, y: i64, z: i64| f64::from(v[((z.rem_euclid(n) * n + y.rem_euclid(n)) * n + x.rem_euclid(n)) as usize]);
    let period = f64::from(noise::PERIOD);
    let mut worst = 0f64;
    let mut spread = 0f64;
    for (p, o) in pts.iter().zip(&out) {
        let x: Vec<f64> = p[..3].iter().map(|&u| (f64::from(u) - (f64::from(u) / period).floor() * period) * f64::from(noise::TEXELS_PER_UNIT)).collect();
        let c: Vec<i64> = x.iter().map(|t| t.floor() as i64).collect();
        let f: Vec<f64> = x.iter().zip(&c).map(|(t, &ci)| t - ci as f64).collect();
        let lerp = |a: f64, b: f64, t: f64| a + (b - a) * t;
        let e = |dy: i64, dz: i64| lerp(at(c[0], c[1] + dy, c[2] + dz), at(c[0] + 1, c[1] + dy, c[2] + dz), f[0]);
        let want = lerp(lerp(e(0, 0), e(1, 0), f[1]), lerp(e(0, 1), e(1, 1), f[1]), f[2]);
        let got = f64::from(o[0]);
        assert!(got.is_finite(), "noise at {p:?} is {got}");
        worst = worst.max((got - want).abs());
        spread = spread.max(want.abs());
    }
    eprintln!("kica2024 noise texture vs CPU trilinear lattice: worst |difference| {worst:.2e} (|noise| up to {spread:.3})");
    assert!(spread > 0.3, "the lattice is flat ({spread}): nothing tested");
    assert!(worst < 1e-4, "texture noise differs from the trilinear lattice by {worst}");
}

fn glinty_scene(name: &str, id: &str, preset: &str) -> Scene {
    let mut scene = Scene::load(name).unwrap();
    scene.set_method(method(id), preset).unwrap();
    scene
}

/// Pixels of `glinty` much brighter than the same pixel of `plain` (sparkles).

#[test]
fn kica2024_levels_blend_and_grids_add() {
    // Section 3.4 (followed here), not appendix A: the three scale levels are BLENDED (weights
    // sum to 1), so the mean mask with scales on equals the two-band blend's (appendix A sums
    // them: about 1.5x the two-band mean here, 3x a single level); grids ADD, so the mean mask
    // grows like grid_count (appendix A runs grid_count + 1 grids: 4/3 more at 3).
    let m = method("kica2024");
    let pts = plane_points(1 << 16, 31, 3.0, Case::at([0.0; 3]));
    let mean = |set: &[(&str, f64)]| {
        let v = masks(m, &params_with(m, set), &pts);
        v.iter().map(|&x| f64::from(x)).sum::<f64>() / v.len() as f64
    };
    let (on, off) = (mean(&[("scale_levels", 1.0), ("grid_count", 1.0)]), mean(&[("scale_levels", 0.0), ("grid_count", 1.0)]));
    let (g1, g3) = (off, mean(&[("scale_levels", 0.0), ("grid_count", 3.0)]));
    eprintln!("kica2024: mean mask scales on {on:.5} off {off:.5} (ratio {:.3}); 1 grid {g1:.5}, 3 grids {g3:.5} (ratio {:.3})", on / off, g3 / g1);
    // 65 536 points, a few thousand sparkles each: relative standard error ~2 %.
    assert!((on / off - 1.0).abs() < 0.08, "scale levels change the mean mask by {}", on / off);
    assert!((g3 / g1 / 3.0 - 1.0).abs() < 0.08, "3 grids give {} x the mean of 1", g3 / g1);
}

#[test]
fn kica2024_texture_and_runtime_render_the_same_amount_of_sparkle() {
    // Rendered: the plane with runtime noise and with the noise texture; sparkle pixel counts
    // against `none` and the mean luminance within 15 % (one 256² image each: ~10³ sparkles).
    let r = renderer();
    let plain = glinty_scene("plane", "none", "default");
    let base = r.render_scene(&plain, 256, 256, &FrameSettings::default()).unwrap();
    let rt = r.render_scene(&glinty_scene("plane", "kica2024", "thesis"), 256, 256, &FrameSettings::default()).unwrap();
    let tx = r.render_scene(&glinty_scene("plane", "kica2024", "texture"), 256, 256, &FrameSettings::default()).unwrap();
    let (nr, nt) = (sparkle_pixels(&rt.hdr, &base.hdr), sparkle_pixels(&tx.hdr, &base.hdr));
    let mean = |v: &[[f32; 4]]| v.iter().map(|p| f64::from(luminance(*p))).sum::<f64>() / v.len() as f64;
    let (mr, mt) = (mean(&rt.hdr), mean(&tx.hdr));
    eprintln!(
        "kica2024 plane 256²: sparkle pixels runtime {nr} texture {nt} ({:+.1} %), mean luminance {mr:.4} {mt:.4} ({:+.1} %)",
        100.0 * (nt as f64 / nr as f64 - 1.0),
        100.0 * (mt / mr - 1.0)
    );
    assert!(nr > 200, "runtime noise: only {nr} sparkle pixels");
    assert!((nt as f64 / nr as f64 - 1.0).abs() < 0.15, "sparkle pixels: texture {nt} vs runtime {nr}");
    assert!((mt / mr - 1.0).abs() < 0.15, "mean luminance: texture {mt} vs runtime {mr}");
}

#[test]
fn wang2016_sparkle_chance_does_not_depend_on_the_height_in_the_cell() {
    // Issue 19: wang2016 on the sphere showed concentric rings left of the highlight. Cause: the
    // sphere centre was kept r from the cell walls, so a surface running near a lattice plane
    // (cutting its cells near a wall) met no sparkles; on a curved surface the height in the cell
    // changes slowly around the points tangent to a lattice plane, and its level sets drew rings.
    // Measured here on planes parallel to a lattice plane at 16 heights over one cell: the
    // fraction of points inside a sparkle must be the same at every height.
    let m = method("wang2016");
    let p = m.defaults();
    // The lattice's z axis in object space: the third row of WANG2016_ROT (wang2016.wgsl).
    let n = [-0.3512785f64, 0.4219059, 0.8358223];
    let e1 = {
        let t = [n[1], -n[0], 0.0];
        let l = (t[0] * t[0] + t[1] * t[1]).sqrt();
        [t[0] / l, t[1] / l, 0.0]
    };
    let e2 = [n[1] * e1[2] - n[2] * e1[1], n[2] * e1[0] - n[0] * e1[2], n[0] * e1[1] - n[1] * e1[0]];
    // View distance just above the band boundary 1.3^5: band 5 has weight 1 - 4e-4; its grid has
    // 60 density / 1.3^5 cells per object unit (WANG2016_CELLS).
    let z = 1.3f64.powi(5) * 1.0001;
    let cells = 60.0 * 5.0 / 1.3f64.powi(5);
    let base = Case { dist: z as f32, ..Case::at([0.0; 3]) };
    let heights = 16;
    let per = 8192;
    let mut rng = SplitMix64::new(19);
    let mut cases = Vec::with_capacity(heights * per);
    for j in 0..heights {
        let h = (j as f64 + 0.5) / heights as f64 / cells;
        for _ in 0..per {
            // Random points over 300 x 300 cells of the plane: about one point per 11 cells, so
            // points rarely share a cell and the coverages are nearly independent samples.
            let (u, v) = (rng.next_f64() * 300.0 / cells, rng.next_f64() * 300.0 / cells);
            let pos = [0, 1, 2].map(|i| (h * n[i] + u * e1[i] + v * e2[i]) as f32);
            cases.push(Case { pos, ..base });
        }
    }
    let mk = masks(m, &p, &cases);
    // Band 6 enters with weight 4e-4: count only band 5's sparkles.
    let cover: Vec<f64> = mk.chunks(per).map(|c| c.iter().filter(|&&x| x > 0.01).count() as f64 / per as f64).collect();
    let mean = cover.iter().sum::<f64>() / heights as f64;
    let (lo, hi) = cover.iter().fold((f64::MAX, 0.0f64), |(a, b), &c| (a.min(c), b.max(c)));
    eprintln!("wang2016 coverage over 16 heights in the cell: mean {mean:.4}, min {lo:.4}, max {hi:.4}; {cover:.3?}");
    // Coverage ~0.086 at the defaults: each estimate's relative standard error is ~3.6 %, so the
    // extremes of 16 stay within ~±9 % (measured: 0.914-1.133 of the mean with 4096 points per
    // height). With the centre kept from the walls: 0.000-0.177 (0 near a wall, 2x the mean in
    // the middle).
    assert!(mean > 0.04, "almost no sparkles ({mean})");
    assert!(lo / mean > 0.82 && hi / mean < 1.18, "coverage depends on the height in the cell: {cover:.3?}");
}
