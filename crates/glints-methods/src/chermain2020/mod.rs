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

/// The clamp of the normal deviate of a cell's level offset (`CH20_Z_MAX` in chermain2020.wgsl;
/// a test checks they agree). The quality reference reads it from `INFO.contract`.
pub const CH20_Z_MAX: f64 = 4.0;

pub const INFO: MethodInfo = MethodInfo::new::<Chermain2020Params>(
    "chermain2020",
    "Procedural physically based glints from a dictionary of multiscale 1D marginals",
    "X. Chermain, B. Sauvage, J.-M. Dischler, C. Dachsbacher, \"Procedural Physically based BRDF for Real-Time Rendering of Glints\", Computer Graphics Forum 39(7), 2020 (Pacific Graphics)",
    concat!(include_str!("cells.wgsl"), "\n", include_str!("chermain2020.wgsl")),
    "Chermain2020Pixel",
    &PRESETS,
    crate::registry::Contract {
        kind: crate::registry::MethodKind::PhysicallyBased(crate::registry::Convergence {
            tolerance: 0.02,
            params: &[("log_density", 27.0)],
            minor_uv: (2e-4, 1e-2),
            samples: 1 << 15,
            why: "SPEC §5's 2 % at the authors' density (27): many microfacets per cell; coarse footprints of the built-in scenes",
        }),
        smooth: crate::registry::SmoothLobe::Beckmann,
        lights: crate::registry::Lights {
            area: crate::registry::LightSupport::AreaEntryPoint("each cell's SDF (its two rotated 1D marginals) averaged over the light's half-vector region's square in slope space (midpoint taps), over the smooth SDF's average there, times the LTC integral; the point read below one dictionary texel"),
            ..crate::registry::Lights::DELTA
        },
        sparkles_in_highlight: true,
        no_sparkles_outside_lobe: true,
        // chermain2020.wgsl: `ld = floor(l_mean + s z + 0.5)`, z clamped to ±CH20_Z_MAX.
        randomization: crate::registry::Randomization::Log4Levels { param: "density_randomization", z_max: CH20_Z_MAX },
        flake_lobe: crate::registry::FlakeLobe::Const(0.02),
        reference_note: "converges to Beckmann of the material's alpha; dictionary lobe sigma 0.02 (SPEC §1); level randomization in factors of 4",
        energy_goal: true,
        speed: crate::registry::SpeedGoals { scenario1: Some(2.0), scenario3: None },
        thesis_column: Some("Chermain"),
        bench_variants: &[],
        viewer_default: false,
    },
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
    fn wgsl_z_max_agrees_with_the_contract() {
        assert!(INFO.wgsl.contains(&format!("const CH20_Z_MAX: f32 = {CH20_Z_MAX:.1};")), "chermain2020.wgsl's CH20_Z_MAX is not {CH20_Z_MAX}");
        let crate::registry::Randomization::Log4Levels { z_max, .. } = INFO.contract.randomization else { panic!("chermain2020 declares level randomization") };
        assert_eq!(z_max, CH20_Z_MAX);
    }
}
