//! Scenes the viewer opens from files, and "Save scene as…": a renderer [`Scene`] written back
//! in the scene file format (docs/scene-format.md) so that it loads again to the same scene.
//!
//! A scene may hold content imported from glTF files (`[[gltf]]`, or a `.gltf`/`.glb` opened
//! directly): those objects and meshes cannot be written as `[[object]]`s, so the written file
//! imports the same glTF files again (by absolute path, so it may be saved in any folder) and
//! writes the imported materials as `[[material]]` overrides by name (their current method,
//! parameters and factors; the textures come from the glTF file again). What the scene file
//! itself defined (its own materials and objects, which come first in a loaded `Scene`) is
//! written out in full.

use glam::{EulerRot, Vec3};
use glints_methods::params::ParamKind;
use glints_render::mesh::MeshKind;
use glints_render::scene::{Light, LightKind, Material, Scene};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Where a scene's parts came from: its first `own_materials` materials and `own_objects`
/// objects are its own (written out), the rest were imported from the `gltf` files (imported
/// again by the written file).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Source {
    pub own_materials: usize,
    pub own_objects: usize,
    pub gltf: Vec<PathBuf>,
}

impl Source {
    /// A scene built in code (the comparison scene, the night demo): everything is its own.
    pub fn own(scene: &Scene) -> Source {
        Source { own_materials: scene.materials.len(), own_objects: scene.objects.len(), gltf: Vec::new() }
    }
}

/// A scene opened from a file (or a built-in scene by name), with what saving needs.
#[derive(Clone, Debug)]
pub struct OpenedScene {
    pub scene: Scene,
    pub source: Source,
    /// What the user asked for (a built-in name or a path), for the title and messages.
    pub label: String,
}

/// Loads what `glints view --scene` or the Open field names: a built-in scene name
/// (`glints_render::scene::BUILTIN_SCENES`), a `.toml` scene file or a `.gltf` / `.glb` file.
/// A glTF file opened directly gets a default camera framing its bounds and a default light
/// (`Scene::frame_default`), and its materials as they are. Every failure is a message.
pub fn open(name_or_path: &str) -> Result<OpenedScene, String> {
    let scene = Scene::load(name_or_path).map_err(|e| e.to_string())?;
    let lower = name_or_path.to_ascii_lowercase();
    let source = if lower.ends_with(".gltf") || lower.ends_with(".glb") {
        Source { own_materials: 0, own_objects: 0, gltf: vec![absolute(Path::new(name_or_path))] }
    } else {
        let text = match glints_render::scene::BUILTIN_SCENES.iter().find(|(n, _)| *n == name_or_path) {
            Some((_, t)) => t.to_string(),
            // Loaded just above, so it reads and parses; a race with a writer is a message.
            None => std::fs::read_to_string(name_or_path).map_err(|e| format!("scene file {name_or_path}: cannot be read ({e})"))?,
        };
        let t: toml::Table = text.parse().map_err(|e| format!("scene file {name_or_path}: {e}"))?;
        let len = |k: &str| t.get(k).and_then(|v| v.as_array()).map_or(0, |a| a.len());
        let base = Path::new(name_or_path).parent().unwrap_or(Path::new("."));
        let gltf = t
            .get("gltf")
            .and_then(|v| v.as_array())
            .map(|a| a.iter().filter_map(|g| g.get("path").and_then(|p| p.as_str())).map(|p| absolute(&base.join(p))).collect())
            .unwrap_or_default();
        Source { own_materials: len("material"), own_objects: len("object"), gltf }
    };
    Ok(OpenedScene { scene, source, label: name_or_path.to_string() })
}

/// The path made absolute (canonical where it exists), so a saved scene finds it from anywhere.
fn absolute(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| std::env::current_dir().map(|d| d.join(p)).unwrap_or_else(|_| p.to_path_buf()))
}

/// f32 as TOML: the shortest text that reads back to the same f32.
fn num(x: f32) -> String {
    let s = format!("{x:?}");
    if s.contains(['.', 'e', 'E']) || s.contains("inf") || s.contains("NaN") { s } else { format!("{s}.0") }
}

fn v3(v: Vec3) -> String {
    format!("[{}, {}, {}]", num(v.x), num(v.y), num(v.z))
}

/// A TOML basic string.
fn string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out += "\\\"",
            '\\' => out += "\\\\",
            c if (c as u32) < 0x20 || c == '\u{7f}' => out += &format!("\\u{:04x}", c as u32),
            c => out.push(c),
        }
    }
    out + "\""
}

