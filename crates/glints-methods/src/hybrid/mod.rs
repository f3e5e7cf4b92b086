//! Hybrid near/far glints (issue 24): a material that runs one method (`near`) where a glint
//! covers pixels and another (`far`) where single glints are far below a pixel, with a band
//! between in which both run and mix. See README.md for the design (measure, band, blend,
//! matching, what cannot be matched).
//!
//! A hybrid is a [`MethodInfo`] composed from two registered ones, id `<near>+<far>`, made on
//! first use and kept for the program's life ([`hybrid`], and [`crate::method`] for ids with a
//! `+`). Everything that takes a method (renderer, quality, probe kernels, export, bench, viewer)
//! takes a hybrid the same way: its WGSL is the near method's, the far method's (shared files
//! once, its textures renumbered after the near method's) and a generated glue with
//! `<near>_<far>_prepare` / `_eval` / `_eval_area`, whose parameter struct holds both methods'
//! structs and the band. Outside the band only one method's prepare and eval run (a real
//! branch on the per-pixel weight); inside both run.

use crate::params::{ParamDesc, ParamKind, ParamValues, Scalar};
use crate::registry::{Contract, Convergence, LightSupport, Lights, MethodInfo, MethodKind, PresetDef, Randomization, ResourceDesc, SmoothLobe, SpeedGoals};
use std::sync::Mutex;

/// The band's WGSL helpers (measure, weight, dither, debug colours).
pub const HYBRID_WGSL: &str = include_str!("hybrid.wgsl");

/// At most this many distinct hybrids in one program: the deferred path reserves two lighting
/// slots (glints on, off) for each (`glints-render` `slot_count`), so the number is fixed.
pub const HYBRID_MAX: usize = 8;

/// Bytes of the band's fields at the end of a hybrid's parameter struct (5 used, 3 padding).
pub const BAND_BYTES: usize = 32;

/// First binding of a method's textures in group 1 (glints-render `resources.rs`: 0 = Material,
/// 1 = the method's parameters).
const FIRST_RESOURCE_BINDING: u32 = 2;

/// Prefix of the far method's parameters in a hybrid's table (`far_log_density`, ...).
pub const FAR_PREFIX: &str = "far_";

/// Default start of the band: microfacets per pixel where the far method begins to mix in.
pub const BAND_START: f64 = 2.0e4;
/// Default end of the band: microfacets per pixel from which only the far method runs.
pub const BAND_END: f64 = 2.0e5;
/// The band of every hybrid's `early` preset, microfacets per pixel.
pub const EARLY_BAND: (f64, f64) = (0.25, 2.0);
/// Range of the band's ends, microfacets per pixel.
pub const BAND_RANGE: (f64, f64) = (1e-3, 1e15);
/// Range of the measure's density (microfacets per unit UV area).
pub const DENSITY_RANGE: (f64, f64) = (1e-6, 1e30);

/// The band's rows of a hybrid's table; `offset` is relative to the band (added at creation).
const BAND_TABLE: [ParamDesc; 5] = [
    ParamDesc {
        name: "band_start",
        unit: "microfacets/px",
        min: BAND_RANGE.0,
        max: BAND_RANGE.1,
        default: BAND_START,
        meaning: "Expected microfacets per pixel (density x the pixel's UV area) where the far method starts to mix in; below it only the near method runs.",
        kind: ParamKind::Float,
        scalar: Scalar::F32,
        offset: 0,
    },
    ParamDesc {
        name: "band_end",
        unit: "microfacets/px",
        min: BAND_RANGE.0,
        max: BAND_RANGE.1,
        default: BAND_END,
        meaning: "Expected microfacets per pixel from which only the far method runs (must be above band_start; the weight is linear in ln N between).",
        kind: ParamKind::Float,
        scalar: Scalar::F32,
        offset: 4,
    },
    ParamDesc {
        name: "band_density",
        unit: "1/UV²",
        min: DENSITY_RANGE.0,
        max: DENSITY_RANGE.1,
        default: 1e6,
        meaning: "Mean microfacet density per unit UV area the measure uses: set from the near method's parameters (its density and randomization) unless given.",
        kind: ParamKind::Float,
        scalar: Scalar::F32,
        offset: 8,
    },
    ParamDesc {
        name: "band_blend",
        unit: "",
        min: 0.0,
        max: 1.0,
        default: 0.0,
        meaning: "In the band: mix (both methods run, weighted) or dither (one per pixel, chosen by a surface hash; half the cost, no overlaid patterns, visible noise).",
        kind: ParamKind::Choice(&["mix", "dither"]),
        scalar: Scalar::U32,
        offset: 12,
    },
    ParamDesc {
        name: "band_view",
        unit: "",
        min: 0.0,
        max: 1.0,
        default: 0.0,
        meaning: "Debug view of the band: the specular term tinted, plus a tinted diffuse-like term, red (near only), yellow (band), green (far only).",
        kind: ParamKind::Bool,
        scalar: Scalar::U32,
        offset: 16,
    },
];

