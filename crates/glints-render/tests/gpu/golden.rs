//! Golden images of every built-in scene with `none` (FLIP, thresholds in golden/thresholds.toml).

use super::support::{check_golden, renderer};
use glints_render::{FrameSettings, Scene};

#[test]
fn golden_builtin_scenes_none() {
    let r = renderer();
    for (name, _) in glints_render::scene::BUILTIN_SCENES {
        let mut scene = Scene::load(name).unwrap();
        // `none` everywhere (softbox's own materials use deliot2023).
        scene.set_method(&glints_methods::methods()[0], "default").unwrap();
        let o = r.render_scene(&scene, 160, 160, &FrameSettings::default()).unwrap();
        check_golden(&format!("none-{name}"), 160, 160, &o.ldr);
    }
}

