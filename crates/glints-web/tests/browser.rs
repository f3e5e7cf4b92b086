//! The page in a real browser: headless Chromium (Debian's `chromium-headless-shell`, WebGPU on
//! its bundled SwiftShader) loads `target/web/index.html?test` (built by `scripts/web.sh build`,
//! which `scripts/test.sh` runs first) from a server on 127.0.0.1 that this test runs. The page
//! switches through every method and posts back, per method, the (smooth lobe, method) image
//! pair of the contract suite's plane and sphere (linear RGBA f32) and its own canvas
//! (sRGB RGBA8), plus every console error and warning. The test then judges:
//! - each pair with `glints_render::sparkle` (`measure` + `judge`), the native contract
//!   suite's `sparkles_where_declared` rule: a lit highlight of the smooth lobe, and sparkles in
//!   it for the methods whose contract declares them;
//! - each canvas: the object lit (bright pixels, not the background alone);
//! - the console: no error, no WebGPU validation message.
//!
//! Skipped, loudly, only outside CI when the page is not built or the browser is absent; in CI
//! (`CI` set) both are required. `GLINTS_WEB_BREAK=<id>:<compile|dark>` loads the page with a
//! broken copy of that method (`?break=`): the test must then fail, naming it.
//! `GLINTS_WEB_SCREENSHOT=<file.png>` also saves the page (the gallery of every method) as the
//! headless browser shows it.

use glints_methods::methods;
use glints_render::sparkle;
use std::collections::HashMap;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// What the page posted.
#[derive(Default)]
struct Posted {
    bodies: HashMap<String, Vec<u8>>,
    logs: Vec<(String, String)>,
    done: bool,
    /// The screenshot step holds `/hold` open until the page is ready (see `screenshot`).
    ready: bool,
}

type Shared = Arc<Mutex<Posted>>;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/web")
}

fn browser() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("GLINTS_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path).map(|d| d.join("chromium-headless-shell")).find(|p| p.is_file())
}

fn content_type(p: &Path) -> &'static str {
    match p.extension().and_then(|e| e.to_str()) {
        Some("html") => "text/html; charset=utf-8",
        Some("js") => "text/javascript",
        Some("wasm") => "application/wasm",
        _ => "application/octet-stream",
    }
}

fn respond(s: &mut TcpStream, status: &str, ctype: &str, body: &[u8]) {
    let head = format!("HTTP/1.1 {status}\r\nContent-Type: {ctype}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n", body.len());
    let _ = s.write_all(head.as_bytes()).and_then(|_| s.write_all(body));
}

/// One request: GET serves `target/web/` (and `/hold`), POST stores the body under its path.
fn handle(stream: TcpStream, shared: Shared, dir: PathBuf) {
    let _ = stream.set_read_timeout(Some(Duration::from_secs(60)));
    let mut r = BufReader::new(stream);
    let mut line = String::new();
    if r.read_line(&mut line).is_err() {
        return;
    }
    let mut parts = line.split_whitespace();
    let (method, target) = (parts.next().unwrap_or("").to_string(), parts.next().unwrap_or("/").to_string());
    let mut len = 0usize;
    loop {
        let mut h = String::new();
        if r.read_line(&mut h).is_err() || h == "\r\n" || h.is_empty() {
            break;
        }
        if let Some((k, v)) = h.split_once(':') {
            if k.eq_ignore_ascii_case("content-length") {
                len = v.trim().parse().unwrap_or(0);
            }
        }
    }
    let path = target.split('?').next().unwrap_or("/").to_string();
    let mut body = vec![0u8; len.min(64 << 20)];
    if r.read_exact(&mut body).is_err() {
        return;
    }
    let mut s = r.into_inner();
    if method == "POST" {
        let mut p = shared.lock().unwrap();
        if let Some(level) = path.strip_prefix("/log/") {
            let text = String::from_utf8_lossy(&body).into_owned();
            eprintln!("page {level}: {text}");
            p.logs.push((level.to_string(), text));
        } else if path == "/done" {
            p.done = true;
        } else if path == "/ready" {
            p.ready = true;
        } else {
            p.bodies.insert(path, body);
        }
        drop(p);
        respond(&mut s, "200 OK", "text/plain", b"ok");
        return;
    }
    if path == "/hold" {
        // Answered once the page says it is ready: the screenshot waits for the load event.
        let t0 = Instant::now();
        while !shared.lock().unwrap().ready && t0.elapsed() < Duration::from_secs(600) {
            std::thread::sleep(Duration::from_millis(100));
        }
        respond(&mut s, "200 OK", "text/css", b"");
        return;
    }
    let rel = if path == "/" { "index.html" } else { path.trim_start_matches('/') };
    if rel.contains("..") {
        respond(&mut s, "403 Forbidden", "text/plain", b"no");
        return;
    }
    let file = dir.join(rel);
    match std::fs::read(&file) {
        Ok(b) => respond(&mut s, "200 OK", content_type(&file), &b),
        Err(_) => respond(&mut s, "404 Not Found", "text/plain", b"not found"),
    }
}

