//! The registry: every method, selected by its id.

use crate::params::{ParamDesc, ParamError, ParamStruct, ParamValues};
use std::collections::BTreeMap;
use std::path::Path;

/// A named set of parameter values shipped with a method.
#[derive(Clone, Copy, Debug)]
pub struct PresetDef {
    pub name: &'static str,
    /// Where the values come from (thesis appendix D, the authors' demo, ...).
    pub about: &'static str,
    /// TOML, in the preset file format (see [`parse_preset`]). Empty for `default`.
    pub toml: &'static str,
}

/// Texel format of a method's precomputed texture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LutFormat {
    /// 4 x f32 per texel; WGSL `texture_2d<f32>` / `texture_2d_array<f32>` / `texture_3d<f32>`, read with textureLoad.
    Rgba32Float,
    /// 1 x f32 per texel; WGSL `texture_*<f32>`, read with textureLoad.
    R32Float,
    /// 4 x u32 per texel (e.g. 8 packed half floats, `unpack2x16float`); WGSL `texture_*<u32>`.
    Rgba32Uint,
}

impl LutFormat {
    pub fn bytes_per_texel(self) -> usize {
        match self {
            Self::Rgba32Float | Self::Rgba32Uint => 16,
            Self::R32Float => 4,
        }
    }
}

/// Shape of a method's precomputed texture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LutShape {
    /// `texture_2d`.
    D2,
    /// `texture_2d_array` (layers <= 256, wgpu's default limit).
    D2Array,
    /// `texture_3d`.
    D3,
}

/// Precomputed data, generated (never downloaded): texels in row-major order, layer after layer.
#[derive(Clone, Debug, PartialEq)]
pub struct LutData {
    pub width: u32,
    pub height: u32,
    /// Array layers (D2Array) or depth (D3); 1 for D2.
    pub layers: u32,
    pub format: LutFormat,
    pub shape: LutShape,
    pub bytes: Vec<u8>,
}

/// A texture a method reads, bound at group 1, binding `2 + index in MethodInfo::resources`.
/// The method's WGSL declares it, e.g. `@group(1) @binding(2) var chermain2020_dict: texture_2d_array<f32>;`,
/// and reads it with `textureLoad` only (no samplers: they complicate export to other engines).
#[derive(Clone, Copy, Debug)]
pub struct ResourceDesc {
    pub name: &'static str,
    pub format: LutFormat,
    pub shape: LutShape,
    /// Builds the data deterministically from a seed (`glints lut <id> --seed N` writes the same).
    pub generate: fn(seed: u64) -> LutData,
    /// Seed used when the renderer builds the data itself.
    pub default_seed: u64,
}

/// The smooth lobe of a method: what it shows with glints off and, for a physically based method,
/// what the average of its glints over many footprints converges to. Cook–Torrance
/// (`microfacet_specular_cos` of common/microfacet.wgsl; CPU twin `reference::specular_cos`)
/// with the material's alpha.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SmoothLobe {
    /// The material's NDF (GGX or Beckmann, `Material.ndf`).
    MaterialNdf,
    /// Beckmann, whatever `Material.ndf` says (the method is built on Beckmann statistics).
    Beckmann,
}

impl SmoothLobe {
    /// The NDF selector (`Material.ndf`: 0 GGX, 1 Beckmann) the lobe uses for a material of `ndf`.
    pub fn ndf(self, material_ndf: u32) -> u32 {
        match self {
            Self::MaterialNdf => material_ndf,
            Self::Beckmann => 1,
        }
    }
}

/// The contract suite's convergence check of a physically based method: the mean over
/// `samples` random footprints (minor semi-axis log-uniform in `minor_uv`, UV per pixel, ratio
/// log-uniform in [1, 4], any orientation and position) is within `tolerance` (relative) of
/// its smooth lobe, at a specular and an off-specular direction pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Convergence {
    /// SPEC §5 asks 2 % of the physically based methods.
    pub tolerance: f64,
    /// Parameters set for the check (the others keep their defaults).
    pub params: &'static [(&'static str, f64)],
    pub minor_uv: (f32, f32),
    pub samples: u32,
    /// Why this regime (density, footprints) is the one the tolerance is about.
    pub why: &'static str,
}