/// The hybrids made so far: (id, info). Entries are never removed, so a `&'static` stays valid.
static MADE: Mutex<Vec<&'static MethodInfo>> = Mutex::new(Vec::new());

fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

/// `<near>+<far>` split into its ids (None: not a hybrid id).
pub fn split_id(id: &str) -> Option<(&str, &str)> {
    id.split_once('+')
}

/// The WGSL name prefix of a method id: the id itself, or `<near>_<far>` for a hybrid.
pub fn wgsl_prefix(id: &str) -> String {
    id.replace('+', "_")
}

/// Whether `m` is a hybrid.
pub fn is_hybrid(m: &MethodInfo) -> bool {
    m.id.contains('+')
}

/// The near and far methods of a hybrid (None for a registered method).
pub fn parts(m: &MethodInfo) -> Option<(&'static MethodInfo, &'static MethodInfo)> {
    let (a, b) = split_id(m.id)?;
    Some((crate::registry::method(a).ok()?, crate::registry::method(b).ok()?))
}

/// Index of a hybrid among those made so far (in `0..HYBRID_MAX`): its deferred lighting slots.
pub fn index(m: &MethodInfo) -> Option<usize> {
    MADE.lock().unwrap_or_else(|p| p.into_inner()).iter().position(|h| h.id == m.id)
}

/// The hybrid `<near>+<far>` by id (made on first use).
pub fn by_id(id: &str) -> Result<&'static MethodInfo, String> {
    let (a, b) = split_id(id).ok_or_else(|| format!("`{id}` is not a hybrid id (give <near>+<far>, e.g. chermain2020+shopf)"))?;
    let near = crate::registry::registered(a).map_err(|e| format!("hybrid `{id}`: near method: {e}"))?;
    let far = crate::registry::registered(b).map_err(|e| format!("hybrid `{id}`: far method: {e}"))?;
    hybrid(near, far)
}

/// The hybrid of two registered methods (made on first use, then the same `&'static`). Refused,
/// by name: a hybrid of hybrids, a method with itself, more than [`HYBRID_MAX`] hybrids, or a
/// far method whose parameter names collide after the `far_` prefix.
pub fn hybrid(near: &'static MethodInfo, far: &'static MethodInfo) -> Result<&'static MethodInfo, String> {
    let id = format!("{}+{}", near.id, far.id);
    if is_hybrid(near) || is_hybrid(far) {
        return Err(format!("hybrid `{id}`: near and far must be registered methods, not hybrids"));
    }
    if near.id == far.id {
        return Err(format!("hybrid `{id}`: near and far are the same method; give a different far method or no `far`"));
    }
    let mut made = MADE.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(h) = made.iter().find(|h| h.id == id) {
        return Ok(h);
    }
    if made.len() >= HYBRID_MAX {
        return Err(format!(
            "hybrid `{id}`: this program already uses {HYBRID_MAX} hybrids ({}), the most the deferred path has lighting slots for; use fewer distinct near+far pairs",
            made.iter().map(|h| h.id).collect::<Vec<_>>().join(", ")
        ));
    }
    let info: &'static MethodInfo = Box::leak(Box::new(build(near, far, id)?));
    made.push(info);
    Ok(info)
}

/// The far method's WGSL to append after the near method's: the text the two share at their
/// start removed (methods that build on another concatenate the same files first: perlin.wgsl
/// for wang2016, kica2024 and shopf; wang2016.wgsl for kica2024), cut back to a line start,
/// and its textures' bindings moved after the near method's (`@group(1) @binding(2 + i)` ->
/// `2 + near's count + i`).
fn far_wgsl(near: &MethodInfo, far: &MethodInfo) -> String {
    let common = near.wgsl.bytes().zip(far.wgsl.bytes()).take_while(|(a, b)| a == b).count();
    let cut = if common == far.wgsl.len() { common } else { far.wgsl[..common].rfind('\n').map_or(0, |i| i + 1) };
    let mut w = far.wgsl[cut..].to_string();
    let first = FIRST_RESOURCE_BINDING;
    // Through placeholders, so binding 2 -> 3 does not then become 3 -> 4.
    for i in 0..far.resources.len() as u32 {
        w = w.replace(&format!("@group(1) @binding({})", first + i), &format!("@group(1) @binding(HYBRID_FAR_{i})"));
    }
    for i in 0..far.resources.len() as u32 {
        w = w.replace(&format!("@group(1) @binding(HYBRID_FAR_{i})"), &format!("@group(1) @binding({})", first + near.resources.len() as u32 + i));
    }
    w
}

