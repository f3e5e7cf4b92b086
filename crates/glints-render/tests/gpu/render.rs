//! End-to-end renders: images are lit, finite, have their highlight where the light puts it,
//! and EXR round-trips linear values.

use super::support::{luminance, renderer};
use glints_render::{FrameSettings, Scene, output};

#[test]
fn sphere_has_a_specular_highlight() {
    let r = renderer();
    let scene = Scene::load("sphere").unwrap();
    let o = r.render_scene(&scene, 128, 128, &FrameSettings::default()).unwrap();
    let covered: Vec<_> = o.hdr.iter().filter(|p| p[3] > 0.0).collect();
    assert!(covered.len() > 128 * 128 / 3, "sphere covers only {} pixels", covered.len());
    assert!(o.hdr.iter().all(|p| p.iter().all(|c| c.is_finite() && *c >= 0.0)), "non-finite or negative radiance");
    let lum: Vec<f32> = covered.iter().map(|p| luminance(**p)).collect();
    let max = lum.iter().cloned().fold(0.0, f32::max);
    let mut sorted = lum.clone();
    sorted.sort_by(f32::total_cmp);
    let median = sorted[sorted.len() / 2];
    // A highlight: the peak is many times the typical lit value.
    assert!(max > 4.0 * median && max > 0.2, "no highlight: max {max}, median {median}");
    // The light is up and to the right of the camera: the peak must be in the upper right.
    let (i, _) = o.hdr.iter().enumerate().max_by(|a, b| luminance(*a.1).total_cmp(&luminance(*b.1))).unwrap();
    let (x, y) = (i % 128, i / 128);
    assert!(x > 64 && y < 64, "highlight at ({x}, {y}), expected upper right");
    // Without the light the image is black: the highlight comes from the light, not a constant.
    let mut dark = scene.clone();
    dark.lights.clear();
    let d = r.render_scene(&dark, 128, 128, &FrameSettings::default()).unwrap();
    assert!(d.hdr.iter().all(|p| luminance(*p) == 0.0));
}