fn material(out: &mut String, m: &Material) {
    let b = &m.base;
    let _ = writeln!(out, "[[material]]\nname = {}", string(&m.name));
    let _ = writeln!(out, "base_color = {}", v3(Vec3::from(b.base_color)));
    let _ = writeln!(out, "metallic = {}", num(b.metallic));
    let _ = writeln!(out, "roughness = [{}, {}]", num(b.alpha[0]), num(b.alpha[1]));
    let _ = writeln!(out, "ndf = \"{}\"", format!("{:?}", b.ndf).to_lowercase());
    let _ = writeln!(out, "diffuse = \"{}\"", format!("{:?}", b.diffuse).to_lowercase());
    let _ = writeln!(out, "f0_dielectric = {}", num(b.f0_dielectric));
    let _ = writeln!(out, "seed = {}", b.seed);
    let _ = writeln!(out, "method = \"{}\"", m.method.id);
    let _ = writeln!(out, "glinty = {}", m.glinty);
    if !m.method.table.is_empty() {
        // Every parameter by name (the preset is then irrelevant: "default" plus these values).
        let _ = writeln!(out, "[material.params]");
        for (d, &x) in m.method.table.iter().zip(&m.params.values) {
            let val = match d.kind {
                ParamKind::Choice(c) => string(c.get(x as usize).copied().unwrap_or(c[0])),
                ParamKind::Bool => (x != 0.0).to_string(),
                ParamKind::Int => format!("{}", x as i64),
                ParamKind::Float => format!("{x:?}"),
            };
            let _ = writeln!(out, "{} = {val}{}", d.name, if d.unit.is_empty() { String::new() } else { format!("  # {}", d.unit) });
        }
    }
    out.push('\n');
}

/// One `[[light]]` table (each line prefixed with `prefix`: "# " writes it as a comment).
fn light(out: &mut String, l: &Light, prefix: &str) {
    let mut lines = vec!["[[light]]".to_string(), format!("type = \"{}\"", crate::lights::kind_name(&l.kind))];
    match l.kind {
        LightKind::Point { position, range } => {
            lines.push(format!("position = {}", v3(position)));
            lines.push(format!("range = {}  # m", num(range)));
        }
        LightKind::Spot { position, direction, range, inner_deg, outer_deg } => {
            lines.push(format!("position = {}", v3(position)));
            lines.push(format!("direction = {}", v3(direction)));
            lines.push(format!("range = {}  # m", num(range)));
            lines.push(format!("inner_angle = {}  # degrees", num(inner_deg)));
            lines.push(format!("outer_angle = {}  # degrees", num(outer_deg)));
        }
        LightKind::Directional { direction } => lines.push(format!("direction = {}", v3(direction))),
        LightKind::Rect { position, direction, up, width, height, range } => {
            lines.push(format!("position = {}", v3(position)));
            lines.push(format!("direction = {}", v3(direction)));
            lines.push(format!("up = {}", v3(up)));
            lines.push(format!("width = {}  # m", num(width)));
            lines.push(format!("height = {}  # m", num(height)));
            lines.push(format!("range = {}  # m", num(range)));
        }
        LightKind::Disk { position, direction, radius, range } => {
            lines.push(format!("position = {}", v3(position)));
            lines.push(format!("direction = {}", v3(direction)));
            lines.push(format!("radius = {}  # m", num(radius)));
            lines.push(format!("range = {}  # m", num(range)));
        }
        LightKind::Sphere { position, radius, range } => {
            lines.push(format!("position = {}", v3(position)));
            lines.push(format!("radius = {}  # m", num(radius)));
            lines.push(format!("range = {}  # m", num(range)));
        }
    }
    lines.push(format!("color = {}", v3(l.color)));
    // Area lights are given by their emitted power (docs/scene-format.md), the others by intensity.
    let key = if l.kind.is_area() { "power" } else { "intensity" };
    lines.push(format!("{key} = {}  # {}", num(l.intensity), crate::lights::intensity_unit(&l.kind)));
    for line in lines {
        let _ = writeln!(out, "{prefix}{line}");
    }
    out.push('\n');
}

