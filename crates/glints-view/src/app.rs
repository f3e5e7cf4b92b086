//! The window: panels, the 3D view (the renderer's image as an egui texture), the overlay,
//! keys, screenshots and the scripted mode (`--frames N --screenshot out.png`).

use crate::comparison::Comparison;
use crate::lights::{LightEdit, LightList, NewLight};
use crate::numbers::parse_decimal;
use crate::scene_file::{self, OpenedScene, Source};
use crate::stats::{FrameStats, fps};
use crate::{Plan, SceneKind};
use eframe::egui::{self, Color32, Pos2, Rect, Sense, Stroke, Vec2};
use glints_methods::params::ParamKind;
use glints_methods::MethodInfo;
use glints_render::mesh::MeshKind;
use glints_render::resident_kb;
use glints_render::night::{self, NIGHT_LOOP_SECONDS};
use glints_render::renderer::{FrameTimes, GpuScene};
use glints_render::scene::{LightKind, Material, OrbitCamera};
use glints_render::{FrameSettings, Renderer, Scene, ShadingPath, Targets};
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// How the scripted run ended (read by `run` after the window closed).
#[derive(Clone, Default)]
pub struct Outcome(Rc<RefCell<Option<String>>>);

impl Outcome {
    fn fail(&self, msg: String) {
        self.0.borrow_mut().get_or_insert(msg);
    }
    pub fn result(&self) -> anyhow::Result<()> {
        match self.0.borrow().as_ref() {
            Some(e) => Err(anyhow::anyhow!("{e}")),
            None => Ok(()),
        }
    }
}

/// The renderer's targets at the 3D view's size, and the texture egui shows.
struct View {
    targets: Targets,
    display: wgpu::Texture,
    id: egui::TextureId,
}

/// The night demo's state.
struct Night {
    /// Time on the camera loop, seconds in [0, NIGHT_LOOP_SECONDS).
    t: f32,
    playing: bool,
    snow: bool,
    method: &'static MethodInfo,
    preset: String,
}

/// Saved preset files of a folder: path and the method each is for (None = any).
#[derive(Default)]
struct PresetStore {
    dir: PathBuf,
    files: Vec<(PathBuf, Option<String>)>,
    save_name: String,
}

impl PresetStore {
    fn refresh(&mut self) {
        self.files.clear();
        let Ok(rd) = std::fs::read_dir(&self.dir) else { return };
        for e in rd.flatten() {
            let p = e.path();
            if p.extension().is_some_and(|x| x == "toml") {
                let method = std::fs::read_to_string(&p)
                    .ok()
                    .and_then(|t| t.parse::<toml::Table>().ok())
                    .and_then(|t| t.get("method").and_then(|m| m.as_str()).map(String::from));
                self.files.push((p, method));
            }
        }
        self.files.sort();
    }
}

/// A screenshot on its way: egui fills the slot after the next frame.
struct PendingShot {
    path: PathBuf,
    slot: Arc<Mutex<Option<Arc<egui::ColorImage>>>>,
    /// The 3D view's and the overlay's rectangles in window pixels when it was asked for.
    view_px: [u32; 4],
    overlay_px: [u32; 4],
}

/// Scripted mode: quit after `frames` rendered frames (saving the screenshot first).
struct Script {
    frames: u64,
    screenshot: Option<PathBuf>,
    asked: bool,
    /// Resident memory (kB) after the reference frame, to compare with the last frame's.
    rss_ref: Option<u64>,
}


/// Frames after which scripted mode reports the resident memory: 1, 10, every 100th, the last.
fn reports_memory_at(frame: u64, last: u64) -> bool {
    matches!(frame, 1 | 10) || frame % 100 == 0 || frame == last
}

/// The frame whose resident memory the last frame's is compared with: 1000 (past the warm-up:
/// pipelines made, caches filled), or 100 for runs shorter than 2000 frames.
fn memory_reference_frame(last: u64) -> u64 {
    if last >= 2000 { 1000 } else { 100 }
}

pub struct ViewerApp {
    r: Renderer,
    egui_renderer: Arc<egui::mutex::RwLock<eframe::egui_wgpu::Renderer>>,
    view: Option<View>,
    scene: SceneKind,
    cmp: Comparison,
    night: Night,
    gpu_scene: Option<GpuScene>,
    /// The scene opened from a file (`--scene FILE`, Open, drag and drop), if any.
    file: Option<OpenedScene>,
    /// The method last put on every glinty material of the file scene (None: as the file says).
    file_method: Option<&'static MethodInfo>,
    /// The lights of each scene kind (comparison, night, file) as the Lights panel edited them;
    /// None until the scene is first shown (then its own lights).
    light_sets: [Option<LightList>; 3],
    /// The lights changed: rewrite the light buffer before the next frame (no re-upload).
    lights_dirty: bool,
    /// The new light type the Lights panel adds.
    new_light: NewLight,
    /// The Open and "save scene as" fields.
    open_path: String,
    save_path: String,
    dirty: bool,
    /// The half the material panel edits: 0 = left, 1 = right.
    edit: usize,
    /// Text of the rotation x, y, z and scale fields of each half, and whether each is refused.
    fields: [[String; 4]; 2],
    field_bad: [[bool; 4]; 2],
    /// Frame the comparison camera on the next frame (when the view's aspect is known).
    fit_pending: bool,
    animate: bool,
    /// Camera turn speed when animating, degrees per second.
    anim_speed: f32,
    settings: FrameSettings,
    ui_visible: bool,
    stats: FrameStats,
    last_frame: Option<Instant>,
    last_times: Option<FrameTimes>,
    /// The last message (saved file, refused input) and the last render error.
    status: String,
    /// The status is an error (shown in red).
    status_bad: bool,
    error: Option<String>,
    presets: PresetStore,
    pending: Option<PendingShot>,
    view_px: [u32; 4],
    /// The overlay's rectangle in window pixels (zeros when hidden).
    overlay_px: [u32; 4],
    frames_rendered: u64,
    script: Option<Script>,
    outcome: crate::app::Outcome,
    /// The Environment panel (environment.rs).
    env: crate::environment::EnvPick,
}

fn field_texts(c: &Comparison, side: usize) -> [String; 4] {
    let s = &c.sides[side];
    [s.rotation_deg[0].to_string(), s.rotation_deg[1].to_string(), s.rotation_deg[2].to_string(), s.scale.to_string()]
}

impl ViewerApp {
    pub fn new(cc: &eframe::CreationContext<'_>, r: Renderer, plan: Plan, outcome: Outcome) -> anyhow::Result<Self> {
        let rs = cc.wgpu_render_state.as_ref().ok_or_else(|| anyhow::anyhow!("eframe started without its wgpu renderer"))?;
        let mut cmp = Comparison::new();
        cmp.split = plan.split;
        cmp.set_method(plan.method, &plan.preset)?;
        let mut presets = PresetStore { dir: plan.preset_dir.clone(), ..Default::default() };
        presets.refresh();
        let script = plan.frames.map(|frames| Script { frames, screenshot: plan.screenshot.clone(), asked: false, rss_ref: None });
        let fields = [field_texts(&cmp, 0), field_texts(&cmp, 1)];
        Ok(Self {
            r,
            egui_renderer: rs.renderer.clone(),
            view: None,
            scene: plan.scene,
            file: plan.file,
            file_method: None,
            light_sets: [None, None, None],
            lights_dirty: false,
            new_light: NewLight::Point,
            open_path: String::new(),
            save_path: "scene.toml".into(),
            cmp,
            night: Night { t: 0.0, playing: true, snow: true, method: plan.method, preset: plan.preset.clone() },
            gpu_scene: None,
            dirty: true,
            edit: 0,
            fields,
            field_bad: [[false; 4]; 2],
            fit_pending: true,
            animate: false,
            anim_speed: 20.0,
            settings: FrameSettings { path: plan.path, ..FrameSettings::default() },
            ui_visible: !plan.hide_ui,
            stats: FrameStats::default(),
            last_frame: None,
            last_times: None,
            status: String::new(),
            status_bad: false,
            error: None,
            presets,
            pending: None,
            view_px: [0; 4],
            overlay_px: [0; 4],
            frames_rendered: 0,
            script,
            outcome,
            env: crate::environment::EnvPick::from_env(plan.env.as_ref()),
        })
    }

