//! A bounded fuzz test of the scene-file reader (CPU only; runs with the unit tests): fixed-seed
//! mutations of the built-in scenes (`assets/scenes/*.toml`) — byte flips, truncations, extreme
//! numbers, long and wrong-length arrays, wrong types, inserted and duplicated lines, invalid
//! UTF-8 — each read as a scene file is (bytes -> UTF-8 check -> TOML -> scene). It fails on any
//! panic, on a case that takes longer than `CASE_LIMIT`, on an accepted scene holding a
//! non-finite number, and on an error message that is empty or unbounded (a message must not
//! echo a million-element array).

use super::{BUILTIN_SCENES, LightKind, Scene};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Cases and seed: 1500 mutations took 20 s in the debug build on a loaded 2-core machine.
const CASES: usize = 1500;
const SEED: u64 = 0x5EED_0F_5CE4E5;
/// A case that takes longer counts as a hang. The slowest legitimate cases, a 100 000-element
/// array, took about 1 s in the debug build on a loaded 2-core machine; 10 s leaves room for a
/// slower CI machine while a real hang (the reader looping) still fails the test.
const CASE_LIMIT: Duration = Duration::from_secs(10);
/// The longest error message allowed.
const MAX_MESSAGE: usize = 2000;

/// Marsaglia's xorshift64 (13, 7, 17): deterministic, no dependency.
struct XorShift(u64);
impl XorShift {
    fn next(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        self.0 = x;
        x
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn pick<'a, T>(&mut self, v: &'a [T]) -> &'a T {
        &v[self.below(v.len())]
    }
}

const EXTREME_NUMBERS: &[&str] = &[
    "nan", "-nan", "inf", "-inf", "1e39", "-1e39", "1e308", "-1e308", "1e-45", "-0.0", "0", "9223372036854775807", "-9223372036854775808", "4294967296", "-1", "3.4028235e38",
];
const WRONG_VALUES: &[&str] = &["\"junk\"", "{a = 1}", "true", "[]", "[[1, 2, 3]]", "1979-05-27T07:32:00Z", "[1, \"x\", {a = 1}]", "{}", "[0.05, 0.03, 0.08, \"junk\", {a = 1}]", "\"\"", "'''multi\nline'''"];
const LINES: &[&str] = &[
    "[[object]]\nmesh = \"sphere\"",
    "[[light]]\ntype = \"point\"\nintensity = 1.0",
    "[[light]]\ntype = \"spot\"\nposition = [0, 1, 0]\ndirection = [0, -1, 0]\nintensity = 1",
    "[[light]]\ntype = \"directional\"\ndirection = [0, 0, 0]\nintensity = 2",
    "[[light]]\ntype = \"rect\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\nwidth = 1\nheight = 0.5\npower = 100",
    "[[light]]\ntype = \"disk\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\nradius = 0.3\npower = 50",
    "[[light]]\ntype = \"sphere\"\nposition = [0, 2, 0]\nradius = 0.2\npower = 50\nrange = 9",
    "up = [0, 0, 1]",
    "width = 1e-9",
    "radius = -1",
    "power = 1e38",
    "[[material]]\nname = \"x\"",
    "[camera]",
    "position = [0, 1, 0, 7]",
    "base_color = [0.05, 0.03, 0.08, \"junk\", {a = 1}]",
    "background = [1, 2]",
    "scale = [1, 2, 3, 4]",
    "roughness = [0.1, 0.2, 0.3]",
    "[material.params]\ndensity = [1, 2]",
    "method = \"zirr2016\"",
    "preset = \"nope\"",
    "glinty = 3",
];

