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

/// Bound on the 99.9th percentile of the relative difference. Measured (lavapipe, 2026-12-16,
/// every built-in scene with `none`, isotropic and anisotropic, 160x160): at most 8.6e-5 (the
/// G-buffer it replaced gave 1.2e-3). The deferred path rebuilds the attributes from the
/// visible triangle in f32 (lighting.wgsl); it differs from the rasterizer's interpolation only
/// by rounding (the rasterizer's fixed-point pixel coordinates, the order of operations), and
/// its derivatives from the hardware's by the same. The bound, kept from the G-buffer, leaves
/// room for the glint methods' level-of-detail blends (deliot2023 on `compare`: 1.2e-3); a
/// wrong tangent frame or a view distance off by 1 % gave 2.0 and 0.099. (A wrong bitangent
/// sign is invisible to `none`, whose anisotropic NDF is symmetric in y; the glint methods' own
/// forward/deferred tests see it.) So 0.01.
pub const PATH_P999_BOUND: f32 = 0.01;

#[test]
fn forward_equals_deferred_with_none() {
    let r = renderer();
    for (name, _) in glints_render::scene::BUILTIN_SCENES {
      // Anisotropic roughness too: it makes the tangent and bitangent (sign bit) visible.
      for aniso in [false, true] {
        let mut scene = Scene::load(name).unwrap();
        scene.set_method(&glints_methods::methods()[0], "default").unwrap();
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

/// A 256x256 sRGB white-noise base colour (a hash per texel). Its box-filtered mips have ever
/// less contrast (the variance of a 2^k x 2^k mean falls as 4^-k), so a sampled value depends
/// on the LOD at every level, that is on the UV derivatives the sampler is given.
fn noise_texture() -> std::sync::Arc<glints_render::textures::MaterialTextures> {
    let n = 256u32;
    let mut rgba8 = Vec::with_capacity((n * n * 4) as usize);
    for i in 0..n * n {
        // Integer hash (Wang 1997, "Integer hash function"), one byte of it per texel.
        let mut h = i ^ 61 ^ (i >> 16);
        h = h.wrapping_mul(9);
        h ^= h >> 4;
        h = h.wrapping_mul(0x27d4_eb2d);
        h ^= h >> 15;
        let v = (h & 0xff) as u8;
        rgba8.extend_from_slice(&[v, v, v, 255]);
    }
    let img = std::sync::Arc::new(glints_render::textures::TexImage { width: n, height: n, rgba8, wrap: Default::default() });
    std::sync::Arc::new(glints_render::textures::MaterialTextures { base_color: Some(img), metallic_roughness: None, normal: None, normal_scale: 1.0 })
}

#[test]
fn deferred_derivatives_are_continuous_across_triangle_edges_and_uv_seams() {
    // The plane is two triangles sharing a diagonal; the torus knot (`model`) has UV seams
    // where its tube and the knot close (vertices with u = 1 beside vertices with u = 0). A
    // noise texture makes the UV derivatives visible (noise_texture). The forward path's
    // derivatives are the rasterizer's, per triangle (helper lanes extrapolate the same
    // triangle), so its image has no line along an edge or a seam; derivatives taken as
    // differences of neighbouring pixels' attributes would jump there (by a whole UV unit
    // across a seam), and the deferred image would show a line of wrong LOD along it.
    let r = renderer();
    for name in ["plane", "model"] {
        let mut scene = Scene::load(name).unwrap();
        for m in &mut scene.materials {
            m.base.base_color = [0.8, 0.8, 0.8].into();
            m.base.metallic = 0.0;
            m.textures = Some(noise_texture());
        }
        let f = r.render_scene(&scene, 160, 160, &FrameSettings { path: ShadingPath::Forward, ..Default::default() }).unwrap();
        let d = r.render_scene(&scene, 160, 160, &FrameSettings { path: ShadingPath::Deferred, ..Default::default() }).unwrap();
        let (p999, max, mask) = path_difference(&f, &d);
        // Pixels off by more than 5 % of the highlight level: a line of wrong LOD one pixel
        // wide along the knot's seams would be > 1 % of its pixels. Measured (lavapipe,
        // 2026-12-16): none on either mesh (p99.9 3.5e-4 plane, 1.7e-3 knot). Sensitivity,
        // measured: the deferred UV derivatives times 4 (LOD + 2) put 12 % of the plane's
        // pixels beyond 5 % (p99.9 0.12).
        let covered: Vec<usize> = (0..f.hdr.len()).filter(|&i| f.hdr[i][3] > 0.0 && d.hdr[i][3] > 0.0).collect();
        let mut lum: Vec<f32> = covered.iter().map(|&i| luminance(f.hdr[i])).collect();
        lum.sort_by(f32::total_cmp);
        let scale = lum[lum.len() * 99 / 100];
        let off = covered.iter().filter(|&&i| (luminance(f.hdr[i]) - luminance(d.hdr[i])).abs() > 0.05 * scale).count();
        let frac = off as f32 / covered.len() as f32;
        // The texture must really show: neighbouring pixels differ (noise, not a flat colour).
        let contrast = covered.windows(2).filter(|w| w[1] == w[0] + 1 && (luminance(f.hdr[w[0]]) - luminance(f.hdr[w[1]])).abs() > 0.02 * scale).count();
        eprintln!("{name} noise-textured: forward vs deferred p99.9 {p999:.2e}, max {max:.2e}, pixels off by > 5 %: {frac:.2e}, mask mismatch {mask:.2e}, textured contrast on {contrast} of {} pixels", covered.len());
        assert!(contrast > covered.len() / 4, "{name}: the noise texture does not show ({contrast} of {} pixels)", covered.len());
        assert!(p999 < PATH_P999_BOUND, "{name}: p99.9 {p999} >= {PATH_P999_BOUND}");
        assert!(frac < 1e-3, "{name}: {off} pixels ({frac}) differ by > 5 %: a line along an edge or seam?");
    }
}

#[test]
fn visibility_buffer_limits_are_refused_with_a_message() {
    use glints_render::renderer::{VIS_MAX_DRAWS, VIS_MAX_TRIANGLES, check_visibility_limits};
    // 12 bits of draw index (0 = no object) and 20 of triangle index fill the 32-bit id.
    assert_eq!(VIS_MAX_DRAWS, 4095);
    assert_eq!(VIS_MAX_TRIANGLES, 1 << 20);
    assert!(check_visibility_limits(VIS_MAX_DRAWS, VIS_MAX_TRIANGLES, 1000, 1 << 27).is_ok());
    let e = check_visibility_limits(VIS_MAX_DRAWS + 1, 12, 1000, 1 << 27).unwrap_err().to_string();
    assert!(e.contains("4096 objects") && e.contains("4095") && e.contains("--path forward"), "{e}");
    let e = check_visibility_limits(10, VIS_MAX_TRIANGLES + 1, 1000, 1 << 27).unwrap_err().to_string();
    assert!(e.contains("1048577 triangles") && e.contains("split the mesh") && e.contains("--path forward"), "{e}");
    let e = check_visibility_limits(10, 12, (1 << 27) + 1, 1 << 27).unwrap_err().to_string();
    assert!(e.contains("vertices and indices") && e.contains("--path forward"), "{e}");
    // A scene over the draw limit renders forward, and deferred returns the message.
    let mut scene = Scene::load("cube").unwrap();
    let o = scene.objects[0].clone();
    scene.objects = vec![o.clone(); VIS_MAX_DRAWS + 1];
    let r = renderer();
    let s = r.upload(&scene).unwrap();
    let t = glints_render::Targets::new(&r.gpu, 16, 16).unwrap();
    r.render(&s, &t, &FrameSettings { path: ShadingPath::Forward, ..Default::default() }).unwrap();
    let e = r.render(&s, &t, &FrameSettings { path: ShadingPath::Deferred, ..Default::default() }).unwrap_err().to_string();
    assert!(e.contains("4096 objects"), "{e}");
    // At the limit the last draw's id (draw + 1 = 0xfff, all 12 bits) still names its object:
    // VIS_MAX_DRAWS nested cubes, each a little larger than the one before, so the last one
    // drawn is the one seen, in the same image as forward.
    scene.objects = (0..VIS_MAX_DRAWS)
        .map(|i| {
            let mut c = o.clone();
            c.transform *= glam::Mat4::from_scale(glam::Vec3::splat(1.0 + i as f32 * 1e-4));
            c
        })
        .collect();
    let d = r.render_scene(&scene, 32, 32, &FrameSettings { path: ShadingPath::Deferred, ..Default::default() }).unwrap();
    let f = r.render_scene(&scene, 32, 32, &FrameSettings { path: ShadingPath::Forward, ..Default::default() }).unwrap();
    let (p999, _, mask) = path_difference(&f, &d);
    assert!(p999 < PATH_P999_BOUND && mask < 1e-3, "at {VIS_MAX_DRAWS} draws: p99.9 {p999}, mask {mask}");
}
