//! The Markdown report: our figures beside the thesis's tables 4.1–4.5 (GTX 1660 Ti laptop,
//! Unity HDRP, whole frames: other hardware, other renderer), the SPEC §4 goals with met/missed
//! and the number, and the plots.

use crate::bench::{BenchFile, Record};
use crate::plot;
use crate::stats;
use anyhow::Result;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Thesis columns, in its order. A method sits under the column its contract names
/// (`thesis_column`); every `<id>:off` variant under "CustomLit off".
const THESIS_COLS: [&str; 7] = ["Lit", "CustomLit off", "Chermain", "Deliot", "Zirr", "Wang", "ours"];

/// Table 4.1 (scenario 1, ms). Its last row repeats 50.48 for five methods (flagged).
const T41: [(&str, [f64; 7]); 5] = [
    ("plane", [12.41, 16.29, 41.90, 49.95, 39.87, 19.33, 25.66]),
    ("cube", [8.85, 9.73, 15.06, 12.40, 12.03, 10.60, 10.97]),
    ("sphere", [8.63, 9.37, 19.70, 13.65, 12.09, 10.11, 11.09]),
    ("model", [8.60, 8.60, 13.50, 12.14, 11.70, 9.80, 10.50]),
    ("all", [12.41, 16.42, 50.48, 50.48, 50.48, 50.48, 50.48]),
];
/// Table 4.2 (scenario 2, ms).
const T42: [(&str, [f64; 7]); 5] = [
    ("plane", [13.68, 17.90, 107.66, 106.61, 84.74, 21.84, 44.07]),
    ("cube", [8.85, 9.83, 23.93, 14.87, 15.13, 10.71, 12.06]),
    ("sphere", [8.61, 9.36, 15.09, 13.51, 13.19, 10.17, 11.33]),
    ("model", [8.49, 9.01, 15.03, 12.22, 13.76, 9.83, 10.95]),
    ("all", [14.33, 20.55, 114.19, 98.65, 85.44, 22.08, 42.75]),
];
/// Table 4.3 (scenario 3, ms: avg, min, max, 1 % low, 0.1 % low), with the thesis's swapped
/// min/max columns put back (its "min" column holds the larger value).
const T43: [[f64; 5]; 7] = [
    [17.2, 14.1, 19.8, 20.2, 20.7],
    [17.5, 13.0, 21.1, 22.3, 22.8],
    [47.2, 28.6, 65.8, 67.1, 67.2],
    [48.1, 32.5, 66.2, 67.0, 67.0],
    [42.0, 26.7, 62.8, 65.2, 66.5],
    [18.5, 13.5, 23.7, 23.7, 106.8],
    [44.8, 32.4, 65.8, 67.0, 76.6],
];
/// Table 4.4 (scenario 3, FPS: avg, min, max, 1 % low, 0.1 % low), as printed.
const T44: [[f64; 5]; 7] = [
    [58.0, 50.5, 71.1, 49.4, 48.3],
    [57.1, 47.3, 76.6, 44.8, 43.8],
    [21.2, 15.2, 35.0, 14.9, 14.8],
    [20.8, 15.1, 30.8, 14.9, 14.9],
    [23.8, 15.9, 37.4, 15.3, 15.0],
    [54.0, 42.1, 74.3, 42.1, 9.2],
    [22.3, 15.2, 30.9, 14.9, 13.1],
];

/// Table 4.5 (scenario 3, kica2024, ms: avg, min, max, 1 % low, 0.1 % low; min/max put back):
/// procedural (runtime) noise, then the noise texture.
const T45: [[f64; 5]; 2] = [[44.8, 32.4, 65.8, 67.0, 76.6], [25.3, 19.5, 32.4, 35.2, 37.9]];

/// The registered method of a result's variant name (`<id>`, `<id>:off`, `<id>@<preset>`).
fn method_of(variant: &str) -> Option<&'static glints_methods::MethodInfo> {
    let id = variant.split(['@', ':']).next().unwrap_or(variant);
    glints_methods::method(id).ok()
}

