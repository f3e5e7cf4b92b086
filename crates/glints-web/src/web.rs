//! The wasm side: the page's `App` (exported to JavaScript with wasm-bindgen).
//!
//! Each frame the renderer draws the scene into its own targets (`Targets`, the canvas's size);
//! the page reads the tone-mapped `ldr` target back (`read_canvas`, sRGB-encoded RGBA8) and puts
//! it on a 2D canvas. Not a WebGPU canvas: Chromium's headless SwiftShader cannot back a WebGPU
//! swap chain ("Could not find SharedImageBackingFactory ... WebgpuSwapChainTexture"), after
//! which its device fails, and the page must run where the browser test runs it. The readback
//! costs a copy per frame; presenting through a WebGPU canvas where it works is open work. GPU times are
//! the renderer's timestamp queries where the adapter offers them, read back a frame or two
//! late (glints-render `timing`); nothing here blocks on the GPU.

use crate::{BreakMode, broken_wgsl};
use glints_methods::{MethodInfo, ParamKind, SmoothLobe};
use glints_render::mesh::MeshKind;
use glints_render::renderer::GpuScene;
use glints_render::{FrameSettings, Gpu, Renderer, Scene, ShadingPath, Targets};
use glints_view::comparison::Comparison;
use std::cell::RefCell;
use std::fmt::Write as _;
use std::rc::Rc;
use std::sync::Arc;
use wasm_bindgen::prelude::*;

type JsResult<T> = Result<T, JsValue>;

fn err(e: impl std::fmt::Display) -> JsValue {
    JsValue::from_str(&e.to_string())
}

/// JSON string literal.
fn js(s: &str) -> String {
    let mut o = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(o, "\\u{:04x}", c as u32);
            }
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

/// A JSON number (finite; the tables' values are).
fn num(v: f64) -> String {
    if v.is_finite() { format!("{v}") } else { "null".into() }
}

/// Which scene the page shows.
#[derive(Clone, Copy, PartialEq)]
enum Which {
    Comparison,
    Night,
}

struct State {
    gpu: Arc<Gpu>,
    r: Rc<Renderer>,
    targets: Rc<Targets>,
    cmp: Comparison,
    which: Which,
    night_method: &'static MethodInfo,
    night_preset: String,
    night_t: f32,
    settings: FrameSettings,
    scene: Option<GpuScene>,
    dirty: bool,
    /// Broken copies of methods (`?break=`), looked up before the registry.
    broken: Vec<&'static MethodInfo>,
}

impl State {
    fn method(&self, id: &str) -> JsResult<&'static MethodInfo> {
        if let Some(m) = self.broken.iter().find(|m| m.id == id) {
            return Ok(m);
        }
        glints_methods::method(id).map_err(err)
    }

    fn scene(&self) -> Scene {
        match self.which {
            Which::Comparison => self.cmp.scene(),
            Which::Night => glints_render::night::night_scene(self.night_method),
        }
    }
}

/// The page's state. Methods that take a side edit the left (0) or right (1) half of the split
/// view; without split view the left half is the one shown.
#[wasm_bindgen]
pub struct App {
    s: Rc<RefCell<State>>,
}

/// Opens WebGPU, with targets of `width × height` pixels. Rejects with a message the page
/// shows when the browser has no WebGPU adapter or device.
#[wasm_bindgen]
pub async fn open(width: u32, height: u32) -> JsResult<App> {
    let gpu = Arc::new(Gpu::new_web().await.map_err(err)?);
    let (w, h) = (width.max(1), height.max(1));
    let r = Rc::new(Renderer::new(gpu.clone()).map_err(err)?);
    let targets = Rc::new(Targets::new(&gpu, w, h).map_err(err)?);
    let mut cmp = Comparison::new();
    let first = glints_view::default_method();
    cmp.set_method(first, "default").map_err(err)?;
    cmp.fit_camera(w as f32 / h as f32);
    let state = State {
        gpu,
        r,
        targets,
        cmp,
        which: Which::Comparison,
        night_method: first,
        night_preset: "default".into(),
        night_t: 0.0,
        settings: FrameSettings::default(),
        scene: None,
        dirty: true,
        broken: Vec::new(),
    };
    Ok(App { s: Rc::new(RefCell::new(state)) })
}

