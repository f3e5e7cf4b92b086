//! Environment lighting (env.rs, env_gpu.rs, shaders/env_*.wgsl): the white furnace, the
//! split sum against a brute-force sum over every texel of the environment, both paths, the
//! background, rotation and repeatability.

use super::support::{luminance, renderer};
use glam::Vec3;
use glints_methods::reference::{self as r, Dist};
use glints_render::env::{self, EnvImage, Environment, texel_dir};
use glints_render::{FrameSettings, Scene, ShadingPath};

/// A plane seen from (yaw, pitch) at 4 m, the centre pixel of an odd-sized image on the
/// origin, under `environment` (TOML body of [environment]), no other light.
fn plane_scene(material: &str, env_toml: &str, yaw: f32, pitch: f32) -> Scene {
    let text = format!(
        "[camera]\nyaw = {yaw}\npitch = {pitch}\ndistance = 4.0\nfov_y = 20.0\n\n[[material]]\nname = \"m\"\n{material}\n\n[[object]]\nmesh = \"plane\"\nscale = 3.0\n\n[environment]\n{env_toml}\n"
    );
    Scene::from_toml(&text, "env-test").unwrap()
}

const N: u32 = 33;

fn centre(scene: &Scene, path: ShadingPath) -> [f32; 4] {
    let o = renderer().render_scene(scene, N, N, &FrameSettings { path, ..Default::default() }).unwrap();
    o.hdr[(N / 2 * N + N / 2) as usize]
}

/// Radiance toward `v` from a point with normal +y by summing every texel of the environment
/// image: L(l) (albedo/π cos + f_s(l, v) cos) dΩ, with the CPU reference BRDF (f64), green channel.
fn brute_force(img: &EnvImage, v: Vec3, albedo: f64, alpha: f64, f0: f64, dist: Dist) -> f64 {
    // Tangent frame of the plane: t = +x, b = +z (isotropic lobes: the sign does not matter), n = +y.
    let tan = |w: Vec3| [w.x as f64, w.z as f64, w.y as f64];
    let wo = tan(v);
    let mut sum = 0.0;
    for y in 0..img.height {
        let dw = img.texel_solid_angle(y);
        for x in 0..img.width {
            let l = texel_dir(x as f64, y as f64, img.width, img.height);
            if l.y <= 0.0 {
                continue;
            }
            let wi = tan(l);
            let f = albedo / std::f64::consts::PI * wi[2] + r::specular_cos(dist, wi, wo, alpha, alpha, f0);
            sum += img.texels[(y * img.width + x) as usize][1] as f64 * f * dw;
        }
    }
    sum
}

fn eye(yaw: f32, pitch: f32) -> Vec3 {
    let (y, p) = (yaw.to_radians(), pitch.to_radians());
    Vec3::new(p.cos() * y.sin(), p.sin(), p.cos() * y.cos())
}

#[test]
fn env_white_furnace() {
    // Constant radiance 1: a white Lambert without specular (F0 = 0, seen near the normal,
    // where Schlick's grazing term vanishes) reflects ≈ 1; a white metal reflects its
    // directional albedo A + B ≤ 1, which the CPU reference gives.
    let furnace = "constant = [1.0, 1.0, 1.0]\nbackground = false";
    let lambert = plane_scene("base_color = [1.0, 1.0, 1.0]\nmetallic = 0.0\nf0_dielectric = 0.0\nroughness = 0.5", furnace, 0.0, 80.0);
    for path in [ShadingPath::Forward, ShadingPath::Deferred] {
        let c = centre(&lambert, path);
        assert!((c[1] - 1.0).abs() < 0.01, "{path:?}: white Lambert under a white furnace gives {c:?}, expected 1 within 1 %");
    }
    for (alpha, ndf, dist) in [(0.1, "ggx", Dist::Ggx), (0.5, "ggx", Dist::Ggx), (0.3, "beckmann", Dist::Beckmann)] {
        let metal = plane_scene(&format!("base_color = [1.0, 1.0, 1.0]\nmetallic = 1.0\nroughness = {alpha}\nndf = \"{ndf}\""), furnace, 0.0, 50.0);
        let o = renderer().render_scene(&metal, N, N, &FrameSettings::default()).unwrap();
        let worst = o.hdr.iter().filter(|p| p[3] > 0.0).map(|p| p[1]).fold(0f32, f32::max);
        assert!(worst <= 1.005, "{ndf} α {alpha}: a white metal reflects {worst} > 1 under a white furnace");
        let c = o.hdr[(N / 2 * N + N / 2) as usize][1] as f64;
        let (a, b) = env::split_sum_ab(dist, alpha, (50f64).to_radians().sin(), 64);
        assert!((c - (a + b)).abs() < 0.02 * (a + b), "{ndf} α {alpha}: furnace {c} vs directional albedo {}", a + b);
        assert!(c > 0.5, "{ndf} α {alpha}: furnace {c} is implausibly dark");
    }
}