/// One mutation of `text`.
fn mutate(rng: &mut XorShift, text: &str) -> Vec<u8> {
    let mut b = text.as_bytes().to_vec();
    let rounds = 1 + rng.below(3);
    for _ in 0..rounds {
        let at = rng.below(b.len() + 1);
        match rng.below(9) {
            // Flip one bit or set one byte to anything (invalid UTF-8 included).
            0 => {
                if let Some(x) = b.get_mut(at) {
                    *x ^= 1 << rng.below(8);
                }
            }
            1 => {
                if let Some(x) = b.get_mut(at) {
                    *x = rng.next() as u8;
                }
            }
            // Truncate.
            2 => b.truncate(at),
            // Replace the number that starts at or after `at` with an extreme one.
            3 => {
                if let Some(s) = (at..b.len()).find(|&i| b[i].is_ascii_digit()) {
                    let e = (s..b.len()).find(|&i| !(b[i].is_ascii_alphanumeric() || b[i] == b'.' || b[i] == b'-' || b[i] == b'+')).unwrap_or(b.len());
                    b.splice(s..e, rng.pick(EXTREME_NUMBERS).bytes());
                }
            }
            // Replace the value after the next `=` with a wrong type, or a long array.
            4 | 5 => {
                if let Some(eq) = (at..b.len()).find(|&i| b[i] == b'=') {
                    let end = (eq..b.len()).find(|&i| b[i] == b'\n').unwrap_or(b.len());
                    let value = if rng.below(2) == 0 {
                        rng.pick(WRONG_VALUES).to_string()
                    } else {
                        // 2 to 5 elements, or a long one (up to 101 000 elements).
                        let n = if rng.below(4) == 0 { 1000 + rng.below(100_000) } else { 2 + rng.below(4) };
                        let elem = rng.pick(&["0.5", "1", "\"s\"", "{a = 1}", "nan", "[1]"]).to_string();
                        format!("[{}]", vec![elem; n].join(", "))
                    };
                    b.splice(eq + 1..end, format!(" {value}").into_bytes());
                }
            }
            // Insert a line (keys out of place, sections, duplicates).
            6 | 7 => {
                let line = (0..at).rev().find(|&i| b[i] == b'\n').map(|i| i + 1).unwrap_or(0);
                b.splice(line..line, format!("{}\n", rng.pick(LINES)).into_bytes());
            }
            // Duplicate a stretch (repeated tables and keys).
            _ => {
                let len = rng.below(200).min(b.len() - at.min(b.len()));
                let piece: Vec<u8> = b[at..at + len].to_vec();
                b.splice(at..at, piece);
            }
        }
    }
    b
}

/// What one case gave: Ok (checked finite) or the error message.
fn read(bytes: Vec<u8>, name: &str) -> Result<(), String> {
    let text = glints_methods::registry::utf8_text(bytes).map_err(|e| format!("scene file {name}: {e}"))?;
    let s = Scene::from_toml(&text, name).map_err(|e| e.0)?;
    let c = &s.camera;
    let finite = |v: &[f32]| v.iter().all(|x| x.is_finite());
    assert!(finite(&[c.yaw_deg, c.pitch_deg, c.distance, c.fov_y_deg]) && c.target.is_finite(), "accepted a non-finite camera: {c:?}");
    assert!(s.background.is_finite(), "accepted a non-finite background");
    for l in &s.lights {
        assert!(l.color.is_finite() && l.intensity.is_finite(), "accepted a non-finite light: {l:?}");
        // Area lights: sizes in range and a radiance the GPU can hold (f32, finite).
        let g = crate::gpu_types::LightGpu::from_light(l);
        assert!(g.radiance.iter().chain(&g.axis_x).chain(&g.axis_y).chain(&g.direction).all(|x| x.is_finite()) && g.radius.is_finite(), "accepted a light the GPU cannot hold: {l:?}");
        if let LightKind::Rect { width: a, height: b, .. } = l.kind {
            assert!(a > 0.0 && b > 0.0, "accepted a degenerate rect: {l:?}");
        }
    }
    for m in &s.materials {
        assert!(finite(&m.base.base_color) && finite(&m.base.alpha) && m.base.metallic.is_finite(), "accepted a non-finite material: {:?}", m.base);
        assert!(m.params.values.iter().all(|v| v.is_finite()), "accepted a non-finite parameter of `{}`", m.name);
    }
    for o in &s.objects {
        assert!(o.transform.is_finite(), "accepted a non-finite transform: {:?}", o.transform);
    }
    Ok(())
}

