//! Scenes: objects, materials, lights and a camera, read from TOML (format in docs/scene-format.md).
//! The built-in scenes are TOML files too (`assets/scenes/`), so there is one format.

use crate::error::{Error, Result};
use crate::mesh::MeshKind;
use glam::{Mat4, Quat, Vec3};
use glints_methods::{BaseMaterial, Diffuse, MethodInfo, Ndf, ParamValues};
use serde::Deserialize;
use std::collections::BTreeMap;

/// Orbit camera around `target`: yaw about +y, pitch above the horizon (degrees).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    pub yaw_deg: f32,
    pub pitch_deg: f32,
    pub distance: f32,
    pub target: Vec3,
    pub fov_y_deg: f32,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self { yaw_deg: 0.0, pitch_deg: 20.0, distance: 4.0, target: Vec3::ZERO, fov_y_deg: 40.0 }
    }
}

impl OrbitCamera {
    pub fn eye(&self) -> Vec3 {
        let (y, p) = (self.yaw_deg.to_radians(), self.pitch_deg.to_radians());
        self.target + self.distance * Vec3::new(p.cos() * y.sin(), p.sin(), p.cos() * y.cos())
    }

    pub fn view(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye(), self.target, Vec3::Y)
    }

    pub fn proj(&self, aspect: f32) -> Mat4 {
        let near = (self.distance * 0.01).clamp(0.001, 0.1);
        Mat4::perspective_rh(self.fov_y_deg.to_radians(), aspect, near, near * 1e5)
    }

    /// Parses `yaw,pitch,distance` (degrees, degrees, world units).
    pub fn parse_override(&mut self, text: &str) -> Result<()> {
        let parts: Vec<_> = text.split(',').map(|s| s.trim().parse::<f32>()).collect();
        let bad = || Error::new(format!("--camera `{text}`: expected yaw,pitch,distance in degrees, degrees and world units, e.g. --camera 30,20,4"));
        if parts.len() != 3 {
            return Err(bad());
        }
        let v: Vec<f32> = parts.into_iter().collect::<std::result::Result<_, _>>().map_err(|_| bad())?;
        if v.iter().any(|x| !x.is_finite()) {
            return Err(bad());
        }
        if v[2] <= 0.0 {
            return Err(Error::new(format!("--camera `{text}`: distance {} must be greater than 0", v[2])));
        }
        if v[1].abs() >= 90.0 {
            return Err(Error::new(format!("--camera `{text}`: pitch {} must be inside (-90, 90) degrees", v[1])));
        }
        (self.yaw_deg, self.pitch_deg, self.distance) = (v[0], v[1], v[2]);
        Ok(())
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// Point light with a range (m) beyond which it contributes nothing.
    Point { position: Vec3, range: f32 },
    /// Spot light: cone half-angles (degrees) for the smooth falloff from inner to outer.
    Spot { position: Vec3, direction: Vec3, range: f32, inner_deg: f32, outer_deg: f32 },
    /// Directional light travelling along `direction`.
    Directional { direction: Vec3 },
    /// Rectangle of `width` × `height` metres centred on `position`, emitting from its front
    /// side only, toward `direction` (unit); `up` (unit, ⟂ `direction`) runs along its height.
    /// Contributes nothing beyond `range` metres of its nearest point.
    Rect { position: Vec3, direction: Vec3, up: Vec3, width: f32, height: f32, range: f32 },
    /// Disk of `radius` metres centred on `position`, emitting toward `direction` (unit) only.
    Disk { position: Vec3, direction: Vec3, radius: f32, range: f32 },
    /// Ball of `radius` metres around `position`, emitting outward everywhere.
    Sphere { position: Vec3, radius: f32, range: f32 },
}

impl LightKind {
    /// Whether this is an area light (rect, disk, sphere): shaded by the methods' area entry
    /// point, its `intensity` the emitted power.
    pub fn is_area(&self) -> bool {
        matches!(self, LightKind::Rect { .. } | LightKind::Disk { .. } | LightKind::Sphere { .. })
    }

    /// The emitting area in m² of an area light (rect w h, disk π r², sphere 4 π r²); 0 otherwise.
    pub fn area(&self) -> f32 {
        match *self {
            LightKind::Rect { width, height, .. } => width * height,
            LightKind::Disk { radius, .. } => std::f32::consts::PI * radius * radius,
            LightKind::Sphere { radius, .. } => 4.0 * std::f32::consts::PI * radius * radius,
            _ => 0.0,
        }
    }
}

/// A light. `intensity` is radiant intensity in W/sr for point and spot lights, irradiance in
/// W/m^2 on a surface facing a directional light, and the emitted power (radiant flux) in W
/// for area lights (rect, disk, sphere: uniform Lambertian emitters, so their radiance is
/// `intensity / (π × area)`, [`Light::area_radiance`]); `color` is linear RGB and multiplies
/// it. A point light of intensity I emits 4π I watts: an area light with `intensity` 4π I has
/// the same power.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    pub kind: LightKind,
    pub color: Vec3,
    pub intensity: f32,
}

impl Light {
    /// An area light's radiance per unit colour, W m⁻² sr⁻¹: a uniform Lambertian emitter of
    /// power P over area A emits P = π L A (one-sided rect and disk: A their area; sphere: A =
    /// 4π r², its whole surface). 0 for the other kinds.
    pub fn area_radiance(&self) -> f32 {
        let a = self.kind.area();
        if a > 0.0 { self.intensity / (std::f32::consts::PI * a) } else { 0.0 }
    }
}