/// The smooth-lobe NDF expression of a method in WGSL (`m.ndf` or Beckmann).
fn ndf_expr(s: SmoothLobe) -> &'static str {
    match s {
        SmoothLobe::MaterialNdf => "m.ndf",
        SmoothLobe::Beckmann => "NDF_BECKMANN",
    }
}

/// The generated glue: structs, prepare, eval and eval_area of the pair.
fn glue(near: &MethodInfo, far: &MethodInfo, pfx: &str, params: &str, pixel: &str) -> String {
    let (n, f) = (near.id, far.id);
    let near_area = crate::shaders::area_body(near, "p", "px", "m", &format!("{n}_eval"));
    let far_area = crate::shaders::area_body(far, "p", "px", "m", &format!("{f}_eval"));
    // Smooth lobes: a far method forced to Beckmann under a GGX material (or the reverse) is
    // rescaled to the near method's lobe per light (issue 24: "smooth lobe identical").
    let lobe_fix = if near.contract.smooth == far.contract.smooth {
        String::new()
    } else {
        format!(
            "    let ln = microfacet_specular_cos(wi, wo, m.alpha, {nn}, material_f0(m));\n\
             \x20   let lf = microfacet_specular_cos(wi, wo, m.alpha, {nf}, material_f0(m));\n\
             \x20   let k = select(vec3f(1.0), ln / max(lf, vec3f(1e-30)), lf > vec3f(1e-30));\n\
             \x20   return v * k;\n",
            nn = ndf_expr(near.contract.smooth),
            nf = ndf_expr(far.contract.smooth)
        )
    };
    let far_fix = if lobe_fix.is_empty() { "    return v;\n".to_string() } else { lobe_fix };
    format!(
        "// ---- hybrid `{n}+{f}` (generated by glints_methods::hybrid) ----\n\
         {HYBRID_WGSL}\n\
         struct {params} {{\n    near: {np},\n    far: {fp},\n    band_start: f32,\n    band_end: f32,\n    band_density: f32,\n    band_blend: u32,\n    band_view: u32,\n    _band_pad0: u32,\n    _band_pad1: u32,\n    _band_pad2: u32,\n}}\n\
         struct {pixel} {{\n    // Weight of the far method (0: near only, 1: far only; after the dither 0 or 1).\n    w: f32,\n    // The band's continuous weight (the debug view's colour).\n    band: f32,\n    near: {npx},\n    far: {fpx},\n}}\n\
         fn {pfx}_near_area(p: {np}, px: {npx}, m: Material, light: AreaLight, wo: vec3f) -> vec3f {{\n{near_area}}}\n\
         fn {pfx}_far_area(p: {fp}, px: {fpx}, m: Material, light: AreaLight, wo: vec3f) -> vec3f {{\n{far_area}}}\n\
         // The far method's value, on the near method's smooth lobe.\n\
         fn {pfx}_far_lobe(v: vec3f, m: Material, wi: vec3f, wo: vec3f) -> vec3f {{\n{far_fix}}}\n\
         fn {pfx}_prepare(p: {params}, s: GlintSurface, m: Material) -> {pixel} {{\n\
         \x20   var px: {pixel};\n\
         \x20   var w = hybrid_weight(hybrid_flakes_per_pixel(p.band_density, s), p.band_start, p.band_end);\n\
         \x20   // Glints off: the near method's smooth lobe (the far one's is matched to it).\n\
         \x20   if m.glints == 0u {{ w = 0.0; }}\n\
         \x20   px.band = w;\n\
         \x20   if p.band_blend == 1u {{ w = hybrid_dither(w, s); }}\n\
         \x20   px.w = w;\n\
         \x20   // Outside the band only one of these runs.\n\
         \x20   if w < 1.0 {{ px.near = {n}_prepare(p.near, s, m); }}\n\
         \x20   if w > 0.0 {{ px.far = {f}_prepare(p.far, s, m); }}\n\
         \x20   return px;\n\
         }}\n\
         fn {pfx}_eval(p: {params}, px: {pixel}, m: Material, wi: vec3f, wo: vec3f) -> vec3f {{\n\
         \x20   var v = vec3f(0.0);\n\
         \x20   if px.w < 1.0 {{ v += (1.0 - px.w) * {n}_eval(p.near, px.near, m, wi, wo); }}\n\
         \x20   if px.w > 0.0 {{ v += px.w * {pfx}_far_lobe({f}_eval(p.far, px.far, m, wi, wo), m, wi, wo); }}\n\
         \x20   return hybrid_show(p.band_view, px.band, v, wi.z);\n\
         }}\n\
         fn {pfx}_eval_area(p: {params}, px: {pixel}, m: Material, light: AreaLight, wo: vec3f) -> vec3f {{\n\
         \x20   var v = vec3f(0.0);\n\
         \x20   if px.w < 1.0 {{ v += (1.0 - px.w) * {pfx}_near_area(p.near, px.near, m, light, wo); }}\n\
         \x20   if px.w > 0.0 {{ v += px.w * {pfx}_far_area(p.far, px.far, m, light, wo); }}\n\
         \x20   return hybrid_show(p.band_view, px.band, v, area_form_factor(light));\n\
         }}\n",
        np = near.params_struct,
        fp = far.params_struct,
        npx = near.pixel_struct,
        fpx = far.pixel_struct,
    )
}

