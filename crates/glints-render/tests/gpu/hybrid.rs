//! Hybrid near/far glints (issue 24) in the renderer: outside the band the hybrid draws exactly
//! its near method (or its far one), in both paths; inside the band it mixes them; the band's
//! debug view colours the three zones; the far method's textures sit after the near one's.

use super::paths::path_difference;
use super::support::{luminance, renderer};
use glints_methods::hybrid;
use glints_render::{FrameSettings, RenderOutput, Scene, ShadingPath};

const SIZE: u32 = 96;

/// The plane scene with `id` (and its default preset) on its glinty materials, then `edit`.
fn render(id: &str, path: ShadingPath, edit: &dyn Fn(&mut glints_methods::ParamValues)) -> RenderOutput {
    let mut scene = Scene::load("plane").unwrap();
    scene.set_method(glints_methods::method(id).unwrap(), "default").unwrap();
    for m in scene.materials.iter_mut().filter(|m| m.glinty) {
        edit(&mut m.params);
    }
    renderer().render_scene(&scene, SIZE, SIZE, &FrameSettings { path, ..Default::default() }).unwrap()
}

/// UV area per pixel of the plane scene's view, every pixel that sees the plane, sorted.
fn plane_uv_areas() -> Vec<f64> {
    let scene = Scene::load("plane").unwrap();
    let cam = scene.camera;
    let inv = (cam.proj(1.0) * cam.view()).inverse();
    let hit = |x: f32, y: f32| -> Option<glam::Vec3> {
        let ndc = glam::Vec2::new(2.0 * x / SIZE as f32 - 1.0, 1.0 - 2.0 * y / SIZE as f32);
        let a = inv.project_point3(ndc.extend(0.0));
        let b = inv.project_point3(ndc.extend(1.0));
        let d = b - a;
        let t = -a.y / d.y;
        let p = a + d * t;
        (t > 0.0 && p.x.abs() <= 2.0 && p.z.abs() <= 2.0).then_some(p)
    };
    let mut v = Vec::new();
    for j in 0..SIZE {
        for i in 0..SIZE {
            let (x, y) = (i as f32 + 0.5, j as f32 + 0.5);
            if let (Some(p), Some(px), Some(py)) = (hit(x, y), hit(x + 1.0, y), hit(x, y + 1.0)) {
                let (ex, ey) = (px - p, py - p);
                v.push(f64::from((ex.x * ey.z - ex.z * ey.x).abs()) / 16.0);
            }
        }
    }
    assert!(v.len() > 1000, "the plane covers only {} pixels", v.len());
    v.sort_by(f64::total_cmp);
    v
}

