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
    check(&module, "Frame", size_of::<FrameGpu>(), offsets!(FrameGpu: view_proj, inv_view_proj, eye, light_count, viewport, exposure, tonemap, background, cull_tiles_x, env));
    check(&module, "Light", size_of::<LightGpu>(), offsets!(LightGpu: position, kind, radiance, range, direction, cos_outer, axis_x, cos_inner, axis_y, radius));
    check(&module, "Object", size_of::<ObjectGpu>(), offsets!(ObjectGpu: model, normal_mat, material, draw, index_word, base_vertex));
    let d = naga::front::wgsl::parse_str(&glints_render::renderer::deferred_source(&methods()[0])).expect("deferred module parses");
    use glints_render::env_gpu::EnvInfoGpu;
    check(&module, "EnvInfo", size_of::<EnvInfoGpu>(), offsets!(EnvInfoGpu: rot_cos, rot_sin, intensity, enabled, max_level, background, levels));
    check(&d, "TileInfo", size_of::<TileInfoGpu>(), offsets!(TileInfoGpu: n_tiles, tiles_x, width, height, method, material));
    check(&d, "Object", size_of::<ObjectGpu>(), offsets!(ObjectGpu: model, normal_mat, material, draw, index_word, base_vertex));
}

/// The WGSL constants of the visibility buffer and of the scene geometry equal the Rust ones
/// (the bit split, the vertex stride and the material-word flag).
#[test]
fn visibility_constants_match_wgsl() {
    let d = naga::front::wgsl::parse_str(&glints_render::renderer::deferred_source(&methods()[0])).expect("deferred module parses");
    let konst = |name: &str| -> u32 {
        let (_, c) = d.constants.iter().find(|(_, c)| c.name.as_deref() == Some(name)).unwrap_or_else(|| panic!("const {name} not in the lighting module"));
        match d.global_expressions[c.init] {
            naga::Expression::Literal(naga::Literal::U32(v)) => v,
            ref e => panic!("const {name} is {e:?}, not a u32 literal"),
        }
    };
    assert_eq!(konst("VIS_TRIANGLE_BITS"), glints_render::renderer::VIS_TRIANGLE_BITS);
    assert_eq!(konst("VIS_TRIANGLE_MASK"), (1u32 << glints_render::renderer::VIS_TRIANGLE_BITS) - 1);
    assert_eq!(konst("VERTEX_WORDS") as usize * 4, size_of::<glints_render::mesh::Vertex>());
    assert_eq!(konst("MATERIAL_TEXTURED"), 1 << 31);
    assert_eq!(konst("NO_MATERIAL"), u32::MAX);
    // Both other deferred modules parse (classify's set size is composed in).
    naga::front::wgsl::parse_str(&glints_render::renderer::classify_source()).expect("classify module parses");
    naga::front::wgsl::parse_str(&glints_render::renderer::visibility_source()).expect("visibility module parses");
}

/// The deferred lighting modules declare no uniform buffer (Frame, TileInfo and TexInfo are
/// read-only storage there): Mesa lavapipe 22.3 recompiles a pipeline whose branches or loop
/// ends depend on uniform-buffer values on every bind, and keeps each variant (issue 15,
/// docs/lavapipe.md). The forward modules still do (the check can fail).
#[test]
fn lighting_reads_no_uniform_buffer() {
    let uniforms = |src: &str| -> Vec<String> {
        let m = naga::front::wgsl::parse_str(src).unwrap_or_else(|e| panic!("{}", e.emit_to_string(src)));
        m.global_variables.iter().filter(|(_, v)| v.space == naga::AddressSpace::Uniform).map(|(_, v)| v.name.clone().unwrap_or_default()).collect()
    };
    for m in methods() {
        for env in [false, true] {
            let u = uniforms(&glints_render::renderer::deferred_source_env(m, env));
            assert!(u.is_empty(), "lighting/{} (environment {env}) declares uniform buffers {u:?}", m.id);
        }
    }
    assert!(!uniforms(&glints_render::renderer::forward_source(&methods()[0])).is_empty(), "the forward module of `none` declares no uniform: the check sees none");
}

// Every method's parameter struct against its table: the contract suite (contract.rs,
// `contract_wgsl_layout_and_presets`).