    /// The renderer scene of the current state, with the Lights panel's lights that are on.
    fn build_scene(&mut self) -> Scene {
        let mut s = self.base_scene();
        s.lights = self.light_set().lit();
        if let Err(m) = self.env.apply(&mut s) {
            // The picker's refusal (a file that is not .hdr / .exr): shown, no environment.
            s.environment = None;
            self.set_status(m, true);
        }
        s
    }

    /// Index of the current scene kind in `light_sets`.
    fn kind_index(&self) -> usize {
        match self.scene {
            SceneKind::Comparison => 0,
            SceneKind::Night => 1,
            SceneKind::File => 2,
        }
    }

    /// The current scene's light list (its own lights the first time).
    fn light_set(&mut self) -> &mut LightList {
        let k = self.kind_index();
        if self.light_sets[k].is_none() {
            let l = LightList::new(&self.base_scene().lights);
            self.light_sets[k] = Some(l);
        }
        self.light_sets[k].get_or_insert_with(LightList::default)
    }

    /// The camera the current scene is seen through (the file scene's orbits like the
    /// comparison's; the night demo's follows its timeline).
    fn camera(&self) -> OrbitCamera {
        match self.scene {
            SceneKind::Comparison => self.cmp.camera,
            SceneKind::Night => night::night_camera(self.night.t),
            SceneKind::File => self.file.as_ref().map(|f| f.scene.camera).unwrap_or_default(),
        }
    }

    fn orbit_camera_mut(&mut self) -> Option<&mut OrbitCamera> {
        match self.scene {
            SceneKind::Comparison => Some(&mut self.cmp.camera),
            SceneKind::Night => None,
            SceneKind::File => self.file.as_mut().map(|f| &mut f.scene.camera),
        }
    }

    /// Opens a scene file, glTF file or built-in scene name; on failure the message is shown
    /// and the current scene stays.
    fn open(&mut self, what: &str) {
        let what = what.trim();
        if what.is_empty() {
            self.set_status("open: type a .toml, .gltf or .glb path (or drop the file on the window)".into(), true);
            return;
        }
        match scene_file::open(what) {
            Ok(o) => {
                let msg = format!("opened {} ({} objects, {} lights)", o.label, o.scene.objects.len(), o.scene.lights.len());
                self.file = Some(o);
                self.file_method = None;
                self.light_sets[2] = None;
                self.scene = SceneKind::File;
                self.dirty = true;
                self.stats.clear();
                self.set_status(msg, false);
            }
            Err(e) => self.set_status(format!("open {what}: {e} (the current scene stays)"), true),
        }
    }

    fn set_status(&mut self, text: String, bad: bool) {
        self.status = text;
        self.status_bad = bad;
    }

    /// "Save scene as": the current scene as shown (camera, lights that are on; the ones off as
    /// comments) to a scene file.
    fn save_scene(&mut self) {
        let path = PathBuf::from(self.save_path.trim());
        let mut scene = self.base_scene();
        scene.camera = self.camera();
        let lights = self.light_set().clone();
        scene.lights = lights.lit();
        let source = match (&self.scene, &self.file) {
            (SceneKind::File, Some(f)) => f.source.clone(),
            _ => Source::own(&scene),
        };
        match scene_file::save(&path, &scene, &source, &lights.off()) {
            Ok(m) => self.set_status(m, false),
            Err(e) => self.set_status(e, true),
        }
    }

    /// The scene of the current state as built or loaded, with its own lights.
    fn base_scene(&self) -> Scene {
        match self.scene {
            SceneKind::File => match &self.file {
                Some(f) => f.scene.clone(),
                None => self.cmp.scene(),
            },
            SceneKind::Comparison => self.cmp.scene(),
            SceneKind::Night => {
                let mut s = night::night_scene(self.night.method);
                if self.night.preset != "default" {
                    // Checked at start (--preset) or picked from the method's own list.
                    let _ = s.set_method(self.night.method, &self.night.preset);
                }
                if !self.night.snow {
                    night::remove_snow(&mut s);
                }
                s
            }
        }
    }

    /// Makes the targets and the shown texture match the 3D view's size in pixels.
    fn ensure_view(&mut self, w: u32, h: u32) -> glints_render::Result<()> {
        if self.view.as_ref().is_some_and(|v| v.targets.width == w && v.targets.height == h) {
            return Ok(());
        }
        let gpu = &self.r.gpu;
        let targets = Targets::new(gpu, w, h)?;
        let display = gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("view display"),
            size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: glints_render::renderer::LDR_FORMAT,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let tv = display.create_view(&Default::default());
        let mut er = self.egui_renderer.write();
        // One pixel of the image per pixel of the window: nearest filtering.
        let id = match self.view.take() {
            Some(old) => {
                er.update_egui_texture_from_wgpu_texture(&gpu.device, &tv, wgpu::FilterMode::Nearest, old.id);
                old.id
            }
            None => er.register_native_texture(&gpu.device, &tv, wgpu::FilterMode::Nearest),
        };
        self.view = Some(View { targets, display, id });
        Ok(())
    }

