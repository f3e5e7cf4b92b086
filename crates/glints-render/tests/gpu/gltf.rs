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

/// Pixels both paths' images agree are red-dominant (the checker's red squares: nothing else in
/// the file is red) and the relative difference between the two paths.
fn red_pixels(o: &glints_render::RenderOutput) -> usize {
    o.hdr.iter().filter(|p| p[3] > 0.0 && p[0] > 3.0 * p[2] && luminance(**p) > 1e-4).count()
}

#[test]
fn gltf_textures_render_in_both_paths() {
    use super::paths::{PATH_P999_BOUND, path_difference};
    let scene = Scene::load(asset("textured.gltf").to_str().unwrap()).unwrap();
    let checker = scene.materials.iter().find(|m| m.name == "checker").unwrap();
    let t = checker.textures.as_ref().expect("checker has textures");
    assert!(t.base_color.is_some() && t.metallic_roughness.is_some() && t.normal.is_none());
    assert_eq!((t.base_color.as_ref().unwrap().width, t.base_color.as_ref().unwrap().height), (64, 64));
    let ripples = scene.materials.iter().find(|m| m.name == "ripples").unwrap();
    assert!(ripples.textures.as_ref().unwrap().normal.is_some());
    // Without textures: the factors only (white cubes, flat floor).
    let mut plain = scene.clone();
    for m in &mut plain.materials {
        m.textures = None;
    }
    let r = renderer();
    let (w, h) = (128, 128);
    let mut outs = Vec::new();
    for path in [ShadingPath::Forward, ShadingPath::Deferred] {
        let s = FrameSettings { path, ..Default::default() };
        let o = r.render_scene(&scene, w, h, &s).unwrap();
        let p = r.render_scene(&plain, w, h, &s).unwrap();
        assert!(o.hdr.iter().all(|p| p.iter().all(|c| c.is_finite() && *c >= 0.0)), "{path:?}: non-finite radiance");
        // Base colour texture: the red squares show (white factor alone has none).
        let (red, red_plain) = (red_pixels(&o), red_pixels(&p));
        // Normal map: the floor's shading changes (stripes), where the cubes' does not.
        let floor: Vec<usize> = (0..o.hdr.len()).filter(|&i| o.hdr[i][3] > 0.0 && p.hdr[i][2] > 2.0 * p.hdr[i][0]).collect();
        let change = floor.iter().map(|&i| (luminance(o.hdr[i]) - luminance(p.hdr[i])).abs()).sum::<f32>() / floor.iter().map(|&i| luminance(p.hdr[i])).sum::<f32>();
        eprintln!("glTF textures {path:?}: red pixels {red} (untextured {red_plain}); floor: {} px, mean |change| from the normal map {:.3}", floor.len(), change);
        assert!(red > 40 && red_plain == 0, "{path:?}: base colour texture not applied ({red} vs {red_plain} red pixels)");
        assert!(floor.len() > 2000 && change > 0.1, "{path:?}: normal map changes the floor by only {change}");
        outs.push(o);
    }
    let (p999, max, mask) = path_difference(&outs[0], &outs[1]);
    eprintln!("glTF textures: forward vs deferred p99.9 {p999:.2e}, max {max:.2e}, mask mismatch {mask:.2e}");
    assert!(p999 < PATH_P999_BOUND && mask < 1e-3, "textured forward vs deferred: p99.9 {p999}");
}

/// 99.9th percentile over covered pixels of |a - e| / max(e, the 99th-percentile luminance of
/// `e`): relative to the pixel itself where it is bright (a sharp highlight's values sit many f16
/// steps above the image's typical level), relative to that level where it is dark.
fn relative_p999(a: &glints_render::RenderOutput, e: &glints_render::RenderOutput) -> f32 {
    let mut lum: Vec<f32> = e.hdr.iter().filter(|p| p[3] > 0.0).map(|p| luminance(*p)).collect();
    lum.sort_by(f32::total_cmp);
    let level = lum[lum.len() * 99 / 100].max(1e-6);
    let mut d: Vec<f32> = a.hdr.iter().zip(&e.hdr).filter(|(_, q)| q[3] > 0.0).map(|(p, q)| (luminance(*p) - luminance(*q)).abs() / luminance(*q).max(level)).collect();
    d.sort_by(f32::total_cmp);
    d[(d.len() * 999 / 1000).min(d.len() - 1)]
}

