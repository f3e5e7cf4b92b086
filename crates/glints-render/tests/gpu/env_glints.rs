//! Glints under the environment (issue 21 step 4; Kneiphof & Klein 2025 on deliot2023): the
//! energy against the smooth split sum, rotation moves the sparkles, repeatability. Renders on
//! whatever adapter the suite finds (lavapipe in CI).

use super::support::{luminance, renderer};
use glints_render::env::Environment;
use glints_render::{FrameSettings, Scene, ShadingPath};

/// Side of the test images (pixels). 160² over a 6 m plane at 4 m: ~25 000 covered pixels.
const SIZE: u32 = 160;

/// A metal plane with deliot2023 under `env_toml`, seen from azimuth 225°, 35° up: the default
/// sun (azimuth 45°, elevation 35°) is in the mirror direction of the plane's centre.
fn scene(env_toml: &str, roughness: f32) -> Scene {
    let text = format!(
        "[camera]\nyaw = 225.0\npitch = 35.0\ndistance = 4.0\nfov_y = 30.0\n\n[[material]]\nname = \"m\"\nbase_color = [0.9, 0.9, 0.9]\nmetallic = 1.0\nroughness = {roughness}\nmethod = \"deliot2023\"\n\n[[object]]\nmesh = \"plane\"\nscale = 3.0\n\n[environment]\nbackground = false\n{env_toml}\n"
    );
    Scene::from_toml(&text, "env-glints-test").unwrap()
}

/// (glints on, glints off) HDR images of `s`.
fn pair(s: &Scene, path: ShadingPath) -> (Vec<[f32; 4]>, Vec<[f32; 4]>) {
    let settings = FrameSettings { path, ..Default::default() };
    let on = renderer().render_scene(s, SIZE, SIZE, &settings).unwrap().hdr;
    let mut off = s.clone();
    off.materials.iter_mut().for_each(|m| m.glints_on = false);
    (on, renderer().render_scene(&off, SIZE, SIZE, &settings).unwrap().hdr)
}

/// Sum of the luminance of covered pixels.
fn energy(img: &[[f32; 4]]) -> f64 {
    img.iter().filter(|p| p[3] > 0.0).map(|p| luminance(*p) as f64).sum()
}

/// Pixels whose glint luminance is over 3× the smooth one: the sparkles.
fn sparkles(on: &[[f32; 4]], off: &[[f32; 4]]) -> std::collections::HashSet<usize> {
    on.iter().zip(off).enumerate().filter(|(_, (a, b))| a[3] > 0.0 && luminance(**a) > 3.0 * luminance(**b).max(1e-6)).map(|(i, _)| i).collect()
}

/// Glints/smooth energy pooled over the material seeds 1..=seeds (the sun's sparse glints are
/// heavy-tailed: one image's ratio scatters by ~1.5 % at 160², and is more often below 1 than
/// above; measured on lavapipe: 0.974, 0.999, 1.008, 0.980 for seeds 1-4 at α 0.15, pooled
/// 0.990; 8 seeds: 0.9985 at 0°, 0.987 at 20°, 0.982 at 30°; with a 2° or 5° sun, 2 seeds,
/// 1.0015 and 1.0016), and the sparkle set of seed 1.
fn pooled(s: &Scene, path: ShadingPath, seeds: u32) -> (f64, std::collections::HashSet<usize>) {
    let (mut a, mut b, mut first) = (0.0, 0.0, None);
    for seed in 1..=seeds {
        let mut s = s.clone();
        s.materials.iter_mut().for_each(|m| m.base.seed = seed);
        let (on, off) = pair(&s, path);
        assert!(on.iter().all(|p| p.iter().all(|c| c.is_finite() && *c >= 0.0)), "{path:?} seed {seed}: a non-finite or negative pixel");
        a += energy(&on);
        b += energy(&off);
        first.get_or_insert_with(|| sparkles(&on, &off));
    }
    (a / b, first.unwrap_or_default())
}

const SKY: &str = "[environment.sky]\nsun = [0.0, 0.0, 0.0]";
const SUN_SKY: &str = "";

