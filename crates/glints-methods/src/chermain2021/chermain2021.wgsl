// chermain2021 — X. Chermain, S. Lucas, B. Sauvage, J.-M. Dischler, C. Dachsbacher, "Real-Time
// Geometric Glint Anti-Aliasing with Normal Map Filtering", Proc. ACM Comput. Graph. Interact.
// Tech. 4(1), 2021 (I3D 2021), doi 10.1145/3451257. "§" and "eq." below are that paper's.
//
// chermain2020's procedural glinty BRDF (composed before this file: chermain2020/cells.wgsl, the
// cell pyramid, hashes, density randomization and the per-pixel cell cache, whose functions are
// called here with a Chermain2020Params built from this method's parameters), changed in two ways:
//
// 1. Geometric glint anti-aliasing (GGAA, §4). On a curved surface the tangent frame turns over
//    the pixel, so the half vector's slope sweeps a small region of slope space; the pixel's true
//    value is the cells' slope distributions averaged over that region. chermain2020 reads them
//    at one slope, so each glint (a dictionary lobe of width 0.02 in slope) blinks on and off as
//    the object or the camera moves. Here every 1D marginal is read from a MIP map of itself
//    (dict.rs: box-filtered levels of 1, 2, ... 64 texels), at the level whose texels are as wide
//    as the slope footprint along that marginal's axis, with linear blending between levels:
//    trilinear filtering done by hand with textureLoad (the paper uses the hardware's textureGrad
//    on a 1D texture array; a sampler would be the only filtering resource of the library).
//    The slope footprint comes from GlintSurface.dn, the unit normal's screen derivatives in the
//    tangent frame: a world-fixed half vector h has, in a frame turned by dn, the slope change
//    ds = dn + s (s . dn) (s = -h.xy / h.z; first order, no twist about the normal; the change
//    of wi and wo across the pixel is not included, see the README's deviations).
// 2. The slope correlation factor (§5, eq. 18): the slope distribution is the dictionary's
//    isotropic one under a linear map M (P22(s) = P22_dict(M^-1 s) det M^-1, eq. 15), and M^-1 is
//    upper triangular with the correlation rho of the target's slope covariance, so that the
//    method converges to anisotropic Beckmann NDFs whose axes are not the surface's:
//    M^-1 s = alpha_dict (((s.x - rho (ax / ay) s.y) / sqrt(1 - rho^2)) / ax, s.y / ay).
//    rho = 0 is chermain2020's diagonal map.
//
// With GlintSurface.dn = 0 (a flat surface), kernel_size 0, or slope footprints below one texel,
// and rho = 0, every value equals chermain2020's (same cells, same reads: MIP level 0 is its
// dictionary bit for bit); a test checks it.
//
// Dictionary (group 1, binding 2; dict.rs): Rgba32Float, 68 x 3072: row `level * 192 +
// marginal`; MIP level k of the row at texels ch21_mip(k).x .., texel j holding its values
// 2j .. 2j+3; level k's value i is the density at slope i 2^k X / 63 (X = 4 alpha_dict / sqrt 2).

struct Chermain2021Params {
    log_density: f32,
    levels: u32,
    max_anisotropy: f32,
    relative_area: f32,
    dict_alpha: f32,
    density_randomization: f32,
    kernel_size: f32,
    slope_correlation: f32,
}

@group(1) @binding(2) var chermain2021_dict: texture_2d<f32>;

// Highest MIP level (dict.rs MIP_LEVELS - 1): a box of 64 texels, wider than the marginal.
const CH21_MIP_TOP: f32 = 6.0;
// |rho| is clamped below 1 (the map M^-1 divides by sqrt(1 - rho^2)); the authors clamp to 0.99.
const CH21_RHO_MAX: f32 = 0.99;

struct Chermain2021Pixel {
    // chermain2020's pixel (footprint, LOD, mode, roughness, F0).
    base: Chermain2020Pixel,
    // GlintSurface.dn times kernel_size: the slope footprint's source (0: no filtering).
    dn: vec4f,
    // Slope correlation rho and the two constants of M^-1 (header, item 2): rho ax / ay and
    // 1 / sqrt(1 - rho^2).
    rho: f32,
    corr: vec2f,
}