/// A 1x1 texture of one RGBA8 value.
fn texel(rgba: [u8; 4]) -> Option<std::sync::Arc<glints_render::textures::TexImage>> {
    Some(std::sync::Arc::new(glints_render::textures::TexImage { width: 1, height: 1, rgba8: rgba.to_vec(), wrap: [glints_render::textures::Wrap::Repeat; 2] }))
}

#[test]
fn texture_values_multiply_the_factors_as_gltf_says() {
    // Known answers (glTF 2.0 §3.9): base colour = factor x sRGB-decoded texture; metallic =
    // factor x B; perceptual roughness = factor x G, so alpha = alpha_factor x G^2. The textured
    // sphere must equal the untextured sphere with the products put into its factors. (No normal
    // map here: 8 bits cannot store a flat normal, 128 is 1/255 off, which the sharp highlight
    // shows; the normal map is tested on the floor of textured.gltf.)
    use glints_render::textures::MaterialTextures;
    let srgb_188 = ((188.0 / 255.0 + 0.055) / 1.055f32).powf(2.4);
    let g = 128.0 / 255.0f32;
    let b = 200.0 / 255.0f32;
    let r = renderer();
    for path in [ShadingPath::Forward, ShadingPath::Deferred] {
        let mut textured = Scene::load("sphere").unwrap();
        let base = textured.materials[0].base.clone();
        textured.materials[0].base.metallic = 0.7;
        textured.materials[0].textures = Some(std::sync::Arc::new(MaterialTextures {
            base_color: texel([188, 188, 188, 255]),
            metallic_roughness: texel([0, 128, 200, 255]),
            normal: None,
            normal_scale: 1.0,
        }));
        let mut expect = Scene::load("sphere").unwrap();
        let m = &mut expect.materials[0].base;
        m.base_color = base.base_color.map(|c| c * srgb_188);
        m.metallic = 0.7 * b;
        m.alpha = base.alpha.map(|a| a * g * g);
        let s = FrameSettings { path, ..Default::default() };
        let (a, e) = (r.render_scene(&textured, 96, 96, &s).unwrap(), r.render_scene(&expect, 96, 96, &s).unwrap());
        let p999 = relative_p999(&a, &e);
        eprintln!("texture factors {path:?}: p99.9 relative difference {p999:.2e}");
        // The GPU's sRGB decode against the formula (measured 2.5e-3 alone on lavapipe), f16
        // rounding of the multipliers (material_tex.wgsl gmat_encode) and of the HDR target (4.9e-4).
        assert!(p999 < 5e-3, "{path:?}: textured sphere differs from its factors by {p999}");
        // Sensitivity: roughness taken as G instead of G^2 must fail the same bound.
        let mut wrong = expect.clone();
        wrong.materials[0].base.alpha = base.alpha.map(|a| a * g);
        let p = relative_p999(&a, &r.render_scene(&wrong, 96, 96, &s).unwrap());
        eprintln!("texture factors {path:?}: roughness scaled by G instead of G^2: {p:.2e}");
        assert!(p > 5e-2, "{path:?}: the test cannot tell G from G^2 ({p})");
    }
}

