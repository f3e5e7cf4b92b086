//! What the reference must match for each method: the distribution (NDF, alpha), the mean
//! flake density and the flake lobe. Read from the method's parameter table generically, plus
//! what the names do not say from the method's own `INFO.contract` (smooth lobe, density
//! randomization, flake lobe; set in its `mod.rs`). docs/quality-method.md lists the rules.
//!
//! Generic rules (any registered method):
//! * parameters `alpha_x` / `alpha_y` (unit "alpha") are set to the configuration's alpha;
//! * a float parameter whose name starts with `log_` and contains `density` is the natural log
//!   of a density per unit UV area: it is set to the configuration's log density (clamped to its
//!   range; the value used is recorded);
//! * a float parameter `density` with unit "1/UV²" is a linear density: set to exp(log density);
//! * the NDF is the method's smooth lobe's (`Contract::smooth`: the material's, or Beckmann).

use glints_methods::{FlakeLobe, MethodInfo, ParamValues, Randomization};
use serde::{Deserialize, Serialize};

/// What a configuration's reference uses, recorded in the JSON.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Matched {
    /// Where the method-specific rules came from: "contract" (the method's `INFO.contract`).
    pub source: String,
    pub ndf: u32,
    pub alpha: [f32; 2],
    /// Log density given to the method (None: it has no density parameter).
    pub log_density_param: Option<f64>,
    /// Mean flakes per unit UV area of the reference.
    pub lambda: f64,
    /// Mean over median density factor applied (1 without randomization).
    pub mean_factor: f64,
    pub lobe_sigma: f64,
    pub note: String,
}

/// E[4^(round(x + s clamp(z, -z_max, z_max)) - x)] for z ~ N(0,1), x uniform over a whole level (the
/// fractional level of a cell varies with the footprint), by quadrature: chermain2020's mean
/// microfacet count per cell over its median (Alg. 3 lines 5-9: 4^l microfacets at level l),
/// `z_max` its clamp of the normal deviate (`Randomization::Log4Levels` in its contract).
/// The clamp of the level to the dictionary's [0, L] is not modelled (it only matters where
/// the mean level is within 2 s of 0 or of L).
pub fn log4_levels_factor(s: f64, z_max: f64) -> f64 {
    if s <= 0.0 {
        return 1.0;
    }
    let (nz, nx) = (4001, 64);
    let mut acc = 0.0;
    let mut wsum = 0.0;
    for i in 0..nz {
        let z = -8.0 + 16.0 * i as f64 / (nz - 1) as f64;
        let w = (-0.5 * z * z).exp();
        let zc = z.clamp(-z_max, z_max);
        for j in 0..nx {
            let x = (j as f64 + 0.5) / nx as f64;
            acc += w * 4f64.powf((x + s * zc + 0.5).floor() - x);
            wsum += w;
        }
    }
    acc / wsum
}

/// Sets the method's parameters for the configuration and says what the reference matches.
pub fn matched(m: &MethodInfo, p: &mut ParamValues, alpha: f32, ndf: u32, log_density: f64) -> Matched {
    let c = &m.contract;
    for name in ["alpha_x", "alpha_y"] {
        if let Some(d) = m.table.iter().find(|d| d.name == name && d.unit == "alpha") {
            let _ = p.set(name, f64::from(alpha).clamp(d.min, d.max));
        }
    }
    let mut used = None;
    for d in m.table.iter().filter(|d| d.name.starts_with("log_") && d.name.contains("density") && matches!(d.kind, glints_methods::ParamKind::Float)) {
        let v = log_density.clamp(d.min, d.max);
        let _ = p.set(d.name, v);
        used = Some(v);
    }
    // A linear density per UV area (zirr2016's `density`, unit 1/UV²) follows the same value.
    for d in m.table.iter().filter(|d| d.name == "density" && d.unit == "1/UV²") {
        let v = log_density.exp().clamp(d.min, d.max);
        let _ = p.set(d.name, v);
        used = Some(v.ln());
    }
    // A hybrid (issue 24): the far method follows the near one just set (its density,
    // randomization and roughness; glints_methods::hybrid::rematch), and the band's density.
    if glints_methods::hybrid::is_hybrid(m) {
        let _ = glints_methods::hybrid::rematch(m, p, Some([alpha; 2]));
    }
    let mu = used.unwrap_or(log_density);
    let (lambda, factor) = match c.randomization {
        Randomization::None => (mu.exp(), 1.0),
        Randomization::LogNormal { param, mean } => {
            let s = p.get(param).unwrap_or(0.0);
            let lam = match mean {
                Some(f) => f(mu, s),
                None => (mu + 0.5 * s * s).exp(),
            };
            (lam, lam / mu.exp())
        }
        Randomization::Log4Levels { param, z_max } => {
            let f = log4_levels_factor(p.get(param).unwrap_or(0.0), z_max);
            (mu.exp() * f, f)
        }
    };
    let sigma = match c.flake_lobe {
        FlakeLobe::Const(s) => s,
        FlakeLobe::Param(name, k) => p.get(name).map(|v| v * k).unwrap_or(0.02),
    };
    Matched {
        source: "contract".into(),
        ndf: c.smooth.ndf(ndf),
        alpha: [alpha; 2],
        log_density_param: used,
        lambda,
        mean_factor: factor,
        lobe_sigma: sigma,
        note: c.reference_note.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lognormal_mean_and_level_factor() {
        // Without rounding and clamp the factor is exp((s ln 4)^2 / 2); rounding to whole
        // levels, averaged over the fractional level, adds the variance of a uniform rounding
        // error (1/12 level²): exp((s² + 1/12) (ln 4)² / 2). The clamp at 4 sigma matters at
        // s = 2, where the integrand peaks at z = a = s ln 4 = 2.77: E[e^(a clamp(z))] / e^(a²/2)
        // = Phi(4 - a) + P(z > 4) e^(4a - a²/2) = 0.890 + 0.044, i.e. 6.6 % less; nothing at s <= 1.
        let ln4 = 4f64.ln();
        for (s, cut) in [(0.5, 0.0), (1.0, 0.0), (2.0, 0.066)] {
            let f = log4_levels_factor(s, 4.0);
            let approx = ((s * s + 1.0 / 12.0) * ln4 * ln4 / 2.0).exp() * (1.0 - cut);
            assert!((f / approx - 1.0).abs() < 0.03, "s {s}: {f} vs {approx}");
        }
        assert_eq!(log4_levels_factor(0.0, 4.0), 1.0);
        // deliot2023 at its defaults (mu 16, s 2): E = exp(16 + 2) (clamps far away).
        let m = glints_methods::method("deliot2023").unwrap();
        let mut p = m.defaults();
        let r = matched(m, &mut p, 0.5, 1, 16.0);
        assert!((r.lambda / 18f64.exp() - 1.0).abs() < 1e-6, "{}", r.lambda);
        assert_eq!(r.source, "contract");
        // chermain2020: its alpha is the material's (the configuration's), Beckmann is forced.
        let c = glints_methods::method("chermain2020").unwrap();
        let mut pc = c.defaults();
        let rc = matched(c, &mut pc, 0.3, 0, 14.0);
        assert_eq!(rc.alpha, [0.3; 2]);
        assert_eq!(pc.get("log_density"), Some(14.0));
        assert_eq!(rc.ndf, 1);
    }
}
