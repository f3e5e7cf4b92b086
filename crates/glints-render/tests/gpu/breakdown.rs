//! The breakdown's prepare-only pipelines (`FrameSettings::prepare_only`, renderer
//! prepare_only.rs): the method's prepare stage runs in full but every light is shaded by the
//! smooth lobe, so the image is the method's glints-off image.

use super::support::{light_type_planes, luminance, renderer};
use glints_render::{FrameSettings, ShadingPath};

#[test]
fn prepare_only_renders_the_glints_off_image() {
    // Every method, both paths, a plane under a point light: prepare-only equals `<id>:off`
    // within rounding (the two pipelines may contract a multiply-add differently), while the
    // method with glints on differs from it somewhere (so the comparison could fail).
    let r = renderer();
    let (_, base) = light_type_planes().into_iter().next().unwrap();
    let (w, h) = (64, 48);
    for m in glints_methods::methods().iter().filter(|m| m.id != "none") {
        for path in [ShadingPath::Forward, ShadingPath::Deferred] {
            let mut scene = base.clone();
            scene.set_method(m, "default").unwrap();
            let render = |glints_on: bool, prepare_only: bool| {
                let mut s = scene.clone();
                s.materials.iter_mut().for_each(|x| x.glints_on = glints_on);
                r.render_scene(&s, w, h, &FrameSettings { path, prepare_only, ..Default::default() }).unwrap().hdr
            };
            let (off, prep, on) = (render(false, false), render(true, true), render(true, false));
            let worst = off.iter().zip(&prep).map(|(a, b)| (luminance(*a) - luminance(*b)).abs() / luminance(*a).max(1e-3)).fold(0.0f32, f32::max);
            assert!(worst < 1e-3, "{} {path:?}: prepare-only differs from glints off by up to {worst} (relative)", m.id);
            let changed = on.iter().zip(&off).filter(|(a, b)| a != b).count();
            assert!(changed > 0, "{} {path:?}: glints on equals glints off here: the test shows nothing", m.id);
        }
    }
}
