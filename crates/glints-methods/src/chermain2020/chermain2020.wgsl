// chermain2020 — X. Chermain, B. Sauvage, J.-M. Dischler, C. Dachsbacher, "Procedural Physically
// based BRDF for Real-Time Rendering of Glints", CGF 39(7) 2020. Equation and algorithm numbers
// below are the paper's ("Alg. 1" = BRDF evaluation, "Alg. 2" = SDF of one LOD over the pixel
// footprint, "Alg. 3" = SDF of one cell).
//
// The surface is tiled by a pyramid of square cells in UV: level k has 2^(L-1-k) cells per UV
// unit. Each cell holds a random slope distribution function (SDF) P22: the product of two 1D
// marginals picked from a precomputed dictionary (independently for x and y), rotated by a random
// angle, scaled from the dictionary's roughness to the material's, with as many microfacets as
// the log density puts in the cell. A pixel averages the cells under its footprint ellipse (EWA)
// at the two pyramid levels nearest its size. Averaged over many cells, the SDF is the Beckmann
// one of the same roughness, so the BRDF converges to the smooth Beckmann microfacet BRDF.
//
// Dictionary (group 1, binding 2; built by dict.rs): Rgba32Float, 32 x (16 * 192); row
// `level * 192 + marginal` holds 64 values, value i = density (1/slope) at slope i * X / 63,
// X = 4 dict_alpha / sqrt 2; texel j holds values 2j, 2j+1, 2j+2, 2j+3 (0 past value 63).

struct Chermain2020Params {
    log_density: f32,
    levels: u32,
    max_anisotropy: f32,
    relative_area: f32,
    dict_alpha: f32,
    density_randomization: f32,
    _pad0: u32,
    _pad1: u32,
}

@group(1) @binding(2) var chermain2020_dict: texture_2d<f32>;

// Marginals per level in the dictionary and texels per marginal (dict.rs N_MARGINALS, N_TEXELS).
const CH20_N_MARGINALS: u32 = 192u;
const CH20_LAST_TEXEL: f32 = 63.0;
// Levels stored in the dictionary; the `levels` parameter may use fewer.
const CH20_DICT_LEVELS: u32 = 16u;
// Hard bound on the cells visited per level (the anisotropy clamp keeps the ellipse below about
// pi * sqrt(5 (4 A^2 + 1)) cells, 112 for A = 8 and 224 for A = 16).
const CH20_MAX_CELLS: u32 = 256u;
// EWA weight exp(-b r^2) - exp(-b) inside the unit ellipse: pbrt-v3's Gaussian filter, b = 2.
const CH20_EWA_B: f32 = 2.0;
// 1 / ln 4: converts a natural-log microfacet count into a level (4^l microfacets at level l).
const CH20_INV_LN4: f32 = 0.7213475204444817;
// Density-randomization samples are truncated at this many standard deviations, so that whole
// levels can be proven to lie above the dictionary (and skipped) in prepare.
const CH20_Z_MAX: f32 = 4.0;
const CH20_SQRT2: f32 = 1.4142135623730951;

const CH20_MODE_SMOOTH: u32 = 0u;
const CH20_MODE_GLINTS: u32 = 1u;

struct Chermain2020Pixel {
    f0: vec3f,
    // CH20_MODE_SMOOTH: the smooth Beckmann BRDF times `smooth_scale`; CH20_MODE_GLINTS: the glint SDF.
    mode: u32,
    uv: vec2f,
    // Continuous pyramid level of the footprint (>= 0; Alg. 1 line 6).
    lod: f32,
    seed: u32,
    // Footprint covariance in UV^2 (xx, xy, yy), after the anisotropy clamp.
    cov: vec3f,
    smooth_scale: f32,
    // Beckmann roughness (the material's, ch20_alpha).
    alpha: vec2f,
}

// The Beckmann roughness the glints converge to is the material's (Material.alpha; the
// material's NDF selector does not apply: the dictionary's lobes are Beckmann by construction).
fn ch20_alpha(m: Material) -> vec2f {
    return max(m.alpha, vec2f(1e-3));
}

fn ch20_levels(p: Chermain2020Params) -> u32 {
    return clamp(p.levels, 1u, CH20_DICT_LEVELS);
}

// Finite and not absurdly large (also false for NaN, whose comparisons are all false).
fn ch20_ok(x: f32) -> bool {
    return abs(x) < 1e30;
}