/// A binding's kind, as the WGSL declares it.
fn wgsl_kind(m: &naga::Module, v: &naga::GlobalVariable) -> String {
    match (&v.space, &m.types[v.ty].inner) {
        (naga::AddressSpace::Uniform, _) => "uniform".into(),
        (naga::AddressSpace::Storage { access }, _) => if access.contains(naga::StorageAccess::STORE) { "storage read_write" } else { "storage read" }.into(),
        (_, naga::TypeInner::Image { class: naga::ImageClass::Sampled { kind, .. }, .. }) => format!("texture {kind:?}").to_lowercase(),
        (_, naga::TypeInner::Image { class: naga::ImageClass::Depth { .. }, .. }) => "texture depth".into(),
        (_, naga::TypeInner::Image { class: naga::ImageClass::Storage { format, .. }, .. }) => format!("storage texture {format:?}").to_lowercase(),
        (_, naga::TypeInner::Sampler { .. }) => "sampler".into(),
        (s, t) => format!("{s:?} {t:?}"),
    }
}

/// The same, as the Rust layout declares it.
fn rust_kind(e: &wgpu::BindGroupLayoutEntry) -> String {
    match e.ty {
        wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, .. } => "uniform".into(),
        wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Storage { read_only }, .. } => if read_only { "storage read" } else { "storage read_write" }.into(),
        wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Uint, .. } => "texture uint".into(),
        wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Sint, .. } => "texture sint".into(),
        wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Float { .. }, .. } => "texture float".into(),
        wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Depth, .. } => "texture depth".into(),
        wgpu::BindingType::StorageTexture { format, .. } => format!("storage texture {format:?}").to_lowercase(),
        wgpu::BindingType::Sampler(_) => "sampler".into(),
        ref t => format!("{t:?}"),
    }
}

/// Every `@group(group)` variable of `src` against the Rust table, both ways.
fn check_bindings(what: &str, src: &str, group: u32, rust: &[wgpu::BindGroupLayoutEntry]) {
    let m = naga::front::wgsl::parse_str(src).unwrap_or_else(|e| panic!("{what}: {}", e.emit_to_string(src)));
    let mut wgsl: Vec<(u32, String)> = m.global_variables.iter().filter_map(|(_, v)| v.binding.as_ref().filter(|b| b.group == group).map(|b| (b.binding, wgsl_kind(&m, v)))).collect();
    let mut ours: Vec<(u32, String)> = rust.iter().map(|e| (e.binding, rust_kind(e))).collect();
    wgsl.sort();
    ours.sort();
    assert_eq!(wgsl, ours, "{what}, group {group}: WGSL (left) and the Rust layout (right) differ");
}

#[test]
fn bindings_match_wgsl() {
    use glints_render::renderer::*;
    check_bindings("cull", &cull_source(), 0, &frame_base_bindings());
    check_bindings("cull", &cull_source(), 1, &cull_bindings());
    check_bindings("classify", &classify_source(), 0, &frame_base_bindings());
    check_bindings("classify", &classify_source(), 1, &classify_bindings());
    check_bindings("visibility", &visibility_source(), 0, &frame_base_bindings());
    check_bindings("visibility", &visibility_source(), 2, &object_bindings());
    check_bindings("tonemap", &tonemap_source(), 0, &tonemap_bindings());
    for m in methods() {
        let g0 = frame_bindings();
        check_bindings(&format!("forward/{}", m.id), &forward_source(m), 0, &g0);
        check_bindings(&format!("forward/{}", m.id), &forward_source(m), 2, &object_bindings());
        check_bindings(&format!("lighting/{}", m.id), &deferred_source(m), 0, &lighting_frame_bindings());
        check_bindings(&format!("lighting/{}", m.id), &deferred_source(m), 2, &lighting_bindings());
        check_bindings(&format!("forward/{}", m.id), &forward_source(m), 3, &material_tex_bindings());
        check_bindings(&format!("lighting/{}", m.id), &deferred_source(m), 3, &material_tex_bindings());
    }
    // The check can fail: a table with one binding's kind changed differs.
    let mut wrong = classify_bindings();
    wrong[2] = frame_bindings()[0];
    wrong[2].binding = 2;
    let r = std::panic::catch_unwind(|| check_bindings("classify", &classify_source(), 1, &wrong));
    assert!(r.is_err(), "a uniform in place of the tile lists went unnoticed");
}
