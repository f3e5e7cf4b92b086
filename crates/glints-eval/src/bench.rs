//! `glints bench`: runs the configurations, writes each finished one to a sidecar JSON-lines
//! file (`<json>.parts.jsonl`) so an interrupted run resumes (`--resume`), then merges them into
//! the JSON file and, with `--report`, the Markdown report and its plots.

use crate::scenarios::{self, OBJECTS, SWEEP_LIGHTS, Variant};
use crate::stats::{self, FrameStats};
use anyhow::{Context, Result, anyhow};
use glints_render::{FrameSettings, Renderer, ShadingPath, Targets};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The options of `glints bench`.
#[derive(clap::Args, Clone, Debug)]
pub struct BenchArgs {
    /// Scenarios: 1, 1rect (scenario 1 under a rect light of the same power), 2, 3, sweep (light
    /// count), repeat (scenario 3 again), or all; comma-separated.
    #[arg(long, default_value = "all", value_delimiter = ',')]
    pub scenario: Vec<String>,
    /// Image size WIDTHxHEIGHT in pixels.
    #[arg(long, default_value = "3840x2160", allow_hyphen_values = true)]
    pub size: String,
    /// Timed frames per configuration (scenario 3: the 31 s camera loop at 31 s / N steps).
    #[arg(long, default_value_t = 100)]
    pub frames: usize,
    /// Warm-up frames per configuration (not timed).
    #[arg(long, default_value_t = 10)]
    pub warmup: usize,
    /// Shading path: forward, deferred or both.
    #[arg(long, default_value = "both")]
    pub path: String,
    /// Variants: none, <id> (the method), <id>:off (its pipeline, glints off) and <id>@<preset>
    /// (the method with a built-in preset); default: none, both variants of every registered
    /// method, and kica2024@texture (kica2024 with its noise texture instead of runtime noise).
    #[arg(long, value_delimiter = ',')]
    pub methods: Vec<String>,
    /// The merged results (JSON); finished configurations go to <json>.parts.jsonl as they finish.
    #[arg(long, default_value = "bench.json")]
    pub json: PathBuf,
    /// Markdown report to write (plots go next to it as PNGs).
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Keep configurations already in <json>.parts.jsonl and run only the missing ones.
    #[arg(long)]
    pub resume: bool,
    /// Render nothing: rebuild --json and --report from <json>.parts.jsonl.
    #[arg(long)]
    pub report_only: bool,
    /// Where the time goes, per method: adds `<id>:off` and `<id>:prepare` (the method's prepare
    /// stage in full, every light shaded by its smooth lobe) beside every `<id>` variant, and
    /// the report's breakdown table (prepare ms = `<id>:prepare` − `<id>:off`; per-light ms = the
    /// sweep's slope of `<id>` − `<id>:prepare`; memory of the visibility buffer and method textures).
    #[arg(long)]
    pub breakdown: bool,
    /// Environment lighting added to every configuration's scene: `sky` (the procedural sky
    /// with a sun) or an equirectangular .hdr / .exr file; the scenes' lights are kept. Each
    /// record then carries `env` (docs/scene-format.md, [environment]).
    #[arg(long)]
    pub env: Option<String>,
    /// Stop after this many newly finished configurations (simulates an interruption; tests).
    #[arg(long, hide = true)]
    pub stop_after: Option<usize>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Adapter {
    pub name: String,
    pub driver: String,
    pub backend: String,
}

/// One invocation's header line in the sidecar.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Header {
    pub adapter: Adapter,
    pub size: [u32; 2],
    pub date: String,
    pub command: String,
    pub timing: String,
    pub frames: usize,
    pub warmup: usize,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PassStats {
    pub median_ms: f64,
    pub p99_ms: f64,
}

/// One configuration's result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// `scenario` (scenarios 1-3), `sweep` (light count) or `repeat` (scenario 3, second run).
    pub kind: String,
    /// "1", "2", "3" or "sweep".
    pub scenario: String,
    pub object: String,
    pub method: String,
    pub path: String,
    pub lights: usize,
    /// 1, or 2 for the repeat of scenario 3.
    pub run: u32,
    /// Median of the lighting pass (forward: `forward`; deferred: `lighting`).
    pub lighting_ms: f64,
    pub passes: BTreeMap<String, PassStats>,
    /// Frame = sum of the pass times of one frame (GPU timestamps).
    pub frame_ms: FrameStats,
    pub frame_fps: FrameStats,
    pub frames: usize,
    pub warmup: usize,
    /// Scenario 3 and its repeat: every frame's time, in order (for the frame-by-frame comparison).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub series_ms: Vec<f64>,
    /// Light lists after the timed frames (`Renderer::light_stats`; scenario 3: the mean over 4
    /// camera positions of the loop). Absent in files of older versions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub light_stats: Option<LightListStats>,
    /// The configuration's GPU memory (from the renderer's allocation sizes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub memory: Option<Memory>,
    /// `--env`: the environment added to the scene (`sky` or the file); absent without one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub env: Option<String>,
}