#[test]
fn env_split_sum_matches_brute_force_sampling() {
    // Against the sum over all 1024 × 512 texels of the same environment (what Monte Carlo
    // sampling converges to, without its noise), centre pixel of a plane, green channel.
    // Cases: (environment, its TOML, camera yaw and pitch, the bound for (dielectric, metals)).
    // The split sum is exact for a constant environment and close for a smooth one (within
    // 2 %, measured ≤ 1.7 %). A small bright sun is its known weakness for metals: in a rough
    // lobe's tail the prefilter weights by r·l where the BRDF has n·l (measured 9–28 % low),
    // and on a narrow lobe's axis the interpolation between α levels of a peaked response
    // (measured 16 % high at α 0.2). Those cases are measured and bounded loosely (30 %), not
    // hidden; diffuse-dominated materials stay within 2 % under the sun too.
    let sky = "[environment.sky]\nsun = [0.0, 0.0, 0.0]";
    let sun_in_tail = "";
    let sun_in_lobe = "[environment.sky]\nsun_elevation = 80.0";
    let cases = [
        ("sky", sky, 0.0, 80.0, 0.02, 0.02),
        ("sky", sky, 30.0, 60.0, 0.02, 0.02),
        ("sun+sky, sun on the lobe's axis", sun_in_lobe, 225.0, 80.0, 0.02, 0.30),
        ("sun+sky, sun 62° off the lobe's axis", sun_in_tail, 0.0, 80.0, 0.02, 0.30),
        ("sun+sky, sun 62° off the lobe's axis", sun_in_tail, 30.0, 60.0, 0.02, 0.30),
    ];
    let mut report = Vec::new();
    let mut failed = Vec::new();
    for (env_name, env_toml, yaw, pitch, tol_dielectric, tol_metal) in cases {
        for (mat, albedo, alpha, f0, metallic) in [("grey dielectric α 0.3", 0.5, 0.3, 0.04, 0.0), ("metal α 0.5", 1.0, 0.5, 1.0, 1.0), ("metal α 0.2", 1.0, 0.2, 1.0, 1.0)] {
            let m = format!("base_color = [{albedo}, {albedo}, {albedo}]\nmetallic = {metallic}\nf0_dielectric = 0.04\nroughness = {alpha}");
            let scene = plane_scene(&m, env_toml, yaw, pitch);
            let img = scene.environment.as_ref().unwrap().image().unwrap();
            let want = brute_force(&img, eye(yaw, pitch), albedo * (1.0 - metallic), alpha, f0, Dist::Ggx);
            let got = centre(&scene, ShadingPath::Forward)[1] as f64;
            let err = (got - want).abs() / want;
            let tol = if metallic > 0.0 { tol_metal } else { tol_dielectric };
            let line = format!("{env_name}, {mat}, view {:.0}° from the normal: split sum {got:.5}, brute force {want:.5}, error {:.2} % (bound {:.0} %)", 90.0 - pitch, 100.0 * err, 100.0 * tol);
            if !(err < tol) {
                failed.push(line.clone());
            }
            report.push(line);
        }
    }
    eprintln!("{}", report.join("\n"));
    assert!(failed.is_empty(), "beyond the bound:\n{}\n\nall:\n{}", failed.join("\n"), report.join("\n"));
}