#[derive(Clone, Debug)]
pub struct Material {
    pub name: String,
    pub base: BaseMaterial,
    pub method: &'static MethodInfo,
    pub preset: String,
    pub params: ParamValues,
    /// Whether `--method` overrides this material (false for e.g. a plain ground).
    pub glinty: bool,
    /// Glint term on (false = the benchmark's "glints off" shader).
    pub glints_on: bool,
    /// Base colour / metallic-roughness / normal textures (glTF materials), multiplying the
    /// base material's factors.
    pub textures: Option<std::sync::Arc<crate::textures::MaterialTextures>>,
    /// Drawn on glTF meshes without TEXCOORD_0 (their UVs are all 0). A method that places its
    /// glints by UV (`MethodInfo::uses_uv`) would show nothing there (deliot2023, zirr2016 and
    /// kemppinen2025 render black), so it falls back: to its UV-free mode where its table has a
    /// `uv_free` parameter (kemppinen2025), else to glints off, its smooth lobe
    /// ([`Material::glints_active`]). The import makes a separate copy of a material for its
    /// UV-less objects.
    pub uv_less: bool,
}

impl Material {
    /// Switches the method (and its preset), keeping the base material.
    pub fn set_method(&mut self, method: &'static MethodInfo, preset: &str) -> Result<()> {
        self.params = method.preset(preset).map_err(|e| Error::new(e.to_string()))?;
        // A hybrid's far roughness follows this material's alpha (the preset's other values stay).
        glints_methods::hybrid::match_material_alpha(method, &mut self.params, self.base.alpha);
        self.method = method;
        self.preset = preset.to_string();
        self.apply_uv_fallback();
        Ok(())
    }

    /// The near method: the method itself, or a hybrid's near method (issue 24).
    pub fn near_method(&self) -> &'static MethodInfo {
        glints_methods::hybrid::parts(self.method).map_or(self.method, |(n, _)| n)
    }

    /// A hybrid's far method (None: not a hybrid).
    pub fn far_method(&self) -> Option<&'static MethodInfo> {
        glints_methods::hybrid::parts(self.method).map(|(_, f)| f)
    }

    /// Gives the material a far method (a hybrid `<near>+<far>`, the far method matched to the
    /// near one's current values and the material's alpha; a hybrid's band settings are kept),
    /// or none (`None`: the near method alone, with its current values).
    pub fn set_far(&mut self, far: Option<&'static MethodInfo>) -> Result<()> {
        use glints_methods::hybrid;
        let near = self.near_method();
        let nv = hybrid::near_values(self.method, &self.params).unwrap_or_else(|| self.params.clone());
        let Some(far) = far else {
            self.method = near;
            self.params = nv;
            self.apply_uv_fallback();
            return Ok(());
        };
        let h = hybrid::hybrid(near, far).map_err(Error::new)?;
        let mut v = hybrid::values(h, near, &nv, far, None, Some(self.base.alpha)).map_err(Error::new)?;
        if hybrid::is_hybrid(self.method) {
            for name in ["band_start", "band_end", "band_blend", "band_view"] {
                if let Some(x) = self.params.get(name) {
                    v.set(name, x).map_err(|e| Error::new(e.to_string()))?;
                }
            }
        }
        self.method = h;
        self.params = v;
        self.apply_uv_fallback();
        Ok(())
    }

    /// Whether the glint term is drawn: `glints_on`, unless the material is [`uv_less`] and its
    /// method needs UVs and has no UV-free mode (then its smooth lobe is drawn).
    ///
    /// [`uv_less`]: Material::uv_less
    pub fn glints_active(&self) -> bool {
        self.glints_on && !(self.uv_less && self.method.uses_uv && self.params.get("uv_free").is_none())
    }

    /// For a [`uv_less`](Material::uv_less) material whose method places glints by UV: turns the
    /// method's UV-free mode on where it has one, and says which fallback is taken (None: no
    /// fallback needed).
    pub fn apply_uv_fallback(&mut self) -> Option<String> {
        if !self.uv_less || !self.method.uses_uv {
            return None;
        }
        let what = format!("material `{}` with {} on a mesh without TEXCOORD_0", self.name, self.method.id);
        if self.params.set("uv_free", 1.0).is_ok() {
            return Some(format!("{what}: its UV-free mode is used there (uv_free = 1)"));
        }
        Some(format!("{what}: the method needs UVs, so its glints are off there (the smooth lobe is drawn); add TEXCOORD_0 to the mesh for glints"))
    }
}

#[derive(Clone, Debug)]
pub struct Object {
    pub mesh: MeshKind,
    pub transform: Mat4,
    pub material: usize,
}

#[derive(Clone, Debug)]
pub struct Scene {
    pub name: String,
    pub camera: OrbitCamera,
    pub materials: Vec<Material>,
    pub objects: Vec<Object>,
    pub lights: Vec<Light>,
    /// Linear RGB radiance behind the objects.
    pub background: Vec3,
    /// Meshes imported from glTF files, drawn by objects with `MeshKind::Imported(index)`.
    pub meshes: Vec<std::sync::Arc<crate::mesh::Mesh>>,
    /// Environment lighting (`[environment]`, `--env`); None = none.
    pub environment: Option<crate::env::Environment>,
}

