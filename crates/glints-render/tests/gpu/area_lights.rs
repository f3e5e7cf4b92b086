//! Area lights (rect, disk, sphere; issue 20) in the renderer (the shading side's own tests:
//! `area.rs`): a vanishing area light becomes
//! the point light of the same power, both paths agree, culling stays exact, and the back of
//! a one-sided emitter gives exactly 0.

use super::paths::{PATH_P999_BOUND, path_difference};
use super::support::{luminance, renderer};
use glam::{Vec3, Vec4};
use glints_render::{FrameSettings, RenderOutput, Scene, ShadingPath};

const PATHS: [ShadingPath; 2] = [ShadingPath::Forward, ShadingPath::Deferred];

/// A 6 m glossy ground (plane scale 3) seen from above, lit by `light` (a TOML [[light]] body).
fn ground_scene(light: &str, method: &str) -> Scene {
    let t = format!(
        "[camera]\npitch = 50.0\ndistance = 4.0\n[[material]]\nname = \"m\"\nbase_color = [0.2, 0.2, 0.2]\nmetallic = 0.0\nroughness = 0.2\nmethod = \"{method}\"\n\
         [[object]]\nmesh = \"plane\"\nscale = 3.0\n[[light]]\n{light}\n"
    );
    Scene::from_toml(&t, "area test").unwrap()
}

/// Where the ray through each pixel centre meets the ground y = 0 (None: misses it), with the
/// renderer's own view-projection (renderer.rs: camera.proj(aspect) * camera.view()).
fn ground_points(scene: &Scene, w: u32, h: u32) -> Vec<Option<Vec3>> {
    let cam = scene.camera;
    let inv = (cam.proj(w as f32 / h as f32) * cam.view()).inverse();
    let eye = cam.eye();
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let ndc = Vec4::new((x as f32 + 0.5) / w as f32 * 2.0 - 1.0, 1.0 - (y as f32 + 0.5) / h as f32 * 2.0, 1.0, 1.0);
            let far = inv * ndc;
            let d = (far.truncate() / far.w - eye).normalize();
            let t = -eye.y / d.y;
            (t > 0.0).then(|| eye + d * t)
        })
        .collect()
}

/// p99.9 of |a - b| (luminance) over pixels both cover, relative to b's 99th-percentile
/// luminance (its highlight level): the measure of `paths::path_difference`.
fn relative_p999(a: &[[f32; 4]], b: &[[f32; 4]]) -> f32 {
    let mut diffs = Vec::new();
    let mut lum = Vec::new();
    for (x, y) in a.iter().zip(b) {
        if x[3] > 0.0 && y[3] > 0.0 {
            diffs.push((luminance(*x) - luminance(*y)).abs());
            lum.push(luminance(*y));
        }
    }
    assert!(diffs.len() > 1000, "only {} covered pixels", diffs.len());
    diffs.sort_by(f32::total_cmp);
    lum.sort_by(f32::total_cmp);
    let scale = lum[lum.len() * 99 / 100];
    assert!(scale > 1e-4, "the point-light image is black (highlight level {scale})");
    diffs[(diffs.len() * 999 / 1000).min(diffs.len() - 1)] / scale
}

/// Bound of the shrink test (issue 20's "must show"): p99.9 relative difference <= 0.02 with
/// the light's size 1e-4 of the scene's (6 m ground, 0.6 mm light).
const SHRINK_BOUND: f32 = 0.02;

