//! glTF import: the committed test file loads with its meshes, materials and node transforms,
//! gets MikkTSpace tangents, renders, takes a glint method from a scene file; broken copies are
//! refused with a message naming the file.

use super::support::{luminance, renderer};
use glints_render::mesh::MeshKind;
use glints_render::{FrameSettings, Scene, ShadingPath};
use std::path::PathBuf;

fn asset(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/test").join(name)
}

#[test]
fn gltf_file_loads_and_renders() {
    let path = asset("two-cubes.gltf");
    let scene = Scene::load(path.to_str().unwrap()).unwrap();
    assert_eq!(scene.objects.len(), 3, "two cubes (one under a parent node) and a floor");
    assert_eq!(scene.meshes.len(), 2);
    let names: Vec<_> = scene.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["red", "blue"]);
    // glTF roughness 0.4 is perceptual: alpha = 0.16.
    assert!((scene.materials[0].base.alpha[0] - 0.16).abs() < 1e-6);
    // The child cube: parent translation (1.2, 0, 0) times its own (0, 0.5, 0), scale 0.8.
    let child = scene.objects.iter().find(|o| o.transform.w_axis.x > 1.0).expect("child cube");
    assert!((child.transform.w_axis.truncate() - glam::Vec3::new(1.2, 0.5, 0.0)).length() < 1e-5);
    assert!((child.transform.x_axis.length() - 0.8).abs() < 1e-5);
    // MikkTSpace tangents (the file has none): unit, orthogonal to the normal, along +u.
    let MeshKind::Imported(i) = scene.objects[0].mesh else { panic!("not imported") };
    for v in &scene.meshes[i as usize].vertices {
        let (n, t) = (glam::Vec3::from(v.normal), glam::Vec3::from_slice(&v.tangent[..3]));
        assert!((t.length() - 1.0).abs() < 1e-4 && n.dot(t).abs() < 1e-4, "tangent {t} normal {n}");
    }
    // Default camera and light: the objects fill the view and are lit.
    assert_eq!(scene.lights.len(), 1);
    let r = renderer();
    for path in [ShadingPath::Forward, ShadingPath::Deferred] {
        let o = r.render_scene(&scene, 96, 96, &FrameSettings { path, ..Default::default() }).unwrap();
        let covered = o.hdr.iter().filter(|p| p[3] > 0.0).count();
        assert!(covered > 96 * 96 / 6, "{path:?}: only {covered} pixels covered");
        let red = o.hdr.iter().filter(|p| p[3] > 0.0 && p[0] > 3.0 * p[2] && luminance(**p) > 1e-3).count();
        let blue = o.hdr.iter().filter(|p| p[3] > 0.0 && p[2] > 2.0 * p[0] && luminance(**p) > 1e-4).count();
        assert!(red > 100 && blue > 100, "{path:?}: red {red} blue {blue} pixels");
    }
}

#[test]
fn scene_file_attaches_a_glint_method_to_a_gltf_material() {
    let scene = Scene::load(asset("two-cubes-glints.toml").to_str().unwrap()).unwrap();
    let red = scene.materials.iter().find(|m| m.name == "red").unwrap();
    assert_eq!(red.method.id, "deliot2023");
    let blue = scene.materials.iter().find(|m| m.name == "blue").unwrap();
    assert_eq!(blue.method.id, "none");
    assert_eq!(scene.objects.len(), 3);
    let o = renderer().render_scene(&scene, 96, 96, &FrameSettings::default()).unwrap();
    assert!(o.hdr.iter().filter(|p| luminance(**p) > 1e-3).count() > 500);
}

#[test]
fn broken_gltf_files_are_refused_with_their_name() {
    let text = std::fs::read_to_string(asset("two-cubes.gltf")).unwrap();
    let dir = std::env::temp_dir().join(format!("glints-gltf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        ("truncated.gltf", text[..text.len() / 2].to_string(), "malformed or truncated"),
        ("short-buffer.gltf", text.replacen("\"byteLength\": ", "\"byteLength\": 9", 1), "truncated?"),
        ("bad-index.gltf", text.replacen("\"bufferView\": 3", "\"bufferView\": 2", 1), "index"),
    ];
    for (name, body, needle) in cases {
        let p = dir.join(name);
        std::fs::write(&p, body).unwrap();
        let e = Scene::load(p.to_str().unwrap()).map(|_| ()).unwrap_err().to_string();
        assert!(e.contains(name) && e.contains(needle), "{name}: {e}");
    }
    let e = Scene::load("/nonexistent/x.glb").map(|_| ()).unwrap_err().to_string();
    assert!(e.contains("/nonexistent/x.glb") && e.contains("cannot be read"), "{e}");
}
