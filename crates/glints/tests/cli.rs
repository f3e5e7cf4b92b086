//! The `glints` binary end to end: its main jobs write their files, and every bad input of
//! SPEC §6 exits with status 1 or 2 and a message naming the input and the fix — never a panic.

use std::path::PathBuf;
use std::process::{Command, Output};

fn glints(args: &[&str]) -> Output {
    glints_env(args, &[])
}

fn glints_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_glints"));
    c.args(args).env("GLINTS_BACKEND", "vulkan");
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("run glints")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("glints-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Asserts a clean failure: status 1 or 2, no panic, and stderr containing every `needle`.
#[track_caller]
fn fails_with(o: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&o.stderr);
    let code = o.status.code();
    assert!(matches!(code, Some(1) | Some(2)), "exit {code:?}, stderr:\n{err}");
    assert!(!err.contains("panicked") && !err.contains("internal error"), "panicked:\n{err}");
    for n in needles {
        assert!(err.contains(n), "stderr lacks `{n}`:\n{err}");
    }
}

#[test]
fn render_writes_png_and_exr() {
    for ext in ["png", "exr"] {
        let out = tmp(&format!("x.{ext}"));
        let o = glints(&["render", "--scene", "sphere", "--method", "none", "--size", "64x48", "--out", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let img = image::open(&out).unwrap();
        assert_eq!((img.width(), img.height()), (64, 48));
        // Not a black image: some pixel is clearly lit.
        let lit = img.to_rgb32f().pixels().any(|p| p.0[1] > 0.05);
        assert!(lit, "{ext} image is dark");
    }
}

#[test]
fn compare_writes_a_labelled_sheet_and_a_time_table() {
    let out = tmp("compare.png");
    let o = glints(&["compare", "--size", "96x96", "--out", out.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = image::open(&out).unwrap().to_rgb8();
    let n = glints_methods::methods().len() as u32;
    let cols = (n as f64).sqrt().ceil() as u32;
    assert_eq!(img.width(), cols * 96, "one 96-pixel column per method column");
    for m in glints_methods::methods() {
        assert!(stdout.lines().any(|l| l.starts_with(m.id) && l.split_whitespace().nth(1).and_then(|t| t.parse::<f64>().ok()).is_some()), "no time for {}:\n{stdout}", m.id);
    }
    // The label bar holds light text pixels.
    let label_px = (0..img.width().min(96)).flat_map(|x| (0..8).map(move |y| (x, y + 4))).filter(|&(x, y)| img.get_pixel(x, y).0[0] > 200).count();
    assert!(label_px > 20, "no label text drawn");
}

#[test]
fn methods_lists_tables_and_presets() {
    let o = glints(&["methods"]);
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    for m in glints_methods::methods() {
        assert!(s.contains(m.id), "{} missing", m.id);
        for d in m.table {
            assert!(s.contains(d.name) && s.contains(d.meaning), "{}.{} missing", m.id, d.name);
        }
    }
    assert!(s.contains("presets:") && s.contains("default"));
}

#[test]
fn methods_ops_counts_prepare_and_eval() {
    // `glints methods --ops`: one prepare and one eval line per method (counts from naga's IR;
    // the counting rules are unit-tested in glints_export::ops).
    let o = glints(&["methods", "--ops"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = String::from_utf8_lossy(&o.stdout);
    assert_eq!(s.matches("  prepare (per pixel): ").count(), glints_methods::methods().len(), "{s}");
    assert_eq!(s.matches("  eval (per pixel and light): ").count(), glints_methods::methods().len(), "{s}");
    let one = String::from_utf8_lossy(&glints(&["methods", "deliot2023", "--ops"]).stdout).to_string();
    assert!(one.contains("deliot2023\n") && one.contains("transcendental") && !one.contains("zirr2016"), "{one}");
    fails_with(&glints(&["methods", "sparkle9000", "--ops"]), &["unknown method `sparkle9000`"]);
}

#[test]
fn bad_method_and_preset() {
    fails_with(&glints(&["render", "--method", "sparkle9000", "--out", "x.png"]), &["unknown method `sparkle9000`", "known methods", "none"]);
    fails_with(&glints(&["render", "--method", "none", "--preset", "shiny", "--out", "x.png"]), &["preset `shiny`", "no such preset", "default"]);
    let p = tmp("bad-preset.toml");
    std::fs::write(&p, "this is = = not toml").unwrap();
    fails_with(&glints(&["render", "--preset", p.to_str().unwrap(), "--out", "x.png"]), &["bad-preset.toml", "not a valid preset file"]);
    std::fs::write(&p, "[params]\nsparkle = 3.0\n").unwrap();
    fails_with(&glints(&["render", "--preset", p.to_str().unwrap(), "--out", "x.png"]), &["sparkle", "no such parameter"]);
    std::fs::write(&p, "method = \"other\"\n").unwrap();
    fails_with(&glints(&["render", "--method", "none", "--preset", p.to_str().unwrap(), "--out", "x.png"]), &["is for method `other`"]);
    fails_with(&glints(&["render", "--preset", "/nonexistent/p.toml", "--out", "x.png"]), &["/nonexistent/p.toml", "cannot be read"]);
}

#[test]
fn parameters_out_of_range_or_not_finite() {
    // Every method parameter: max + range and NaN are refused with the parameter's name.
    for m in glints_methods::methods() {
        for d in m.table {
            let p = tmp(&format!("{}-{}.toml", m.id, d.name));
            for v in [format!("{}", d.max + (d.max - d.min).abs() + 1.0), "nan".to_string()] {
                std::fs::write(&p, format!("[params]\n{} = {v}\n", d.name)).unwrap();
                fails_with(&glints(&["render", "--method", m.id, "--preset", p.to_str().unwrap(), "--out", "x.png"]), &[d.name]);
            }
        }
    }
    // Base-material values in a scene file.
    let s = tmp("rough.toml");
    std::fs::write(&s, "[[material]]\nname = \"m\"\nroughness = nan\n[[object]]\nmesh = \"sphere\"\n").unwrap();
    fails_with(&glints(&["render", "--scene", s.to_str().unwrap(), "--out", "x.png"]), &["material `m`", "roughness", "alpha"]);
    std::fs::write(&s, "[[material]]\nname = \"m\"\nmetallic = 2.0\n[[object]]\nmesh = \"sphere\"\n").unwrap();
    fails_with(&glints(&["render", "--scene", s.to_str().unwrap(), "--out", "x.png"]), &["metallic", "[0, 1]"]);
}

#[test]
fn bad_sizes() {
    fails_with(&glints(&["render", "--size", "0x64", "--out", "x.png"]), &["--size", "at least 1"]);
    fails_with(&glints(&["render", "--size", "big", "--out", "x.png"]), &["--size `big`", "WIDTHxHEIGHT"]);
    fails_with(&glints(&["render", "--size", "100000x100000", "--out", tmp("huge.png").to_str().unwrap()]), &["--size 100000x100000", "maximum texture size"]);
    fails_with(&glints(&["compare", "--size", "0x0"]), &["--size", "at least 1"]);
    fails_with(&glints(&["compare", "--out", "/nonexistent/dir/c.png"]), &["/nonexistent/dir", "does not exist"]);
}

#[test]
fn deferred_refuses_scenes_beyond_the_visibility_buffer() {
    // 4096 objects: one more than the 12 bits of draw index name (renderer.rs VIS_MAX_DRAWS).
    // The forward path draws the same scene.
    let s = tmp("many.toml");
    let mut text = String::from("[[material]]\nname = \"m\"\n");
    for i in 0..4096 {
        text += &format!("[[object]]\nmesh = \"cube\"\nposition = [{}.0, 0.0, 0.0]\nscale = 0.01\n", i % 64);
    }
    std::fs::write(&s, text).unwrap();
    let out = tmp("many.png");
    fails_with(&glints(&["render", "--scene", s.to_str().unwrap(), "--size", "16x16", "--path", "deferred", "--out", out.to_str().unwrap()]), &["--path deferred", "4096 objects", "4095", "--path forward"]);
    let o = glints(&["render", "--scene", s.to_str().unwrap(), "--size", "16x16", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "forward: {}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn bad_scene_files() {
    let s = tmp("scene.toml");
    std::fs::write(&s, "[[object]]\nmesh = \"donut\"\n").unwrap();
    fails_with(&glints(&["render", "--scene", s.to_str().unwrap(), "--out", "x.png"]), &["scene.toml", "not a valid scene", "donut"]);
    std::fs::write(&s, "[[material]]\nname = \"a\"\n[[object]]\nmesh = \"cube\"\nmaterial = \"b\"\n").unwrap();
    fails_with(&glints(&["render", "--scene", s.to_str().unwrap(), "--out", "x.png"]), &["material `b`", "no [[material]] defines"]);
    std::fs::write(&s, "[[material]]\nname = \"a\"\n[[object]]\nmesh = \"cube\"\n[[light]]\ntype = \"spot\"\nintensity = 1.0\n").unwrap();
    fails_with(&glints(&["render", "--scene", s.to_str().unwrap(), "--out", "x.png"]), &["light 1", "position"]);
    fails_with(&glints(&["render", "--scene", "nowhere", "--out", "x.png"]), &["unknown scene `nowhere`", "built-in"]);
    fails_with(&glints(&["render", "--scene", "/nonexistent/s.toml", "--out", "x.png"]), &["cannot be read"]);
}

#[test]
fn bad_output_camera_and_options() {
    fails_with(&glints(&["render", "--out", "x.jpg"]), &["x.jpg", ".png", ".exr"]);
    fails_with(&glints(&["render", "--out", "/nonexistent/dir/x.png"]), &["/nonexistent/dir", "does not exist"]);
    fails_with(&glints(&["render", "--camera", "1,2", "--out", "x.png"]), &["--camera", "yaw,pitch,distance"]);
    fails_with(&glints(&["render", "--camera", "0,95,3", "--out", "x.png"]), &["pitch"]);
    fails_with(&glints(&["render", "--tonemap", "filmic", "--out", "x.png"]), &["--tonemap", "aces"]);
    fails_with(&glints(&["render", "--path", "sideways", "--out", "x.png"]), &["--path `sideways`", "forward or deferred"]);
    fails_with(&glints(&["render", "--exposure", "inf", "--out", "x.png"]), &["--exposure"]);
    fails_with(&glints(&["render"]), &["--out"]); // clap: missing argument, exit 2
    fails_with(&glints(&["--backend", "glide", "render", "--out", "x.png"]), &["backend `glide`"]);
    fails_with(&glints(&["--adapter", "voodoo", "render", "--out", "x.png"]), &["--adapter `voodoo`", "adapters here"]);
}

#[test]
fn no_adapter() {
    // Point the Vulkan loader at no driver: the program must say what to install.
    let env = [("VK_DRIVER_FILES", "/nonexistent/icd.json"), ("VK_ICD_FILENAMES", "/nonexistent/icd.json")];
    fails_with(&glints_env(&["render", "--out", tmp("n.png").to_str().unwrap()], &env), &["no GPU adapter found", "mesa-vulkan-drivers"]);
}

#[test]
fn lut_files_are_deterministic_and_decode() {
    fails_with(&glints(&["lut", "none"]), &["`none` has no precomputed data"]);
    fails_with(&glints(&["lut", "nope"]), &["unknown method `nope`"]);
    // The LTC table has no seed (a full refit, `glints lut ltc`, takes minutes: docs/ltc.md).
    fails_with(&glints(&["lut", "ltc", "--seed", "3"]), &["--seed", "deterministic and has no seed", "glints lut ltc"]);
    for m in glints_methods::methods().iter().filter(|m| !m.resources.is_empty()) {
        let (a, b) = (tmp(&format!("lut-a-{}", m.id)), tmp(&format!("lut-b-{}", m.id)));
        for d in [&a, &b] {
            std::fs::create_dir_all(d).unwrap();
            let o = glints(&["lut", m.id, "--seed", "5", "--out", d.to_str().unwrap()]);
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        }
        for r in m.resources {
            let name = format!("{}-{}.glut", m.id, r.name);
            let (x, y) = (std::fs::read(a.join(&name)).unwrap(), std::fs::read(b.join(&name)).unwrap());
            assert_eq!(x, y, "{name}: same seed, different bytes");
            let f = glints_methods::lut::decode(&x).unwrap();
            assert_eq!((f.method.as_str(), f.seed), (m.id, 5));
            // SPEC §4: the precomputed data (the texture, not the file's header) is <= 4 MiB.
            assert!(f.data.bytes.len() <= 4 << 20, "{name}: {} bytes of data > 4 MiB (SPEC §4)", f.data.bytes.len());
        }
    }
}

#[test]
fn cpu_timing_fallback_reports_positive_times() {
    // GLINTS_CPU_TIMING forces the path taken on adapters without timestamp queries.
    let out = tmp("cpu-timing.png");
    let o = glints_env(&["render", "--scene", "cube", "--size", "32x32", "--out", out.to_str().unwrap()], &[("GLINTS_CPU_TIMING", "1")]);
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && s.contains("CPU timing"), "{s}");
    for pass in ["forward", "tonemap"] {
        let ms: f64 = s.split(&format!("{pass} ")).nth(1).and_then(|t| t.split(' ').next()).and_then(|t| t.parse().ok()).unwrap_or_else(|| panic!("no {pass} time in {s}"));
        assert!(ms > 0.0 && ms.is_finite(), "{pass}: {ms}");
    }
}

/// `glints export`: every method in every target plus the data, the same bytes as the library
/// gives (so the snapshots in glints-export cover the CLI too), and clean errors for bad input.
#[test]
fn export_writes_every_method_target_and_data() {
    fails_with(&glints(&["export", "--target", "cuda", "--out", "x"]), &["--target `cuda`", "glsl, hlsl, msl, spirv, wgsl"]);
    fails_with(&glints(&["export", "--target", "glsl", "--method", "nope", "--out", "x"]), &["unknown method `nope`"]);
    let dir = tmp("export");
    let o = glints(&["export", "--target", "all", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for m in glints_methods::methods() {
        for t in glints_export::Target::ALL {
            let f = glints_export::export_method(m, t).unwrap();
            assert_eq!(std::fs::read(dir.join(&f.name)).unwrap(), f.bytes, "{}: CLI output differs from the library's", f.name);
        }
        for r in m.resources {
            let json: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join(format!("{}-{}.json", m.id, r.name))).unwrap()).unwrap();
            let d = (r.generate)(r.default_seed);
            let exr = std::fs::read(dir.join(format!("{}-{}.exr", m.id, r.name))).unwrap();
            assert_eq!(glints_export::data::decode_exr(&exr, d.format).unwrap(), d.bytes, "{}/{}: EXR texels differ from the generator's", m.id, r.name);
            assert_eq!((json["width"].as_u64(), json["seed"].as_u64()), (Some(d.width as u64), Some(r.default_seed)));
        }
    }
    // The LTC table beside the methods that read it (deliot2023), texels unchanged.
    let d = glints_methods::ltc::table().unwrap();
    let exr = std::fs::read(dir.join("ltc-table.exr")).expect("glints export writes ltc-table.exr");
    assert_eq!(glints_export::data::decode_exr(&exr, d.format).unwrap(), d.bytes, "ltc-table.exr differs from the committed table");
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("ltc-table.json")).unwrap()).unwrap();
    assert_eq!(json["wgsl_binding"]["binding"].as_u64(), Some(4));
    // Not for a method that does not read it.
    let dir2 = tmp("export-none");
    let o = glints(&["export", "--target", "wgsl", "--method", "none", "--out", dir2.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!dir2.join("ltc-table.exr").exists(), "the LTC table is written for a method that does not read it");
}

// ---- issue 15: hostile input and faults (points 6-10) ----

/// Files of a folder whose names mark them as the atomic writer's temporary files.
fn temporaries(dir: &std::path::Path) -> Vec<String> {
    std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).filter(|n| n.starts_with('.') && n.ends_with(".tmp")).collect()
}

/// Point 6: arrays of the wrong length or with elements that are not numbers were silently
/// accepted (`[0, 1, 0, 7]` read as [0, 1, 0]); now they are errors naming the key, the object /
/// material / light and the expected shape.
#[test]
fn scene_arrays_of_the_wrong_length_or_type_are_refused() {
    let s = tmp("arrays.toml");
    let scene = |m: &str, o: &str, l: &str| format!("[[material]]\nname = \"m\"\n{m}\n[[object]]\nmesh = \"sphere\"\n[[object]]\nmesh = \"cube\"\n{o}\n[[light]]\ntype = \"point\"\nposition = [0, 2, 0]\nintensity = 1\n{l}\n");
    let million = format!("position = [{}]", vec!["0"; 1_000_000].join(", "));
    for (text, needles) in [
        (scene("", "position = [0, 1, 0, 7]", ""), &["object 2", "`position`", "an array of 3 numbers [x, y, z]", "4 elements"][..]),
        (scene("", &million, ""), &["object 2", "`position`", "1000000 elements"][..]),
        (scene("base_color = [0.05, 0.03, 0.08, \"junk\", {a = 1}]", "", ""), &["material `m`", "`base_color`", "3 numbers [r, g, b]", "5 elements"][..]),
        (scene("", "", "color = [1, \"red\", 1]"), &["light 1", "`color`", "a string as element 2"][..]),
    ] {
        std::fs::write(&s, text).unwrap();
        let o = glints(&["render", "--scene", s.to_str().unwrap(), "--out", "x.png"]);
        fails_with(&o, needles);
        assert!(o.stderr.len() < 1000, "a {}-byte message", o.stderr.len());
    }
}

/// Point 7: a failed EXR write said "Format error decoding OpenExr"; now it says "writing
/// <path>: <why>" (here a full disk: the output is a link to /dev/full), and no temporary file
/// is left in the folder.
#[cfg(target_os = "linux")]
#[test]
fn a_failed_write_names_the_file_and_the_reason() {
    let dir = tmp("full-disk");
    std::fs::create_dir_all(&dir).unwrap();
    for ext in ["exr", "png"] {
        let out = dir.join(format!("full.{ext}"));
        let _ = std::fs::remove_file(&out);
        std::os::unix::fs::symlink("/dev/full", &out).unwrap();
        let o = glints(&["render", "--scene", "cube", "--size", "32x32", "--out", out.to_str().unwrap()]);
        fails_with(&o, &[&format!("writing {}", out.display()), "No space left on device"]);
        assert!(!String::from_utf8_lossy(&o.stderr).contains("decoding"));
    }
    let lut = dir.join("lut");
    std::fs::create_dir_all(&lut).unwrap();
    let m = glints_methods::methods().iter().find(|m| !m.resources.is_empty()).expect("a method with data");
    let f = lut.join(format!("{}-{}.glut", m.id, m.resources[0].name));
    let _ = std::fs::remove_file(&f);
    std::os::unix::fs::symlink("/dev/full", &f).unwrap();
    fails_with(&glints(&["lut", m.id, "--out", lut.to_str().unwrap()]), &[&format!("writing {}", f.display()), "No space left on device"]);
    assert!(temporaries(&dir).is_empty() && temporaries(&lut).is_empty(), "temporary files left: {:?} {:?}", temporaries(&dir), temporaries(&lut));
}

/// Point 7: writing over an existing output replaces it whole and leaves nothing else behind.
#[test]
fn outputs_replace_old_files_whole_and_leave_no_temporaries() {
    let dir = tmp("replace");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("r.png");
    std::fs::write(&out, vec![0u8; 1 << 20]).unwrap(); // an old, larger file
    let o = glints(&["render", "--scene", "cube", "--size", "24x16", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(image::open(&out).unwrap().width(), 24);
    assert!(std::fs::metadata(&out).unwrap().len() < 1 << 16, "old bytes left at the end");
    assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
}

/// Point 8: `glints methods | head -1` panicked (exit 101) on the closed pipe. Now every command
/// that prints ends quietly with 141 (128 + SIGPIPE, what a shell reports for `cat` there).
/// The pipe's reading end is closed before the program starts, so every write fails.
#[test]
fn a_closed_stdout_ends_quietly_with_status_141() {
    let dir = tmp("pipe-lut");
    let m = glints_methods::methods().iter().find(|m| !m.resources.is_empty()).unwrap();
    for args in [&["methods"][..], &["methods", "none"][..], &["lut", m.id, "--out", dir.to_str().unwrap()][..], &["render", "--scene", "cube", "--size", "16x16", "--out", tmp("pipe.png").to_str().unwrap()][..]] {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let o = Command::new(env!("CARGO_BIN_EXE_glints")).args(args).env("GLINTS_BACKEND", "vulkan").stdout(writer).stderr(std::process::Stdio::piped()).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(141), "{args:?}: {:?}\n{err}", o.status);
        // (The Vulkan loader may complain about XDG_RUNTIME_DIR on stderr; that is not ours.)
        assert!(!err.contains("panicked") && !err.contains("internal error") && !err.contains("standard output"), "{args:?}: {err}");
    }
}

/// Point 9: the GL backend cannot run the deferred path (wgpu's GLSL has no textureLoad from
/// depth textures); with a GL adapter present the program says so before making pipelines.
/// Without one (the check's unit test is `check_deferred_backend_refuses_gl` in glints-render)
/// this test says it ran nothing.
#[test]
fn gl_backend_deferred_path_is_refused_with_a_clear_message() {
    let a = glints(&["--backend", "gl", "adapters"]);
    if !a.status.success() || a.stdout.is_empty() {
        println!("no GL adapter here: end-to-end GL check not run ({})", String::from_utf8_lossy(&a.stderr).trim());
        return;
    }
    let o = glints(&["--backend", "gl", "render", "--path", "deferred", "--size", "32x32", "--out", tmp("gl.png").to_str().unwrap()]);
    fails_with(&o, &["GL backend has no deferred path", "--path forward"]);
    assert!(!String::from_utf8_lossy(&o.stderr).contains("textureLoad from depth"), "the raw wgpu error got through");
}

/// Point 10: `lut --out DIR` creates the folder (as `export --out` does); a file there is refused.
#[test]
fn lut_creates_its_out_folder() {
    let m = glints_methods::methods().iter().find(|m| !m.resources.is_empty()).unwrap();
    let dir = tmp("lut-new").join("a/b");
    let _ = std::fs::remove_dir_all(tmp("lut-new"));
    let o = glints(&["lut", m.id, "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for r in m.resources {
        assert!(dir.join(format!("{}-{}.glut", m.id, r.name)).is_file());
    }
    let file = tmp("lut-file");
    std::fs::write(&file, "x").unwrap();
    fails_with(&glints(&["lut", m.id, "--out", file.to_str().unwrap()]), &["is a file, not a folder"]);
    fails_with(&glints(&["export", "--target", "wgsl", "--out", file.to_str().unwrap()]), &["is a file, not a folder"]);
}

/// Point 10: a negative size is a size error, not "unexpected argument" from clap.
#[test]
fn negative_sizes_are_size_errors() {
    for cmd in [&["render", "--out", "x.png", "--size"][..], &["compare", "--size"][..], &["bench", "--size"][..], &["quality", "--size"][..]] {
        let mut args = cmd.to_vec();
        args.push("-5x10");
        fails_with(&glints(&args), &["--size -5x10", "width and height must be positive integers"]);
    }
    fails_with(&glints(&["render", "--size", "-5x10", "--out", "x.png"]), &["--size -5x10: width and height must be positive integers", "e.g. --size 512x512"]);
    fails_with(&glints(&["view", "--size", "-5x10"]), &["--size `-5x10`", "at least 320x180"]);
}

/// Point 10: `--preset file.toml` without `--method` uses the method the file names (it said the
/// preset is not for `none`, the scene's method).
#[test]
fn a_preset_file_without_method_uses_its_own_method() {
    let m = glints_methods::methods().iter().find(|m| m.id != "none" && !m.table.is_empty()).unwrap();
    let p = tmp("own-method.toml");
    std::fs::write(&p, m.preset_to_toml(&m.defaults())).unwrap();
    let out = tmp("own-method.png");
    let o = glints(&["render", "--scene", "sphere", "--size", "16x16", "--preset", p.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::write(&p, "method = \"sparkle9000\"\n").unwrap();
    fails_with(&glints(&["render", "--preset", p.to_str().unwrap(), "--out", "x.png"]), &["own-method.toml", "unknown method `sparkle9000`"]);
    // With --method, the file must match it (as before).
    std::fs::write(&p, m.preset_to_toml(&m.defaults())).unwrap();
    fails_with(&glints(&["render", "--method", "none", "--preset", p.to_str().unwrap(), "--out", "x.png"]), &[&format!("is for method `{}`", m.id)]);
}

/// Point 10: a scene or preset file that is not UTF-8 is an encoding problem naming the file,
/// not "cannot be read ...; check the path".
#[test]
fn non_utf8_scene_and_preset_files_are_encoding_errors() {
    let s = tmp("latin1.toml");
    std::fs::write(&s, b"[[material]]\nname = \"caf\xe9\"\n[[object]]\nmesh = \"cube\"\n").unwrap();
    let o = glints(&["render", "--scene", s.to_str().unwrap(), "--out", "x.png"]);
    fails_with(&o, &["latin1.toml", "is not UTF-8 text", "0xe9", "save it as UTF-8"]);
    assert!(!String::from_utf8_lossy(&o.stderr).contains("check the path"));
    fails_with(&glints(&["render", "--method", "none", "--preset", s.to_str().unwrap(), "--out", "x.png"]), &["preset file", "latin1.toml", "is not UTF-8 text"]);
}

#[test]
fn env_on_compare_and_bench_lights_the_scene_or_is_refused_by_name() {
    // A bad --env is refused before any GPU work, naming the option.
    fails_with(&glints(&["compare", "--env", "sky.png", "--out", tmp("c.png").to_str().unwrap()]), &["--env `sky.png`", ".hdr", ".exr"]);
    fails_with(&glints(&["bench", "--env", "sky.jpg", "--scenario", "1"]), &["--env `sky.jpg`", ".hdr"]);
    // Under the sky, compare's sheet differs from the one without it (the environment lights
    // the comparison scene and its background).
    let (a, b) = (tmp("c-plain.png"), tmp("c-sky.png"));
    for (out, env) in [(&a, None), (&b, Some("sky"))] {
        let mut args = vec!["compare", "--size", "48x48", "--methods", "deliot2023", "--out", out.to_str().unwrap()];
        if let Some(e) = env {
            args.extend(["--env", e]);
        }
        let o = glints(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let (a, b) = (image::open(&a).unwrap().to_rgb8(), image::open(&b).unwrap().to_rgb8());
    let changed = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    assert!(changed > (a.width() * a.height() / 4) as usize, "--env sky changed only {changed} pixels of compare's sheet");
}
