//! The benchmark's scenarios as data: which objects, lights and camera each configuration
//! renders (SPEC §4; thesis section 4.3). Scenario 3 is `glints_render::night` (shared with
//! the viewer).

use anyhow::{Result, anyhow};
use glam::{Mat4, Quat, Vec3};
use glints_methods::{BaseMaterial, MethodInfo};
use glints_render::mesh::MeshKind;
use glints_render::scene::{Light, LightKind, Material, Object, OrbitCamera, Scene};

/// Objects of scenarios 1 and 2 (the thesis's order: plane, cube, sphere, model, all).
pub const OBJECTS: [&str; 5] = ["plane", "cube", "sphere", "model", "all"];

/// Light counts of the light-count sweep (point lights over the plane).
pub const SWEEP_LIGHTS: [usize; 6] = [1, 3, 9, 27, 81, 135];

/// Preset variants (`<id>@<preset>`) measured by default besides `<id>` (its `default`
/// preset): every registered method's `contract.bench_variants` (SPEC §4 compares kica2024 with
/// runtime noise, its default, and with the noise texture).
pub fn preset_variants() -> Vec<String> {
    glints_methods::methods().iter().flat_map(|m| m.contract.bench_variants.iter().map(move |b| format!("{}@{}", m.id, b.preset))).collect()
}

/// The hybrid variants `<near>+<far>` scenario 3 measures by default besides the registered
/// methods (`glints_methods::hybrid::BENCH_PAIRS`: a physically based near method, a cheap
/// procedural far one; issue 24). Any `<near>+<far>` is accepted by `--methods`.
pub fn hybrid_variants() -> Result<Vec<Variant>> {
    glints_methods::hybrid::BENCH_PAIRS.iter().map(|s| Variant::parse(s)).collect()
}

fn is_baseline(m: &MethodInfo) -> bool {
    m.id == glints_methods::baseline().id
}