fn chermain2020_prepare(p: Chermain2020Params, s: GlintSurface, m: Material) -> Chermain2020Pixel {
    var px: Chermain2020Pixel;
    px.f0 = material_f0(m);
    px.mode = CH20_MODE_SMOOTH;
    px.uv = s.uv;
    px.lod = 0.0;
    px.seed = s.seed;
    px.cov = vec3f(0.0);
    px.alpha = ch20_alpha(m);
    // Glints off (benchmark): the plain smooth Beckmann BRDF.
    px.smooth_scale = 1.0;
    if m.glints == 0u {
        return px;
    }
    // Without glinty cells the expected SDF is the Beckmann one times the relative area.
    px.smooth_scale = clamp(p.relative_area, 0.0, 1.0);

    // EWA footprint (Heckbert 1989 §3.5; Alg. 1 lines 3-5): the ellipse of the UV Jacobian, its
    // semi-axes and orientation (common/footprint.wgsl). Non-finite derivatives: smooth.
    let ja = s.duv_dx;
    let jb = s.duv_dy;
    if !(ch20_ok(ja.x) && ch20_ok(ja.y) && ch20_ok(jb.x) && ch20_ok(jb.y)) {
        return px;
    }
    let fp = footprint_axes(ja, jb, vec2f(1.0, 0.0));
    let major = fp.major;
    // A zero footprint has no cells to average: the smooth (expected) BRDF, as in the paper's demo.
    if !(major > 1e-20) {
        return px;
    }
    // Eccentricity clamp (Alg. 1 line 4): widen the minor axis to major / max_anisotropy, which
    // bounds the number of cells along the major axis and so the per-pixel work.
    let minor = max(fp.minor, major / max(p.max_anisotropy, 1.0));
    let e1 = fp.axis;
    let mj2 = major * major;
    let mn2 = minor * minor;
    px.cov = vec3f(mj2 * e1.x * e1.x + mn2 * e1.y * e1.y, (mj2 - mn2) * e1.x * e1.y, mj2 * e1.y * e1.y + mn2 * e1.x * e1.x);

    // LOD (Alg. 1 line 6): the level whose cells are as wide as the minor axis.
    let nl = ch20_levels(p);
    let lod = max(0.0, f32(nl - 1u) + log2(minor));
    if !ch20_ok(lod) {
        return px;
    }
    // If even the finer of the two levels has every cell above the dictionary's top level
    // (distribution level >= L with the density randomization at -4 sigma), every cell is the
    // analytic Beckmann SDF: skip the cells (their expectation is relative_area * Beckmann).
    let level0 = p.log_density * CH20_INV_LN4 - f32(nl - 1u);
    if level0 + floor(lod) - CH20_Z_MAX * max(p.density_randomization, 0.0) >= f32(nl) - 0.5 + 1e-3 {
        return px;
    }
    px.lod = lod;
    px.mode = CH20_MODE_GLINTS;
    return px;
}

// Anisotropic Beckmann SDF (paper eq. 2): P22(s) = exp(-(sx^2/ax^2 + sy^2/ay^2)) / (pi ax ay).
fn ch20_p22_beckmann(slope: vec2f, alpha: vec2f) -> f32 {
    let t = slope / alpha;
    return exp(-dot(t, t)) / (PI * alpha.x * alpha.y);
}

// Per-light values shared by every cell of both levels (hoisted out of the cell loops).
struct Ch20Light {
    // The half vector's slope scaled to the dictionary's roughness (eq. 11) and expressed in
    // texels: st = slope * (alpha_dict / alpha) * (63 / X), X = 4 alpha_dict / sqrt 2. A cell
    // reads its marginals at |R st| (R its random rotation).
    st: vec2f,
    // |st| >= sqrt 2 * 63 / 0.99: for every rotation max(|(R st).x|, |(R st).y|) >= |st| / sqrt 2
    // is beyond the last texel, where the dictionary is zero, so every dictionary cell's SDF is
    // exactly 0 and only cells at the top level (analytic Beckmann) can contribute. The 1 %
    // margin covers the error of the GPU's sin/cos (|c^2 + s^2 - 1| << 2 %).
    far: bool,
}

