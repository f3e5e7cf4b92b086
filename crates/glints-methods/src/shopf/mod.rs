//! `shopf`: J. Shopf, AMD "Gettin' procedural" (thesis listing 2.1): a noise-perturbed 3D grid
//! of star-shaped sparkles, the simplest baseline. See README.md.

use crate::registry::{MethodInfo, PresetDef};

crate::glint_params! {
    /// Parameters of `shopf` (Shopf 2012 as in the thesis's listing 2.1).
    pub struct ShopfParams {
        /// Sparkle brightness: the white sparkle term's peak f·cos at the mirror direction.
        glitter_strength: f32 = 1.0, [0.0, 1000.0], "1/sr", Float;
        /// Grid cells per object unit (the listing: 0.7 per unit of its scene; 30 suits metre-sized objects).
        grid_density: f32 = 30.0, [0.01, 1000.0], "1/unit", Float;
        /// Frequency of the perturbing noise, lattice units per cell (the listing: 0.04 / 0.7).
        noise_frequency: f32 = 0.0571, [0.0, 1.0], "1/cell", Float;
        /// Amplitude of the perturbation of the lookup, in cells (the listing: 9).
        noise_amount: f32 = 9.0, [0.0, 100.0], "cells", Float;
        /// Lookup offset along the unit view vector, in cells (the listing: 0.1): twinkle as the view turns.
        view_amount: f32 = 0.1, [0.0, 10.0], "cells", Float;
        /// How thin the sparkle spikes are: glitter = 1 - sharpness · Σ fp(1 - fp) (the listing: 7).
        sharpness: f32 = 7.0, [4.0, 100.0], "", Float;
        /// Exponent of the Phong-like lobe (reflected view · light) that gates the sparkles (the listing: 1.5).
        lobe_exponent: f32 = 1.5, [0.1, 1000.0], "", Float;
    }
    pad [_pad0]
}

/// Built-in presets (the `default` preset is the table's defaults).
pub const PRESETS: &[PresetDef] = &[PresetDef {
    name: "authors",
    about: "The constants of Shopf's listing (thesis listing 2.1): grid 0.7 per unit, noise 0.04 per unit (0.0571 per cell), \
            noise amount 9, view 0.1, sharpness 7, lobe exponent 1.5. The listing's units are its demo scene's; on metre-sized \
            objects a cell is larger than the object. The thesis did not evaluate this method (no `thesis` preset).",
    toml: "method = \"shopf\"\n\n[params]\ngrid_density = 0.7\nnoise_frequency = 0.0571\nnoise_amount = 9.0\nview_amount = 0.1\nsharpness = 7.0\nlobe_exponent = 1.5\n",
}];

pub const INFO: MethodInfo = MethodInfo::new::<ShopfParams>(
    "shopf",
    "Noise-perturbed 3D grid sparkle (Shopf, AMD \"Gettin' procedural\")",
    "J. Shopf, \"Gettin' procedural\", AMD developer presentation, 2012 (thesis listing 2.1)",
    concat!(include_str!("../wang2016/perlin.wgsl"), "\n", include_str!("shopf.wgsl")),
    "ShopfPixel",
    PRESETS,
    crate::registry::Contract {
        kind: crate::registry::MethodKind::Sparkle { over: "a wide Phong-like lobe (reflected view . light)^lobe_exponent, added to the material's Cook-Torrance lobe" },
        smooth: crate::registry::SmoothLobe::MaterialNdf,
        lights: crate::registry::Lights {
            area: crate::registry::LightSupport::RepresentativePoint { bias: "a sparkle effect (no energy claim): its sparkles are those of one point light at the representative direction" },
            ..crate::registry::Lights::DELTA
        },
        // Its sparse stars sit in its own wide lobe: none in the sphere's highlight at 160²
        // with the defaults (measured: 0 there, 20 elsewhere; 4 in the plane's).
        sparkles_in_highlight: false,
        no_sparkles_outside_lobe: false,
        randomization: crate::registry::Randomization::None,
        flake_lobe: crate::registry::FlakeLobe::Const(0.02),
        reference_note: "a sparkle effect, not a microfacet model: its ratios describe its look, not an error",
        energy_goal: false,
        speed: crate::registry::SpeedGoals { scenario1: Some(1.2), scenario3: None },
        thesis_column: None,
        bench_variants: &[],
        viewer_default: false,
    },
);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ParamStruct;

    #[test]
    fn defaults_and_layout() {
        let d = ShopfParams::default();
        assert_eq!((d.noise_amount, d.view_amount, d.sharpness, d.lobe_exponent), (9.0, 0.1, 7.0, 1.5));
        assert_eq!(std::mem::size_of::<ShopfParams>() % 16, 0);
        assert_eq!(ShopfParams::TABLE.len(), 7);
        assert_eq!(INFO.preset("authors").unwrap().get("grid_density"), Some(0.7));
    }
}
