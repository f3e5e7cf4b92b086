//! Every bind group layout of the renderer's own passes, as data: the passes build their
//! layouts from these tables, and a test (`tests/gpu/layout.rs`, `bindings_match_wgsl`) parses
//! each pass's WGSL with naga and checks its `@group(g) @binding(b)` variables against the
//! table, both ways (same bindings, same kinds: uniform, storage read-only or read-write,
//! texture sample type, storage texture format, sampler).

use super::{HDR_FORMAT, LDR_STORAGE_FORMAT};
use wgpu::{BindGroupLayoutEntry as E, ShaderStages as S};

pub(crate) fn storage_entry(binding: u32, vis: S, read_only: bool) -> E {
    E { binding, visibility: vis, ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Storage { read_only }, has_dynamic_offset: false, min_binding_size: None }, count: None }
}

pub(crate) fn uniform_entry(binding: u32, vis: S) -> E {
    E { binding, visibility: vis, ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, min_binding_size: None }, count: None }
}

fn texture_entry(binding: u32, sample_type: wgpu::TextureSampleType) -> E {
    E { binding, visibility: S::COMPUTE, ty: wgpu::BindingType::Texture { sample_type, view_dimension: wgpu::TextureViewDimension::D2, multisampled: false }, count: None }
}

fn storage_texture_entry(binding: u32, format: wgpu::TextureFormat) -> E {
    E { binding, visibility: S::COMPUTE, ty: wgpu::BindingType::StorageTexture { access: wgpu::StorageTextureAccess::WriteOnly, format, view_dimension: wgpu::TextureViewDimension::D2 }, count: None }
}

pub(crate) fn entry<'a>(binding: u32, resource: wgpu::BindingResource<'a>) -> wgpu::BindGroupEntry<'a> {
    wgpu::BindGroupEntry { binding, resource }
}

/// The stages of the shared groups: both raster passes and every compute pass.
const ALL: S = S::VERTEX_FRAGMENT.union(S::COMPUTE);

/// Group 0 of every pass but tone mapping (`lights.wgsl`): Frame, lights, the light lists, and
/// at binding 3 (`glints_methods::shaders::LTC_BINDING_RENDER`) the LTC table of area lights,
/// which the shading passes' method modules declare (`shaders::ltc_texture_wgsl`); one layout
/// and bind group serve every pass.
pub fn frame() -> Vec<E> {
    let mut v = frame_base();
    v.push(crate::resources::ltc_entry(glints_methods::shaders::LTC_BINDING_RENDER.1, ALL));
    v
}

/// [`frame`] for the deferred lighting pass: Frame as a read-only storage buffer instead of a
/// uniform (same bytes, same resources). The lighting pipelines read no uniform buffer at all
/// (TileInfo and TexInfo are storage too): Mesa lavapipe 22.3 folds the values of uniform
/// buffers that decide a branch or a loop's end into a new shader variant every time such a
/// pipeline is bound and keeps every variant, which grew resident memory by ~2.8 MB and cost
/// ~3 s of LLVM compilation per deferred frame (issue 15, docs/lavapipe.md); storage buffers
/// are never folded.
pub fn lighting_frame() -> Vec<E> {
    let mut v = frame();
    v[0] = storage_entry(0, ALL, true);
    v
}

/// [`frame`] without the LTC table: what the passes without a method (cull, classify,
/// visibility, light statistics) declare.
pub fn frame_base() -> Vec<E> {
    vec![uniform_entry(0, ALL), storage_entry(1, ALL, true), storage_entry(2, ALL, true)]
}

/// Group 2 of the raster passes (`raster.wgsl`): the object.
pub fn object() -> Vec<E> {
    vec![uniform_entry(0, ALL)]
}

/// Group 1 of light culling (`cull.wgsl`): the light lists it writes, the depth buffer (read
/// by the deferred entry point only: the tiles' depth bounds).
pub fn cull() -> Vec<E> {
    vec![storage_entry(0, S::COMPUTE, false), texture_entry(1, wgpu::TextureSampleType::Depth)]
}

/// Group 1 of classification (`classify.wgsl`): visibility, depth, tile lists, dispatch
/// arguments, HDR target, material words, tile info, objects.
pub fn classify() -> Vec<E> {
    let c = S::COMPUTE;
    vec![
        texture_entry(0, wgpu::TextureSampleType::Uint),
        texture_entry(1, wgpu::TextureSampleType::Depth),
        storage_entry(2, c, false),
        storage_entry(3, c, false),
        storage_texture_entry(4, HDR_FORMAT),
        storage_entry(5, c, true),
        uniform_entry(6, c),
        storage_entry(7, c, true),
    ]
}

/// Group 2 of deferred lighting (`lighting.wgsl`): visibility, tile lists, HDR target,
/// material words, tile info, objects, scene geometry.
pub fn lighting() -> Vec<E> {
    let c = S::COMPUTE;
    vec![
        texture_entry(0, wgpu::TextureSampleType::Uint),
        storage_entry(1, c, true),
        storage_texture_entry(2, HDR_FORMAT),
        storage_entry(3, c, true),
        // TileInfo: storage, not uniform (see `lighting_frame`).
        storage_entry(4, c, true),
        storage_entry(5, c, true),
        storage_entry(6, c, true),
    ]
}

/// Group 0 of tone mapping (`tonemap.wgsl`): Frame (its `env` says whether and how to draw
/// the environment), HDR target, output, then the environment's background
/// (`env_background` in tonemap.wgsl): the radiance map and its sampler.
pub fn tonemap() -> Vec<E> {
    let c = S::COMPUTE;
    vec![
        uniform_entry(0, c),
        texture_entry(1, wgpu::TextureSampleType::Float { filterable: false }),
        storage_texture_entry(2, LDR_STORAGE_FORMAT),
        E { binding: 3, visibility: c, ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Float { filterable: true }, view_dimension: wgpu::TextureViewDimension::D2, multisampled: false }, count: None },
        E { binding: 4, visibility: c, ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering), count: None },
    ]
}

/// Group 3 of the forward pass and of deferred lighting (`material_tex.wgsl`, made by
/// `textures.rs`): base colour, metallic-roughness, normal map, their sampler, `TexInfo`, and
/// the normal map's LEAN moments (5: Rgba16Float s_x, s_y, s_x^2, s_y^2; 6: R16Float s_x s_y),
/// sampled with the same sampler.
pub fn material_tex() -> Vec<E> {
    let f = S::FRAGMENT.union(S::COMPUTE);
    let tex = |binding| E { binding, visibility: f, ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Float { filterable: true }, view_dimension: wgpu::TextureViewDimension::D2, multisampled: false }, count: None };
    vec![
        tex(0),
        tex(1),
        tex(2),
        E { binding: 3, visibility: f, ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering), count: None },
        // TexInfo: storage, not uniform, as the deferred lighting pass binds this group too
        // (see `lighting_frame`).
        storage_entry(4, f, true),
        tex(5),
        tex(6),
    ]
}

/// A layout from one of the tables above.
pub fn layout(d: &wgpu::Device, label: &str, entries: &[E]) -> wgpu::BindGroupLayout {
    d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(label), entries })
}
