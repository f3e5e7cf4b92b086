// The environment as one more light of shade() (shade.wgsl): the smooth lobe by the split sum
// (Karis 2013, "Real Shading in Unreal Engine 4"; prefiltered radiance x the DFG table) and
// the diffuse term from the irradiance map. The per-frame values are Frame.env (view.wgsl), the
// textures made by env_gpu.rs.
// The textures are declared by sources.rs `env_light_source` in group 1, after the method's own
// resources (so their binding numbers depend on the method):
//   env_prefiltered: texture_2d_array<f32> — radiance prefiltered with the NDF at n = v = r,
//     layer ndf * levels + k (ndf 0 GGX, 1 Beckmann) holding alpha = (k / max_level)^2;
//   env_irradiance_map: texture_2d<f32> — irradiance E(n), W/m^2, equirectangular;
//   env_dfg: texture_2d_array<f32> — split-sum [A, B] at (cos theta_o, sqrt alpha), layer 0
//     GGX, 1 Beckmann (frame.env.rs dfg_table).

// No sampler: bilinear filtering by four textureLoads (the library's rule for method data, and
// Mesa 22.3's lavapipe crashed drawing methods with their own textures beside a sampler here).
struct EnvTaps {
    x: vec2i,
    y: vec2i,
    w: vec2f,
}

// The four texels around uv and their weights; u wraps (the equirectangular seam) or clamps.
fn env_taps(uv: vec2f, size: vec2u, wrap_u: bool) -> EnvTaps {
    let sz = vec2i(size);
    let f = uv * vec2f(size) - 0.5;
    let i = floor(f);
    var x = vec2i(i32(i.x), i32(i.x) + 1);
    if wrap_u {
        x = ((x % sz.x) + sz.x) % sz.x;
    } else {
        x = clamp(x, vec2i(0), vec2i(sz.x - 1));
    }
    let y = clamp(vec2i(i32(i.y), i32(i.y) + 1), vec2i(0), vec2i(sz.y - 1));
    return EnvTaps(x, y, f - i);
}

fn env_load_prefiltered(uv: vec2f, layer: u32) -> vec3f {
    let t = env_taps(uv, textureDimensions(env_prefiltered), true);
    let a = mix(textureLoad(env_prefiltered, vec2i(t.x.x, t.y.x), layer, 0).rgb, textureLoad(env_prefiltered, vec2i(t.x.y, t.y.x), layer, 0).rgb, t.w.x);
    let b = mix(textureLoad(env_prefiltered, vec2i(t.x.x, t.y.y), layer, 0).rgb, textureLoad(env_prefiltered, vec2i(t.x.y, t.y.y), layer, 0).rgb, t.w.x);
    return mix(a, b, t.w.y);
}

// Radiance of the environment prefiltered for a lobe of width alpha around world direction r.
fn env_specular(r: vec3f, alpha: f32, ndf: u32) -> vec3f {
    // Linear in sqrt(alpha) between the two nearest levels.
    let x = sqrt(clamp(alpha, 0.0, 1.0)) * frame.env.max_level;
    let k0 = min(floor(x), frame.env.max_level - 1.0);
    let t = x - k0;
    let first = select(0u, u32(frame.env.max_level) + 1u, ndf == NDF_BECKMANN) + u32(k0);
    let uv = env_uv(env_to_frame(frame.env, r));
    return mix(env_load_prefiltered(uv, first), env_load_prefiltered(uv, first + 1u), t) * frame.env.intensity;
}

// Irradiance on a surface with world normal n, W/m^2.
fn env_irradiance(n: vec3f) -> vec3f {
    let t = env_taps(env_uv(env_to_frame(frame.env, n)), textureDimensions(env_irradiance_map), true);
    let a = mix(textureLoad(env_irradiance_map, vec2i(t.x.x, t.y.x), 0).rgb, textureLoad(env_irradiance_map, vec2i(t.x.y, t.y.x), 0).rgb, t.w.x);
    let b = mix(textureLoad(env_irradiance_map, vec2i(t.x.x, t.y.y), 0).rgb, textureLoad(env_irradiance_map, vec2i(t.x.y, t.y.y), 0).rgb, t.w.x);
    return mix(a, b, t.w.y) * frame.env.intensity;
}

// Directional albedo terms of the specular lobe: F0 A + B = integral of f_s cos over the hemisphere.
fn env_dfg_ab(cos_o: f32, alpha: f32, ndf: u32) -> vec2f {
    let layer = select(0u, 1u, ndf == NDF_BECKMANN);
    let uv = vec2f(clamp(cos_o, 0.0, 1.0), sqrt(clamp(alpha, 0.0, 1.0)));
    let t = env_taps(uv, textureDimensions(env_dfg), false);
    let a = mix(textureLoad(env_dfg, vec2i(t.x.x, t.y.x), layer, 0).xy, textureLoad(env_dfg, vec2i(t.x.y, t.y.x), layer, 0).xy, t.w.x);
    let b = mix(textureLoad(env_dfg, vec2i(t.x.x, t.y.y), layer, 0).xy, textureLoad(env_dfg, vec2i(t.x.y, t.y.y), layer, 0).xy, t.w.x);
    return mix(a, b, t.w.y);
}

// Radiance toward the eye from the environment: the material's smooth lobe (its NDF, or the
// method's declared smooth lobe ENV_SMOOTH_NDF, composed by sources.rs) by the split sum, plus
// Lambert diffuse from the irradiance (Burley's retro-reflection is not modelled under the
// environment). Anisotropic alpha is taken as its geometric mean. A method with an environment
// entry point scales the specular by its glint factor (env_glints.wgsl, expectation 1); for
// the others `env_glints` is 1 (registry `Lights.environment`).
fn env_shade(s: GlintSurface, m: Material, p: MethodParams, px: MethodPixel) -> vec3f {
    let wo = s.t * s.wo.x + s.b * s.wo.y + s.n * s.wo.z;
    let r = reflect(-wo, s.n);
    let alpha = sqrt(max(m.alpha.x * m.alpha.y, 0.0));
    var ndf = m.ndf;
    if ENV_SMOOTH_NDF >= 0 { ndf = u32(ENV_SMOOTH_NDF); }
    let ab = env_dfg_ab(s.wo.z, alpha, ndf);
    let spec = env_specular(r, alpha, ndf) * (material_f0(m) * ab.x + ab.y) * env_glints(s, m, p, px, r, alpha, ndf);
    let albedo = m.base_color * (1.0 - m.metallic);
    let diff = albedo * env_irradiance(s.n) * ENV_INV_PI;
    return spec + diff;
}