/// SPEC §4's lighting-pass goal over `none` of a variant's method (scenario 1 plane, deferred;
/// `contract.speed.scenario1`). A preset variant is held to its method's goal.
pub fn lighting_goal(variant: &str) -> Option<f64> {
    method_of(variant).and_then(|m| m.contract.speed.scenario1)
}

fn thesis_col(method: &str) -> Option<usize> {
    if method.ends_with(":off") {
        return Some(1);
    }
    if method.contains('@') {
        return None;
    }
    let label = method_of(method)?.contract.thesis_column?;
    THESIS_COLS.iter().position(|c| *c == label)
}

fn f2(v: f64) -> String {
    if v.is_finite() { format!("{v:.3}") } else { "—".into() }
}

fn find<'a>(f: &'a BenchFile, kind: &str, scenario: &str, object: &str, method: &str, path: &str) -> Option<&'a Record> {
    f.results.iter().find(|r| r.kind == kind && r.scenario == scenario && r.object == object && r.method == method && r.path == path)
}

fn sweep_rec<'a>(f: &'a BenchFile, method: &str, path: &str, lights: usize) -> Option<&'a Record> {
    f.results.iter().find(|r| r.kind == "sweep" && r.method == method && r.path == path && r.lights == lights)
}

/// Distinct values in first-seen order.
fn distinct<'a>(it: impl Iterator<Item = &'a str>) -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    for s in it {
        if !v.iter().any(|x| x == s) {
            v.push(s.to_string());
        }
    }
    v
}

/// Pass the goal? A line with the number.
fn verdict(ok: bool) -> &'static str {
    if ok { "**met**" } else { "**missed**" }
}