#[test]
fn env_forward_equals_deferred_and_frames_repeat() {
    let mut scene = Scene::load("sphere").unwrap();
    scene.lights.clear();
    scene.environment = Some(Environment::default());
    let r = renderer();
    let f = r.render_scene(&scene, 64, 64, &FrameSettings::default()).unwrap();
    let f2 = r.render_scene(&scene, 64, 64, &FrameSettings::default()).unwrap();
    assert_eq!(f.hdr, f2.hdr, "a static environment and camera gave two different images");
    assert_eq!(f.ldr, f2.ldr);
    let d = r.render_scene(&scene, 64, 64, &FrameSettings { path: ShadingPath::Deferred, ..Default::default() }).unwrap();
    let mut diffs: Vec<f32> = f.hdr.iter().zip(&d.hdr).filter(|(a, _)| a[3] > 0.0).map(|(a, b)| (luminance(*a) - luminance(*b)).abs() / luminance(*a).max(1e-3)).collect();
    diffs.sort_by(f32::total_cmp);
    let p99 = diffs[diffs.len() * 99 / 100];
    assert!(p99 < 0.01, "forward and deferred differ under the environment: 99th percentile {p99}");
    // Every covered pixel is lit (the environment reaches every normal) and finite.
    assert!(f.hdr.iter().filter(|p| p[3] > 0.0).all(|p| luminance(*p) > 0.0 && p.iter().all(|c| c.is_finite())));
}

