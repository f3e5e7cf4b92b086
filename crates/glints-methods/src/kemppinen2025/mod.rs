//! `kemppinen2025`: Kemppinen, Paulin, Thonat, Thiery, Lehtinen, Boubekeur, "Evaluating and
//! Sampling Glinty NDFs in Constant Time", SIGGRAPH Asia 2025. See README.md.
//!
//! Facets are a 4D point process (surface position x facet normal) on an implicit multiscale
//! grid: a hash of each (spatial cell, angular cell, level) places one facet, so there is no
//! memory and no precomputation, and a pixel visits a constant number of cells whatever its
//! footprint. The facet normals follow the base material's NDF (GGX or Beckmann, the
//! `Material.ndf` selector, anisotropic `Material.alpha`), and the footprint-averaged NDF is
//! that NDF. `kemppinen2025.wgsl` says how, step by step, and has the importance sampler
//! `kemppinen2025_sample` with its pdf `kemppinen2025_pdf_h`.

use crate::registry::{MethodInfo, PresetDef};

crate::glint_params! {
    /// Parameters of `kemppinen2025` (SPEC §1). The NDF (GGX or Beckmann) and its anisotropic
    /// roughness come from the base material (`ndf`, `roughness`), not from here.
    pub struct Kemppinen2025Params {
        /// Natural log of the facet density N: facets per unit UV area (per object unit² in the UV-free mode), all normals.
        log_density: f32 = 14.0, [2.0, 30.0], "ln(1/UV²)", Float;
        /// Angular std of one facet's normal lobe (the paper's glint alpha): smaller is sharper, brighter glints.
        microfacet_roughness: f32 = 0.01, [0.001, 0.1], "rad", Float;
        /// Std of the Gaussian pixel filter; also sets the grid level (a spatial cell is 2^(2^f) filter stds wide).
        filter_size: f32 = 0.7, [0.3, 1.5], "px", Float;
        /// Colour saturation of individually coloured particles (0 = every facet has the base F0; the mean colour stays F0).
        particle_saturation: f32 = 0.0, [0.0, 1.0], "", Float;
        /// UV-free mode: facets placed in 3D object space (density per object unit²), no seams where the UVs have them.
        uv_free: u32 = 0, [0, 1], "", Bool;
    }
    pad [_pad0, _pad1, _pad2]
}

/// Highest grid level of the shader (`KEMPPINEN2025_LEVEL_MAX`; a test checks they agree).
pub const LEVEL_MAX: f64 = 20.0;

/// Facets evaluated per pixel and light, at most: 2 levels x 2x2 angular cells x 2x2 spatial
/// cells (UV) or 2x2x2 (UV-free). Whatever the footprint.
pub const MAX_FACETS_UV: u32 = 2 * 4 * 4;
pub const MAX_FACETS_UV_FREE: u32 = 2 * 4 * 8;

pub const PRESETS: &[PresetDef] = &[
    PresetDef {
        name: "authors",
        about: "The constants of the authors' published shader as its public ports quote them: microfacet roughness \
                (glint alpha) 0.01, pixel filter size 0.7. Its density is a free input there (the ports use 1e3 to 1e9 per UV²); \
                ln N = 14 (1.2e6 per UV²) is ours. Their Lambert-disk map and angular-only compensation are replaced by an \
                exactly measure-preserving map and full compensation (README.md), which the parameters do not change.",
        toml: "method = \"kemppinen2025\"\n\n[params]\nlog_density = 14.0\nmicrofacet_roughness = 0.01\nfilter_size = 0.7\nparticle_saturation = 0.0\nuv_free = false\n",
    },
    PresetDef {
        name: "glitter",
        about: "Individually coloured particles at full saturation, denser (ln N = 15): coloured glitter.",
        toml: "method = \"kemppinen2025\"\n\n[params]\nlog_density = 15.0\nmicrofacet_roughness = 0.01\nfilter_size = 0.7\nparticle_saturation = 1.0\nuv_free = false\n",
    },
];

pub const INFO: MethodInfo = MethodInfo::new::<Kemppinen2025Params>(
    "kemppinen2025",
    "Glinty NDF from a 4D point process on an implicit multiscale grid, constant time (Kemppinen et al. 2025)",
    "P. Kemppinen, L. Paulin, T. Thonat, J.-M. Thiery, J. Lehtinen, T. Boubekeur, \"Evaluating and Sampling Glinty NDFs \
     in Constant Time\", SIGGRAPH Asia 2025 (ACM Transactions on Graphics)",
    include_str!("kemppinen2025.wgsl"),
    "Kemppinen2025Pixel",
    PRESETS,
    crate::registry::Contract {
        kind: crate::registry::MethodKind::PhysicallyBased(crate::registry::Convergence {
            tolerance: 0.02,
            params: &[],
            minor_uv: (1.5e-3, 3e-2),
            samples: 1 << 16,
            why: "SPEC §5's 2 % at the defaults (ln N = 14); levels 3 to 11 and their blends",
        }),
        smooth: crate::registry::SmoothLobe::MaterialNdf,
        lights: crate::registry::Lights {
            area: crate::registry::LightSupport::AreaEntryPoint("every facet's angular kernel widened by the light's half-vector region (a cap of its area in the angular square, as a Gaussian of the same second moment), times the LTC integral"),
            ..crate::registry::Lights::DELTA
        },
        sparkles_in_highlight: true,
        no_sparkles_outside_lobe: true,
        randomization: crate::registry::Randomization::None,
        flake_lobe: crate::registry::FlakeLobe::Param("microfacet_roughness", 1.0),
        reference_note: "converges to the base NDF (GGX or Beckmann) of the material's alpha; facet lobe width microfacet_roughness (rad ~ slope std at the peak)",
        energy_goal: true,
        speed: crate::registry::SpeedGoals { scenario1: Some(1.5), scenario3: None },
        thesis_column: None,
        bench_variants: &[],
        viewer_default: false,
    },
)
.with_uv();

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_parse_and_table_is_complete() {
        for p in INFO.preset_names() {
            let v = INFO.preset(p).unwrap_or_else(|e| panic!("{p}: {e}"));
            assert_eq!(v.values.len(), 5);
        }
        let a = INFO.preset("authors").unwrap();
        assert_eq!(a.get("microfacet_roughness"), Some(0.01));
        assert_eq!(a.get("filter_size"), Some(0.7));
        assert_eq!(INFO.params_size % 16, 0);
        assert!(INFO.resources.is_empty(), "no precomputed data");
    }

    #[test]
    fn wgsl_level_max_agrees_with_rust() {
        assert!(INFO.wgsl.contains(&format!("const KEMPPINEN2025_LEVEL_MAX: f32 = {LEVEL_MAX:.1};")));
    }
}
