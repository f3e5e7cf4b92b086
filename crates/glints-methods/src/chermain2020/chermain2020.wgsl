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

// The uncached dictionary cells of pyramid level k, from cell `i_start` of row `j_start` on
// (`count` cells of the level visited before it), for one light: sum of EWA weight x
// dictionary SDF (Alg. 2's sum without the normalization, which the caller applies).
fn ch20_rest_level(p: Chermain2020Params, px: Chermain2020Pixel, k: u32, st: vec2f, j_start: i32, i_start: i32, count_start: u32) -> f32 {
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
            sum += w * ch20_cell_dict(st, ch20_cell_rotation(hv, ld));
        }
    }
    return sum;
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
    // The pixel's light-independent cell data, at its first light that gets here.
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
            ab.x += bitcast<f32>(e.x) * ch20_cell_dict(lt.st, e.yzw);
        }
        let cache = ch20_cache;
        if cache.rest_level != CH20_NO_REST {
            let k0 = u32(floor(px.lod));
            let slot = min(cache.rest_level - k0, 1u);
            ab.x += cache.level_scale[slot] * ch20_rest_level(p, px, cache.rest_level, lt.st, cache.rest_j, cache.rest_i, cache.rest_count);
            // The cache filled in the first level: all of the second one, if blended in.
            if slot == 0u && px.lod - floor(px.lod) > 0.0 {
                ab.x += cache.level_scale.y * ch20_rest_level(p, px, k0 + 1u, lt.st, CH20_ROW_MIN, CH20_ROW_MIN, 0u);
            }
        }
    }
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
