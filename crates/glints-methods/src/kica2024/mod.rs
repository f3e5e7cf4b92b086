//! `kica2024`: the thesis's own method, "Wang–Bowles Enhanced" (thesis section 3.4, appendix A
//! code, appendix D values). See README.md.
//!
//! `wang2016` plus several randomly shifted grids, blended scale levels, white glints (the light's
//! colour) and a Ward anisotropic lobe; jitter noise from runtime Perlin or from a precomputed
//! 3D texture (`noise.rs`), selected by `noise_source`.

pub mod noise;

use crate::registry::{MethodInfo, PresetDef};

crate::glint_params! {
    /// Parameters of `kica2024` (thesis section 3.4, appendix D; SPEC §1).
    pub struct Kica2024Params {
        /// Peak sparkle brightness: multiplies the Ward lobe (thesis range 1-1000).
        glitter_strength: f32 = 1000.0, [0.0, 10000.0], "", Float;
        /// Stretch sparkles along the pixel footprint's major axis at grazing views (EWA-like).
        anisotropy: u32 = 0, [0, 1], "", Bool;
        /// Sparkle size: sphere radius² = 0.2 · size · density² cells² (as wang2016).
        sparkle_size: f32 = 0.015, [0.001, 1.0], "", Float;
        /// Grid density: 60 · density / z cells per object unit at view distance z (as wang2016).
        sparkle_density: f32 = 5.0, [0.1, 10.0], "", Float;
        /// Frequency of the jitter noise: noise_density · jitter_scale / 75 Perlin lattice units per cell.
        noise_density: f32 = 0.1, [0.0, 1.0], "", Float;
        /// Amplification of the jitter noise before its fractional part places the sphere in its cell.
        noise_amount: f32 = 100.0, [0.0, 100.0], "", Float;
        /// Lookup offset along the unit view vector, in cells: sparkles twinkle as the view turns.
        view_amount: f32 = 8.0, [0.0, 10.0], "cells", Float;
        /// Ward lobe roughness along the tangent (global roughness x): where sparkles can light up.
        roughness_x: f32 = 0.5, [0.01, 1.0], "alpha", Float;
        /// Ward lobe roughness along the bitangent (global roughness y).
        roughness_y: f32 = 0.5, [0.01, 1.0], "alpha", Float;
        /// Number of sparkle grids, each with its own random shift (the thesis's "grid loops amount").
        grid_count: u32 = 3, [1, 10], "grids", Int;
        /// Perlin jitter scale: multiplies the jitter noise's frequency (75 = one lattice unit per 10 cells at noise density 0.1).
        jitter_scale: f32 = 75.0, [0.1, 100.0], "", Float;
        /// Blend each sparkle's distance level with the levels one below and one above (off: two-band blend as wang2016).
        scale_levels: u32 = 1, [0, 1], "", Bool;
        /// Where the jitter noise comes from: Perlin noise evaluated per pixel, or the precomputed 3D noise texture.
        noise_source: u32 = 0, [0, 1], "", Choice(&["runtime", "texture"]);
    }
    pad [_pad0, _pad1, _pad2]
}

/// Built-in presets (the `default` preset is the table's defaults, the values of SPEC §1).
pub const PRESETS: &[PresetDef] = &[
    PresetDef {
        name: "thesis",
        about: "Thesis appendix D (our shader = the Wang values plus global roughness (0.5, 0.5), grid loops amount 3, \
                Perlin jitter scale 75, scales on), with the runtime noise the thesis measured.",
        toml: "method = \"kica2024\"\n\n[params]\nglitter_strength = 1000.0\nanisotropy = false\nsparkle_size = 0.015\nsparkle_density = 5.0\n\
               noise_density = 0.1\nnoise_amount = 100.0\nview_amount = 8.0\nroughness_x = 0.5\nroughness_y = 0.5\ngrid_count = 3\n\
               jitter_scale = 75.0\nscale_levels = true\nnoise_source = \"runtime\"\n",
    },
    PresetDef {
        name: "texture",
        about: "The thesis values with the jitter noise read from the precomputed 3D texture (the thesis's proposed speed-up; SPEC §4).",
        toml: "method = \"kica2024\"\n\n[params]\nnoise_source = \"texture\"\n",
    },
];

pub const INFO: MethodInfo = MethodInfo::new::<Kica2024Params>(
    "kica2024",
    "Wang–Bowles Enhanced: several offset sparkle grids, blended scale levels, Ward lobe (thesis 2024)",
    "R. Kica, \"Scalable procedural algorithm for glinty surface rendering in real time\" (in Slovak), master's thesis, \
     Comenius University Bratislava, 2024, section 3.4",
    concat!(include_str!("../wang2016/perlin.wgsl"), "\n", include_str!("../wang2016/wang2016.wgsl"), "\n", include_str!("kica2024.wgsl")),
    "Kica2024Pixel",
    PRESETS,
    crate::registry::Contract {
        kind: crate::registry::MethodKind::Sparkle { over: "a Ward anisotropic lobe (roughness_x, roughness_y), added to the material's Cook-Torrance lobe" },
        smooth: crate::registry::SmoothLobe::MaterialNdf,
        lights: crate::registry::Lights {
            area: crate::registry::LightSupport::RepresentativePoint { bias: "a sparkle effect (no energy claim): its sparkles are those of one point light at the representative direction" },
            ..crate::registry::Lights::DELTA
        },
        sparkles_in_highlight: true,
        no_sparkles_outside_lobe: false,
        randomization: crate::registry::Randomization::None,
        flake_lobe: crate::registry::FlakeLobe::Const(0.02),
        reference_note: "a sparkle effect over a Ward lobe, not a microfacet model: its ratios describe its look, not an error",
        energy_goal: false,
        speed: crate::registry::SpeedGoals { scenario1: Some(1.2), scenario3: None },
        thesis_column: Some("ours"),
        // Thesis table 4.5: runtime Perlin noise (the default) against the precomputed texture.
        bench_variants: &[crate::registry::BenchVariant { preset: "texture", about: "the noise texture instead of runtime noise", thesis_table: Some("4.5") }],
        viewer_default: false,
    },
)
.with_resources(&[noise::RESOURCE]);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ParamStruct;

    #[test]
    fn defaults_are_spec_values() {
        let d = Kica2024Params::default();
        assert_eq!((d.roughness_x, d.roughness_y, d.grid_count, d.jitter_scale, d.scale_levels, d.noise_source), (0.5, 0.5, 3, 75.0, 1, 0));
        assert_eq!((d.glitter_strength, d.sparkle_size, d.sparkle_density, d.view_amount), (1000.0, 0.015, 5.0, 8.0));
        assert_eq!(std::mem::size_of::<Kica2024Params>() % 16, 0);
        assert_eq!(Kica2024Params::TABLE.len(), 13);
        assert_eq!(INFO.preset("thesis").unwrap().values, INFO.defaults().values);
        assert_eq!(INFO.preset("texture").unwrap().get("noise_source"), Some(1.0));
    }

    #[test]
    fn wgsl_constants_agree_with_the_generator() {
        let w = include_str!("kica2024.wgsl");
        assert!(w.contains(&format!("const KICA2024_NOISE_SIZE: i32 = {};", noise::SIZE)));
        assert!(w.contains(&format!("const KICA2024_TEXELS_PER_UNIT: f32 = {}.0;", noise::TEXELS_PER_UNIT)));
        assert!(w.contains(&format!("const KICA2024_NOISE_RANGE: f32 = {:?};", noise::RANGE)));
    }
}