/// Light-list statistics of a configuration (means; "pixel" = covered pixel).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LightListStats {
    /// Lights per culling tile (16×16), over all tiles.
    pub per_tile: f64,
    /// Lights in the list of a pixel's tile: the loop the shading runs.
    pub per_pixel: f64,
    /// Lights with non-zero irradiance at the pixel's point (range window, spot cone).
    pub reaching_per_pixel: f64,
    /// Lights reaching at least one pixel of a tile (the tightest tile list), over covered tiles.
    pub reaching_per_tile: f64,
    /// Before depth bounds and spot cones (the tile frustum's side planes only): per tile and per pixel.
    pub frustum_per_tile: f64,
    pub frustum_per_pixel: f64,
}

impl LightListStats {
    fn of(s: &glints_render::renderer::LightStats) -> Self {
        LightListStats {
            per_tile: s.per_tile,
            per_pixel: s.per_pixel,
            reaching_per_pixel: s.reaching_per_pixel,
            reaching_per_tile: s.reaching_per_tile,
            frustum_per_tile: s.frustum_per_tile,
            frustum_per_pixel: s.frustum_per_pixel,
        }
    }

    fn mean(all: &[LightListStats]) -> Option<Self> {
        let n = all.len() as f64;
        let m = |f: fn(&LightListStats) -> f64| all.iter().map(f).sum::<f64>() / n;
        (!all.is_empty()).then(|| LightListStats {
            per_tile: m(|s| s.per_tile),
            per_pixel: m(|s| s.per_pixel),
            reaching_per_pixel: m(|s| s.reaching_per_pixel),
            reaching_per_tile: m(|s| s.reaching_per_tile),
            frustum_per_tile: m(|s| s.frustum_per_tile),
            frustum_per_pixel: m(|s| s.frustum_per_pixel),
        })
    }
}

/// GPU memory of a configuration, bytes: what the renderer allocates for it (renderer.rs sizes).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Memory {
    /// The deferred path's visibility buffer (triangle ids, 4 B per pixel; it replaced the 64 B
    /// G-buffer); 0 on the forward path.
    pub visibility: u64,
    /// The scene's methods' precomputed textures (each method once).
    pub method_textures: u64,
    /// Light-culling lists: tiles × (lights + 1) × 4 B.
    pub light_lists: u64,
}

impl Record {
    pub fn key(&self) -> String {
        format!("{}|{}|{}|{}|{}|{}|{}{}", self.kind, self.scenario, self.object, self.method, self.path, self.lights, self.run, env_key(&self.env))
    }
}

/// The merged JSON file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BenchFile {
    pub adapter: Adapter,
    pub size: [u32; 2],
    pub date: String,
    pub command: String,
    /// Every invocation that contributed (a resumed run has several).
    pub commands: Vec<String>,
    pub timing: String,
    pub definitions: String,
    pub results: Vec<Record>,
}

pub const DEFINITIONS: &str = "Times are GPU timestamps per pass (ms). A frame is the sum of its pass times. median and p99: nearest rank. low1 / low01: the mean of the slowest 1 % / 0.1 % of frame times (at least one frame). FPS = 1000 / ms (min FPS from max ms). lighting_ms: median of the lighting pass (forward path: `forward`; deferred: `lighting`).";

/// The key's suffix of a configuration under `--env` (none without, so older keys stay).
fn env_key(env: &Option<String>) -> String {
    env.as_ref().map(|e| format!("|env={e}")).unwrap_or_default()
}

/// One configuration to run.
#[derive(Clone, Debug)]
pub struct Config {
    pub kind: &'static str,
    pub scenario: String,
    pub object: String,
    pub variant: Variant,
    pub path: ShadingPath,
    pub lights: usize,
    pub run: u32,
    /// `--env`, added to the scene.
    pub env: Option<String>,
}

