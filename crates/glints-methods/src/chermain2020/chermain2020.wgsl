// chermain2020, part 2 of 2 (after cells.wgsl): the dictionary binding, its reads and the
// method's eval.

@group(1) @binding(2) var chermain2020_dict: texture_2d<f32>;

// One dictionary marginal at texel coordinate f in [0, 63) of dictionary row `row`: linear
// interpolation between stored values floor(f) and floor(f) + 1, both in one read of the packed
// texel floor(f) / 2 (.xy for even floor(f), .yz for odd; see the dictionary layout above).
fn ch20_marginal(row: u32, f: f32) -> f32 {
    let i0 = u32(f);
    let w = f - f32(i0);
    let t = textureLoad(chermain2020_dict, vec2i(i32(i0 >> 1u), i32(row)), 0);
    let odd = (i0 & 1u) != 0u;
    return mix(select(t.x, t.y, odd), select(t.y, t.z, odd), w);
}

// The light-dependent part of a dictionary cell: the rotated slope (eq. 11, Alg. 3 line 16:
// P22_alpha(s) = P22_dict(R (s alpha_dict / alpha)) alpha_dict^2 / (ax ay), the last factor the
// caller's) and the product of the two marginals read there (Alg. 3 lines 17-18).
fn ch20_cell_dict(st: vec2f, rot: vec3u) -> f32 {
    let c = bitcast<f32>(rot.x);
    let sn = bitcast<f32>(rot.y);
    let fx = abs(c * st.x + sn * st.y);
    let fy = abs(-sn * st.x + c * st.y);
    // Beyond 4 sigma of the dictionary's target the marginals are stored as zero; testing both
    // before any texture read skips the reads of cells whose y marginal is out of range.
    if !(fx < CH20_LAST_TEXEL) || !(fy < CH20_LAST_TEXEL) {
        return 0.0;
    }
    let pxm = ch20_marginal(rot.z & 0xffffu, fx);
    if pxm <= 0.0 {
        return 0.0;
    }
    return pxm * ch20_marginal(rot.z >> 16u, fy);
}

// Area lights (issue 20): a dictionary cell's SDF averaged over a square window of half-width
// hw texels around st, aligned with the cell's rotated frame (the light's half-vector region,
// a cap, is about rotation-invariant). The cell's SDF is a product of two 1D marginals, so its
// window average is the product of the marginals' window averages: each by the midpoint rule
// with n = clamp(ceil(hw), 1, CH20_AREA_TAPS) taps (at most 2 texels apart up to hw = 4; wider
// windows are sampled more coarsely, which keeps the expectation (the marginals average to the
// smooth Beckmann marginal, which is smooth on the scale of 8 texels: its std is 15.75
// texels) and raises the variance). hw <= 1: one tap, exactly ch20_cell_dict.
const CH20_AREA_TAPS: u32 = 4u;

fn ch20_cell_dict_w(st: vec2f, rot: vec3u, hw: f32) -> f32 {
    if !(hw > 1.0) {
        return ch20_cell_dict(st, rot);
    }
    let c = bitcast<f32>(rot.x);
    let sn = bitcast<f32>(rot.y);
    let gx = c * st.x + sn * st.y;
    let gy = -sn * st.x + c * st.y;
    // Every tap beyond the last texel on one axis: the window's average is 0.
    if !(abs(gx) - hw < CH20_LAST_TEXEL) || !(abs(gy) - hw < CH20_LAST_TEXEL) {
        return 0.0;
    }
    let n = min(u32(ceil(hw)), CH20_AREA_TAPS);
    let step = 2.0 * hw / f32(n);
    var sx = 0.0;
    for (var i = 0u; i < n; i++) {
        let f = abs(gx - hw + (f32(i) + 0.5) * step);
        if f < CH20_LAST_TEXEL {
            sx += ch20_marginal(rot.z & 0xffffu, f);
        }
    }
    if !(sx > 0.0) {
        return 0.0;
    }
    var sy = 0.0;
    for (var i = 0u; i < n; i++) {
        let f = abs(gy - hw + (f32(i) + 0.5) * step);
        if f < CH20_LAST_TEXEL {
            sy += ch20_marginal(rot.z >> 16u, f);
        }
    }
    return sx * sy / f32(n * n);
}

// The uncached dictionary cells of pyramid level k, from cell `i_start` of row `j_start` on
// (`count` cells of the level visited before it), for one light: sum of EWA weight x
// dictionary SDF (Alg. 2's sum without the normalization, which the caller applies).
fn ch20_rest_level(p: Chermain2020Params, px: Chermain2020Pixel, k: u32, st: vec2f, hw: f32, j_start: i32, i_start: i32, count_start: u32) -> f32 {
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
            sum += w * ch20_cell_dict_w(st, ch20_cell_rotation(hv, ld), hw);
        }
    }
    return sum;
}