#[test]
fn env_rotation_turns_the_lighting_and_the_background() {
    let mut scene = Scene::load("sphere").unwrap();
    scene.lights.clear();
    scene.environment = Some(Environment::default());
    let r = renderer();
    let at = |rot: f32| {
        let mut s = scene.clone();
        s.environment.as_mut().unwrap().rotation_deg = rot;
        r.render_scene(&s, 64, 64, &FrameSettings::default()).unwrap()
    };
    let (a, b, full) = (at(0.0), at(120.0), at(360.0));
    let rel = |x: &[[f32; 4]], y: &[[f32; 4]]| x.iter().zip(y).map(|(p, q)| (luminance(*p) - luminance(*q)).abs()).sum::<f32>() / x.iter().map(|p| luminance(*p)).sum::<f32>();
    assert!(rel(&a.hdr, &b.hdr) > 0.05, "turning the environment by 120° did not change the lighting");
    assert!(rel(&a.hdr, &full.hdr) < 1e-3, "a full turn changed the lighting");
    // The background: uncovered pixels show the environment (not a constant), and it turns too.
    let uncovered: Vec<usize> = a.hdr.iter().enumerate().filter(|(_, p)| p[3] == 0.0).map(|(i, _)| i).collect();
    assert!(uncovered.len() > 100);
    let distinct: std::collections::HashSet<[u8; 4]> = uncovered.iter().map(|&i| a.ldr[i]).collect();
    assert!(distinct.len() > 5, "the background is one colour: {distinct:?}");
    // The sky's gradient is the same all around +y: the background turns visibly with an
    // environment that varies with azimuth, a 64 × 32 EXR from red (u = 0) to blue (u = 1).
    let dir = std::env::temp_dir().join(format!("glints-env-bg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("ramp.exr");
    image::Rgba32FImage::from_fn(64, 32, |x, _| image::Rgba([1.0 - x as f32 / 63.0, 0.3, x as f32 / 63.0, 1.0])).save_with_format(&path, image::ImageFormat::OpenExr).unwrap();
    let mut ramp = scene.clone();
    ramp.environment = Some(Environment::from_arg(path.to_str().unwrap()).unwrap());
    let c = r.render_scene(&ramp, 64, 64, &FrameSettings::default()).unwrap();
    ramp.environment.as_mut().unwrap().rotation_deg = 120.0;
    let d = r.render_scene(&ramp, 64, 64, &FrameSettings::default()).unwrap();
    let changed = uncovered.iter().filter(|&&i| c.ldr[i] != d.ldr[i]).count();
    assert!(changed > uncovered.len() / 2, "the background did not turn with the environment ({changed} of {} pixels changed)", uncovered.len());
    let _ = std::fs::remove_dir_all(&dir);
    // background = false: the scene's background colour again.
    let mut plain = scene.clone();
    plain.environment.as_mut().unwrap().background = false;
    let p = r.render_scene(&plain, 64, 64, &FrameSettings::default()).unwrap();
    let first = p.ldr[uncovered[0]];
    assert!(uncovered.iter().all(|&i| p.ldr[i] == first), "background = false still draws the environment");
    assert_eq!(p.hdr, a.hdr, "the background flag changed the shading");
}

#[test]
fn env_scene_errors_name_the_field() {
    let bad = |body: &str| {
        let text = format!("[[material]]\nname = \"m\"\n[[object]]\nmesh = \"plane\"\n[environment]\n{body}\n");
        Scene::from_toml(&text, "bad.toml").unwrap_err().to_string()
    };
    assert!(bad("intensity = -1.0").contains("intensity"));
    assert!(bad("rotation = nan").contains("rotation"));
    assert!(bad("file = \"a.hdr\"\nconstant = [1.0, 1.0, 1.0]").contains("one of"));
    assert!(bad("[environment.sky]\nsun_elevation = 120.0").contains("sun_elevation"));
    assert!(bad("[environment.sky]\nzenith = [1.0, -1.0, 0.0]").contains("zenith"));
    assert!(bad("colour = 1").contains("colour"));
    // A missing file is found when the environment is made (upload), naming the file.
    let text = "[[material]]\nname = \"m\"\n[[object]]\nmesh = \"plane\"\n[environment]\nfile = \"no-such-sky.hdr\"\n";
    let s = Scene::from_toml(text, "/tmp/x.toml").unwrap();
    let e = renderer().upload(&s).err().expect("a missing environment file uploads").to_string();
    assert!(e.contains("no-such-sky.hdr") && e.contains("cannot be read"), "{e}");
}

#[test]
fn env_every_method_shades_the_environment_in_both_paths() {
    // Every method that declares the environment (all of them) renders the sphere under the
    // default sky with no other light, in both paths: every covered pixel finite and lit.
    // Drawing deliot2023, chermain2020 and kemppinen2025 forward segfaulted in Mesa 22.3's
    // lavapipe while the environment's values were a uniform binding of their own in group 0
    // (now Frame.env; issue 21).
    let r = renderer();
    for m in glints_methods::methods() {
        assert!(m.contract.lights.shades_environment(), "{} does not shade the environment", m.id);
        let mut scene = Scene::load("sphere").unwrap();
        scene.set_method(m, "default").unwrap();
        scene.lights.clear();
        scene.environment = Some(Environment::default());
        for path in [ShadingPath::Forward, ShadingPath::Deferred] {
            let o = r.render_scene(&scene, 48, 48, &FrameSettings { path, ..Default::default() }).unwrap();
            let covered: Vec<[f32; 4]> = o.hdr.iter().copied().filter(|p| p[3] > 0.0).collect();
            assert!(covered.len() > 200, "{} {path:?}: the sphere covers {} pixels", m.id, covered.len());
            assert!(covered.iter().all(|p| p.iter().all(|c| c.is_finite())), "{} {path:?}: non-finite pixels under the environment", m.id);
            let lit = covered.iter().filter(|p| luminance(**p) > 1e-4).count();
            assert!(lit == covered.len(), "{} {path:?}: {} of {} covered pixels are black under the sky", m.id, covered.len() - lit, covered.len());
        }
    }
}