/// The hybrid's table: the near method's rows as they are, the far method's prefixed `far_`
/// and moved after the near struct, the band's after both.
fn table(near: &MethodInfo, far: &MethodInfo) -> Result<Vec<ParamDesc>, String> {
    let mut t: Vec<ParamDesc> = near.table.to_vec();
    for d in far.table {
        let name = format!("{FAR_PREFIX}{}", d.name);
        let meaning = leak(format!("(far method `{}`) {}", far.id, d.meaning));
        t.push(ParamDesc { name: leak(name), meaning, offset: d.offset + near.params_size, ..*d });
    }
    for d in BAND_TABLE {
        t.push(ParamDesc { offset: d.offset + near.params_size + far.params_size, ..d });
    }
    for (i, d) in t.iter().enumerate() {
        if t[..i].iter().any(|e| e.name == d.name) {
            return Err(format!("hybrid `{}+{}`: parameter name `{}` would appear twice (a near parameter collides with a far_ or band_ one)", near.id, far.id, d.name));
        }
    }
    Ok(t)
}

fn build(near: &'static MethodInfo, far: &'static MethodInfo, id: String) -> Result<MethodInfo, String> {
    let pfx = wgsl_prefix(&id);
    let params = leak(format!("{pfx}_Params"));
    let pixel = leak(format!("{pfx}_Pixel"));
    let wgsl = leak(format!("{}\n// ---- far method `{}` ----\n{}\n{}", near.wgsl, far.id, far_wgsl(near, far), glue(near, far, &pfx, params, pixel)));
    let mut table = table(near, far)?;
    let resources: &'static [ResourceDesc] = Box::leak(near.resources.iter().chain(far.resources).copied().collect::<Vec<_>>().into_boxed_slice());
    let params_size = near.params_size + far.params_size + BAND_BYTES;
    // Defaults: the near method's, the far method's matched to them, the band's density from
    // the near method's defaults.
    let nd = near.defaults();
    let mut fd = far.defaults();
    match_far(near, &nd, far, &mut fd, None);
    let density = near_density(near, &nd).unwrap_or(BAND_TABLE[2].default).clamp(DENSITY_RANGE.0, DENSITY_RANGE.1);
    for (row, v) in table.iter_mut().zip(nd.values.iter().chain(&fd.values)) {
        row.default = *v;
    }
    let k = table.len() - BAND_TABLE.len() + 2;
    table[k].default = density;
    let table: &'static [ParamDesc] = Box::leak(table.into_boxed_slice());
    let id: &'static str = leak(id);
    let mut info = MethodInfo {
        id,
        title: leak(format!("Hybrid: {} near, {} far", near.id, far.id)),
        citation: leak(format!("near: {}; far: {}", near.citation, far.citation)),
        wgsl,
        params_struct: params,
        pixel_struct: pixel,
        table,
        params_size,
        presets: &[],
        resources,
        contract: contract(near, far),
        uses_uv: near.uses_uv || far.uses_uv,
    };
    // A preset per near preset (the far method matched to it).
    let mut presets = Vec::new();
    for p in near.presets {
        let nv = near.preset(p.name).map_err(|e| format!("hybrid `{id}`: {e}"))?;
        let v = values(&info, near, &nv, far, None, None)?;
        let toml = leak(info.preset_to_toml(&v));
        presets.push(PresetDef { name: p.name, about: leak(format!("{}'s preset `{}` ({}), the far method `{}` matched to it", near.id, p.name, p.about, far.id)), toml });
    }
    // `early`: the far method from a quarter of a microfacet per pixel (EARLY_BAND), for scenes
    // whose glints are resolved everywhere (scenario 3 at 4K has about 1 to 50 microfacets per
    // pixel on its ground at the near methods' default densities): a speed setting, which
    // changes the look where the near method's glints are still single pixels.
    let mut v = values(&info, near, &nd, far, None, None)?;
    set_band(&mut v, EARLY_BAND.0, EARLY_BAND.1)?;
    presets.push(PresetDef {
        name: "early",
        about: leak(format!("the far method `{}` from {} to {} microfacets per pixel (speed over look where glints are resolved), the near method's defaults", far.id, EARLY_BAND.0, EARLY_BAND.1)),
        toml: leak(info.preset_to_toml(&v)),
    });
    info.presets = Box::leak(presets.into_boxed_slice());
    Ok(info)
}