    /// Renders one frame into the view and copies it to the shown texture.
    fn render(&mut self, w: u32, h: u32) -> glints_render::Result<()> {
        self.ensure_view(w, h)?;
        if self.dirty || self.gpu_scene.is_none() {
            let scene = self.build_scene();
            self.gpu_scene = Some(self.r.upload(&scene)?);
            self.dirty = false;
            self.lights_dirty = false;
        }
        if self.lights_dirty {
            let lit = self.light_set().lit();
            if let Some(gs) = self.gpu_scene.as_mut() {
                self.r.set_lights(gs, &lit)?;
            }
            self.lights_dirty = false;
        }
        let camera = self.camera();
        let (Some(gs), Some(v)) = (self.gpu_scene.as_mut(), self.view.as_ref()) else { return Ok(()) };
        gs.scene.camera = camera;
        let times = self.r.render(gs, &v.targets, &self.settings)?;
        let gpu = &self.r.gpu;
        let mut enc = gpu.device.create_command_encoder(&Default::default());
        enc.copy_texture_to_texture(v.targets.ldr.as_image_copy(), v.display.as_image_copy(), wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 });
        gpu.queue.submit([enc.finish()]);
        gpu.check("copying the image to the window")?;
        self.last_times = Some(times);
        Ok(())
    }

    /// Scripted mode: the resident memory after some frames (stderr), and from the reference
    /// frame to the last (stdout), to show that a long run does not grow.
    fn report_memory(&mut self) {
        let n = self.frames_rendered;
        let Some(s) = self.script.as_mut() else { return };
        if n > s.frames || !reports_memory_at(n, s.frames) {
            return;
        }
        let Some(kb) = resident_kb() else { return };
        eprintln!("glints view: after frame {n}: resident memory {kb} kB (VmRSS)");
        let r = memory_reference_frame(s.frames);
        if n == r {
            s.rss_ref = Some(kb);
        }
        if n == s.frames
            && let Some(k0) = s.rss_ref
            && n > r
        {
            let change = 100.0 * (kb as f64 - k0 as f64) / k0 as f64;
            glints_methods::outln!("resident memory: {k0} kB after frame {r}, {kb} kB after frame {n} ({change:+.2} %)");
        }
    }

    fn keys(&mut self, ctx: &egui::Context) {
        let (f1, space) = ctx.input(|i| (i.key_pressed(egui::Key::F1), i.key_pressed(egui::Key::Space)));
        if f1 {
            self.ui_visible = !self.ui_visible;
        }
        // Space plays/pauses unless a text field is being typed in.
        if space && !ctx.egui_wants_keyboard_input() {
            match self.scene {
                SceneKind::Night => self.night.playing = !self.night.playing,
                SceneKind::Comparison => self.animate = !self.animate,
                SceneKind::File => {}
            }
        }
    }

    /// A file name in the working folder that does not exist yet: glints-<scene>-<n>.<ext>.
    fn shot_name(&self, ext: &str) -> PathBuf {
        let scene = match self.scene {
            SceneKind::Comparison => "comparison",
            SceneKind::Night => "night",
            SceneKind::File => "file",
        };
        (1..).map(|n| PathBuf::from(format!("glints-{scene}-{n}.{ext}"))).find(|p| !p.exists()).unwrap_or_default()
    }

    /// Asks egui for the next frame's pixels (the whole window, UI included).
    fn ask_screenshot(&mut self, ctx: &egui::Context, path: PathBuf) {
        let slot: Arc<Mutex<Option<Arc<egui::ColorImage>>>> = Arc::default();
        let s = slot.clone();
        let c = ctx.clone();
        ctx.request_screenshot(move |img| {
            *s.lock().unwrap_or_else(|p| p.into_inner()) = Some(img);
            c.request_repaint();
        });
        self.pending = Some(PendingShot { path, slot, view_px: self.view_px, overlay_px: self.overlay_px });
    }

    /// The 3D view's linear radiance (alpha = coverage) to an EXR file.
    fn save_exr(&self, path: &Path) -> Result<String, String> {
        let v = self.view.as_ref().ok_or("no frame rendered yet")?;
        let hdr = self.r.read_hdr(&v.targets).map_err(|e| e.to_string())?;
        glints_render::output::save_exr(path, v.targets.width, v.targets.height, &hdr).map_err(|e| e.to_string())?;
        Ok(format!("wrote {} ({}x{}, the 3D view's linear radiance)", path.display(), v.targets.width, v.targets.height))
    }

    /// Saves a screenshot that arrived; returns the message, or None while it has not.
    fn poll_screenshot(&mut self) -> Option<Result<String, String>> {
        let img = self.pending.as_ref()?.slot.lock().unwrap_or_else(|p| p.into_inner()).take()?;
        let shot = self.pending.take()?;
        let [w, h] = img.size;
        let bytes: Vec<u8> = img.pixels.iter().flat_map(|c| c.to_array()).collect();
        let res = image::RgbaImage::from_raw(w as u32, h as u32, bytes)
            .ok_or_else(|| "the screenshot has the wrong size".to_string())
            .and_then(|im| glints_render::output::save_image(&shot.path, &image::DynamicImage::ImageRgba8(im), image::ImageFormat::Png).map_err(|e| e.to_string()))
            .map(|_| {
                let [x, y, vw, vh] = shot.view_px;
                let [ox, oy, ow, oh] = shot.overlay_px;
                format!("wrote {} ({w}x{h}, the window; 3D view at x={x} y={y} w={vw} h={vh} px; overlay at x={ox} y={oy} w={ow} h={oh} px)", shot.path.display())
            });
        Some(res)
    }

    fn top_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            ui.label("scene:");
            let file_label = self.file.as_ref().map(|f| {
                let name = Path::new(&f.label).file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| f.label.clone());
                (name, f.label.clone())
            });
            let mut kinds = vec![(SceneKind::Comparison, "comparison".to_string(), "one object, or two side by side".to_string()), (SceneKind::Night, "night demo".into(), "the benchmark's scene".into())];
            if let Some((name, full)) = file_label {
                kinds.push((SceneKind::File, name, full));
            }
            for (k, name, tip) in kinds {
                if ui.selectable_label(self.scene == k, name).on_hover_text(tip).clicked() && self.scene != k {
                    self.scene = k;
                    self.dirty = true;
                    self.stats.clear();
                }
            }
            ui.separator();
            ui.add(egui::TextEdit::singleline(&mut self.open_path).hint_text("scene .toml / .gltf / .glb").desired_width(150.0))
                .on_hover_text("a scene file, a glTF file or a built-in scene name; or drop a file on the window");
            if ui.button("open").on_hover_text("open the file named to the left (the current scene stays if it fails)").clicked() {
                let p = self.open_path.clone();
                self.open(&p);
            }
            ui.add(egui::TextEdit::singleline(&mut self.save_path).desired_width(110.0)).on_hover_text("the scene file to write (.toml)");
            if ui.button("save scene as").on_hover_text("write the scene as shown (camera, lights; lights that are off as comments) to the .toml file named to the left").clicked() {
                self.save_scene();
            }
            ui.separator();
            ui.label("path:");
            for p in [ShadingPath::Forward, ShadingPath::Deferred] {
                let tip = match p {
                    ShadingPath::Forward => "fragment shading in the raster pass",
                    ShadingPath::Deferred => "visibility buffer, tile classification, compute lighting per method",
                };
                if ui.selectable_label(self.settings.path == p, p.name()).on_hover_text(tip).clicked() {
                    self.settings.path = p;
                    self.stats.clear();
                }
            }
            ui.separator();
            ui.add(egui::Slider::new(&mut self.settings.exposure_ev, -8.0..=8.0).text("exposure").suffix(" EV"))
                .on_hover_text("the tone mapper sees radiance × 2^EV");
            ui.separator();
            if ui.button("screenshot PNG").on_hover_text("the whole window, UI included, to glints-<scene>-<n>.png").clicked() {
                let p = self.shot_name("png");
                self.ask_screenshot(ui.ctx(), p);
            }
            if ui.button("EXR").on_hover_text("the 3D view's linear radiance to glints-<scene>-<n>.exr").clicked() {
                let p = self.shot_name("exr");
                self.status = self.save_exr(&p).unwrap_or_else(|e| e);
            }
            ui.separator();
            ui.weak("F1 hides the UI");
        });
        if !self.status.is_empty() {
            let color = if self.status_bad { Color32::from_rgb(255, 110, 110) } else { ui.visuals().text_color() };
            ui.colored_label(color, &self.status);
        }
    }

    fn comparison_panel(&mut self, ui: &mut egui::Ui) {
        ui.heading("Comparison");
        if ui.checkbox(&mut self.cmp.split, "split view").on_hover_text("two copies side by side, each with its own material").changed() {
            self.fit_pending = true;
            self.dirty = true;
        }
        ui.horizontal(|ui| {
            ui.label("mesh:");
            let mut mesh = self.cmp.mesh;
            egui::ComboBox::from_id_salt("mesh").selected_text(mesh.name()).show_ui(ui, |ui| {
                for m in MeshKind::ALL {
                    ui.selectable_value(&mut mesh, m, m.name());
                }
            });
            if mesh != self.cmp.mesh {
                self.cmp.mesh = mesh;
                self.fit_pending = true;
                self.dirty = true;
            }
        });
        ui.horizontal(|ui| {
            ui.checkbox(&mut self.animate, "animate camera").on_hover_text("turn around the object (Space)");
            ui.add(egui::Slider::new(&mut self.anim_speed, -90.0..=90.0).suffix(" °/s")).on_hover_text("turn speed");
        });
        ui.weak("drag: orbit · wheel: zoom");
        ui.separator();
        if self.cmp.split {
            ui.horizontal(|ui| {
                ui.selectable_value(&mut self.edit, 0, "edit left");
                ui.selectable_value(&mut self.edit, 1, "edit right");
            });
        } else {
            self.edit = 0;
        }
        let side = self.edit;
        // Rotation and scale of the edited half's object.
        ui.horizontal(|ui| {
            let labels = ["rot x °", "y °", "z °", "scale"];
            for (k, label) in labels.iter().enumerate() {
                ui.label(*label);
                let mut te = egui::TextEdit::singleline(&mut self.fields[side][k]).desired_width(42.0);
                if self.field_bad[side][k] {
                    te = te.text_color(Color32::from_rgb(255, 90, 90));
                }
                if ui.add(te).on_hover_text("a number; decimal point or comma (1.5 or 1,5)").changed() {
                    let text = self.fields[side][k].clone();
                    match parse_decimal(&text) {
                        Ok(v) if k == 3 && !(0.01..=100.0).contains(&v) => {
                            self.field_bad[side][k] = true;
                            self.status = format!("scale {v}: must be in [0.01, 100]");
                        }
                        Ok(v) => {
                            self.field_bad[side][k] = false;
                            let s = &mut self.cmp.sides[side];
                            if k < 3 { s.rotation_deg[k] = v } else { s.scale = v }
                            self.dirty = true;
                        }
                        Err(e) => {
                            self.field_bad[side][k] = true;
                            self.status = format!("{label}: {e}");
                        }
                    }
                }
            }
        });
        ui.separator();
        let mut msg = None;
        if material_panel(ui, &mut self.cmp.sides[side].material, &mut self.presets, &mut msg) {
            self.dirty = true;
        }
        if let Some(m) = msg {
            self.status = m;
        }
    }

    fn file_panel(&mut self, ui: &mut egui::Ui) {
        let Some(f) = &mut self.file else {
            ui.label("no file open");
            return;
        };
        ui.heading("Scene file");
        ui.label(&f.label);
        let glinty = f.scene.materials.iter().filter(|m| m.glinty).count();
        ui.label(format!("{} objects, {} materials ({glinty} glinty), {} lights", f.scene.objects.len(), f.scene.materials.len(), f.scene.lights.len()));
        ui.weak("drag: orbit · wheel: zoom");
        ui.separator();
        ui.label("method of every glinty material:").on_hover_text("as --method does; to give materials their own methods write a scene file ([[material]] by the glTF material's name, docs/scene-format.md)");
        let mut pick = None;
        ui.horizontal_wrapped(|ui| {
            for m in glints_methods::methods() {
                if ui.selectable_label(self.file_method.is_some_and(|x| x.id == m.id), m.id).on_hover_text(m.title).clicked() {
                    pick = Some(m);
                }
            }
        });
        if let Some(m) = pick {
            match f.scene.set_method(m, "default") {
                Ok(()) => {
                    self.file_method = Some(m);
                    self.dirty = true;
                }
                Err(e) => {
                    self.status = e.to_string();
                    self.status_bad = true;
                }
            }
        }
    }

    /// The Lights panel: every light of the current scene with its on/off switch, type,
    /// position / direction, range, cone, colour and intensity (with its unit); add and remove.
    /// Edits go through [`LightList::apply`] (clamped to the documented ranges) and reach the
    /// GPU on the next frame without re-uploading the scene.
    fn lights_panel(&mut self, ui: &mut egui::Ui) {
        let cam = self.camera();
        // New lights are placed for the sphere the camera frames (Scene::frame_default's inverse).
        let (centre, radius) = (cam.target, (cam.distance * (cam.fov_y_deg.to_radians() * 0.5).sin()).max(0.05));
        let mut edits: Vec<LightEdit> = Vec::new();
        let mut new_light = self.new_light;
        let list = self.light_set();
        let n = list.lights.len();
        egui::CollapsingHeader::new(format!("Lights ({n}, {} on)", list.lit().len())).default_open(n <= 16).show(ui, |ui| {
            ui.horizontal(|ui| {
                egui::ComboBox::from_id_salt("new light").selected_text(new_light.name()).show_ui(ui, |ui| {
                    for k in NewLight::ALL {
                        ui.selectable_value(&mut new_light, k, k.name());
                    }
                });
                if ui.button("add light").on_hover_text("above and beside the scene, about 3 W/m² at its centre").clicked() {
                    edits.push(LightEdit::Add { kind: new_light, centre, radius });
                }
            });
            // Drag speeds follow the scene's size.
            let step = (radius * 0.01).max(1e-3);
            for (i, e) in list.lights.iter().enumerate() {
                let l = e.light;
                // One row per light (on, name, colour, intensity, remove); its geometry folds out.
                let id = ui.make_persistent_id(("light", i));
                egui::collapsing_header::CollapsingState::load_with_default_open(ui.ctx(), id, false)
                    .show_header(ui, |ui| {
                        let mut on = e.on;
                        if ui.checkbox(&mut on, format!("{} {}", i + 1, crate::lights::kind_name(&l.kind))).on_hover_text("on / off (off: not drawn; saved as a comment)").changed() {
                            edits.push(LightEdit::SetOn(i, on));
                        }
                        let mut c = l.color.to_array();
                        if ui.color_edit_button_rgb(&mut c).on_hover_text("colour (linear RGB, each in [0, 1])").changed() {
                            edits.push(LightEdit::Color(i, glam::Vec3::from(c)));
                        }
                        let unit = crate::lights::intensity_unit(&l.kind);
                        let mut x = l.intensity;
                        let speed = (x * 0.01).max(0.01);
                        if ui
                            .add(egui::DragValue::new(&mut x).range(0.0..=crate::lights::INTENSITY_MAX).speed(speed).suffix(format!(" {unit}")))
                            .on_hover_text(format!("intensity, {unit} (0 to {}); drag or type", crate::lights::INTENSITY_MAX))
                            .changed()
                        {
                            edits.push(LightEdit::Intensity(i, x));
                        }
                        if ui.small_button("remove").on_hover_text("remove this light").clicked() {
                            edits.push(LightEdit::Remove(i));
                        }
                    })
                    .body(|ui| light_details(ui, i, &l, step, &mut edits));
            }
            if n == 0 {
                ui.weak("no lights: the scene shows only its background");
            }
        });
        self.new_light = new_light;
        for e in edits {
            let list = self.light_set();
            match list.apply(e) {
                Ok(()) => self.lights_dirty = true,
                Err(m) => self.set_status(m, true),
            }
        }
    }

    /// The environment: source (scene's own, off, sky, constant, file), intensity, rotation.
    /// Any change re-uploads the scene; the renderer keeps the last environment's textures, so
    /// intensity and rotation do not prefilter again.
    fn env_panel(&mut self, ui: &mut egui::Ui) {
        use crate::environment::{CONSTANT_MAX, INTENSITY_MAX, Source};
        let before = self.env.clone();
        let e = &mut self.env;
        let mut file_done = false;
        egui::CollapsingHeader::new("Environment").default_open(false).show(ui, |ui| {
            egui::ComboBox::from_id_salt("env source").selected_text(e.source.name()).show_ui(ui, |ui| {
                for s in Source::ALL {
                    ui.selectable_value(&mut e.source, s, s.name());
                }
            });
            match e.source {
                Source::Constant => {
                    ui.horizontal(|ui| {
                        ui.label("radiance");
                        for c in &mut e.constant {
                            ui.add(egui::DragValue::new(c).range(0.0..=CONSTANT_MAX).speed(0.01)).on_hover_text("W/(m² sr), linear RGB");
                        }
                    });
                }
                Source::File => {
                    ui.horizontal(|ui| {
                        ui.label("file");
                        file_done = ui.text_edit_singleline(&mut e.file).on_hover_text("an equirectangular .hdr or .exr, twice as wide as high; Enter to load").lost_focus();
                    });
                }
                _ => {}
            }
            if e.source != Source::Off {
                ui.add(egui::Slider::new(&mut e.intensity, 0.0..=INTENSITY_MAX).logarithmic(true).text("intensity")).on_hover_text("multiplier of the radiance (0 to 1e6)");
                ui.add(egui::Slider::new(&mut e.rotation_deg, -360.0..=360.0).suffix("°").text("rotation")).on_hover_text("turn about +y, degrees");
            }
        });
        self.env.clamp();
        // A file path is loaded when its field loses focus (Enter or a click elsewhere), not per
        // keystroke; every other change at once.
        let typing = before.file != self.env.file && !file_done;
        let other = EnvPickNoFile(&before) != EnvPickNoFile(&self.env);
        if other || (self.env.source == Source::File && before.file != self.env.file && !typing) || (file_done && self.env.source == Source::File) {
            self.dirty = true;
        }
    }

    fn night_panel(&mut self, ui: &mut egui::Ui) {
        ui.heading("Night demo");
        ui.label(format!("{} lights, {} glinty objects", night::NIGHT_SPOT_LIGHTS + night::NIGHT_POINT_LIGHTS + 1, night::NIGHT_GLINTY_OBJECTS));
        if ui.checkbox(&mut self.night.snow, "snow particles").changed() {
            self.dirty = true;
        }
        ui.separator();
        ui.label("method of every glinty material:");
        ui.horizontal_wrapped(|ui| {
            for m in glints_methods::methods() {
                if ui.selectable_label(self.night.method.id == m.id, m.id).on_hover_text(m.title).clicked() {
                    self.night.method = m;
                    self.night.preset = "default".into();
                    self.dirty = true;
                }
            }
        });
        // The bench's hybrids of scenario 3 (issue 24): near method up close, far method away.
        ui.horizontal_wrapped(|ui| {
            ui.label("hybrid:");
            for v in glints_methods::hybrid::BENCH_PAIRS {
                let (id, preset) = v.split_once('@').unwrap_or((v, "default"));
                let Ok(m) = glints_methods::method(id) else { continue };
                let on = self.night.method.id == m.id && self.night.preset == preset;
                if ui.selectable_label(on, v).on_hover_text(m.title).clicked() {
                    self.night.method = m;
                    self.night.preset = preset.into();
                    self.dirty = true;
                }
            }
        });
        if !self.night.method.presets.is_empty() {
            ui.horizontal(|ui| {
                ui.label("preset:");
                let mut p = self.night.preset.clone();
                egui::ComboBox::from_id_salt("night preset").selected_text(&p).show_ui(ui, |ui| {
                    for name in self.night.method.preset_names() {
                        ui.selectable_value(&mut p, name.to_string(), name);
                    }
                });
                if p != self.night.preset {
                    self.night.preset = p;
                    self.dirty = true;
                }
            });
        }
    }

    fn timeline(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let label = if self.night.playing { "pause" } else { "play" };
            if ui.button(label).on_hover_text("Space").clicked() {
                self.night.playing = !self.night.playing;
            }
            ui.spacing_mut().slider_width = (ui.available_width() - 120.0).max(100.0);
            ui.add(egui::Slider::new(&mut self.night.t, 0.0..=NIGHT_LOOP_SECONDS).suffix(" s").text("camera"))
                .on_hover_text("drag to scrub the camera loop");
        });
    }

    /// Draws the overlay; returns its rectangle (points).
    fn overlay(&self, ctx: &egui::Context, view: Rect) -> Rect {
        egui::Area::new(egui::Id::unique("overlay"))
            .order(egui::Order::Foreground)
            .pivot(egui::Align2::RIGHT_TOP)
            .fixed_pos(view.right_top() + Vec2::new(-6.0, 6.0))
            .interactable(false)
            .show(ctx, |ui| {
                egui::Frame::popup(ui.style()).show(ui, |ui| {
                    ui.style_mut().override_text_style = Some(egui::TextStyle::Small);
                    ui.set_max_width(250.0);
                    if let Some(s) = self.stats.summary() {
                        ui.label(format!("frame {:.1} ms ({:.1} FPS)", s.current, fps(s.current)));
                        ui.label(format!("avg {:.1} · min {:.1} · max {:.1} ms", s.avg, s.min, s.max));
                        ui.label(format!("FPS avg {:.1} · max {:.1} · min {:.1}", fps(s.avg), fps(s.min), fps(s.max)));
                    }
                    if let Some(t) = &self.last_times {
                        let src = match self.r.timing_source() {
                            glints_render::timing::TimingSource::GpuTimestamps => "GPU timestamps",
                            glints_render::timing::TimingSource::CpuFallback => "CPU time per pass",
                        };
                        let passes: Vec<String> = t.passes.iter().map(|p| format!("{} {:.2}", p.pass, p.ms)).collect();
                        ui.label(format!("{} ms ({src})", passes.join(" · ")));
                    }
                    let info = &self.r.gpu.info;
                    ui.label(format!("{} ({:?})", info.name, info.device_type));
                    ui.label(format!("{:?} {} {}", info.backend, info.driver, info.driver_info).trim_end().to_string());
                    frame_graph(ui, &self.stats);
                });
            })
            .response
            .rect
    }
}