/// The built-in scenes, by name, as TOML (assets/scenes/).
pub const BUILTIN_SCENES: &[(&str, &str)] = &[
    ("compare", include_str!("../../../assets/scenes/compare.toml")),
    ("plane", include_str!("../../../assets/scenes/plane.toml")),
    ("sphere", include_str!("../../../assets/scenes/sphere.toml")),
    ("cube", include_str!("../../../assets/scenes/cube.toml")),
    ("capsule", include_str!("../../../assets/scenes/capsule.toml")),
    ("model", include_str!("../../../assets/scenes/model.toml")),
    ("softbox", include_str!("../../../assets/scenes/softbox.toml")),
];

impl Scene {
    /// The vertices and indices an object's mesh kind stands for.
    pub fn mesh_data(&self, kind: MeshKind) -> crate::mesh::Mesh {
        match kind {
            MeshKind::Imported(i) => self.meshes.get(i as usize).map(|m| (**m).clone()).unwrap_or_default(),
            k => k.build(),
        }
    }

    /// A built-in scene name, a `.toml` scene file or a `.gltf` / `.glb` file (framed by a
    /// default camera and lit by a default light).
    pub fn load(name_or_path: &str) -> Result<Scene> {
        if let Some((name, text)) = BUILTIN_SCENES.iter().find(|(n, _)| *n == name_or_path) {
            return Scene::from_toml(text, name);
        }
        let lower = name_or_path.to_ascii_lowercase();
        if lower.ends_with(".gltf") || lower.ends_with(".glb") {
            let mut s = Scene { name: name_or_path.to_string(), camera: OrbitCamera::default(), materials: Vec::new(), objects: Vec::new(), lights: Vec::new(), background: Vec3::new(0.02, 0.02, 0.025), meshes: Vec::new(), environment: None };
            s.import_gltf(std::path::Path::new(name_or_path), &[])?;
            s.frame_default();
            return Ok(s);
        }
        if name_or_path.ends_with(".toml") {
            let bytes = std::fs::read(name_or_path).map_err(|e| Error::new(format!("scene file {name_or_path}: cannot be read ({e}); check the path")))?;
            let text = glints_methods::registry::utf8_text(bytes).map_err(|why| Error::new(format!("scene file {name_or_path}: {why}")))?;
            return Scene::from_toml(&text, name_or_path);
        }
        Err(Error::new(format!(
            "unknown scene `{name_or_path}`; use a built-in scene ({}), a .toml scene file or a .gltf/.glb file",
            BUILTIN_SCENES.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
        )))
    }

    pub fn from_toml(text: &str, name: &str) -> Result<Scene> {
        let what = if BUILTIN_SCENES.iter().any(|(n, _)| *n == name) { format!("built-in scene `{name}`") } else { format!("scene file {name}") };
        let err = |why: String| Error::new(format!("{what}: {why}"));
        let f: SceneFile = toml::from_str(text).map_err(|e| err(format!("is not a valid scene ({}); see docs/scene-format.md", toml_error(&e, text))))?;
        let mut materials = Vec::new();
        for m in &f.material {
            materials.push(m.build().map_err(|e| err(format!("material `{}`: {e}", m.name)))?);
        }
        if materials.is_empty() {
            return Err(err("has no [[material]]; add at least one".into()));
        }
        let mut objects = Vec::new();
        let mut imported = Scene { name: name.to_string(), camera: OrbitCamera::default(), materials: Vec::new(), objects: Vec::new(), lights: Vec::new(), background: Vec3::ZERO, meshes: Vec::new(), environment: None };
        for g in &f.gltf {
            let base = std::path::Path::new(name).parent().unwrap_or(std::path::Path::new("."));
            let p = if std::path::Path::new(&g.path).is_absolute() { std::path::PathBuf::from(&g.path) } else { base.join(&g.path) };
            imported.import_gltf(&p, &materials)?;
        }
        for (i, o) in f.object.iter().enumerate() {
            let mi = match &o.material {
                None => 0,
                Some(n) => materials.iter().position(|m| &m.name == n).ok_or_else(|| {
                    err(format!("object {} uses material `{n}`, which no [[material]] defines", i + 1))
                })?,
            };
            objects.push(o.build(mi).map_err(|e| err(format!("object {}: {e}", i + 1)))?);
        }
        let lights = f.light.iter().enumerate().map(|(i, l)| l.build().map_err(|e| err(format!("light {}: {e}", i + 1)))).collect::<Result<Vec<_>>>()?;
        let camera = match &f.camera {
            None => OrbitCamera::default(),
            Some(c) => c.build().map_err(|e| err(format!("[camera]: {e}")))?,
        };
        let background = vec3(&f.background, "background", RGB).map_err(err)?.unwrap_or(Vec3::new(0.02, 0.02, 0.025));
        if !background.is_finite() || background.min_element() < 0.0 {
            return Err(err("background must be three finite non-negative numbers".into()));
        }
        // Imported objects come after the file's own; their materials after the file's.
        let offset = materials.len();
        materials.extend(imported.materials);
        objects.extend(imported.objects.into_iter().map(|mut o| {
            o.material += offset;
            o
        }));
        if objects.is_empty() {
            return Err(err("has no [[object]] and no [[gltf]]; add at least one".into()));
        }
        let base = std::path::Path::new(name).parent().unwrap_or(std::path::Path::new("."));
        let environment = match &f.environment {
            None => None,
            Some(e) => Some(e.build(base).map_err(|e| err(format!("[environment]: {e}")))?),
        };
        Ok(Scene { name: name.to_string(), camera, materials, objects, lights, background, meshes: imported.meshes, environment })
    }

