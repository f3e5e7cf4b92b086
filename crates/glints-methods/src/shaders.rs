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

/// The common files (`shaders/common/<name>.wgsl`), in dependency order.
pub const COMMON_FILES: [(&str, &str); 5] = [("frame", FRAME_WGSL), ("microfacet", MICROFACET_WGSL), ("hash", HASH_WGSL), ("footprint", FOOTPRINT_WGSL), ("area", AREA_WGSL)];

/// The common files, in dependency order.
pub fn common() -> String {
    COMMON_FILES.map(|(_, src)| src).join("\n")
}

/// `MethodParams`, `MethodPixel`, `method_prepare` and `method_eval` for one method.
pub fn adapter(m: &MethodInfo) -> String {
    let id = m.id;
    format!(
        "// ---- adapter for `{id}` (generated) ----\n\
         alias MethodParams = {p};\n\
         alias MethodPixel = {px};\n\
         fn method_prepare(p: MethodParams, s: GlintSurface, m: Material) -> MethodPixel {{ return {id}_prepare(p, s, m); }}\n\
         fn method_eval(p: MethodParams, px: MethodPixel, m: Material, wi: vec3f, wo: vec3f) -> vec3f {{ return {id}_eval(p, px, m, wi, wo); }}\n",
        p = m.params_struct,
        px = m.pixel_struct,
    )
}

/// Common files + method + adapter + `entry` (a pass's entry points, or a probe kernel).
pub fn compose(m: &MethodInfo, entry: &str) -> String {
    format!(
        "{}\n// ---- method `{}` ----\n{}\n{}\n// ---- entry ----\n{}",
        common(),
        m.id,
        m.wgsl,
        adapter(m),
        entry
    )
}