/// A light's position, direction, range and cone as drag values; changed ones become edits.
fn light_details(ui: &mut egui::Ui, i: usize, l: &glints_render::scene::Light, step: f32, edits: &mut Vec<LightEdit>) {
    let pos = |ui: &mut egui::Ui, p: glam::Vec3, edits: &mut Vec<LightEdit>| {
        ui.horizontal(|ui| {
            ui.label("position m");
            let mut v = p.to_array();
            let mut changed = false;
            for (k, axis) in ["x ", "y ", "z "].iter().enumerate() {
                changed |= ui.add(egui::DragValue::new(&mut v[k]).speed(step).prefix(*axis)).changed();
            }
            if changed {
                edits.push(LightEdit::Position(i, glam::Vec3::from(v)));
            }
        });
    };
    let dir = |ui: &mut egui::Ui, d: glam::Vec3, edits: &mut Vec<LightEdit>| {
        ui.horizontal(|ui| {
            let (mut az, mut el) = crate::lights::to_angles(d);
            ui.label("direction");
            let a = ui.add(egui::DragValue::new(&mut az).speed(0.5).suffix("°").prefix("az ")).on_hover_text("azimuth about +y, 0 = towards -z");
            let e = ui.add(egui::DragValue::new(&mut el).range(-90.0..=90.0).speed(0.5).suffix("°").prefix("el ")).on_hover_text("elevation above the horizon (negative: downwards)");
            if a.changed() || e.changed() {
                edits.push(LightEdit::Direction(i, crate::lights::from_angles(az, el)));
            }
        });
        ui.weak(format!("travels along ({:.3}, {:.3}, {:.3})", d.x, d.y, d.z));
    };
    let range = |ui: &mut egui::Ui, r: f32, edits: &mut Vec<LightEdit>| {
        let mut r2 = r;
        if ui
            .add(egui::DragValue::new(&mut r2).range(crate::lights::RANGE_MIN..=crate::lights::RANGE_MAX).speed((r * 0.01).max(0.01)).prefix("range ").suffix(" m"))
            .on_hover_text("beyond it the light contributes exactly 0")
            .changed()
        {
            edits.push(LightEdit::Range(i, r2));
        }
    };
    match l.kind {
        LightKind::Point { position, range: r } => {
            pos(ui, position, edits);
            range(ui, r, edits);
        }
        LightKind::Spot { position, direction, range: r, inner_deg, outer_deg } => {
            pos(ui, position, edits);
            dir(ui, direction, edits);
            range(ui, r, edits);
            ui.horizontal(|ui| {
                let (mut a, mut b) = (inner_deg, outer_deg);
                let ca = ui.add(egui::DragValue::new(&mut a).range(0.0..=outer_deg).speed(0.2).prefix("inner ").suffix("°")).on_hover_text("full intensity inside this half-angle");
                let cb = ui
                    .add(egui::DragValue::new(&mut b).range(crate::lights::OUTER_MIN_DEG..=crate::lights::OUTER_MAX_DEG).speed(0.2).prefix("outer ").suffix("°"))
                    .on_hover_text("zero outside this half-angle");
                if ca.changed() || cb.changed() {
                    edits.push(LightEdit::Cone(i, a, b));
                }
            });
        }
        LightKind::Directional { direction } => dir(ui, direction, edits),
        LightKind::Rect { position, direction, up, width, height, range: r } => {
            pos(ui, position, edits);
            dir(ui, direction, edits);
            ui.horizontal(|ui| {
                let (mut w, mut h) = (width, height);
                let cw = size_value(ui, &mut w, "width ");
                let ch = size_value(ui, &mut h, "height ");
                if cw || ch {
                    edits.push(LightEdit::Size(i, w, h));
                }
                let mut turn = crate::lights::rect_turn(direction, up);
                if ui.add(egui::DragValue::new(&mut turn).speed(0.5).prefix("turn ").suffix("°")).on_hover_text("turn about the light's normal (0: the height edge as close to +y as it can be)").changed() {
                    edits.push(LightEdit::Up(i, crate::lights::rect_up_turned(direction, turn)));
                }
            });
            range(ui, r, edits);
        }
        LightKind::Disk { position, direction, radius, range: r } => {
            pos(ui, position, edits);
            dir(ui, direction, edits);
            let mut x = radius;
            if size_value(ui, &mut x, "radius ") {
                edits.push(LightEdit::Size(i, x, x));
            }
            range(ui, r, edits);
        }
        LightKind::Sphere { position, radius, range: r } => {
            pos(ui, position, edits);
            let mut x = radius;
            if size_value(ui, &mut x, "radius ") {
                edits.push(LightEdit::Size(i, x, x));
            }
            range(ui, r, edits);
        }
    }
    if l.kind.is_area() {
        ui.weak("power in W: resizing keeps the power and spreads it (docs/scene-format.md)");
    }
}

