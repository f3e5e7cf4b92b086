// The environment as one more light of shade() (shade.wgsl): the smooth lobe by the split sum
// (Karis 2013, "Real Shading in Unreal Engine 4"; prefiltered radiance x the DFG table) and
// the diffuse term from the irradiance map. Bindings of group 0 after the frame's own
// (renderer bindings.rs `frame_shade`), built by env_gpu.rs.

@group(0) @binding(3) var<uniform> env: EnvInfo;
// Radiance prefiltered with the NDF at n = v = r: layer ndf * levels + k (ndf 0 GGX, 1 Beckmann)
// holds alpha = (k / max_level)^2 (env_prefilter.wgsl; levels = max_level + 1).
@group(0) @binding(4) var env_prefiltered: texture_2d_array<f32>;
@group(0) @binding(5) var env_irradiance_map: texture_2d<f32>;
// Split-sum DFG: [A, B] at (cos theta_o, sqrt alpha); layer 0 GGX, 1 Beckmann (env.rs dfg_table).
@group(0) @binding(6) var env_dfg: texture_2d_array<f32>;
// Linear filtering, repeat in u, clamp in v.
@group(0) @binding(7) var env_sampler: sampler;

// Radiance of the environment prefiltered for a lobe of width alpha around world direction r.
fn env_specular(r: vec3f, alpha: f32, ndf: u32) -> vec3f {
    // Linear in sqrt(alpha) between the two nearest levels.
    let x = sqrt(clamp(alpha, 0.0, 1.0)) * env.max_level;
    let k0 = min(floor(x), env.max_level - 1.0);
    let t = x - k0;
    let first = select(0u, u32(env.max_level) + 1u, ndf == NDF_BECKMANN) + u32(k0);
    let uv = env_uv(env_to_frame(env, r));
    let a = textureSampleLevel(env_prefiltered, env_sampler, uv, first, 0.0).rgb;
    let b = textureSampleLevel(env_prefiltered, env_sampler, uv, first + 1u, 0.0).rgb;
    return mix(a, b, t) * env.intensity;
}

// Irradiance on a surface with world normal n, W/m^2.
fn env_irradiance(n: vec3f) -> vec3f {
    return textureSampleLevel(env_irradiance_map, env_sampler, env_uv(env_to_frame(env, n)), 0.0).rgb * env.intensity;
}

// Directional albedo terms of the specular lobe: F0 A + B = integral of f_s cos over the hemisphere.
fn env_dfg_ab(cos_o: f32, alpha: f32, ndf: u32) -> vec2f {
    let layer = select(0u, 1u, ndf == NDF_BECKMANN);
    let uv = vec2f(clamp(cos_o, 0.0, 1.0), sqrt(clamp(alpha, 0.0, 1.0)));
    return textureSampleLevel(env_dfg, env_sampler, uv, layer, 0.0).xy;
}

// Radiance toward the eye from the environment: the material's smooth lobe (its NDF, or the
// method's declared smooth lobe ENV_SMOOTH_NDF, composed by sources.rs) by the split sum, plus
// Lambert diffuse from the irradiance (Burley's retro-reflection is not modelled under the
// environment). Anisotropic alpha is taken as its geometric mean. Glints do not change it: the
// methods shade the environment with their smooth lobe (registry `Lights.environment`).
fn env_shade(s: GlintSurface, m: Material) -> vec3f {
    let wo = s.t * s.wo.x + s.b * s.wo.y + s.n * s.wo.z;
    let r = reflect(-wo, s.n);
    let alpha = sqrt(max(m.alpha.x * m.alpha.y, 0.0));
    var ndf = m.ndf;
    if ENV_SMOOTH_NDF >= 0 { ndf = u32(ENV_SMOOTH_NDF); }
    let ab = env_dfg_ab(s.wo.z, alpha, ndf);
    let spec = env_specular(r, alpha, ndf) * (material_f0(m) * ab.x + ab.y);
    let albedo = m.base_color * (1.0 - m.metallic);
    let diff = albedo * env_irradiance(s.n) * ENV_INV_PI;
    return spec + diff;
}