fn ch21_base(p: Chermain2021Params) -> Chermain2020Params {
    return Chermain2020Params(p.log_density, p.levels, p.max_anisotropy, p.relative_area, p.dict_alpha, p.density_randomization, 0u, 0u);
}

// LEAN-filtered normal maps (§6; Olano & Baker 2010): the normal map's slope covariance over
// the pixel (GlintSurface.slope_cov: var_x, var_y, cov_xy) added to the material's. A Beckmann
// distribution of roughness alpha has slope variance alpha^2 / 2 per axis, and rho is the
// correlation of the two slopes, so the material's covariance is
// (ax^2 / 2, ay^2 / 2, rho ax ay / 2); the sum converts back to alpha = sqrt(2 var) per axis
// (clamped to the material range [1e-3, 1]) and rho = cov / sqrt(var_x var_y) (clamped to
// +-CH21_RHO_MAX). The glints, the analytic top levels, the smooth lobe and the Smith term all
// use the result, so the glints converge to the filtered lobe. Returns (alpha_x, alpha_y, rho).
fn ch21_lean(alpha: vec2f, rho: f32, cov: vec3f) -> vec3f {
    // Hostile input: non-finite or negative variances count as none, |cov| <= sqrt(vx vy).
    let ok = all(abs(cov) < vec3f(1e30));
    let v = select(vec2f(0.0), max(cov.xy, vec2f(0.0)), ok);
    let cmax = sqrt(v.x * v.y);
    let c = select(0.0, clamp(cov.z, -cmax, cmax), ok);
    let vx = 0.5 * alpha.x * alpha.x + v.x;
    let vy = 0.5 * alpha.y * alpha.y + v.y;
    let cxy = 0.5 * rho * alpha.x * alpha.y + c;
    let a = clamp(sqrt(2.0 * vec2f(vx, vy)), vec2f(1e-3), vec2f(1.0));
    let r = clamp(cxy / sqrt(vx * vy), -CH21_RHO_MAX, CH21_RHO_MAX);
    return vec3f(a, select(0.0, r, r == r));
}

fn chermain2021_prepare(p: Chermain2021Params, s: GlintSurface, m: Material) -> Chermain2021Pixel {
    var px: Chermain2021Pixel;
    // NaN fails both comparisons of clamp's select: 0.
    var rho = select(0.0, clamp(p.slope_correlation, -CH21_RHO_MAX, CH21_RHO_MAX), abs(p.slope_correlation) < 2.0);
    var mat = m;
    // Without a normal map (slope_cov = 0) this is skipped and every value is as before.
    if any(s.slope_cov != vec3f(0.0)) {
        let lean = ch21_lean(ch20_alpha(m), rho, s.slope_cov);
        mat.alpha = lean.xy;
        rho = lean.z;
    }
    px.base = chermain2020_prepare(ch21_base(p), s, mat);
    px.rho = rho;
    let a = px.base.alpha;
    px.corr = vec2f(rho * a.x / a.y, 1.0 / sqrt(1.0 - rho * rho));
    // Non-finite curvature or kernel (0 x inf): no filtering.
    let dn = s.dn * max(p.kernel_size, 0.0);
    px.dn = select(vec4f(0.0), dn, abs(dn) < vec4f(1e30));
    return px;
}

// The decorrelating part of M^-1 (header, item 2): exactly the identity for rho = 0
// (x - 0 y = x, times 1), so that ch20_light then scales it as chermain2020 does.
fn ch21_decorrelate(px: Chermain2021Pixel, s: vec2f) -> vec2f {
    return vec2f((s.x - px.corr.x * s.y) * px.corr.y, s.y);
}