fn contract(near: &MethodInfo, far: &MethodInfo) -> Contract {
    let c = near.contract;
    let both_physical = matches!(c.kind, MethodKind::PhysicallyBased(_)) && matches!(far.contract.kind, MethodKind::PhysicallyBased(_));
    let kind = match c.kind {
        MethodKind::PhysicallyBased(cv) if both_physical => MethodKind::PhysicallyBased(Convergence { why: leak(format!("{}; the far method {} converges too", cv.why, far.id)), ..cv }),
        _ => MethodKind::Sparkle { over: leak(format!("{} near and {} far (a hybrid; its far part adds what {} adds)", near.id, far.id, far.id)) },
    };
    Contract {
        kind,
        smooth: c.smooth,
        lights: Lights {
            area: LightSupport::AreaEntryPoint(leak(format!("each method's own area shading ({} near, {} far) mixed by the band's weight", near.id, far.id))),
            ..Lights::DELTA
        },
        sparkles_in_highlight: c.sparkles_in_highlight,
        no_sparkles_outside_lobe: c.no_sparkles_outside_lobe && far.contract.no_sparkles_outside_lobe,
        randomization: c.randomization,
        flake_lobe: c.flake_lobe,
        reference_note: leak(format!("a hybrid: the reference is matched to the near method {} ({})", near.id, c.reference_note)),
        energy_goal: false,
        speed: SpeedGoals { scenario1: None, scenario3: None },
        thesis_column: None,
        bench_variants: &[],
        viewer_default: false,
    }
}

/// The near method's mean microfacet density per unit UV area from its parameters: a `log_…density…`
/// parameter (natural log) or a linear `density` (1/UV²), times the mean over the median of its
/// randomization (its contract: a log-normal's exp(s²/2) or the method's own mean; level
/// randomization ×4 per level: exp((s ln 4)²/2 + (ln 4)²/24), the rounding to whole levels
/// included). None where the method has no density parameter (shopf, wang2016, kica2024, none).
pub fn near_density(near: &MethodInfo, v: &ParamValues) -> Option<f64> {
    let mu = log_density(near, v)?;
    let s = |p: &str| v.get(p).unwrap_or(0.0);
    let ln4 = 4f64.ln();
    let mean = match near.contract.randomization {
        Randomization::None => mu.exp(),
        Randomization::LogNormal { param, mean: Some(f) } => f(mu, s(param)),
        Randomization::LogNormal { param, mean: None } => (mu + 0.5 * s(param) * s(param)).exp(),
        Randomization::Log4Levels { param, .. } => (mu + 0.5 * (s(param) * ln4).powi(2) + ln4 * ln4 / 24.0).exp(),
    };
    mean.is_finite().then_some(mean)
}

/// ln of the median density of a method's parameters (per unit UV area), if it has one.
fn log_density(m: &MethodInfo, v: &ParamValues) -> Option<f64> {
    if let Some(d) = m.table.iter().find(|d| d.name.starts_with("log_") && d.name.contains("density") && matches!(d.kind, ParamKind::Float)) {
        return v.get(d.name);
    }
    m.table.iter().find(|d| d.name == "density" && d.unit == "1/UV²").and_then(|d| v.get(d.name)).map(f64::ln)
}

