//! The two shading paths give the same image: linear radiance inside the object mask.

use super::support::{luminance, renderer};
use glints_render::{FrameSettings, RenderOutput, Scene, ShadingPath};

/// 99.9th percentile and max of |forward - deferred| (luminance) over pixels both cover,
/// relative to the forward image's 99th-percentile luminance (its highlight level), and the
/// fraction of pixels whose coverage differs.
pub fn path_difference(f: &RenderOutput, d: &RenderOutput) -> (f32, f32, f32) {
    let mut diffs = Vec::new();
    let mut lum = Vec::new();
    let mut mask_mismatch = 0usize;
    for (a, b) in f.hdr.iter().zip(&d.hdr) {
        if (a[3] > 0.0) != (b[3] > 0.0) {
            mask_mismatch += 1;
        } else if a[3] > 0.0 {
            diffs.push((luminance(*a) - luminance(*b)).abs());
            lum.push(luminance(*a));
        }
    }
    diffs.sort_by(f32::total_cmp);
    lum.sort_by(f32::total_cmp);
    let scale = lum[lum.len() * 99 / 100].max(1e-6);
    let p999 = diffs[(diffs.len() * 999 / 1000).min(diffs.len() - 1)];
    (p999 / scale, diffs[diffs.len() - 1] / scale, mask_mismatch as f32 / f.hdr.len() as f32)
}

/// Bound on the 99.9th percentile of the relative difference. Measured (lavapipe, 2026-12-14,
/// every built-in scene with `none`, isotropic and anisotropic, 160x160): at most 1.2e-3. The
/// deferred path differs from forward only by f16 object-space derivatives, 16-bit octahedral
/// normals and tangents, and the world position rebuilt along the pixel ray. Sensitivity,
/// measured: the tangent decoded from the normal's word gives 2.0; the view distance off by
/// 1 % gives 0.099. (A wrong bitangent sign is invisible to `none`, whose anisotropic NDF is
/// symmetric in y; the glint methods' own forward/deferred tests see it.) So 0.01.
pub const PATH_P999_BOUND: f32 = 0.01;

#[test]
fn forward_equals_deferred_with_none() {
    let r = renderer();
    for (name, _) in glints_render::scene::BUILTIN_SCENES {
      // Anisotropic roughness too: it makes the tangent and bitangent (sign bit) visible.
      for aniso in [false, true] {
        let mut scene = Scene::load(name).unwrap();
        if aniso {
            for m in &mut scene.materials {
                m.base.alpha = [0.05, 0.4];
            }
        }
        let f = r.render_scene(&scene, 160, 160, &FrameSettings { path: ShadingPath::Forward, ..Default::default() }).unwrap();
        let d = r.render_scene(&scene, 160, 160, &FrameSettings { path: ShadingPath::Deferred, ..Default::default() }).unwrap();
        let (p999, max, mask) = path_difference(&f, &d);
        eprintln!("{name} (anisotropic {aniso}): forward vs deferred p99.9 {p999:.2e}, max {max:.2e} (relative), mask mismatch {mask:.2e}");
        assert!(p999 < PATH_P999_BOUND, "{name}: p99.9 {p999} >= {PATH_P999_BOUND}");
        assert!(mask < 1e-3, "{name}: object masks differ on {mask} of the pixels");
        assert!(d.hdr.iter().all(|p| p.iter().all(|c| c.is_finite() && *c >= 0.0)));
      }
    }
}

#[test]
fn deferred_lights_every_pixel_it_covers() {
    // Every covered pixel is shaded (lit > 0 under a light that reaches everything), so no
    // tile was dropped by classification or the indirect dispatch.
    let r = renderer();
    let scene = Scene::from_toml(
        "[camera]\npitch = 60.0\ndistance = 3.0\n[[material]]\nname = \"m\"\nmetallic = 0.0\n[[object]]\nmesh = \"plane\"\nscale = 3.0\n[[light]]\ntype = \"directional\"\ndirection = [0.0, -1.0, 0.0]\nintensity = 3.0\n",
        "t",
    )
    .unwrap();
    let d = r.render_scene(&scene, 100, 70, &FrameSettings { path: ShadingPath::Deferred, ..Default::default() }).unwrap();
    let covered = d.hdr.iter().filter(|p| p[3] > 0.0).count();
    let lit = d.hdr.iter().filter(|p| p[3] > 0.0 && luminance(**p) > 0.0).count();
    assert!(covered > 5000, "plane covers {covered}");
    assert_eq!(lit, covered, "covered but unlit pixels: {}", covered - lit);
}

fn with_method(scene: &Scene, material: &str, id: &str) -> Scene {
    let mut s = scene.clone();
    let m = glints_methods::method(id).unwrap();
    for mat in s.materials.iter_mut().filter(|x| x.name == material || material == "*") {
        mat.set_method(m, "default").unwrap();
    }
    s
}

#[test]
fn forward_equals_deferred_with_a_glint_method() {
    // The same sparkles in the same places: deliot2023 on the comparison scene.
    let r = renderer();
    let scene = with_method(&Scene::load("compare").unwrap(), "*", "deliot2023");
    let f = r.render_scene(&scene, 160, 160, &FrameSettings { path: ShadingPath::Forward, ..Default::default() }).unwrap();
    let d = r.render_scene(&scene, 160, 160, &FrameSettings { path: ShadingPath::Deferred, ..Default::default() }).unwrap();
    let (p999, max, mask) = path_difference(&f, &d);
    eprintln!("deliot2023 compare: forward vs deferred p99.9 {p999:.2e}, max {max:.2e} (relative), mask mismatch {mask:.2e}");
    assert!(p999 < PATH_P999_BOUND, "p99.9 {p999} >= {PATH_P999_BOUND}");
    assert!(mask < 1e-3);
}