impl Config {
    fn key(&self) -> String {
        format!("{}|{}|{}|{}|{}|{}|{}{}", self.kind, self.scenario, self.object, self.variant.name(), self.path.name(), self.lights, self.run, env_key(&self.env))
    }
    fn label(&self) -> String {
        let what = match self.kind {
            "sweep" => format!("sweep {} lights", self.lights),
            "repeat" => "scenario 3 (repeat)".into(),
            _ => format!("scenario {} {}", self.scenario, self.object),
        };
        format!("{what} {} {}", self.path.name(), self.variant.name())
    }
    fn scene(&self) -> Result<glints_render::Scene> {
        let mut s = match (self.kind, self.scenario.as_str()) {
            ("sweep", _) => scenarios::sweep(self.lights)?,
            (_, "1") => scenarios::scenario1(&self.object)?,
            (_, "1rect") => scenarios::scenario1_rect(&self.object)?,
            (_, "2") => scenarios::scenario2(&self.object)?,
            _ => scenarios::scenario3(),
        };
        self.variant.apply(&mut s)?;
        if let Some(e) = &self.env {
            s.environment = Some(glints_render::env::Environment::from_arg(e)?);
        }
        Ok(s)
    }
}

/// What `run` did (the tests read it).
#[derive(Clone, Debug, Default)]
pub struct Summary {
    pub planned: usize,
    pub skipped: usize,
    pub rendered: usize,
    pub stopped: bool,
}

pub fn parse_size(s: &str) -> Result<(u32, u32)> {
    Ok(glints_render::renderer::parse_size(s, "3840x2160")?)
}

/// The configurations of these options, in run order.
pub fn plan(a: &BenchArgs) -> Result<Vec<Config>> {
    parse_size(&a.size)?;
    if let Some(e) = &a.env {
        glints_render::env::Environment::from_arg(e)?;
    }
    let mut sc: Vec<&str> = Vec::new();
    for s in &a.scenario {
        match s.trim() {
            "all" => sc.extend(["1", "2", "3", "sweep", "repeat"]),
            x @ ("1" | "1rect" | "2" | "3" | "sweep" | "repeat") => sc.push(x),
            x => return Err(anyhow!("--scenario `{x}`: use 1, 1rect, 2, 3, sweep, repeat or all (comma-separated)")),
        }
    }
    let paths = match a.path.as_str() {
        "both" => vec![ShadingPath::Forward, ShadingPath::Deferred],
        p => vec![ShadingPath::parse(p).map_err(|_| anyhow!("--path `{p}`: use forward, deferred or both"))?],
    };
    let mut variants = if a.methods.is_empty() { Variant::all() } else { a.methods.iter().map(|m| Variant::parse(m.trim())).collect::<Result<Vec<_>>>()? };
    if a.breakdown {
        variants = with_breakdown(&variants);
    }
    if a.frames == 0 {
        return Err(anyhow!("--frames 0: need at least one timed frame"));
    }
    // Sweep and repeat: the plain material and the methods (glints-off variants add nothing there).
    let on: Vec<Variant> = variants.iter().copied().filter(|v| !matches!(v, Variant::Off(_))).collect();
    // The repeat checks run-to-run agreement: the breakdown's prepare-only variants add nothing there.
    let on_repeat: Vec<Variant> = on.iter().copied().filter(|v| !matches!(v, Variant::Prepare(_))).collect();
    let mut out = Vec::new();
    let mut seen = HashSet::new();
    let mut push = |c: Config| {
        if seen.insert(c.key()) {
            out.push(c);
        }
    };
    for s in sc {
        match s {
            "1" | "1rect" | "2" => {
                let lights = if s == "2" { 3 } else { 1 };
                for o in OBJECTS {
                    for &p in &paths {
                        for &v in &variants {
                            push(Config { kind: "scenario", scenario: s.into(), object: o.into(), variant: v, path: p, lights, run: 1, env: a.env.clone() });
                        }
                    }
                }
            }
            "3" | "repeat" => {
                // Scenario 3 also measures the hybrids `<near>+<far>` (issue 24) by default.
                let mut with_hybrids = variants.clone();
                if a.methods.is_empty() && s == "3" {
                    with_hybrids.extend(scenarios::hybrid_variants()?);
                }
                for &p in &paths {
                    let (kind, run, vs) = if s == "3" { ("scenario", 1, &with_hybrids) } else { ("repeat", 2, &on_repeat) };
                    for &v in vs {
                        push(Config { kind, scenario: "3".into(), object: "night".into(), variant: v, path: p, lights: 135, run, env: a.env.clone() });
                    }
                }
            }
            _ => {
                for n in SWEEP_LIGHTS {
                    for &p in &paths {
                        for &v in &on {
                            push(Config { kind: "sweep", scenario: "sweep".into(), object: "plane".into(), variant: v, path: p, lights: n, run: 1, env: a.env.clone() });
                        }
                    }
                }
            }
        }
    }
    // Output files need their folder (checked before any GPU work; files are written atomically).
    glints_render::output::check_out_dir(&a.json)?;
    if let Some(rp) = &a.report {
        glints_render::output::check_out_dir(rp)?;
    }
    Ok(out)
}

