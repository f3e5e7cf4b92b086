//! `wang2020`: Wang, Deng, Holzschuch, "Real-Time Glints Rendering With Pre-Filtered Discrete
//! Stochastic Microfacets", Computer Graphics Forum 39(6) 2020. See README.md.
//!
//! Discrete stochastic microfacets (Jakob et al. 2014) counted by lookups in a pre-filtered
//! table ([`table::generate`], group 1 binding 2) over a footprint hierarchy (4^j facets per
//! level) and a grid of slope bins; `wang2020.wgsl` says how, step by step.

pub mod table;

use crate::registry::{LutFormat, LutShape, MethodInfo, PresetDef, ResourceDesc};

crate::glint_params! {
    /// Parameters of `wang2020`.
    pub struct Wang2020Params {
        /// Natural log of the number of facets per unit UV area (higher: finer, denser glints; 16 = 8.9 million per UV square).
        log_density: f32 = 16.0, [1.0, 40.0], "ln(1/UV^2)", Float;
        /// Width of the footprint that picks the cell LOD, in pixel footprints (above 1: coarser cells, smoother and fewer glints; below 1: finer cells, aliasing).
        footprint_scale: f32 = 1.0, [0.25, 4.0], "footprints", Float;
        /// Largest footprint eccentricity kept: the minor axis is raised to major / max_anisotropy before the area-preserving width is taken.
        max_anisotropy: f32 = 8.0, [1.0, 16.0], "ratio", Float;
    }
    pad [_pad0]
}

const AUTHORS: &str = r#"# The paper's renderings as far as its public text gives them: sparse glints of a
# sparkling car paint (Fig. 1). Its density and filter values could not be read; these are
# ours, chosen for the look of that figure (README, "Presets").
method = "wang2020"

[params]
log_density = 13.0
footprint_scale = 1.0
max_anisotropy = 8.0
"#;

pub static PRESETS: [PresetDef; 1] = [PresetDef {
    name: "authors",
    about: "sparse glints (log density 13) in the spirit of the paper's Fig. 1; its own values are not public in the text we could read",
    toml: AUTHORS,
}];

/// The pre-filtered count table: R32Float 2D array 64 x 594 x 16 (table.rs), 2.32 MiB.
pub static RESOURCES: [ResourceDesc; 1] = [ResourceDesc {
    name: "wang2020_table",
    format: LutFormat::R32Float,
    shape: LutShape::D2Array,
    generate: table::generate,
    default_seed: 2020,
}];

pub const INFO: MethodInfo = MethodInfo::new::<Wang2020Params>(
    "wang2020",
    "Discrete stochastic microfacets counted in a pre-filtered table over a footprint hierarchy and slope bins (our design after the abstract of Wang, Deng & Holzschuch 2020, whose body was not available: README, Deviations)",
    "B. Wang, H. Deng, N. Holzschuch, \"Real-Time Glints Rendering With Pre-Filtered Discrete Stochastic Microfacets\", Computer Graphics Forum 39(6), 2020, doi 10.1111/cgf.14007",
    include_str!("wang2020.wgsl"),
    "Wang2020Pixel",
    &PRESETS,
    crate::registry::Contract {
        kind: crate::registry::MethodKind::PhysicallyBased(crate::registry::Convergence {
            tolerance: 0.02,
            params: &[],
            minor_uv: (1e-3, 3e-2),
            samples: 1 << 16,
            why: "SPEC §5's 2 % at the defaults; the estimate is unbiased by construction (random pattern and rotation per cell over the radial profile), footprints 1e-3..3e-2 UV hold 16 and more facets per cell",
        }),
        smooth: crate::registry::SmoothLobe::Beckmann,
        lights: crate::registry::Lights {
            area: crate::registry::LightSupport::RepresentativePoint {
                bias: "not measured: one point light's glints at the representative direction (the facets' tent does not widen with the light)",
            },
            ..crate::registry::Lights::DELTA
        },
        sparkles_in_highlight: true,
        no_sparkles_outside_lobe: true,
        randomization: crate::registry::Randomization::None,
        // A facet reflects over the tent of +-1 bin around its bin's centre, and lies uniformly
        // in its bin: per axis the response has variance BIN_WIDTH^2 / 6 + BIN_WIDTH^2 / 12, std
        // BIN_WIDTH / 2 = 0.047 in r = slope / alpha, 0.023 in slope at the quality tool's alpha 0.5.
        flake_lobe: crate::registry::FlakeLobe::Const(0.023),
        reference_note: "converges to Beckmann of the material's alpha; a facet reflects over a tent of +-1 bin of 0.094 alpha around its bin's centre (std 0.047 alpha: 0.023 at alpha 0.5); fixed facet count per cell (no density randomization)",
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
        assert_eq!(INFO.defaults().get("log_density"), Some(16.0));
        assert_eq!(INFO.preset("authors").unwrap().get("log_density"), Some(13.0));
    }

    #[test]
    fn flake_lobe_is_half_a_bin_at_alpha_one_half() {
        // The quality reference's flake std (FlakeLobe::Const) is BIN_WIDTH / 2 in r, times the
        // quality tool's default alpha 0.5.
        let crate::registry::FlakeLobe::Const(s) = INFO.contract.flake_lobe else { panic!("flake lobe must be Const") };
        assert!((s - 0.5 * table::BIN_WIDTH * 0.5).abs() < 5e-4, "{s}");
    }

    #[test]
    fn wgsl_constants_agree_with_the_table() {
        let w = INFO.wgsl;
        for line in [
            format!("const WANG2020_LEVELS: u32 = {}u;", table::LEVELS),
            format!("const WANG2020_BINS: i32 = {};", table::BINS),
            format!("const WANG2020_R_EXTENT: f32 = {:.1};", table::R_EXTENT),
            format!("const WANG2020_RHO_MAX: f32 = {:.1};", table::RHO_MAX),
            format!("const WANG2020_PROFILE: i32 = {};", table::PROFILE),
            format!("const WANG2020_PATTERNS: u32 = {}u;", table::PATTERNS),
        ] {
            assert!(w.contains(&line), "wang2020.wgsl lacks `{line}`");
        }
        // The pattern layer is the hash's top 4 bits: 16 patterns.
        assert_eq!(table::PATTERNS, 16);
        assert!(w.contains("f32(hv.x >> 28u)"));
    }
}