/// The scene as a scene file: background, camera, materials, objects, glTF imports, lights,
/// and the switched-off lights `off` as commented-out `[[light]]` tables (uncomment to use).
pub fn to_toml(scene: &Scene, src: &Source, off: &[Light]) -> Result<String, String> {
    let mut out = String::new();
    let _ = writeln!(out, "# Written by glints view (\"save scene as\"); format: docs/scene-format.md\n");
    let _ = writeln!(out, "background = {}\n", v3(scene.background));
    let c = &scene.camera;
    let _ = writeln!(
        out,
        "[camera]\nyaw = {}\npitch = {}\ndistance = {}\ntarget = {}\nfov_y = {}\n",
        num(c.yaw_deg),
        num(c.pitch_deg),
        num(c.distance),
        v3(c.target),
        num(c.fov_y_deg)
    );
    let own = src.own_materials.min(scene.materials.len());
    // The imported materials the file overrides by name: the glTF's own (not the "(no UV)"
    // copies, made again on import, nor the fallback for objects without a material), and only
    // names that one imported material has (an override by a shared name would apply to all).
    let imported: Vec<&Material> = scene.materials[own..].iter().filter(|m| !m.uv_less && m.name != "gltf-default").collect();
    let unique: Vec<&Material> = imported.iter().copied().filter(|m| imported.iter().filter(|o| o.name == m.name).count() == 1).collect();
    let mut written = 0;
    for m in &scene.materials[..own] {
        // An own material that overrides a glTF material: what renders is the imported copy.
        let m = unique.iter().copied().find(|u| u.name == m.name).unwrap_or(m);
        material(&mut out, m);
        written += 1;
    }
    for m in unique.iter().filter(|u| !scene.materials[..own].iter().any(|o| o.name == u.name)) {
        material(&mut out, m);
        written += 1;
    }
    if written == 0 {
        // The format wants one [[material]]; this one matches no glTF material and no object.
        let mut m = scene.materials.first().cloned().ok_or("the scene has no material")?;
        m.name = "glints-view-unused".into();
        m.textures = None;
        material(&mut out, &m);
    }
    for (i, o) in scene.objects.iter().take(src.own_objects).enumerate() {
        if matches!(o.mesh, MeshKind::Imported(_)) {
            return Err(format!("object {}: an imported mesh listed as the scene's own; it cannot be written as an [[object]]", i + 1));
        }
        let mat = scene.materials.get(o.material).ok_or_else(|| format!("object {}: material {} does not exist", i + 1, o.material))?;
        let (s, q, p) = o.transform.to_scale_rotation_translation();
        if !(s.is_finite() && s.min_element() > 0.0) {
            return Err(format!("object {}: its transform has scale {s}; only positive scales can be written", i + 1));
        }
        // The reader builds Quat::from_euler(ZYX, z, y, x): x applied first, then y, then z.
        let (z, y, x) = q.to_euler(EulerRot::ZYX);
        let r = Vec3::new(x.to_degrees(), y.to_degrees(), z.to_degrees());
        let _ = writeln!(out, "[[object]]\nmesh = \"{}\"\nmaterial = {}\nposition = {}\nrotation = {}  # degrees\nscale = {}\n", o.mesh.name(), string(&mat.name), v3(p), v3(r), v3(s));
    }
    for g in &src.gltf {
        let p = g.to_str().ok_or_else(|| format!("glTF path {} is not UTF-8; a scene file cannot name it", g.display()))?;
        let _ = writeln!(out, "[[gltf]]\npath = {}\n", string(p));
    }
    for l in &scene.lights {
        light(&mut out, l, "");
    }
    if !off.is_empty() {
        let _ = writeln!(out, "# Switched off in the viewer (uncomment to use):");
        for l in off {
            light(&mut out, l, "# ");
        }
    }
    Ok(out)
}

