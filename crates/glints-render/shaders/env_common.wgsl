// Environment lighting, shared by the shading passes (env_light.wgsl) and the background of
// tone mapping: the per-scene environment uniform and the equirectangular mapping. The CPU
// twin of the mapping is glints_render::env (`dir_uv`, `texel_dir`); layout of EnvInfo:
// glints_render::env_gpu::EnvInfoGpu (checked by a test).
//
// Environment frame: +y up; u = atan2(d.x, d.z) / 2pi + 0.5, v = acos(d.y) / pi (v = 0 at the
// zenith). A world direction is turned into the environment frame by R_y(-rotation).

// EnvInfo (the per-frame environment uniform) is defined in view.wgsl: it is Frame.env.

const ENV_TWO_PI: f32 = 6.283185307179586;
const ENV_INV_PI: f32 = 0.3183098861837907;

fn env_to_frame(e: EnvInfo, d: vec3f) -> vec3f {
    return vec3f(e.rot_cos * d.x - e.rot_sin * d.z, d.y, e.rot_sin * d.x + e.rot_cos * d.z);
}

// Equirectangular (u, v) of an environment-frame direction (any length > 0).
fn env_uv(d_in: vec3f) -> vec2f {
    let d = normalize(d_in);
    return vec2f(atan2(d.x, d.z) / ENV_TWO_PI + 0.5, acos(clamp(d.y, -1.0, 1.0)) * ENV_INV_PI);
}

// Direction of (u, v), the inverse of env_uv.
fn env_dir(uv: vec2f) -> vec3f {
    let phi = (uv.x - 0.5) * ENV_TWO_PI;
    let theta = uv.y * 3.141592653589793;
    return vec3f(sin(theta) * sin(phi), cos(theta), sin(theta) * cos(phi));
}