/// Sets the far method's parameters from the near method's (issue 24, "matching"), by name and
/// unit, generically; returns one line per parameter set:
/// - density: a `log_…density…` (ln 1/UV²) or `density` (1/UV²) parameter takes the near
///   method's median density;
/// - density randomization: `density_randomization` takes the near's, converted between units
///   (`levels` of ×4 = ln 4 natural-log units);
/// - roughness: `alpha_x`/`alpha_y` and `roughness_x`/`roughness_y` (unit alpha) take the near
///   method's same-role parameter, else the material's alpha where given;
/// - the rest keeps the far preset's values (sparkle brightness and sizes of the sparkle effects
///   have no counterpart in the near methods' parameters: README.md says what is not matched).
pub fn match_far(near: &MethodInfo, nv: &ParamValues, far: &MethodInfo, fv: &mut ParamValues, material_alpha: Option<[f32; 2]>) -> Vec<String> {
    let mut notes = Vec::new();
    let mut set = |fv: &mut ParamValues, d: &ParamDesc, v: f64, why: String| {
        let v = v.clamp(d.min, d.max);
        if fv.set(d.name, v).is_ok() {
            notes.push(format!("far {} = {v} ({why})", d.name));
        }
    };
    if let Some(mu) = log_density(near, nv) {
        for d in far.table.iter().filter(|d| matches!(d.kind, ParamKind::Float)) {
            if d.name.starts_with("log_") && d.name.contains("density") {
                set(fv, d, mu, format!("the near method's log density {mu}"));
            } else if d.name == "density" && d.unit == "1/UV²" {
                set(fv, d, mu.exp(), format!("the near method's density e^{mu}"));
            }
        }
    }
    let ln4 = 4f64.ln();
    if let (Some(nd), Some(fd)) = (near.table.iter().find(|d| d.name == "density_randomization"), far.table.iter().find(|d| d.name == "density_randomization"))
        && let Some(s) = nv.get(nd.name)
    {
        let s_ln = if nd.unit == "levels" { s * ln4 } else { s };
        let out = if fd.unit == "levels" { s_ln / ln4 } else { s_ln };
        set(fv, fd, out, format!("the near method's randomization {s} {}", nd.unit));
    }
    for (axis, names) in [(0usize, ["alpha_x", "roughness_x"]), (1, ["alpha_y", "roughness_y"])] {
        let near_v = names.iter().find_map(|n| near.table.iter().find(|d| d.name == *n && d.unit == "alpha").and_then(|d| nv.get(d.name)));
        let v = near_v.map(|v| (v, "the near method's")).or(material_alpha.map(|a| (f64::from(a[axis]), "the material's")));
        if let Some((v, from)) = v {
            for d in far.table.iter().filter(|d| names.contains(&d.name) && d.unit == "alpha") {
                set(fv, d, v, format!("{from} alpha"));
            }
        }
    }
    notes
}

/// A hybrid's values from the near method's values `nv`: the far method's preset `far_preset`
/// (default: its defaults) matched to `nv` (and to the material's alpha where given), the
/// band's defaults with its density from `nv`.
pub fn values(h: &MethodInfo, near: &MethodInfo, nv: &ParamValues, far: &MethodInfo, far_preset: Option<&str>, material_alpha: Option<[f32; 2]>) -> Result<ParamValues, String> {
    let mut fv = match far_preset {
        Some(p) => far.preset(p).map_err(|e| format!("far_preset: {e}"))?,
        None => far.defaults(),
    };
    match_far(near, nv, far, &mut fv, material_alpha);
    let mut v = h.defaults();
    v.values[..nv.values.len()].copy_from_slice(&nv.values);
    v.values[nv.values.len()..nv.values.len() + fv.values.len()].copy_from_slice(&fv.values);
    if let Some(rho) = near_density(near, nv) {
        v.set("band_density", rho.clamp(DENSITY_RANGE.0, DENSITY_RANGE.1)).map_err(|e| e.to_string())?;
    }
    Ok(v)
}

/// The near method's values of a hybrid's values (table order of the near method).
pub fn near_values(h: &MethodInfo, v: &ParamValues) -> Option<ParamValues> {
    let (near, _) = parts(h)?;
    let mut nv = near.defaults();
    nv.values.copy_from_slice(&v.values[..near.table.len()]);
    Some(nv)
}

/// The far method's values of a hybrid's values (table order of the far method).
pub fn far_values(h: &MethodInfo, v: &ParamValues) -> Option<ParamValues> {
    let (near, far) = parts(h)?;
    let mut fv = far.defaults();
    fv.values.copy_from_slice(&v.values[near.table.len()..near.table.len() + far.table.len()]);
    Some(fv)
}