// Correlated anisotropic Beckmann SDF (paper eq. 16 with sigma = alpha / sqrt 2):
// exp(-(tx^2 - 2 rho tx ty + ty^2) / (1 - rho^2)) / (pi ax ay sqrt(1 - rho^2)), t = s / alpha.
fn ch21_p22_beckmann(px: Chermain2021Pixel, slope: vec2f, alpha: vec2f) -> f32 {
    if px.rho == 0.0 {
        return ch20_p22_beckmann(slope, alpha);
    }
    let t = slope / alpha;
    let q2 = 1.0 - px.rho * px.rho;
    return exp(-(t.x * t.x - 2.0 * px.rho * t.x * t.y + t.y * t.y) / q2) * px.corr.y / (PI * alpha.x * alpha.y);
}

// Smith Lambda of the correlated Beckmann distribution: the Beckmann one (Walter 2007 eq. 27)
// with alpha projected on w's azimuth, alpha_phi^2 = ax^2 cx^2 + 2 rho ax ay cx cy + ay^2 cy^2
// (twice the slope variance along that azimuth; Heitz 2014 eq. 80 with the covariance term).
fn ch21_lambda(w: vec3f, alpha: vec2f, rho: f32) -> f32 {
    let sx = w.x * alpha.x;
    let sy = w.y * alpha.y;
    let at = sqrt(max(sx * sx + 2.0 * rho * sx * sy + sy * sy, 0.0)) / max(abs(w.z), COS_EPS);
    if at < 1e-6 { return 0.0; }
    let a = 1.0 / at;
    return max(0.5 * (erf_approx(a) - 1.0) + exp(-a * a) / (2.0 * a * 1.7724538509055159), 0.0);
}

fn ch21_g2(px: Chermain2021Pixel, wi: vec3f, wo: vec3f, alpha: vec2f) -> f32 {
    if px.rho == 0.0 {
        return smith_g2(wi, wo, alpha, NDF_BECKMANN);
    }
    return 1.0 / (1.0 + ch21_lambda(wi, alpha, px.rho) + ch21_lambda(wo, alpha, px.rho));
}

// The smooth lobe: Cook-Torrance with the correlated Beckmann NDF (rho = 0: chermain2020's).
fn ch21_smooth(px: Chermain2021Pixel, wi: vec3f, wo: vec3f) -> vec3f {
    let alpha = px.base.alpha;
    if px.rho == 0.0 {
        return microfacet_specular_cos(wi, wo, alpha, NDF_BECKMANN, px.base.f0);
    }
    let h = normalize(wi + wo);
    if !(h.z > 0.0) {
        return vec3f(0.0);
    }
    let c2 = h.z * h.z;
    let d = ch21_p22_beckmann(px, -h.xy / h.z, alpha) / (c2 * c2);
    let f = fresnel_schlick(px.base.f0, dot(wi, h));
    return f * (d * ch21_g2(px, wi, wo, alpha) / (4.0 * max(wo.z, COS_EPS)));
}

// MIP level k of a row (dict.rs MIP_OFFSETS, MIP_COUNTS): (first texel, values before the first 0).
fn ch21_mip(k: u32) -> vec2u {
    switch k {
        case 0u: { return vec2u(0u, 63u); }
        case 1u: { return vec2u(32u, 32u); }
        case 2u: { return vec2u(48u, 17u); }
        case 3u: { return vec2u(57u, 9u); }
        case 4u: { return vec2u(62u, 5u); }
        case 5u: { return vec2u(65u, 3u); }
        default: { return vec2u(67u, 2u); }
    }
}

// MIP level (continuous, 0 .. CH21_MIP_TOP) for a slope footprint `w` level-0 texels wide: the
// level whose texels are w wide (textureGrad's rule); 0 below one texel (magnification).
fn ch21_lod(w: f32) -> f32 {
    let l = log2(w);
    return select(0.0, clamp(l, 0.0, CH21_MIP_TOP), l > 0.0);
}

// Level-0 texel coordinate from which the marginal read at LOD `lod` is 0: that of the coarser
// of the two levels blended (level k's values reach N_k 2^k texels).
fn ch21_reach(lod: f32) -> f32 {
    let k0 = u32(lod);
    let k = select(k0, k0 + 1u, lod > f32(k0));
    return f32(ch21_mip(k).y << k);
}

