//! `glints quality` end to end at a tiny size on the test adapter (lavapipe in CI): the JSON
//! holds every metric for every registered method, finite, and the report, grids and plots
//! are written. Usage errors come before any GPU work.

use std::process::Command;

fn glints(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_glints")).args(args).env("GLINTS_BACKEND", "vulkan").output().expect("run glints")
}

/// Every numeric metric of a result (the names of `MethodResult` in glints-eval quality/mod.rs).
const METRICS: &[&str] = &[
    "energy_point", "energy_directional", "ref_energy_point", "ref_energy_directional",
    "contrast", "ref_contrast", "contrast_ratio", "glints_per_uv", "ref_glints_per_uv", "glint_ratio",
    "flicker", "ref_flicker", "flicker_ratio", "flicker_sphere", "ref_flicker_sphere",
    "flicker_model", "ref_flicker_model", "flicker_normal_map", "ref_flicker_normal_map", "zoom_jump", "ref_zoom_jump", "zoom_ratio",
    "periodicity", "ref_periodicity", "seam", "ref_seam", "seam_ratio", "nonfinite", "negative", "nonfinite_inputs",
    "top_energy", "ref_top_energy", "peak_to_smooth", "ref_peak_to_smooth", "hl_p99", "ref_hl_p99", "hl_p999", "ref_hl_p999",
];