/// An area light's size (metres) as a drag value; true when changed.
fn size_value(ui: &mut egui::Ui, x: &mut f32, prefix: &str) -> bool {
    let speed = (*x * 0.01).max(1e-4);
    ui.add(egui::DragValue::new(x).range(crate::lights::SIZE_MIN..=crate::lights::SIZE_MAX).speed(speed).prefix(prefix).suffix(" m")).changed()
}

/// The frame-time graph: the last frames' times, scaled to the largest.
fn frame_graph(ui: &mut egui::Ui, stats: &FrameStats) {
    let (rect, _) = ui.allocate_exact_size(Vec2::new(240.0, 36.0), Sense::hover());
    let p = ui.painter_at(rect);
    p.rect_filled(rect, 2.0, Color32::from_black_alpha(120));
    let h: Vec<f64> = stats.history().collect();
    if h.len() < 2 {
        return;
    }
    let top = h.iter().copied().fold(1.0, f64::max) * 1.1;
    let n = crate::stats::WINDOW as f32;
    let pts: Vec<Pos2> = h
        .iter()
        .enumerate()
        .map(|(i, &ms)| Pos2::new(rect.left() + rect.width() * i as f32 / n, rect.bottom() - rect.height() * (ms / top) as f32))
        .collect();
    p.line(pts, Stroke::new(1.0, Color32::from_rgb(120, 220, 120)));
    p.text(rect.left_top() + Vec2::new(3.0, 2.0), egui::Align2::LEFT_TOP, format!("{:.1} ms", top), egui::FontId::monospace(10.0), Color32::GRAY);
}