/// What a method is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MethodKind {
    /// A microfacet model (or the plain material itself): its footprint average converges to its
    /// smooth lobe within the stated tolerance.
    PhysicallyBased(Convergence),
    /// A sparkle effect over its smooth lobe, not a microfacet model: the sparkles follow `over`
    /// (a description) and add energy by design; no convergence is claimed.
    Sparkle { over: &'static str },
}

/// How a method randomizes its density per cell (what the quality reference must match).
#[derive(Clone, Copy, Debug)]
pub enum Randomization {
    None,
    /// Natural-log std in the named parameter (unit "ln"): mean over median exp(s²/2), or
    /// `mean(mu, s)` (the mean density for log median `mu`) where the method clamps the
    /// log density and so has its own mean.
    LogNormal { param: &'static str, mean: Option<fn(mu: f64, s: f64) -> f64> },
    /// Std in dictionary levels (factor 4 in density per level), rounded to whole levels, the
    /// normal deviate clamped to ±`z_max` (chermain2020: `ld = floor(l_mean + s z + 0.5)`,
    /// `CH20_Z_MAX`; a test checks the WGSL constant equals `z_max`).
    Log4Levels { param: &'static str, z_max: f64 },
}

/// The flake lobe the quality reference gives each flake (std on the projected disk).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FlakeLobe {
    /// A constant std.
    Const(f64),
    /// The named parameter times a factor.
    Param(&'static str, f64),
}

/// How a method shades one kind of light.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightSupport {
    /// `<id>_eval` once per light at the light's direction (a delta light: the renderer's
    /// point, spot and directional lights).
    PerLightEval,
    /// The renderer shades the light with the method's smooth lobe only (no glints): the
    /// environment by the split sum (glints-render `env_light.wgsl`, `env_shade`).
    SmoothLobeOnly,
    /// Area lights (`common/area.wgsl`) by the method's own entry point
    /// `<id>_eval_area(p, px, m, light, wo)`; the text says in one line what it does.
    AreaEntryPoint(&'static str),
    /// Area lights by the generated adapter's generic fallback (`shaders::adapter`): glints off,
    /// the smooth lobe integrated over the emitter; glints on, `<id>_eval` at the emitter's most
    /// representative direction (Karis 2013), scaled by the smooth lobe's integral over its value
    /// there (so the footprint average keeps the smooth lobe's energy and a tiny light gives the
    /// point-light result). Its glints are those of one point light: they do not spread with the
    /// light's size. `bias` states the measured bias of that approximation (or that it is not
    /// measured yet).
    RepresentativePoint { bias: &'static str },
    /// The environment by the split sum (as [`LightSupport::SmoothLobeOnly`]) with the method's
    /// own glints over it (issue 21, Kneiphof & Klein 2025): the renderer passes the
    /// NDF-filtered region probabilities and the regions' radiance levels
    /// (`common/env_regions.wgsl`, `EnvRegions`) to `<id>_eval_env(p, px, m, env, wo)`, which
    /// returns the factor (expectation 1 over the footprint) that scales the smooth split-sum
    /// specular; the text says in one line what it does.
    EnvEntryPoint(&'static str),
    /// Not supported: the renderer has no such light yet, or the method cannot shade it.
    Unsupported,
}

/// Light types and how the method handles each.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Lights {
    pub point: LightSupport,
    pub spot: LightSupport,
    pub directional: LightSupport,
    pub area: LightSupport,
    pub environment: LightSupport,
}

impl Lights {
    /// Point, spot and directional lights by one eval each, area lights by the adapter's
    /// representative-point fallback ([`LightSupport::RepresentativePoint`]), the environment by
    /// the smooth lobe (split sum, no glints). A method with its own area entry point sets
    /// `Lights { area: LightSupport::AreaEntryPoint(".."), ..Lights::DELTA }`.
    pub const DELTA: Lights = Lights {
        point: LightSupport::PerLightEval,
        spot: LightSupport::PerLightEval,
        directional: LightSupport::PerLightEval,
        area: LightSupport::RepresentativePoint { bias: "not measured yet" },
        environment: LightSupport::SmoothLobeOnly,
    };

    /// Whether the method has its own `<id>_eval_area` (the adapter then calls it).
    pub fn has_area_entry_point(&self) -> bool {
        matches!(self.area, LightSupport::AreaEntryPoint(_))
    }

    /// Whether the method has its own `<id>_eval_env` (the adapter then calls it; else the
    /// adapter's `method_eval_env` is 1: the smooth split sum unchanged).
    pub fn has_env_entry_point(&self) -> bool {
        matches!(self.environment, LightSupport::EnvEntryPoint(_))
    }

    /// Whether the renderer shades the environment for the method at all (smooth lobe, with
    /// or without the method's glints over it).
    pub fn shades_environment(&self) -> bool {
        matches!(self.environment, LightSupport::SmoothLobeOnly | LightSupport::EnvEntryPoint(_))
    }

    /// (name as in scene files, support), every light type.
    pub fn all(&self) -> [(&'static str, LightSupport); 5] {
        [("point", self.point), ("spot", self.spot), ("directional", self.directional), ("area", self.area), ("environment", self.environment)]
    }
}

impl Lights {
    /// One line: "point, spot, directional: one eval per light; environment: smooth lobe only (split sum, no glints); area: unsupported".
    pub fn describe(&self) -> String {
        let names = |want: LightSupport| self.all().iter().filter(|(_, s)| *s == want).map(|(n, _)| *n).collect::<Vec<_>>().join(", ");
        let mut parts = Vec::new();
        let per = names(LightSupport::PerLightEval);
        if !per.is_empty() {
            parts.push(format!("{per}: one eval per light"));
        }
        match self.area {
            LightSupport::AreaEntryPoint(what) => parts.push(format!("area: own entry point (eval_area: {what})")),
            LightSupport::RepresentativePoint { bias } => parts.push(format!("area: smooth lobe integrated over the emitter, glints at its most representative point (Karis 2013; bias: {bias})")),
            _ => {}
        }
        match self.environment {
            LightSupport::SmoothLobeOnly => parts.push("environment: smooth lobe only (split sum, no glints)".to_string()),
            LightSupport::EnvEntryPoint(what) => parts.push(format!("environment: split sum with glints (eval_env: {what})")),
            _ => {}
        }
        let un = names(LightSupport::Unsupported);
        if !un.is_empty() {
            parts.push(format!("{un}: unsupported"));
        }
        parts.join("; ")
    }
}

impl Contract {
    /// One line on what the method is, for `glints methods` and the export banners.
    pub fn describe_kind(&self) -> String {
        let lobe = match self.smooth {
            SmoothLobe::MaterialNdf => "the material's NDF",
            SmoothLobe::Beckmann => "Beckmann",
        };
        match self.kind {
            MethodKind::PhysicallyBased(c) => format!("physically based: converges to Cook-Torrance with {lobe} and the material's alpha (within {} %)", 100.0 * c.tolerance),
            MethodKind::Sparkle { over } => format!("a sparkle effect over {over}; glints off is Cook-Torrance with {lobe}"),
        }
    }
}

/// SPEC §4 speed goals: the deferred lighting pass over `none`'s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedGoals {
    /// Scenario 1 (plane), at most this many times `none`'s lighting pass.
    pub scenario1: Option<f64>,
    /// Scenario 3 (night scene), at most this many times `none`'s.
    pub scenario3: Option<f64>,
}

/// A variant of a method the bench measures besides its default: `<id>@<preset>`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BenchVariant {
    /// A built-in preset of the method.
    pub preset: &'static str,
    /// What it changes (the report's text).
    pub about: &'static str,
    /// The thesis table that compares it with the default, if any (e.g. "4.5").
    pub thesis_table: Option<&'static str>,
}

/// What a method promises and how the tools treat it: read by the contract suite
/// (glints-render/tests/gpu/contract.rs), the quality reference, the bench and its report, the
/// viewer and the export. Set in the method's `mod.rs`; nothing outside the method's folder is
/// keyed by its id.
#[derive(Clone, Copy, Debug)]
pub struct Contract {
    pub kind: MethodKind,
    pub smooth: SmoothLobe,
    pub lights: Lights,
    /// The contract suite's render check: in the plane's and sphere's highlight the method
    /// sparkles (far more high-frequency detail than its smooth lobe). False: a physically
    /// based method then shows exactly its smooth lobe; a sparkle effect sparkles elsewhere.
    pub sparkles_in_highlight: bool,
    /// ... and (almost) none where its smooth lobe is below 1 % of its peak: the glints follow
    /// the lobe (sparkle pixels on at most 1 % of those pixels; a lobe's tail holds a few).
    pub no_sparkles_outside_lobe: bool,
    /// The quality reference: density randomization and flake lobe (docs/quality-method.md).
    pub randomization: Randomization,
    pub flake_lobe: FlakeLobe,
    /// Why the reference matches it this way (recorded in `glints quality`'s JSON).
    pub reference_note: &'static str,
    /// SPEC §5 energy goal (footprint average within 2 % of the smooth BRDF) applies.
    pub energy_goal: bool,
    pub speed: SpeedGoals,
    /// The thesis's column for this method in its tables 4.1–4.4 (e.g. "Chermain"), if any.
    pub thesis_column: Option<&'static str>,
    pub bench_variants: &'static [BenchVariant],
    /// The viewer's default glint method (exactly one method says so; a test checks).
    pub viewer_default: bool,
}

/// Everything the renderer and the tools need to know about one method.
#[derive(Clone, Copy, Debug)]
pub struct MethodInfo {
    /// `<firstauthor><year>`: folder, WGSL prefix, preset names and `--method` value.
    pub id: &'static str,
    pub title: &'static str,
    pub citation: &'static str,
    /// The method's WGSL module (functions `<id>_prepare` and `<id>_eval`).
    pub wgsl: &'static str,
    /// WGSL names of the parameter and per-pixel structs.
    pub params_struct: &'static str,
    pub pixel_struct: &'static str,
    pub table: &'static [ParamDesc],
    /// Size in bytes of the GPU parameter struct.
    pub params_size: usize,
    /// Presets besides `default` (which is the table's defaults).
    pub presets: &'static [PresetDef],
    pub resources: &'static [ResourceDesc],
    /// What it promises and how the tools treat it.
    pub contract: Contract,
    /// Whether its glints are placed by the surface's UVs (TEXCOORD_0). On a glTF mesh without
    /// UVs (all 0) such a method falls back: to its UV-free mode where its table has a `uv_free`
    /// parameter, else to glints off (`Material::uv_less` in glints-render).
    pub uses_uv: bool,
}

impl MethodInfo {
    /// Adds the method's precomputed textures (bound at group 1, binding 2 and up).
    pub const fn with_resources(mut self, resources: &'static [ResourceDesc]) -> Self {
        self.resources = resources;
        self
    }

    pub const fn new<P: ParamStruct>(
        id: &'static str,
        title: &'static str,
        citation: &'static str,
        wgsl: &'static str,
        pixel_struct: &'static str,
        presets: &'static [PresetDef],
        contract: Contract,
    ) -> Self {
        Self {
            id,
            title,
            citation,
            wgsl,
            params_struct: P::WGSL_NAME,
            pixel_struct,
            table: P::TABLE,
            params_size: std::mem::size_of::<P>(),
            presets,
            resources: &[],
            contract,
            uses_uv: false,
        }
    }

    /// Marks the method as placing its glints by UV (see [`MethodInfo::uses_uv`]).
    pub const fn with_uv(mut self) -> Self {
        self.uses_uv = true;
        self
    }

    pub fn defaults(&self) -> ParamValues {
        ParamValues::defaults(self.table, self.params_size)
    }

    pub fn preset_names(&self) -> Vec<&'static str> {
        std::iter::once("default").chain(self.presets.iter().map(|p| p.name)).collect()
    }

    /// Values of a named preset or of a preset file (`*.toml`).
    pub fn preset(&self, name_or_file: &str) -> Result<ParamValues, PresetError> {
        if name_or_file.ends_with(".toml") {
            let path = Path::new(name_or_file);
            let text = read_preset_file(path)?;
            return self.preset_from_toml(&text, &format!("preset file {}", path.display()));
        }
        if name_or_file == "default" {
            return Ok(self.defaults());
        }
        let p = self.presets.iter().find(|p| p.name == name_or_file).ok_or_else(|| PresetError {
            what: format!("preset `{name_or_file}`"),
            why: format!(
                "method `{}` has no such preset; use one of: {} (or a path to a .toml preset file)",
                self.id,
                self.preset_names().join(", ")
            ),
        })?;
        self.preset_from_toml(p.toml, &format!("built-in preset `{}` of `{}`", p.name, self.id))
    }

    /// Parses the preset file format: `method = "<id>"` (optional) and a `[params]` table;
    /// parameters not named keep their defaults.
    pub fn preset_from_toml(&self, text: &str, what: &str) -> Result<ParamValues, PresetError> {
        let err = |why: String| PresetError { what: what.to_string(), why };
        let file: PresetFile = toml::from_str(text).map_err(|e| err(format!("is not a valid preset file: {}", e.message())))?;
        if let Some(m) = &file.method
            && m != self.id
        {
            return Err(err(format!("is for method `{m}`, not `{}`; pick a preset of `{}`", self.id, self.id)));
        }
        let mut v = self.defaults();
        v.apply_toml(&file.params).map_err(|e: ParamError| err(e.to_string()))?;
        Ok(v)
    }

    /// Every preset (`default` and the built-in ones) parses, has a value per parameter, each
    /// in its range (`ParamDesc::check`), and round-trips through the preset file format. The
    /// error names the preset and the parameter.
    pub fn check_presets(&self) -> Result<(), String> {
        for name in self.preset_names() {
            let v = self.preset(name).map_err(|e| e.to_string())?;
            if v.values.len() != self.table.len() {
                return Err(format!("preset `{name}`: {} values for {} parameters", v.values.len(), self.table.len()));
            }
            for (d, &x) in self.table.iter().zip(&v.values) {
                d.check(x).map_err(|e| format!("preset `{name}`: {e}"))?;
            }
            let back = self.preset_from_toml(&self.preset_to_toml(&v), "round trip").map_err(|e| format!("preset `{name}` does not round-trip: {e}"))?;
            if back.values != v.values {
                return Err(format!("preset `{name}` does not round-trip: {:?} became {:?}", v.values, back.values));
            }
        }
        Ok(())
    }

    /// The contract data agrees with the parameter table and presets: every parameter it names
    /// exists (and its values are in range), the energy goal only on a physically based method, a
    /// the bench variants are presets. The error says which field is wrong.
    pub fn check_contract_data(&self) -> Result<(), String> {
        let c = &self.contract;
        let param = |field: &str, name: &str| -> Result<&ParamDesc, String> {
            self.table.iter().find(|d| d.name == name).ok_or_else(|| format!("contract.{field} names parameter `{name}`, which `{}` does not have (its parameters: {})", self.id, self.defaults().names()))
        };
        if let MethodKind::PhysicallyBased(cv) = c.kind {
            if !(cv.tolerance > 0.0 && cv.tolerance <= 0.1) {
                return Err(format!("contract.kind: convergence tolerance {} is not in (0, 0.1]", cv.tolerance));
            }
            if !(cv.minor_uv.0 > 0.0 && cv.minor_uv.0 < cv.minor_uv.1 && cv.minor_uv.1.is_finite()) || cv.samples < 16 {
                return Err(format!("contract.kind: convergence footprints {:?} (need 0 < min < max) or samples {} (need >= 16)", cv.minor_uv, cv.samples));
            }
            for (name, v) in cv.params {
                param("kind (convergence params)", name)?.check(*v).map_err(|e| format!("contract.kind (convergence params): {e}"))?;
            }
        }
        match c.randomization {
            Randomization::None => {}
            Randomization::LogNormal { param: p, .. } | Randomization::Log4Levels { param: p, .. } => {
                param("randomization", p)?;
            }
        }
        if let FlakeLobe::Param(p, _) = c.flake_lobe {
            param("flake_lobe", p)?;
        }
        for b in c.bench_variants {
            if !self.presets.iter().any(|p| p.name == b.preset) {
                return Err(format!("contract.bench_variants names preset `{}`, which `{}` does not have (presets: {})", b.preset, self.id, self.preset_names().join(", ")));
            }
        }
        if c.energy_goal && !matches!(c.kind, MethodKind::PhysicallyBased(_)) {
            return Err("contract.energy_goal is set on a sparkle effect: SPEC §5's energy goal is for physically based methods".into());
        }
        Ok(())
    }

    /// Writes values in the preset file format (the viewer's "save preset").
    pub fn preset_to_toml(&self, v: &ParamValues) -> String {
        let mut s = format!("method = \"{}\"\n\n[params]\n", self.id);
        for (d, &x) in v.table.iter().zip(&v.values) {
            let val = match d.kind {
                crate::params::ParamKind::Choice(c) => format!("\"{}\"", c[x as usize]),
                crate::params::ParamKind::Bool => (x != 0.0).to_string(),
                crate::params::ParamKind::Int => format!("{}", x as i64),
                crate::params::ParamKind::Float => format!("{x:?}"),
            };
            s += &format!("{} = {}  # {}\n", d.name, val, d.unit);
        }
        s
    }
}

/// A text file's bytes as UTF-8, or a message saying where the encoding breaks (a file that
/// exists but is not UTF-8 is an encoding problem, not a path problem).
pub fn utf8_text(bytes: Vec<u8>) -> Result<String, String> {
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        format!("is not UTF-8 text (invalid byte 0x{:02x} at byte offset {at}); save it as UTF-8 (TOML files are UTF-8)", e.as_bytes()[at])
    })
}