fn ch20_light(p: Chermain2020Params, alpha: vec2f, slope: vec2f) -> Ch20Light {
    var lt: Ch20Light;
    let x_max = 4.0 * p.dict_alpha / CH20_SQRT2;
    lt.st = slope * (p.dict_alpha / alpha) * (CH20_LAST_TEXEL / x_max);
    lt.far = dot(lt.st, lt.st) >= (2.0 / (0.99 * 0.99)) * CH20_LAST_TEXEL * CH20_LAST_TEXEL;
    return lt;
}

// Mean dictionary level of the cells of pyramid level k (Alg. 3 lines 5-6): a cell of level k
// has area 4^(k-(L-1)) UV^2, so ln(density * area) / ln 4 = log_density / ln 4 + k - (L - 1).
fn ch20_level_mean(p: Chermain2020Params, k: u32) -> f32 {
    return p.log_density * CH20_INV_LN4 + f32(k) - f32(ch20_levels(p) - 1u);
}

// Whether some cell of pyramid level k can reach the dictionary's top level (analytic Beckmann):
// the largest distribution level a cell can draw is floor(l_mean + zeta Z_MAX + 0.5) (z is
// clamped to +-Z_MAX). The 1e-3 keeps the test conservative under rounding.
fn ch20_level_has_beckmann(p: Chermain2020Params, k: u32) -> bool {
    let zeta = max(p.density_randomization, 0.0);
    return ch20_level_mean(p, k) + zeta * CH20_Z_MAX + 0.5 >= f32(ch20_levels(p)) - 1e-3;
}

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

// SDF of one cell (Alg. 3): cell (i, j) of a pyramid level whose coherent-index scale is `scale`
// and mean dictionary level `l_mean`. Returns (a, b): the cell's SDF is
// a * alpha_dict^2 / (ax ay) + b * Beckmann(slope); b is 1 for cells at the top level, else 0.
// The two factors are the same for every cell and applied once per light by the caller.
fn ch20_cell_p22(p: Chermain2020Params, seed: u32, scale: u32, l_mean: f32, i: i32, j: i32, lt: Ch20Light) -> vec2f {
    let nl = ch20_levels(p);
    // Coherent index (eq. 8, Alg. 3 line 1): the index of the cell's first level-0 descendant, so
    // that a cell and that descendant draw the same random numbers (same marginals, rotation and
    // density offset): with the nested dictionary, the parent keeps the child's glints.
    let hv = pcg3d(vec3u(bitcast<u32>(i) * scale, bitcast<u32>(j) * scale, seed));
    // Relative-area discard (Alg. 3 lines 3-4): a cell holds microfacets with probability r.
    if u32_to_unit(hv.x) >= p.relative_area {
        return vec2f(0.0);
    }
    // Density randomization (Alg. 3 lines 7-9): a normal offset of standard deviation zeta on the
    // level (Box-Muller from two hashes; truncated at 4 sigma), rounded to a dictionary level.
    let u1 = (f32(hv.y >> 8u) + 0.5) * (1.0 / 16777216.0);
    let z = clamp(sqrt(-2.0 * log(u1)) * cos(2.0 * PI * u32_to_unit(hv.z)), -CH20_Z_MAX, CH20_Z_MAX);
    let ld = clamp(floor(l_mean + max(p.density_randomization, 0.0) * z + 0.5), 0.0, f32(nl));
    // At and above the top level, the analytic SDF (Alg. 3 lines 10-11).
    if ld >= f32(nl) {
        return vec2f(0.0, 1.0);
    }
    // Exact skip: beyond the dictionary's range for every rotation (see Ch20Light.far).
    if lt.far {
        return vec2f(0.0);
    }
    let hw = pcg3d(hv ^ vec3u(0x9e3779b9u, 0x85ebca6bu, 0xc2b2ae35u));
    // Random rotation (Alg. 3 lines 13-15) of the slope scaled to the dictionary's roughness
    // (eq. 11, Alg. 3 line 16): P22_alpha(s) = P22_dict(R (s alpha_dict / alpha)) alpha_dict^2 / (ax ay).
    let theta = 2.0 * PI * u32_to_unit(hw.x);
    let c = cos(theta);
    let sn = sin(theta);
    let fx = abs(c * lt.st.x + sn * lt.st.y);
    let fy = abs(-sn * lt.st.x + c * lt.st.y);
    // Beyond 4 sigma of the dictionary's target the marginals are stored as zero; testing both
    // before any texture read skips the reads of cells whose y marginal is out of range.
    if !(fx < CH20_LAST_TEXEL) || !(fy < CH20_LAST_TEXEL) {
        return vec2f(0.0);
    }
    // Two marginals, drawn INDEPENDENTLY for x and y (Alg. 3 lines 17-18).
    let row = u32(ld) * CH20_N_MARGINALS;
    let pxm = ch20_marginal(row + hw.y % CH20_N_MARGINALS, fx);
    if pxm <= 0.0 {
        return vec2f(0.0);
    }
    let pym = ch20_marginal(row + hw.z % CH20_N_MARGINALS, fy);
    return vec2f(pxm * pym, 0.0);
}