#[test]
fn a_vanishing_area_light_gives_the_point_light_image_of_the_same_power() {
    let r = renderer();
    let (w, h) = (96, 96);
    let pos = [0.3f32, 2.0, -1.5];
    let intensity = 5.0f32;
    // Same power as the point light: 4 pi I watts.
    let power = 4.0 * std::f32::consts::PI * intensity;
    let size = 6.0 * 1e-4;
    let point = format!("type = \"point\"\nposition = {pos:?}\nintensity = {intensity}");
    let areas = [
        ("sphere", format!("type = \"sphere\"\nposition = {pos:?}\nradius = {}\npower = {power}", 0.5 * size)),
        ("rect", format!("type = \"rect\"\nposition = {pos:?}\ndirection = [0.0, -1.0, 0.0]\nwidth = {size}\nheight = {size}\npower = {power}")),
        ("disk", format!("type = \"disk\"\nposition = {pos:?}\ndirection = [0.0, -1.0, 0.0]\nradius = {}\npower = {power}", 0.5 * size)),
    ];
    let mut failures = Vec::new();
    for m in glints_methods::methods() {
        for path in PATHS {
            let s = FrameSettings { path, ..Default::default() };
            let ps = ground_scene(&point, m.id);
            let pimg = r.render_scene(&ps, w, h, &s).unwrap();
            let ground = ground_points(&ps, w, h);
            for (kind, light) in &areas {
                let a = r.render_scene(&ground_scene(light, m.id), w, h, &s).unwrap();
                // A sphere of power 4 pi I is the isotropic point of intensity I; a one-sided
                // Lambertian rect or disk of that power has intensity (4 pi I / pi) cos θ =
                // 4 I cos θ toward a point at angle θ from its normal (straight down here).
                let expect: Vec<[f32; 4]> = pimg
                    .hdr
                    .iter()
                    .zip(&ground)
                    .map(|(p, g)| {
                        let k = match (*kind, g) {
                            ("sphere", _) => 1.0,
                            (_, Some(g)) => 4.0 * (Vec3::from(pos) - *g).normalize().y,
                            (_, None) => 0.0,
                        };
                        [p[0] * k, p[1] * k, p[2] * k, p[3]]
                    })
                    .collect();
                let d = relative_p999(&a.hdr, &expect);
                eprintln!("{} {path:?} {kind}: p99.9 relative difference to the point light {d:.2e}", m.id);
                if !(d <= SHRINK_BOUND) {
                    failures.push(format!("{} {path:?} {kind}: {d}", m.id));
                }
            }
        }
    }
    assert!(failures.is_empty(), "vanishing area light differs from its point light by more than {SHRINK_BOUND}: {failures:?}");
}

#[test]
fn forward_equals_deferred_under_area_lights() {
    let r = renderer();
    let base = Scene::load("softbox").unwrap();
    // Also a disk and a sphere, so every area kind is shaded by both paths.
    let extra = Scene::from_toml(
        "[[material]]\nname = \"m\"\n[[object]]\nmesh = \"plane\"\n\
         [[light]]\ntype = \"disk\"\nposition = [2.0, 1.5, 1.0]\ndirection = [-0.7, -0.7, 0.0]\nradius = 0.4\npower = 80.0\ncolor = [0.6, 0.7, 1.0]\n\
         [[light]]\ntype = \"sphere\"\nposition = [-2.0, 0.6, 0.5]\nradius = 0.25\npower = 40.0\nrange = 6.0\ncolor = [1.0, 0.6, 0.3]\n",
        "extra",
    )
    .unwrap();
    for m in glints_methods::methods() {
        let mut scene = base.clone();
        scene.lights.extend(extra.lights.iter().copied());
        scene.set_method(m, "default").unwrap();
        let f = r.render_scene(&scene, 128, 128, &FrameSettings { path: ShadingPath::Forward, ..Default::default() }).unwrap();
        let d = r.render_scene(&scene, 128, 128, &FrameSettings { path: ShadingPath::Deferred, ..Default::default() }).unwrap();
        let (p999, max, mask) = path_difference(&f, &d);
        eprintln!("softbox {}: forward vs deferred p99.9 {p999:.2e}, max {max:.2e}, mask mismatch {mask:.2e}", m.id);
        assert!(p999 < PATH_P999_BOUND, "{}: p99.9 {p999} >= {PATH_P999_BOUND}", m.id);
        assert!(mask < 1e-3, "{}: masks differ on {mask} of the pixels", m.id);
        let lit = f.hdr.iter().filter(|p| p[3] > 0.0 && luminance(**p) > 1e-3).count();
        assert!(lit > 128 * 128 / 4, "{}: only {lit} lit pixels under the softbox", m.id);
        assert!(d.hdr.iter().chain(&f.hdr).all(|p| p.iter().all(|c| c.is_finite() && *c >= 0.0)), "{}: non-finite or negative radiance", m.id);
    }
}

