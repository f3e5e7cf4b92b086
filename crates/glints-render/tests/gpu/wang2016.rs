//! The sparkle-grid methods `wang2016`, `kica2024` and `shopf` through the method contract, on
//! the GPU (probe kernels over the real WGSL, kica2024's noise texture bound as the renderer
//! binds it), and rendered:
//! * finite and non-negative over grazing angles, degenerate and huge footprints and distances,
//!   every parameter at the ends of its range; deterministic; glints off = the smooth BRDF;
//! * per light, the eval is the documented formula of the prepared mask (CPU Ward lobe);
//! * the material seed decorrelates objects; the distance bands keep the sparkle size on screen
//!   and blend without a jump; the EWA-like stretch lengthens sparkles along the footprint;
//! * kica2024: runtime noise and the noise texture give sparkles of the same statistics;
//! * renders: goldens on plane and sphere, sparkles from point, spot and directional lights,
//!   forward = deferred.

use super::support::{check_golden, f3, gpu, luminance, params_with, renderer, sparkle_pixels};
use glints_methods::reference::{self as r, Dist};
use glints_methods::rng::SplitMix64;
use glints_methods::{MethodInfo, ParamValues};
use glints_render::{FrameSettings, Scene, ShadingPath, probe};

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

/// Every parameter at both ends of its range (others default), all at min, all at max.
fn param_sets(m: &MethodInfo) -> Vec<ParamValues> {
    super::support::range_end_params(m)
}

#[test]
fn sparkle_methods_finite_and_non_negative_everywhere() {
    let degs = [0.0f64, 30.0, 60.0, 85.0, 89.0, 89.9, 90.0];
    let derivs: [([f32; 3], [f32; 3]); 7] = [
        ([0.0; 3], [0.0; 3]),                    // zero
        ([1e-20, 0.0, 0.0], [0.0, 1e-20, 0.0]),  // tiny
        ([2e-3, 0.0, 0.0], [0.0, 2e-3, 0.0]),    // ordinary
        ([1e-3, 1e-3, 0.0], [2e-3, 2e-3, 0.0]),  // singular (parallel)
        ([1e-3, 0.0, 0.0], [0.0, 0.5, 0.1]),     // extreme anisotropy (grazing)
        ([30.0, 0.0, 0.0], [0.0, -20.0, 5.0]),   // huge
        ([1e30, 0.0, 1e30], [0.0, 1e30, -1e30]), // absurd
    ];
    let dists = [0.0f32, 1e-6, 0.5, 3.0, 1e4, 1e30];
    let positions = [[0.3f32, -0.2, 0.0], [1e4, -3e3, 7.0], [-1e7, 1e7, 1e7]];
    let mut cases = Vec::new();
    for &ti in &degs {
        for &to in &[0.0f64, 45.0, 89.9] {
            for (k, &(dx, dy)) in derivs.iter().enumerate() {
                for (j, &dist) in dists.iter().enumerate() {
                    let alpha = [0.001f32, 0.3, 1.0][(k + j) % 3];
                    cases.push(Case {
                        wi: r::sph(ti.to_radians(), 0.4 + k as f64),
                        wo: r::sph(to.to_radians(), 2.0 + j as f64),
                        glints: true,
                        dist,
                        pos: positions[(k + 2 * j) % 3],
                        alpha,
                        dx,
                        dy,
                        seed: (k * 7 + j) as u32,
                    });
                }
            }
        }
    }
    // Mirror configurations (the lobes' peaks) over many points, and lights below the horizon.
    cases.extend(plane_points(2000, 3, 2.0, Case::at([0.0; 3])));
    cases.extend(plane_points(200, 4, 2.0, Case { wi: [0.0, 0.6, -0.8], ..Case::at([0.0; 3]) }));
    for id in IDS {
        let m = method(id);
        let mut sparkling = 0usize;
        for p in param_sets(m) {
            let out = run(m, &p, &cases);
            for (k, v) in out.iter().enumerate() {
                assert!(v.iter().all(|c| c.is_finite() && *c >= 0.0), "{id} params {:?}: case {k} {:?} gives {v:?}", p.values, cases[k]);
                sparkling += usize::from(v[3] > 0.0);
            }
        }
        // Not vacuous: sparkles do appear in the sweep.
        eprintln!("{id}: {sparkling} sparkling outputs in the finite sweep");
        assert!(sparkling > cases.len() / 50, "{id}: only {sparkling} outputs with a sparkle");
    }
}

