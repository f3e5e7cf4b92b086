// kica2024 — the thesis's own method, "Wang–Bowles Enhanced" (R. Kica, master's thesis,
// Comenius University Bratislava 2024, section 3.4; appendix A is its HLSL; appendix D its values).
// Built on wang2016 (this module is perlin.wgsl + wang2016.wgsl + this file, and reuses
// wang2016_band / wang2016_cell / wang2016_sparkle).
//
// What it computes (section 3.4.1, the four additions to Wang & Bowles):
//  1. Several grids: grid_count jittered grids, each shifted by its own random offset, so denser
//     sparkles show no lattice pattern; the masks add up.
//  2. Scale levels: the sparkle's distance level is blended with the levels one below and one
//     above (-1/0/+1), with quadratic B-spline weights of the continuous level, which sum to 1
//     and are continuous as the level moves (off: wang2016's two-band blend).
//  3. Glint colour from the light: the sparkle term is white, so the renderer's light
//     irradiance gives it the light's colour (the base lobe keeps the material's F0).
//  4. Global roughness: a Ward anisotropic specular lobe (G. Ward, "Measuring and Modeling
//     Anisotropic Reflection", SIGGRAPH 1992, eq. 5a) with roughness (alpha_x, alpha_y) decides
//     where sparkles light up:
//       f_s cos_i = spec(wi, wo) + glitter_strength * mask * f_ward(wi, wo) cos_i,
//       f_ward = rho_s / (4 pi ax ay sqrt(cos_i cos_o)) exp(-((h.x/ax)^2 + (h.y/ay)^2) / h.z^2).
// The jitter noise (wang2016 step 3) is runtime Perlin or the precomputed 3D texture
// (noise.rs), selected by noise_source; the noise coordinate is noise_density * jitter_scale / 75
// per cell (the thesis: noise_density * level * grid centre * jitter scale, and its grid has
// 15 * density = 75 cells per unit of level-scaled position at the default density 5).
//
// Where appendix A differs from section 3.4 (we follow 3.4; also on README.md):
//  * it loops `for i = 1 ..= grid count`, i.e. grid_count + 1 grids; here grid_count grids;
//  * it SUMS the three scale levels (mean brightness triples with scales on); here they are blended;
//  * its Ward lobe has sqrt(rho_s cos_i / cos_o) cos_i / (4 pi ax ay): rho_s under the square
//    root and an extra cos_i; here Ward's rho_s / (4 pi ax ay sqrt(cos_i cos_o)) times one cos_i;
//    its exponent is -2 (t1^2 + t2^2) / (1 + h.n), here Ward's -(t1^2 + t2^2) / (h.n)^2;
//  * its grid offsets come from a sin-hash of floor(position.xy) (constant over each unit square
//    of object space); here one random shift per grid and material seed;
//  * it multiplies the Ward lobe by the base Lit specular (two lobes); here the base lobe is added.

