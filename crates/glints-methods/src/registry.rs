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
        }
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

/// Looks a method up by id; the error lists the known ids.
pub fn method(id: &str) -> Result<&'static MethodInfo, String> {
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
