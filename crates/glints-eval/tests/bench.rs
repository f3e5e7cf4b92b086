//! `glints bench` end to end on whatever adapter is found (CI: Mesa lavapipe with
//! GLINTS_BACKEND=vulkan), at tiny sizes and few frames: the shape of the JSON, resuming, the
//! report. Timings are not checked (they are not performance tests).

use clap::Parser;
use glints_eval::bench::{BenchArgs, BenchFile, read_sidecar, sidecar};
use glints_eval::scenarios::{OBJECTS, SWEEP_LIGHTS, Variant};
use glints_render::{Gpu, GpuOptions, Renderer};
use std::collections::BTreeSet;
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Parser)]
struct Cli {
    #[command(flatten)]
    a: BenchArgs,
}

fn args(line: &str) -> BenchArgs {
    Cli::parse_from(std::iter::once("bench").chain(line.split_whitespace())).a
}

fn renderer() -> Renderer {
    let gpu = Gpu::new(&GpuOptions::default()).expect("a GPU adapter (CI: lavapipe with GLINTS_BACKEND=vulkan)");
    Renderer::new(Arc::new(gpu)).expect("renderer")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("glints-eval-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn all_scenarios_one_record_per_configuration() {
    let d = tmp("all");
    let json = d.join("b.json");
    let report = d.join("report.md");
    let line = format!("--scenario all --size 160x90 --frames 3 --warmup 1 --path both --json {} --report {}", json.display(), report.display());
    let r = renderer();
    let s = glints_eval::run(Some(&r), &args(&line), &format!("glints bench {line}")).unwrap();
    assert!(!s.stopped);
    let f: BenchFile = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    // Header.
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    for k in ["name", "driver", "backend"] {
        assert!(v["adapter"][k].is_string(), "adapter.{k}");
    }
    assert_eq!(v["size"], serde_json::json!([160, 90]));
    assert!(v["date"].as_str().unwrap().starts_with("20"));
    assert!(v["command"].as_str().unwrap().contains("--scenario all"));
    // Expected configurations: every variant x scenario x object x path, plus sweep and repeat.
    let all: Vec<String> = Variant::all().iter().map(Variant::name).collect();
    let on: Vec<String> = all.iter().filter(|m| !m.ends_with(":off")).cloned().collect();
    assert!(all.len() >= 3, "none plus at least one method with its off variant");
    let mut want = BTreeSet::new();
    for p in ["forward", "deferred"] {
        for m in &all {
            for sc in ["1", "2"] {
                for o in OBJECTS {
                    want.insert(format!("scenario|{sc}|{o}|{m}|{p}"));
                }
            }
            want.insert(format!("scenario|3|night|{m}|{p}"));
        }
        // Scenario 3 also runs the hybrids `<near>+<far>` (issue 24), only there.
        for v in glints_eval::scenarios::hybrid_variants().unwrap() {
            want.insert(format!("scenario|3|night|{}|{p}", v.name()));
        }
        for m in &on {
            for n in SWEEP_LIGHTS {
                want.insert(format!("sweep|sweep|plane|{m}|{p}|{n}"));
            }
            want.insert(format!("repeat|3|night|{m}|{p}"));
        }
    }
    let got: Vec<String> = f
        .results
        .iter()
        .map(|r| if r.kind == "sweep" { format!("{}|{}|{}|{}|{}|{}", r.kind, r.scenario, r.object, r.method, r.path, r.lights) } else { format!("{}|{}|{}|{}|{}", r.kind, r.scenario, r.object, r.method, r.path) })
        .collect();
    let got_set: BTreeSet<String> = got.iter().cloned().collect();
    assert_eq!(got.len(), got_set.len(), "a configuration appears twice");
    assert_eq!(got_set, want);
    assert_eq!(s.rendered, want.len());
    // Records: the lighting pass is there and is the median; stats are ordered; lights counted.
    for r in &f.results {
        let lp = if r.path == "deferred" { "lighting" } else { "forward" };
        let p = r.passes.get(lp).unwrap_or_else(|| panic!("{} has no pass {lp}: {:?}", r.key(), r.passes.keys()));
        assert_eq!(p.median_ms, r.lighting_ms);
        assert!(p.p99_ms >= p.median_ms);
        let fm = r.frame_ms;
        assert!(fm.min <= fm.median && fm.median <= fm.max && fm.min <= fm.avg && fm.avg <= fm.max && fm.low01 >= fm.low1 - 1e-12, "{}: {fm:?}", r.key());
        assert_eq!(r.frames, 3);
        let lights = match (r.kind.as_str(), r.scenario.as_str()) {
            ("sweep", _) => r.lights,
            (_, "1") => 1,
            (_, "2") => 3,
            _ => 135,
        };
        assert_eq!(r.lights, lights, "{}", r.key());
        assert_eq!(r.series_ms.len(), if r.scenario == "3" { 3 } else { 0 });
    }
    // Report and plots.
    let md = std::fs::read_to_string(&report).unwrap();
    assert!(md.contains("Table 4.1") && md.contains("Tables 4.3 / 4.4") && md.contains("SPEC §4 goals"));
    // Table 4.5 is filled from the scenario-3 records of kica2024 and kica2024@texture (both
    // paths ran here), with the texture-over-runtime ratio: a report that left it unfilled fails.
    let t45 = &md[md.find("## Table 4.5").expect("Table 4.5 section")..];
    let t45 = &t45[..t45[3..].find("\n## ").map_or(t45.len(), |i| i + 3)];
    assert!(t45.contains("| default (kica2024) | ") && t45.contains("| texture (kica2024@texture) | "), "{t45}");
    assert!(!t45.contains("not measured"), "{t45}");
    assert_eq!(t45.matches("`kica2024@texture` over `kica2024`").count(), 2, "one ratio per path: {t45}");
    for png in ["report-s1-deferred.png", "report-s2-forward.png", "report-s3-series-deferred.png", "report-lights-forward.png"] {
        assert!(md.contains(png), "{png} not linked");
        let img = image::open(d.join(png)).unwrap_or_else(|e| panic!("{png}: {e}"));
        assert!(img.width() > 100);
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn resume_skips_finished_configurations() {
    let d = tmp("resume");
    let json = d.join("r.json");
    let base = format!("--scenario 1 --size 64x36 --frames 1 --warmup 0 --path forward --methods none,{} --json {}", glints_methods::methods().last().unwrap().id, json.display());
    let r = renderer();
    // An interrupted run: 4 of the 10 configurations finish.
    let s = glints_eval::run(Some(&r), &args(&format!("{base} --stop-after 4")), "first").unwrap();
    assert!(s.stopped);
    assert_eq!((s.planned, s.rendered), (10, 4));
    assert!(!json.exists(), "an interrupted run writes no merged file");
    let side = sidecar(&json);
    let before = std::fs::read_to_string(&side).unwrap();
    assert_eq!(read_sidecar(&side).unwrap().1.len(), 4);
    // Resume: only the 6 missing ones are rendered; the finished lines stay as they were.
    let s = glints_eval::run(Some(&r), &args(&format!("{base} --resume")), "second").unwrap();
    assert_eq!((s.skipped, s.rendered), (4, 6));
    let after = std::fs::read_to_string(&side).unwrap();
    assert!(after.starts_with(&before));
    let f: BenchFile = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(f.results.len(), 10);
    assert_eq!(f.commands, vec!["first".to_string(), "second".to_string()]);
    // Resuming a finished run renders nothing; a run without --resume starts over.
    let s = glints_eval::run(Some(&r), &args(&format!("{base} --resume")), "third").unwrap();
    assert_eq!((s.skipped, s.rendered), (10, 0));
    let s = glints_eval::run(Some(&r), &args(&base), "fourth").unwrap();
    assert_eq!((s.skipped, s.rendered), (0, 10));
    // A resumed file of another size is refused.
    let e = glints_eval::run(Some(&r), &args(&format!("{} --resume", base.replace("64x36", "32x18"))), "fifth").unwrap_err();
    assert!(e.to_string().contains("--resume"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn plan_rejects_bad_options() {
    for bad in ["--scenario 4", "--path sideways", "--methods nosuch", "--frames 0"] {
        assert!(glints_eval::bench::plan(&args(bad)).is_err(), "{bad}");
    }
    let p = glints_eval::bench::plan(&args("--scenario 1 --path deferred --methods none")).unwrap();
    assert_eq!(p.len(), OBJECTS.len());
}

#[test]
fn breakdown_records_and_table_for_every_method() {
    // --breakdown adds `<id>:off` and `<id>:prepare` beside every method; each record carries
    // its light-list statistics and memory; the report's breakdown table has a row per method
    // with the prepare stage and the eval filled in. (Timings on a CPU adapter are noise: only
    // the structure is checked; that the prepare-only pipeline shades the smooth lobe is
    // glints-render's `prepare_only_renders_the_glints_off_image`.)
    let d = tmp("breakdown");
    let json = d.join("b.json");
    let report = d.join("report.md");
    let (w, h) = (32u32, 18u32);
    let line = format!("--scenario 1 --size {w}x{h} --frames 1 --warmup 0 --path deferred --breakdown --json {} --report {}", json.display(), report.display());
    let r = renderer();
    glints_eval::run(Some(&r), &args(&line), &format!("glints bench {line}")).unwrap();
    let f: BenchFile = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let md = std::fs::read_to_string(&report).unwrap();
    let table = &md[md.find("## Breakdown — where the time goes, deferred path").expect("breakdown section")..];
    let table = &table[..table[3..].find("\n## ").map_or(table.len(), |i| i + 3)];
    for m in glints_methods::methods().iter().filter(|m| m.id != "none") {
        for v in [m.id.to_string(), format!("{}:off", m.id), format!("{}:prepare", m.id)] {
            let rec = f.results.iter().find(|x| x.scenario == "1" && x.object == "plane" && x.method == v).unwrap_or_else(|| panic!("no record for {v}"));
            assert!(rec.lighting_ms.is_finite(), "{v}");
        }
        let row = table.lines().find(|l| l.starts_with(&format!("| {} |", m.id))).unwrap_or_else(|| panic!("no breakdown row for {}:\n{table}", m.id));
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        // method, full, off, prepare-only, prepare, eval, per light (no sweep here: —), visibility MB, textures MB.
        for (i, what) in [(2, "full"), (3, "off"), (4, "prepare-only"), (5, "prepare"), (6, "eval")] {
            assert!(cells[i].parse::<f64>().is_ok(), "{}: {what} cell `{}` in {row}", m.id, cells[i]);
        }
        assert_eq!(cells[7], "—", "{}: per-light needs the sweep: {row}", m.id);
        let want_gb = format!("{:.1}", (w * h) as f64 * 64.0 / 1e6);
        assert_eq!(cells[8], want_gb, "{row}");
        let tex: f64 = cells[9].parse().unwrap();
        assert_eq!(tex > 0.0, !m.resources.is_empty(), "{}: method textures {tex} MB", m.id);
    }
    for rec in &f.results {
        let st = rec.light_stats.unwrap_or_else(|| panic!("{} has no light statistics", rec.key()));
        assert!(st.reaching_per_pixel <= st.per_pixel && st.per_pixel <= rec.lights as f64, "{}: {st:?}", rec.key());
        let mem = rec.memory.unwrap_or_else(|| panic!("{} has no memory", rec.key()));
        assert_eq!(mem.visibility, u64::from(w * h) * 4, "{}", rec.key());
        assert_eq!(mem.light_lists, u64::from(w.div_ceil(16) * h.div_ceil(16)) * (rec.lights as u64 + 1) * 4);
    }
    assert!(md.contains("## Light lists, deferred path"), "light-list section");
    let _ = std::fs::remove_dir_all(&d);
}
