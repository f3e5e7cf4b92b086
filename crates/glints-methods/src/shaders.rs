//! WGSL sources and module composition.
//!
//! Each method is compiled into its own module: the common files, the method's file, a short
//! adapter that names the method's functions generically, and the pass's entry points. This is
//! the "pipeline specialization" of the design: no runtime branch on the method anywhere.

use crate::registry::MethodInfo;

pub const FRAME_WGSL: &str = include_str!("../shaders/common/frame.wgsl");
pub const MICROFACET_WGSL: &str = include_str!("../shaders/common/microfacet.wgsl");
pub const HASH_WGSL: &str = include_str!("../shaders/common/hash.wgsl");
pub const FOOTPRINT_WGSL: &str = include_str!("../shaders/common/footprint.wgsl");
pub const AREA_WGSL: &str = include_str!("../shaders/common/area.wgsl");
pub const ENV_REGIONS_WGSL: &str = include_str!("../shaders/common/env_regions.wgsl");

/// The common files (`shaders/common/<name>.wgsl`), in dependency order.
pub const COMMON_FILES: [(&str, &str); 6] = [("frame", FRAME_WGSL), ("microfacet", MICROFACET_WGSL), ("hash", HASH_WGSL), ("footprint", FOOTPRINT_WGSL), ("area", AREA_WGSL), ("env_regions", ENV_REGIONS_WGSL)];

/// The LTC integration of the smooth lobe over area lights (`common/ltc.wgsl`). Not one of
/// [`COMMON_FILES`] (passes without a method do not need it): [`method_module`] composes it
/// before the method, with the composer's [`ltc_texture_wgsl`].
pub const LTC_WGSL: &str = include_str!("../shaders/common/ltc.wgsl");

/// Where the renderer's shading passes (forward, deferred lighting) bind the LTC table:
/// (group, binding). [`compose`] uses it.
pub const LTC_BINDING_RENDER: (u32, u32) = (0, 3);
/// Where probe kernels, `glints quality`'s kernels and the export's example kernel bind it
/// (their group 0 holds bindings 0 to 3).
pub const LTC_BINDING_KERNEL: (u32, u32) = (0, 4);

/// The composer's half of `common/ltc.wgsl`: the table (`glints_methods::ltc::table()`, a
/// 2D-array Rgba32Float texture) at (group, binding) and `ltc_fetch`, which reads it.
pub fn ltc_texture_wgsl((group, binding): (u32, u32)) -> String {
    format!(
        "// ---- the LTC table (bound by the composer: group {group}, binding {binding}) ----\n\
         @group({group}) @binding({binding}) var ltc_table: texture_2d_array<f32>;\n\
         fn ltc_fetch(layer: u32, ix: u32, iy: u32) -> vec4f {{ return textureLoad(ltc_table, vec2u(ix, iy), layer, 0); }}\n"
    )
}

/// Whether a method's own WGSL uses the LTC file (its `<id>_eval_area` integrates the smooth
/// lobe): the export then composes `ltc.wgsl` and the table's binding with it.
pub fn uses_ltc(m: &MethodInfo) -> bool {
    ["area_smooth_specular", "ltc_lookup", "ltc_light_mass", "ltc_density"].iter().any(|f| m.wgsl.contains(f))
}

/// Common files + LTC (table at `ltc`) + the method's WGSL + its adapter: everything a kernel
/// that runs the method needs before its own bindings and entry point.
pub fn method_module(m: &MethodInfo, ltc: (u32, u32)) -> String {
    format!("{}\n{LTC_WGSL}\n{}\n// ---- method `{}` ----\n{}\n{}", common(), ltc_texture_wgsl(ltc), m.id, m.wgsl, adapter(m))
}

/// The common files, in dependency order.
pub fn common() -> String {
    COMMON_FILES.map(|(_, src)| src).join("\n")
}