/// 60 short-range area lights over a 40 m ground: rects and disks facing down (lighting it)
/// and facing up (behind their emitting side everywhere: one-sided culling drops them), and
/// spheres, plus a dim directional light.
fn many_area_lights_scene(facing_up: bool) -> Scene {
    let mut t = String::from(
        "[camera]\npitch = 35.0\ndistance = 26.0\nyaw = 20.0\n\
         [[material]]\nname = \"ground\"\nbase_color = [0.3, 0.3, 0.32]\nmetallic = 0.0\nroughness = 0.3\n\
         [[material]]\nname = \"shiny\"\nbase_color = [0.05, 0.05, 0.06]\nmetallic = 0.0\nroughness = [0.1, 0.25]\n\
         [[object]]\nmesh = \"plane\"\nmaterial = \"ground\"\nscale = 20.0\n\
         [[object]]\nmesh = \"sphere\"\nmaterial = \"shiny\"\nposition = [3.0, 1.0, 2.0]\n\
         [[object]]\nmesh = \"cube\"\nmaterial = \"shiny\"\nposition = [-6.0, 1.0, -4.0]\n",
    );
    for i in 0..60 {
        let (gx, gz) = ((i % 10) as f32, (i / 10) as f32);
        let (x, z) = (-17.0 + gx * 3.8, -15.0 + gz * 6.0);
        let range = 2.5 + (i % 5) as f32 * 0.6;
        let color = [[1.0, 0.8, 0.5], [0.6, 0.8, 1.0], [1.0, 0.5, 0.4]][i % 3];
        match i % 3 {
            0 => t += &format!("[[light]]\ntype = \"rect\"\nposition = [{x}, 2.5, {z}]\ndirection = [0.1, -1.0, 0.2]\nwidth = 1.2\nheight = 0.6\nrange = {range}\npower = 60.0\ncolor = {color:?}\n"),
            1 => t += &format!("[[light]]\ntype = \"disk\"\nposition = [{x}, 2.0, {z}]\ndirection = [0.0, -1.0, 0.0]\nradius = 0.4\nrange = {range}\npower = 40.0\ncolor = {color:?}\n"),
            _ => t += &format!("[[light]]\ntype = \"sphere\"\nposition = [{x}, 0.8, {z}]\nradius = 0.2\nrange = {range}\npower = 40.0\ncolor = {color:?}\n"),
        }
        if facing_up && i % 3 != 2 {
            t += &format!("[[light]]\ntype = \"{}\"\nposition = [{x}, 3.0, {}]\ndirection = [0.0, 1.0, 0.1]\nwidth = 1.0\nheight = 1.0\nrange = {range}\npower = 500.0\n", "rect", z + 3.0);
        }
    }
    t += "[[light]]\ntype = \"directional\"\ndirection = [0.2, -1.0, 0.3]\nintensity = 0.05\ncolor = [0.6, 0.7, 1.0]\n";
    Scene::from_toml(&t, "many area lights").unwrap()
}

#[test]
fn culled_equals_brute_force_with_area_lights() {
    let r = renderer();
    let (w, h) = (192, 128);
    let mut mean_counts = Vec::new();
    for facing_up in [false, true] {
        let scene = many_area_lights_scene(facing_up);
        let n = scene.lights.len() as u32;
        for path in PATHS {
            let targets = glints_render::Targets::new(&r.gpu, w, h).unwrap();
            let gs = r.upload(&scene).unwrap();
            r.render(&gs, &targets, &FrameSettings { path, cull_lights: false, ..Default::default() }).unwrap();
            let brute = r.read_hdr(&targets).unwrap();
            r.render(&gs, &targets, &FrameSettings { path, cull_lights: true, ..Default::default() }).unwrap();
            let culled = r.read_hdr(&targets).unwrap();
            // Dropped lights contribute exactly 0 (range window of the distance to the emitter,
            // one-sidedness), kept ones are summed in the same order: bit-identical images.
            let differing = brute.iter().zip(&culled).filter(|(a, b)| a != b).count();
            assert_eq!(differing, 0, "{path:?} (facing up {facing_up}): {differing} pixels differ between culled and brute force");
            let lit = culled.iter().filter(|p| luminance(**p) > 1e-3).count();
            assert!(lit > (w * h / 4) as usize, "{path:?}: only {lit} lit pixels");
            let counts = r.read_tile_light_counts(&targets, n).unwrap();
            let mean = counts.iter().map(|&c| c as f64).sum::<f64>() / counts.len() as f64;
            let st = r.light_stats(&gs, &targets).unwrap();
            eprintln!("{path:?} facing up {facing_up}: {n} lights, per tile {mean:.2} (frustum only {:.2}), per pixel reaching {:.2} of list {:.2}", st.frustum_per_tile, st.reaching_per_pixel, st.per_pixel);
            assert!(mean < f64::from(n) / 3.0, "{path:?}: culling keeps {mean} of {n} lights per tile");
            assert!(st.reaching_per_pixel > 0.5 && st.reaching_per_pixel <= st.per_pixel, "{path:?}: {st:?}");
            mean_counts.push((path, facing_up, mean));
        }
    }
    // The deferred path's depth bounds put each tile's region at the ground, below every
    // up-facing emitter: one-sided culling drops them there, so adding 40 lights of 500 W
    // facing away changes the lists little (a tile whose frustum slice reaches above 3 m may
    // keep some).
    let get = |p: ShadingPath, up: bool| mean_counts.iter().find(|c| c.0 == p && c.1 == up).unwrap().2;
    let (without, with) = (get(ShadingPath::Deferred, false), get(ShadingPath::Deferred, true));
    assert!(with < without * 1.15 + 0.2, "deferred: up-facing lights are not culled: {without:.2} -> {with:.2} lights per tile");
}