fn read_preset_file(path: &Path) -> Result<String, PresetError> {
    let what = || format!("preset file {}", path.display());
    let bytes = std::fs::read(path).map_err(|e| PresetError { what: what(), why: format!("cannot be read ({e}); check the path") })?;
    utf8_text(bytes).map_err(|why| PresetError { what: what(), why })
}

/// The method a preset file names with `method = "<id>"` (None where it names none): what
/// `--preset file.toml` without `--method` uses.
pub fn preset_file_method(path: &str) -> Result<Option<&'static MethodInfo>, PresetError> {
    let p = Path::new(path);
    let what = format!("preset file {}", p.display());
    let text = read_preset_file(p)?;
    let file: PresetFile = toml::from_str(&text).map_err(|e| PresetError { what: what.clone(), why: format!("is not a valid preset file: {}", e.message()) })?;
    file.method.map(|id| method(&id).map_err(|e| PresetError { what, why: format!("names {e}") })).transpose()
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct PresetFile {
    method: Option<String>,
    #[serde(default)]
    params: BTreeMap<String, toml::Value>,
}

/// A preset that cannot be used: which one and why.
#[derive(Debug, Clone)]
pub struct PresetError {
    pub what: String,
    pub why: String,
}
impl std::fmt::Display for PresetError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {}", self.what, self.why)
    }
}
impl std::error::Error for PresetError {}

