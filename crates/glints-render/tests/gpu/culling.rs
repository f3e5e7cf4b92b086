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

/// Renders `scene` on `path` without and then with light culling into one set of targets:
/// (the uploaded scene; the targets, holding the culled frame's lists; the brute-force image;
/// the culled image).
fn brute_and_culled(scene: &Scene, w: u32, h: u32, path: ShadingPath) -> (glints_render::renderer::GpuScene, Targets, Vec<[f32; 4]>, Vec<[f32; 4]>) {
    let r = renderer();
    let targets = Targets::new(&r.gpu, w, h).unwrap();
    let gs = r.upload(scene).unwrap();
    r.render(&gs, &targets, &FrameSettings { path, cull_lights: false, ..Default::default() }).unwrap();
    let brute = r.read_hdr(&targets).unwrap();
    r.render(&gs, &targets, &FrameSettings { path, cull_lights: true, ..Default::default() }).unwrap();
    let culled = r.read_hdr(&targets).unwrap();
    (gs, targets, brute, culled)
}

#[test]
fn culled_equals_brute_force_with_135_lights() {
    let r = renderer();
    let scene = many_lights_scene();
    assert_eq!(scene.lights.len(), 136);
    let (w, h) = (192, 128);
    for path in [ShadingPath::Forward, ShadingPath::Deferred] {
        let (gs, targets, brute, culled) = brute_and_culled(&scene, w, h, path);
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
        // The directional light is in every tile with geometry (the deferred path leaves tiles
        // without any covered pixel empty: nothing there is shaded).
        let covered = tile_coverage(&culled, w, h);
        for (i, (&c, &cov)) in counts.iter().zip(&covered).enumerate() {
            assert!(c >= 1 || (path == ShadingPath::Deferred && !cov), "{path:?}: tile {i} (covered: {cov}) lost the directional light");
        }
        // Statistics: the lists hold every light that reaches a pixel (the image test above is
        // the exact check; this is its mean), and the depth bounds and cones make them shorter
        // than the frustum-only test.
        let st = r.light_stats(&gs, &targets).unwrap();
        eprintln!(
            "{path:?}: lights per tile {:.2} (frustum only {:.2}); per pixel: list {:.2}, frustum only {:.2}, reaching {:.2}; tightest tile list {:.2}",
            st.per_tile, st.frustum_per_tile, st.per_pixel, st.frustum_per_pixel, st.reaching_per_pixel, st.reaching_per_tile
        );
        assert!((st.per_tile - mean).abs() < 1e-9, "{path:?}: statistics {} vs tile counts {mean}", st.per_tile);
        assert!(st.reaching_per_pixel > 1.0 && st.reaching_per_pixel <= st.per_pixel, "{path:?}: {st:?}");
        assert!(st.reaching_per_tile <= st.per_covered_tile, "{path:?}: {st:?}");
        assert!(st.per_pixel < st.frustum_per_pixel, "{path:?}: cones (and depth bounds) shorten no list: {st:?}");
    }
}

/// Per culling tile (16×16, row-major): whether any of its pixels is covered (HDR alpha 1).
fn tile_coverage(hdr: &[[f32; 4]], w: u32, h: u32) -> Vec<bool> {
    let tx = w.div_ceil(16);
    let mut out = vec![false; (tx * h.div_ceil(16)) as usize];
    for y in 0..h {
        for x in 0..w {
            if hdr[(y * w + x) as usize][3] > 0.0 {
                out[((y / 16) * tx + x / 16) as usize] = true;
            }
        }
    }
    out
}

/// A plane under the camera (yaw 0: the eye is in the plane x = 0, which projects to the
/// image's middle column) and one spot light at the origin, just above the plane.
fn spot_scene(direction: [f32; 3]) -> Scene {
    let t = format!(
        "[camera]\npitch = 40.0\ndistance = 8.0\nyaw = 0.0\n\
         [[material]]\nname = \"ground\"\nbase_color = [0.5, 0.5, 0.5]\nmetallic = 0.0\nroughness = 0.3\n\
         [[object]]\nmesh = \"plane\"\nmaterial = \"ground\"\nscale = 10.0\n\
         [[light]]\ntype = \"spot\"\nposition = [0.0, 0.3, 0.0]\ndirection = {direction:?}\nrange = 2.5\nintensity = 20.0\nouter_angle = 30.0\ninner_angle = 20.0\n"
    );
    Scene::from_toml(&t, "spot").unwrap()
}

