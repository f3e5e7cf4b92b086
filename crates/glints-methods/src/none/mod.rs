//! `none`: the plain microfacet material (the thesis's "Lit" baseline). See README.md.

use crate::registry::MethodInfo;

crate::glint_params! {
    /// `none` has no parameters of its own: the base material (roughness, NDF, colour) is it.
    pub struct NoneParams {}
    pad [_unused0, _unused1, _unused2, _unused3]
}

pub const INFO: MethodInfo = MethodInfo::new::<NoneParams>(
    "none",
    "Microfacet specular, no glints (the \"Lit\" baseline)",
    "Cook & Torrance 1982; Walter et al. EGSR 2007 (GGX, Beckmann); Heitz JCGT 2014 (height-correlated Smith)",
    include_str!("none.wgsl"),
    "NonePixel",
    &[],
    crate::registry::Contract {
        // The plain material is its own smooth lobe: only f32 rounding separates the two.
        kind: crate::registry::MethodKind::PhysicallyBased(crate::registry::Convergence {
            tolerance: 3e-3,
            params: &[],
            minor_uv: (1e-3, 1e-2),
            samples: 256,
            why: "the plain Cook-Torrance term: equal to the CPU reference up to f32 rounding",
        }),
        smooth: crate::registry::SmoothLobe::MaterialNdf,
        lights: crate::registry::Lights {
            area: crate::registry::LightSupport::RepresentativePoint { bias: "none: its eval is the smooth lobe, so the fallback is the LTC integral exactly, glints on or off" },
            ..crate::registry::Lights::DELTA
        },
        sparkles_in_highlight: false,
        no_sparkles_outside_lobe: true,
        randomization: crate::registry::Randomization::None,
        flake_lobe: crate::registry::FlakeLobe::Const(0.02),
        reference_note: "smooth BRDF: the glint metrics compare a smooth image with the reference at the configuration's density",
        energy_goal: false,
        speed: crate::registry::SpeedGoals { scenario1: None, scenario3: None },
        thesis_column: Some("Lit"),
        bench_variants: &[],
        viewer_default: false,
    },
);
