// Display transform: exposure, a tone mapper, and sRGB encoding (by the Rgba8UnormSrgb target).

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var hdr: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
    // One triangle covering the screen.
    let p = vec2f(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4f(p * 2.0 - 1.0, 0.0, 1.0);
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

@fragment
fn fs_main(@builtin(position) pos: vec4f) -> @location(0) vec4f {
    let texel = textureLoad(hdr, vec2i(pos.xy), 0);
    // Uncovered pixels show the background radiance.
    let lin = select(frame.background, texel.rgb, texel.a > 0.0) * frame.exposure;
    var c: vec3f;
    switch frame.tonemap {
        case 1u: { c = pbr_neutral(lin); }
        case 2u: { c = clamp(lin, vec3f(0.0), vec3f(1.0)); }
        default: { c = aces_fitted(lin); }
    }
    return vec4f(c, 1.0);
}