/// The material panel: method buttons, presets (the method's and saved files), save, the
/// parameter sliders with unit, tooltip and reset, and the base material. True when it changed.
fn material_panel(ui: &mut egui::Ui, mat: &mut Material, store: &mut PresetStore, msg: &mut Option<String>) -> bool {
    let mut changed = false;
    ui.label("method:");
    let (near, far) = (mat.near_method(), mat.far_method());
    ui.horizontal_wrapped(|ui| {
        for m in glints_methods::methods() {
            if ui.selectable_label(near.id == m.id, m.id).on_hover_text(format!("{}\n{}", m.title, m.citation)).clicked() && near.id != m.id {
                // A hybrid keeps its far method (unless it is the new near one).
                let r = mat.set_method(m, "default").and_then(|()| match far.filter(|f| f.id != m.id) {
                    Some(f) => mat.set_far(Some(f)),
                    None => Ok(()),
                });
                match r {
                    Ok(()) => changed = true,
                    Err(e) => *msg = Some(e.to_string()),
                }
            }
        }
    });
    // Hybrid near/far glints (issue 24): the far method, and the band (its parameters below:
    // band_start, band_end in microfacets per pixel, band_view colours near/band/far).
    ui.horizontal(|ui| {
        ui.label("far method:").on_hover_text("where a pixel holds more microfacets than band_start the far method mixes in; above band_end it alone runs (crates/glints-methods/src/hybrid/README.md)");
        let mut pick: Option<Option<&'static MethodInfo>> = None;
        egui::ComboBox::from_id_salt("far method").selected_text(far.map_or("(none)", |f| f.id)).show_ui(ui, |ui| {
            if ui.selectable_label(far.is_none(), "(none)").clicked() {
                pick = Some(None);
            }
            for m in glints_methods::methods().iter().filter(|m| m.id != near.id) {
                if ui.selectable_label(far.is_some_and(|f| f.id == m.id), m.id).on_hover_text(m.title).clicked() {
                    pick = Some(Some(m));
                }
            }
        });
        if let Some(p) = pick
            && p.map(|m| m.id) != far.map(|m| m.id)
        {
            match mat.set_far(p) {
                Ok(()) => changed = true,
                Err(e) => *msg = Some(e.to_string()),
            }
        }
        if far.is_some() {
            let mut view = mat.params.get("band_view").unwrap_or(0.0) != 0.0;
            if ui.checkbox(&mut view, "show band").on_hover_text("tint the shading: red = near method only, yellow = band (both), green = far method only").changed() {
                let _ = mat.params.set("band_view", f64::from(u8::from(view)));
                changed = true;
            }
            if ui.small_button("match far to near").on_hover_text("set the far method's density, randomization and roughness and the band's density from the near method's current parameters").clicked() {
                match glints_methods::hybrid::rematch(mat.method, &mut mat.params, Some(mat.base.alpha)) {
                    Ok(()) => changed = true,
                    Err(e) => *msg = Some(e),
                }
            }
        }
    });
    // Presets: the method's own, then saved files for this method.
    ui.horizontal(|ui| {
        ui.label("preset:");
        let mut pick: Option<String> = None;
        let shown = Path::new(&mat.preset).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| mat.preset.clone());
        egui::ComboBox::from_id_salt("preset").selected_text(shown).show_ui(ui, |ui| {
            for name in mat.method.preset_names() {
                if ui.selectable_label(mat.preset == name, name).clicked() {
                    pick = Some(name.to_string());
                }
            }
            for (path, m) in &store.files {
                if m.as_deref().is_none_or(|m| m == mat.method.id) {
                    let label = format!("{} (file)", path.file_stem().unwrap_or_default().to_string_lossy());
                    if ui.selectable_label(false, label).on_hover_text(path.display().to_string()).clicked() {
                        pick = Some(path.display().to_string());
                    }
                }
            }
        });
        if ui.small_button("reload").on_hover_text(format!("re-read the preset folder {}", store.dir.display())).clicked() {
            store.refresh();
        }
        if let Some(p) = pick {
            match mat.method.preset(&p) {
                Ok(v) => {
                    mat.params = v;
                    mat.preset = p;
                    changed = true;
                }
                Err(e) => *msg = Some(e.to_string()),
            }
        }
    });
    ui.horizontal(|ui| {
        ui.add(egui::TextEdit::singleline(&mut store.save_name).hint_text("name").desired_width(90.0));
        if ui.button("save preset").on_hover_text(format!("write the parameters to {}/<name>.toml", store.dir.display())).clicked() {
            *msg = Some(save_preset(mat, store));
            store.refresh();
        }
    });
    if mat.method.table.is_empty() {
        ui.weak("no parameters of its own (the base material below)");
    }
    for (i, d) in mat.method.table.iter().enumerate() {
        let v = &mut mat.params.values[i];
        let before = *v;
        let tip = format!("{}\nrange {} · default {}", d.meaning, d.range_text(), d.value_text(d.default));
        if matches!(d.kind, ParamKind::Float | ParamKind::Int) {
            ui.label(d.name).on_hover_text(&tip);
        }
        ui.horizontal(|ui| {
            match d.kind {
                ParamKind::Float | ParamKind::Int => {
                    let spec = slider_spec(d);
                    let mut s = egui::Slider::new(v, spec.range);
                    if !d.unit.is_empty() {
                        s = s.suffix(format!(" {}", d.unit));
                    }
                    if spec.integer {
                        s = s.integer();
                    } else if spec.log {
                        s = s.logarithmic(true);
                    }
                    ui.add(s).on_hover_text(&tip);
                }
                ParamKind::Bool => {
                    let mut b = *v != 0.0;
                    if ui.checkbox(&mut b, d.name).on_hover_text(&tip).changed() {
                        *v = f64::from(u8::from(b));
                    }
                }
                ParamKind::Choice(c) => {
                    let mut k = *v as usize;
                    egui::ComboBox::from_id_salt(d.name).selected_text(c.get(k).copied().unwrap_or("?")).show_ui(ui, |ui| {
                        for (j, name) in c.iter().enumerate() {
                            ui.selectable_value(&mut k, j, *name);
                        }
                    });
                    ui.label(d.name).on_hover_text(&tip);
                    *v = k as f64;
                }
            }
            if ui.small_button("reset").on_hover_text(format!("back to the default, {}", d.value_text(d.default))).clicked() {
                *v = d.default;
            }
        });
        if *v != before {
            *v = accept_edit(d, before, *v);
            if *v != before {
                changed = true;
                mat.preset = "custom".into();
            }
        }
    }
    ui.collapsing("base material", |ui| {
        let b = &mut mat.base;
        changed |= ui.color_edit_button_rgb(&mut b.base_color).on_hover_text("base colour (linear RGB)").changed();
        changed |= ui.add(egui::Slider::new(&mut b.metallic, 0.0..=1.0).text("metallic")).changed();
        let mut a = b.alpha[0];
        if ui.add(egui::Slider::new(&mut a, 0.01..=1.0).text("roughness α")).on_hover_text("microfacet α (isotropic)").changed() {
            b.alpha = [a, a];
            changed = true;
        }
    });
    changed
}

