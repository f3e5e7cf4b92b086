// The per-frame uniform (group 0, binding 0) of every pass. Layout: `glints_render::gpu_types::FrameGpu`.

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
}