/// Writes the report and its plots (PNG files beside it, named after it). Returns the plots.
pub fn write(f: &BenchFile, path: &Path) -> Result<Vec<PathBuf>> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("report").to_string();
    let mut plots = Vec::new();
    let mut md = String::new();
    let paths = distinct(f.results.iter().map(|r| r.path.as_str()));
    let methods = distinct(f.results.iter().map(|r| r.method.as_str()));
    let w = &mut md;
    writeln!(w, "# glints bench report\n")?;
    writeln!(w, "- adapter: **{}** (driver {}, backend {})", f.adapter.name, f.adapter.driver, f.adapter.backend)?;
    writeln!(w, "- size: {}x{}; date (UTC): {}; timing: {}", f.size[0], f.size[1], f.date, f.timing)?;
    for c in &f.commands {
        writeln!(w, "- command: `{c}`")?;
    }
    writeln!(w, "\nDefinitions: {}\n", f.definitions)?;
    let bench_variants: Vec<String> = glints_methods::methods().iter().flat_map(|m| m.contract.bench_variants.iter().map(move |b| format!("`{}@{}`: {}", m.id, b.preset, b.about))).collect();
    let bench_variants = if bench_variants.is_empty() { String::new() } else { format!(" ({})", bench_variants.join("; ")) };
    writeln!(w, "Variants: `none` = the plain material (thesis: Lit shader); `<id>:off` = that method's shader with glints off: its pipeline specialized with the constant `GLINTS_ON = false`, which leaves only the method's smooth lobe (thesis: CustomLit without glints); `<id>` = the method; `<id>@<preset>` = the method with that built-in preset{bench_variants}.\n")?;
    writeln!(w, "The thesis's figures are **other hardware** (GTX 1660 Ti laptop, Unity HDRP with ambient occlusion) and **whole frames** (CPU + GPU frame time); ours are GPU pass times of this renderer. Compare ratios within a column, not absolute numbers across them.\n")?;

    // ---- Goals ----
    writeln!(w, "## SPEC §4 goals\n")?;
    let gp = if paths.iter().any(|p| p == "deferred") { "deferred" } else { paths.first().map(String::as_str).unwrap_or("deferred") };
    if gp != "deferred" {
        writeln!(w, "(No deferred results in this file: the goals are evaluated on the `{gp}` path instead.)\n")?;
    }
    let none_id = glints_methods::baseline().id;
    let none1 = find(f, "scenario", "1", "plane", none_id, gp).map(|r| r.lighting_ms);
    writeln!(w, "### Lighting pass over `none`, scenario 1 plane, {gp}\n")?;
    writeln!(w, "| method | lighting ms | none ms | ratio | goal | result |\n|---|---|---|---|---|---|")?;
    for m in methods.iter().filter(|m| *m != none_id && !m.contains(':')) {
        // A preset variant `<id>@<preset>` is held to its method's goal.
        let goal = lighting_goal(m);
        let (l, ratio) = match (find(f, "scenario", "1", "plane", m, gp), none1) {
            (Some(r), Some(n)) => (r.lighting_ms, r.lighting_ms / n),
            _ => (f64::NAN, f64::NAN),
        };
        let res = match goal {
            Some(g) if ratio.is_finite() => format!("{} ({ratio:.2}× vs ≤ {g}×)", verdict(ratio <= g)),
            Some(_) => "not measured".into(),
            None => "no goal in SPEC §4".into(),
        };
        writeln!(w, "| {m} | {} | {} | {} | {} | {res} |", f2(l), f2(none1.unwrap_or(f64::NAN)), if ratio.is_finite() { format!("{ratio:.3}") } else { "—".into() }, goal.map(|g| format!("≤ {g}×")).unwrap_or("—".into()))?;
    }
    // Preset variants against their method's default (kica2024: noise texture vs runtime noise).
    let presets: Vec<&String> = methods.iter().filter(|m| m.contains('@')).collect();
    if !presets.is_empty() {
        writeln!(w, "\n### Preset variants vs the method's default preset, lighting pass, scenario 1 plane, {gp}\n")?;
        for m in glints_methods::methods() {
            for b in m.contract.bench_variants {
                writeln!(w, "`{0}@{1}` over `{0}`: {2}.", m.id, b.preset, b.about)?;
            }
        }
        writeln!(w)?;
        writeln!(w, "| variant | lighting ms | default ms | ratio |\n|---|---|---|---|")?;
        for m in presets {
            let base = m.split('@').next().unwrap_or(m);
            let (a, b) = (find(f, "scenario", "1", "plane", m, gp).map(|r| r.lighting_ms), find(f, "scenario", "1", "plane", base, gp).map(|r| r.lighting_ms));
            let ratio = match (a, b) {
                (Some(a), Some(b)) => a / b,
                _ => f64::NAN,
            };
            writeln!(w, "| {m} | {} | {} | {} |", f2(a.unwrap_or(f64::NAN)), f2(b.unwrap_or(f64::NAN)), f2(ratio))?;
        }
    }
    writeln!(w, "\n### Glints off costs what `none` costs (≤ 1.02×), lighting pass, scenario 1 plane, {gp}\n")?;
    writeln!(w, "| variant | lighting ms | none ms | ratio | result | worst ratio over all scenario 1/2 objects and paths |\n|---|---|---|---|---|---|")?;
    for m in methods.iter().filter(|m| m.ends_with(":off")) {
        let r = find(f, "scenario", "1", "plane", m, gp);
        let ratio = match (r, none1) {
            (Some(r), Some(n)) => r.lighting_ms / n,
            _ => f64::NAN,
        };
        let mut worst = (f64::NAN, String::new());
        for x in f.results.iter().filter(|x| x.kind == "scenario" && x.method == *m && x.scenario != "3") {
            if let Some(n) = find(f, "scenario", &x.scenario, &x.object, none_id, &x.path) {
                let q = x.lighting_ms / n.lighting_ms;
                if worst.0.is_nan() || q > worst.0 {
                    worst = (q, format!("{:.3} (scenario {} {} {})", q, x.scenario, x.object, x.path));
                }
            }
        }
        let res = if ratio.is_finite() { format!("{} ({ratio:.3}×)", verdict(ratio <= 1.02)) } else { "not measured".into() };
        writeln!(w, "| {m} | {} | {} | {} | {res} | {} |", f2(r.map(|r| r.lighting_ms).unwrap_or(f64::NAN)), f2(none1.unwrap_or(f64::NAN)), f2(ratio), worst.1)?;
    }
    // Extra lights.
    let sweep_n: Vec<usize> = {
        let mut v: Vec<usize> = f.results.iter().filter(|r| r.kind == "sweep").map(|r| r.lights).collect();
        v.sort();
        v.dedup();
        v
    };
    writeln!(w, "\n### Each extra light adds ≤ 50 % of the first light's glint cost (light-count sweep, {gp})\n")?;
    writeln!(w, "Glint cost g(n) = lighting ms of the method − lighting ms of `none`, both with n point lights over the plane. First light's glint cost = g(1); cost of an extra light = (g(N) − g(1)) / (N − 1) with N the largest count swept.\n")?;
    if sweep_n.len() >= 2 {
        let (n0, n1) = (sweep_n[0], *sweep_n.last().unwrap_or(&1));
        writeln!(w, "| method | g({n0}) ms | g({n1}) ms | per extra light ms | ratio to g({n0}) | result |\n|---|---|---|---|---|---|")?;
        for m in methods.iter().filter(|m| *m != none_id && !m.contains(':')) {
            let g = |n: usize| match (sweep_rec(f, m, gp, n), sweep_rec(f, none_id, gp, n)) {
                (Some(a), Some(b)) => a.lighting_ms - b.lighting_ms,
                _ => f64::NAN,
            };
            let (g0, g1) = (g(n0), g(n1));
            let per = (g1 - g0) / (n1 - n0) as f64;
            let q = per / g0;
            let res = if !q.is_finite() {
                "not measured".into()
            } else if g0 <= 0.0 {
                "undetermined (g(1) ≤ 0: the first light's glint cost is below the timer's noise)".into()
            } else {
                format!("{} ({:.0} % of the first light's)", verdict(q <= 0.5), 100.0 * q)
            };
            writeln!(w, "| {m} | {} | {} | {} | {} | {res} |", f2(g0), f2(g1), f2(per), f2(q))?;
        }
    } else {
        writeln!(w, "Not measured (run `--scenario sweep`).")?;
    }
    // Scenario 3.
    // The scenario-3 goals of the methods that have one (`contract.speed.scenario3`).
    let goals3: Vec<String> = glints_methods::methods().iter().filter_map(|m| m.contract.speed.scenario3.map(|g| format!("{} lighting ≤ {g}× `none`'s", m.id))).collect();
    let goals3 = if goals3.is_empty() { "no lighting goal".to_string() } else { goals3.join(", ") };
    writeln!(w, "\n### Scenario 3: {goals3}; two runs agree within 10 % for ≥ 99.9 % of frames ({gp})\n")?;
    if !f.results.iter().any(|r| r.scenario == "3" && r.path == gp) {
        writeln!(w, "Not measured (run `--scenario 3,repeat`).")?;
    } else {
        writeln!(w, "| method | lighting ms | ratio to none | frames within 10 % (run 1 vs repeat) | result |\n|---|---|---|---|---|")?;
    }
    let none3 = find(f, "scenario", "3", "night", none_id, gp).map(|r| r.lighting_ms);
    for m in methods.iter().filter(|m| !m.ends_with(":off")) {
        let Some(r1) = find(f, "scenario", "3", "night", m, gp) else { continue };
        let ratio = none3.map(|n| r1.lighting_ms / n).unwrap_or(f64::NAN);
        let agree = find(f, "repeat", "3", "night", m, gp).map(|r2| stats::agreement(&r1.series_ms, &r2.series_ms, 0.10)).unwrap_or(f64::NAN);
        let goal3 = if m.contains('@') { None } else { method_of(m).and_then(|x| x.contract.speed.scenario3) };
        let res = if let Some(g3) = goal3 {
            let a = if ratio.is_finite() { format!("ratio {} ({ratio:.2}× vs ≤ {g3}×)", verdict(ratio <= g3)) } else { "ratio not measured".into() };
            let b = if agree.is_finite() { format!("agreement {} ({:.1} %)", verdict(agree >= 0.999), 100.0 * agree) } else { "agreement not measured".into() };
            format!("{a}; {b}")
        } else {
            "— (no scenario-3 goal)".into()
        };
        writeln!(w, "| {m} | {} | {} | {} | {res} |", f2(r1.lighting_ms), f2(ratio), if agree.is_finite() { format!("{:.1} %", 100.0 * agree) } else { "—".into() })?;
    }
    writeln!(w, "\nPrecomputed data ≤ 4 MiB per method: not measured by `glints bench` (see `glints lut`).\n")?;

    // ---- Tables 4.1, 4.2 ----
    for (sc, table, name) in [("1", &T41, "4.1"), ("2", &T42, "4.2")] {
        for p in &paths {
            let vs: Vec<&String> = methods.iter().filter(|m| f.results.iter().any(|r| r.scenario == sc && r.method == **m && r.path == *p)).collect();
            if vs.is_empty() {
                continue;
            }
            writeln!(w, "## Table {name} — scenario {sc}, {p} path: frame ms, ours (thesis, other hardware, whole frame)\n")?;
            writeln!(w, "| object | {} |\n|---|{}", vs.iter().map(|v| v.as_str()).collect::<Vec<_>>().join(" | "), "---|".repeat(vs.len()))?;
            for (obj, th) in table.iter() {
                let cells: Vec<String> = vs
                    .iter()
                    .map(|m| {
                        let ours = find(f, "scenario", sc, obj, m, p).map(|r| f2(r.frame_ms.median)).unwrap_or("—".into());
                        let flag = if sc == "1" && *obj == "all" && thesis_col(m).is_some_and(|c| c >= 2) { "*" } else { "" };
                        match thesis_col(m) {
                            Some(c) => format!("{ours} ({}{flag})", th[c]),
                            None => ours,
                        }
                    })
                    .collect();
                writeln!(w, "| {obj} | {} |", cells.join(" | "))?;
            }
            if sc == "1" {
                writeln!(w, "\n\\* The thesis's table 4.1 repeats one value (50.48) for all five glint methods in this row; treat it as unreliable.")?;
            }
            writeln!(w, "\nLighting pass (`{}`) median ms, ours only:\n", if p == "deferred" { "lighting" } else { "forward" })?;
            writeln!(w, "| object | {} |\n|---|{}", vs.iter().map(|v| v.as_str()).collect::<Vec<_>>().join(" | "), "---|".repeat(vs.len()))?;
            for obj in crate::scenarios::OBJECTS {
                let cells: Vec<String> = vs.iter().map(|m| find(f, "scenario", sc, obj, m, p).map(|r| f2(r.lighting_ms)).unwrap_or("—".into())).collect();
                writeln!(w, "| {obj} | {} |", cells.join(" | "))?;
            }
            let file = format!("{stem}-s{sc}-{p}.png");
            let groups: Vec<String> = crate::scenarios::OBJECTS.iter().map(|s| s.to_string()).collect();
            let series: Vec<String> = vs.iter().map(|s| s.to_string()).collect();
            let values: Vec<Vec<Option<f64>>> = vs.iter().map(|m| groups.iter().map(|o| find(f, "scenario", sc, o, m, p).map(|r| r.lighting_ms)).collect()).collect();
            plot::bars(&dir.join(&file), &format!("Scenario {sc}, {p}: lighting pass median (ms), {}x{}, {}", f.size[0], f.size[1], f.adapter.name), "ms", &groups, &series, &values)?;
            plots.push(dir.join(&file));
            writeln!(w, "\n![scenario {sc} {p}]({file})\n")?;
        }
    }

    // ---- Tables 4.3, 4.4 ----
    for p in &paths {
        let recs: Vec<&Record> = f.results.iter().filter(|r| r.kind == "scenario" && r.scenario == "3" && r.path == *p).collect();
        if recs.is_empty() {
            continue;
        }
        writeln!(w, "## Tables 4.3 / 4.4 — scenario 3 (night scene), {p} path\n")?;
        writeln!(w, "Ours: {} frames at a fixed step over the 31 s camera loop. Thesis (other hardware, whole frames) in parentheses; its table 4.3 has min and max swapped, put back here.\n", recs[0].frames)?;
        for (unit, fps) in [("ms", false), ("FPS", true)] {
            writeln!(w, "| method | avg {unit} | min {unit} | max {unit} | 1 % low {unit} | 0.1 % low {unit} | lighting ms |\n|---|---|---|---|---|---|---|")?;
            for r in &recs {
                let s = if fps { r.frame_fps } else { r.frame_ms };
                let th = thesis_col(&r.method).map(|c| if fps { T44[c] } else { T43[c] });
                let cell = |i: usize, v: f64| match th {
                    Some(t) => format!("{} ({})", f2(v), t[i]),
                    None => f2(v),
                };
                writeln!(w, "| {} | {} | {} | {} | {} | {} | {} |", r.method, cell(0, s.avg), cell(1, s.min), cell(2, s.max), cell(3, s.low1), cell(4, s.low01), f2(r.lighting_ms))?;
            }
            writeln!(w)?;
        }
        let file = format!("{stem}-s3-series-{p}.png");
        let mut series = Vec::new();
        for r in &recs {
            series.push((r.method.clone(), r.series_ms.iter().enumerate().map(|(i, v)| (i as f64, *v)).collect::<Vec<_>>()));
            if let Some(r2) = find(f, "repeat", "3", "night", &r.method, p) {
                series.push((format!("{} (repeat)", r.method), r2.series_ms.iter().enumerate().map(|(i, v)| (i as f64, *v)).collect()));
            }
        }
        plot::lines(&dir.join(&file), &format!("Scenario 3, {p}: frame time per frame (ms), {}x{}", f.size[0], f.size[1]), "frame (fixed time step over the 31 s loop)", "ms", &series, false)?;
        plots.push(dir.join(&file));
        writeln!(w, "![scenario 3 frame times {p}]({file})\n")?;
    }

    // ---- Table 4.5: a method's bench variant that the thesis compared (`thesis_table`) ----
    for (m, b) in glints_methods::methods().iter().flat_map(|m| m.contract.bench_variants.iter().map(move |b| (m, b))).filter(|(_, b)| b.thesis_table == Some("4.5")) {
        let (id, var) = (m.id, format!("{}@{}", m.id, b.preset));
        writeln!(w, "## Table 4.5 — {id}, default vs. `{var}` ({})\n", b.about)?;
        writeln!(w, "Scenario 3 (night scene), `{id}` (its default preset) against `{var}`. Thesis (other hardware, whole frames, min/max put back) in parentheses.\n")?;
        let mut any45 = false;
        for p in &paths {
            let rt = find(f, "scenario", "3", "night", id, p);
            let tx = find(f, "scenario", "3", "night", &var, p);
            if rt.is_none() && tx.is_none() {
                continue;
            }
            any45 = true;
            writeln!(w, "{p} path:\n\n| variant | avg ms | min ms | max ms | 1 % low ms | 0.1 % low ms | lighting ms |\n|---|---|---|---|---|---|---|")?;
            for (label, r, th) in [(format!("default ({id})"), rt, T45[0]), (format!("{} ({var})", b.preset), tx, T45[1])] {
                match r {
                    Some(r) => {
                        let s = r.frame_ms;
                        writeln!(w, "| {label} | {} ({}) | {} ({}) | {} ({}) | {} ({}) | {} ({}) | {} |", f2(s.avg), th[0], f2(s.min), th[1], f2(s.max), th[2], f2(s.low1), th[3], f2(s.low01), th[4], f2(r.lighting_ms))?;
                    }
                    None => writeln!(w, "| {label} | not measured ({}) | ({}) | ({}) | ({}) | ({}) | — |", th[0], th[1], th[2], th[3], th[4])?,
                }
            }
            if let (Some(a), Some(bb)) = (rt, tx) {
                writeln!(w, "\nLighting pass, `{var}` over `{id}`: {:.2}× (thesis, whole frames: {:.2}×).", bb.lighting_ms / a.lighting_ms, T45[1][0] / T45[0][0])?;
            }
            writeln!(w)?;
        }
        if !any45 {
            writeln!(w, "Not measured in this run (scenario 3 with `{id}` and `{var}`).\n")?;
        }
    }

    breakdown(w, f, &paths, &methods)?;
    light_lists(w, f, &paths)?;

    // ---- Sweep ----
    for p in &paths {
        let ms: Vec<&String> = methods.iter().filter(|m| f.results.iter().any(|r| r.kind == "sweep" && r.method == **m && r.path == *p)).collect();
        if ms.is_empty() {
            continue;
        }
        writeln!(w, "## Light-count sweep, {p} path: lighting pass median ms (point lights over the plane)\n")?;
        writeln!(w, "| lights | {} |\n|---|{}", ms.iter().map(|v| v.as_str()).collect::<Vec<_>>().join(" | "), "---|".repeat(ms.len()))?;
        for n in &sweep_n {
            let cells: Vec<String> = ms.iter().map(|m| sweep_rec(f, m, p, *n).map(|r| f2(r.lighting_ms)).unwrap_or("—".into())).collect();
            writeln!(w, "| {n} | {} |", cells.join(" | "))?;
        }
        let file = format!("{stem}-lights-{p}.png");
        let series: Vec<(String, Vec<(f64, f64)>)> = ms.iter().map(|m| (m.to_string(), sweep_n.iter().filter_map(|n| sweep_rec(f, m, p, *n).map(|r| (*n as f64, r.lighting_ms))).collect())).collect();
        plot::lines(&dir.join(&file), &format!("Lighting pass vs. light count, {p} (ms), {}x{}", f.size[0], f.size[1]), "point lights (log2 axis)", "ms", &series, true)?;
        plots.push(dir.join(&file));
        writeln!(w, "\n![cost vs light count {p}]({file})\n")?;
    }
    glints_render::output::write_bytes_atomic(path, md.as_bytes())?;
    Ok(plots)
}