#[test]
fn the_back_of_a_one_sided_emitter_and_a_light_below_the_horizon_give_exactly_zero() {
    let r = renderer();
    let cases = [
        // Rect and disk above the ground facing up: the ground is behind them.
        ("rect facing up", "type = \"rect\"\nposition = [0.0, 1.0, 0.0]\ndirection = [0.0, 1.0, 0.0]\nwidth = 2.0\nheight = 1.0\npower = 500.0", true),
        ("disk facing up", "type = \"disk\"\nposition = [0.0, 1.0, 0.0]\ndirection = [0.3, 1.0, 0.0]\nradius = 1.0\npower = 500.0", true),
        // A sphere below the ground: wholly under every point's horizon.
        ("sphere below", "type = \"sphere\"\nposition = [0.0, -1.0, 0.0]\nradius = 0.5\npower = 500.0", true),
        // Controls: the same lights facing the ground, and the sphere above it, light it.
        ("rect facing down", "type = \"rect\"\nposition = [0.0, 1.0, 0.0]\ndirection = [0.0, -1.0, 0.0]\nwidth = 2.0\nheight = 1.0\npower = 500.0", false),
        ("disk facing down", "type = \"disk\"\nposition = [0.0, 1.0, 0.0]\ndirection = [-0.3, -1.0, 0.0]\nradius = 1.0\npower = 500.0", false),
        ("sphere above", "type = \"sphere\"\nposition = [0.0, 1.0, 0.0]\nradius = 0.5\npower = 500.0", false),
    ];
    for m in glints_methods::methods() {
        for (name, light, dark) in cases {
            let scene = ground_scene(light, m.id);
            for path in PATHS {
                for cull_lights in [false, true] {
                    let o: RenderOutput = r.render_scene(&scene, 64, 64, &FrameSettings { path, cull_lights, ..Default::default() }).unwrap();
                    let covered: Vec<_> = o.hdr.iter().filter(|p| p[3] > 0.0).collect();
                    assert!(covered.len() > 1000, "{name}: the ground covers {} pixels", covered.len());
                    let lit = covered.iter().filter(|p| p[0] > 0.0 || p[1] > 0.0 || p[2] > 0.0).count();
                    if dark {
                        assert_eq!(lit, 0, "{} {name} {path:?} cull {cull_lights}: {lit} pixels lit from behind the emitter", m.id);
                    } else {
                        assert!(lit > covered.len() / 2, "{} {name} {path:?}: only {lit} of {} pixels lit (control)", m.id, covered.len());
                    }
                }
            }
        }
    }
}

#[test]
fn area_light_frame_survives_a_mirrored_tangent_frame() {
    // The built-in plane's tangent frame is mirrored (bitangent sign -1: t = x, b = z, n = y),
    // so the plane exercises area_light_local's swap; a frame with the other sign is the same
    // plane with the tangent sign flipped. A rect light seen from either must shade alike
    // (a wrong swap turns the emitter's back toward the surface: black).
    let r = renderer();
    let light = "type = \"rect\"\nposition = [0.5, 1.5, -0.5]\ndirection = [-0.2, -1.0, 0.3]\nwidth = 1.5\nheight = 0.4\npower = 200.0";
    let a = ground_scene(light, "none");
    let mut b = a.clone();
    let mut mesh = b.mesh_data(glints_render::mesh::MeshKind::Plane);
    for v in &mut mesh.vertices {
        v.tangent[3] = -v.tangent[3];
    }
    b.meshes.push(std::sync::Arc::new(mesh));
    b.objects[0].mesh = glints_render::mesh::MeshKind::Imported(0);
    // Isotropic roughness and no UV-dependent method: the flip changes nothing but the frame.
    let s = FrameSettings::default();
    let (ia, ib) = (r.render_scene(&a, 96, 96, &s).unwrap(), r.render_scene(&b, 96, 96, &s).unwrap());
    let lit = ia.hdr.iter().filter(|p| luminance(**p) > 1e-3).count();
    assert!(lit > 96 * 96 / 4, "only {lit} lit pixels");
    let d = relative_p999(&ib.hdr, &ia.hdr);
    assert!(d < 1e-3, "mirrored and unmirrored frames differ by {d}");
}
