//! The prepare-only variant of a method's shading pipelines (`glints bench --breakdown`,
//! `FrameSettings::prepare_only`): the pipeline-overridable constant `PREPARE_ONLY` of
//! `shaders/shade.wgsl`. With it the method's prepare stage runs in full, glints on, once per
//! pixel, while every light is shaded by the method's glints-off prepare and eval (its smooth
//! lobe): the image is the glints-off image, the time is the glints-off time plus the prepare
//! stage. So `lighting(<id>:prepare) - lighting(<id>:off)` is what the prepare stage costs and
//! `lighting(<id>) - lighting(<id>:prepare)` what the per-light eval costs.
//!
//! A compiler drops code whose result is unused, so the glints-on prepare's result must be
//! consumed without changing the image: [`pixel_sink_wgsl`] generates `method_pixel_sink(px)`,
//! the sum of every scalar of the method's pixel struct (read from naga's IR of the module), and
//! shade() compares it with a value the sum never takes in practice. A compiler can neither
//! fold that comparison nor move the prepare into a branch (the branch condition needs it).
//! Fields the method's eval would not read are computed too: prepare-only slightly overstates
//! a prepare stage whose pixel struct carries unused fields.

use glints_methods::MethodInfo;
use naga::{ScalarKind, TypeInner as T};

/// WGSL of `fn method_pixel_sink(px: MethodPixel) -> f32` for method `m` (appended to its
/// shading modules). If the method's module does not parse, a sink returning 0 is given and the
/// shader compilation that follows reports the parse error with its line.
pub fn pixel_sink_wgsl(m: &MethodInfo) -> String {
    let fallback = "fn method_pixel_sink(px: MethodPixel) -> f32 { return 0.0; }\n".to_string();
    let Ok(module) = naga::front::wgsl::parse_str(&glints_methods::shaders::compose(m, "")) else { return fallback };
    let Some((_, ty)) = module.types.iter().find(|(_, t)| t.name.as_deref() == Some(m.pixel_struct)) else { return fallback };
    let mut body = String::new();
    terms(&module, &ty.inner, "px", 0, &mut body);
    format!("// Sum of every scalar of `{}` (renderer prepare_only.rs).\nfn method_pixel_sink(px: MethodPixel) -> f32 {{\n    var acc = 0.0;\n{body}    return acc;\n}}\n", m.pixel_struct)
}

/// One scalar of kind `k` as f32.
fn scalar(k: ScalarKind, x: &str) -> String {
    match k {
        ScalarKind::Float => x.to_string(),
        ScalarKind::Bool => format!("select(0.0, 1.0, {x})"),
        _ => format!("f32({x})"),
    }
}

/// Statements adding every scalar of the value `x` of type `t` to `acc`.
fn terms(module: &naga::Module, t: &T, x: &str, depth: usize, out: &mut String) {
    let pad = "    ".repeat(depth + 1);
    match *t {
        T::Scalar(s) => out.push_str(&format!("{pad}acc += {};\n", scalar(s.kind, x))),
        T::Vector { size, scalar: s } => {
            let n = size as u32;
            let v = match s.kind {
                ScalarKind::Float => x.to_string(),
                ScalarKind::Bool => format!("select(vec{n}f(0.0), vec{n}f(1.0), {x})"),
                _ => format!("vec{n}f({x})"),
            };
            out.push_str(&format!("{pad}acc += dot({v}, vec{n}f(1.0));\n"));
        }
        T::Matrix { columns, rows, .. } => {
            for c in 0..columns as u32 {
                out.push_str(&format!("{pad}acc += dot({x}[{c}], vec{}f(1.0));\n", rows as u32));
            }
        }
        T::Array { base, size: naga::ArraySize::Constant(n), .. } => {
            let i = format!("i{depth}");
            out.push_str(&format!("{pad}for (var {i} = 0u; {i} < {n}u; {i}++) {{\n"));
            terms(module, &module.types[base].inner, &format!("{x}[{i}]"), depth + 1, out);
            out.push_str(&format!("{pad}}}\n"));
        }
        T::Struct { ref members, .. } => {
            for mb in members {
                if let Some(name) = &mb.name {
                    terms(module, &module.types[mb.ty].inner, &format!("{x}.{name}"), depth, out);
                }
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_method_gets_a_sink_over_its_pixel_struct() {
        for m in glints_methods::methods() {
            let sink = super::pixel_sink_wgsl(m);
            assert!(sink.contains("acc +="), "{}: the sink reads nothing of {}:\n{sink}", m.id, m.pixel_struct);
            // It compiles with the method (naga parse and validation).
            let src = glints_methods::shaders::compose(m, &sink);
            let module = naga::front::wgsl::parse_str(&src).unwrap_or_else(|e| panic!("{}: {}", m.id, e.emit_to_string(&src)));
            naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
                .validate(&module)
                .unwrap_or_else(|e| panic!("{}: {}", m.id, e.emit_to_string(&src)));
        }
    }
}
