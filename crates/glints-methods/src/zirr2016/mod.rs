//! `zirr2016`: Zirr & Kaplanyan, "Real-time Rendering of Procedural Multiscale Materials",
//! I3D 2016. See README.md.
//!
//! Binomial counting of glossy microdetails on a 2^k UV grid hierarchy: the pixel footprint
//! picks the two best-fitting levels, the cells under the footprint are sampled, and in each
//! cell the number of microdetails whose normals fall in the (paraboloid-mapped) half-vector
//! cell is drawn from a binomial law. `zirr2016.wgsl` says how, step by step. No precomputed data.

use crate::registry::{MethodInfo, PresetDef};

crate::glint_params! {
    /// Parameters of `zirr2016` (Zirr & Kaplanyan 2016; SPEC §1).
    pub struct Zirr2016Params {
        /// On: the global roughness is the material's alpha (the highlight matches `none`'s); off: `roughness_x`/`roughness_y`.
        material_roughness: u32 = 1, [0, 1], "", Bool;
        /// Global roughness along u (Beckmann alpha of the whole surface, the paper's "roughness"); used when material_roughness is off.
        roughness_x: f32 = 0.5, [0.01, 1.0], "alpha", Float;
        /// Global roughness along v; used when material_roughness is off.
        roughness_y: f32 = 0.5, [0.01, 1.0], "alpha", Float;
        /// Roughness of one microdetail as a fraction of the global roughness (the paper's micro roughness / roughness); 1 = microdetails as wide as the whole lobe.
        micro_roughness: f32 = 0.1, [0.001, 1.0], "x alpha", Float;
        /// Search cone: widens the half-vector cells and flattens the hit probability (the paper's search cone angle).
        search_cone: f32 = 0.01, [0.0, 0.5], "rad", Float;
        /// Spread of the per-cell microdetail count multiplier 1 + variation * erfinv(2u - 1): varies glint brightness.
        variation: f32 = 1.0, [0.0, 100000.0], "", Float;
        /// Largest glint brightness as a multiple of the smooth NDF: a cell's reflecting fraction is capped at dynamic_range * p.
        dynamic_range: f32 = 50000.0, [1.0, 1000000.0], "", Float;
        /// Expected number of microdetails per unit UV area.
        density: f32 = 5000000.0, [1.0, 10000000000.0], "1/UV²", Float;
    }
}

/// Built-in presets (the `default` preset is the table's defaults).
pub const PRESETS: &[PresetDef] = &[
    PresetDef {
        name: "thesis",
        about: "Thesis appendix D: global roughness (0.5, 0.5), micro roughness (0.5, 0.5) (= 1.0 x the global roughness), \
                search cone 0.02, variation 35 000, dynamic range 35 000, density 100 000, with its own global roughness.",
        toml: "method = \"zirr2016\"\n\n[params]\nmaterial_roughness = false\nroughness_x = 0.5\nroughness_y = 0.5\nmicro_roughness = 1.0\n\
               search_cone = 0.02\nvariation = 35000.0\ndynamic_range = 35000.0\ndensity = 100000.0\n",
    },
    PresetDef {
        name: "authors",
        about: "The authors' demo (NVIDIA's shader example of the paper): roughness 0.6, micro roughness 0.024 x roughness, \
                search cone 0.01, variation 100, dynamic range 50 000, density 5e8.",
        toml: "method = \"zirr2016\"\n\n[params]\nmaterial_roughness = false\nroughness_x = 0.6\nroughness_y = 0.6\nmicro_roughness = 0.024\n\
               search_cone = 0.01\nvariation = 100.0\ndynamic_range = 50000.0\ndensity = 500000000.0\n",
    },
];

pub const INFO: MethodInfo = MethodInfo::new::<Zirr2016Params>(
    "zirr2016",
    "Binomial counting of glossy microdetails on a 2^k UV grid hierarchy (Zirr & Kaplanyan 2016)",
    "T. Zirr, A. S. Kaplanyan, \"Real-time Rendering of Procedural Multiscale Materials\", \
     Proc. ACM SIGGRAPH Symposium on Interactive 3D Graphics and Games (I3D) 2016, pp. 139-148, doi:10.1145/2856400.2856409",
    include_str!("zirr2016.wgsl"),
    "Zirr2016Pixel",
    PRESETS,
    crate::registry::Contract {
        // Search cone 0 (its flattening is phenomenological and adds energy by design), no
        // variation, no dynamic-range cap; density 1e6: the sparse regime of 0.25..100
        // microdetails per cell, where a biased count sampler shows.
        kind: crate::registry::MethodKind::PhysicallyBased(crate::registry::Convergence {
            tolerance: 0.03,
            params: &[("search_cone", 0.0), ("variation", 0.0), ("dynamic_range", 1e6), ("density", 1e6)],
            minor_uv: (1e-3, 1e-2),
            samples: 1 << 16,
            why: "binomial counts with the right expectation; 3 %: the paper makes no energy claim (no SPEC §5 goal)",
        }),
        smooth: crate::registry::SmoothLobe::Beckmann,
        lights: crate::registry::Lights {
            area: crate::registry::LightSupport::AreaEntryPoint("binomial counts of microdetails with the probability of the light's half-vector region (from the LTC integral) where the region spans over one microdetail lobe, the point-light cap below"),
            ..crate::registry::Lights::DELTA
        },
        sparkles_in_highlight: true,
        // Its search cone widens the lobe the glints are found in (phenomenological: measured
        // 61 sparkle pixels of 1479 outside the smooth lobe on the sphere, 160², defaults).
        no_sparkles_outside_lobe: false,
        randomization: crate::registry::Randomization::None,
        flake_lobe: crate::registry::FlakeLobe::Const(0.02),
        reference_note: "converges to Beckmann of the material's alpha (material_roughness on); its linear `density` (1/UV²) is set to exp(log density); the flake lobe stands in for its micro roughness",
        energy_goal: false,
        speed: crate::registry::SpeedGoals { scenario1: Some(2.0), scenario3: None },
        thesis_column: Some("Zirr"),
        bench_variants: &[],
        viewer_default: false,
    },
)
.with_uv();

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ParamStruct;

    #[test]
    fn presets_parse_and_table_is_complete() {
        for p in ["default", "thesis", "authors"] {
            let v = INFO.preset(p).unwrap_or_else(|e| panic!("{p}: {e}"));
            assert_eq!(v.values.len(), 8);
        }
        let t = INFO.preset("thesis").unwrap();
        assert_eq!(t.get("density"), Some(100_000.0));
        assert_eq!(t.get("variation"), Some(35_000.0));
        assert_eq!(t.get("micro_roughness"), Some(1.0));
        let a = INFO.preset("authors").unwrap();
        assert_eq!(a.get("density"), Some(5e8));
        assert_eq!(a.get("roughness_x"), Some(0.6));
        assert_eq!(std::mem::size_of::<Zirr2016Params>() % 16, 0);
        assert_eq!(Zirr2016Params::TABLE.len(), 8);
        assert!(INFO.resources.is_empty());
    }
}