#[test]
fn env_glints_energy_matches_the_split_sum() {
    // Issue 21's must-show: deliot2023 with glints under the environment within 2 % of its smooth
    // split-sum result (glints off), under the procedural sky without a sun and under the
    // default sun + sky (the sun ~45 000× the sky), both paths, two roughnesses; 160² images,
    // the sun's energy pooled over 4 material seeds (`pooled`).
    for (name, env, seeds) in [("sky", SKY, 1), ("sun+sky", SUN_SKY, 4)] {
        for alpha in [0.15f32, 0.3] {
            let s = scene(env, alpha);
            for path in [ShadingPath::Forward, ShadingPath::Deferred] {
                let (ratio, sp) = pooled(&s, path, seeds);
                eprintln!("env glints {name} α {alpha} {path:?}: energy glints/smooth {ratio:.4} ({seeds} seeds), {} sparkle pixels (seed 1)", sp.len());
                assert!((ratio - 1.0).abs() < 0.02, "{name} α {alpha} {path:?}: glints under the environment carry {ratio} of the split sum's energy (2 % allowed)");
                if name == "sun+sky" {
                    assert!(sp.len() > 20, "{name} α {alpha} {path:?}: only {} sparkles under the sun: the glints are missing", sp.len());
                }
            }
        }
    }
    // A wider sun (2°: ~14× the solid angle, many more microfacets see it, far less scatter):
    // the estimator's expectation is the split sum, so the ratio is much closer to 1.
    let (ratio, sp) = pooled(&scene("[environment.sky]\nsun_diameter = 2.0", 0.15), ShadingPath::Forward, 2);
    eprintln!("env glints 2° sun: energy glints/smooth {ratio:.4}, {} sparkle pixels", sp.len());
    assert!((ratio - 1.0).abs() < 0.005, "a 2° sun: glints carry {ratio} of the split sum (0.5 % allowed)");
    assert!(sp.len() > 20, "a 2° sun: only {} sparkles", sp.len());
}

#[test]
fn env_glints_sky_without_sun_sparkles_less_than_with_it() {
    // A control of the model: the same microfacets under a sky of low contrast (no sun) hold
    // far fewer sparkles than under the sun, where few microfacets see a very bright region.
    let (on, off) = pair(&scene(SKY, 0.15), ShadingPath::Forward);
    let (on_sun, off_sun) = pair(&scene(SUN_SKY, 0.15), ShadingPath::Forward);
    let (n, n_sun) = (sparkles(&on, &off).len(), sparkles(&on_sun, &off_sun).len());
    assert!(n * 4 < n_sun, "sky alone {n} sparkle pixels, sun + sky {n_sun}");
    // And the glints are not the smooth image: some pixels differ.
    let differ = on_sun.iter().zip(&off_sun).filter(|(a, b)| (luminance(**a) - luminance(**b)).abs() > 0.05 * luminance(**b)).count();
    assert!(differ > 100, "glints on and off differ in {differ} pixels only");
}

#[test]
fn env_glints_rotation_moves_the_sparkles_and_keeps_the_mean() {
    // Issue 21's must-show: turning the environment moves the glints (the sparkle set changes)
    // and keeps their mean (each rotation's glints within 2 % of its own split sum, pooled over
    // 8 seeds). 20°: the sun's highlight moves across the plane; the cells that sparkle in
    // both images are those where the highlights overlap (the random numbers belong to the
    // surface cell, as in the authors' code, so a cell that still sees the sun may still pass).
    let at = |rot: f32| {
        let mut s = scene(SUN_SKY, 0.15);
        s.environment.as_mut().unwrap().rotation_deg = rot;
        pooled(&s, ShadingPath::Forward, 8)
    };
    let (ra, sa) = at(0.0);
    let (rb, sb) = at(20.0);
    let common = sa.intersection(&sb).count();
    let union = sa.union(&sb).count();
    let jaccard = common as f64 / union.max(1) as f64;
    eprintln!("env glints rotation 0° vs 20°: {} and {} sparkle pixels, {common} in both (Jaccard {jaccard:.3}); energy ratios {ra:.4}, {rb:.4}", sa.len(), sb.len());
    assert!(sa.len() > 20 && sb.len() > 20, "too few sparkles to compare: {} and {}", sa.len(), sb.len());
    // Measured on lavapipe: 898 and 922 sparkle pixels, 435 in both (Jaccard 0.31); a static
    // environment gives Jaccard 1 (env_glints_repeat_and_paths_agree: identical images).
    assert!(jaccard < 0.5, "turning the environment by 20° left most sparkles in place (Jaccard {jaccard})");
    for (rot, ratio) in [(0, ra), (20, rb)] {
        assert!((ratio - 1.0).abs() < 0.02, "rotation {rot}°: glints carry {ratio} of the split sum");
    }
}

