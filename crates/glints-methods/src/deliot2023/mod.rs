//! `deliot2023`: Deliot & Belcour, "Real-Time Rendering of Glinty Appearances using
//! Distributed Binomial Laws on Anisotropic Grids", CGF 42(8) (HPG 2023). See README.md.
//!
//! The glint NDF replaces D(h) of the Cook–Torrance term. Its expectation is the base lobe's
//! D(h) (target NDF D(h), maximum D(0), both from the material), so the footprint-averaged
//! result converges to the smooth BRDF; `deliot2023.wgsl` says how, step by step.

pub mod noise;

use crate::registry::{MethodInfo, PresetDef};

crate::glint_params! {
    /// Parameters of `deliot2023` (Deliot & Belcour 2023; SPEC §1).
    pub struct Deliot2023Params {
        /// Minimum glint size in pixels: the surface grid cells are at least this many footprints wide (1 aliases; the authors recommend 1.5).
        screen_space_scale: f32 = 1.5, [0.01, 4.0], "px", Float;
        /// Natural log of the median number of microfacets per unit UV area (before density randomization).
        log_microfacet_density: f32 = 16.0, [0.0, 40.0], "ln(1/UV²)", Float;
        /// Width of a slope cell in projected half-vector space, and the hit probability scale R (the paper's "R ratio").
        microfacet_roughness: f32 = 0.005, [0.005, 0.25], "slope", Float;
        /// Standard deviation of the per-cell log density (log-normal; raises the mean density by exp(sigma²/2), see `effective_mean_density`).
        density_randomization: f32 = 2.0, [0.0, 5.0], "ln", Float;
        /// Rescale each cell's sampled count so its expectation is exactly N·p (off = the paper's count approximation, biased up to +33 % near N·p = 1.4).
        unbiased_count: u32 = 1, [0, 1], "", Bool;
    }
    pad [_pad0, _pad1, _pad2]
}

/// Clamp of the per-cell log density in the shader (`DELIOT2023_LOG_DENSITY_MIN/MAX` in
/// deliot2023.wgsl; a test checks they agree): at least one microfacet per unit UV area, and
/// no more than e^50 (keeps the counts finite in f32 with the cell areas the grids use).
pub const LOG_DENSITY_MIN: f64 = 0.0;
pub const LOG_DENSITY_MAX: f64 = 50.0;

/// Standard normal CDF.
fn phi_cdf(x: f64) -> f64 {
    0.5 * (1.0 + crate::reference::erf(x / std::f64::consts::SQRT_2))
}

/// The mean microfacet density per unit UV area that the shader realizes: E[exp(L)] with the
/// per-cell log density L = clamp(log_density + sigma G, LOG_DENSITY_MIN, LOG_DENSITY_MAX),
/// G ~ N(0, 1). Without the clamp this is the log-normal mean exp(log_density + sigma²/2)
/// (e² = 7.39 times the median at the default sigma 2); the clamp's two point masses and the
/// truncated middle are included exactly:
/// E = e^lo Φ(a) + e^hi (1 - Φ(b)) + e^(μ + σ²/2) (Φ(b - σ) - Φ(a - σ)), a = (lo-μ)/σ, b = (hi-μ)/σ.
/// Use it wherever a density must match this method's (quality references, other methods).
pub fn effective_mean_density(log_density: f64, sigma: f64) -> f64 {
    let (lo, hi) = (LOG_DENSITY_MIN, LOG_DENSITY_MAX);
    if sigma <= 0.0 {
        return log_density.clamp(lo, hi).exp();
    }
    let a = (lo - log_density) / sigma;
    let b = (hi - log_density) / sigma;
    lo.exp() * phi_cdf(a) + hi.exp() * (1.0 - phi_cdf(b)) + (log_density + 0.5 * sigma * sigma).exp() * (phi_cdf(b - sigma) - phi_cdf(a - sigma))
}

/// Expected number of microfacets per surface cell of a grid whose cells are `cell_uv_area`
/// UV units² (for the quality code: the shader's cells of size 2^lod × 2^lod·ratio have
/// sqrt(3)/2 of that area per lattice vertex, see deliot2023.wgsl step 6).
pub fn effective_mean_count(params: &Deliot2023Params, cell_uv_area: f64) -> f64 {
    cell_uv_area * effective_mean_density(f64::from(params.log_microfacet_density), f64::from(params.density_randomization))
}

/// Built-in presets (the `default` preset is the table's defaults).
pub const PRESETS: &[PresetDef] = &[
    PresetDef {
        name: "thesis",
        about: "Thesis appendix D (Deliot shader: density randomization 2, log microfacet density 16, microfacet roughness 0.005, \
                screen-space scale 1.5) with the paper's count approximation, as the thesis ran it. The thesis's fixed \
                target NDF 0.5 and max NDF 0.5 are not kept: both come from the base lobe (SPEC §1).",
        toml: "method = \"deliot2023\"\n\n[params]\nscreen_space_scale = 1.5\nlog_microfacet_density = 16.0\nmicrofacet_roughness = 0.005\ndensity_randomization = 2.0\nunbiased_count = false\n",
    },
    PresetDef {
        name: "authors",
        about: "Screen-space scale 1.5 as the authors' source README recommends; density 16, roughness 0.0125 and no density \
                randomization as in the demo material (RepresentativeVideo/Glints.mat) of tomix1024/AreaLightGlintsUnityProject, \
                which ships the authors' code with the published fixes; the authors' count approximation.",
        toml: "method = \"deliot2023\"\n\n[params]\nscreen_space_scale = 1.5\nlog_microfacet_density = 16.0\nmicrofacet_roughness = 0.0125\ndensity_randomization = 0.0\nunbiased_count = false\n",
    },
];