/// An environment pick compared without its file field (the path is applied on commit only).
struct EnvPickNoFile<'a>(&'a crate::environment::EnvPick);

impl PartialEq for EnvPickNoFile<'_> {
    fn eq(&self, o: &Self) -> bool {
        let (a, b) = (self.0, o.0);
        a.source == b.source && a.constant == b.constant && a.intensity == b.intensity && a.rotation_deg == b.rotation_deg
    }
}

/// Writes the material's parameters as a preset file; returns the message to show.
fn save_preset(mat: &Material, store: &PresetStore) -> String {
    let name = store.save_name.trim();
    if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') {
        return format!("preset name `{name}`: use letters, digits, - and _ only");
    }
    if let Err(e) = std::fs::create_dir_all(&store.dir) {
        return format!("cannot create the preset folder {}: {e}", store.dir.display());
    }
    let path = store.dir.join(format!("{name}.toml"));
    match glints_render::output::write_bytes_atomic(&path, mat.method.preset_to_toml(&mat.params).as_bytes()) {
        Ok(()) => format!("saved {}", path.display()),
        Err(e) => e.to_string(),
    }
}

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        // A real-time view: draw continuously.
        ctx.request_repaint();
        let now = Instant::now();
        let dt = self.last_frame.map(|t| now.duration_since(t).as_secs_f64()).unwrap_or(0.0);
        if self.last_frame.is_some() {
            self.stats.push(dt * 1e3);
        }
        self.last_frame = Some(now);
        // Animation steps are capped at 0.25 s so a slow frame does not jump the camera far.
        let step = dt.min(0.25) as f32;
        self.keys(&ctx);
        if let Some(res) = self.poll_screenshot() {
            let ok = res.is_ok();
            let text = res.unwrap_or_else(|e| e);
            if self.script.is_some() {
                if ok {
                    glints_methods::outln!("{text}");
                } else {
                    self.outcome.fail(text.clone());
                }
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
            self.status = text;
        }

        // Drag and drop: a file dropped on the window is opened (the first, if several).
        let dropped: Option<PathBuf> = ctx.input(|i| i.raw.dropped_files.first().map(|f| f.path().to_path_buf()));
        if let Some(p) = dropped {
            let text = p.to_string_lossy().into_owned();
            self.open_path = text.clone();
            self.open(&text);
        }
        if self.ui_visible {
            egui::Panel::top("top").show(ui, |ui| self.top_bar(ui));
            egui::Panel::left("controls").default_size(330.0).show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    match self.scene {
                        SceneKind::Comparison => self.comparison_panel(ui),
                        SceneKind::Night => self.night_panel(ui),
                        SceneKind::File => self.file_panel(ui),
                    }
                    ui.separator();
                    self.lights_panel(ui);
                    self.env_panel(ui);
                });
            });
            if self.scene == SceneKind::Night {
                egui::Panel::bottom("timeline").show(ui, |ui| self.timeline(ui));
            }
        }

        match self.scene {
            SceneKind::Night if self.night.playing => self.night.t = (self.night.t + step).rem_euclid(NIGHT_LOOP_SECONDS),
            SceneKind::Comparison if self.animate => self.cmp.camera.yaw_deg = (self.cmp.camera.yaw_deg + self.anim_speed * step).rem_euclid(360.0),
            _ => {}
        }

        egui::CentralPanel::no_frame().show(ui, |ui| {
            let rect = ui.available_rect_before_wrap();
            let resp = ui.allocate_rect(rect, Sense::drag());
            if self.fit_pending && rect.height() > 0.0 {
                self.cmp.fit_camera(rect.width() / rect.height());
                self.fit_pending = false;
            }
            let scroll = if resp.hovered() { ui.input(|i| i.smooth_scroll_delta().y) } else { 0.0 };
            if let Some(cam) = self.orbit_camera_mut() {
                // Drag: 0.3 degrees per point; wheel: 0.2 % of the distance per point scrolled.
                let d = resp.drag_delta();
                cam.yaw_deg -= 0.3 * d.x;
                cam.pitch_deg = (cam.pitch_deg + 0.3 * d.y).clamp(-89.0, 89.0);
                // 1 cm to 100 km: a file scene may be much larger or smaller than the comparison's object.
                cam.distance = (cam.distance * (-0.002 * scroll).exp()).clamp(0.01, 1.0e5);
            }
            let ppp = ctx.pixels_per_point();
            let (w, h) = ((rect.width() * ppp).round().max(1.0) as u32, (rect.height() * ppp).round().max(1.0) as u32);
            self.view_px = [(rect.left() * ppp).round() as u32, (rect.top() * ppp).round() as u32, w, h];
            match self.render(w, h) {
                Ok(()) => {
                    self.error = None;
                    self.frames_rendered += 1;
                    self.report_memory();
                }
                Err(e) => {
                    if self.script.is_some() {
                        self.outcome.fail(e.to_string());
                        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                    }
                    self.error = Some(e.to_string());
                }
            }
            if let Some(v) = &self.view {
                let uv = Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0));
                ui.painter().image(v.id, rect, uv, Color32::WHITE);
            }
            if ctx.input(|i| !i.raw.hovered_files.is_empty()) {
                ui.painter().rect_filled(rect, 0.0, Color32::from_black_alpha(160));
                ui.painter().text(rect.center(), egui::Align2::CENTER_CENTER, "drop a .toml scene, .gltf or .glb file to open it", egui::FontId::proportional(18.0), Color32::WHITE);
            }
            if let Some(e) = &self.error {
                ui.painter().text(rect.center(), egui::Align2::CENTER_CENTER, e, egui::FontId::proportional(14.0), Color32::from_rgb(255, 90, 90));
            }
            self.overlay_px = [0; 4];
            if self.ui_visible {
                let o = self.overlay(&ctx, rect);
                self.overlay_px = [(o.left() * ppp).round() as u32, (o.top() * ppp).round() as u32, (o.width() * ppp).round() as u32, (o.height() * ppp).round() as u32];
            }
        });

        // Scripted mode: after N frames, save and close.
        if let Some(s) = &mut self.script
            && !s.asked
            && self.frames_rendered >= s.frames
        {
            s.asked = true;
            match s.screenshot.clone() {
                None => ctx.send_viewport_cmd(egui::ViewportCommand::Close),
                Some(p) if matches!(glints_render::output::kind_of(&p), Ok(glints_render::output::ImageKind::Exr)) => {
                    match self.save_exr(&p) {
                        Ok(m) => glints_methods::outln!("{m}"),
                        Err(e) => self.outcome.fail(e),
                    }
                    ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                }
                Some(p) => self.ask_screenshot(&ctx, p),
            }
        }
    }
}