fn mean_luminance(o: &RenderOutput) -> f64 {
    let v: Vec<f64> = o.hdr.iter().filter(|p| p[3] > 0.0).map(|p| f64::from(luminance(*p))).collect();
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn outside_the_band_the_hybrid_is_exactly_one_method() {
    // deliot2023 (noise texture at binding 2) + kica2024 (its noise texture moved to binding 3).
    let id = "deliot2023+kica2024";
    let h = glints_methods::method(id).unwrap();
    let (near, far) = hybrid::parts(h).unwrap();
    for path in [ShadingPath::Forward, ShadingPath::Deferred] {
        // The band far above every pixel's microfacet count: near only.
        let hy_near = render(id, path, &|p| hybrid::set_band(p, 1e14, 1e15).unwrap());
        let near_alone = render(near.id, path, &|_| {});
        let (p999, max, mask) = path_difference(&near_alone, &hy_near);
        eprintln!("{path:?}: hybrid (band above) vs {}: p99.9 {p999:.2e}, max {max:.2e}", near.id);
        assert!(p999 < 1e-4 && max < 1e-3 && mask == 0.0, "{path:?}: the hybrid below its band is not {} (p99.9 {p999}, max {max})", near.id);
        // The band below every pixel's count: far only, with the far parameters the hybrid
        // matched (kica2024's roughness = the material's alpha).
        let hy_far = render(id, path, &|p| hybrid::set_band(p, 1e-3, 2e-3).unwrap());
        let mut scene = Scene::load("plane").unwrap();
        scene.set_method(h, "default").unwrap();
        for m in scene.materials.iter_mut().filter(|m| m.glinty) {
            let fv = hybrid::far_values(h, &m.params).unwrap();
            m.method = far;
            m.params = fv;
        }
        let far_alone = renderer().render_scene(&scene, SIZE, SIZE, &FrameSettings { path, ..Default::default() }).unwrap();
        let (p999, max, mask) = path_difference(&far_alone, &hy_far);
        eprintln!("{path:?}: hybrid (band below) vs {}: p99.9 {p999:.2e}, max {max:.2e}", far.id);
        assert!(p999 < 1e-4 && max < 1e-3 && mask == 0.0, "{path:?}: the hybrid above its band is not {} (p99.9 {p999}, max {max})", far.id);
        // The two differ (the test above is not vacuous).
        let (d, _, _) = path_difference(&near_alone, &far_alone);
        assert!(d > 1e-2, "near and far images are the same ({d})");
    }
}

#[test]
fn in_the_band_both_mix_and_the_debug_view_shows_the_zones() {
    let id = "chermain2020+shopf";
    let h = glints_methods::method(id).unwrap();
    let (near, _) = hybrid::parts(h).unwrap();
    // Microfacets per pixel on the plane view: the band from its 20th to its 80th percentile.
    let probe = render(id, ShadingPath::Forward, &|p| hybrid::set_band(p, 1e14, 1e15).unwrap());
    let near_alone = render(near.id, ShadingPath::Forward, &|_| {});
    assert!(path_difference(&near_alone, &probe).0 < 1e-4);
    let rho = h.defaults().get("band_density").unwrap();
    // The plane view's UV area per pixel (CPU: pixel rays onto the plane y = 0, whose UV is
    // 0.25 per unit at the scene's scale 2): the band from its 25th to its 75th percentile.
    let areas = plane_uv_areas();
    let band = (rho * areas[areas.len() / 4], rho * areas[areas.len() * 3 / 4]);
    let view = render(id, ShadingPath::Forward, &|p| {
        hybrid::set_band(p, band.0, band.1).unwrap();
        p.set("band_view", 1.0).unwrap();
    });
    let (mut red, mut yellow, mut green) = (0, 0, 0);
    for px in view.hdr.iter().filter(|p| p[3] > 0.0 && luminance(**p) > 1e-4) {
        let (r, g, b) = (px[0], px[1], px[2]);
        if r > 3.0 * g && r > 3.0 * b {
            red += 1;
        } else if g > 3.0 * r && g > 3.0 * b {
            green += 1;
        } else if r > 3.0 * b && g > 3.0 * b {
            yellow += 1;
        }
    }
    eprintln!("band view: {red} near, {yellow} band, {green} far pixels (band {band:?} microfacets/px)");
    assert!(red > 50 && yellow > 50 && green > 50, "the debug view does not show the three zones: {red} near, {yellow} band, {green} far");
    // Mixed: the band's image is finite and its mean lies between (or at) the near and far means
    // (both converge to the same smooth lobe here, so all three are close).
    let mix = render(id, ShadingPath::Forward, &|p| hybrid::set_band(p, band.0, band.1).unwrap());
    let far = render(id, ShadingPath::Forward, &|p| hybrid::set_band(p, 1e-3, 2e-3).unwrap());
    assert!(mix.hdr.iter().all(|p| p.iter().all(|c| c.is_finite() && *c >= 0.0)));
    let (a, b, c) = (mean_luminance(&near_alone), mean_luminance(&mix), mean_luminance(&far));
    eprintln!("mean luminance: near {a:.5}, band {b:.5}, far {c:.5}");
    assert!(b >= a.min(c) * 0.98 && b <= a.max(c) * 1.02, "band mean {b} outside [{a}, {c}]");
    // Dither: one method per pixel; the same bounds hold.
    let dither = render(id, ShadingPath::Deferred, &|p| {
        hybrid::set_band(p, band.0, band.1).unwrap();
        p.set("band_blend", 1.0).unwrap();
    });
    let d = mean_luminance(&dither);
    assert!(d >= a.min(c) * 0.95 && d <= a.max(c) * 1.05, "dither mean {d} outside [{a}, {c}]");
}