/// Serves on 127.0.0.1 (a free port), one thread per connection; returns the port.
fn serve(shared: Shared) -> u16 {
    let l = TcpListener::bind("127.0.0.1:0").expect("bind 127.0.0.1");
    let port = l.local_addr().unwrap().port();
    let dir = root();
    std::thread::spawn(move || {
        for c in l.incoming().flatten() {
            let (sh, d) = (shared.clone(), dir.clone());
            std::thread::spawn(move || handle(c, sh, d));
        }
    });
    port
}

/// Chromium's flags for WebGPU on its bundled SwiftShader, without a GPU or a display.
fn chromium(exe: &Path, profile: &Path, extra: &[String], url: &str) -> Child {
    let mut c = Command::new(exe);
    c.args([
        "--no-sandbox",
        "--enable-unsafe-webgpu",
        "--enable-features=Vulkan",
        "--use-vulkan=swiftshader",
        "--use-webgpu-adapter=swiftshader",
        "--enable-logging=stderr",
        "--v=0",
        "--window-size=1280,800",
        "--no-first-run",
        "--disable-gpu-watchdog",
    ]);
    c.arg(format!("--user-data-dir={}", profile.display()));
    c.args(extra).arg(url).stdin(Stdio::null()).stdout(Stdio::null()).stderr(Stdio::piped());
    // Its own process group, so that `stop` can end the GPU and renderer processes too: killing
    // only the main process left the GPU process spinning after the test (session 7).
    std::os::unix::process::CommandExt::process_group(&mut c, 0);
    c.spawn().unwrap_or_else(|e| panic!("cannot start {} ({e})", exe.display()))
}

/// Ends the browser and every process it started (its process group, set at spawn).
fn stop(child: &mut Child) {
    let _ = Command::new("kill").args(["-KILL", "--", &format!("-{}", child.id())]).status();
    let _ = child.kill();
    let _ = child.wait();
}

/// Collects the browser's stderr (its console and GPU process messages) on a thread.
fn collect_stderr(child: &mut Child) -> Arc<Mutex<Vec<String>>> {
    let lines = Arc::new(Mutex::new(Vec::new()));
    let err = child.stderr.take().expect("piped");
    let l = lines.clone();
    std::thread::spawn(move || {
        for line in BufReader::new(err).lines().map_while(Result::ok) {
            l.lock().unwrap().push(line);
        }
    });
    lines
}

fn f32s(b: &[u8]) -> Vec<[f32; 4]> {
    b.chunks_exact(16).map(|p| std::array::from_fn(|i| f32::from_le_bytes(p[4 * i..4 * i + 4].try_into().unwrap()))).collect()
}

/// Whether the page and the browser are here; in CI they must be.
fn prerequisites() -> Option<PathBuf> {
    let ci = std::env::var_os("CI").is_some_and(|v| !v.is_empty() && v != "false");
    let built = root().join("index.html").is_file() && root().join("glints_web_bg.wasm").is_file();
    let exe = browser();
    let missing = match (built, &exe) {
        (true, Some(_)) => return exe,
        (false, _) => format!("the page is not built ({} missing): run scripts/web.sh build (scripts/test.sh does)", root().join("glints_web_bg.wasm").display()),
        (true, None) => "chromium-headless-shell is not on PATH (Debian: apt-get install chromium-headless-shell; scripts/test.sh installs it)".to_string(),
    };
    if ci {
        panic!("browser test: {missing}");
    }
    eprintln!("\n*** SKIPPED: the browser test did not run: {missing} ***\n");
    None
}