/// The breakdown's variants: after every `<id>`, its `<id>:off` (if not listed) and `<id>:prepare`.
fn with_breakdown(variants: &[Variant]) -> Vec<Variant> {
    let listed = |name: &str| variants.iter().any(|v| v.name() == name);
    let mut out = Vec::new();
    for &v in variants {
        out.push(v);
        if let Variant::On(m) = v {
            if !listed(&Variant::Off(m).name()) {
                out.push(Variant::Off(m));
            }
            if !listed(&Variant::Prepare(m).name()) {
                out.push(Variant::Prepare(m));
            }
        }
    }
    out
}

/// Bytes of a method's precomputed textures (generated once per method and process).
fn method_texture_bytes(m: &'static glints_methods::MethodInfo) -> u64 {
    static CACHE: std::sync::OnceLock<std::sync::Mutex<BTreeMap<&'static str, u64>>> = std::sync::OnceLock::new();
    let cache = CACHE.get_or_init(Default::default);
    if let Some(&b) = cache.lock().unwrap_or_else(|p| p.into_inner()).get(m.id) {
        return b;
    }
    let b = m.resources.iter().map(|r| (r.generate)(r.default_seed).bytes.len() as u64).sum();
    cache.lock().unwrap_or_else(|p| p.into_inner()).insert(m.id, b);
    b
}

/// The memory of rendering `scene` on `path` at `w`×`h` (the renderer's allocation sizes).
pub fn memory_of(scene: &glints_render::Scene, path: ShadingPath, w: u32, h: u32) -> Memory {
    use glints_render::gpu_types::TILE;
    let vis_bytes = u64::from(glints_render::renderer::VIS_FORMAT.block_copy_size(None).unwrap_or(4));
    let px = u64::from(w) * u64::from(h);
    let deferred = path == ShadingPath::Deferred;
    let mut ids: Vec<&'static glints_methods::MethodInfo> = Vec::new();
    for m in &scene.materials {
        if !ids.iter().any(|x| x.id == m.method.id) {
            ids.push(m.method);
        }
    }
    Memory {
        visibility: if deferred { px * vis_bytes } else { 0 },
        method_textures: ids.into_iter().map(method_texture_bytes).sum(),
        light_lists: u64::from(w.div_ceil(TILE) * h.div_ceil(TILE)) * (scene.lights.len() as u64 + 1) * 4,
    }
}

pub fn sidecar(json: &Path) -> PathBuf {
    let mut s = json.as_os_str().to_owned();
    s.push(".parts.jsonl");
    PathBuf::from(s)
}

/// Reads the sidecar: headers and records (a torn last line, from a kill mid-write, is ignored).
pub fn read_sidecar(path: &Path) -> Result<(Vec<Header>, Vec<Record>)> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok((vec![], vec![])),
        Err(e) => return Err(anyhow!("cannot read {}: {e}", path.display())),
    };
    let (mut headers, mut records) = (Vec::new(), Vec::new());
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        let Ok(v) = serde_json::from_str::<serde_json::Value>(line) else { continue };
        if let Some(h) = v.get("header") {
            headers.push(serde_json::from_value(h.clone()).with_context(|| format!("{}: bad header line", path.display()))?);
        } else if let Some(r) = v.get("record") {
            records.push(serde_json::from_value(r.clone()).with_context(|| format!("{}: bad record line", path.display()))?);
        }
    }
    Ok((headers, records))
}

/// Appends one line to the `--resume` sidecar. The one file not written through
/// `write_atomic`: it is append-only by design (each finished configuration is kept at once,
/// and synced, so an interrupted run resumes from there); a torn last line from a crash is
/// skipped when it is read back (`read_sidecar` ignores lines that are not JSON).
fn append(path: &Path, tag: &str, value: &impl Serialize) -> Result<()> {
    let mut f = std::fs::OpenOptions::new().create(true).append(true).open(path).with_context(|| format!("writing {}", path.display()))?;
    let line = serde_json::to_string(&serde_json::json!({ tag: value }))?;
    writeln!(f, "{line}").and_then(|_| f.sync_data()).with_context(|| format!("writing {}", path.display()))
}

