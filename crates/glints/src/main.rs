//! `glints` — render, compare and inspect glint methods. Run `glints --help`.

mod compare;
mod label;

use anyhow::{Context, Result, anyhow};
use clap::{Args, Parser, Subcommand};
use glints_methods::{out, outln};
use glints_render::{FrameSettings, Gpu, GpuOptions, Renderer, Scene, ShadingPath, ToneMap};
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Parser)]
#[command(name = "glints", version, about = "Real-time glinty materials: render, compare and measure glint methods")]
struct Cli {
    #[command(flatten)]
    gpu: GpuArgs,
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Args)]
struct GpuArgs {
    /// Graphics backend: vulkan, metal, dx12, gl or all (default: all; env GLINTS_BACKEND).
    #[arg(long, global = true)]
    backend: Option<String>,
    /// Adapter to use: its index or part of its name (default: the fastest found, software last).
    #[arg(long, global = true)]
    adapter: Option<String>,
}

#[derive(Args, Clone)]
struct ViewArgs {
    /// Image size WIDTHxHEIGHT in pixels.
    #[arg(long, default_value = "512x512", allow_hyphen_values = true)]
    size: String,
    /// Exposure in stops (EV): the tone mapper sees radiance * 2^EV.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    exposure: f32,
    /// Tone mapper for PNG output: aces, neutral or clamp (EXR is always linear).
    #[arg(long, default_value = "aces")]
    tonemap: String,
    /// Shading path: forward (fragment shading) or deferred (visibility buffer, compute lighting).
    #[arg(long, default_value = "forward")]
    path: String,
    /// Turn tiled light culling off: every pixel loops over every light (a reference).
    #[arg(long)]
    no_cull: bool,
}

#[derive(Subcommand)]
enum Cmd {
    /// Render one scene with one method and preset to a PNG (sRGB) or EXR (linear) file.
    Render {
        /// Built-in scene (compare, plane, sphere, cube, capsule, model, softbox), night (the bench's scenario 3) or a .toml scene file.
        #[arg(long, default_value = "sphere")]
        scene: String,
        /// Glint method id for every glinty material (see `glints methods`); default: the scene's.
        #[arg(long)]
        method: Option<String>,
        /// Preset name or .toml preset file (default: `default`); without --method, a preset
        /// file's own `method` is used.
        #[arg(long)]
        preset: Option<String>,
        /// Camera override yaw,pitch,distance (degrees, degrees, world units).
        #[arg(long, allow_hyphen_values = true)]
        camera: Option<String>,
        /// Material seed: material i gets seed N + i.
        #[arg(long)]
        seed: Option<u32>,
        /// Environment lighting: `sky` (the procedural sky with a sun) or an equirectangular
        /// .hdr / .exr file; replaces the scene's [environment] (docs/scene-format.md).
        #[arg(long)]
        env: Option<String>,
        #[command(flatten)]
        view: ViewArgs,
        /// Output file: .png or .exr.
        #[arg(long)]
        out: PathBuf,
    },
    /// Render every method side by side on the comparison scene into one labelled image.
    Compare {
        /// Size of each tile, WIDTHxHEIGHT.
        #[arg(long, default_value = "384x384", allow_hyphen_values = true)]
        size: String,
        /// Output image (.png).
        #[arg(long, default_value = "compare.png")]
        out: PathBuf,
        /// Methods to show (comma-separated ids; default: all).
        #[arg(long, value_delimiter = ',')]
        methods: Vec<String>,
        /// Exposure in stops (EV).
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        exposure: f32,
        /// Shading path: forward or deferred.
        #[arg(long, default_value = "forward")]
        path: String,
        /// Environment lighting: `sky` (the procedural sky with a sun) or an equirectangular
        /// .hdr / .exr file, added to the comparison scene (its lights are kept).
        #[arg(long)]
        env: Option<String>,
    },
    /// List every method with its parameter table and presets.
    Methods {
        /// Only this method.
        id: Option<String>,
        /// Print the static operation counts of `<id>_prepare` and `<id>_eval` instead
        /// (counted from the WGSL through naga's IR; docs/integration.md "Operation counts").
        #[arg(long)]
        ops: bool,
    },
    /// List the GPU adapters found, in the order they are preferred.
    Adapters,
    /// The interactive comparison viewer (a window): split view, parameters, presets, night demo.
    /// Scripted: --frames N --screenshot out.png saves the window after N frames and exits.
    View(glints_view::ViewerArgs),
    /// Benchmark the thesis's scenarios (SPEC §4): per-pass GPU times, JSON, report, plots.
    Bench(glints_eval::BenchArgs),
    /// Image quality against an explicit-flake reference (SPEC §5): energy, contrast, glint count, flicker, zoom jumps, patterns, seams, non-finite outputs.
    Quality(glints_eval::QualityArgs),
    /// Generate a method's precomputed data (deterministic from the seed), one file per texture;
    /// `glints lut ltc` fits the area lights' LTC table (docs/ltc.md) and prints its error.
    Lut {
        /// Method id (see `glints methods`), or `ltc` for the LTC table of area lights.
        method: String,
        /// Seed of the generator (default: the method's own default seed).
        #[arg(long)]
        seed: Option<u64>,
        /// Output folder (created if missing); files are named <method>-<resource>.glut (format: docs/lut-format.md).
        #[arg(long, default_value = ".")]
        out: PathBuf,
    },
    /// Export the method library as shader code for other engines, one file per method
    /// (docs/integration.md), and the methods' precomputed data as EXR + JSON.
    Export {
        /// glsl, hlsl, msl, spirv, wgsl, or all.
        #[arg(long)]
        target: String,
        /// Method id (see `glints methods`) or all.
        #[arg(long, default_value = "all")]
        method: String,
        /// Output folder (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Do not write the precomputed data (EXR + JSON).
        #[arg(long)]
        no_data: bool,
    },
}