pub const INFO: MethodInfo = MethodInfo::new::<Deliot2023Params>(
    "deliot2023",
    "Glint NDF from distributed binomial laws on anisotropic grids (Deliot & Belcour 2023)",
    "T. Deliot, L. Belcour, \"Real-Time Rendering of Glinty Appearances using Distributed Binomial Laws on Anisotropic Grids\", \
     Computer Graphics Forum 42(8), HPG 2023, doi:10.1111/cgf.14866",
    include_str!("deliot2023.wgsl"),
    "Deliot2023Pixel",
    PRESETS,
    crate::registry::Contract {
        kind: crate::registry::MethodKind::PhysicallyBased(crate::registry::Convergence {
            tolerance: 0.02,
            params: &[],
            minor_uv: (1e-3, 3e-2),
            samples: 1 << 16,
            why: "SPEC §5's 2 % at the defaults; footprints 1e-3..3e-2 UV (smaller ones hold too few microfacets for the heavy-tailed mean to settle in this many samples)",
        }),
        smooth: crate::registry::SmoothLobe::MaterialNdf,
        lights: crate::registry::Lights {
            area: crate::registry::LightSupport::AreaEntryPoint("Kneiphof & Klein 2024: binomial counts with the probability of the light's half-vector region, from LTC for lights over one slope cell, the point-light cap below"),
            environment: crate::registry::LightSupport::EnvEntryPoint("Kneiphof & Klein 2025: the cells' microfacets shared among 4 regions of the environment by a hierarchical multinomial (dual-gated Gaussian binomials) with the NDF-filtered region probabilities; scales the split sum, expectation 1"),
            ..crate::registry::Lights::DELTA
        },
        sparkles_in_highlight: true,
        no_sparkles_outside_lobe: true,
        randomization: crate::registry::Randomization::LogNormal { param: "density_randomization", mean: Some(effective_mean_density) },
        // A slope cell of width r has the peak of a Gaussian of std r / sqrt(2 pi) of equal mass.
        flake_lobe: crate::registry::FlakeLobe::Param("microfacet_roughness", 0.398_942_280_4),
        reference_note: "target NDF = base NDF; slope cell of width microfacet_roughness ~ Gaussian lobe of equal peak, std r/sqrt(2 pi); mean density from deliot2023::effective_mean_density",
        energy_goal: true,
        speed: crate::registry::SpeedGoals { scenario1: Some(2.0), scenario3: Some(1.5) },
        thesis_column: Some("Deliot"),
        bench_variants: &[],
        viewer_default: true,
    },
)
.with_resources(&[noise::RESOURCE])
.with_uv();

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ParamStruct;

    #[test]
    fn mean_density_is_lognormal_mean_away_from_the_clamps() {
        // sigma = 2, mu = 16: both clamps are >= 8 sigma away, so E = exp(mu + sigma^2/2).
        let e = effective_mean_density(16.0, 2.0);
        let ln = (16.0f64 + 2.0).exp();
        assert!((e / ln - 1.0).abs() < 1e-6, "{e} vs {ln}");
        assert!((effective_mean_density(16.0, 0.0) - 16.0f64.exp()).abs() < 1e-6 * 16.0f64.exp());
    }

    #[test]
    fn mean_density_matches_monte_carlo_with_clamps() {
        // Near the clamps (each clamp within 0.5-1.5 sigma) against sampling the shader's rule.
        for (mu, sigma) in [(0.5f64, 1.0f64), (48.5, 1.0), (16.0, 0.5)] {
            let mut rng = noise::SplitMix64::new(99);
            let n = 400_000;
            let mc: f64 = (0..n).map(|_| (mu + sigma * rng.next_gaussian()).clamp(LOG_DENSITY_MIN, LOG_DENSITY_MAX).exp()).sum::<f64>() / n as f64;
            let e = effective_mean_density(mu, sigma);
            // Relative standard error sqrt((e^(sigma^2) - 1) / n) <= 0.21 % at sigma 1, n = 4e5: 2 % is ~10 sigma.
            assert!((mc / e - 1.0).abs() < 0.02, "mu {mu} sigma {sigma}: analytic {e} MC {mc}");
        }
    }

    #[test]
    fn wgsl_clamp_constants_agree_with_rust() {
        let w = include_str!("deliot2023.wgsl");
        assert!(w.contains(&format!("const DELIOT2023_LOG_DENSITY_MIN: f32 = {:.1};", LOG_DENSITY_MIN)));
        assert!(w.contains(&format!("const DELIOT2023_LOG_DENSITY_MAX: f32 = {:.1};", LOG_DENSITY_MAX)));
    }

    #[test]
    fn presets_parse_and_table_is_complete() {
        for p in ["default", "thesis", "authors"] {
            let v = INFO.preset(p).unwrap_or_else(|e| panic!("{p}: {e}"));
            assert_eq!(v.values.len(), 5);
        }
        let t = INFO.preset("thesis").unwrap();
        assert_eq!(t.get("log_microfacet_density"), Some(16.0));
        assert_eq!(t.get("unbiased_count"), Some(0.0));
        assert_eq!(std::mem::size_of::<Deliot2023Params>() % 16, 0);
        assert_eq!(Deliot2023Params::TABLE.len(), 5);
        assert_eq!(INFO.resources.len(), 1);
        assert_eq!(INFO.resources[0].name, "deliot2023_noise");
    }
}