#[test]
fn every_method_renders_and_sparkles_in_a_real_browser() {
    let Some(exe) = prerequisites() else { return };
    let shared: Shared = Arc::default();
    let port = serve(shared.clone());
    let profile = tempdir("profile");
    let mut url = format!("http://127.0.0.1:{port}/index.html?test");
    if let Ok(b) = std::env::var("GLINTS_WEB_BREAK") {
        url.push_str(&format!("&break={b}"));
        eprintln!("browser test: loading the page with a broken copy of a method (GLINTS_WEB_BREAK={b}); it must fail");
    }
    let t0 = Instant::now();
    let mut child = chromium(&exe, &profile, &[], &url);
    let stderr = collect_stderr(&mut child);
    let limit = Duration::from_secs(std::env::var("GLINTS_WEB_TIMEOUT_S").ok().and_then(|s| s.parse().ok()).unwrap_or(1200));
    while !shared.lock().unwrap().done && t0.elapsed() < limit {
        if let Ok(Some(st)) = child.try_wait() {
            stop(&mut child);
            panic!("the browser exited early ({st}); its output:\n{}", stderr.lock().unwrap().join("\n"));
        }
        std::thread::sleep(Duration::from_millis(200));
    }
    stop(&mut child);
    let elapsed = t0.elapsed();
    let p = shared.lock().unwrap();
    let browser_log = stderr.lock().unwrap().clone();
    let mut failures = Vec::new();
    if !p.done {
        failures.push(format!("the page did not finish within {} s", limit.as_secs()));
    }
    eprintln!("browser test: page ran {:.1} s", elapsed.as_secs_f64());
    for (level, text) in &p.logs {
        // The page's own notice of a requested broken copy is expected; anything else is not.
        if level == "error" || (level == "warn" && !text.contains("replaced by a broken copy")) {
            failures.push(format!("console {level}: {text}"));
        }
    }
    // WebGPU messages the browser itself logs (validation errors of the device it reports in
    // the console) reach its stderr with --enable-logging.
    for l in &browser_log {
        let low = l.to_ascii_lowercase();
        if low.contains("webgpu") && (low.contains("validation") || low.contains("invalid") || low.contains("error")) && !low.contains("replaced by a broken copy") {
            failures.push(format!("browser: {l}"));
        }
    }
    for m in methods() {
        for scene in ["plane", "sphere"] {
            let get = |k: &str| p.bodies.get(&format!("/probe/{}/{scene}/{k}/160", m.id)).map(|b| f32s(b));
            let (Some(a), Some(b)) = (get("smooth"), get("method")) else {
                failures.push(format!("{} {scene}: the page posted no image pair", m.id));
                continue;
            };
            if let Some(px) = a.iter().chain(&b).find(|p| !p.iter().all(|c| c.is_finite() && *c >= 0.0)) {
                failures.push(format!("{} {scene}: a pixel is {px:?} (non-finite or negative)", m.id));
                continue;
            }
            match sparkle::measure(&a, &b, 160, 160) {
                Ok(x) => {
                    eprintln!("browser {} {scene}: {}", m.id, x.describe());
                    if let Err(e) = sparkle::judge(&m.contract, &x, true) {
                        failures.push(format!("{} {scene}: {e}", m.id));
                    }
                }
                Err(e) => failures.push(format!("{} {scene}: {e}", m.id)),
            }
        }
        let canvas = p.bodies.iter().find(|(k, _)| k.starts_with(&format!("/canvas/{}/", m.id)));
        match canvas {
            None => failures.push(format!("{}: the page posted no canvas image", m.id)),
            Some((k, px)) => {
                let n = px.len() / 4;
                let lum = |i: usize| 0.2126 * f64::from(px[4 * i]) + 0.7152 * f64::from(px[4 * i + 1]) + 0.0722 * f64::from(px[4 * i + 2]);
                let bright = (0..n).filter(|&i| lum(i) > 128.0).count();
                let lit = (0..n).filter(|&i| lum(i) > 30.0).count();
                eprintln!("browser {} canvas {k}: {lit} of {n} pixels lit, {bright} bright", m.id);
                // Not black and not the background alone: a lit object with a highlight. (How
                // much of the dark sphere's diffuse clears the "lit" level depends on the
                // method: wang2016 measured 3108 lit pixels, `none` 11250, at 980x774.)
                if n == 0 || bright < 20 || lit < 1000 {
                    failures.push(format!("{}: the canvas shows no lit object ({lit} of {n} pixels lit, {bright} bright)", m.id));
                }
            }
        }
    }
    if let Some(t) = p.bodies.get("/timing") {
        eprintln!("browser timing: {}", String::from_utf8_lossy(t));
    }
    drop(p);
    if let Some(out) = std::env::var_os("GLINTS_WEB_SCREENSHOT") {
        if let Err(e) = screenshot(&exe, Path::new(&out)) {
            failures.push(format!("screenshot: {e}"));
        }
    }
    let _ = std::fs::remove_dir_all(&profile);
    assert!(failures.is_empty(), "the page failed in the browser:\n  {}", failures.join("\n  "));
}

/// The page's gallery (every method) as headless Chromium shows it: `--screenshot` is taken at
/// the load event, which a stylesheet link to `/hold` delays until the page posts `/ready`.
fn screenshot(exe: &Path, out: &Path) -> Result<(), String> {
    let shared: Shared = Arc::default();
    let port = serve(shared.clone());
    let profile = tempdir("shot");
    let tmp = out.with_extension("tmp.png");
    let url = format!("http://127.0.0.1:{port}/index.html?gallery&hold");
    let mut child = chromium(exe, &profile, &[format!("--screenshot={}", tmp.display()), "--hide-scrollbars".into()], &url);
    let _log = collect_stderr(&mut child);
    let t0 = Instant::now();
    let st = loop {
        if let Ok(Some(st)) = child.try_wait() {
            break st;
        }
        if t0.elapsed() > Duration::from_secs(600) {
            stop(&mut child);
            return Err("the browser did not finish within 600 s".into());
        }
        std::thread::sleep(Duration::from_millis(200));
    };
    stop(&mut child);
    let _ = std::fs::remove_dir_all(&profile);
    if !st.success() || !tmp.is_file() {
        return Err(format!("chromium --screenshot failed ({st})"));
    }
    std::fs::rename(&tmp, out).map_err(|e| format!("{}: {e}", out.display()))?;
    eprintln!("browser screenshot: {}", out.display());
    Ok(())
}

fn tempdir(what: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("glints-web-{what}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}