/// Parses WIDTHxHEIGHT.
pub fn parse_size(s: &str) -> Result<(u32, u32)> {
    Ok(glints_render::renderer::parse_size(s, "512x512")?)
}

fn gpu_options(a: &GpuArgs) -> Result<GpuOptions> {
    Ok(GpuOptions { backends: a.backend.as_deref().map(GpuOptions::parse_backend).transpose()?, adapter: a.adapter.clone() })
}

fn settings(v: &ViewArgs) -> Result<FrameSettings> {
    if !v.exposure.is_finite() || v.exposure.abs() > 64.0 {
        return Err(anyhow!("--exposure {}: must be a finite number of stops in [-64, 64]", v.exposure));
    }
    Ok(FrameSettings { exposure_ev: v.exposure, tonemap: ToneMap::parse(&v.tonemap)?, path: ShadingPath::parse(&v.path)?, cull_lights: !v.no_cull, prepare_only: false })
}

fn open_renderer(a: &GpuArgs) -> Result<Renderer> {
    let gpu = Gpu::new(&gpu_options(a)?)?;
    Ok(Renderer::new(Arc::new(gpu))?)
}

fn run(cli: Cli) -> Result<()> {
    match cli.cmd {
        Cmd::Render { scene, method, preset, camera, seed, env, view, out } => {
            // Everything that can be checked without a GPU is checked first.
            let (w, h) = parse_size(&view.size)?;
            let fs = settings(&view)?;
            glints_render::output::kind_of(&out)?;
            glints_render::output::check_out_dir(&out)?;
            // `night`: the bench's scenario 3 (glints_render::night), camera at its loop's start.
            let mut sc = if scene == "night" { glints_render::night::night_scene(glints_methods::baseline()) } else { Scene::load(&scene)? };
            if method.is_some() || preset.is_some() {
                // Without --method: the preset file's own method, else the scene's.
                let file_method = match (&method, &preset) {
                    (None, Some(p)) if p.ends_with(".toml") => glints_methods::registry::preset_file_method(p).map_err(|e| anyhow!("--preset: {e}"))?,
                    _ => None,
                };
                let m = match (&method, file_method) {
                    (Some(id), _) => glints_methods::method(id).map_err(|e| anyhow!("--method: {e}"))?,
                    (None, Some(m)) => m,
                    (None, None) => sc.materials.iter().find(|m| m.glinty).map(|m| m.method).unwrap_or(&glints_methods::methods()[0]),
                };
                sc.set_method(m, preset.as_deref().unwrap_or("default")).map_err(|e| anyhow!("--preset: {e}"))?;
            }
            if let Some(c) = &camera {
                sc.camera.parse_override(c)?;
            }
            if let Some(s) = seed {
                sc.set_seed(s);
            }
            if let Some(e) = &env {
                sc.environment = Some(glints_render::env::Environment::from_arg(e)?);
            }
            let r = open_renderer(&cli.gpu)?;
            if fs.path == ShadingPath::Deferred {
                glints_render::renderer::check_deferred_backend(r.gpu.info.backend)?;
            }
            let o = r.render_scene(&sc, w, h, &fs)?;
            glints_render::output::save(&out, &o)?;
            let t: Vec<String> = o.times.passes.iter().map(|p| format!("{} {:.3} ms", p.pass, p.ms)).collect();
            outln!("wrote {} ({w}x{h}, {}, {}; {})", out.display(), r.gpu.describe(), timing_label(&r), t.join(", "));
            Ok(())
        }
        Cmd::Compare { size, out, methods, exposure, path, env } => {
            let (w, h) = parse_size(&size)?;
            let view = ViewArgs { size, exposure, tonemap: "aces".into(), path, no_cull: false };
            let fs = settings(&view)?;
            let ms = if methods.is_empty() {
                glints_methods::methods().iter().collect::<Vec<_>>()
            } else {
                methods.iter().map(|id| glints_methods::method(id).map_err(|e| anyhow!("--methods: {e}"))).collect::<Result<_>>()?
            };
            if !matches!(glints_render::output::kind_of(&out)?, glints_render::output::ImageKind::Png) {
                return Err(anyhow!("--out {}: compare writes a labelled PNG; end the name in .png", out.display()));
            }
            glints_render::output::check_out_dir(&out)?;
            let env = env.as_deref().map(glints_render::env::Environment::from_arg).transpose()?;
            let r = open_renderer(&cli.gpu)?;
            if fs.path == ShadingPath::Deferred {
                glints_render::renderer::check_deferred_backend(r.gpu.info.backend)?;
            }
            compare::run(&r, &ms, w, h, &fs, env.as_ref(), &out)
        }
        Cmd::Methods { id, ops } => {
            let list: Vec<_> = match id {
                Some(id) => vec![glints_methods::method(&id).map_err(|e| anyhow!(e))?],
                None => glints_methods::methods().iter().collect(),
            };
            if ops {
                print!("{}", glints_export::ops::describe(&list).map_err(|e| anyhow!(e))?);
                return Ok(());
            }
            let all = list.len() > 1;
            for m in list {
                out!("{}", describe_method(m));
            }
            if all {
                outln!(
                    "hybrids (issue 24): `<near>+<far>` of any two methods above, e.g. {} (`--method`, scene files' `far = \"<method>\"`): the near method where a pixel holds fewer than band_start microfacets, the far one above band_end, both mixed between; the far method matched to the near one. `glints methods <near>+<far>` lists its parameters; crates/glints-methods/src/hybrid/README.md.",
                    glints_methods::hybrid::BENCH_PAIRS.join(", ")
                );
            }
            Ok(())
        }
        Cmd::Lut { method, seed, out } if method == "ltc" => {
            if seed.is_some() {
                return Err(anyhow!("--seed: the LTC fit is deterministic and has no seed; run `glints lut ltc [--out DIR]`"));
            }
            create_out_folder(&out)?;
            let t0 = std::time::Instant::now();
            let fit = glints_methods::ltc::fit();
            let data = fit.data();
            let path = out.join(glints_methods::ltc::FILE_NAME);
            glints_methods::io::write_bytes_atomic(&path, &glints_methods::lut::encode("ltc", "table", 0, &data))?;
            out!("{}", glints_methods::ltc::error_table(&fit));
            outln!("wrote {} ({}x{}x{} {:?}, {} bytes; fitted in {:.1} s)", path.display(), data.width, data.height, data.layers, data.format, data.bytes.len(), t0.elapsed().as_secs_f64());
            Ok(())
        }
        Cmd::Lut { method, seed, out } => {
            let m = glints_methods::method(&method).map_err(|e| anyhow!(e))?;
            if m.resources.is_empty() {
                return Err(anyhow!("method `{}` has no precomputed data; methods with data: {} (and `ltc`, the area lights' table)", m.id, methods_with_data()));
            }
            create_out_folder(&out)?;
            for r in m.resources {
                let seed = seed.unwrap_or(r.default_seed);
                let data = (r.generate)(seed);
                let path = out.join(format!("{}-{}.glut", m.id, r.name));
                glints_methods::io::write_bytes_atomic(&path, &glints_methods::lut::encode(m.id, r.name, seed, &data))?;
                outln!("wrote {} ({}x{}x{} {:?}, {} bytes, seed {seed})", path.display(), data.width, data.height, data.layers, data.format, data.bytes.len());
            }
            Ok(())
        }
        Cmd::Export { target, method, out, no_data } => export(&target, &method, &out, no_data),
        Cmd::Bench(args) => {
            glints_eval::bench::plan(&args)?; // usage errors before opening a GPU
            let r = if args.report_only { None } else { Some(open_renderer(&cli.gpu)?) };
            let command = std::env::args().collect::<Vec<_>>().join(" ");
            glints_eval::run(r.as_ref(), &args, &command).map(|_| ())
        }
        Cmd::Quality(args) => {
            glints_eval::quality::plan(&args)?; // usage errors before opening a GPU
            let r = open_renderer(&cli.gpu)?;
            let command = std::env::args().collect::<Vec<_>>().join(" ");
            glints_eval::quality::run(&r, &args, &command).map(|_| ())
        }
        Cmd::View(args) => glints_view::run(&gpu_options(&cli.gpu)?, &args),
        Cmd::Adapters => {
            for (i, a) in glints_render::gpu::list_adapters(&gpu_options(&cli.gpu)?)?.iter().enumerate() {
                outln!("{i}: {a}");
            }
            Ok(())
        }
    }
}