    /// Adds a glTF file's meshes, objects and materials. A material of `overrides` whose name
    /// equals a glTF material's name replaces it (that is how a glint method and its parameters
    /// are attached to a glTF material from a scene file).
    pub fn import_gltf(&mut self, path: &std::path::Path, overrides: &[Material]) -> Result<()> {
        let g = crate::gltf_load::load(path)?;
        for note in &g.ignored {
            eprintln!("note: glTF file {}: not used: {note}", path.display());
        }
        let mesh_base = self.meshes.len() as u32;
        self.meshes.extend(g.meshes.into_iter().map(std::sync::Arc::new));
        let mat_base = self.materials.len();
        for gm in &g.materials {
            let mut m = match overrides.iter().find(|o| o.name == gm.name) {
                Some(o) => o.clone(),
                None => Material {
                    name: gm.name.clone(),
                    base: BaseMaterial { base_color: gm.base_color, metallic: gm.metallic, alpha: [gm.alpha; 2], ..BaseMaterial::default() },
                    method: &glints_methods::methods()[0],
                    preset: "default".into(),
                    params: glints_methods::methods()[0].defaults(),
                    glinty: true,
                    glints_on: true,
                    textures: None,
                    uv_less: false,
                },
            };
            // The file's textures stay with its material, also where a scene file attaches a
            // glint method (they multiply that material's factors).
            m.textures = gm.textures.clone();
            self.materials.push(m);
        }
        let default_mat = self.materials.len();
        let mut need_default = false;
        // Objects on meshes without UVs get a UV-less copy of their material (made once per
        // material), whose method falls back (`Material::uv_less`).
        let mut uv_less_copy: std::collections::HashMap<usize, usize> = std::collections::HashMap::new();
        let mut objects = Vec::new();
        for o in g.objects {
            let material = match o.material {
                Some(i) => mat_base + i,
                None => {
                    need_default = true;
                    default_mat
                }
            };
            objects.push((o.mesh, o.transform, material, g.mesh_has_uv.get(o.mesh).copied().unwrap_or(true)));
        }
        if need_default {
            let none = &glints_methods::methods()[0];
            self.materials.push(Material { name: "gltf-default".into(), base: BaseMaterial::default(), method: none, preset: "default".into(), params: none.defaults(), glinty: true, glints_on: true, textures: None, uv_less: false });
        }
        for (mesh, transform, mut material, has_uv) in objects {
            if !has_uv {
                material = *uv_less_copy.entry(material).or_insert_with(|| {
                    let mut m = self.materials[material].clone();
                    m.name = format!("{} (no UV)", m.name);
                    m.uv_less = true;
                    if let Some(note) = m.apply_uv_fallback() {
                        eprintln!("note: glTF file {}: {note}", path.display());
                    }
                    self.materials.push(m);
                    self.materials.len() - 1
                });
            }
            self.objects.push(Object { mesh: MeshKind::Imported(mesh_base + mesh as u32), transform, material });
        }
        Ok(())
    }

