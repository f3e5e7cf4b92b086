//! The WGSL files of the renderer and the modules composed from them, one per pipeline kind.

use super::slot_count;
use glints_methods::MethodInfo;

pub const VIEW_WGSL: &str = include_str!("../../shaders/view.wgsl");
pub const LIGHTS_WGSL: &str = include_str!("../../shaders/lights.wgsl");
pub const SHADE_WGSL: &str = include_str!("../../shaders/shade.wgsl");
pub const RASTER_WGSL: &str = include_str!("../../shaders/raster.wgsl");
pub const FORWARD_WGSL: &str = include_str!("../../shaders/forward.wgsl");
pub const VISIBILITY_LAYOUT_WGSL: &str = include_str!("../../shaders/visibility_layout.wgsl");
pub const VISIBILITY_WGSL: &str = include_str!("../../shaders/visibility.wgsl");
pub const CLASSIFY_WGSL: &str = include_str!("../../shaders/classify.wgsl");
pub const LIGHTING_WGSL: &str = include_str!("../../shaders/lighting.wgsl");
pub const TEX_IMPLICIT_WGSL: &str = include_str!("../../shaders/tex_implicit.wgsl");
pub const TEX_GRAD_WGSL: &str = include_str!("../../shaders/tex_grad.wgsl");
pub const CULL_WGSL: &str = include_str!("../../shaders/cull.wgsl");
pub const MATERIAL_TEX_WGSL: &str = include_str!("../../shaders/material_tex.wgsl");
pub const TONEMAP_WGSL: &str = include_str!("../../shaders/tonemap.wgsl");

/// The environment's shading functions (env_light.wgsl) for one method, with the smooth lobe
/// it shades the environment with: `ENV_SMOOTH_NDF` = -1 (the material's NDF) or 1 (Beckmann,
/// for methods whose contract says their smooth lobe is Beckmann whatever the material's).
/// Without `env` (a scene without an environment) a stub: an `env_shade` of 0, no textures (scenes without an environment do not pay for its code).
fn env_light_source(m: &MethodInfo, env: bool) -> String {
    if !crate::env_gpu::env_supported(m) {
        return format!(
            "const ENV_SMOOTH_NDF: i32 = -1;\n{}\n// {} does not shade the environment (env_gpu.rs env_supported).\nfn env_shade(s: GlintSurface, m: Material, p: MethodParams, px: MethodPixel) -> vec3f {{ return vec3f(0.0); }}\n",
            crate::env_gpu::ENV_COMMON_WGSL,
            m.id
        );
    }
    if !env {
        return format!(
            "const ENV_SMOOTH_NDF: i32 = -1;\n{}\n// No environment in this scene: nothing to add.\nfn env_shade(s: GlintSurface, m: Material, p: MethodParams, px: MethodPixel) -> vec3f {{ return vec3f(0.0); }}\n",
            crate::env_gpu::ENV_COMMON_WGSL
        );
    }
    let ndf = match m.contract.smooth {
        glints_methods::registry::SmoothLobe::MaterialNdf => -1,
        glints_methods::registry::SmoothLobe::Beckmann => 1,
    };
    let b = crate::env_gpu::env_first_binding(m);
    // Glints under the environment (env_glints.wgsl) where the method has its own entry point,
    // else a factor of 1 on the smooth split sum.
    let glints = if crate::env_gpu::env_glints(m) {
        format!("@group(1) @binding({}) var env_regions_map: texture_2d_array<f32>;\n{}", b + 3, crate::env_gpu::ENV_GLINTS_WGSL)
    } else {
        "fn env_glints(s: GlintSurface, m: Material, p: MethodParams, px: MethodPixel, r: vec3f, alpha: f32, ndf: u32) -> f32 { return 1.0; }\n".to_string()
    };
    format!(
        "// The NDF of {}'s smooth lobe under the environment (-1 = the material's).\nconst ENV_SMOOTH_NDF: i32 = {ndf};\n\
         // The environment's textures, after the method's resources (env_light.wgsl).\n\
         @group(1) @binding({}) var env_prefiltered: texture_2d_array<f32>;\n\
         @group(1) @binding({}) var env_irradiance_map: texture_2d<f32>;\n\
         @group(1) @binding({}) var env_dfg: texture_2d_array<f32>;\n{}\n{}\n{glints}",
        m.id,
        b,
        b + 1,
        b + 2,
        crate::env_gpu::ENV_COMMON_WGSL,
        crate::env_gpu::ENV_LIGHT_WGSL
    )
}

