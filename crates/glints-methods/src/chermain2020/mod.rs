//! `chermain2020`: Chermain, Sauvage, Dischler, Dachsbacher, "Procedural Physically based BRDF
//! for Real-Time Rendering of Glints", CGF 39(7) 2020. See README.md.
//!
//! The WGSL is `chermain2020.wgsl`; the dictionary of 1D marginals it reads is built by
//! [`dict::generate`] and bound at group 1, binding 2.

pub mod dict;

use crate::registry::{LutFormat, LutShape, MethodInfo, PresetDef, ResourceDesc};

crate::glint_params! {
    /// Parameters of `chermain2020` (SPEC §1; paper §5 and its demo).
    pub struct Chermain2020Params {
        /// Natural log of the number of microfacets per unit UV area (higher: finer, denser glints).
        log_density: f32 = 20.0, [1.0, 40.0], "ln(1/UV^2)", Float;
        /// Levels of the cell pyramid and of the dictionary used (the bound dictionary has 16).
        levels: u32 = 16, [1, 16], "levels", Int;
        /// Largest footprint eccentricity filtered exactly; bounds the cells visited per pixel.
        max_anisotropy: f32 = 8.0, [1.0, 16.0], "ratio", Float;
        /// Fraction of cells that hold microfacets (the others reflect nothing).
        relative_area: f32 = 1.0, [0.01, 1.0], "fraction", Float;
        /// Roughness alpha_dict the bound dictionary was generated for (0.5 for the built-in one).
        dict_alpha: f32 = 0.5, [0.1, 1.0], "alpha", Float;
        /// Standard deviation of the per-cell random offset of the distribution level.
        density_randomization: f32 = 2.0, [0.0, 5.0], "levels", Float;
    }
    pad [_pad0, _pad1]
}

const THESIS: &str = r#"# Thesis appendix D ("Parametre Chermain shadera"); density randomization was hard-coded 2.
# Its material roughness was alpha (0.5, 0.5): set `roughness = 0.5` on the scene material.
method = "chermain2020"

[params]
log_density = 27.0
levels = 16
max_anisotropy = 8.0
relative_area = 1.0
dict_alpha = 0.5
density_randomization = 2.0
"#;

const AUTHORS: &str = r#"# ASTex-ICube/real_time_glint demo (SceneGlint constructor and glint.frag.glsl constants).
# Its material roughness was alpha (0.5, 0.5): set `roughness = 0.5` on the scene material.
method = "chermain2020"

[params]
log_density = 27.0
levels = 16
max_anisotropy = 8.0
relative_area = 1.0
dict_alpha = 0.5
density_randomization = 2.0
"#;

pub static PRESETS: [PresetDef; 2] = [
    PresetDef { name: "thesis", about: "thesis appendix D (Unity port): log density 27", toml: THESIS },
    PresetDef { name: "authors", about: "the authors' public demo (real_time_glint): log density 27", toml: AUTHORS },
];

/// The dictionary: 192 marginals x 16 levels x 64 values, packed four consecutive values per
/// texel, Rgba32Float 32 x 3072 (see dict.rs `Dictionary::to_lut`).
pub static RESOURCES: [ResourceDesc; 1] = [ResourceDesc {
    name: "chermain2020_dict",
    format: LutFormat::Rgba32Float,
    shape: LutShape::D2,
    generate: dict::generate,
    default_seed: 2020,
}];

pub const INFO: MethodInfo = MethodInfo::new::<Chermain2020Params>(
    "chermain2020",
    "Procedural physically based glints from a dictionary of multiscale 1D marginals",
    "X. Chermain, B. Sauvage, J.-M. Dischler, C. Dachsbacher, \"Procedural Physically based BRDF for Real-Time Rendering of Glints\", Computer Graphics Forum 39(7), 2020 (Pacific Graphics)",
    include_str!("chermain2020.wgsl"),
    "Chermain2020Pixel",
    &PRESETS,
)
.with_resources(&RESOURCES)
.with_uv();

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_parse_and_stay_in_range() {
        for name in INFO.preset_names() {
            let v = INFO.preset(name).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(v.values.len(), INFO.table.len());
        }
        assert_eq!(INFO.params_size % 16, 0);
        assert_eq!(INFO.defaults().get("log_density"), Some(20.0));
        for name in ["thesis", "authors"] {
            assert_eq!(INFO.preset(name).unwrap().get("log_density"), Some(27.0), "{name}");
        }
    }

    #[test]
    fn wgsl_parses_and_params_match_the_rust_struct() {
        let src = crate::shaders::compose(&INFO, "");
        let module = naga::front::wgsl::parse_str(&src).unwrap_or_else(|e| panic!("{}", e.emit_to_string(&src)));
        let ty = module.types.iter().find(|(_, t)| t.name.as_deref() == Some("Chermain2020Params")).expect("struct in WGSL").1;
        let naga::TypeInner::Struct { members, span } = &ty.inner else { panic!("not a struct") };
        assert_eq!(*span as usize, INFO.params_size);
        for (m, d) in members.iter().zip(INFO.table) {
            assert_eq!(m.name.as_deref(), Some(d.name));
            assert_eq!(m.offset as usize, d.offset, "{}", d.name);
        }
        // The table, then only the trailing padding fields.
        assert!(members[INFO.table.len()..].iter().all(|m| m.name.as_deref().is_some_and(|n| n.starts_with("_pad"))));
        let mut v = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all());
        v.validate(&module).unwrap_or_else(|e| panic!("{}", e.emit_to_string(&src)));
    }
}