// Level k of a marginal at level-0 texel coordinate f >= 0: coordinate f / 2^k in that level,
// linear between its values, both in one read of the packed texel (.xy or .yz); 0 from N_k on.
fn ch21_mip_read(row: u32, f: f32, k: u32) -> f32 {
    let mip = ch21_mip(k);
    let g = ldexp(f, -i32(k));
    if !(g < f32(mip.y)) {
        return 0.0;
    }
    let i0 = u32(g);
    let w = g - f32(i0);
    let t = textureLoad(chermain2021_dict, vec2i(i32(mip.x + (i0 >> 1u)), i32(row)), 0);
    let odd = (i0 & 1u) != 0u;
    return mix(select(t.x, t.y, odd), select(t.y, t.z, odd), w);
}

// A marginal filtered at LOD `lod`: levels floor(lod) and floor(lod) + 1 blended linearly (one
// read at an integer LOD, e.g. the unfiltered level 0).
fn ch21_marginal(row: u32, f: f32, lod: f32) -> f32 {
    let k = u32(lod);
    let t = lod - f32(k);
    let v = ch21_mip_read(row, f, k);
    if t > 0.0 {
        return mix(v, ch21_mip_read(row, f, k + 1u), t);
    }
    return v;
}

// One dictionary cell for one light (chermain2020's ch20_cell_dict plus GGAA): `st` the half
// vector's slope in dictionary texels before the cell's rotation, `gx`, `gy` its screen
// derivatives in the same units. Each marginal's filter width is the larger of the two
// derivatives along its axis after the cell's rotation (the 1D textureGrad rule, §4.2).
// `filtered` false (no slope footprint: a flat surface or kernel 0): LOD 0 without computing it.
fn ch21_cell_dict(st: vec2f, gx: vec2f, gy: vec2f, filtered: bool, rot: vec3u) -> f32 {
    let c = bitcast<f32>(rot.x);
    let sn = bitcast<f32>(rot.y);
    let fx = abs(c * st.x + sn * st.y);
    let fy = abs(-sn * st.x + c * st.y);
    var lx = 0.0;
    var ly = 0.0;
    if filtered {
        lx = ch21_lod(max(abs(c * gx.x + sn * gx.y), abs(c * gy.x + sn * gy.y)));
        ly = ch21_lod(max(abs(-sn * gx.x + c * gx.y), abs(-sn * gy.x + c * gy.y)));
    }
    // Both range tests before any read (as chermain2020).
    if !(fx < ch21_reach(lx)) || !(fy < ch21_reach(ly)) {
        return 0.0;
    }
    let pxm = ch21_marginal(rot.z & 0xffffu, fx, lx);
    if pxm <= 0.0 {
        return 0.0;
    }
    return pxm * ch21_marginal(rot.z >> 16u, fy, ly);
}

// chermain2020's ch20_rest_level (the cells beyond the cache, per light) with ch21_cell_dict.
fn ch21_rest_level(p: Chermain2020Params, px: Chermain2020Pixel, k: u32, st: vec2f, gx: vec2f, gy: vec2f, filtered: bool, j_start: i32, i_start: i32, count_start: u32) -> f32 {
    let lv = ch20_level(p, px.uv, px.cov, k);
    let nl = f32(ch20_levels(p));
    var sum = 0.0;
    var count = count_start;
    for (var j = max(j_start, lv.j0); j <= lv.j1; j++) {
        let span = ch20_row(lv, j);
        var i = span.x;
        if j == j_start {
            i = max(i, i_start);
        }
        for (; i <= span.y; i++) {
            if count >= CH20_MAX_CELLS {
                break;
            }
            count++;
            let w = ch20_ewa(lv, i, j);
            if !(w > 0.0) {
                continue;
            }
            let hv = ch20_cell_hash(px.seed, lv.scale, i, j);
            if u32_to_unit(hv.x) >= p.relative_area {
                continue;
            }
            let ld = ch20_cell_ld(p, hv, lv.l_mean);
            if ld >= nl {
                continue;
            }
            sum += w * ch21_cell_dict(st, gx, gy, filtered, ch20_cell_rotation(hv, ld));
        }
    }
    return sum;
}