#[test]
fn mutated_scene_files_never_panic_hang_or_accept_non_finite_values() {
    let mut rng = XorShift(SEED);
    let cases: Vec<Vec<u8>> = (0..CASES)
        .map(|_| {
            let text = rng_scene(&mut rng);
            mutate(&mut rng, text)
        })
        .collect();
    // The cases run on a worker thread; this thread waits for each with a time limit, so a hang
    // fails the test (naming the case) instead of stalling it.
    let (tx, rx) = mpsc::channel::<(usize, std::thread::Result<Result<(), String>>, Duration)>();
    let work = cases.clone();
    std::thread::spawn(move || {
        for (i, c) in work.into_iter().enumerate() {
            let t = Instant::now();
            let r = std::panic::catch_unwind(|| read(c, &format!("fuzz-{i}.toml")));
            if tx.send((i, r, t.elapsed())).is_err() {
                return;
            }
        }
    });
    let (mut ok, mut refused, mut slowest) = (0, 0, Duration::ZERO);
    for i in 0..CASES {
        let (k, r, took) = rx.recv_timeout(CASE_LIMIT).unwrap_or_else(|_| panic!("case {i} (seed {SEED:#x}) took longer than {CASE_LIMIT:?}:\n{}", preview(&cases[i])));
        assert_eq!(k, i);
        slowest = slowest.max(took);
        match r {
            Err(_) => panic!("case {i} (seed {SEED:#x}) panicked:\n{}", preview(&cases[i])),
            Ok(Ok(())) => ok += 1,
            Ok(Err(msg)) => {
                assert!(msg.starts_with(&format!("scene file fuzz-{i}.toml: ")) && msg.len() > 30, "case {i}: message `{msg}` does not name the file and the problem");
                assert!(msg.len() <= MAX_MESSAGE, "case {i}: a {}-byte message:\n{}...", msg.len(), &msg[..300.min(msg.len())]);
                refused += 1;
            }
        }
    }
    println!("{CASES} mutated scene files (seed {SEED:#x}): {ok} accepted, {refused} refused, 0 panics; slowest case {slowest:?}");
    // The mutations must reach both outcomes, or the test exercises nothing.
    assert!(ok >= CASES / 50 && refused >= CASES / 2, "{ok} accepted, {refused} refused: the mutations are too weak or too strong");
}

fn rng_scene(rng: &mut XorShift) -> &'static str {
    rng.pick(BUILTIN_SCENES).1
}

/// The start of a case, for the failure message.
fn preview(b: &[u8]) -> String {
    let s = String::from_utf8_lossy(&b[..b.len().min(1500)]).into_owned();
    if b.len() > 1500 { format!("{s}\n... ({} bytes in all)", b.len()) } else { s }
}

#[test]
fn area_lights_read_and_every_bad_value_is_refused_by_name() {
    let scene = |l: &str| Scene::from_toml(&format!("[[material]]\nname = \"m\"\n[[object]]\nmesh = \"plane\"\n[[light]]\n{l}\n"), "t.toml");
    let rect = "type = \"rect\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\nwidth = 2\nheight = 0.5\npower = 100";
    let s = scene(rect).unwrap();
    let LightKind::Rect { direction, up, width, height, range, .. } = s.lights[0].kind else { panic!("{:?}", s.lights[0]) };
    assert_eq!((width, height, range), (2.0, 0.5, 200.0));
    // Facing straight down: the default up is -z, perpendicular to the direction.
    assert!((direction - glam::Vec3::NEG_Y).length() < 1e-6 && (up - glam::Vec3::NEG_Z).length() < 1e-6, "{direction} {up}");
    // Power 100 W over 1 m^2, one-sided Lambertian: L = P / (pi A).
    assert!((s.lights[0].area_radiance() - 100.0 / std::f32::consts::PI).abs() < 1e-4);
    let sph = scene("type = \"sphere\"\nposition = [0, 2, 0]\nradius = 0.5\npower = 10").unwrap();
    // Sphere: A = 4 pi r^2, so L = P / (4 pi^2 r^2) and its intensity L pi r^2 = P / (4 pi).
    let l = sph.lights[0].area_radiance();
    assert!((l * std::f32::consts::PI * 0.25 - 10.0 / (4.0 * std::f32::consts::PI)).abs() < 1e-5, "{l}");
    for (l, needles) in [
        ("type = \"rect\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\nheight = 1\npower = 1", &["light 1", "needs `width`"][..]),
        ("type = \"rect\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\nwidth = 0\nheight = 1\npower = 1", &["light 1", "width 0", "metres"][..]),
        ("type = \"rect\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\nwidth = 1\nheight = 1\npower = 1\nup = [0, 2, 0]", &["light 1", "up", "parallel to direction"][..]),
        ("type = \"rect\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\nwidth = 1\nheight = 1\nintensity = 1", &["light 1", "`intensity` does not apply to a rect light"][..]),
        ("type = \"rect\"\nposition = [0, 2, 0]\nwidth = 1\nheight = 1\npower = 1", &["light 1", "needs `direction`"][..]),
        ("type = \"disk\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\nradius = 1\npower = -1", &["light 1", "power -1", "W"][..]),
        ("type = \"disk\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\nradius = 1\nwidth = 1\npower = 1", &["light 1", "`width` does not apply to a disk light"][..]),
        ("type = \"sphere\"\nposition = [0, 2, 0]\nradius = 1e5\npower = 1", &["light 1", "radius 100000"][..]),
        ("type = \"sphere\"\nposition = [0, 2, 0]\nradius = 1\npower = 1\ndirection = [0, 1, 0]", &["light 1", "`direction` does not apply to a sphere light"][..]),
        ("type = \"sphere\"\nposition = [0, 2, 0]\nradius = 1e-6\npower = 3e38", &["light 1", "radiance", "larger light or less power"][..]),
        ("type = \"sphere\"\nradius = 1\npower = 1", &["light 1", "needs `position`"][..]),
        ("type = \"sphere\"\nposition = [0, 2, 0]\nradius = 1\npower = 1\nrange = 0", &["light 1", "range 0"][..]),
        ("type = \"point\"\nposition = [0, 2, 0]\npower = 1", &["light 1", "`power` does not apply to a point light"][..]),
        ("type = \"point\"\nposition = [0, 2, 0]", &["light 1", "needs `intensity`"][..]),
    ] {
        let e = scene(l).err().map(|e| e.0).unwrap_or_default();
        for n in needles {
            assert!(e.contains(n), "{l}: `{e}` lacks `{n}`");
        }
    }
}