#[test]
fn sparkle_methods_deterministic_and_glints_off_is_the_smooth_brdf() {
    let cases = plane_points(4096, 9, 2.0, Case::at([0.0; 3]));
    let off: Vec<Case> = cases.iter().map(|c| Case { glints: false, ..*c }).collect();
    for id in IDS {
        let m = method(id);
        let a = run(m, &m.defaults(), &cases);
        let b = run(m, &m.defaults(), &cases);
        // Bit-identical re-runs (would catch reading uninitialized or racy data).
        assert!(a.iter().zip(&b).all(|(x, y)| x.map(f32::to_bits) == y.map(f32::to_bits)), "{id}: two runs differ");
        let o = run(m, &m.defaults(), &off);
        let want = r::specular_cos(Dist::Ggx, off[0].wi, off[0].wo, 0.3, 0.3, 1.0);
        for v in &o {
            // Glints off: no mask, and exactly the material's Cook-Torrance term (CPU reference).
            assert_eq!(v[3], 0.0, "{id}: mask with glints off");
            assert!((f64::from(v[0]) - want).abs() <= 2e-3 * want, "{id}: glints off gives {} vs smooth {want}", v[0]);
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

fn glinty_scene(name: &str, id: &str, preset: &str) -> Scene {
    let mut scene = Scene::load(name).unwrap();
    scene.set_method(method(id), preset).unwrap();
    scene
}

#[test]
fn golden_sparkle_methods_plane_and_sphere() {
    let r = renderer();
    for id in IDS {
        for name in ["plane", "sphere"] {
            let o = r.render_scene(&glinty_scene(name, id, "default"), 160, 160, &FrameSettings::default()).unwrap();
            assert!(o.hdr.iter().all(|p| p.iter().all(|c| c.is_finite() && *c >= 0.0)), "{id}-{name}: non-finite or negative radiance");
            check_golden(&format!("{id}-{name}"), 160, 160, &o.ldr);
        }
    }
}

/// Pixels of `glinty` much brighter than the same pixel of `plain` (sparkles).

#[test]
fn sparkles_from_point_spot_and_directional_lights() {
    // SPEC §1: every method gives glints from all three light types. The plane of the light
    // test in render.rs, with each method against `none`.
    let r = renderer();
    for (kind, plain) in super::support::light_type_planes() {
        for path in [ShadingPath::Forward, ShadingPath::Deferred] {
            let fs = FrameSettings { path, ..Default::default() };
            let base = r.render_scene(&plain, 128, 128, &fs).unwrap();
            for id in IDS {
                let mut s = plain.clone();
                s.set_method(method(id), "default").unwrap();
                if id == "shopf" {
                    // shopf's star-shaped sparkles are sparse by design (3-7 pixels here at the
                    // default sharpness 7; they cover ~0.5 % of the surface): fatter stars, so the
                    // count says something.
                    for m in s.materials.iter_mut().filter(|m| m.glinty) {
                        m.params.set("sharpness", 4.0).unwrap();
                    }
                }
                let o = r.render_scene(&s, 128, 128, &fs).unwrap();
                let n = sparkle_pixels(&o.hdr, &base.hdr);
                eprintln!("{id} {kind} {path:?}: {n} sparkle pixels");
                let min = if id == "shopf" { 20 } else { 200 };
                assert!(n >= min, "{id}: only {n} sparkle pixels under a {kind} light ({path:?} path)");
            }
        }
    }
}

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
fn sparkle_methods_forward_equals_deferred() {
    // The same sparkles in the same places on both paths: the deferred attribute rebuild gives
    // the object-space position, view distance and view vector the grids use.
    let r = renderer();
    for id in IDS {
        for name in ["plane", "sphere"] {
            let scene = glinty_scene(name, id, "default");
            let f = r.render_scene(&scene, 160, 160, &FrameSettings { path: ShadingPath::Forward, ..Default::default() }).unwrap();
            let d = r.render_scene(&scene, 160, 160, &FrameSettings { path: ShadingPath::Deferred, ..Default::default() }).unwrap();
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
            eprintln!("{id} {name}: forward vs deferred relative L1 {l1:.2e}, {differ} of {covered} pixels differ by > 5 %");
            // A re-drawn sparkle pattern differs in most sparkle pixels (L1 of order 0.5).
            assert!(l1 < 0.02 && differ * 200 < covered, "{id} {name}: forward and deferred differ (L1 {l1}, {differ} pixels)");
        }
    }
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