#[wasm_bindgen]
impl App {
    /// The adapter, and whether passes are timed on the GPU.
    pub fn adapter(&self) -> String {
        let s = self.s.borrow();
        format!("{{\"name\":{},\"timestamps\":{},\"deferred\":{}}}", js(&s.gpu.describe()), s.gpu.timestamps, s.gpu.device.features().contains(wgpu::Features::PRIMITIVE_INDEX))
    }

    /// Every method (registry order) with its parameter table (unit, range, default, meaning,
    /// kind), its presets and what its contract says the browser test should see.
    pub fn methods_json() -> String {
        let mut o = String::from("[");
        for (i, m) in glints_methods::methods().iter().enumerate() {
            if i > 0 {
                o.push(',');
            }
            let presets: Vec<String> = std::iter::once("default").chain(m.presets.iter().map(|p| p.name)).map(js).collect();
            let params: Vec<String> = m
                .table
                .iter()
                .map(|p| {
                    let kind = match p.kind {
                        ParamKind::Float => js("float"),
                        ParamKind::Int => js("int"),
                        ParamKind::Bool => js("bool"),
                        ParamKind::Choice(c) => format!("[{}]", c.iter().map(|x| js(x)).collect::<Vec<_>>().join(",")),
                    };
                    format!(
                        "{{\"name\":{},\"unit\":{},\"min\":{},\"max\":{},\"default\":{},\"meaning\":{},\"kind\":{kind}}}",
                        js(p.name),
                        js(p.unit),
                        num(p.min),
                        num(p.max),
                        num(p.default),
                        js(p.meaning)
                    )
                })
                .collect();
            let _ = write!(o, "{{\"id\":{},\"title\":{},\"citation\":{},\"presets\":[{}],\"params\":[{}]}}", js(m.id), js(m.title), js(m.citation), presets.join(","), params.join(","));
        }
        o.push(']');
        o
    }

    /// Replaces method `id` by a broken copy (`mode`: compile or dark) for the rest of the
    /// page's life: the browser test's demonstration that a broken shader fails it.
    pub fn break_method(&self, id: &str, mode: &str) -> JsResult<()> {
        let mode = BreakMode::parse(mode).map_err(err)?;
        let m = glints_methods::method(id).map_err(err)?;
        let src: &'static str = Box::leak(broken_wgsl(m.id, m.wgsl, mode).map_err(err)?.into_boxed_str());
        let copy: &'static MethodInfo = Box::leak(Box::new(MethodInfo { wgsl: src, ..*m }));
        let mut s = self.s.borrow_mut();
        s.broken.push(copy);
        // The renderer caches pipelines by method id, so the copy must be in place before the
        // method's first frame: the page calls this at start, and the halves already holding
        // the method (the viewer's default) get the copy now.
        for side in &mut s.cmp.sides {
            if side.material.method.id == id {
                let preset = side.material.preset.clone();
                side.material.set_method(copy, &preset).map_err(err)?;
            }
        }
        if s.night_method.id == id {
            s.night_method = copy;
        }
        s.dirty = true;
        web_sys::console::warn_1(&format!("glints-web: method {id} replaced by a broken copy ({mode:?}) on request (?break)").into());
        Ok(())
    }

    /// Puts method `id` with `preset` on one half (comparison) or on every glinty material (night).
    pub fn set_method(&self, side: u32, id: &str, preset: &str) -> JsResult<()> {
        let mut s = self.s.borrow_mut();
        let m = s.method(id)?;
        m.preset(preset).map_err(err)?;
        match s.which {
            Which::Comparison => {
                let i = side_index(side)?;
                s.cmp.sides[i].material.set_method(m, preset).map_err(err)?;
            }
            Which::Night => {
                s.night_method = m;
                s.night_preset = preset.into();
            }
        }
        s.dirty = true;
        Ok(())
    }