// The footprint's SDF for one light as (a, b) of Ch20Cache.beckmann (Alg. 1 lines 6-8): b,
// the weight of the top-level (analytic Beckmann) cells, from the cache; a, the dictionary
// cells' weight x SDF, from the cell cache and, past it, per light; each dictionary SDF read
// at lt.st, or averaged over a window of half-width hw texels around it (ch20_cell_dict_w).
// Fills the pixel's cache at its first call.
fn ch20_sdf_ab(p: Chermain2020Params, px: Chermain2020Pixel, lt: Ch20Light, hw: f32) -> vec2f {
    if !ch20_cache.ready {
        ch20_fill(p, px);
    }
    // Blend of the two levels around the footprint's LOD (Alg. 1 lines 6-8) as the (a, b) of
    // Ch20Cache.beckmann: b from the cache; a sums the dictionary cells' weight x SDF, from the
    // cell cache and, past it, per light.
    var ab = vec2f(0.0, ch20_cache.beckmann);
    // Exact skip: beyond the dictionary's range for every rotation (see Ch20Light.far), every
    // dictionary cell's SDF is 0.
    if !lt.far {
        for (var c = 0u; c < ch20_cache.n_cells; c++) {
            let e = ch20_cells[min(c, CH20_CACHE_CELLS - 1u)];
            ab.x += bitcast<f32>(e.x) * ch20_cell_dict_w(lt.st, e.yzw, hw);
        }
        let cache = ch20_cache;
        if cache.rest_level != CH20_NO_REST {
            let k0 = u32(floor(px.lod));
            let slot = min(cache.rest_level - k0, 1u);
            ab.x += cache.level_scale[slot] * ch20_rest_level(p, px, cache.rest_level, lt.st, hw, cache.rest_j, cache.rest_i, cache.rest_count);
            // The cache filled in the first level: all of the second one, if blended in.
            if slot == 0u && px.lod - floor(px.lod) > 0.0 {
                ab.x += cache.level_scale.y * ch20_rest_level(p, px, k0 + 1u, lt.st, hw, CH20_ROW_MIN, CH20_ROW_MIN, 0u);
            }
        }
    }
    return ab;
}

fn chermain2020_eval(p: Chermain2020Params, px: Chermain2020Pixel, m: Material, wi: vec3f, wo: vec3f) -> vec3f {
    if wi.z <= 0.0 || wo.z <= 0.0 {
        return vec3f(0.0);
    }
    let alpha = px.alpha;
    if px.mode == CH20_MODE_SMOOTH {
        return microfacet_specular_cos(wi, wo, alpha, NDF_BECKMANN, px.f0) * px.smooth_scale;
    }
    // Half vector and its slope (eq. 1, Alg. 1 lines 1-2).
    let h = normalize(wi + wo);
    if !(h.z > 1e-4) || dot(wi, h) <= 0.0 || dot(wo, h) <= 0.0 {
        return vec3f(0.0);
    }
    let slope = -h.xy / h.z;
    let lt = ch20_light(p, alpha, slope);
    // The pixel's light-independent cell data are filled at its first light that gets here.
    let ab = ch20_sdf_ab(p, px, lt, 0.0);
    // Exact skip: a zero SDF gives a zero BRDF (the select below would return 0 too).
    if !(ab.x > 0.0 || ab.y > 0.0) {
        return vec3f(0.0);
    }
    // The per-cell factors, once per light: the dictionary's scale (eq. 11) and the analytic SDF
    // of the top-level cells.
    var p22 = ab.x * (p.dict_alpha * p.dict_alpha / (alpha.x * alpha.y));
    if ab.y > 0.0 {
        p22 += ab.y * ch20_p22_beckmann(slope, alpha);
    }
    // NDF from the SDF (eq. 6): D = P22 / cos^4; Cook-Torrance with Beckmann masking (eq. 14).
    let c2 = h.z * h.z;
    let d = p22 / (c2 * c2);
    let g = smith_g2(wi, wo, alpha, NDF_BECKMANN);
    let f = fresnel_schlick(px.f0, dot(wi, h));
    let r = f * (d * g / (4.0 * max(wo.z, COS_EPS)));
    // Never NaN, Inf or negative.
    return select(vec3f(0.0), r, (r >= vec3f(0.0)) & (r < vec3f(1e30)));
}