fn chermain2021_eval(p: Chermain2021Params, px: Chermain2021Pixel, m: Material, wi: vec3f, wo: vec3f) -> vec3f {
    if wi.z <= 0.0 || wo.z <= 0.0 {
        return vec3f(0.0);
    }
    let b = px.base;
    let alpha = b.alpha;
    if b.mode == CH20_MODE_SMOOTH {
        return ch21_smooth(px, wi, wo) * b.smooth_scale;
    }
    let h = normalize(wi + wo);
    if !(h.z > 1e-4) || dot(wi, h) <= 0.0 || dot(wo, h) <= 0.0 {
        return vec3f(0.0);
    }
    let slope = -h.xy / h.z;
    let p20 = ch21_base(p);
    // The slope in dictionary texels (eq. 18 and chermain2020's scaling) and, through the same
    // linear map, its screen derivatives: the slope footprint of GGAA (header, item 1).
    let st = ch20_light(p20, alpha, ch21_decorrelate(px, slope)).st;
    let gx = ch20_light(p20, alpha, ch21_decorrelate(px, px.dn.xy + slope * dot(slope, px.dn.xy))).st;
    let gy = ch20_light(p20, alpha, ch21_decorrelate(px, px.dn.zw + slope * dot(slope, px.dn.zw))).st;
    // Exact skip, as chermain2020's `far`, for the widest filter any cell can use: a rotation
    // keeps lengths, so no cell's footprint along an axis exceeds max(|gx|, |gy|).
    let filtered = any(gx != vec2f(0.0)) || any(gy != vec2f(0.0));
    let reach = ch21_reach(ch21_lod(max(length(gx), length(gy))));
    let far = dot(st, st) >= (2.0 / (0.99 * 0.99)) * reach * reach;
    if !ch20_cache.ready {
        ch20_fill(p20, b);
    }
    var ab = vec2f(0.0, ch20_cache.beckmann);
    if !far {
        for (var c = 0u; c < ch20_cache.n_cells; c++) {
            let e = ch20_cells[min(c, CH20_CACHE_CELLS - 1u)];
            ab.x += bitcast<f32>(e.x) * ch21_cell_dict(st, gx, gy, filtered, e.yzw);
        }
        let cache = ch20_cache;
        if cache.rest_level != CH20_NO_REST {
            let k0 = u32(floor(b.lod));
            let slot = min(cache.rest_level - k0, 1u);
            ab.x += cache.level_scale[slot] * ch21_rest_level(p20, b, cache.rest_level, st, gx, gy, filtered, cache.rest_j, cache.rest_i, cache.rest_count);
            if slot == 0u && b.lod - floor(b.lod) > 0.0 {
                ab.x += cache.level_scale.y * ch21_rest_level(p20, b, k0 + 1u, st, gx, gy, filtered, CH20_ROW_MIN, CH20_ROW_MIN, 0u);
            }
        }
    }
    if !(ab.x > 0.0 || ab.y > 0.0) {
        return vec3f(0.0);
    }
    // det M^-1 (eq. 15): chermain2020's alpha_dict^2 / (ax ay), times 1 / sqrt(1 - rho^2).
    var p22 = ab.x * (p.dict_alpha * p.dict_alpha / (alpha.x * alpha.y)) * px.corr.y;
    if ab.y > 0.0 {
        p22 += ab.y * ch21_p22_beckmann(px, slope, alpha);
    }
    let c2 = h.z * h.z;
    let d = p22 / (c2 * c2);
    let g = ch21_g2(px, wi, wo, alpha);
    let f = fresnel_schlick(b.f0, dot(wi, h));
    let r = f * (d * g / (4.0 * max(wo.z, COS_EPS)));
    return select(vec3f(0.0), r, (r >= vec3f(0.0)) & (r < vec3f(1e30)));
}