#[test]
fn arrays_of_the_wrong_length_or_type_are_errors_naming_the_key() {
    // Issue 15, point 6: these were silently accepted (serde's fixed arrays ignore the rest).
    let base = "[[material]]\nname = \"m\"\n{M}\n[[object]]\nmesh = \"sphere\"\n{O}\n[[light]]\ntype = \"point\"\nposition = [0, 2, 0]\nintensity = 1\n{L}\n";
    let long = format!("[{}]", vec!["0"; 1_000_000].join(","));
    let case = |m: &str, o: &str, l: &str| {
        let text = base.replace("{M}", m).replace("{O}", o).replace("{L}", l);
        Scene::from_toml(&text, "t.toml").err().map(|e| e.0).unwrap_or_default()
    };
    for (m, o, l, needles) in [
        ("", "position = [0, 1, 0, 7]", "", &["object 1", "`position`", "3 numbers", "4 elements"][..]),
        ("", &format!("position = {long}"), "", &["object 1", "`position`", "1000000 elements"][..]),
        ("base_color = [0.05, 0.03, 0.08, \"junk\", {a = 1}]", "", "", &["material `m`", "`base_color`", "3 numbers", "5 elements"][..]),
        ("base_color = [0.05, \"junk\", 0.08]", "", "", &["material `m`", "`base_color`", "a string as element 2"][..]),
        ("roughness = [0.1, 0.2, 0.3]", "", "", &["`roughness`", "2 numbers"][..]),
        ("roughness = \"rough\"", "", "", &["`roughness`", "a number"][..]),
        ("", "scale = [1, 2]", "", &["object 1", "`scale`", "3 numbers"][..]),
        ("", "rotation = 5", "", &["object 1", "`rotation`", "found an integer"][..]),
        ("", "", "color = [1, 1, 1, 1]", &["light 1", "`color`", "4 elements"][..]),
        ("", "", "direction = [0, 1, 0]", &["light 1", "`direction` does not apply to a point light"][..]),
        // A scalar key of the wrong type: the TOML reader's message, with the line.
        ("", "", "range = [5]", &["invalid type", "the line reads `range = [5]`"][..]),
    ] {
        let e = case(m, o, l);
        for n in needles {
            assert!(e.contains(n), "{m}{o}{l}: `{e}` lacks `{n}`");
        }
        assert!(e.len() < 400, "message of {} bytes", e.len());
    }
    let e = Scene::from_toml("[[material]]\nname = \"m\"\n[[object]]\nmesh = \"cube\"\n[[light]]\ntype = \"directional\"\nintensity = 1\ndirection = [0, [1], 0]\n", "t.toml").unwrap_err().0;
    assert!(e.contains("light 1") && e.contains("`direction`") && e.contains("an array of 1 element as element 2"), "{e}");
    let e = Scene::from_toml("background = [0, 0, 0, 0]\n[[material]]\nname = \"m\"\n[[object]]\nmesh = \"cube\"\n", "t.toml").unwrap_err().0;
    assert!(e.contains("`background`") && e.contains("4 elements"), "{e}");
    let e = Scene::from_toml("[camera]\ntarget = [0, 0]\n[[material]]\nname = \"m\"\n[[object]]\nmesh = \"cube\"\n", "t.toml").unwrap_err().0;
    assert!(e.contains("[camera]") && e.contains("`target`") && e.contains("2 elements"), "{e}");
    // Correct shapes still read, integers included.
    let ok = case("base_color = [0, 0.5, 1]\nroughness = [0.1, 0.2]", "position = [0, 1, 0]\nscale = [1, 2, 3]\nrotation = [0, 90, 0]", "color = [1, 0.5, 0]");
    assert_eq!(ok, "", "a valid scene was refused");
}