// ---------------------------------------------------------------------------------------
// Area lights (issue 20): the probability of the cells' microfacet normals falling in the
// light's half-vector region H (Kneiphof & Klein 2024's idea on this method's SDFs; our own
// formulation). Each cell's P22 is integrated over H's extent in slope space instead of being
// read at one slope:
//  * H at the representative direction ω (half vector h, slope s = -h.xy / h.z) has the solid
//    angle Ω_h = Ω / (4 ω·h) and, in slope space (ds = dω_h / cos³θh), the area
//    A_s = Ω_h / cos³θh; it is replaced by the square of that area centred on s, half-width
//    hw_s = sqrt(A_s) / 2 (in dictionary texels hw = hw_s (α_dict / α) 63 / X, isotropic: the
//    geometric mean over the axes of an anisotropic α);
//  * each dictionary cell's SDF is averaged over the square in its rotated frame
//    (ch20_cell_dict_w), the top-level cells' analytic Beckmann SDF over the axis-aligned square
//    in closed form (ch20_p22_beckmann_box, erf); the sum P̄22 is the footprint's SDF averaged
//    over H;
//  * the value is I × P̄22 / P̄22_beckmann, I = ∫ f_s cos dω over the light (LTC,
//    area_smooth_specular) and P̄22_beckmann the smooth SDF's average over the same square:
//    the glints' ratio to the smooth lobe over the region, whose expectation is the relative
//    area (as for a point light), times the smooth integral.
// As the light shrinks the window closes (hw <= 1 texel: the point read, exactly), the ratio is
// the point eval's P22 / P22_beckmann at s, and I → the point eval's smooth value × Ω: the
// point-light image. Larger lights average more of each cell's marginals: more cells reflect,
// each less, converging to I. The window's midpoint taps (CH20_AREA_TAPS) step from one to two
// at hw = 1 texel: a small jump of the glints (not of the expectation) as a light grows there.

// The Beckmann SDF (ch20_p22_beckmann) averaged over the square |x - s.x|, |y - s.y| <= hw_s:
// per axis (erf((s + hw)/a) - erf((s - hw)/a)) / (4 hw), from erfc on the side away from 0 so
// that tails do not cancel in f32.
fn ch20_erfc_pos(x: f32) -> f32 {
    // Abramowitz & Stegun 7.1.26 for x >= 0 (the constants of erf_approx): t poly(t) exp(-x²).
    let t = 1.0 / (1.0 + 0.3275911 * x);
    let poly = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
    return poly * exp(-x * x);
}

fn ch20_erf_diff(hi: f32, lo: f32) -> f32 {
    if lo >= 0.0 { return ch20_erfc_pos(lo) - ch20_erfc_pos(hi); }
    if hi <= 0.0 { return ch20_erfc_pos(-hi) - ch20_erfc_pos(-lo); }
    return 2.0 - ch20_erfc_pos(hi) - ch20_erfc_pos(-lo);
}

fn ch20_p22_beckmann_box(slope: vec2f, alpha: vec2f, hw_s: f32) -> f32 {
    let ex = ch20_erf_diff((slope.x + hw_s) / alpha.x, (slope.x - hw_s) / alpha.x);
    let ey = ch20_erf_diff((slope.y + hw_s) / alpha.y, (slope.y - hw_s) / alpha.y);
    return max(ex, 0.0) * max(ey, 0.0) / (16.0 * hw_s * hw_s);
}

fn chermain2020_eval_area(p: Chermain2020Params, px: Chermain2020Pixel, m: Material, light: AreaLight, wo: vec3f) -> vec3f {
    let alpha = px.alpha;
    let smooth_i = area_smooth_specular(light, wo, alpha, NDF_BECKMANN, px.f0);
    if m.glints == 0u || px.mode == CH20_MODE_SMOOTH {
        return smooth_i * px.smooth_scale;
    }
    if wo.z <= 0.0 { return vec3f(0.0); }
    let omega = area_solid_angle(light);
    if !(omega > 0.0) { return vec3f(0.0); }
    let w = area_representative_dir(light, wo, alpha);
    if w.z <= 0.0 { return smooth_i * px.smooth_scale; }
    let h = normalize(w + wo);
    let wh = dot(w, h);
    if !(h.z > 1e-4) || wh <= 0.0 { return smooth_i * px.smooth_scale; }
    let slope = -h.xy / h.z;
    let x_max = 4.0 * p.dict_alpha / CH20_SQRT2;
    // Half-width of the region's square in slope units and in dictionary texels.
    let hw_s = 0.5 * sqrt(omega / (4.0 * wh * h.z * h.z * h.z));
    let hw = hw_s * (p.dict_alpha / sqrt(alpha.x * alpha.y)) * (CH20_LAST_TEXEL / x_max);
    if !(hw > 1.0) {
        // The window within one texel: the point read (cap approximation, exactly the point
        // light as the light shrinks).
        return chermain2020_eval(p, px, m, w, wo) * omega;
    }
    var lt = ch20_light(p, alpha, slope);
    // Exact skip with the window: every tap of the larger rotated axis beyond the last texel.
    lt.far = length(lt.st) >= CH20_SQRT2 * (CH20_LAST_TEXEL / 0.99 + hw);
    let ab = ch20_sdf_ab(p, px, lt, hw);
    if !(ab.x > 0.0 || ab.y > 0.0) {
        return vec3f(0.0);
    }
    let beck = ch20_p22_beckmann_box(slope, alpha, hw_s);
    if !(beck > 1e-30) {
        return vec3f(0.0);
    }
    let p22 = ab.x * (p.dict_alpha * p.dict_alpha / (alpha.x * alpha.y)) + ab.y * beck;
    let r = smooth_i * (p22 / beck);
    return select(vec3f(0.0), r, (r >= vec3f(0.0)) & (r < vec3f(1e30)));
}