/// `glints export`: every requested method in every requested target, then the data.
fn export(target: &str, method: &str, out: &std::path::Path, no_data: bool) -> Result<()> {
    use glints_export::Target;
    let targets: Vec<Target> = if target == "all" { Target::ALL.to_vec() } else { vec![Target::parse(target).map_err(|e| anyhow!("{e} (or all)"))?] };
    let methods: Vec<&glints_methods::MethodInfo> = if method == "all" {
        glints_methods::methods().iter().collect()
    } else {
        vec![glints_methods::method(method).map_err(|e| anyhow!("--method: {e} (or all)"))?]
    };
    create_out_folder(out)?;
    for m in &methods {
        for &t in &targets {
            let f = glints_export::export_method(m, t)?;
            let path = out.join(&f.name);
            glints_methods::io::write_bytes_atomic(&path, &f.bytes)?;
            outln!("wrote {} ({} bytes)", path.display(), f.bytes.len());
        }
        if !no_data {
            for name in glints_export::data::export_resources(m, None, out)? {
                outln!("wrote {}", out.join(name).display());
            }
        }
    }
    // The LTC table once, where an exported method reads it (its banner names the binding).
    if !no_data && methods.iter().any(|m| glints_methods::shaders::uses_ltc(m)) {
        for name in glints_export::data::export_ltc_table(out)? {
            outln!("wrote {}", out.join(name).display());
        }
    }
    Ok(())
}