/// Least-squares slope of y over x (NaN with fewer than 2 distinct x).
fn slope(pts: &[(f64, f64)]) -> f64 {
    let n = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    if pts.len() < 2 || sxx <= 0.0 {
        return f64::NAN;
    }
    pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / sxx
}

fn mb(bytes: u64) -> String {
    format!("{:.1}", bytes as f64 / 1e6)
}

/// `glints bench --breakdown`: where the time goes, per method and path.
fn breakdown(w: &mut String, f: &BenchFile, paths: &[String], methods: &[String]) -> Result<()> {
    let ids: Vec<&str> = methods.iter().filter_map(|m| m.strip_suffix(":prepare")).collect();
    if ids.is_empty() {
        return Ok(());
    }
    for p in paths {
        writeln!(w, "## Breakdown — where the time goes, {p} path (lighting pass median ms)
")?;
        writeln!(
            w,
            "Scenario 1 plane (1 light): full = `<id>`, off = `<id>:off` (the smooth lobe only), prepare-only = `<id>:prepare` (the method's prepare stage in full, the light shaded by the smooth lobe; its image is the glints-off image). **prepare** = prepare-only − off: the prepare stage. **eval (1 light)** = full − prepare-only. **per light** = the light-count sweep's least-squares slope of full − prepare-only over the light count: what each light's eval costs. Memory: the visibility buffer (deferred, 4 B per pixel) and the method's precomputed textures, as allocated.\n"
        )?;
        writeln!(w, "| method | full ms | off ms | prepare-only ms | prepare ms | eval (1 light) ms | per light ms | visibility MB | method textures MB |\n|---|---|---|---|---|---|---|---|---|")?;
        for id in &ids {
            let get = |m: &str| find(f, "scenario", "1", "plane", m, p);
            let (full, off, prep) = (get(id), get(&format!("{id}:off")), get(&format!("{id}:prepare")));
            let ms = |r: Option<&Record>| r.map(|r| r.lighting_ms).unwrap_or(f64::NAN);
            let pts: Vec<(f64, f64)> = f
                .results
                .iter()
                .filter(|r| r.kind == "sweep" && r.path == *p && r.method == *id)
                .filter_map(|r| sweep_rec(f, &format!("{id}:prepare"), p, r.lights).map(|q| (r.lights as f64, r.lighting_ms - q.lighting_ms)))
                .collect();
            let mem = full.or(prep).and_then(|r| r.memory);
            writeln!(
                w,
                "| {id} | {} | {} | {} | {} | {} | {} | {} | {} |",
                f2(ms(full)),
                f2(ms(off)),
                f2(ms(prep)),
                f2(ms(prep) - ms(off)),
                f2(ms(full) - ms(prep)),
                f2(slope(&pts)),
                mem.map(|m| mb(m.visibility)).unwrap_or("—".into()),
                mem.map(|m| mb(m.method_textures)).unwrap_or("—".into())
            )?;
        }
        writeln!(w)?;
    }
    Ok(())
}

/// Light-list statistics (every record carries them; the `none` records are shown: lists do not
/// depend on the method).
fn light_lists(w: &mut String, f: &BenchFile, paths: &[String]) -> Result<()> {
    for p in paths {
        let recs: Vec<&Record> = f.results.iter().filter(|r| r.path == *p && r.method == glints_methods::baseline().id && r.kind != "repeat" && r.light_stats.is_some()).collect();
        if recs.is_empty() {
            continue;
        }
        writeln!(w, "## Light lists, {p} path\n")?;
        writeln!(w, "Per 16×16 culling tile and per covered pixel (the list of the pixel's tile: the loop the shading runs). \"before\" = the tile frustum's side planes only (no depth bounds, no spot cones); \"now\" = this renderer's lists (spot cones, and on the deferred path the tiles' depth bounds); \"reaching\" = lights with non-zero irradiance at the pixel's point; \"tightest\" = lights reaching at least one pixel of the tile.\n")?;
        writeln!(w, "| configuration | lights | per tile before | per tile now | per pixel before | per pixel now | reaching per pixel | tightest per tile |\n|---|---|---|---|---|---|---|---|")?;
        for r in recs {
            let Some(s) = r.light_stats else { continue };
            let what = if r.kind == "sweep" { format!("sweep {}", r.lights) } else { format!("scenario {} {}", r.scenario, r.object) };
            writeln!(
                w,
                "| {what} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
                r.lights, s.frustum_per_tile, s.per_tile, s.frustum_per_pixel, s.per_pixel, s.reaching_per_pixel, s.reaching_per_tile
            )?;
        }
        writeln!(w)?;
    }
    Ok(())
}

#[cfg(test)]
mod breakdown_tests {
    #[test]
    fn slope_is_the_least_squares_fit() {
        // y = 2x + 1 with noise that cancels: slope 2; one point or one x: undefined.
        assert_eq!(super::slope(&[(1.0, 3.5), (3.0, 6.5), (5.0, 10.5), (7.0, 15.5)]), 2.0);
        assert!(super::slope(&[(1.0, 2.0)]).is_nan());
        assert!(super::slope(&[(2.0, 1.0), (2.0, 5.0)]).is_nan());
    }
}