    /// Sets one parameter of a half's method; the error names it and its range.
    pub fn set_param(&self, side: u32, name: &str, value: f64) -> JsResult<()> {
        let mut s = self.s.borrow_mut();
        let i = side_index(side)?;
        s.cmp.sides[i].material.params.set(name, value).map_err(err)?;
        s.dirty = true;
        Ok(())
    }

    /// The method, preset and parameter values of a half, as JSON.
    pub fn side_json(&self, side: u32) -> JsResult<String> {
        let s = self.s.borrow();
        let m = &s.cmp.sides[side_index(side)?].material;
        let vals: Vec<String> = m.method.table.iter().map(|p| format!("{}:{}", js(p.name), num(m.params.get(p.name).unwrap_or(p.default)))).collect();
        Ok(format!("{{\"method\":{},\"preset\":{},\"values\":{{{}}}}}", js(m.method.id), js(&m.preset), vals.join(",")))
    }

    /// The scene: comparison or night.
    pub fn set_scene(&self, name: &str) -> JsResult<()> {
        let mut s = self.s.borrow_mut();
        s.which = match name {
            "comparison" => Which::Comparison,
            "night" => Which::Night,
            _ => return Err(err(format!("scene `{name}` is unknown; use comparison or night"))),
        };
        if s.which == Which::Night {
            let (m, p) = (s.cmp.sides[0].material.method, s.cmp.sides[0].material.preset.clone());
            s.night_method = m;
            s.night_preset = p;
        }
        s.dirty = true;
        Ok(())
    }

    pub fn set_split(&self, on: bool) {
        let mut s = self.s.borrow_mut();
        s.cmp.split = on;
        let aspect = s.targets.width as f32 / s.targets.height as f32;
        s.cmp.fit_camera(aspect);
        s.dirty = true;
    }

    /// The mesh of the comparison scene: plane, cube, sphere, capsule or model.
    pub fn set_mesh(&self, name: &str) -> JsResult<()> {
        let mut s = self.s.borrow_mut();
        let mesh = MeshKind::ALL.into_iter().find(|k| k.name() == name).ok_or_else(|| {
            err(format!("mesh `{name}` is unknown; use {}", MeshKind::ALL.map(|k| k.name()).join(", ")))
        })?;
        s.cmp.mesh = mesh;
        let aspect = s.targets.width as f32 / s.targets.height as f32;
        s.cmp.fit_camera(aspect);
        s.dirty = true;
        Ok(())
    }

    /// The shading path: forward or deferred.
    pub fn set_path(&self, name: &str) -> JsResult<()> {
        self.s.borrow_mut().settings.path = ShadingPath::parse(name).map_err(err)?;
        Ok(())
    }

    /// Exposure in EV (stops), in [-10, 10].
    pub fn set_exposure(&self, ev: f32) -> JsResult<()> {
        if !ev.is_finite() || !(-10.0..=10.0).contains(&ev) {
            return Err(err(format!("exposure {ev} EV: give a value in [-10, 10]")));
        }
        self.s.borrow_mut().settings.exposure_ev = ev;
        Ok(())
    }

    /// Orbit camera: turn by (yaw, pitch) degrees; pitch stays in [-89, 89].
    pub fn orbit(&self, dyaw: f32, dpitch: f32) {
        let mut s = self.s.borrow_mut();
        let c = &mut s.cmp.camera;
        if dyaw.is_finite() && dpitch.is_finite() {
            c.yaw_deg = (c.yaw_deg + dyaw).rem_euclid(360.0);
            c.pitch_deg = (c.pitch_deg + dpitch).clamp(-89.0, 89.0);
        }
    }

