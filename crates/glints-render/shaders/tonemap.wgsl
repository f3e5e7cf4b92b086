// Display transform, in compute (both paths): exposure, a tone mapper, and sRGB encoding,
// written to the Rgba8Unorm output (an sRGB format cannot be a storage texture, so the
// encoding is done here; renderer.rs `LDR_FORMAT`). One thread per pixel, 16x16 per workgroup.

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var hdr: texture_2d<f32>;
@group(0) @binding(2) var ldr: texture_storage_2d<rgba8unorm, write>;
// The environment drawn where no object covers (env_common.wgsl; env_gpu.rs): frame.env says
// whether and how; its radiance map (with mips) and a linear sampler.
@group(0) @binding(3) var env_radiance: texture_2d<f32>;
@group(0) @binding(4) var env_sampler: sampler;

// Radiance of the environment seen through pixel `px`: the ray through the pixel centre,
// rebuilt with the inverse view-projection, looked up in the full-resolution level.
fn env_background(px: vec2u, size: vec2u) -> vec3f {
    let ndc = vec2f((f32(px.x) + 0.5) / f32(size.x) * 2.0 - 1.0, 1.0 - (f32(px.y) + 0.5) / f32(size.y) * 2.0);
    let p = frame.inv_view_proj * vec4f(ndc, 0.5, 1.0);
    let d = p.xyz / p.w - frame.eye;
    return textureSampleLevel(env_radiance, env_sampler, env_uv(env_to_frame(frame.env, d)), 0.0).rgb * frame.env.intensity;
}

// K. Narkowicz, "ACES Filmic Tone Mapping Curve" (2015): a fit of the ACES RRT+ODT.
fn aces_fitted(x: vec3f) -> vec3f {
    return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), vec3f(0.0), vec3f(1.0));
}

// Khronos PBR Neutral tone mapper (Khronos 3D Commerce group, 2024).
fn pbr_neutral(c_in: vec3f) -> vec3f {
    let start = 0.8 - 0.04;
    let desat = 0.15;
    let x = min(c_in.r, min(c_in.g, c_in.b));
    let offset = select(0.04, x - 6.25 * x * x, x < 0.08);
    var c = c_in - offset;
    let peak = max(c.r, max(c.g, c.b));
    if peak < start { return c; }
    let d = 1.0 - start;
    let new_peak = 1.0 - d * d / (peak + d - start);
    c *= new_peak / peak;
    let g = 1.0 - 1.0 / (desat * (peak - new_peak) + 1.0);
    return mix(c, vec3f(new_peak), g);
}

// IEC 61966-2-1 sRGB encoding of a linear value in [0, 1].
fn srgb_encode(c: vec3f) -> vec3f {
    let x = clamp(c, vec3f(0.0), vec3f(1.0));
    return select(1.055 * pow(x, vec3f(1.0 / 2.4)) - 0.055, 12.92 * x, x <= vec3f(0.0031308));
}

@compute @workgroup_size(16, 16)
fn tonemap(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(hdr);
    if id.x >= size.x || id.y >= size.y { return; }
    let texel = textureLoad(hdr, id.xy, 0);
    // Uncovered pixels show the background radiance.
    var back = frame.background;
    if frame.env.background != 0u { back = env_background(id.xy, size); }
    let lin = select(back, texel.rgb, texel.a > 0.0) * frame.exposure;
    var c: vec3f;
    switch frame.tonemap {
        case 1u: { c = pbr_neutral(lin); }
        case 2u: { c = clamp(lin, vec3f(0.0), vec3f(1.0)); }
        default: { c = aces_fitted(lin); }
    }
    // Quantized here to the nearest of the 256 codes, then a quarter code above it, so the
    // storage conversion gives that code whether it rounds or truncates (implementations
    // differ; lavapipe truncates).
    let code = round(srgb_encode(c) * 255.0);
    textureStore(ldr, id.xy, vec4f((code + 0.25) / 255.0, 1.0));
}