    /// Frames every object with the default camera and adds a default point light beside it.
    pub fn frame_default(&mut self) {
        let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
        for o in &self.objects {
            for v in &self.mesh_data(o.mesh).vertices {
                let p = o.transform.transform_point3(Vec3::from(v.position));
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        let centre = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(1e-3);
        // Looking down 30 degrees from a distance at which the bounding sphere fills the view.
        let mut cam = OrbitCamera { target: centre, pitch_deg: 30.0, ..OrbitCamera::default() };
        cam.distance = radius / (cam.fov_y_deg.to_radians() * 0.5).sin();
        self.camera = cam;
        let eye = cam.eye();
        let pos = eye + (Vec3::Y * 0.6 + cam.view().inverse().x_axis.truncate() * 0.4) * cam.distance;
        let d = (pos - centre).length();
        // Irradiance about 3 W/m^2 at the centre, like the built-in scenes.
        self.lights.push(Light { kind: LightKind::Point { position: pos, range: 10.0 * d }, color: Vec3::ONE, intensity: 3.0 * d * d });
    }

    /// Applies `--method` / `--preset` to every glinty material.
    pub fn set_method(&mut self, method: &'static MethodInfo, preset: &str) -> Result<()> {
        for m in self.materials.iter_mut().filter(|m| m.glinty) {
            m.set_method(method, preset)?;
            if let Some(note) = m.apply_uv_fallback() {
                eprintln!("note: {note}");
            }
        }
        Ok(())
    }

    /// Offsets every material's seed (the `--seed` option).
    pub fn set_seed(&mut self, seed: u32) {
        for (i, m) in self.materials.iter_mut().enumerate() {
            m.base.seed = seed.wrapping_add(i as u32);
        }
    }
}

// ---- the file format ----

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    camera: Option<CameraDesc>,
    background: Option<toml::Value>,
    #[serde(default)]
    material: Vec<MaterialDesc>,
    #[serde(default)]
    object: Vec<ObjectDesc>,
    #[serde(default)]
    light: Vec<LightDesc>,
    #[serde(default)]
    gltf: Vec<GltfDesc>,
    environment: Option<EnvironmentDesc>,
}

/// `[environment]`: `file = "sky.hdr"` (an equirectangular .hdr or .exr, relative to the
/// scene file), `constant = [r, g, b]`, or neither (the procedural sky, tuned by
/// `[environment.sky]`); `intensity`, `rotation` (degrees about +y), `background`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EnvironmentDesc {
    file: Option<String>,
    constant: Option<toml::Value>,
    sky: Option<SkyDesc>,
    intensity: Option<f32>,
    rotation: Option<f32>,
    background: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SkyDesc {
    zenith: Option<toml::Value>,
    horizon: Option<toml::Value>,
    ground: Option<toml::Value>,
    sun: Option<toml::Value>,
    sun_elevation: Option<f32>,
    sun_azimuth: Option<f32>,
    sun_diameter: Option<f32>,
}

impl EnvironmentDesc {
    fn build(&self, base: &std::path::Path) -> std::result::Result<crate::env::Environment, String> {
        use crate::env::{EnvSource, Environment, Sky};
        let source = match (&self.file, &self.constant, &self.sky) {
            (Some(_), Some(_), _) | (Some(_), _, Some(_)) | (_, Some(_), Some(_)) => {
                return Err("give one of file, constant or [environment.sky], not several".into());
            }
            (Some(f), None, None) => {
                let p = std::path::Path::new(f);
                EnvSource::File(if p.is_absolute() { p.to_path_buf() } else { base.join(p) })
            }
            (None, Some(c), None) => EnvSource::Constant(vec3(&Some(c.clone()), "constant", RGB)?.unwrap_or(Vec3::ONE)),
            (None, None, sky) => {
                let d = Sky::default();
                let mut s = d;
                if let Some(k) = sky {
                    s.zenith = vec3(&k.zenith, "sky zenith", RGB)?.unwrap_or(d.zenith);
                    s.horizon = vec3(&k.horizon, "sky horizon", RGB)?.unwrap_or(d.horizon);
                    s.ground = vec3(&k.ground, "sky ground", RGB)?.unwrap_or(d.ground);
                    s.sun = vec3(&k.sun, "sky sun", RGB)?.unwrap_or(d.sun);
                    s.sun_elevation_deg = k.sun_elevation.unwrap_or(d.sun_elevation_deg);
                    s.sun_azimuth_deg = k.sun_azimuth.unwrap_or(d.sun_azimuth_deg);
                    s.sun_diameter_deg = k.sun_diameter.unwrap_or(d.sun_diameter_deg);
                }
                EnvSource::Sky(s)
            }
        };
        let e = Environment { source, intensity: self.intensity.unwrap_or(1.0), rotation_deg: self.rotation.unwrap_or(0.0), background: self.background.unwrap_or(true) };
        e.validate()?;
        Ok(e)
    }
}

/// `[[gltf]] path = "file.glb"`: imports the file's meshes and materials; a `[[material]]`
/// with the same name as a glTF material replaces it (method, preset, params, base values).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GltfDesc {
    path: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraDesc {
    yaw: Option<f32>,
    pitch: Option<f32>,
    distance: Option<f32>,
    target: Option<toml::Value>,
    fov_y: Option<f32>,
}

impl CameraDesc {
    fn build(&self) -> std::result::Result<OrbitCamera, String> {
        let d = OrbitCamera::default();
        let c = OrbitCamera {
            yaw_deg: self.yaw.unwrap_or(d.yaw_deg),
            pitch_deg: self.pitch.unwrap_or(d.pitch_deg),
            distance: self.distance.unwrap_or(d.distance),
            target: vec3(&self.target, "target", XYZ)?.unwrap_or(d.target),
            fov_y_deg: self.fov_y.unwrap_or(d.fov_y_deg),
        };
        if !(c.distance.is_finite() && c.distance > 0.0) {
            return Err(format!("distance {} must be a finite number > 0", c.distance));
        }
        if c.pitch_deg.is_nan() || c.pitch_deg.abs() >= 90.0 {
            return Err(format!("pitch {} must be inside (-90, 90) degrees", c.pitch_deg));
        }
        if !(c.fov_y_deg > 1.0 && c.fov_y_deg < 170.0) {
            return Err(format!("fov_y {} must be inside (1, 170) degrees", c.fov_y_deg));
        }
        if !c.yaw_deg.is_finite() || !c.target.is_finite() {
            return Err("yaw and target must be finite".into());
        }
        Ok(c)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialDesc {
    name: String,
    base_color: Option<toml::Value>,
    metallic: Option<f32>,
    roughness: Option<toml::Value>,
    ndf: Option<Ndf>,
    diffuse: Option<Diffuse>,
    f0_dielectric: Option<f32>,
    seed: Option<u32>,
    method: Option<String>,
    preset: Option<String>,
    glinty: Option<bool>,
    #[serde(default)]
    params: BTreeMap<String, toml::Value>,
    /// Hybrid near/far glints (issue 24): the far method, its preset and parameters (set after
    /// matching it to the near one), the band in microfacets per pixel and the band's blend.
    far: Option<String>,
    far_preset: Option<String>,
    #[serde(default)]
    far_params: BTreeMap<String, toml::Value>,
    band: Option<toml::Value>,
    blend: Option<String>,
}

impl MaterialDesc {
    fn build(&self) -> std::result::Result<Material, String> {
        let d = BaseMaterial::default();
        let base = BaseMaterial {
            base_color: vec3(&self.base_color, "base_color", RGB)?.map(|v| v.to_array()).unwrap_or(d.base_color),
            metallic: self.metallic.unwrap_or(d.metallic),
            alpha: match &self.roughness {
                None => d.alpha,
                Some(v) => match number(v) {
                    Some(a) => [a, a],
                    None => numbers::<2>(v, "roughness", "a number (microfacet alpha) or an array of 2 numbers [alpha_x, alpha_y]")?,
                },
            },
            ndf: self.ndf.unwrap_or(d.ndf),
            diffuse: self.diffuse.unwrap_or(d.diffuse),
            f0_dielectric: self.f0_dielectric.unwrap_or(d.f0_dielectric),
            seed: self.seed.unwrap_or(d.seed),
        };
        base.validate()?;
        let method = glints_methods::method(self.method.as_deref().unwrap_or(glints_methods::baseline().id))?;
        let preset = self.preset.clone().unwrap_or_else(|| "default".into());
        let mut params = method.preset(&preset).map_err(|e| e.to_string())?;
        params.apply_toml(&self.params).map_err(|e| e.to_string())?;
        let (method, params) = self.hybrid(method, params, base.alpha)?;
        Ok(Material { name: self.name.clone(), base, method, preset, params, glinty: self.glinty.unwrap_or(true), glints_on: true, textures: None, uv_less: false })
    }

    /// `far`, `far_preset`, `far_params`, `band`, `blend` (docs/scene-format.md): the hybrid of
    /// `method` (near, with its values `nv`) and `far`, the far method matched to the near one
    /// (`glints_methods::hybrid::values`), then `far_params`, the band and the blend. Without
    /// `far` the others are refused by name; `method = "<near>+<far>"` takes the band options
    /// too (its params then name the far ones `far_<name>`).
    fn hybrid(&self, method: &'static MethodInfo, nv: ParamValues, alpha: [f32; 2]) -> std::result::Result<(&'static MethodInfo, ParamValues), String> {
        use glints_methods::hybrid;
        let far_only = [("far_preset", self.far_preset.is_some()), ("far_params", !self.far_params.is_empty())];
        let (h, mut v) = match &self.far {
            None => {
                if let Some((name, _)) = far_only.iter().find(|(_, set)| *set) {
                    return Err(format!("`{name}` needs `far = \"<method>\"` (the far method of a hybrid material)"));
                }
                if !hybrid::is_hybrid(method) {
                    if self.band.is_some() || self.blend.is_some() {
                        let name = if self.band.is_some() { "band" } else { "blend" };
                        return Err(format!("`{name}` needs `far = \"<method>\"` (the far method of a hybrid material)"));
                    }
                    return Ok((method, nv));
                }
                (method, nv)
            }
            Some(far_id) => {
                if hybrid::is_hybrid(method) {
                    return Err(format!("`far` = \"{far_id}\" with method = \"{}\", already a hybrid; give method = the near method alone", method.id));
                }
                let far = glints_methods::method(far_id).map_err(|e| format!("`far`: {e}"))?;
                let h = hybrid::hybrid(method, far).map_err(|e| format!("`far`: {e}"))?;
                let mut v = hybrid::values(h, method, &nv, far, self.far_preset.as_deref(), Some(alpha))?;
                if !self.far_params.is_empty() {
                    let prefixed: BTreeMap<String, toml::Value> = self.far_params.iter().map(|(k, x)| (format!("{}{k}", hybrid::FAR_PREFIX), x.clone())).collect();
                    v.apply_toml(&prefixed).map_err(|e| format!("`far_params`: {e}"))?;
                }
                (h, v)
            }
        };
        if let Some(b) = &self.band {
            let [a, e] = numbers::<2>(b, "band", "an array of 2 numbers [start, end] in microfacets per pixel")?;
            hybrid::set_band(&mut v, f64::from(a), f64::from(e))?;
        }
        if let Some(bl) = &self.blend {
            let i = ["mix", "dither"].iter().position(|x| x == bl).ok_or_else(|| format!("`blend` = \"{bl}\": give \"mix\" (both methods in the band, weighted) or \"dither\" (one per pixel)"))?;
            v.set("band_blend", i as f64).map_err(|e| e.to_string())?;
        }
        let (a, e) = (v.get("band_start").unwrap_or(0.0), v.get("band_end").unwrap_or(0.0));
        hybrid::check_band(a, e)?;
        Ok((h, v))
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectDesc {
    mesh: MeshKind,
    material: Option<String>,
    position: Option<toml::Value>,
    /// Euler angles in degrees, applied X then Y then Z.
    rotation: Option<toml::Value>,
    /// A number (uniform) or [x, y, z].
    scale: Option<toml::Value>,
}

impl ObjectDesc {
    fn build(&self, material: usize) -> std::result::Result<Object, String> {
        let p = vec3(&self.position, "position", XYZ)?.unwrap_or(Vec3::ZERO);
        let r = vec3(&self.rotation, "rotation", "[x, y, z] in degrees")?.unwrap_or(Vec3::ZERO);
        let s = match &self.scale {
            None => Vec3::ONE,
            Some(v) => match number(v) {
                Some(s) => Vec3::splat(s),
                None => Vec3::from(numbers::<3>(v, "scale", "a number (uniform) or an array of 3 numbers [x, y, z]")?),
            },
        };
        if !p.is_finite() || !r.is_finite() {
            return Err("position and rotation must be finite".into());
        }
        if !s.is_finite() || s.min_element() <= 0.0 {
            return Err(format!("scale {s} must be finite and > 0 on every axis"));
        }
        let q = Quat::from_euler(glam::EulerRot::ZYX, r.z.to_radians(), r.y.to_radians(), r.x.to_radians());
        Ok(Object { mesh: self.mesh, transform: Mat4::from_scale_rotation_translation(s, q, p), material })
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase")]
enum LightType {
    Point,
    Spot,
    Directional,
    Rect,
    Disk,
    Sphere,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightDesc {
    #[serde(rename = "type")]
    kind: LightType,
    position: Option<toml::Value>,
    direction: Option<toml::Value>,
    color: Option<toml::Value>,
    intensity: Option<f32>,
    power: Option<f32>,
    range: Option<f32>,
    inner_angle: Option<f32>,
    outer_angle: Option<f32>,
    width: Option<f32>,
    height: Option<f32>,
    radius: Option<f32>,
    up: Option<toml::Value>,
}

/// Smallest and largest size (width, height, radius) of an area light, metres: below 1 µm the
/// radiance P / (π A) of a watt-scale light nears f32's range; beyond 10 km is not a scene.
const AREA_SIZE_MIN: f32 = 1e-6;
const AREA_SIZE_MAX: f32 = 1e4;

impl LightDesc {
    fn build(&self) -> std::result::Result<Light, String> {
        // Keys another light type would use are errors, not silently ignored.
        let set: [(&str, bool); 10] = [
            ("position", self.position.is_some()),
            ("direction", self.direction.is_some()),
            ("intensity", self.intensity.is_some()),
            ("power", self.power.is_some()),
            ("range", self.range.is_some()),
            ("inner_angle", self.inner_angle.is_some() || self.outer_angle.is_some()),
            ("width", self.width.is_some()),
            ("height", self.height.is_some()),
            ("radius", self.radius.is_some()),
            ("up", self.up.is_some()),
        ];
        let (name, allowed): (&str, &[&str]) = match self.kind {
            LightType::Point => ("point", &["position", "intensity", "range"]),
            LightType::Spot => ("spot", &["position", "direction", "intensity", "range", "inner_angle"]),
            LightType::Directional => ("directional", &["direction", "intensity"]),
            LightType::Rect => ("rect", &["position", "direction", "power", "range", "width", "height", "up"]),
            LightType::Disk => ("disk", &["position", "direction", "power", "range", "radius"]),
            LightType::Sphere => ("sphere", &["position", "power", "range", "radius"]),
        };
        if let Some((key, _)) = set.iter().find(|(k, on)| *on && !allowed.contains(k)) {
            let key = if *key == "inner_angle" { if self.inner_angle.is_some() { "inner_angle" } else { "outer_angle" } } else { key };
            return Err(format!(
                "`{key}` does not apply to a {name} light; remove it (point: position, intensity, range; spot: position, direction, intensity, range, angles; directional: direction, intensity; rect: position, direction, width, height, up, power, range; disk: position, direction, radius, power, range; sphere: position, radius, power, range)"
            ));
        }
        let color = vec3(&self.color, "color", RGB)?.unwrap_or(Vec3::ONE);
        if !color.is_finite() || color.min_element() < 0.0 {
            return Err("color must be three finite non-negative numbers".into());
        }
        let area = matches!(self.kind, LightType::Rect | LightType::Disk | LightType::Sphere);
        let intensity = if area {
            let p = self.power.ok_or_else(|| format!("a {name} light needs `power` (W, the light's total emitted power)"))?;
            if !p.is_finite() || p < 0.0 {
                return Err(format!("power {p} must be a finite number >= 0 (W)"));
            }
            p
        } else {
            let i = self.intensity.ok_or_else(|| format!("a {name} light needs `intensity` ({})", if name == "directional" { "W/m^2" } else { "W/sr" }))?;
            if !i.is_finite() || i < 0.0 {
                return Err(format!("intensity {i} must be a finite number >= 0"));
            }
            i
        };
        let need = |v: &Option<toml::Value>, what: &str| vec3(v, what, XYZ)?.ok_or_else(|| format!("needs `{what}`"));
        let dir = |v: &Option<toml::Value>| -> std::result::Result<Vec3, String> {
            let d = need(v, "direction")?;
            if !d.is_finite() || d.length() < 1e-6 {
                return Err("direction must be a finite non-zero vector".into());
            }
            Ok(d.normalize())
        };
        let size = |v: Option<f32>, key: &str| -> std::result::Result<f32, String> {
            let x = v.ok_or_else(|| format!("a {name} light needs `{key}` (metres)"))?;
            if !(x.is_finite() && (AREA_SIZE_MIN..=AREA_SIZE_MAX).contains(&x)) {
                return Err(format!("{key} {x} must be a finite number in [{AREA_SIZE_MIN:e}, {AREA_SIZE_MAX:e}] metres"));
            }
            Ok(x)
        };
        let range = self.range.unwrap_or(200.0);
        if !(range.is_finite() && range > 0.0) {
            return Err(format!("range {range} must be a finite number > 0 (metres)"));
        }
        let kind = match self.kind {
            LightType::Point => LightKind::Point { position: need(&self.position, "position")?, range },
            LightType::Directional => LightKind::Directional { direction: dir(&self.direction)? },
            LightType::Spot => {
                let inner_deg = self.inner_angle.unwrap_or(20.0);
                let outer_deg = self.outer_angle.unwrap_or(30.0);
                if !(0.0..90.0).contains(&outer_deg) || !(0.0..=outer_deg).contains(&inner_deg) {
                    return Err(format!("spot angles inner {inner_deg} / outer {outer_deg}: need 0 <= inner <= outer < 90 degrees"));
                }
                LightKind::Spot { position: need(&self.position, "position")?, direction: dir(&self.direction)?, range, inner_deg, outer_deg }
            }
            LightType::Rect => {
                let direction = dir(&self.direction)?;
                let up = rect_up(direction, vec3(&self.up, "up", XYZ)?)?;
                LightKind::Rect { position: need(&self.position, "position")?, direction, up, width: size(self.width, "width")?, height: size(self.height, "height")?, range }
            }
            LightType::Disk => LightKind::Disk { position: need(&self.position, "position")?, direction: dir(&self.direction)?, radius: size(self.radius, "radius")?, range },
            LightType::Sphere => LightKind::Sphere { position: need(&self.position, "position")?, radius: size(self.radius, "radius")?, range },
        };
        if let LightKind::Point { position, .. } | LightKind::Spot { position, .. } | LightKind::Rect { position, .. } | LightKind::Disk { position, .. } | LightKind::Sphere { position, .. } = kind
            && !position.is_finite()
        {
            return Err("position must be finite".into());
        }
        let light = Light { kind, color, intensity };
        let l = light.area_radiance() * color.max_element();
        if !l.is_finite() || l > 1e30 {
            return Err(format!("power {intensity} W over {:e} m^2 gives a radiance of {l:e} W/m^2/sr, beyond what the renderer can hold; use a larger light or less power", light.kind.area()));
        }
        Ok(light)
    }
}

/// A rect light's height direction: `up` (default world +y, or -z for a light facing straight
/// up or down) made perpendicular to the light's `direction`, unit.
fn rect_up(direction: Vec3, up: Option<Vec3>) -> std::result::Result<Vec3, String> {
    let given = up.is_some();
    let u = up.unwrap_or(if direction.y.abs() > 0.99 { Vec3::NEG_Z } else { Vec3::Y });
    if !u.is_finite() || u.length() < 1e-6 {
        return Err("up must be a finite non-zero vector".into());
    }
    let u = u.normalize();
    let p = u - direction * direction.dot(u);
    if p.length() < 1e-3 {
        return Err(format!("up {u} is parallel to direction {direction}{}; give an `up` across the light", if given { "" } else { " (default up)" }));
    }
    Ok(p.normalize())
}

/// A TOML error as one bounded line: where, what, and the start of the line (the `toml` crate's
/// own text quotes the whole line, which may be a million-element array).
fn toml_error(e: &toml::de::Error, text: &str) -> String {
    let short = |s: &str, n: usize| if s.chars().count() > n { format!("{}...", s.chars().take(n).collect::<String>()) } else { s.to_string() };
    let msg = short(e.message().trim(), 300);
    let Some(span) = e.span().filter(|s| s.start <= text.len() && text.is_char_boundary(s.start)) else { return msg };
    let before = &text[..span.start];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[span.start..].find('\n').map_or(text.len(), |i| span.start + i);
    let (line, col) = (before.matches('\n').count() + 1, before[line_start..].chars().count() + 1);
    format!("line {line}, column {col}: {msg}; the line reads `{}`", short(text[line_start..line_end].trim_end(), 80))
}

// ---- arrays of numbers, checked whole ----
// serde's fixed-size arrays read the first N elements and ignore the rest (`[0, 1, 0, 7]` was
// a position), so array-valued keys are read as TOML values and checked here: exactly N
// elements, every one a number. Messages name the key and the expected shape; the caller adds
// the object / material / light.

const XYZ: &str = "[x, y, z]";
const RGB: &str = "[r, g, b] (linear RGB)";

/// A TOML integer or float as f32 (out-of-range values become infinite and are refused by the
/// finiteness checks of each key).
fn number(v: &toml::Value) -> Option<f32> {
    match v {
        toml::Value::Float(f) => Some(*f as f32),
        toml::Value::Integer(i) => Some(*i as f32),
        _ => None,
    }
}

/// What a TOML value is, for messages (never the value itself: it may be a million elements).
fn kind_of(v: &toml::Value) -> String {
    match v {
        toml::Value::Array(a) => format!("an array of {} element{}", a.len(), if a.len() == 1 { "" } else { "s" }),
        toml::Value::Table(_) => "a table".into(),
        toml::Value::Integer(_) => "an integer".into(),
        other => format!("a {}", other.type_str()),
    }
}

/// Exactly `N` numbers; `shape` says what the key expects, e.g. "an array of 3 numbers [x, y, z]".
fn numbers<const N: usize>(v: &toml::Value, key: &str, shape: &str) -> std::result::Result<[f32; N], String> {
    let bad = |found: String| format!("`{key}` must be {shape}; found {found}");
    let toml::Value::Array(a) = v else { return Err(bad(kind_of(v))) };
    if a.len() != N {
        return Err(bad(kind_of(v)));
    }
    let mut out = [0.0; N];
    for (i, (o, x)) in out.iter_mut().zip(a).enumerate() {
        *o = number(x).ok_or_else(|| bad(format!("{} as element {}", kind_of(x), i + 1)))?;
    }
    Ok(out)
}

/// An optional `[a, b, c]` key: `what` names the components, e.g. "[x, y, z]".
fn vec3(v: &Option<toml::Value>, key: &str, what: &str) -> std::result::Result<Option<Vec3>, String> {
    v.as_ref().map(|v| numbers::<3>(v, key, &format!("an array of 3 numbers {what}")).map(Vec3::from)).transpose()
}

#[cfg(test)]
#[path = "scene_fuzz.rs"]
mod fuzz;
