//! Tiled light culling: with 135 short-range lights the culled image equals the brute-force
//! one in both paths, and the tiles really hold far fewer lights than the scene.

use super::support::{luminance, renderer};
use glints_render::{FrameSettings, Scene, ShadingPath, Targets};

/// 135 lights (point and spot, ranges 2.5–5 m) over a 40 m ground with a few objects, plus a
/// weak directional moon (never culled) — the shape of the thesis's night scene.
pub fn many_lights_scene() -> Scene {
    let mut t = String::from(
        "[camera]\npitch = 35.0\ndistance = 26.0\nyaw = 20.0\n\
         [[material]]\nname = \"ground\"\nbase_color = [0.3, 0.3, 0.32]\nmetallic = 0.0\nroughness = 0.3\n\
         [[material]]\nname = \"shiny\"\nbase_color = [0.05, 0.05, 0.06]\nmetallic = 0.0\nroughness = [0.1, 0.25]\n\
         [[object]]\nmesh = \"plane\"\nmaterial = \"ground\"\nscale = 20.0\n",
    );
    for (i, (x, z)) in [(-6.0, -4.0), (3.0, 2.0), (8.0, -7.0), (-9.0, 6.0)].iter().enumerate() {
        let mesh = ["sphere", "cube", "capsule", "model"][i];
        t += &format!("[[object]]\nmesh = \"{mesh}\"\nmaterial = \"shiny\"\nposition = [{x}, 1.0, {z}]\n");
    }
    for i in 0..135 {
        let (gx, gz) = ((i % 15) as f32, (i / 15) as f32);
        let (x, z) = (-17.5 + gx * 2.5, -16.0 + gz * 4.0);
        let range = 2.5 + (i % 5) as f32 * 0.6;
        let color = [[1.0, 0.8, 0.5], [0.6, 0.8, 1.0], [1.0, 0.5, 0.4]][i % 3];
        if i % 4 == 0 {
            t += &format!("[[light]]\ntype = \"spot\"\nposition = [{x}, 3.0, {z}]\ndirection = [0.0, -1.0, 0.2]\nrange = {range}\nintensity = 30.0\ncolor = {color:?}\nouter_angle = 40.0\n");
        } else {
            t += &format!("[[light]]\ntype = \"point\"\nposition = [{x}, 0.8, {z}]\nrange = {range}\nintensity = 4.0\ncolor = {color:?}\n");
        }
    }
    t += "[[light]]\ntype = \"directional\"\ndirection = [0.2, -1.0, 0.3]\nintensity = 0.05\ncolor = [0.6, 0.7, 1.0]\n";
    Scene::from_toml(&t, "many lights").unwrap()
}

#[test]
fn culled_equals_brute_force_with_135_lights() {
    let r = renderer();
    let scene = many_lights_scene();
    assert_eq!(scene.lights.len(), 136);
    let (w, h) = (192, 128);
    for path in [ShadingPath::Forward, ShadingPath::Deferred] {
        let targets = Targets::new(&r.gpu, w, h).unwrap();
        let gs = r.upload(&scene).unwrap();
        r.render(&gs, &targets, &FrameSettings { path, cull_lights: false, ..Default::default() }).unwrap();
        let brute = r.read_hdr(&targets).unwrap();
        r.render(&gs, &targets, &FrameSettings { path, cull_lights: true, ..Default::default() }).unwrap();
        let culled = r.read_hdr(&targets).unwrap();
        let counts = r.read_tile_light_counts(&targets, 136).unwrap();
        // Skipped lights contribute exactly 0 and the kept ones are summed in the same order,
        // so the images are bit-identical; any wrongly culled light shows as a difference.
        let differing = brute.iter().zip(&culled).filter(|(a, b)| a != b).count();
        assert_eq!(differing, 0, "{path:?}: {differing} pixels differ between culled and brute force");
        let lit = culled.iter().filter(|p| luminance(**p) > 1e-3).count();
        assert!(lit > (w * h / 4) as usize, "{path:?}: only {lit} lit pixels: the test scene is too dark to test anything");
        let mean = counts.iter().map(|&c| c as f64).sum::<f64>() / counts.len() as f64;
        let max = *counts.iter().max().unwrap();
        eprintln!("{path:?}: lights per tile mean {mean:.1}, max {max} of 136");
        assert!(mean < 40.0, "{path:?}: culling keeps {mean} lights per tile on average");
        assert!(counts.iter().all(|&c| c >= 1), "the directional light must be in every tile");
    }
}