    /// Orbit camera: distance times `factor` (> 0), kept in [0.5, 100].
    pub fn zoom(&self, factor: f32) {
        let mut s = self.s.borrow_mut();
        if factor.is_finite() && factor > 0.0 {
            s.cmp.camera.distance = (s.cmp.camera.distance * factor).clamp(0.5, 100.0);
        }
    }

    /// New canvas size in pixels (the page calls it when the canvas is resized); the camera
    /// distance is fitted to it again.
    pub fn resize(&self, width: u32, height: u32) -> JsResult<()> {
        let mut s = self.s.borrow_mut();
        if width == 0 || height == 0 || (width, height) == (s.targets.width, s.targets.height) {
            return Ok(());
        }
        s.targets = Rc::new(Targets::new(&s.gpu, width, height).map_err(err)?);
        // Frame the object for the new aspect (the canvas's first size comes with its first frame).
        s.cmp.fit_camera(width as f32 / height as f32);
        Ok(())
    }

    /// Renders one frame into the targets (the page then shows it with `read_canvas`), `dt`
    /// seconds after the last (the night camera's clock). Returns the GPU times per pass as JSON (`[]` until the first timestamps arrive,
    /// and always without timestamp queries).
    pub fn frame(&self, dt: f32) -> JsResult<String> {
        let mut guard = self.s.borrow_mut();
        let s = &mut *guard;
        if s.dirty || s.scene.is_none() {
            let mut scene = s.scene();
            if s.which == Which::Night {
                let (m, p) = (s.night_method, s.night_preset.clone());
                scene.set_method(m, &p).map_err(err)?;
            }
            s.scene = Some(s.r.upload(&scene).map_err(err)?);
            s.dirty = false;
        }
        if dt.is_finite() && dt > 0.0 {
            s.night_t = (s.night_t + dt.min(0.25)).rem_euclid(glints_render::night::NIGHT_LOOP_SECONDS);
        }
        let camera = match s.which {
            Which::Comparison => s.cmp.camera,
            Which::Night => glints_render::night::night_camera(s.night_t),
        };
        let gs = s.scene.as_mut().expect("uploaded above");
        gs.scene.camera = camera;
        let times = s.r.render(gs, &s.targets, &s.settings).map_err(err)?;
        s.gpu.check("rendering the frame").map_err(err)?;
        Ok(format!("[{}]", times.passes.iter().map(|p| format!("{{\"pass\":{},\"ms\":{}}}", js(p.pass), num(p.ms))).collect::<Vec<_>>().join(",")))
    }

    /// The canvas's image (the 3D view, tone-mapped) as PNG bytes, for the download button.
    pub fn screenshot_png(&self) -> js_sys::Promise {
        let s = self.s.clone();
        wasm_bindgen_futures::future_to_promise(async move {
            let (px, w, h) = ldr_of(&s).await?;
            let mut png = Vec::new();
            image::ImageEncoder::write_image(image::codecs::png::PngEncoder::new(&mut png), &px.concat(), w, h, image::ExtendedColorType::Rgba8).map_err(err)?;
            Ok(js_sys::Uint8Array::from(&png[..]).into())
        })
    }

    /// The canvas's last frame (the 3D view, tone-mapped) as sRGB RGBA8 bytes, row-major from the top.
    pub fn read_canvas(&self) -> js_sys::Promise {
        let s = self.s.clone();
        wasm_bindgen_futures::future_to_promise(async move {
            let (px, _, _) = ldr_of(&s).await?;
            Ok(js_sys::Uint8Array::from(&px.concat()[..]).into())
        })
    }

