//! # glints-web — the comparison page in a browser (WebGPU)
//!
//! Built for `wasm32-unknown-unknown` by `scripts/web.sh` (wasm-bindgen), with wgpu's WebGPU
//! backend. The shading is glints-render's and glints-methods' (the same composed WGSL as the
//! native renderer); the scene state is glints-view's `Comparison` (its window-free part, the
//! crate built without its `window` feature). The page's controls are HTML, written by
//! `web/index.html` from [`App::methods_json`] (the methods' parameter tables, presets and
//! contracts), so there is no second copy of the viewer's egui panel to keep in step.
//!
//! Natively the crate is empty but for its test, `tests/browser.rs`, which serves the built
//! page to headless Chromium and judges what the page posts back.

#[cfg(target_arch = "wasm32")]
mod web;

#[cfg(target_arch = "wasm32")]
pub use web::*;

/// What a broken copy of a method breaks (`?break=<id>:<mode>` on the page; the browser test's
/// demonstration that it fails when a method's shader is broken).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BreakMode {
    /// The WGSL does not parse (a stray token appended).
    Compile,
    /// The method's `<id>_eval` returns 0: no specular term, so no highlight and no glints.
    Dark,
}

impl BreakMode {
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "compile" => Ok(Self::Compile),
            "dark" => Ok(Self::Dark),
            _ => Err(format!("break mode `{s}` is unknown; use compile or dark (e.g. ?break=deliot2023:dark)")),
        }
    }
}

/// The WGSL of a broken copy of a method whose eval is `fn <id>_eval(...) -> vec3f { .. }`:
/// `Dark` renames the real eval and appends one with the same parameters that returns 0;
/// `Compile` appends a token that is no WGSL. `Err` if the eval is not found (the contract's
/// naming changed: the demonstration must not silently test the unbroken method).
pub fn broken_wgsl(id: &str, wgsl: &str, mode: BreakMode) -> Result<String, String> {
    match mode {
        BreakMode::Compile => Ok(format!("{wgsl}\nthis is not wgsl;\n")),
        BreakMode::Dark => {
            let head = format!("fn {id}_eval(");
            let at = wgsl.find(&head).ok_or_else(|| format!("{id}: `{head}` not found in its WGSL"))?;
            let open = wgsl[at..].find('{').ok_or_else(|| format!("{id}: its eval has no body"))? + at;
            let signature = &wgsl[at..open];
            let renamed = wgsl.replacen(&head, &format!("fn {id}_eval_unbroken("), 1);
            Ok(format!("{renamed}\n// Broken on purpose (glints-web ?break): no specular term.\n{signature}{{\n    return vec3f(0.0);\n}}\n"))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dark_copy_of_every_method_still_parses_and_returns_zero() {
        // Would catch a broken copy that does not compile (the `dark` demonstration would then
        // test the compile failure instead) or that keeps the real eval.
        for m in glints_methods::methods() {
            let src = broken_wgsl(m.id, m.wgsl, BreakMode::Dark).unwrap();
            assert!(src.contains(&format!("fn {}_eval_unbroken(", m.id)) && src.matches(&format!("fn {}_eval(", m.id)).count() == 1, "{}", m.id);
            assert!(src.trim_end().ends_with("return vec3f(0.0);\n}"), "{}", m.id);
            // The renderer's composed forward module of the copy parses and validates.
            let copy = glints_methods::MethodInfo { wgsl: Box::leak(src.into_boxed_str()), ..*m };
            let module = glints_render::renderer::forward_source(&copy);
            let parsed = naga::front::wgsl::parse_str(&module).unwrap_or_else(|e| panic!("{}: {}", m.id, e.emit_to_string(&module)));
            naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all()).validate(&parsed).unwrap_or_else(|e| panic!("{}: {e:?}", m.id));
            let compile = broken_wgsl(m.id, m.wgsl, BreakMode::Compile).unwrap();
            let module = glints_render::renderer::forward_source(&glints_methods::MethodInfo { wgsl: Box::leak(compile.into_boxed_str()), ..*m });
            assert!(naga::front::wgsl::parse_str(&module).is_err(), "{}: the compile-broken copy parses", m.id);
        }
        assert!(broken_wgsl("x", "fn y() {}", BreakMode::Dark).unwrap_err().contains("not found"));
        assert_eq!(BreakMode::parse("dark"), Ok(BreakMode::Dark));
        assert!(BreakMode::parse("black").unwrap_err().contains("compile or dark"));
    }
}
