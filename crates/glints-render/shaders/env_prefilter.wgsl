// Environment preprocessing at load (env_gpu.rs), after env_common.wgsl: the radiance mip
// chain, the split-sum prefiltered specular levels (GGX and Beckmann) and the irradiance map.
// Each entry point is its own pipeline (layouts derived from the bindings it uses).

// ---- downsample: one mip level from the one above, 2x2 texels weighted by solid angle ----
@group(0) @binding(0) var down_src: texture_2d<f32>;
@group(0) @binding(1) var down_dst: texture_storage_2d<rgba16float, write>;

// Solid angle of row y of an h-row equirectangular map, per unit of width (cos difference).
fn env_row_weight(y: u32, h: u32) -> f32 {
    let pi = 3.141592653589793;
    return cos(f32(y) / f32(h) * pi) - cos(f32(y + 1u) / f32(h) * pi);
}

@compute @workgroup_size(8, 8)
fn downsample(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(down_dst);
    if id.x >= size.x || id.y >= size.y { return; }
    let hs = textureDimensions(down_src).y;
    var acc = vec3f(0.0);
    var wsum = 0.0;
    for (var j = 0u; j < 2u; j++) {
        let y = 2u * id.y + j;
        let w = env_row_weight(y, hs);
        for (var i = 0u; i < 2u; i++) {
            acc += textureLoad(down_src, vec2u(2u * id.x + i, y), 0).rgb * w;
            wsum += w;
        }
    }
    textureStore(down_dst, id.xy, vec4f(acc / max(wsum, 1e-30), 1.0));
}

// ---- prefilter: radiance convolved with the NDF lobe at n = v = r (the split sum) ----
struct PrefilterInfo {
    alpha: f32,
    // 0 = GGX, 1 = Beckmann.
    ndf: u32,
    samples: u32,
    // Mip level of the radiance map a mirror (alpha = 0) reads.
    mirror_lod: f32,
}

@group(0) @binding(2) var radiance: texture_2d<f32>;
@group(0) @binding(3) var radiance_sampler: sampler;
@group(0) @binding(4) var pre_dst: texture_storage_2d<rgba16float, write>;
@group(0) @binding(5) var<uniform> pre: PrefilterInfo;

// Van der Corput radical inverse in base 2 (the Hammersley point set's second coordinate).
fn env_radical_inverse(i_in: u32) -> f32 {
    var i = i_in;
    i = (i << 16u) | (i >> 16u);
    i = ((i & 0x55555555u) << 1u) | ((i & 0xAAAAAAAAu) >> 1u);
    i = ((i & 0x33333333u) << 2u) | ((i & 0xCCCCCCCCu) >> 2u);
    i = ((i & 0x0F0F0F0Fu) << 4u) | ((i & 0xF0F0F0F0u) >> 4u);
    i = ((i & 0x00FF00FFu) << 8u) | ((i & 0xFF00FF00u) >> 8u);
    return f32(i) * 2.3283064365386963e-10;
}

@compute @workgroup_size(8, 8)
fn prefilter(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(pre_dst);
    if id.x >= size.x || id.y >= size.y { return; }
    let n = env_dir((vec2f(id.xy) + 0.5) / vec2f(size));
    if pre.alpha <= 0.0 {
        textureStore(pre_dst, id.xy, vec4f(textureSampleLevel(radiance, radiance_sampler, env_uv(n), pre.mirror_lod).rgb, 1.0));
        return;
    }
    // Tangent frame about n (= v = r).
    let up = select(vec3f(0.0, 1.0, 0.0), vec3f(1.0, 0.0, 0.0), abs(n.y) > 0.9);
    let tx = normalize(cross(up, n));
    let ty = cross(n, tx);
    let base = textureDimensions(radiance);
    // Solid angle of a base texel at the equator; at polar angle theta it is sin(theta) times it.
    let omega_eq = 6.283185307179586 * 3.141592653589793 / f32(base.x * base.y);
    let a2 = pre.alpha * pre.alpha;
    var acc = vec3f(0.0);
    var wsum = 0.0;
    for (var i = 0u; i < pre.samples; i++) {
        let u1 = (f32(i) + 0.5) / f32(pre.samples);
        let u2 = env_radical_inverse(i);
        // h with pdf D(h) cos(theta_h): GGX tan^2 = a^2 u/(1-u), Beckmann tan^2 = -a^2 ln(1-u).
        var tan2 = a2 * u1 / (1.0 - u1);
        if pre.ndf == 1u { tan2 = -a2 * log(1.0 - u1); }
        let ct = 1.0 / sqrt(1.0 + tan2);
        let st = sqrt(max(1.0 - ct * ct, 0.0));
        let phi = 6.283185307179586 * u2;
        let h = tx * (st * cos(phi)) + ty * (st * sin(phi)) + n * ct;
        let l = 2.0 * dot(n, h) * h - n;
        let nl = dot(n, l);
        if nl <= 0.0 { continue; }
        // D(h) at cos theta_h = ct; pdf of l = D(h) cos(theta_h) / (4 v.h) = D / 4 with v = n.
        let c4 = ct * ct * ct * ct;
        var d = a2 / (3.141592653589793 * c4 * (a2 + tan2) * (a2 + tan2));
        if pre.ndf == 1u { d = exp(-tan2 / a2) / (3.141592653589793 * a2 * c4); }
        let pdf = d * 0.25;
        // Filtered importance sampling (Krivanek & Colbert 2008): read the mip level whose
        // texel covers the sample's share of the lobe, 1/(N pdf), plus one level of margin;
        // the texel's solid angle is the equirectangular one at the sample (small near the poles).
        let omega_s = 1.0 / (f32(pre.samples) * pdf + 1e-30);
        let omega_p = omega_eq * max(sqrt(max(1.0 - l.y * l.y, 0.0)), 1e-3);
        let lod = max(0.5 * log2(omega_s / omega_p) + 1.0, 0.0);
        acc += textureSampleLevel(radiance, radiance_sampler, env_uv(l), lod).rgb * nl;
        wsum += nl;
    }
    textureStore(pre_dst, id.xy, vec4f(acc / max(wsum, 1e-30), 1.0));
}

// ---- irradiance: E(n) = sum over every texel of a coarse level of L cos dOmega ----
@group(0) @binding(6) var irr_dst: texture_storage_2d<rgba16float, write>;
// The level of `radiance` summed (env_gpu.rs IRRADIANCE_SOURCE_LEVEL).
@group(0) @binding(7) var<uniform> irr_level: vec4u;

@compute @workgroup_size(8, 8)
fn irradiance(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(irr_dst);
    if id.x >= size.x || id.y >= size.y { return; }
    let n = env_dir((vec2f(id.xy) + 0.5) / vec2f(size));
    let level = irr_level.x;
    let src = textureDimensions(radiance, level);
    var e = vec3f(0.0);
    for (var y = 0u; y < src.y; y++) {
        let dw = env_row_weight(y, src.y) * 6.283185307179586 / f32(src.x);
        for (var x = 0u; x < src.x; x++) {
            let l = env_dir((vec2f(f32(x), f32(y)) + 0.5) / vec2f(src));
            let c = dot(n, l);
            if c > 0.0 {
                e += textureLoad(radiance, vec2u(x, y), level).rgb * (c * dw);
            }
        }
    }
    textureStore(irr_dst, id.xy, vec4f(e, 1.0));
}