struct Kica2024Params {
    glitter_strength: f32,
    anisotropy: u32,
    sparkle_size: f32,
    sparkle_density: f32,
    noise_density: f32,
    noise_amount: f32,
    view_amount: f32,
    roughness_x: f32,
    roughness_y: f32,
    grid_count: u32,
    jitter_scale: f32,
    scale_levels: u32,
    noise_source: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

struct Kica2024Pixel {
    f0: vec3f,
    // Sparkle mask summed over the grids (each blended over its levels), in [0, grid_count].
    mask: f32,
}

// The 3D noise texture (noise.rs): Perlin noise sampled at KICA2024_TEXELS_PER_UNIT texels per
// lattice unit, KICA2024_NOISE_SIZE texels per side, periodic. Each texel holds the 8 corners of
// its trilinear cell as snorm16 of value / KICA2024_NOISE_RANGE (word j = corners 2j, 2j + 1;
// corner k = dx + 2 dy + 4 dz), so a noise value is one textureLoad.
@group(1) @binding(2) var kica2024_noise: texture_3d<u32>;
const KICA2024_NOISE_SIZE: i32 = 64;
const KICA2024_TEXELS_PER_UNIT: f32 = 4.0;
const KICA2024_NOISE_RANGE: f32 = 1.25;
// Ward's specular albedo rho_s (the thesis's constant `ro`).
const KICA2024_RHO_S: f32 = 0.045;
// Cells per unit of the thesis's noise coordinate (15 * its default density 5, see above).
const KICA2024_NOISE_CELLS: f32 = 75.0;
const KICA2024_NOISE_RUNTIME: u32 = 0u;

// Trilinear interpolation of the periodic noise texture (textureLoad only: no sampler). One
// load per call: the texel of the cell's lower corner holds all 8 corners (noise.rs).
fn kica2024_noise_texture(u: vec3f) -> f32 {
    // Keep the coordinate small before wrapping: the texture's period is 16 lattice units.
    let period = f32(KICA2024_NOISE_SIZE) / KICA2024_TEXELS_PER_UNIT;
    let x = (u - floor(u / period) * period) * KICA2024_TEXELS_PER_UNIT;
    let c = floor(x);
    let f = x - c;
    // c is in [0, SIZE] (SIZE or -1 only by rounding); SIZE is a power of two, so the bitwise
    // and wraps it (two's complement: -1 & 63 = 63).
    let t = textureLoad(kica2024_noise, vec3i(c) & vec3i(KICA2024_NOISE_SIZE - 1), 0);
    let c0 = unpack2x16snorm(t.x); // corners (0,0,0), (1,0,0)
    let c1 = unpack2x16snorm(t.y); // (0,1,0), (1,1,0)
    let c2 = unpack2x16snorm(t.z); // (0,0,1), (1,0,1)
    let c3 = unpack2x16snorm(t.w); // (0,1,1), (1,1,1)
    // Along x for the four (y, z) edges, then y, then z.
    let ex = mix(vec4f(c0.x, c1.x, c2.x, c3.x), vec4f(c0.y, c1.y, c2.y, c3.y), f.x);
    let ey = mix(ex.xz, ex.yw, f.y);
    return KICA2024_NOISE_RANGE * mix(ey.x, ey.y, f.z);
}

fn kica2024_noise_at(p: Kica2024Params, u: vec3f) -> f32 {
    if p.noise_source == KICA2024_NOISE_RUNTIME { return perlin3(u); }
    return kica2024_noise_texture(u);
}

// Ward anisotropic lobe times cos_i (Ward 1992 eq. 5a), tangent frame.
fn kica2024_ward_cos(wi: vec3f, wo: vec3f, ax: f32, ay: f32) -> f32 {
    if wi.z <= 0.0 || wo.z <= 0.0 { return 0.0; }
    let h = normalize(wi + wo);
    let hz = max(h.z, COS_EPS);
    let t1 = h.x / ax;
    let t2 = h.y / ay;
    let e = min((t1 * t1 + t2 * t2) / (hz * hz), 80.0); // exp(-80) = 2e-35: zero for all purposes
    let ci = max(wi.z, COS_EPS);
    let co = max(wo.z, COS_EPS);
    return KICA2024_RHO_S / (4.0 * PI * ax * ay * sqrt(ci * co)) * exp(-e) * ci;
}

fn kica2024_prepare(p: Kica2024Params, s: GlintSurface, m: Material) -> Kica2024Pixel {
    var px: Kica2024Pixel;
    px.f0 = material_f0(m);
    px.mask = 0.0;
    if m.glints == 0u { return px; }
    let band = wang2016_band(s.view_dist);
    // Levels and weights: scales on = levels c-1, c, c+1 around the nearest level c with the
    // quadratic B-spline weights of t = L - c in [-0.5, 0.5); off = bands k, k+1 (wang2016).
    var lev0: f32;
    var w: vec3f;
    var n_lev: u32;
    if p.scale_levels != 0u {
        let l = band.x + band.y;
        let c = floor(l + 0.5);
        let t = l - c;
        lev0 = c - 1.0;
        w = vec3f(0.5 * (0.5 - t) * (0.5 - t), 0.75 - t * t, 0.5 * (0.5 + t) * (0.5 + t));
        n_lev = 3u;
    } else {
        lev0 = band.x;
        w = vec3f(1.0 - band.y, band.y, 0.0);
        n_lev = 2u;
    }
    let r2 = wang2016_r2(p.sparkle_size, p.sparkle_density);
    let fp = wang2016_footprint(s);
    let noise_scale = p.jitter_scale / KICA2024_NOISE_CELLS;
    let grids = clamp(p.grid_count, 1u, 10u);
    var mask = 0.0;
    for (var g = 0u; g < grids; g++) {
        for (var j = 0u; j < n_lev; j++) {
            let k = lev0 + f32(j);
            // Each grid's own random shift (addition 1), per material seed and level.
            let shift = wang2016_seed_shift(pcg(s.seed ^ (g * 0x9e3779b9u)), bitcast<u32>(i32(k)));
            let c = wang2016_cell(s.pos_obj, s.wo, k, p.sparkle_density, p.view_amount, shift, p.noise_density * noise_scale);
            mask += w[j] * wang2016_sparkle(c.local, kica2024_noise_at(p, c.noise_at), p.noise_amount, r2, fp, p.anisotropy != 0u);
        }
    }
    px.mask = clamp(mask, 0.0, f32(grids));
    return px;
}

fn kica2024_eval(p: Kica2024Params, px: Kica2024Pixel, m: Material, wi: vec3f, wo: vec3f) -> vec3f {
    let spec = microfacet_specular_cos(wi, wo, m.alpha, m.ndf, px.f0);
    let glint = p.glitter_strength * px.mask * kica2024_ward_cos(wi, wo, p.roughness_x, p.roughness_y);
    return spec + vec3f(glint);
}
