//! `chermain2021`: Chermain, Lucas, Sauvage, Dischler, Dachsbacher, "Real-Time Geometric Glint
//! Anti-Aliasing with Normal Map Filtering", PACMCGIT 4(1) 2021 (I3D). See README.md.
//!
//! The WGSL is chermain2020's `cells.wgsl` (cells, hashes, cache) followed by
//! `chermain2021.wgsl` (GGAA over the MIP-mapped dictionary of [`dict::generate`], bound at
//! group 1, binding 2, and the slope correlation factor).

pub mod dict;

use crate::registry::{LutFormat, LutShape, MethodInfo, PresetDef, ResourceDesc};

crate::glint_params! {
    /// Parameters of `chermain2021` (chermain2020's six, then the paper's two additions).
    pub struct Chermain2021Params {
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
        /// GGAA filter width in units of the half vector's slope change over one pixel step (0: no anti-aliasing, chermain2020's reads).
        kernel_size: f32 = 1.0, [0.0, 4.0], "pixel steps", Float;
        /// Correlation rho of the target NDF's x and y slopes (eq. 18): tilts the anisotropic lobe off the tangent axes.
        slope_correlation: f32 = 0.0, [-0.99, 0.99], "correlation", Float;
    }
}

const AUTHORS: &str = r#"# ASTex-ICube/aa_real_time_glint demo (SceneObj constructor, user-override values):
# log density 15, relative area 0.025, max anisotropy 4, GGAA kernel 0.5, rho 0.
# Its override roughness was sigma 0.16 (alpha = 0.226): set `roughness = 0.226` on the material.
method = "chermain2021"

[params]
log_density = 15.0
levels = 16
max_anisotropy = 4.0
relative_area = 0.025
dict_alpha = 0.5
density_randomization = 2.0
kernel_size = 0.5
slope_correlation = 0.0
"#;

const NO_GGAA: &str = r#"# GGAA off: chermain2020's point reads of the dictionary (for comparisons).
method = "chermain2021"

[params]
kernel_size = 0.0
"#;

pub static PRESETS: [PresetDef; 2] = [
    PresetDef { name: "authors", about: "the authors' demo (aa_real_time_glint): log density 15, relative area 0.025, anisotropy 4, kernel 0.5", toml: AUTHORS },
    PresetDef { name: "no_ggaa", about: "kernel size 0: no geometric anti-aliasing (chermain2020's values with the correlation factor)", toml: NO_GGAA },
];

/// chermain2020's dictionary with 7 MIP levels per marginal, Rgba32Float 68 x 3072 (dict.rs).
pub static RESOURCES: [ResourceDesc; 1] = [ResourceDesc {
    name: "chermain2021_dict",
    format: LutFormat::Rgba32Float,
    shape: LutShape::D2,
    generate: dict::generate,
    default_seed: 2020,
}];

pub const INFO: MethodInfo = MethodInfo::new::<Chermain2021Params>(
    "chermain2021",
    "chermain2020's glints with geometric glint anti-aliasing (MIP-mapped slope distributions) and the slope correlation factor",
    "X. Chermain, S. Lucas, B. Sauvage, J.-M. Dischler, C. Dachsbacher, \"Real-Time Geometric Glint Anti-Aliasing with Normal Map Filtering\", Proc. ACM Comput. Graph. Interact. Tech. 4(1), 2021 (I3D), doi 10.1145/3451257",
    concat!(include_str!("../chermain2020/cells.wgsl"), "\n", include_str!("chermain2021.wgsl")),
    "Chermain2021Pixel",
    &PRESETS,
    crate::registry::Contract {
        kind: crate::registry::MethodKind::PhysicallyBased(crate::registry::Convergence {
            tolerance: 0.02,
            params: &[("log_density", 27.0)],
            minor_uv: (2e-4, 1e-2),
            samples: 1 << 15,
            why: "as chermain2020 (the same cells and dictionary at level 0): SPEC §5's 2 % at the authors' 2020 density (27); coarse footprints of the built-in scenes",
        }),
        smooth: crate::registry::SmoothLobe::Beckmann,
        lights: crate::registry::Lights {
            area: crate::registry::LightSupport::RepresentativePoint {
                bias: "as chermain2020: one point light's pattern at the representative direction (GGAA filters the curvature, not the light's extent)",
            },
            ..crate::registry::Lights::DELTA
        },
        sparkles_in_highlight: true,
        no_sparkles_outside_lobe: true,
        randomization: crate::registry::Randomization::Log4Levels { param: "density_randomization", z_max: crate::chermain2020::CH20_Z_MAX },
        flake_lobe: crate::registry::FlakeLobe::Const(0.02),
        reference_note: "converges to Beckmann of the material's alpha (slope correlation 0); dictionary lobe sigma 0.02; level randomization in factors of 4; the reference has no GGAA (it sums flakes at the pixel centre's normal)",
        energy_goal: true,
        speed: crate::registry::SpeedGoals { scenario1: Some(2.0), scenario3: None },
        thesis_column: None,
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
        assert_eq!(INFO.defaults().get("kernel_size"), Some(1.0));
        assert_eq!(INFO.preset("authors").unwrap().get("kernel_size"), Some(0.5));
        assert_eq!(INFO.preset("no_ggaa").unwrap().get("kernel_size"), Some(0.0));
    }

    #[test]
    fn chermain2020s_parameters_come_first_in_the_same_order() {
        // ch21_base builds a Chermain2020Params from the first six fields by position.
        let a: Vec<_> = crate::chermain2020::INFO.table.iter().map(|d| (d.name, d.offset)).collect();
        let b: Vec<_> = INFO.table.iter().take(a.len()).map(|d| (d.name, d.offset)).collect();
        assert_eq!(a, b);
        assert!(INFO.wgsl.contains("return Chermain2020Params(p.log_density, p.levels, p.max_anisotropy, p.relative_area, p.dict_alpha, p.density_randomization, 0u, 0u);"));
    }

    #[test]
    fn wgsl_mip_layout_agrees_with_the_dictionary() {
        for k in 0..dict::MIP_LEVELS {
            let line = if k + 1 < dict::MIP_LEVELS { format!("case {k}u: {{ return vec2u({}u, {}u); }}", dict::MIP_OFFSETS[k], dict::MIP_COUNTS[k]) } else { format!("default: {{ return vec2u({}u, {}u); }}", dict::MIP_OFFSETS[k], dict::MIP_COUNTS[k]) };
            assert!(INFO.wgsl.contains(&line), "chermain2021.wgsl ch21_mip lacks `{line}`");
        }
        assert!(INFO.wgsl.contains(&format!("const CH21_MIP_TOP: f32 = {}.0;", dict::MIP_LEVELS - 1)));
    }
}