/// What a configuration shades with: the plain material, a method's pipeline with its glint
/// term off, the method (its `default` preset), or the method with another built-in preset
/// (`<id>@<preset>`; the index is into `MethodInfo::presets`), or the breakdown's prepare-only
/// variant (`<id>:prepare`: the method's prepare stage in full, every light shaded by its smooth
/// lobe; `FrameSettings::prepare_only`).
#[derive(Clone, Copy, Debug)]
pub enum Variant {
    None,
    Off(&'static MethodInfo),
    On(&'static MethodInfo),
    Preset(&'static MethodInfo, usize),
    Prepare(&'static MethodInfo),
}

impl Variant {
    /// The name in results: `none` (the baseline's id), `<id>:off`, `<id>`.
    pub fn name(&self) -> String {
        match self {
            Variant::None => glints_methods::baseline().id.into(),
            Variant::Off(m) => format!("{}:off", m.id),
            Variant::On(m) => m.id.into(),
            Variant::Preset(m, i) => format!("{}@{}", m.id, m.presets[*i].name),
            Variant::Prepare(m) => format!("{}:prepare", m.id),
        }
    }

    pub fn parse(s: &str) -> Result<Variant> {
        if s == glints_methods::baseline().id {
            return Ok(Variant::None);
        }
        if let Some((id, preset)) = s.split_once('@') {
            let m = glints_methods::method(id).map_err(|e| anyhow!("--methods `{s}`: {e} (use none, <id>, <id>:off or <id>@<preset>)"))?;
            if preset == "default" {
                return Ok(if is_baseline(m) { Variant::None } else { Variant::On(m) });
            }
            let i = m.presets.iter().position(|p| p.name == preset).ok_or_else(|| {
                anyhow!("--methods `{s}`: method `{}` has no preset `{preset}`; use one of: {}", m.id, m.preset_names().join(", "))
            })?;
            return Ok(Variant::Preset(m, i));
        }
        if let Some(id) = s.strip_suffix(":prepare") {
            let m = glints_methods::method(id).map_err(|e| anyhow!("--methods `{s}`: {e} (use none, <id>, <id>:off, <id>:prepare or <id>@<preset>)"))?;
            if is_baseline(m) {
                return Err(anyhow!("--methods `{s}`: `{}` has no prepare stage to separate; use {}", m.id, m.id));
            }
            return Ok(Variant::Prepare(m));
        }
        let (id, off) = match s.strip_suffix(":off") {
            Some(id) => (id, true),
            None => (s, false),
        };
        let m = glints_methods::method(id).map_err(|e| anyhow!("--methods `{s}`: {e} (use none, <id>, <id>:off, <id>:prepare or <id>@<preset>)"))?;
        if is_baseline(m) {
            return Ok(Variant::None);
        }
        Ok(if off { Variant::Off(m) } else { Variant::On(m) })
    }

    /// `none`, then `<id>:off` and `<id>` for every registered method, then its
    /// [`preset_variants`].
    pub fn all() -> Vec<Variant> {
        let mut v = vec![Variant::None];
        for m in glints_methods::methods().iter().filter(|m| !is_baseline(m)) {
            v.push(Variant::Off(m));
            v.push(Variant::On(m));
        }
        v.extend(preset_variants().iter().filter_map(|s| Variant::parse(s).ok()));
        v
    }

    /// The method (the registry's `none` for the plain variant).
    pub fn method(&self) -> &'static MethodInfo {
        match self {
            Variant::None => glints_methods::baseline(),
            Variant::Off(m) | Variant::On(m) | Variant::Preset(m, _) | Variant::Prepare(m) => m,
        }
    }

    /// Puts this variant on every glinty material of `scene`.
    pub fn apply(&self, scene: &mut Scene) -> Result<()> {
        let preset = if let Variant::Preset(m, i) = self { m.presets[*i].name } else { "default" };
        scene.set_method(self.method(), preset)?;
        let on = !matches!(self, Variant::Off(_));
        for m in scene.materials.iter_mut().filter(|m| m.glinty) {
            m.glints_on = on;
        }
        Ok(())
    }
}

fn glinty(name: &str, color: [f32; 3], metallic: f32, alpha: f32, seed: u32) -> Material {
    let method = glints_methods::baseline();
    let base = BaseMaterial { base_color: color, metallic, alpha: [alpha, alpha], seed, ..BaseMaterial::default() };
    Material { name: name.into(), base, method, preset: "default".into(), params: method.defaults(), glinty: true, glints_on: true, textures: None, uv_less: false }
}

fn obj(mesh: MeshKind, material: usize, pos: Vec3, scale: f32) -> Object {
    Object { mesh, transform: Mat4::from_scale_rotation_translation(Vec3::splat(scale), Quat::IDENTITY, pos), material }
}

fn point(pos: Vec3, intensity: f32) -> Light {
    Light { kind: LightKind::Point { position: pos, range: 200.0 }, color: Vec3::new(1.0, 0.97, 0.92), intensity }
}

/// Objects of scenario 1/2 for `object` (one of [`OBJECTS`]) and the camera that frames them.
fn objects(object: &str) -> Result<(Vec<Material>, Vec<Object>, OrbitCamera)> {
    let mats = vec![
        glinty("plane", [0.04, 0.045, 0.06], 0.0, 0.15, 1),
        glinty("cube", [0.5, 0.1, 0.1], 0.2, 0.15, 2),
        glinty("sphere", [0.03, 0.04, 0.08], 0.0, 0.15, 3),
        glinty("model", [0.8, 0.7, 0.4], 1.0, 0.15, 4),
    ];
    let cam = |pitch: f32, distance: f32, y: f32| OrbitCamera { yaw_deg: 0.0, pitch_deg: pitch, distance, target: Vec3::new(0.0, y, 0.0), fov_y_deg: 40.0 };
    let (objects, camera) = match object {
        "plane" => (vec![obj(MeshKind::Plane, 0, Vec3::ZERO, 2.0)], cam(35.0, 4.5, 0.0)),
        "cube" => (vec![obj(MeshKind::Cube, 1, Vec3::ZERO, 1.0)], cam(25.0, 5.0, 0.0)),
        "sphere" => (vec![obj(MeshKind::Sphere, 2, Vec3::ZERO, 1.0)], cam(20.0, 4.0, 0.0)),
        "model" => (vec![obj(MeshKind::Model, 3, Vec3::ZERO, 1.0)], cam(25.0, 4.5, 0.0)),
        // Together, overlapping (the thesis wants occlusion, not looks).
        "all" => (
            vec![
                obj(MeshKind::Plane, 0, Vec3::ZERO, 3.0),
                obj(MeshKind::Cube, 1, Vec3::new(-1.6, 0.7, 0.0), 0.7),
                obj(MeshKind::Sphere, 2, Vec3::new(0.0, 0.8, 0.5), 0.8),
                obj(MeshKind::Model, 3, Vec3::new(1.6, 1.0, -0.3), 0.8),
            ],
            cam(30.0, 6.5, 0.5),
        ),
        _ => return Err(anyhow!("unknown object `{object}`; use one of {}", OBJECTS.join(", "))),
    };
    Ok((mats, objects, camera))
}

fn scene(name: String, object: &str, lights: Vec<Light>) -> Result<Scene> {
    let (materials, objects, camera) = objects(object)?;
    // Through the scene format, so fields added to `Scene` later keep their defaults.
    let mut s = Scene::from_toml("[[material]]\nname = \"m\"\n[[object]]\nmesh = \"plane\"\n", &name)?;
    (s.camera, s.materials, s.objects, s.lights, s.background) = (camera, materials, objects, lights, Vec3::new(0.015, 0.015, 0.02));
    Ok(s)
}

/// Scenario 1: one point light (range 200 m) above the object, slightly behind it so the
/// highlight is in view.
pub fn scenario1(object: &str) -> Result<Scene> {
    scene(format!("scenario 1 {object}"), object, vec![point(Vec3::new(0.0, 3.1, -2.5), 120.0)])
}

/// Scenario 1 under an area light (issue 20's "rect light vs point light" cost): scenario 1
/// with its point light replaced by a 1 m × 0.5 m rect at the same place, facing straight
/// down, of the same power (4π × the point light's intensity). Compare its lighting pass with
/// scenario 1's, same object, method and path (issue 20's goal for deliot2023: ≤ 1.3×).
pub fn scenario1_rect(object: &str) -> Result<Scene> {
    let p = point(Vec3::new(0.0, 3.1, -2.5), 120.0);
    let LightKind::Point { position, .. } = p.kind else { unreachable!("point() makes a point light") };
    let rect = LightKind::Rect { position, direction: Vec3::new(0.0, -1.0, 0.0), up: Vec3::new(0.0, 0.0, 1.0), width: 1.0, height: 0.5, range: 200.0 };
    let light = Light { kind: rect, color: p.color, intensity: 4.0 * std::f32::consts::PI * p.intensity };
    scene(format!("scenario 1rect {object}"), object, vec![light])
}

/// Scenario 2: three point lights side by side (along x), away from the camera (at -z).
pub fn scenario2(object: &str) -> Result<Scene> {
    let lights = [-2.5f32, 0.0, 2.5].iter().map(|&x| point(Vec3::new(x, 3.1, -3.0), 80.0)).collect();
    scene(format!("scenario 2 {object}"), object, lights)
}

/// The light-count sweep: `n` point lights (range 200 m: every light reaches every pixel)
/// on a grid over the plane of scenario 1, total power kept constant.
pub fn sweep(n: usize) -> Result<Scene> {
    let side = (n as f32).sqrt().ceil() as usize;
    let lights = (0..n)
        .map(|i| {
            let (gx, gz) = ((i % side) as f32, (i / side) as f32);
            let f = |g: f32| if side > 1 { -2.0 + 4.0 * g / (side - 1) as f32 } else { 0.0 };
            point(Vec3::new(f(gx), 3.1, f(gz) - 2.5), 120.0 / n as f32)
        })
        .collect();
    scene(format!("sweep {n} lights"), "plane", lights)
}

/// Scenario 3: the night scene (camera set per frame by [`night_camera`]).
pub fn scenario3() -> Scene {
    glints_render::night::night_scene(glints_methods::baseline())
}

pub use glints_render::night::{NIGHT_LOOP_SECONDS, night_camera};

/// The time of frame `i` of `n` timed frames: a fixed step over one loop, so every run with
/// the same `n` renders the same frames.
pub fn night_time(i: usize, n: usize) -> f32 {
    NIGHT_LOOP_SECONDS * i as f32 / n.max(1) as f32
}

#[cfg(test)]
mod variant_tests {
    use super::*;

    #[test]
    fn hybrid_variants_parse_and_apply_to_the_night_scene() {
        // `deliot2023+kica2024` is a variant named as given; on scenario 3 every glinty
        // material gets the hybrid with kica2024 matched to deliot2023 (its roughness to the
        // material's alpha) and the band's density from deliot2023's parameters.
        let v = Variant::parse("deliot2023+kica2024").unwrap();
        assert_eq!(v.name(), "deliot2023+kica2024");
        assert!(hybrid_variants().unwrap().iter().any(|x| x.name() == "chermain2020+shopf"));
        let mut s = scenario3();
        v.apply(&mut s).unwrap();
        let m = s.materials.iter().find(|m| m.glinty).unwrap();
        assert_eq!(m.method.id, "deliot2023+kica2024");
        assert_eq!(m.params.get("far_roughness_x"), Some(f64::from(m.base.alpha[0])));
        let rho = glints_methods::hybrid::near_density(glints_methods::method("deliot2023").unwrap(), &glints_methods::hybrid::near_values(m.method, &m.params).unwrap()).unwrap();
        assert!((m.params.get("band_density").unwrap() / rho - 1.0).abs() < 1e-6);
        let e = Variant::parse("deliot2023+nope").unwrap_err().to_string();
        assert!(e.contains("unknown method `nope`"), "{e}");
    }

    #[test]
    fn preset_variants_parse_apply_and_are_in_all() {
        // `kica2024@texture` puts the texture preset (noise_source = texture) on every glinty
        // material; `all()` measures it by default (SPEC §4: runtime noise vs noise texture).
        let v = Variant::parse("kica2024@texture").unwrap();
        assert_eq!(v.name(), "kica2024@texture");
        assert!(Variant::all().iter().any(|x| x.name() == "kica2024@texture"));
        let mut s = Scene::load("plane").unwrap();
        v.apply(&mut s).unwrap();
        let m = s.materials.iter().find(|m| m.glinty).unwrap();
        assert_eq!(m.method.id, "kica2024");
        assert_eq!(m.params.get("noise_source"), Some(1.0));
        // The plain method keeps its default (runtime noise).
        Variant::parse("kica2024").unwrap().apply(&mut s).unwrap();
        assert_eq!(s.materials.iter().find(|m| m.glinty).unwrap().params.get("noise_source"), Some(0.0));
        assert_eq!(Variant::parse("kica2024@default").unwrap().name(), "kica2024");
        let e = Variant::parse("kica2024@nope").unwrap_err().to_string();
        assert!(e.contains("no preset `nope`") && e.contains("texture"), "{e}");
    }
}

#[cfg(test)]
mod rect_tests {
    use super::*;

    #[test]
    fn scenario1_rect_is_scenario1_with_a_rect_of_the_same_power() {
        // The bench's "rect light vs point light" pair must differ in the light only.
        for o in OBJECTS {
            let (p, r) = (scenario1(o).unwrap(), scenario1_rect(o).unwrap());
            assert_eq!((p.lights.len(), r.lights.len()), (1, 1));
            let LightKind::Point { position: pp, .. } = p.lights[0].kind else { panic!("scenario 1 has a point light") };
            let LightKind::Rect { position: rp, direction, width, height, .. } = r.lights[0].kind else { panic!("1rect has a rect light") };
            assert_eq!(pp, rp);
            assert!(direction.y < -0.99 && width * height > 0.0);
            assert!((r.lights[0].intensity - 4.0 * std::f32::consts::PI * p.lights[0].intensity).abs() < 1e-3, "power");
            assert_eq!(p.objects.len(), r.objects.len());
            assert_eq!(p.camera, r.camera);
        }
    }
}
