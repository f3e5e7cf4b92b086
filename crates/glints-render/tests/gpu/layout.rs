//! Rust structs vs. their WGSL twins: naga's layout of every member against offset_of!,
//! for the renderer's uniforms; every method's parameter struct is checked by the contract
//! suite with `check_struct`. (No GPU needed, but it lives with the shader tests.)

use glints_methods::{MaterialGpu, methods};
use glints_render::gpu_types::{FrameGpu, LightGpu, ObjectGpu, TileInfoGpu};
use std::mem::{offset_of, size_of};

/// (member name -> offset) and span of a named WGSL struct, by naga's layouter.
fn wgsl_struct(module: &naga::Module, name: &str) -> Result<(Vec<(String, u32)>, u32), String> {
    for (_, ty) in module.types.iter() {
        if ty.name.as_deref() == Some(name)
            && let naga::TypeInner::Struct { members, span } = &ty.inner
        {
            return Ok((members.iter().map(|m| (m.name.clone().unwrap_or_default(), m.offset)).collect(), *span));
        }
    }
    Err(format!("struct {name} not found in the WGSL module"))
}

/// A WGSL struct's size and member offsets against the Rust ones (members starting with `_`
/// are padding); the error names the struct and the member.
pub fn check_struct(module: &naga::Module, name: &str, size: usize, rust: &[(&str, usize)]) -> Result<(), String> {
    let (members, span) = wgsl_struct(module, name)?;
    if span as usize != size {
        return Err(format!("{name}: WGSL size {span}, Rust size {size}"));
    }
    for (m, off) in &members {
        if m.starts_with('_') {
            continue; // padding
        }
        let r = rust.iter().find(|(n, _)| n == m).ok_or_else(|| format!("{name}.{m} has no Rust field"))?;
        if *off as usize != r.1 {
            return Err(format!("{name}.{m}: WGSL offset {off}, Rust offset {}", r.1));
        }
    }
    let named = members.iter().filter(|(m, _)| !m.starts_with('_')).count();
    if named != rust.len() {
        return Err(format!("{name}: WGSL has {named} fields, Rust {}", rust.len()));
    }
    Ok(())
}

fn check(module: &naga::Module, name: &str, size: usize, rust: &[(&str, usize)]) {
    if let Err(e) = check_struct(module, name, size, rust) {
        panic!("{e}");
    }
}

macro_rules! offsets {
    ($t:ty: $($f:ident),*) => { &[$((stringify!($f), offset_of!($t, $f))),*] };
}

#[test]
fn uniform_structs_match_wgsl() {
    let src = glints_render::renderer::forward_source(&methods()[0]);
    let module = naga::front::wgsl::parse_str(&src).expect("forward module parses");
    check(&module, "Material", size_of::<MaterialGpu>(), offsets!(MaterialGpu: base_color, metallic, alpha, ndf, diffuse, f0_dielectric, seed, glints));
    check(&module, "Frame", size_of::<FrameGpu>(), offsets!(FrameGpu: view_proj, inv_view_proj, eye, light_count, viewport, exposure, tonemap, background, cull_tiles_x));
    check(&module, "Light", size_of::<LightGpu>(), offsets!(LightGpu: position, kind, radiance, range, direction, cos_outer, cos_inner));
    check(&module, "Object", size_of::<ObjectGpu>(), offsets!(ObjectGpu: model, normal_mat, material));
    let d = naga::front::wgsl::parse_str(&glints_render::renderer::deferred_source(&methods()[0])).expect("deferred module parses");
    check(&d, "TileInfo", size_of::<TileInfoGpu>(), offsets!(TileInfoGpu: n_tiles, tiles_x, width, height, method));
    let g = naga::front::wgsl::parse_str(&glints_render::renderer::gbuffer_source()).expect("gbuffer module parses");
    let (_, span) = wgsl_struct(&g, "GPixel").unwrap();
    assert_eq!(u64::from(span), glints_render::gpu_types::GBUFFER_BYTES_PER_PIXEL);
}

// Every method's parameter struct against its table: the contract suite (contract.rs,
// `contract_wgsl_layout_and_presets`).