#[test]
fn two_methods_stay_on_their_materials() {
    // Ball with deliot2023, floor with none, in one frame: every ball pixel must equal the
    // all-deliot2023 frame and every other pixel the all-none frame, in both paths. Tiles on
    // the ball's outline hold both methods (each method's pipeline shades its own pixels).
    let base = Scene::load("compare").unwrap();
    let mixed = with_method(&base, "ball", "deliot2023");
    let all_glint = with_method(&base, "*", "deliot2023");
    split_frames_match(&base, &mixed, &all_glint, &base, "deliot2023 and none");
}

/// Renders `mixed` (the ball of `base` with one material, everything else with another) and
/// checks, in both paths, that every ball pixel equals the `ball_frame` scene's frame and every
/// other pixel the `rest_frame` scene's frame, exactly; `what` names the two materials. The two
/// must really differ on the ball (> 10 % of its pixels), so the check can see a bleed.
fn split_frames_match(base: &Scene, mixed: &Scene, ball_frame: &Scene, rest_frame: &Scene, what: &str) {
    let r = renderer();
    let mut ball_only = base.clone();
    ball_only.objects.retain(|o| ball_only.materials[o.material].name == "ball");
    for path in [ShadingPath::Forward, ShadingPath::Deferred] {
        let fs = FrameSettings { path, ..Default::default() };
        let (w, h) = (160, 160);
        let m = r.render_scene(mixed, w, h, &fs).unwrap();
        let g = r.render_scene(ball_frame, w, h, &fs).unwrap();
        let n = r.render_scene(rest_frame, w, h, &fs).unwrap();
        let ball = r.render_scene(&ball_only, w, h, &fs).unwrap();
        let (mut on_ball, mut bad) = (0, 0);
        for i in 0..m.hdr.len() {
            let want = if ball.hdr[i][3] > 0.0 { on_ball += 1; g.hdr[i] } else { n.hdr[i] };
            if m.hdr[i] != want {
                bad += 1;
            }
        }
        assert!(on_ball > 2000, "ball covers {on_ball} pixels");
        let differ = (0..m.hdr.len()).filter(|&i| ball.hdr[i][3] > 0.0 && g.hdr[i] != n.hdr[i]).count();
        assert!(differ > on_ball / 10, "{path:?}: {what} look the same on the ball");
        assert_eq!(bad, 0, "{path:?}: {bad} pixels show the other material's shading ({what})");
    }
}

/// `scene` with every material on `id`, glints on or off (the benchmark's `<id>:off`).
fn with_glints(scene: &Scene, id: &str, on: bool) -> Scene {
    let mut s = with_method(scene, "*", id);
    for m in &mut s.materials {
        m.glints_on = on;
    }
    s
}

#[test]
fn glints_off_pipelines_render_the_smooth_lobe() {
    // A material with glints off is drawn by its method's pipeline specialized with
    // GLINTS_ON = false (shade.wgsl). Every method's glints-off branch is the smooth lobe of the
    // material's distribution (Beckmann here, the one chermain2020 and zirr2016 always use), so
    // each `<id>:off` frame must equal the `none` frame in both paths. A specialization that
    // left glint code live, or an off pipeline that shaded with the wrong constant, shows here
    // as sparkles (deliot2023 on this scene differs from `none` on > 10 % of the ball, see
    // `two_methods_stay_on_their_materials`).
    let r = renderer();
    let mut base = Scene::load("compare").unwrap();
    for m in &mut base.materials {
        m.base.ndf = glints_methods::Ndf::Beckmann;
    }
    for path in [ShadingPath::Forward, ShadingPath::Deferred] {
        let fs = FrameSettings { path, ..Default::default() };
        let n = r.render_scene(&base, 160, 160, &fs).unwrap();
        for m in glints_methods::methods().iter().filter(|m| m.id != "none") {
            let off = r.render_scene(&with_glints(&base, m.id, false), 160, 160, &fs).unwrap();
            let (p999, max, mask) = path_difference(&n, &off);
            eprintln!("{path:?} {}:off vs none: p99.9 {p999:.2e}, max {max:.2e} (relative)", m.id);
            assert!(p999 < 1e-3 && mask < 1e-3, "{path:?} {}:off differs from none: p99.9 {p999}, mask {mask}", m.id);
        }
    }
}

#[test]
fn glints_on_and_off_materials_of_one_method_keep_their_pipelines() {
    // Ball with deliot2023 glints on, floor with deliot2023 glints off, in one frame: the two
    // are different pipelines (and, in the deferred path, different tile lists). Every ball
    // pixel must equal the all-on frame and every other pixel the all-off frame, in both
    // paths; a tile list or dispatch slot shared by the two, or the wrong pipeline constant on
    // one of them, would move sparkles onto the floor or take them off the ball.
    let base = Scene::load("compare").unwrap();
    let all_on = with_glints(&base, "deliot2023", true);
    let all_off = with_glints(&base, "deliot2023", false);
    let mut mixed = all_on.clone();
    for m in mixed.materials.iter_mut().filter(|m| m.name != "ball") {
        m.glints_on = false;
    }
    split_frames_match(&base, &mixed, &all_on, &all_off, "deliot2023 glints on and off");
}