#[test]
fn quality_runs_end_to_end_with_every_metric_finite() {
    let dir = std::env::temp_dir().join(format!("glints-quality-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let json = dir.join("q.json");
    let report = dir.join("q.md");
    // log density 6: sparse enough that every reference shows glints at 40x40 (so every ratio
    // to the reference is defined), and cheap for the reference on a software adapter.
    let o = glints(&[
        "quality", "--size", "40x40", "--nonfinite-inputs", "20000", "--log-density", "6", "--orbit-frames", "3", "--zoom-frames", "3",
        "--set", "deliot2023.density_randomization=1.5",
        "--json", json.to_str().unwrap(), "--report", report.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "glints quality failed:\n{err}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(!v["adapter"]["name"].as_str().unwrap().is_empty());
    let results = v["results"].as_array().unwrap();
    let ids: Vec<&str> = results.iter().map(|r| r["method"].as_str().unwrap()).collect();
    // Iterates over the registry: every registered method is measured.
    for m in glints_ids() {
        assert!(ids.contains(&m.as_str()), "method {m} missing from {ids:?}");
    }
    for r in results {
        for k in METRICS {
            let x = r[k].as_f64().unwrap_or_else(|| panic!("{}: {k} is {} (not a finite number)", r["method"], r[k]));
            assert!(x.is_finite(), "{}: {k} = {x}", r["method"]);
        }
        // The curved orbits' ratios are undefined (null) exactly where the reference does not
        // change at all at this tiny size (no flake there): then the method's value is checked
        // above, else the ratio must be finite.
        for (ratio, reference) in [("flicker_sphere_ratio", "ref_flicker_sphere"), ("flicker_model_ratio", "ref_flicker_model")] {
            if r[reference].as_f64() != Some(0.0) {
                let x = r[ratio].as_f64().unwrap_or_else(|| panic!("{}: {ratio} is {} with a changing reference", r["method"], r[ratio]));
                assert!(x.is_finite(), "{}: {ratio} = {x}", r["method"]);
            }
        }
        assert_eq!(r["nonfinite"].as_u64(), Some(0), "{}: non-finite outputs", r["method"]);
        assert!(r["nonfinite_inputs"].as_u64().unwrap() >= 20000);
        assert_eq!(r["zoom_series"].as_array().unwrap().len(), 3);
        assert_eq!(r["zoom_contrast_series"].as_array().unwrap().len(), 3);
        // --set reaches the method (and its matched reference: mean density e^(6 + 1.5²/2)).
        if r["method"] == "deliot2023" {
            let p = r["params"].as_array().unwrap();
            assert!(p.iter().any(|kv| kv[0] == "density_randomization" && kv[1].as_f64() == Some(1.5)), "--set not applied: {p:?}");
        }
        assert!(dir.join(r["grid"].as_str().unwrap()).exists());
        // `none` is the smooth BRDF itself: energy 1 (the same records feed the CPU smooth BRDF).
        if r["method"] == "none" {
            assert!((r["energy_point"].as_f64().unwrap() - 1.0).abs() < 1e-3);
            assert!(r["contrast"].as_f64().unwrap() < 1e-3);
            // ... its brightest pixel is the smooth lobe's peak, and L/S = 1 everywhere.
            for k in ["peak_to_smooth", "hl_p99", "hl_p999"] {
                assert!((r[k].as_f64().unwrap() - 1.0).abs() < 1e-3, "none: {k} = {}", r[k]);
            }
        }
    }
    let md = std::fs::read_to_string(&report).unwrap();
    assert!(md.contains("goal ≤ 1.2") && md.contains(v["adapter"]["name"].as_str().unwrap()));
    assert!(md.contains("energy in brightest 0.01 %"), "the outlier table is missing from the report");
    for p in ["q-ratios.png", "q-energy.png", "q-zoom.png"] {
        assert!(dir.join(p).exists(), "{p} not written");
    }
}

/// The registered ids, from `glints methods` (first word of each unindented `<id> — <title>`
/// line; the closing paragraph on hybrids is not a method).
fn glints_ids() -> Vec<String> {
    let o = glints(&["methods"]);
    String::from_utf8_lossy(&o.stdout).lines().filter(|l| !l.starts_with(' ') && l.contains(" — ")).filter_map(|l| l.split_whitespace().next().map(String::from)).collect()
}

#[test]
fn quality_usage_errors_name_the_input() {
    for (args, needle) in [
        (vec!["quality", "--size", "0x4"], "--size"),
        (vec!["quality", "--methods", "nope"], "unknown method `nope`"),
        (vec!["quality", "--log-density", "50"], "--log-density 50"),
        (vec!["quality", "--nonfinite-inputs", "0"], "--nonfinite-inputs 0"),
        (vec!["quality", "--methods", "deliot2023", "--set", "deliot2023.nope=1"], "no such parameter"),
        (vec!["quality", "--methods", "deliot2023", "--set", "deliot2023.density_randomization=9"], "outside its range"),
        (vec!["quality", "--methods", "zirr2016", "--set", "deliot2023.density_randomization=0"], "not measured in this run"),
        (vec!["quality", "--methods", "deliot2023", "--set", "density_randomization"], "METHOD.PARAM=VALUE"),
    ] {
        let o = glints(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(needle) && !err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn quality_env_only_measures_method_and_reference_under_each_environment() {
    // `glints quality --env ... --env-only` (issue 21) end to end at 32x32: one result per
    // method and environment with every energy and flicker finite, `none`'s glints the same as
    // its smooth lobe (energy over its split sum exactly 1), no sun flakes where there is no
    // sun, and the report's table. Bad specs are refused before any GPU work.
    let dir = std::env::temp_dir().join(format!("glints-quality-env-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let json = dir.join("q.json");
    let report = dir.join("q.md");
    for (bad, says) in [(&["--env", "beach"][..], "--env `beach`"), (&["--env", "sky@40"][..], "--env `sky@40`"), (&["--env-only"][..], "--env-only")] {
        let mut args = vec!["quality", "--methods", "none"];
        args.extend_from_slice(bad);
        let o = glints(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(says), "{bad:?}: {err}");
    }
    let o = glints(&["quality", "--methods", "deliot2023,none", "--env", "sky,sky-nosun", "--env-only", "--size", "32x32", "--orbit-frames", "2", "--json", json.to_str().unwrap(), "--report", report.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "glints quality --env-only failed:\n{err}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let env = v["env"].as_array().unwrap();
    assert_eq!(env.len(), 4, "{env:?}");
    for e in env {
        for k in ["energy", "energy_vs_smooth_lobe", "smooth_lobe_vs_exact", "ref_energy", "flicker", "ref_flicker", "ref_sun_flakes_per_pixel"] {
            let x = e[k].as_f64().unwrap_or_else(|| panic!("{} {}: {k} is {}", e["method"], e["env"], e[k]));
            assert!(x.is_finite() && x >= 0.0, "{} {}: {k} = {x}", e["method"], e["env"]);
        }
        assert!((e["ref_energy"].as_f64().unwrap() - 1.0).abs() < 0.3, "{e}");
        if e["method"] == "none" {
            assert_eq!(e["energy_vs_smooth_lobe"].as_f64(), Some(1.0), "{e}");
        }
        if e["env"] == "sky-nosun" {
            assert_eq!(e["ref_sun_flakes_per_pixel"].as_f64(), Some(0.0), "{e}");
        }
    }
    let md = std::fs::read_to_string(&report).unwrap();
    assert!(md.contains("## Under environments") && md.contains("| deliot2023 | sky |"), "{md}");
    let _ = std::fs::remove_dir_all(&dir);
}