#[test]
fn exposure_scales_and_exr_is_linear() {
    let r = renderer();
    let scene = Scene::load("plane").unwrap();
    let a = r.render_scene(&scene, 64, 64, &FrameSettings::default()).unwrap();
    // Exposure is a display transform: the linear image does not change, the PNG does.
    let b = r.render_scene(&scene, 64, 64, &FrameSettings { exposure_ev: 2.0, ..Default::default() }).unwrap();
    assert_eq!(a.hdr, b.hdr);
    let mean = |v: &[[u8; 4]]| v.iter().map(|p| p[1] as f64).sum::<f64>() / v.len() as f64;
    assert!(mean(&b.ldr) > mean(&a.ldr) + 10.0, "exposure +2 EV did not brighten the PNG");
    let dir = std::env::temp_dir().join(format!("glints-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("plane.exr");
    output::save(&path, &a).unwrap();
    let (w, h, px) = output::load_exr(&path).unwrap();
    assert_eq!((w, h), (64, 64));
    for (p, q) in px.iter().zip(&a.hdr) {
        for c in 0..4 {
            assert!((p[c] - q[c]).abs() <= 1e-6 * q[c].abs().max(1.0), "EXR value {} != {}", p[c], q[c]);
        }
    }
}

#[test]
fn every_light_type_lights_the_plane() {
    let r = renderer();
    for (kind, extra) in [
        ("point", "position = [0.0, 2.0, 0.0]\nrange = 50.0"),
        ("spot", "position = [0.0, 2.0, 0.0]\ndirection = [0.0, -1.0, 0.0]\ninner_angle = 20.0\nouter_angle = 30.0"),
        ("directional", "direction = [0.3, -1.0, 0.2]"),
    ] {
        let text = format!(
            "[camera]\npitch = 60.0\ndistance = 4.0\n[[material]]\nname = \"m\"\n[[object]]\nmesh = \"plane\"\n[[light]]\ntype = \"{kind}\"\nintensity = 5.0\n{extra}\n"
        );
        let scene = Scene::from_toml(&text, "test").unwrap();
        let o = r.render_scene(&scene, 64, 64, &FrameSettings::default()).unwrap();
        let lit = o.hdr.iter().filter(|p| luminance(**p) > 1e-3).count();
        assert!(lit > 200, "{kind} light lit only {lit} pixels");
        if kind == "spot" {
            // The cone (30 degrees from 2 m up: radius ~1.15 m) leaves the plane's corners dark.
            assert!(luminance(o.hdr[64 * 63 + 1]) < 1e-6 || luminance(o.hdr[64 * 60 + 2]) < 1e-6 || o.hdr[64 * 63 + 1][3] == 0.0);
        }
    }
}

#[test]
fn point_light_range_is_a_hard_cutoff() {
    // A point light whose range stops short of the plane contributes exactly nothing.
    let r = renderer();
    let text = "[camera]\npitch = 60.0\n[[material]]\nname = \"m\"\n[[object]]\nmesh = \"plane\"\n[[light]]\ntype = \"point\"\nposition = [0.0, 3.0, 0.0]\nintensity = 100.0\nrange = 2.9\n";
    let o = r.render_scene(&Scene::from_toml(text, "t").unwrap(), 32, 32, &FrameSettings::default()).unwrap();
    assert!(o.hdr.iter().all(|p| luminance(*p) == 0.0));
}

#[test]
fn tonemap_writes_the_srgb_encoding_of_aces() {
    // The compute tone mapper (shaders/tonemap.wgsl) against the same formulas on the CPU:
    // Narkowicz's ACES fit, then the IEC 61966-2-1 sRGB encoding rounded to the nearest code.
    // Uncovered pixels get the background. f32 on both sides: at most one code apart (pow
    // differs in its last bits), and most pixels equal.
    let r = renderer();
    let scene = Scene::load("plane").unwrap();
    let o = r.render_scene(&scene, 96, 96, &FrameSettings::default()).unwrap();
    let aces = |x: f32| ((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0);
    let srgb = |c: f32| if c <= 0.003_130_8 { 12.92 * c } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 };
    let (mut equal, mut total, mut worst) = (0usize, 0usize, 0i32);
    let mut hist = [0usize; 3];
    for (h, l) in o.hdr.iter().zip(&o.ldr) {
        let bg: [f32; 3] = scene.background.into();
        for c in 0..3 {
            let lin = if h[3] > 0.0 { h[c] } else { bg[c] };
            let want = (srgb(aces(lin)) * 255.0).round() as i32;
            let d = i32::from(l[c]) - want;
            worst = worst.max(d.abs());
            total += 1;
            equal += usize::from(d == 0);
            hist[(d.clamp(-1, 1) + 1) as usize] += 1;
        }
        assert_eq!(l[3], 255);
    }
    eprintln!("tonemap vs CPU: {equal} of {total} channels equal, worst {worst} codes, (-1, 0, +1): {hist:?}");
    assert!(worst <= 1, "tone-mapped bytes {worst} codes from the formula");
    assert!(equal * 100 >= total * 99, "only {equal} of {total} channels equal the formula's code");
}

#[test]
fn set_lights_replaces_the_lights_the_next_frame_draws() {
    // The viewer's light editing rewrites the light buffer of an uploaded scene
    // (`Renderer::set_lights`) instead of re-uploading it. Would catch a removed light still in
    // the buffer (or the count not lowered), an added one not drawn (a buffer not grown), or an
    // edit drawn only by one path: after each change the frame equals a fresh upload of the
    // same lights, bit for bit, in both paths, and differs from the frame before.
    use glam::Vec3;
    use glints_render::scene::{Light, LightKind};
    use glints_render::{ShadingPath, Targets};
    let r = renderer();
    let base = Scene::load("compare").unwrap();
    let spot = Light { kind: LightKind::Spot { position: Vec3::new(-2.0, 3.0, 1.0), direction: Vec3::new(0.5, -1.0, -0.2).normalize(), range: 30.0, inner_deg: 15.0, outer_deg: 35.0 }, color: Vec3::new(0.2, 0.4, 1.0), intensity: 60.0 };
    let sun = Light { kind: LightKind::Directional { direction: Vec3::new(0.2, -1.0, 0.3).normalize() }, color: Vec3::new(1.0, 0.6, 0.3), intensity: 1.5 };
    // An area light too (h/area's rect): its axes and size travel in the same buffer.
    let rect = Light { kind: LightKind::Rect { position: Vec3::new(1.5, 2.5, 2.0), direction: Vec3::new(-0.4, -1.0, -0.5).normalize(), up: Vec3::new(0.0, 0.5, -1.0).normalize(), width: 1.0, height: 0.5, range: 50.0 }, color: Vec3::new(1.0, 0.9, 0.8), intensity: 200.0 };
    let rect = Light { kind: match rect.kind { LightKind::Rect { position, direction, up, width, height, range } => LightKind::Rect { position, direction, up: (up - direction * direction.dot(up)).normalize(), width, height, range }, k => k }, ..rect };
    let t = Targets::new(&r.gpu, 64, 48).unwrap();
    for path in [ShadingPath::Forward, ShadingPath::Deferred] {
        let fs = FrameSettings { path, ..FrameSettings::default() };
        let frame = |gs: &glints_render::renderer::GpuScene| {
            r.render(gs, &t, &fs).unwrap();
            r.read_hdr(&t).unwrap()
        };
        let fresh = |lights: &[Light]| {
            let mut s = base.clone();
            s.lights = lights.to_vec();
            frame(&r.upload(&s).unwrap())
        };
        let mut all = base.clone();
        all.lights.extend([spot, sun, rect]);
        let mut gs = r.upload(&all).unwrap();
        let before = frame(&gs);
        assert_eq!(before, fresh(&all.lights), "{path:?}: the uploaded frame");
        // Remove the spot (same count would reuse the buffer; fewer makes a smaller one).
        let fewer = vec![all.lights[0], sun, rect];
        r.set_lights(&mut gs, &fewer).unwrap();
        assert_eq!(gs.light_count(), 3);
        let after = frame(&gs);
        assert_ne!(after, before, "{path:?}: removing the spot changed nothing");
        assert_eq!(after, fresh(&fewer), "{path:?}: the removed light is still drawn");
        // Same count, edited values (written in place): the sun dimmed, the rect widened.
        let mut dimmer = fewer.clone();
        dimmer[1].intensity = 0.25;
        if let LightKind::Rect { width, .. } = &mut dimmer[2].kind {
            *width = 2.0;
        }
        r.set_lights(&mut gs, &dimmer).unwrap();
        assert_eq!(frame(&gs), fresh(&dimmer), "{path:?}: an edit in place");
        // More lights (a bigger buffer), then none.
        r.set_lights(&mut gs, &all.lights).unwrap();
        assert_eq!(frame(&gs), before, "{path:?}: lights added back");
        r.set_lights(&mut gs, &[]).unwrap();
        assert_eq!(gs.light_count(), 0);
        assert!(frame(&gs).iter().all(|p| luminance(*p) == 0.0), "{path:?}: no lights, yet lit");
    }
}