/// UTC date and time of now, ISO 8601 (no calendar crate: days to civil, H. Hinnant's algorithm).
pub fn now_utc() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs() as i64).unwrap_or(0);
    let (days, rem) = (secs.div_euclid(86400), secs.rem_euclid(86400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z", rem / 3600, rem / 60 % 60, rem % 60)
}

pub fn adapter_of(r: &Renderer) -> Adapter {
    let i = &r.gpu.info;
    let driver = if i.driver_info.is_empty() { i.driver.clone() } else { format!("{} {}", i.driver, i.driver_info) };
    Adapter { name: i.name.clone(), driver, backend: format!("{:?}", i.backend).to_lowercase() }
}

fn timing_of(r: &Renderer) -> String {
    match r.timing_source() {
        glints_render::timing::TimingSource::GpuTimestamps => "GPU timestamps".into(),
        glints_render::timing::TimingSource::CpuFallback => "CPU wall time per pass (no timestamp queries)".into(),
    }
}

/// Renders one configuration: warm-up frames, then timed frames.
fn measure(r: &Renderer, t: &Targets, c: &Config, frames: usize, warmup: usize) -> Result<Record> {
    let scene = c.scene()?;
    let mut gs = r.upload(&scene)?;
    let fs = FrameSettings { path: c.path, prepare_only: matches!(c.variant, Variant::Prepare(_)), ..FrameSettings::default() };
    let night = c.scenario == "3";
    for i in 0..warmup {
        if night {
            gs.scene.camera = scenarios::night_camera(scenarios::night_time(i % frames, frames));
        }
        r.render(&gs, t, &fs)?;
    }
    let mut per_pass: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    let mut frame = Vec::with_capacity(frames);
    for i in 0..frames {
        if night {
            gs.scene.camera = scenarios::night_camera(scenarios::night_time(i, frames));
        }
        let ft = r.render(&gs, t, &fs)?;
        for p in &ft.passes {
            per_pass.entry(p.pass.to_string()).or_default().push(p.ms);
        }
        frame.push(ft.total_ms());
    }
    // Light lists, after the timed frames (a counting pass and a readback: not timed). Scenario
    // 3 moves its camera: 4 positions of the loop.
    let mut ls = Vec::new();
    if night {
        for k in 0..4 {
            gs.scene.camera = scenarios::night_camera(scenarios::night_time(k * frames / 4, frames));
            r.render(&gs, t, &fs)?;
            ls.push(LightListStats::of(&r.light_stats(&gs, t)?));
        }
    } else {
        ls.push(LightListStats::of(&r.light_stats(&gs, t)?));
    }
    let passes: BTreeMap<String, PassStats> = per_pass.iter().map(|(k, v)| (k.clone(), PassStats { median_ms: stats::median(v), p99_ms: stats::percentile(v, 99.0) })).collect();
    let lighting_ms = passes.get(c.path.lighting_pass()).map(|p| p.median_ms).unwrap_or(f64::NAN);
    let fstats = FrameStats::of(&frame);
    Ok(Record {
        kind: c.kind.into(),
        scenario: c.scenario.clone(),
        object: c.object.clone(),
        method: c.variant.name(),
        path: c.path.name().into(),
        lights: scene.lights.len(),
        run: c.run,
        lighting_ms,
        passes,
        frame_ms: fstats,
        frame_fps: fstats.fps(),
        frames,
        warmup,
        series_ms: if night { frame } else { Vec::new() },
        light_stats: LightListStats::mean(&ls),
        memory: Some(memory_of(&scene, c.path, t.width, t.height)),
        env: c.env.clone(),
    })
}

fn fmt_dur(s: f64) -> String {
    if s >= 60.0 { format!("{}m{:02}s", (s / 60.0) as u64, s as u64 % 60) } else { format!("{s:.0}s") }
}

/// Runs `glints bench`. `command` is the command line, recorded in the results.
pub fn run(r: Option<&Renderer>, a: &BenchArgs, command: &str) -> Result<Summary> {
    let (w, h) = parse_size(&a.size)?;
    let configs = plan(a)?;
    let side = sidecar(&a.json);
    let mut summary = Summary { planned: configs.len(), ..Summary::default() };
    if !a.report_only {
        let r = r.ok_or_else(|| anyhow!("glints bench needs a GPU adapter"))?;
        glints_render::renderer::check_size(&r.gpu, w, h)?;
        if a.path != "forward" {
            glints_render::renderer::check_deferred_backend(r.gpu.info.backend)?;
            glints_render::renderer::check_deferred_size(&r.gpu, w, h)?;
        }
        let header = Header { adapter: adapter_of(r), size: [w, h], date: now_utc(), command: command.into(), timing: timing_of(r), frames: a.frames, warmup: a.warmup };
        let mut done = HashSet::new();
        if a.resume {
            let (hs, recs) = read_sidecar(&side)?;
            if let Some(h0) = hs.first()
                && (h0.size != header.size || h0.adapter.name != header.adapter.name)
            {
                return Err(anyhow!(
                    "--resume: {} holds results of {}x{} on `{}`, this run is {w}x{h} on `{}`; use another --json or drop --resume",
                    side.display(),
                    h0.size[0],
                    h0.size[1],
                    h0.adapter.name,
                    header.adapter.name
                ));
            }
            done = recs.iter().map(Record::key).collect();
        } else if side.exists() {
            std::fs::remove_file(&side).with_context(|| format!("cannot replace {}", side.display()))?;
        }
        append(&side, "header", &header)?;
        let targets = Targets::new(&r.gpu, w, h)?;
        let todo: Vec<&Config> = configs.iter().filter(|c| !done.contains(&c.key())).collect();
        summary.skipped = configs.len() - todo.len();
        if summary.skipped > 0 {
            eprintln!("resuming: {} of {} configurations already done in {}", summary.skipped, configs.len(), side.display());
        }
        let start = Instant::now();
        for (k, c) in todo.iter().enumerate() {
            if a.stop_after.is_some_and(|n| k >= n) {
                summary.stopped = true;
                break;
            }
            let el = start.elapsed().as_secs_f64();
            let eta = if k > 0 { format!(", ETA {}", fmt_dur(el / k as f64 * (todo.len() - k) as f64)) } else { String::new() };
            let width = 40;
            let filled = width * k / todo.len().max(1);
            eprint!("\r\x1b[2K[{}{}] {}/{} {} ({}{eta})", "#".repeat(filled), "-".repeat(width - filled), k + 1, todo.len(), c.label(), fmt_dur(el));
            let _ = std::io::stderr().flush();
            let rec = measure(r, &targets, c, a.frames, a.warmup).with_context(|| c.label())?;
            append(&side, "record", &rec)?;
            summary.rendered += 1;
        }
        eprintln!("\r\x1b[2K{} configurations rendered, {} resumed, in {}", summary.rendered, summary.skipped, fmt_dur(start.elapsed().as_secs_f64()));
        if summary.stopped {
            eprintln!("stopped after {} configurations (--stop-after); run again with --resume to finish", summary.rendered);
            return Ok(summary);
        }
    }
    let file = merge(&side)?;
    let text = serde_json::to_string_pretty(&file)?;
    glints_render::output::write_bytes_atomic(&a.json, text.as_bytes())?;
    glints_methods::outln!("wrote {} ({} results, {}x{}, {})", a.json.display(), file.results.len(), file.size[0], file.size[1], file.adapter.name);
    if let Some(rp) = &a.report {
        let files = crate::report::write(&file, rp)?;
        glints_methods::outln!("wrote {} and {} plots", rp.display(), files.len());
    }
    Ok(summary)
}

/// The sidecar merged into one file: the last header's metadata, every record once (last wins),
/// in the order they were first written.
pub fn merge(side: &Path) -> Result<BenchFile> {
    let (headers, records) = read_sidecar(side)?;
    let last = headers.last().ok_or_else(|| anyhow!("{}: no results yet; run glints bench first", side.display()))?;
    let mut order: Vec<String> = Vec::new();
    let mut by_key: BTreeMap<String, Record> = BTreeMap::new();
    for r in records {
        let k = r.key();
        if !by_key.contains_key(&k) {
            order.push(k.clone());
        }
        by_key.insert(k, r);
    }
    let results = order.iter().filter_map(|k| by_key.remove(k)).collect();
    let mut commands: Vec<String> = Vec::new();
    for h in &headers {
        if !commands.contains(&h.command) {
            commands.push(h.command.clone());
        }
    }
    Ok(BenchFile {
        adapter: last.adapter.clone(),
        size: last.size,
        date: last.date.clone(),
        command: last.command.clone(),
        commands,
        timing: last.timing.clone(),
        definitions: DEFINITIONS.into(),
        results,
    })
}