/// An `--out` that names a folder (`lut`, `export`): created with its parents where missing.
fn create_out_folder(out: &std::path::Path) -> Result<()> {
    if out.exists() && !out.is_dir() {
        return Err(anyhow!("--out {}: is a file, not a folder; give a folder (it is created if missing)", out.display()));
    }
    std::fs::create_dir_all(out).with_context(|| format!("--out {}: cannot create the folder", out.display()))
}

fn methods_with_data() -> String {
    let v: Vec<_> = glints_methods::methods().iter().filter(|m| !m.resources.is_empty()).map(|m| m.id).collect();
    if v.is_empty() { "(none yet)".into() } else { v.join(", ") }
}

pub fn timing_label(r: &Renderer) -> &'static str {
    match r.timing_source() {
        glints_render::timing::TimingSource::GpuTimestamps => "GPU timestamps",
        glints_render::timing::TimingSource::CpuFallback => "CPU timing (no timestamp queries)",
    }
}

/// The `glints methods` text of one method: citation, parameter table, presets.
pub fn describe_method(m: &glints_methods::MethodInfo) -> String {
    let mut s = format!("{} — {}\n  source: {}\n  kind: {}\n  lights: {}\n", m.id, m.title, m.citation, m.contract.describe_kind(), m.contract.lights.describe());
    if m.table.is_empty() {
        s += "  parameters: none of its own (the base material: base_color, metallic, roughness as alpha, ndf ggx|beckmann, diffuse lambert|burley)\n";
    } else {
        s += &format!("  {:<22} {:<10} {:<24} {:<10} meaning\n", "parameter", "unit", "range", "default");
        for d in m.table {
            s += &format!("  {:<22} {:<10} {:<24} {:<10} {}\n", d.name, d.unit, d.range_text(), d.value_text(d.default), d.meaning);
        }
    }
    s += "  presets:\n";
    s += "    default  the documented defaults above\n";
    for p in m.presets {
        s += &format!("    {:<8} {}\n", p.name, p.about);
    }
    s + "\n"
}

fn main() {
    // A panic is a bug: say so plainly and exit 101 (never a silent success).
    std::panic::set_hook(Box::new(|info| {
        eprintln!("glints: internal error (a bug, please report it): {info}");
    }));
    let cli = Cli::parse();
    if let Err(e) = run(cli).context("glints") {
        let chain: Vec<String> = e.chain().skip(1).map(|c| c.to_string()).collect();
        eprintln!("error: {}", chain.join(": "));
        std::process::exit(1);
    }
}