/// How the parameter panel shows a numeric parameter: the slider's range (the table's), log
/// scale for wide positive ranges (densities, sizes), whole steps for integers.
struct SliderSpec {
    range: std::ops::RangeInclusive<f64>,
    log: bool,
    integer: bool,
}

fn slider_spec(d: &glints_methods::ParamDesc) -> SliderSpec {
    let integer = matches!(d.kind, ParamKind::Int);
    SliderSpec { range: d.min..=d.max, log: !integer && d.min > 0.0 && d.max / d.min >= 100.0, integer }
}

/// The panel's last word on an edit: the widgets stay in range, but the table's check decides
/// (a bad value is never uploaded; the old one stays).
fn accept_edit(d: &glints_methods::ParamDesc, before: f64, after: f64) -> f64 {
    if d.check(after).is_ok() { after } else { before }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameter_sliders_span_the_table_ranges_and_bad_edits_are_refused() {
        // Would catch a slider wider or narrower than the parameter's range, a default outside
        // it, a log scale on a range that crosses 0, or an out-of-range value reaching the GPU.
        let mut n = 0;
        for m in glints_methods::methods() {
            for d in m.table.iter().filter(|d| matches!(d.kind, ParamKind::Float | ParamKind::Int)) {
                let s = slider_spec(d);
                assert_eq!((*s.range.start(), *s.range.end()), (d.min, d.max), "{}.{}", m.id, d.name);
                assert!(s.range.contains(&d.default), "{}.{}: default {} outside the slider", m.id, d.name, d.default);
                assert!(!s.log || d.min > 0.0, "{}.{}: log scale over a range reaching 0", m.id, d.name);
                assert_eq!(s.integer, matches!(d.kind, ParamKind::Int));
                let mid = 0.5 * (d.min + d.max);
                let mid = if s.integer { mid.round() } else { mid };
                assert_eq!(accept_edit(d, d.default, mid), mid, "{}.{}: an in-range edit is kept", m.id, d.name);
                for bad in [d.max + (d.max - d.min).max(1.0), d.min - (d.max - d.min).max(1.0), f64::NAN, f64::INFINITY] {
                    assert_eq!(accept_edit(d, d.default, bad).to_bits(), d.default.to_bits(), "{}.{}: {bad} accepted", m.id, d.name);
                }
                n += 1;
            }
        }
        assert!(n > 20, "only {n} numeric parameters checked");
    }

    #[test]
    fn memory_report_schedule_and_reading() {
        // Would catch a schedule that misses frame 1000 / the last frame (the must-show pair)
        // or a VmRSS parse that silently gives nothing on Linux.
        for (f, last, yes) in [(1, 10_000, true), (10, 10_000, true), (100, 10_000, true), (1000, 10_000, true), (1050, 10_000, false), (9999, 10_000, false), (10_000, 10_000, true), (37, 37, true), (5, 37, false)] {
            assert_eq!(reports_memory_at(f, last), yes, "frame {f} of {last}");
        }
        assert_eq!(memory_reference_frame(10_000), 1000);
        assert_eq!(memory_reference_frame(500), 100);
        #[cfg(target_os = "linux")]
        {
            let kb = resident_kb().expect("VmRSS of /proc/self/status");
            assert!(kb > 1000, "resident memory {kb} kB");
        }
    }

    #[test]
    fn saved_preset_is_listed_and_loads_back() {
        // Would catch a file the picker does not list for its method, one listed for another
        // method, or values that do not survive the round trip (e.g. a lost parameter).
        let dir = std::env::temp_dir().join(format!("glints-view-presets-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut c = Comparison::new();
        let m = glints_methods::methods().iter().find(|m| !m.table.is_empty()).expect("a method with parameters");
        c.sides[0].material.set_method(m, "default").unwrap();
        let mat = &mut c.sides[0].material;
        let d = m.table[0];
        // A value inside the range and different from the default.
        let v = if matches!(d.kind, ParamKind::Float) { d.min + 0.37 * (d.max - d.min) } else if d.default == d.min { d.max } else { d.min };
        mat.params.values[0] = v;
        let mut store = PresetStore { dir: dir.clone(), save_name: "bad name!".into(), ..Default::default() };
        assert!(save_preset(mat, &store).contains("letters, digits"), "a bad name is refused");
        store.save_name = "mine".into();
        let msg = save_preset(mat, &store);
        assert!(msg.starts_with("saved"), "{msg}");
        store.refresh();
        assert_eq!(store.files.len(), 1);
        assert_eq!(store.files[0].1.as_deref(), Some(m.id));
        let back = m.preset(&store.files[0].0.display().to_string()).unwrap();
        for (a, b) in back.values.iter().zip(&mat.params.values) {
            assert!((a - b).abs() <= 1e-6 * b.abs().max(1.0), "{a} != {b}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