    /// One tile of the gallery: the comparison scene's current mesh with method `id` (its
    /// `default` preset) on the left half's base material, `width × height`, offscreen.
    /// Resolves to sRGB RGBA8 bytes.
    pub fn render_tile(&self, id: String, width: u32, height: u32) -> js_sys::Promise {
        let s = self.s.clone();
        wasm_bindgen_futures::future_to_promise(async move {
            let (r, t) = {
                let st = s.borrow();
                let m = st.method(&id)?;
                let mut c = Comparison::new();
                c.mesh = st.cmp.mesh;
                c.sides[0].material.base = st.cmp.sides[0].material.base.clone();
                c.set_method(m, "default").map_err(err)?;
                c.camera.yaw_deg = st.cmp.camera.yaw_deg;
                c.camera.pitch_deg = st.cmp.camera.pitch_deg;
                c.fit_camera(width as f32 / height.max(1) as f32);
                let t = Targets::new(&st.gpu, width, height).map_err(err)?;
                let g = st.r.upload(&c.scene()).map_err(err)?;
                st.r.render(&g, &t, &st.settings).map_err(err)?;
                (st.r.clone(), t)
            };
            let px = r.read_ldr_async(&t).await.map_err(err)?;
            Ok(js_sys::Uint8Array::from(&px.concat()[..]).into())
        })
    }

    /// The browser test's render: built-in scene `scene` (plane or sphere) at `size`², forward,
    /// with method `id` (its `default` preset) or, with `smooth`, its smooth lobe (`none`, with
    /// the Beckmann NDF where the contract's smooth lobe is Beckmann) — the pair the native
    /// contract suite's `sparkles_where_declared` judges. Resolves to the linear HDR radiance
    /// (RGBA f32, alpha = coverage) of an offscreen target.
    pub fn render_probe(&self, id: String, scene: String, size: u32, smooth: bool) -> js_sys::Promise {
        let s = self.s.clone();
        wasm_bindgen_futures::future_to_promise(async move {
            let hdr = probe(&s, &id, &scene, size, smooth).await?;
            let flat: Vec<f32> = hdr.into_iter().flatten().collect();
            Ok(js_sys::Float32Array::from(&flat[..]).into())
        })
    }

    /// GPU errors recorded since the last call (validation errors arrive asynchronously in a
    /// browser): `""` when there were none.
    pub fn take_errors(&self) -> String {
        match self.s.borrow().gpu.check("running the page") {
            Ok(()) => String::new(),
            Err(e) => e.to_string(),
        }
    }
}

fn side_index(side: u32) -> JsResult<usize> {
    match side {
        0 | 1 => Ok(side as usize),
        _ => Err(err(format!("side {side}: use 0 (left) or 1 (right)"))),
    }
}

/// The last frame's `ldr` pixels and the size. The state is not borrowed across the await
/// (the page may draw a frame meanwhile): the renderer and targets are shared (`Rc`).
async fn ldr_of(s: &Rc<RefCell<State>>) -> JsResult<(Vec<[u8; 4]>, u32, u32)> {
    let (r, t) = {
        let st = s.borrow();
        (st.r.clone(), st.targets.clone())
    };
    let px = r.read_ldr_async(&t).await.map_err(err)?;
    Ok((px, t.width, t.height))
}

async fn probe(s: &Rc<RefCell<State>>, id: &str, scene: &str, size: u32, smooth: bool) -> JsResult<Vec<[f32; 4]>> {
    if !(16..=1024).contains(&size) {
        return Err(err(format!("probe size {size}: give 16 to 1024 pixels")));
    }
    let (r, t) = {
        let st = s.borrow();
        let m = st.method(id)?;
        let base = st.method(glints_methods::baseline().id)?;
        let mut sc = Scene::load(scene).map_err(err)?;
        sc.set_method(base, "default").map_err(err)?;
        if m.contract.smooth == SmoothLobe::Beckmann {
            for mat in sc.materials.iter_mut().filter(|x| x.glinty) {
                mat.base.ndf = glints_methods::Ndf::Beckmann;
            }
        }
        if !smooth {
            sc.set_method(m, "default").map_err(err)?;
        }
        let t = Targets::new(&st.gpu, size, size).map_err(err)?;
        let g = st.r.upload(&sc).map_err(err)?;
        st.r.render(&g, &t, &FrameSettings::default()).map_err(err)?;
        (st.r.clone(), t)
    };
    r.read_hdr_async(&t).await.map_err(err)
}
