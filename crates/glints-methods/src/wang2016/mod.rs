//! `wang2016`: Wang & Bowles, "A Robust and Flexible Real-Time Sparkle Effect", EGSR 2016 E&I.
//! See README.md.
//!
//! Sparkles are spheres on a jittered 3D grid in object space, with the grid scale chosen from
//! logarithmic distance bands; the mask is computed once per pixel and scales the base specular
//! lobe per light (`wang2016.wgsl` says how, step by step). `perlin.wgsl` (Perlin noise, the
//! footprint) is shared with `kica2024` and `shopf`, whose WGSL starts with it.

use crate::registry::{MethodInfo, PresetDef};

crate::glint_params! {
    /// Parameters of `wang2016` (Wang & Bowles 2016; SPEC §1, thesis appendix D).
    pub struct Wang2016Params {
        /// Peak sparkle brightness as a multiple of the base specular lobe (thesis range 1-1000).
        glitter_strength: f32 = 1000.0, [0.0, 10000.0], "x spec", Float;
        /// Stretch sparkles along the pixel footprint's major axis at grazing views (EWA-like), so they stay round on screen.
        anisotropy: u32 = 0, [0, 1], "", Bool;
        /// Sparkle size: sphere radius² = 0.2 · size · density² cells², i.e. radius sqrt(0.2 size) · z / 60 object units at view distance z.
        sparkle_size: f32 = 0.015, [0.001, 1.0], "", Float;
        /// Grid density: 60 · density / z cells per object unit at view distance z (distance bands of ratio 1.3).
        sparkle_density: f32 = 5.0, [0.1, 10.0], "", Float;
        /// Frequency of the jitter noise: Perlin lattice units per grid cell.
        noise_density: f32 = 0.1, [0.0, 1.0], "1/cell", Float;
        /// Amplification of the jitter noise before its fractional part places the sphere in its cell.
        noise_amount: f32 = 100.0, [0.0, 100.0], "", Float;
        /// Lookup offset along the unit view vector, in cells: sparkles twinkle as the view turns.
        view_amount: f32 = 8.0, [0.0, 10.0], "cells", Float;
    }
    pad [_pad0]
}

/// Built-in presets (the `default` preset is the table's defaults, the values of SPEC §1).
pub const PRESETS: &[PresetDef] = &[PresetDef {
    name: "thesis",
    about: "Thesis appendix D (Wang shader): glitter strength 1000, anisotropy off, sparkle size 0.015, sparkle density 5, \
            noise density 0.1, noise amount 100, view amount jitter 8. Wang & Bowles published no parameter values.",
    toml: "method = \"wang2016\"\n\n[params]\nglitter_strength = 1000.0\nanisotropy = false\nsparkle_size = 0.015\nsparkle_density = 5.0\n\
           noise_density = 0.1\nnoise_amount = 100.0\nview_amount = 8.0\n",
}];

/// Perlin noise and the pixel footprint, shared by the three sparkle-grid methods.
pub const PERLIN_WGSL: &str = include_str!("perlin.wgsl");

pub const INFO: MethodInfo = MethodInfo::new::<Wang2016Params>(
    "wang2016",
    "Jittered 3D grid of sparkle spheres in distance bands (Wang & Bowles 2016)",
    "B. Wang, H. Bowles, \"A Robust and Flexible Real-Time Sparkle Effect\", Eurographics Symposium on Rendering 2016, \
     Experimental Ideas & Implementations, pp. 49-54, doi:10.2312/sre.20161209",
    concat!(include_str!("perlin.wgsl"), "\n", include_str!("wang2016.wgsl")),
    "Wang2016Pixel",
    PRESETS,
    crate::registry::Contract {
        kind: crate::registry::MethodKind::Sparkle { over: "the material's Cook-Torrance lobe (sparkle strength times the base specular)" },
        smooth: crate::registry::SmoothLobe::MaterialNdf,
        lights: crate::registry::Lights {
            area: crate::registry::LightSupport::RepresentativePoint { bias: "a sparkle effect (no energy claim): its sparkles are those of one point light at the representative direction" },
            ..crate::registry::Lights::DELTA
        },
        sparkles_in_highlight: true,
        no_sparkles_outside_lobe: false,
        randomization: crate::registry::Randomization::None,
        flake_lobe: crate::registry::FlakeLobe::Const(0.02),
        reference_note: "a sparkle effect, not a microfacet model: its ratios describe its look against a physical surface of the material's lobe, not an error",
        energy_goal: false,
        speed: crate::registry::SpeedGoals { scenario1: Some(1.2), scenario3: None },
        thesis_column: Some("Wang"),
        bench_variants: &[],
        viewer_default: false,
    },
);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ParamStruct;

    #[test]
    fn defaults_are_spec_values_and_layout_is_16_byte_aligned() {
        let d = Wang2016Params::default();
        assert_eq!((d.glitter_strength, d.anisotropy, d.sparkle_size, d.sparkle_density), (1000.0, 0, 0.015, 5.0));
        assert_eq!((d.noise_density, d.noise_amount, d.view_amount), (0.1, 100.0, 8.0));
        assert_eq!(std::mem::size_of::<Wang2016Params>() % 16, 0);
        assert_eq!(Wang2016Params::TABLE.len(), 7);
        // The thesis preset is the SPEC's defaults.
        assert_eq!(INFO.preset("thesis").unwrap().values, INFO.defaults().values);
    }
}
