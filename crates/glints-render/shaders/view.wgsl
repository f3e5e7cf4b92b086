// The per-frame uniform (group 0, binding 0) of every pass. Layout: `glints_render::gpu_types::FrameGpu`.

// The environment's per-frame values (env_common.wgsl, env_light.wgsl): Frame.env. Rust:
// glints_render::env_gpu::EnvInfoGpu.
struct EnvInfo {
    // cos and sin of the environment's rotation about +y.
    rot_cos: f32,
    rot_sin: f32,
    // Multiplier of the radiance (scene `intensity`).
    intensity: f32,
    // 1 = the scene has an environment; 0 = none (every env term is skipped).
    enabled: u32,
    // Highest level of the prefiltered specular maps (ENV_LEVELS - 1, env_gpu.rs).
    max_level: f32,
    // 1 = draw the environment behind the objects (tonemap.wgsl).
    background: u32,
    _p0: u32,
    _p1: u32,
    // Mean luminance of the environment's regions (env.rs Regions; glints under the
    // environment, env_glints.wgsl): only their ratios matter.
    levels: vec4f,
}

struct Frame {
    view_proj: mat4x4f,
    // Inverse of view_proj: the deferred path rebuilds rays through pixel centres with it.
    inv_view_proj: mat4x4f,
    eye: vec3f,
    light_count: u32,
    viewport: vec2f,
    // Linear exposure multiplier 2^EV (applied by the tone-mapping pass only).
    exposure: f32,
    // 0 = ACES (Narkowicz fit), 1 = Khronos PBR Neutral, 2 = clamp.
    tonemap: u32,
    background: vec3f,
    // Tiles per row of the light-culling grid (TILE = 16 pixels); 0 = no culling: every
    // pixel loops over every light (the brute-force reference of the culling test).
    cull_tiles_x: u32,
    // The environment (rotation, intensity, enabled; env_light.wgsl). In Frame rather than a
    // uniform of its own: Mesa 22.3's lavapipe segfaulted drawing the forward pipelines of
    // deliot2023, chermain2020 and kemppinen2025 once group 0 had one more uniform binding,
    // even unused by the shader (issue 21; ARCHITECTURE.md "Environment lighting").
    env: EnvInfo,
}