/// Every registered method, `none` first.
pub fn methods() -> &'static [MethodInfo] {
    &crate::METHODS
}

/// The plain material (`none`), first in the registry: the baseline every method is measured
/// against and the default of scenes that name no method.
pub fn baseline() -> &'static MethodInfo {
    &methods()[0]
}

/// Looks a method up by id; the error lists the known ids. A hybrid id `<near>+<far>` gives
/// the hybrid of two registered methods ([`crate::hybrid`]), made on first use.
pub fn method(id: &str) -> Result<&'static MethodInfo, String> {
    if crate::hybrid::split_id(id).is_some() {
        return crate::hybrid::by_id(id);
    }
    registered(id)
}

/// A registered method by id (not a hybrid); the error lists the known ids.
pub fn registered(id: &str) -> Result<&'static MethodInfo, String> {
    methods().iter().find(|m| m.id == id).ok_or_else(|| {
        format!(
            "unknown method `{id}`; known methods: {} (run `glints methods` for details)",
            methods().iter().map(|m| m.id).collect::<Vec<_>>().join(", ")
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uses_uv_matches_whether_the_wgsl_reads_the_surface_uv() {
        // The UV-less fallback of glTF meshes (glints-render scene.rs) trusts this flag.
        for m in methods() {
            let reads = ["s.uv", "s.duv_dx", "s.duv_dy"].iter().any(|f| m.wgsl.contains(f));
            assert_eq!(m.uses_uv, reads, "{}: uses_uv is {} but its WGSL {} the surface UV", m.id, m.uses_uv, if reads { "reads" } else { "never reads" });
        }
    }

    #[test]
    fn area_entry_point_is_declared_exactly_when_the_wgsl_defines_it() {
        // The adapter calls `<id>_eval_area` only when the contract says so.
        for m in methods() {
            let defines = m.wgsl.contains(&format!("fn {}_eval_area(", m.id));
            assert_eq!(m.contract.lights.has_area_entry_point(), defines, "{}: contract.lights.area is {:?} but its WGSL {} `{}_eval_area`", m.id, m.contract.lights.area, if defines { "defines" } else { "does not define" }, m.id);
        }
        let l = Lights { area: LightSupport::AreaEntryPoint("x"), ..Lights::DELTA };
        assert!(l.describe().contains("area: own entry point (eval_area: x)"), "{}", l.describe());
        assert!(Lights::DELTA.describe().contains("area: smooth lobe integrated"), "{}", Lights::DELTA.describe());
    }

    #[test]
    fn env_entry_point_is_declared_exactly_when_the_wgsl_defines_it() {
        // The adapter calls `<id>_eval_env` only when the contract says so (issue 21).
        for m in methods() {
            let defines = m.wgsl.contains(&format!("fn {}_eval_env(", m.id));
            assert_eq!(m.contract.lights.has_env_entry_point(), defines, "{}: contract.lights.environment is {:?} but its WGSL {} `{}_eval_env`", m.id, m.contract.lights.environment, if defines { "defines" } else { "does not define" }, m.id);
            assert!(m.contract.lights.shades_environment(), "{}: every method shades the environment (at least its smooth lobe)", m.id);
        }
        let l = Lights { environment: LightSupport::EnvEntryPoint("y"), ..Lights::DELTA };
        assert!(l.describe().contains("environment: split sum with glints (eval_env: y)"), "{}", l.describe());
        assert!(!l.describe().contains("smooth lobe only"), "{}", l.describe());
        assert!(Lights::DELTA.describe().contains("environment: smooth lobe only"), "{}", Lights::DELTA.describe());
    }

    #[test]
    fn ids_are_unique_and_follow_the_convention() {
        let ids: Vec<_> = methods().iter().map(|m| m.id).collect();
        assert_eq!(ids[0], "none");
        for (i, id) in ids.iter().enumerate() {
            assert!(!ids[..i].contains(id), "duplicate id {id}");
            assert!(id.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit()), "id {id} is not lower-case <author><year>");
        }
        for m in methods() {
            // The WGSL defines the contract functions and structs with the method's prefix.
            for f in [format!("fn {}_prepare(", m.id), format!("fn {}_eval(", m.id), format!("struct {} ", m.params_struct), format!("struct {} ", m.pixel_struct)] {
                assert!(m.wgsl.contains(&f), "{}: WGSL lacks `{f}`", m.id);
            }
        }
    }

    #[test]
    fn every_preset_parses_and_round_trips() {
        for m in methods() {
            for name in m.preset_names() {
                let v = m.preset(name).unwrap_or_else(|e| panic!("{e}"));
                let text = m.preset_to_toml(&v);
                let back = m.preset_from_toml(&text, "round trip").unwrap();
                assert_eq!(v.values, back.values, "{} preset {name} does not round-trip", m.id);
            }
        }
    }

    #[test]
    fn every_contract_agrees_with_its_table_and_the_registry() {
        for m in methods() {
            m.check_contract_data().unwrap_or_else(|e| panic!("{}: {e}", m.id));
            m.check_presets().unwrap_or_else(|e| panic!("{}: {e}", m.id));
        }
        let defaults: Vec<_> = methods().iter().filter(|m| m.contract.viewer_default).map(|m| m.id).collect();
        assert_eq!(defaults.len(), 1, "exactly one method is the viewer's default: {defaults:?}");
        let cols: Vec<_> = methods().iter().filter_map(|m| m.contract.thesis_column).collect();
        for (i, c) in cols.iter().enumerate() {
            assert!(!cols[..i].contains(c), "two methods claim the thesis column {c}");
        }
        assert_eq!(baseline().id, "none");
        // The check sees a wrong name (it is not vacuous).
        let mut bad = methods()[1];
        bad.contract.flake_lobe = FlakeLobe::Param("no_such_param", 1.0);
        assert!(bad.check_contract_data().unwrap_err().contains("contract.flake_lobe names parameter `no_such_param`"));
    }

    #[test]
    fn preset_files_refuse_arrays_and_tables_naming_the_parameter() {
        // Issue 15, point 6, for presets: every parameter is a scalar, so an array (of any
        // length) or a table is refused by name, never read in part.
        let m = methods().iter().find(|m| m.table.iter().any(|d| matches!(d.kind, crate::params::ParamKind::Float))).unwrap();
        let d = m.table.iter().find(|d| matches!(d.kind, crate::params::ParamKind::Float)).unwrap();
        for v in ["[1.0]", "[1.0, 2.0, 3.0, 4.0]", "[0.05, \"junk\", {a = 1}]", "{a = 1}"] {
            let e = m.preset_from_toml(&format!("[params]\n{} = {v}\n", d.name), "p.toml").unwrap_err().to_string();
            assert!(e.contains(d.name) && e.contains("expected a number"), "{v}: {e}");
        }
        let e = m.preset_from_toml("method = [1, 2]\n", "p.toml").unwrap_err().to_string();
        assert!(e.contains("not a valid preset file"), "{e}");
    }

    #[test]
    fn utf8_check_names_the_bad_byte() {
        assert_eq!(utf8_text(b"ok".to_vec()).unwrap(), "ok");
        let e = utf8_text(b"caf\xe9".to_vec()).unwrap_err();
        assert!(e.contains("not UTF-8") && e.contains("0xe9") && e.contains("offset 3"), "{e}");
    }

    #[test]
    fn unknown_lookups_list_what_exists() {
        assert!(method("nope").unwrap_err().contains("known methods: none"));
        let e = methods()[0].preset("nope").unwrap_err().to_string();
        assert!(e.contains("no such preset") && e.contains("default"), "{e}");
    }
}