#[test]
fn broken_gltf_textures_are_refused_with_their_name() {
    let text = std::fs::read_to_string(asset("textured.gltf")).unwrap();
    let dir = std::env::temp_dir().join(format!("glints-gltf-tex-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The first image's URI (the checker's base colour) replaced.
    let start = text.find("\"uri\": \"data:image/png").expect("an embedded image") + "\"uri\": \"".len();
    let end = start + text[start..].find('"').unwrap();
    let with_uri = |uri: &str| format!("{}{uri}{}", &text[..start], &text[end..]);
    let cases = [
        ("missing-image.gltf", with_uri("no-such-image.png"), "no-such-image.png"),
        ("garbage-image.gltf", with_uri("data:image/png;base64,aGVsbG8="), "cannot be decoded"),
    ];
    for (name, body, needle) in cases {
        let p = dir.join(name);
        std::fs::write(&p, body).unwrap();
        let e = Scene::load(p.to_str().unwrap()).map(|_| ()).unwrap_err().to_string();
        assert!(e.contains(name) && e.contains(needle) && e.contains("checker"), "{name}: {e}");
    }
    // A texture on TEXCOORD_1 is not supported: reported and left out, the file still loads.
    let p = dir.join("texcoord1.gltf");
    std::fs::write(&p, text.replacen("\"baseColorTexture\": {\n     \"index\": 0\n    }", "\"baseColorTexture\": {\"index\": 0, \"texCoord\": 1}", 1)).unwrap();
    let s = Scene::load(p.to_str().unwrap()).unwrap();
    let t = s.materials[0].textures.as_ref().unwrap();
    assert!(t.base_color.is_none() && t.metallic_roughness.is_some(), "TEXCOORD_1 texture should be left out");
}

/// Issue 15, point 5: a cube mesh without TEXCOORD_0 rendered with each UV-based method is lit
/// (it was exactly black with deliot2023, zirr2016 and kemppinen2025): deliot2023 and zirr2016
/// fall back to their smooth lobe, kemppinen2025 to its UV-free mode. Its mean radiance is
/// compared with the plain (`none`) cube's.
#[test]
fn gltf_missing_uv_glints_visible() {
    let text = std::fs::read_to_string(asset("two-cubes.gltf")).unwrap();
    let no_uv = text.replacen("\"NORMAL\": 1,\n      \"TEXCOORD_0\": 2", "\"NORMAL\": 1", 1);
    assert_ne!(text, no_uv, "the cube mesh's TEXCOORD_0 was not removed");
    let dir = std::env::temp_dir().join(format!("glints-gltf-nouv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("no-uv.gltf");
    std::fs::write(&p, no_uv).unwrap();
    let r = renderer();
    let red = |o: &glints_render::RenderOutput| -> (usize, f32) {
        let px: Vec<f32> = o.hdr.iter().filter(|p| p[3] > 0.0 && p[0] > 3.0 * p[2] && luminance(**p) > 1e-4).map(|p| luminance(*p)).collect();
        (px.len(), px.iter().sum::<f32>() / px.len().max(1) as f32)
    };
    for path in [ShadingPath::Forward, ShadingPath::Deferred] {
        let s = FrameSettings { path, ..Default::default() };
        let mut scene = Scene::load(p.to_str().unwrap()).unwrap();
        let (n0, l0) = red(&r.render_scene(&scene, 96, 96, &s).unwrap());
        assert!(n0 > 100, "{path:?}: the plain cubes show only {n0} red pixels");
        for id in ["deliot2023", "zirr2016", "kemppinen2025"] {
            scene.set_method(glints_methods::method(id).unwrap(), "default").unwrap();
            let o = r.render_scene(&scene, 96, 96, &s).unwrap();
            assert!(o.hdr.iter().all(|p| p.iter().all(|c| c.is_finite())), "{path:?} {id}: non-finite radiance");
            let (n, l) = red(&o);
            eprintln!("no-UV cubes {path:?} {id}: {n} red pixels, mean luminance {l:.4} (none: {n0}, {l0:.4})");
            assert!(n > n0 * 8 / 10, "{path:?} {id}: only {n} of the {n0} cube pixels are lit (black cubes)");
            assert!(l > 0.5 * l0 && l < 2.0 * l0, "{path:?} {id}: mean luminance {l} against {l0} for the plain cubes");
        }
    }
}