/// The environment's shading for a compute kernel over surface records (`glints quality`
/// under an environment, issue 21): view.wgsl's structs, `frame` as a module constant whose
/// `env` is `info` (the kernel has no frame uniform; env_light.wgsl reads only `frame.env`),
/// then the method's environment source as the renderer composes it ([`env_light_source`]:
/// `env_shade`, and `env_glints` for a method with an environment entry point), its textures
/// at the group-1 bindings of `EnvGpu::entries` (`probe::ProbeKernel::new_with_env` binds them).
pub fn probe_env_source(m: &MethodInfo, info: &crate::env_gpu::EnvInfoGpu) -> String {
    let l = info.levels;
    format!(
        "{VIEW_WGSL}\nstruct ProbeEnvFrame {{ env: EnvInfo, }}\n// This kernel's environment values (EnvGpu::info).\nconst frame = ProbeEnvFrame(EnvInfo({:?}, {:?}, {:?}, {}u, {:?}, {}u, 0u, 0u, vec4f({:?}, {:?}, {:?}, {:?})));\n{}",
        info.rot_cos,
        info.rot_sin,
        info.intensity,
        info.enabled,
        info.max_level,
        info.background,
        l[0],
        l[1],
        l[2],
        l[3],
        env_light_source(m, true)
    )
}

/// The forward module of one method: common files, method, adapter, view, lights, light loop,
/// vertex stage, material textures, fragment stage; with the environment's shading.
pub fn forward_source(m: &MethodInfo) -> String {
    forward_source_env(m, crate::env_gpu::env_supported(m))
}

/// [`forward_source`] with (`env`) or without the environment's shading code.
pub fn forward_source_env(m: &MethodInfo, env: bool) -> String {
    glints_methods::shaders::compose(m, &[VIEW_WGSL, LIGHTS_WGSL, &env_light_source(m, env), SHADE_WGSL, &crate::prepare_only::pixel_sink_wgsl(m), RASTER_WGSL, MATERIAL_TEX_WGSL, TEX_IMPLICIT_WGSL, FORWARD_WGSL].join("\n"))
}

/// The deferred lighting module of one method (attribute rebuild, textures, light loop), with
/// the environment's shading.
pub fn deferred_source(m: &MethodInfo) -> String {
    deferred_source_env(m, crate::env_gpu::env_supported(m))
}

/// lights.wgsl's declaration of Frame, a uniform in every pass but deferred lighting, which
/// declares it [`FRAME_STORAGE_DECL`] (renderer bindings.rs `lighting_frame` says why).
pub const FRAME_UNIFORM_DECL: &str = "@group(0) @binding(0) var<uniform> frame: Frame;";
pub const FRAME_STORAGE_DECL: &str = "@group(0) @binding(0) var<storage, read> frame: Frame;";

/// [`deferred_source`] with (`env`) or without the environment's shading code.
pub fn deferred_source_env(m: &MethodInfo, env: bool) -> String {
    // Were the declaration renamed in lights.wgsl, the module would declare a uniform Frame:
    // the layout test (`bindings_match_wgsl`) and `lighting_reads_no_uniform_buffer` fail.
    let lights = LIGHTS_WGSL.replacen(FRAME_UNIFORM_DECL, FRAME_STORAGE_DECL, 1);
    glints_methods::shaders::compose(m, &[VIEW_WGSL, &lights, &env_light_source(m, env), SHADE_WGSL, &crate::prepare_only::pixel_sink_wgsl(m), VISIBILITY_LAYOUT_WGSL, MATERIAL_TEX_WGSL, TEX_GRAD_WGSL, LIGHTING_WGSL].join("\n"))
}

/// The method-independent visibility module (the deferred path's raster pass). It needs
/// `@builtin(primitive_index)`, whose enable directive must open the module.
pub fn visibility_source() -> String {
    ["enable primitive_index;".into(), glints_methods::shaders::common(), VIEW_WGSL.into(), LIGHTS_WGSL.into(), RASTER_WGSL.into(), VISIBILITY_LAYOUT_WGSL.into(), VISIBILITY_WGSL.into()].join("\n")
}

/// The method-independent tile classification module, with its bit set sized for
/// [`slot_count`] slots.
pub fn classify_source() -> String {
    let words = format!("// Words of the per-tile set of lighting slots (renderer.rs `slot_count`).\nconst SLOT_WORDS: u32 = {}u;", slot_count().div_ceil(32));
    [glints_methods::shaders::common(), VIEW_WGSL.into(), LIGHTS_WGSL.into(), VISIBILITY_LAYOUT_WGSL.into(), words, CLASSIFY_WGSL.into()].join("\n")
}

/// The light-culling module (cull.rs).
pub fn cull_source() -> String {
    crate::cull::cull_source()
}

/// The tone-mapping module.
pub fn tonemap_source() -> String {
    [VIEW_WGSL, crate::env_gpu::ENV_COMMON_WGSL, TONEMAP_WGSL].join("\n")
}