// SDF of one pyramid level over the footprint (Alg. 2): EWA-weighted average of its cells, as
// the (a, b) pair of ch20_cell_p22.
fn ch20_level_p22(p: Chermain2020Params, px: Chermain2020Pixel, k: u32, lt: Ch20Light) -> vec2f {
    // Exact skip: no cell of this level can be Beckmann and the slope is beyond every dictionary
    // cell's support, so every cell's SDF is 0 (the original loop would return 0 / sum_w = 0).
    if lt.far && !ch20_level_has_beckmann(p, k) {
        return vec2f(0.0);
    }
    let nl = ch20_levels(p);
    let l_mean = ch20_level_mean(p, k);
    let scale = 1u << min(k, 31u);
    let cells_per_uv = exp2(f32(nl - 1u) - f32(k));
    let r2 = cells_per_uv * cells_per_uv;
    // Footprint covariance in cell units plus the unit-variance reconstruction filter (Heckbert
    // 1989 §3.5.8): the ellipse always spans at least one cell, even under magnification.
    let cxx = px.cov.x * r2 + 1.0;
    let cxy = px.cov.y * r2;
    let cyy = px.cov.z * r2 + 1.0;
    let inv_det = 1.0 / max(cxx * cyy - cxy * cxy, 1e-12);
    let ixx = cyy * inv_det;
    let ixy = -cxy * inv_det;
    let iyy = cxx * inv_det;
    // Cell (i, j) covers [i, i+1) x [j, j+1) in cell units; d = its centre minus the pixel's.
    let q = px.uv * cells_per_uv - vec2f(0.5);
    let ey = sqrt(cyy);
    let j0 = i32(ceil(q.y - ey));
    let j1 = min(i32(floor(q.y + ey)), j0 + 64);
    let cut = exp(-CH20_EWA_B);
    var sum = vec2f(0.0);
    var sum_w = 0.0;
    var count = 0u;
    for (var j = j0; j <= j1; j++) {
        let dy = f32(j) - q.y;
        // The row's span inside the ellipse d^T C^-1 d < 1: a quadratic in dx.
        let disc = ixy * ixy * dy * dy - ixx * (iyy * dy * dy - 1.0);
        if disc <= 0.0 {
            continue;
        }
        let sq = sqrt(disc);
        let i0 = i32(ceil(q.x + (-ixy * dy - sq) / ixx));
        let i1 = i32(floor(q.x + (-ixy * dy + sq) / ixx));
        for (var i = i0; i <= i1; i++) {
            if count >= CH20_MAX_CELLS {
                break;
            }
            count++;
            let dx = f32(i) - q.x;
            let rr = ixx * dx * dx + 2.0 * ixy * dx * dy + iyy * dy * dy;
            let w = exp(-CH20_EWA_B * rr) - cut;
            if w > 0.0 {
                sum += w * ch20_cell_p22(p, px.seed, scale, l_mean, i, j, lt);
                sum_w += w;
            }
        }
    }
    return sum / max(sum_w, 1e-30);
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
    // Blend of the two levels around the footprint's LOD (Alg. 1 lines 6-8).
    let k0 = floor(px.lod);
    let w = px.lod - k0;
    let k = u32(k0);
    var ab = vec2f(0.0);
    if w < 1.0 {
        ab += (1.0 - w) * ch20_level_p22(p, px, k, lt);
    }
    if w > 0.0 {
        ab += w * ch20_level_p22(p, px, k + 1u, lt);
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
    return select(vec3f(0.0), r, r >= vec3f(0.0) & r < vec3f(1e30));
}
