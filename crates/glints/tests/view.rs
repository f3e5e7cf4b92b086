//! `glints view` end to end under a virtual X server (Xvfb) on the software Vulkan driver: the
//! real window opens, runs the frames, saves what it showed (UI included) and exits 0, and the 3D
//! view's region of each screenshot has an image in it. Xvfb missing is a failure, not a skip
//! (scripts/setup.sh installs it).

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// An Xvfb server on a free display number (it picks one and prints it: -displayfd).
struct Xvfb {
    child: Child,
    display: String,
}

impl Xvfb {
    fn start() -> Xvfb {
        let mut child = Command::new("Xvfb")
            .args(["-displayfd", "1", "-screen", "0", "1600x1000x24", "-nolisten", "tcp"])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb is needed for the viewer test: apt-get install xvfb (scripts/setup.sh does it)");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).expect("read Xvfb's display number");
        let n: u32 = line.trim().parse().unwrap_or_else(|_| panic!("Xvfb printed `{line}` instead of a display number"));
        Xvfb { child, display: format!(":{n}") }
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("glints-view-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Runs `glints view ARGS` on the display; returns stdout. Fails after 10 minutes.
fn view(x: &Xvfb, args: &[&str]) -> String {
    let out = tmp(&format!("{}.out", args.join("_").replace(['/', '.'], "")));
    let err = out.with_extension("err");
    let mut c = Command::new(env!("CARGO_BIN_EXE_glints"))
        .arg("view")
        .args(args)
        .env("GLINTS_BACKEND", "vulkan")
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .stdout(std::fs::File::create(&out).unwrap())
        .stderr(std::fs::File::create(&err).unwrap())
        .spawn()
        .expect("run glints view");
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = c.try_wait().unwrap() {
            break s;
        }
        if t0.elapsed() > Duration::from_secs(600) {
            let _ = c.kill();
            panic!("glints view {args:?} ran longer than 10 minutes");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let stdout = std::fs::read_to_string(&out).unwrap();
    let stderr = std::fs::read_to_string(&err).unwrap();
    assert!(status.success(), "glints view {args:?}: {status}\nstdout:\n{stdout}\nstderr:\n{stderr}");
    println!("glints view {args:?}: {:.1} s\n{stdout}", t0.elapsed().as_secs_f64());
    stdout
}

/// A rectangle as the viewer reports it: `<what> at x=X y=Y w=W h=H px`.
fn rect_of(stdout: &str, what: &str) -> [u32; 4] {
    let line = stdout.lines().find(|l| l.contains(what)).unwrap_or_else(|| panic!("no `{what}` in:\n{stdout}"));
    let line = &line[line.find(what).unwrap()..];
    let num = |key: &str| -> u32 {
        let rest = &line[line.find(key).unwrap_or_else(|| panic!("no {key} in {line}")) + key.len()..];
        rest.split(|c: char| !c.is_ascii_digit()).next().unwrap().parse().unwrap()
    };
    [num(" x="), num(" y="), num(" w="), num(" h=")]
}

/// Luminance statistics of the 3D view's pixels outside the overlay (whose text alone would
/// make any region look "not flat"): (mean, standard deviation, 99th percentile, distinct levels).
fn region_stats(path: &std::path::Path, stdout: &str) -> (f64, f64, u8, usize) {
    let [x, y, w, h] = rect_of(stdout, "3D view at");
    let [ox, oy, ow, oh] = rect_of(stdout, "overlay at");
    let img = image::open(path).unwrap().to_rgb8();
    assert!(x + w <= img.width() && y + h <= img.height(), "3D view {x},{y} {w}x{h} outside the {}x{} screenshot", img.width(), img.height());
    // The screenshot is the window: the UI panels take part of it, so the view is smaller.
    assert!(w * h < img.width() * img.height(), "the screenshot has no UI outside the 3D view");
    let mut lum: Vec<u8> = Vec::new();
    for yy in y..y + h {
        for xx in x..x + w {
            if (ox..ox + ow).contains(&xx) && (oy..oy + oh).contains(&yy) {
                continue;
            }
            let p = img.get_pixel(xx, yy).0;
            lum.push(((u32::from(p[0]) * 3 + u32::from(p[1]) * 6 + u32::from(p[2])) / 10) as u8);
        }
    }
    // At least a third of the view is left to judge.
    assert!(lum.len() * 3 >= (w * h) as usize, "the overlay covers most of the 3D view");
    let n = lum.len() as f64;
    let mean = lum.iter().map(|&v| f64::from(v)).sum::<f64>() / n;
    let sd = (lum.iter().map(|&v| (f64::from(v) - mean).powi(2)).sum::<f64>() / n).sqrt();
    let mut sorted = lum.clone();
    sorted.sort_unstable();
    let p99 = sorted[(sorted.len() * 99) / 100];
    sorted.dedup();
    (mean, sd, p99, sorted.len())
}

#[test]
fn night_and_split_screenshots_show_the_scene() {
    let x = Xvfb::start();
    // The two commands of issue 7, in a smaller window (720x480 instead of 1280x800) so the
    // software rasterizer's frames cost CI about a third: the night scene at the default size
    // takes ~8 s a frame on a loaded 2-core lavapipe machine.
    let night = tmp("night.png");
    let so = view(&x, &["--scene", "night", "--frames", "60", "--size", "720x480", "--screenshot", night.to_str().unwrap()]);
    let (mean, sd, p99, levels) = region_stats(&night, &so);
    println!("night: mean {mean:.1}, sd {sd:.1}, p99 {p99}, {levels} levels");
    // Not black: lamp pools and lit snow reach well above the dark sky (~10/255); not flat: a
    // uniform clear colour (a frame never copied in) would give sd 0 and one level.
    assert!(p99 >= 40, "night view is black: p99 luminance {p99}");
    assert!(sd >= 3.0 && levels >= 32, "night view is flat: sd {sd:.1}, {levels} levels");

    let split = tmp("split.png");
    let so = view(&x, &["--scene", "comparison", "--split", "--frames", "30", "--size", "720x480", "--screenshot", split.to_str().unwrap()]);
    let (mean, sd, p99, levels) = region_stats(&split, &so);
    println!("split: mean {mean:.1}, sd {sd:.1}, p99 {p99}, {levels} levels");
    assert!(p99 >= 40, "split view is black: p99 luminance {p99}");
    assert!(sd >= 3.0 && levels >= 32, "split view is flat: sd {sd:.1}, {levels} levels");
}

#[test]
fn a_gltf_file_opens_framed_and_lit() {
    // `glints view --scene FILE.gltf`: the file's two cubes, framed by the default camera and
    // lit by the default light. Would catch a refused path, a camera that misses the content
    // (a flat background) or a scene without light (black cubes).
    let x = Xvfb::start();
    let gltf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/test/two-cubes.gltf");
    let shot = tmp("gltf.png");
    let so = view(&x, &["--scene", gltf, "--frames", "5", "--size", "640x400", "--screenshot", shot.to_str().unwrap()]);
    let (mean, sd, p99, levels) = region_stats(&shot, &so);
    println!("gltf: mean {mean:.1}, sd {sd:.1}, p99 {p99}, {levels} levels");
    assert!(p99 >= 40, "glTF view is black: p99 luminance {p99}");
    assert!(sd >= 3.0 && levels >= 16, "glTF view is flat: sd {sd:.1}, {levels} levels");
}

#[test]
fn a_hostile_scene_file_fails_with_the_loaders_message() {
    // A glTF whose buffer is shorter than it says, and a scene file with a bad key: refused
    // before a window opens, with the loader's message (the window's Open shows the same text
    // and keeps the current scene).
    let dir = tmp("hostile");
    std::fs::create_dir_all(&dir).unwrap();
    let gltf = dir.join("short.gltf");
    std::fs::write(&gltf, r#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":1000,"uri":"data:application/octet-stream;base64,AAAA"}]}"#).unwrap();
    let toml = dir.join("bad.toml");
    std::fs::write(&toml, "[[material]]\nname = \"m\"\ncolour = [1, 0, 0]\n").unwrap();
    for (file, needle) in [(&gltf, "short.gltf"), (&toml, "colour")] {
        let o = Command::new(env!("CARGO_BIN_EXE_glints")).args(["view", "--scene", file.to_str().unwrap()]).env("DISPLAY", ":9999").output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{file:?}: {err}");
        assert!(err.contains(needle) && err.contains("--scene") && !err.contains("panicked"), "{file:?}: stderr lacks `{needle}`:\n{err}");
    }
}

#[test]
fn bad_viewer_options_fail_before_a_window_opens() {
    // Checked without a display: each message names the option and the fix.
    let run = |args: &[&str]| Command::new(env!("CARGO_BIN_EXE_glints")).arg("view").args(args).env("DISPLAY", ":9999").output().unwrap();
    for (args, needle) in [
        (&["--scene", "moon"][..], "--scene `moon`: unknown scene `moon`"),
        (&["--scene", "/no/such/scene.toml"][..], "cannot be read"),
        (&["--method", "nope"][..], "--method"),
        (&["--path", "sideways"][..], "--path `sideways` is unknown"),
        (&["--screenshot", "x.png"][..], "needs --frames N"),
        (&["--frames", "0"][..], "--frames 0"),
        (&["--size", "10x10"][..], "--size `10x10`"),
        (&["--frames", "1", "--screenshot", "x.jpg"][..], "x.jpg"),
    ] {
        let o = run(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(needle) && !err.contains("panicked"), "{args:?}: stderr lacks `{needle}`:\n{err}");
    }
}