#[test]
fn hybrid_materials_read_match_and_bad_values_are_refused_by_name() {
    // Issue 24: `far`, `far_preset`, `far_params`, `band`, `blend`.
    let base = "[[object]]\nmesh = \"cube\"\nmaterial = \"m\"\n[[material]]\nname = \"m\"\nroughness = 0.35\nmethod = \"deliot2023\"\n";
    let ok = format!("{base}far = \"kica2024\"\nband = [1000, 50000]\nblend = \"dither\"\n[material.params]\nlog_microfacet_density = 17.0\n[material.far_params]\nglitter_strength = 20.0\n");
    let s = Scene::from_toml(&ok, "t.toml").unwrap();
    let m = &s.materials[0];
    assert_eq!(m.method.id, "deliot2023+kica2024");
    assert_eq!(m.near_method().id, "deliot2023");
    assert_eq!(m.far_method().unwrap().id, "kica2024");
    assert_eq!((m.params.get("band_start"), m.params.get("band_end"), m.params.get("band_blend")), (Some(1000.0), Some(50000.0), Some(1.0)));
    assert_eq!(m.params.get("log_microfacet_density"), Some(17.0));
    // Matched: kica2024's roughness is the material's alpha; far_params applied after.
    assert_eq!(m.params.get("far_roughness_x"), Some(f64::from(0.35f32)));
    assert_eq!(m.params.get("far_glitter_strength"), Some(20.0));
    // The band's density follows the near method's (e^17 and its randomization).
    let near = glints_methods::method("deliot2023").unwrap();
    let rho = glints_methods::hybrid::near_density(near, &glints_methods::hybrid::near_values(m.method, &m.params).unwrap()).unwrap();
    assert!(rho > 17f64.exp() && (m.params.get("band_density").unwrap() / rho - 1.0).abs() < 1e-9);
    // The same through the hybrid id.
    let s2 = Scene::from_toml(&format!("{}far_glitter_strength = 20.0\n", base.replace("\"deliot2023\"", "\"deliot2023+kica2024\"") + "band = [1000, 50000]\n[material.params]\n"), "t.toml").unwrap();
    assert_eq!(s2.materials[0].method.id, "deliot2023+kica2024");
    assert_eq!(s2.materials[0].params.get("far_glitter_strength"), Some(20.0));
    // Bad values, each refused by name.
    for (extra, want) in [
        ("far = \"nope\"\n", "`far`: unknown method `nope`"),
        ("far = \"deliot2023\"\n", "same method"),
        ("far = \"kica2024\"\nband = [5000, 100]\n", "start must be below the end"),
        ("far = \"kica2024\"\nband = [0, 100]\n", "band start = 0"),
        ("far = \"kica2024\"\nband = [1, 2, 3]\n", "band"),
        ("far = \"kica2024\"\nblend = \"fade\"\n", "`blend` = \"fade\""),
        ("band = [1, 100]\n", "`band` needs `far"),
        ("far_preset = \"thesis\"\n", "`far_preset` needs `far"),
        ("far = \"kica2024\"\nfar_preset = \"nope\"\n", "far_preset"),
        ("far = \"kica2024\"\n[material.far_params]\nnope = 1\n", "`far_params`: parameter `far_nope`"),
    ] {
        let e = Scene::from_toml(&format!("{base}{extra}"), "t.toml").unwrap_err().0;
        assert!(e.contains(want), "{extra}: {e}");
    }
    // set_far: on, off (the near values kept), on again with the band kept.
    let mut mat = s.materials[0].clone();
    mat.set_far(None).unwrap();
    assert_eq!(mat.method.id, "deliot2023");
    assert_eq!(mat.params.get("log_microfacet_density"), Some(17.0));
    mat.set_far(Some(glints_methods::method("shopf").unwrap())).unwrap();
    assert_eq!(mat.method.id, "deliot2023+shopf");
    assert_eq!(mat.params.get("log_microfacet_density"), Some(17.0));
    mat.params.set("band_start", 10.0).unwrap();
    mat.set_far(Some(glints_methods::method("kica2024").unwrap())).unwrap();
    assert_eq!(mat.params.get("band_start"), Some(10.0));
    // set_method with a hybrid preset: its values stay, the far roughness takes the alpha.
    let h = glints_methods::method("deliot2023+kica2024").unwrap();
    mat.set_method(h, "early").unwrap();
    assert_eq!(mat.params.get("band_start"), Some(glints_methods::hybrid::EARLY_BAND.0));
    assert_eq!(mat.params.get("far_roughness_y"), Some(f64::from(0.35f32)));
}