/// `MethodParams`, `MethodPixel`, `method_prepare`, `method_eval`, `method_eval_area` and
/// `method_eval_env` for one method.
///
/// `method_eval_env(p, px, m, regions, wo)` (meaning: `common/env_regions.wgsl`) calls the method's
/// `<id>_eval_env` where its contract declares one ([`crate::LightSupport::EnvEntryPoint`]),
/// else returns 1 (the environment's smooth split sum, unchanged).
///
/// `method_eval_area(p, px, m, light, wo)` (meaning: `common/area.wgsl`) calls the method's
/// `<id>_eval_area` where its contract declares one ([`crate::LightSupport::AreaEntryPoint`]),
/// else the generic fallback ([`crate::LightSupport::RepresentativePoint`]):
/// - glints off (`m.glints == 0`): the smooth lobe of the contract (Cook-Torrance with the
///   material's or Beckmann's NDF) integrated over the emitter, `area_smooth_specular`;
/// - glints on: `method_eval` at the emitter's representative direction `wr` (Karis 2013's
///   most representative point for lights wider than the lobe, the centre for small ones)
///   times `w = Σ smooth / Σ lobe(wr)` (channel sums; the smooth lobe's integral over its value
///   at `wr`, an effective solid angle, capped at 2π): where the method's footprint average
///   converges to its smooth lobe at `wr`, the fallback's converges to the integrated smooth
///   lobe, and for a tiny light `w` tends to the light's solid angle, the point-light result.
///   Where the lobe is 0 at `wr` (numerically: Σ < 1e-20) `w` is the solid angle.
pub fn adapter(m: &MethodInfo) -> String {
    let id = crate::hybrid::wgsl_prefix(m.id);
    let area = area_body(m, "p", "px", "m", "method_eval");
    let env = if m.contract.lights.has_env_entry_point() { format!("return {id}_eval_env(p, px, m, regions, wo);") } else { "return 1.0;".to_string() };
    format!(
        "// ---- adapter for `{}` (generated) ----\n\
         alias MethodParams = {p};\n\
         alias MethodPixel = {px};\n\
         fn method_prepare(p: MethodParams, s: GlintSurface, m: Material) -> MethodPixel {{ return {id}_prepare(p, s, m); }}\n\
         fn method_eval(p: MethodParams, px: MethodPixel, m: Material, wi: vec3f, wo: vec3f) -> vec3f {{ return {id}_eval(p, px, m, wi, wo); }}\n\
         fn method_eval_area(p: MethodParams, px: MethodPixel, m: Material, light: AreaLight, wo: vec3f) -> vec3f {{\n{area}}}\n\
         fn method_eval_env(p: MethodParams, px: MethodPixel, m: Material, regions: EnvRegions, wo: vec3f) -> f32 {{ {env} }}\n",
        m.id,
        p = m.params_struct,
        px = m.pixel_struct,
    )
}

/// The body of a method's area-light function (meaning: [`adapter`]) over the variables `p`
/// (its params), `px` (its pixel), `mat` (the Material), `light` and `wo`: a call of the
/// method's own `<id>_eval_area`, or the representative-point fallback through `eval_fn` (the
/// method's point eval: `method_eval` in the adapter, `<id>_eval` in a hybrid's glue).
pub fn area_body(m: &MethodInfo, p: &str, px: &str, mat: &str, eval_fn: &str) -> String {
    let id = crate::hybrid::wgsl_prefix(m.id);
    let ndf = match m.contract.smooth {
        crate::SmoothLobe::MaterialNdf => format!("{mat}.ndf"),
        crate::SmoothLobe::Beckmann => "NDF_BECKMANN".to_string(),
    };
    if m.contract.lights.has_area_entry_point() {
        format!("    return {id}_eval_area({p}, {px}, {mat}, light, wo);\n")
    } else {
        format!(
            "    let integral = area_smooth_specular(light, wo, {mat}.alpha, {ndf}, material_f0({mat}));\n\
             \x20   if {mat}.glints == 0u {{ return integral; }}\n\
             \x20   let wr = area_representative_dir(light, wo, {mat}.alpha);\n\
             \x20   let lobe = microfacet_specular_cos(wr, wo, {mat}.alpha, {ndf}, material_f0({mat}));\n\
             \x20   return {eval_fn}({p}, {px}, {mat}, wr, wo) * area_point_weight(light, integral, lobe);\n"
        )
    }
}

/// [`method_module`] with the renderer's LTC binding + `entry` (a pass's entry points).
pub fn compose(m: &MethodInfo, entry: &str) -> String {
    format!("{}\n// ---- entry ----\n{}", method_module(m, LTC_BINDING_RENDER), entry)
}
