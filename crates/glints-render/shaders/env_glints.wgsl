// Glints under the environment (issue 21; Kneiphof & Klein, "Real-time Image-based Lighting of
// Glints", EGSR 2025), the renderer's half: composed after env_light.wgsl for a method with an
// environment entry point (registry LightSupport::EnvEntryPoint; sources.rs), which binds
//   env_regions_map: texture_2d_array<f32> — the indicators of regions 1-3 of the partition
//     (env.rs Regions) filtered with the NDF like env_prefiltered (same layers and α levels):
//     (r, g, b) = probability that one microfacet reflects region 1, 2, 3; region 0 = the rest.
// The method's half is `<id>_eval_env` (common/env_regions.wgsl: what it receives, what it returns).

fn env_load_regions(uv: vec2f, layer: u32) -> vec3f {
    let t = env_taps(uv, textureDimensions(env_regions_map), true);
    let a = mix(textureLoad(env_regions_map, vec2i(t.x.x, t.y.x), layer, 0).rgb, textureLoad(env_regions_map, vec2i(t.x.y, t.y.x), layer, 0).rgb, t.w.x);
    let b = mix(textureLoad(env_regions_map, vec2i(t.x.x, t.y.y), layer, 0).rgb, textureLoad(env_regions_map, vec2i(t.x.y, t.y.y), layer, 0).rgb, t.w.x);
    return mix(a, b, t.w.y);
}

// The four region probabilities for a lobe of width alpha about world direction r, read and
// interpolated as env_specular reads the radiance (linear in sqrt(alpha) between two levels).
fn env_region_probs(r: vec3f, alpha: f32, ndf: u32) -> vec4f {
    let x = sqrt(clamp(alpha, 0.0, 1.0)) * frame.env.max_level;
    let k0 = min(floor(x), frame.env.max_level - 1.0);
    let t = x - k0;
    let first = select(0u, u32(frame.env.max_level) + 1u, ndf == NDF_BECKMANN) + u32(k0);
    let uv = env_uv(env_to_frame(frame.env, r));
    let q = clamp(mix(env_load_regions(uv, first), env_load_regions(uv, first + 1u), t), vec3f(0.0), vec3f(1.0));
    // f16 storage and filtering: the three may sum to slightly over 1; region 0 takes the rest.
    let s = q.x + q.y + q.z;
    let q3 = select(q, q / s, s > 1.0);
    return vec4f(max(1.0 - (q3.x + q3.y + q3.z), 0.0), q3);
}

// The method's glint factor on the environment's smooth specular (expectation 1).
fn env_glints(s: GlintSurface, m: Material, p: MethodParams, px: MethodPixel, r: vec3f, alpha: f32, ndf: u32) -> f32 {
    if m.glints == 0u { return 1.0; }
    let regions = EnvRegions(env_region_probs(r, alpha, ndf), frame.env.levels);
    return method_eval_env(p, px, m, regions, s.wo);
}