/// Re-derives a hybrid's far parameters and band density from its current near parameters
/// (the viewer's "match far to near"); the band's ends, blend and view are kept.
pub fn rematch(h: &MethodInfo, v: &mut ParamValues, material_alpha: Option<[f32; 2]>) -> Result<(), String> {
    let (near, far) = parts(h).ok_or_else(|| format!("`{}` is not a hybrid", h.id))?;
    let nv = near_values(h, v).expect("a hybrid");
    let keep: Vec<(&str, f64)> = ["band_start", "band_end", "band_blend", "band_view"].iter().map(|n| (*n, v.get(n).unwrap_or(0.0))).collect();
    *v = values(h, near, &nv, far, None, material_alpha)?;
    for (n, x) in keep {
        v.set(n, x).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Sets a hybrid's far roughness parameters that follow the material (`alpha_x`/`alpha_y`,
/// `roughness_x`/`roughness_y` of unit alpha, where the near method has no such parameter of
/// its own) to the material's alpha; every other value is kept (a preset's far values stay).
pub fn match_material_alpha(h: &MethodInfo, v: &mut ParamValues, alpha: [f32; 2]) {
    let Some((near, far)) = parts(h) else { return };
    for (axis, names) in [(0usize, ["alpha_x", "roughness_x"]), (1, ["alpha_y", "roughness_y"])] {
        if near.table.iter().any(|d| names.contains(&d.name) && d.unit == "alpha") {
            continue;
        }
        for d in far.table.iter().filter(|d| names.contains(&d.name) && d.unit == "alpha") {
            let _ = v.set(&format!("{FAR_PREFIX}{}", d.name), f64::from(alpha[axis]).clamp(d.min, d.max));
        }
    }
}

/// Checks a band: both ends in range and start < end. The message names the field.
pub fn check_band(start: f64, end: f64) -> Result<(), String> {
    for (name, v) in [("start", start), ("end", end)] {
        if !v.is_finite() || v < BAND_RANGE.0 || v > BAND_RANGE.1 {
            return Err(format!("band {name} = {v} must be a number of microfacets per pixel in [{}, {}]", BAND_RANGE.0, BAND_RANGE.1));
        }
    }
    if start >= end {
        return Err(format!("band = [{start}, {end}]: the start must be below the end (microfacets per pixel where the far method starts and where it alone runs)"));
    }
    Ok(())
}

/// Sets the band of a hybrid's values (checked: [`check_band`]).
pub fn set_band(v: &mut ParamValues, start: f64, end: f64) -> Result<(), String> {
    check_band(start, end)?;
    v.set("band_start", start).map_err(|e| e.to_string())?;
    v.set("band_end", end).map_err(|e| e.to_string())
}

/// The bench's default `<near>+<far>` variants of scenario 3 (issue 24: a physically based near
/// method, a cheap procedural far one).
/// With `@early` (the `early` preset: the far method from 0.25 microfacets per pixel), which is
/// where scenario 3 at 4K changes method at all (its ground holds about 1 to 50 microfacets per
/// pixel at the default densities: glints resolved everywhere, the default band never reached).
pub const BENCH_PAIRS: [&str; 4] = ["deliot2023+kica2024", "deliot2023+kica2024@early", "chermain2020+shopf", "chermain2020+shopf@early"];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::registry::methods;

    #[test]
    fn table_layout_names_and_defaults() {
        let h = by_id("chermain2020+shopf").unwrap();
        let (near, far) = parts(h).unwrap();
        assert_eq!(h.params_size, near.params_size + far.params_size + BAND_BYTES);
        assert_eq!(h.params_size % 16, 0);
        assert_eq!(h.table.len(), near.table.len() + far.table.len() + BAND_TABLE.len());
        let g = h.table.iter().find(|d| d.name == "far_glitter_strength").unwrap();
        assert_eq!(g.offset, near.params_size + far.table.iter().find(|d| d.name == "glitter_strength").unwrap().offset);
        assert_eq!(h.table.iter().find(|d| d.name == "band_end").unwrap().offset, near.params_size + far.params_size + 4);
        // The band's density default is chermain2020's mean density (e^20 x its level factor).
        let rho = h.defaults().get("band_density").unwrap();
        assert!(rho > 20f64.exp() && rho < 20f64.exp() * 1e3, "{rho}");
        // Same pair, same info.
        assert!(std::ptr::eq(h, by_id("chermain2020+shopf").unwrap()));
        assert_eq!(index(h), index(by_id("chermain2020+shopf").unwrap()));
        assert!(crate::registry::method("chermain2020+shopf").is_ok());
    }

    #[test]
    fn bad_pairs_are_refused_by_name() {
        assert!(by_id("deliot2023+deliot2023").unwrap_err().contains("same method"));
        let e = by_id("deliot2023+nope").unwrap_err();
        assert!(e.contains("far method") && e.contains("unknown method `nope`"), "{e}");
        let e = by_id("nope+shopf").unwrap_err();
        assert!(e.contains("near method") && e.contains("`nope`"), "{e}");
        assert!(by_id("a+b+c").is_err());
        assert!(check_band(10.0, 5.0).unwrap_err().contains("start must be below the end"));
        assert!(check_band(f64::NAN, 5.0).unwrap_err().contains("band start"));
        assert!(check_band(1.0, 1e20).unwrap_err().contains("band end"));
        check_band(1.0, 2.0).unwrap();
    }

    #[test]
    fn far_is_matched_to_near() {
        // deliot2023 -> chermain2020: log density and randomization (ln -> levels of x4).
        let (near, far) = (crate::registry::method("deliot2023").unwrap(), crate::registry::method("chermain2020").unwrap());
        let mut nv = near.defaults();
        nv.set("log_microfacet_density", 18.5).unwrap();
        nv.set("density_randomization", 1.3862943611198906).unwrap();
        let mut fv = far.defaults();
        let notes = match_far(near, &nv, far, &mut fv, Some([0.3, 0.4]));
        assert_eq!(fv.get("log_density"), Some(18.5), "{notes:?}");
        assert!((fv.get("density_randomization").unwrap() - 1.0).abs() < 1e-9, "{notes:?}");
        // kica2024's own roughness takes the material's alpha.
        let k = crate::registry::method("kica2024").unwrap();
        let mut kv = k.defaults();
        match_far(near, &nv, k, &mut kv, Some([0.3, 0.4]));
        assert_eq!((kv.get("roughness_x"), kv.get("roughness_y")), (Some(0.30000001192092896), Some(0.4000000059604645)));
        // zirr2016's linear density.
        let z = crate::registry::method("zirr2016").unwrap();
        let mut zv = z.defaults();
        match_far(near, &nv, z, &mut zv, None);
        assert!((zv.get("density").unwrap() / 18.5f64.exp() - 1.0).abs() < 1e-9);
        // A near method without a density (shopf) sets no density of the far one.
        let s = crate::registry::method("shopf").unwrap();
        let mut dv = near.defaults();
        assert!(match_far(s, &s.defaults(), near, &mut dv, None).is_empty());
        assert_eq!(dv.values, near.defaults().values);
    }

    #[test]
    fn far_wgsl_drops_shared_files_and_moves_bindings() {
        let m = |id| crate::registry::method(id).unwrap();
        // kica2024 after wang2016: wang2016's text (perlin + wang2016) is not repeated.
        let w = far_wgsl(m("wang2016"), m("kica2024"));
        assert!(!w.contains("fn wang2016_prepare(") && w.contains("fn kica2024_prepare("));
        // shopf after kica2024: perlin.wgsl once.
        let k = m("kica2024").wgsl;
        let first_fn = &k[k.find("fn ").unwrap()..][..30];
        assert!(!far_wgsl(m("kica2024"), m("shopf")).contains(first_fn), "{first_fn}");
        // kica2024 after deliot2023: its noise texture at binding 3.
        let w = far_wgsl(m("deliot2023"), m("kica2024"));
        assert!(w.contains("@group(1) @binding(3) var kica2024_noise") && !w.contains("@binding(2)"), "binding not moved");
    }

    #[test]
    fn every_pair_composes_into_a_valid_module() {
        // Every near+far pair of the registry: parses and validates with naga (the renderer's,
        // quality's and the export's composition, shaders::method_module), with the structs'
        // layout the table's offsets.
        let mut made = 0;
        for near in methods() {
            for far in methods().iter().filter(|f| f.id != near.id) {
                // Built outside the registry of made hybrids (it holds at most HYBRID_MAX).
                let info = build(near, far, format!("{}+{}", near.id, far.id)).unwrap();
                let src = crate::shaders::method_module(&info, crate::shaders::LTC_BINDING_KERNEL);
                let module = naga::front::wgsl::parse_str(&src).unwrap_or_else(|e| panic!("{}: {}", info.id, e.emit_to_string(&src)));
                naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
                    .validate(&module)
                    .unwrap_or_else(|e| panic!("{}: {e:?}", info.id));
                let (_, ty) = module.types.iter().find(|(_, t)| t.name.as_deref() == Some(info.params_struct)).unwrap();
                let naga::TypeInner::Struct { members, span } = &ty.inner else { panic!("{}: params is not a struct", info.id) };
                assert_eq!(*span as usize, info.params_size, "{}: WGSL size", info.id);
                let band = members.iter().find(|mb| mb.name.as_deref() == Some("band_start")).unwrap();
                assert_eq!(band.offset as usize, info.table.iter().find(|d| d.name == "band_start").unwrap().offset, "{}", info.id);
                let farm = members.iter().find(|mb| mb.name.as_deref() == Some("far")).unwrap();
                assert_eq!(farm.offset as usize, near.params_size, "{}", info.id);
                made += 1;
            }
        }
        assert_eq!(made, methods().len() * (methods().len() - 1));
    }

    #[test]
    fn presets_follow_the_near_method() {
        let h = by_id("deliot2023+kica2024").unwrap();
        let (near, _) = parts(h).unwrap();
        assert_eq!(h.presets.len(), near.presets.len() + 1);
        h.check_presets().unwrap();
        let e = h.preset("early").unwrap();
        assert_eq!((e.get("band_start"), e.get("band_end")), (Some(EARLY_BAND.0), Some(EARLY_BAND.1)));
        for p in near.presets {
            let hv = h.preset(p.name).unwrap();
            let nv = near.preset(p.name).unwrap();
            assert_eq!(&hv.values[..nv.values.len()], &nv.values[..], "preset {}", p.name);
        }
    }
}