#[test]
fn spot_light_pointing_away_from_a_tile_is_not_in_its_list() {
    // The spot points to +x (right), then to -x (left). Tiles of the image's left third see
    // only points with x < 0, which the right-pointing cone (30°) never reaches although its
    // range sphere does: they must not list it. Pointing left, the same tiles do list it (so
    // the range sphere reaches them and the cone test is what dropped it). Both paths; the
    // culled image equals the brute-force one.
    let r = renderer();
    let (w, h) = (160u32, 96u32);
    let tx = w.div_ceil(16);
    let left = |counts: &[u32]| -> Vec<u32> { counts.iter().enumerate().filter(|(i, _)| (*i as u32 % tx) < tx / 3).map(|(_, &c)| c).collect() };
    for path in [ShadingPath::Forward, ShadingPath::Deferred] {
        let mut lists = Vec::new();
        for dir in [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]] {
            let scene = spot_scene(dir);
            let (_, targets, brute, culled) = brute_and_culled(&scene, w, h, path);
            assert!(brute == culled, "{path:?} {dir:?}: culled image differs from brute force");
            assert!(culled.iter().filter(|p| luminance(**p) > 1e-3).count() > 50, "{path:?} {dir:?}: the spot lights nothing");
            lists.push(left(&r.read_tile_light_counts(&targets, 1).unwrap()));
        }
        assert!(lists[0].iter().all(|&c| c == 0), "{path:?}: a left tile lists the right-pointing spot: {:?}", lists[0]);
        assert!(lists[1].iter().any(|&c| c == 1), "{path:?}: no left tile lists the left-pointing spot (test geometry broken)");
    }
}

#[test]
fn point_light_behind_the_tiles_depth_range_is_culled_in_the_deferred_path() {
    // A point light 2.5 m under the ground plane, range 1.2 m, seen from nearly overhead (so
    // a tile's ground patch spans little depth): its sphere never reaches the visible surface
    // and lies wholly behind the ground's depth in every tile, but inside the frustums of the
    // tiles in front of it. The forward
    // path (no depth before culling) lists it there; the deferred path, culling by each tile's
    // depth range, must list it nowhere. (That the depth bounds drop no light that reaches a
    // pixel is the 135-light test's bit-identical image.)
    let t = "[camera]\npitch = 80.0\ndistance = 6.0\n\
             [[material]]\nname = \"ground\"\nbase_color = [0.5, 0.5, 0.5]\nmetallic = 0.0\nroughness = 0.3\n\
             [[object]]\nmesh = \"plane\"\nmaterial = \"ground\"\nscale = 10.0\n\
             [[light]]\ntype = \"point\"\nposition = [0.0, -2.5, 0.0]\nrange = 1.2\nintensity = 5.0\n";
    let scene = Scene::from_toml(t, "buried light").unwrap();
    let r = renderer();
    let (w, h) = (128, 96);
    for path in [ShadingPath::Forward, ShadingPath::Deferred] {
        let targets = Targets::new(&r.gpu, w, h).unwrap();
        let gs = r.upload(&scene).unwrap();
        r.render(&gs, &targets, &FrameSettings { path, cull_lights: true, ..Default::default() }).unwrap();
        let counts = r.read_tile_light_counts(&targets, 1).unwrap();
        let listed = counts.iter().filter(|&&c| c == 1).count();
        let st = r.light_stats(&gs, &targets).unwrap();
        eprintln!("{path:?}: buried light listed in {listed} of {} tiles; {st:?}", counts.len());
        assert_eq!(st.reaching_per_pixel, 0.0, "{path:?}: the buried light reaches a visible point (test geometry broken)");
        assert_eq!(st.covered_tiles, st.tiles, "{path:?}: the ground must cover every tile");
        match path {
            ShadingPath::Forward => assert!(listed > 0, "forward: the buried light is in no tile's frustum (test geometry broken)"),
            ShadingPath::Deferred => assert_eq!(listed, 0, "deferred: the buried light is listed behind the tiles' depth range"),
        }
    }
}