#[test]
fn env_glints_repeat_and_paths_agree() {
    // A static environment and camera give the same image twice (bit for bit), in both paths,
    // and the two paths agree (as tests/gpu/paths.rs requires for point lights).
    let s = scene(SUN_SKY, 0.15);
    let r = renderer();
    let render = |path| r.render_scene(&s, SIZE, SIZE, &FrameSettings { path, ..Default::default() }).unwrap();
    let f = render(ShadingPath::Forward);
    assert_eq!(f.hdr, render(ShadingPath::Forward).hdr, "forward: a static environment and camera gave two images");
    let d = render(ShadingPath::Deferred);
    assert_eq!(d.hdr, render(ShadingPath::Deferred).hdr, "deferred: a static environment and camera gave two images");
    let mut diffs: Vec<f32> = f.hdr.iter().zip(&d.hdr).filter(|(a, _)| a[3] > 0.0).map(|(a, b)| (luminance(*a) - luminance(*b)).abs() / luminance(*a).max(1e-3)).collect();
    diffs.sort_by(f32::total_cmp);
    let p99 = diffs[diffs.len() * 99 / 100];
    assert!(p99 < 0.01, "forward and deferred glints under the environment differ: 99th percentile {p99}");
}

#[test]
fn env_glints_off_and_other_methods_keep_the_smooth_split_sum() {
    // Glints off, deliot2023's environment term is the smooth split sum of its material: the
    // same image as `none` with the same material (whose adapter's method_eval_env is 1).
    let mut s = scene(SUN_SKY, 0.3);
    s.materials.iter_mut().for_each(|m| m.glints_on = false);
    let d = renderer().render_scene(&s, 64, 64, &FrameSettings::default()).unwrap().hdr;
    let none = glints_methods::method("none").unwrap();
    s.set_method(none, "default").unwrap();
    let n = renderer().render_scene(&s, 64, 64, &FrameSettings::default()).unwrap().hdr;
    let worst = d.iter().zip(&n).filter(|(a, _)| a[3] > 0.0).map(|(a, b)| (luminance(*a) - luminance(*b)).abs() / luminance(*b).max(1e-3)).fold(0f32, f32::max);
    assert!(worst < 1e-3, "deliot2023 glints off under the environment differs from none by {worst}");
    let _ = Environment::default();
}



#[test]
fn env_glints_region_maps_are_made_at_load_and_timed() {
    // The environment's GPU data, the filtered region maps included where asked for, is made
    // once per environment (not per frame); both times on this adapter are printed for the
    // docs. Its levels are the CPU partition's; without the maps they are 0 and unused.
    let gpu = super::support::gpu();
    let e = Environment::default();
    let time = |regions: bool| {
        let t = std::time::Instant::now();
        let g = glints_render::env_gpu::EnvGpu::new(&gpu, &e, regions).unwrap();
        gpu.device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
        (g, t.elapsed().as_secs_f64())
    };
    let (plain, t0) = time(false);
    let (g, t1) = time(true);
    eprintln!("env glints: EnvGpu::new without region maps {t0:.2} s, with them {t1:.2} s (radiance chain, irradiance; + region chain)");
    let r = e.image().unwrap().regions();
    assert!(g.has_regions && !plain.has_regions);
    assert_eq!(g.levels, r.levels);
    assert_eq!(plain.levels, [0.0; 4]);
    assert!(g.levels[3] > 1000.0 * g.levels[2], "the sun is not its own region: {:?}", g.levels);
}