/// Writes the scene file (temporary name, then renamed); returns the message to show.
pub fn save(path: &Path, scene: &Scene, src: &Source, off: &[Light]) -> Result<String, String> {
    if path.extension().is_none_or(|e| !e.eq_ignore_ascii_case("toml")) {
        return Err(format!("save scene as {}: end the file name in .toml (a scene file)", path.display()));
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty() && !d.is_dir()) {
        return Err(format!("save scene as {}: folder {} does not exist; create it first", path.display(), dir.display()));
    }
    let text = to_toml(scene, src, off)?;
    glints_methods::io::write_bytes_atomic(path, text.as_bytes()).map_err(|e| e.to_string())?;
    Ok(format!("saved {} ({} lights on{})", path.display(), scene.lights.len(), if off.is_empty() { String::new() } else { format!(", {} off as comments", off.len()) }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lights::{LightEdit, LightList, NewLight};

    fn assert_same(a: &Scene, b: &Scene, what: &str) {
        let close = |x: f32, y: f32| (x - y).abs() <= 1e-5 * x.abs().max(y.abs()).max(1.0);
        let close3 = |x: Vec3, y: Vec3| close(x.x, y.x) && close(x.y, y.y) && close(x.z, y.z);
        // Lights: same types and numbers, up to the reader's re-normalization of directions.
        assert_eq!(a.lights.len(), b.lights.len(), "{what}: lights");
        for (x, y) in a.lights.iter().zip(&b.lights) {
            let (fx, fy) = (light_numbers(x), light_numbers(y));
            assert!(crate::lights::kind_name(&x.kind) == crate::lights::kind_name(&y.kind) && fx.len() == fy.len() && fx.iter().zip(&fy).all(|(p, q)| close(*p, *q)), "{what}: light\n{x:?}\n{y:?}");
        }
        assert_eq!(a.camera, b.camera, "{what}: camera");
        assert_eq!(a.background, b.background, "{what}: background");
        assert_eq!(a.objects.len(), b.objects.len(), "{what}: objects");
        for (i, (x, y)) in a.objects.iter().zip(&b.objects).enumerate() {
            assert_eq!(x.mesh, y.mesh, "{what}: object {i} mesh");
            let (xm, ym) = (x.transform.to_cols_array(), y.transform.to_cols_array());
            assert!(xm.iter().zip(&ym).all(|(p, q)| (p - q).abs() <= 2e-5 * p.abs().max(1.0)), "{what}: object {i} transform\n{:?}\n{:?}", x.transform, y.transform);
            let (mx, my) = (&a.materials[x.material], &b.materials[y.material]);
            assert_eq!(mx.name, my.name, "{what}: object {i} material");
            assert_eq!(mx.method.id, my.method.id, "{what}: {} method", mx.name);
            assert_eq!(mx.params.values, my.params.values, "{what}: {} params", mx.name);
            assert_eq!(mx.base, my.base, "{what}: {} base", mx.name);
            assert_eq!((mx.glinty, mx.uv_less, mx.textures.is_some()), (my.glinty, my.uv_less, my.textures.is_some()), "{what}: {} flags", mx.name);
            assert!(close3(Vec3::from(mx.base.base_color), Vec3::from(my.base.base_color)));
        }
    }

    /// Every number of a light, in a fixed order.
    fn light_numbers(l: &Light) -> Vec<f32> {
        let mut v = vec![l.color.x, l.color.y, l.color.z, l.intensity];
        match l.kind {
            LightKind::Point { position, range } => v.extend([position.to_array().as_slice(), &[range]].concat()),
            LightKind::Spot { position, direction, range, inner_deg, outer_deg } => v.extend([position.to_array().as_slice(), &direction.to_array(), &[range, inner_deg, outer_deg]].concat()),
            LightKind::Directional { direction } => v.extend(direction.to_array()),
            LightKind::Rect { position, direction, up, width, height, range } => v.extend([position.to_array().as_slice(), &direction.to_array(), &up.to_array(), &[width, height, range]].concat()),
            LightKind::Disk { position, direction, radius, range } => v.extend([position.to_array().as_slice(), &direction.to_array(), &[radius, range]].concat()),
            LightKind::Sphere { position, radius, range } => v.extend([position.to_array().as_slice(), &[radius, range]].concat()),
        }
        v
    }

    fn round_trip(o: &OpenedScene, off: &[Light], what: &str) -> Scene {
        let dir = std::env::temp_dir().join(format!("glints-view-scene-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(format!("{what}.toml"));
        let msg = save(&path, &o.scene, &o.source, off).unwrap_or_else(|e| panic!("{what}: {e}"));
        assert!(msg.starts_with("saved"), "{msg}");
        let back = open(path.to_str().unwrap()).unwrap_or_else(|e| panic!("{what}: the saved file does not load: {e}\n{}", std::fs::read_to_string(&path).unwrap()));
        assert_same(&o.scene, &back.scene, what);
        back.scene
    }

    #[test]
    fn every_built_in_scene_and_the_gltf_test_files_round_trip() {
        // Would catch any field the writer loses or changes (a light's cone, a material's
        // parameter, an object's rotation order, a glTF import or override dropped).
        let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/test/");
        let mut names: Vec<String> = glints_render::scene::BUILTIN_SCENES.iter().map(|(n, _)| n.to_string()).collect();
        names.push(format!("{root}two-cubes-glints.toml"));
        names.push(format!("{root}two-cubes.gltf"));
        names.push(format!("{root}textured.gltf"));
        for name in &names {
            let o = open(name).unwrap_or_else(|e| panic!("{name}: {e}"));
            let what = Path::new(name).file_stem().unwrap().to_string_lossy().into_owned();
            round_trip(&o, &[], &what);
        }
        // The night demo and the comparison scene are built in code.
        let night = glints_render::night::night_scene(crate::default_method());
        round_trip(&OpenedScene { source: Source::own(&night), scene: night, label: "night".into() }, &[], "night");
    }

    #[test]
    fn edited_lights_and_methods_survive_save_and_load() {
        // Would catch edits that are not written (the point of "save scene as") and switched-off
        // lights that come back on.
        let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/test/");
        let mut o = open(&format!("{root}two-cubes.gltf")).unwrap();
        let m = glints_methods::methods().iter().find(|m| !m.table.is_empty()).unwrap();
        o.scene.set_method(m, "default").unwrap();
        let mut l = LightList::new(&o.scene.lights);
        l.apply(LightEdit::Add { kind: NewLight::Spot, centre: Vec3::ZERO, radius: 2.0 }).unwrap();
        l.apply(LightEdit::Add { kind: NewLight::Directional, centre: Vec3::ZERO, radius: 2.0 }).unwrap();
        l.apply(LightEdit::Cone(1, 12.5, 33.0)).unwrap();
        l.apply(LightEdit::Color(1, Vec3::new(0.9, 0.2, 0.1))).unwrap();
        l.apply(LightEdit::Intensity(2, 0.75)).unwrap();
        for kind in [NewLight::Rect, NewLight::Disk, NewLight::Sphere] {
            l.apply(LightEdit::Add { kind, centre: Vec3::ZERO, radius: 2.0 }).unwrap();
        }
        l.apply(LightEdit::Size(3, 1.25, 0.4)).unwrap();
        l.apply(LightEdit::Up(3, Vec3::new(1.0, 0.2, 0.0))).unwrap();
        l.apply(LightEdit::Size(4, 0.3, 0.0)).unwrap();
        l.apply(LightEdit::Intensity(5, 321.0)).unwrap();
        l.apply(LightEdit::SetOn(0, false)).unwrap();
        o.scene.lights = l.lit();
        let back = round_trip(&o, &l.off(), "edited");
        assert_eq!(back.lights.len(), 5, "the switched-off light is not loaded");
        assert_eq!(back.lights.iter().filter(|l| l.kind.is_area()).count(), 3);
        assert!(back.materials.iter().filter(|m| m.glinty).all(|x| x.method.id == m.id));
        let text = to_toml(&o.scene, &o.source, &l.off()).unwrap();
        assert!(text.contains("# [[light]]\n# type = \"point\""), "the off light is kept as a comment:\n{text}");
    }

    #[test]
    fn hybrid_materials_survive_save_and_load() {
        // Issue 24: a hybrid material (far method, its edited parameter, band, blend, band view)
        // is written as `method = "<near>+<far>"` with every parameter and read back the same.
        let mut s = glints_render::night::night_scene(crate::default_method());
        let m = &mut s.materials[0];
        m.set_method(glints_methods::method("deliot2023").unwrap(), "default").unwrap();
        m.set_far(Some(glints_methods::method("kica2024").unwrap())).unwrap();
        for (k, v) in [("far_glitter_strength", 12.0), ("band_start", 3.0), ("band_end", 300.0), ("band_blend", 1.0), ("band_view", 1.0)] {
            m.params.set(k, v).unwrap();
        }
        let want = m.params.values.clone();
        let o = OpenedScene { source: Source::own(&s), scene: s, label: "night".into() };
        let back = round_trip(&o, &[], "hybrid");
        assert_eq!(back.materials[0].method.id, "deliot2023+kica2024");
        assert_eq!(back.materials[0].params.values, want);
    }

    #[test]
    fn bad_save_targets_are_refused_with_the_fix() {
        let s = glints_render::night::night_scene(crate::default_method());
        let src = Source::own(&s);
        assert!(save(Path::new("scene.png"), &s, &src, &[]).unwrap_err().contains("end the file name in .toml"));
        assert!(save(Path::new("/no/such/folder/x.toml"), &s, &src, &[]).unwrap_err().contains("does not exist"));
        assert!(open("/no/such/file.toml").unwrap_err().contains("cannot be read"));
        assert!(open("moon").unwrap_err().contains("unknown scene"));
    }
}
