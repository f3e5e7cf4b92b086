// chermain2020, part 1 of 2: everything that does not read the dictionary texture — the
// parameters, the pixel, prepare, the cell pyramid, the cell hashes and the per-pixel cell
// cache. chermain2020.wgsl (part 2) binds the dictionary and evaluates; chermain2021 composes
// this file with its own part 2 (its MIP-mapped dictionary, GGAA and the slope correlation).
//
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

// Per-pixel cell cache. Of a cell's work only the rotation of the half vector's slope and the
// dictionary reads depend on the light; its EWA weight, hashes, density randomization, rotation
// angle and marginal rows do not. They are computed once per pixel for the first
// CH20_CACHE_CELLS dictionary cells of the footprint (both levels; top-level and discarded
// cells need no entry), 4 words each, and read for every light. Cells beyond the cache (wide
// footprints: up to ~150 at anisotropy 8) keep the per-light computation, resumed where the
// cache filled (Ch20Cache.rest_*). An isotropic footprint covers about pi (1.25 m^2 + 2) =
// 10-22 cells over its two levels (m in [1, 2): its minor axis in cells of the finer level), so
// 16 entries (64 words per pixel) hold all of them for m <= 1.57, 65 % of each LOD step.
// Entry: x = EWA weight x level blend weight / the level's weight sum (f32 bits), y, z = cos and
// sin of the cell's rotation (f32 bits), w = dictionary row of the x marginal | row of y << 16.
// The cache is filled by the pixel's first eval that needs the cell sum (ch20_fill), not by
// prepare, so that pixels no light reaches do not pay for it; prepare marks it stale. It is
// per-invocation private memory: eval must follow the prepare of its own pixel in the same
// invocation (as shade.wgsl, the probe kernels and the export kernel call them).
const CH20_CACHE_CELLS: u32 = 16u;
// Entries used (<= CH20_CACHE_CELLS; the tests set it to 0 and 3 to compare with the uncached
// per-light path).
const CH20_CACHE_USED: u32 = CH20_CACHE_CELLS;
var<private> ch20_cells: array<vec4u, CH20_CACHE_CELLS>;

struct Ch20Cache {
    // Filled for the pixel of the last prepare.
    ready: bool,
    // Dictionary cells in ch20_cells.
    n_cells: u32,
    // The footprint's SDF is a * alpha_dict^2 / (ax ay) + b * Beckmann(slope) (eq. 11; Alg. 2
    // and Alg. 1 blend both sums over the two levels): a from the dictionary cells, per light;
    // b = `beckmann`, the blended, EWA-normalized weight of the cells at or above the top level,
    // which does not depend on the light.
    beckmann: f32,
    // Where the cache filled: the first uncached dictionary cell is cell `rest_i` of row `rest_j`
    // of pyramid level `rest_level` (CH20_NO_REST: none), the `rest_count`-th cell visited there;
    // eval scans from it (and all of the next level, if that one is blended in) per light.
    rest_level: u32,
    rest_j: i32,
    rest_i: i32,
    rest_count: u32,
    // Level blend weight / EWA weight sum of the levels floor(lod) (x) and floor(lod) + 1 (y).
    level_scale: vec2f,
}
var<private> ch20_cache: Ch20Cache;
// rest_level when every dictionary cell is in the cache.
const CH20_NO_REST: u32 = 0xffffffffu;
// Below every row index (a level scanned from its start).
const CH20_ROW_MIN: i32 = -2147483647;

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
    // A new pixel: the cell cache of the previous one is stale.
    ch20_cache.ready = false;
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


// The EWA ellipse of the footprint at one pyramid level (Alg. 2), in cell units.
struct Ch20Level {
    // The pixel's centre in cell units minus 1/2: cell (i, j) is at offset (i, j) - q.
    q: vec2f,
    // Inverse covariance (xx, xy, yy) of footprint + reconstruction filter.
    inv: vec3f,
    // Rows of the ellipse's bounding box.
    j0: i32,
    j1: i32,
    // Coherent-index scale 2^k and mean dictionary level of the level's cells.
    scale: u32,
    l_mean: f32,
}

fn ch20_level(p: Chermain2020Params, uv: vec2f, cov: vec3f, k: u32) -> Ch20Level {
    var lv: Ch20Level;
    let nl = ch20_levels(p);
    lv.l_mean = ch20_level_mean(p, k);
    lv.scale = 1u << min(k, 31u);
    let cells_per_uv = exp2(f32(nl - 1u) - f32(k));
    let r2 = cells_per_uv * cells_per_uv;
    // Footprint covariance in cell units plus the unit-variance reconstruction filter (Heckbert
    // 1989 §3.5.8): the ellipse always spans at least one cell, even under magnification.
    let cxx = cov.x * r2 + 1.0;
    let cxy = cov.y * r2;
    let cyy = cov.z * r2 + 1.0;
    let inv_det = 1.0 / max(cxx * cyy - cxy * cxy, 1e-12);
    lv.inv = vec3f(cyy * inv_det, -cxy * inv_det, cxx * inv_det);
    // Cell (i, j) covers [i, i+1) x [j, j+1) in cell units; d = its centre minus the pixel's.
    lv.q = uv * cells_per_uv - vec2f(0.5);
    let ey = sqrt(cyy);
    lv.j0 = i32(ceil(lv.q.y - ey));
    lv.j1 = min(i32(floor(lv.q.y + ey)), lv.j0 + 64);
    return lv;
}

// The cells (i0, i1) of row j inside the ellipse d^T C^-1 d < 1 (a quadratic in dx); i0 > i1
// for a row that misses it.
fn ch20_row(lv: Ch20Level, j: i32) -> vec2i {
    let dy = f32(j) - lv.q.y;
    let disc = lv.inv.y * lv.inv.y * dy * dy - lv.inv.x * (lv.inv.z * dy * dy - 1.0);
    if disc <= 0.0 {
        return vec2i(1, 0);
    }
    let sq = sqrt(disc);
    return vec2i(i32(ceil(lv.q.x + (-lv.inv.y * dy - sq) / lv.inv.x)), i32(floor(lv.q.x + (-lv.inv.y * dy + sq) / lv.inv.x)));
}

// EWA weight of cell (i, j): pbrt's truncated Gaussian exp(-b r^2) - exp(-b), <= 0 outside.
fn ch20_ewa(lv: Ch20Level, i: i32, j: i32) -> f32 {
    let dx = f32(i) - lv.q.x;
    let dy = f32(j) - lv.q.y;
    let rr = lv.inv.x * dx * dx + 2.0 * lv.inv.y * dx * dy + lv.inv.z * dy * dy;
    return exp(-CH20_EWA_B * rr) - exp(-CH20_EWA_B);
}

// The random numbers of cell (i, j) (Alg. 3): its hash, or, through `ld`, its dictionary level.
// Coherent index (eq. 8, Alg. 3 line 1): the index of the cell's first level-0 descendant, so
// that a cell and that descendant draw the same random numbers (same marginals, rotation and
// density offset): with the nested dictionary, the parent keeps the child's glints.
fn ch20_cell_hash(seed: u32, scale: u32, i: i32, j: i32) -> vec3u {
    return pcg3d(vec3u(bitcast<u32>(i) * scale, bitcast<u32>(j) * scale, seed));
}

// Dictionary level of a cell that holds microfacets (the relative-area discard, Alg. 3 lines
// 3-4, is the caller's: u32_to_unit(hv.x) >= relative_area). Density randomization (Alg. 3
// lines 7-9): a normal offset of standard deviation zeta on the level (Box-Muller from two
// hashes; truncated at 4 sigma), rounded to a dictionary level. At and above the top level
// (>= levels) the cell's SDF is the analytic one (Alg. 3 lines 10-11).
fn ch20_cell_ld(p: Chermain2020Params, hv: vec3u, l_mean: f32) -> f32 {
    let u1 = (f32(hv.y >> 8u) + 0.5) * (1.0 / 16777216.0);
    let z = clamp(sqrt(-2.0 * log(u1)) * cos(2.0 * PI * u32_to_unit(hv.z)), -CH20_Z_MAX, CH20_Z_MAX);
    return clamp(floor(l_mean + max(p.density_randomization, 0.0) * z + 0.5), 0.0, f32(ch20_levels(p)));
}

// The light-independent rest of a dictionary cell (ld below the top level): its random
// rotation (Alg. 3 lines 13-15) as (cos, sin) f32 bits, and its two marginals' dictionary rows,
// drawn INDEPENDENTLY for x and y (Alg. 3 lines 17-18), as row_x | row_y << 16 (< 3072 each).
fn ch20_cell_rotation(hv: vec3u, ld: f32) -> vec3u {
    let hw = pcg3d(hv ^ vec3u(0x9e3779b9u, 0x85ebca6bu, 0xc2b2ae35u));
    let theta = 2.0 * PI * u32_to_unit(hw.x);
    let row = u32(ld) * CH20_N_MARGINALS;
    return vec3u(bitcast<u32>(cos(theta)), bitcast<u32>(sin(theta)), (row + hw.y % CH20_N_MARGINALS) | ((row + hw.z % CH20_N_MARGINALS) << 16u));
}


// Fill the cache for one pyramid level of blend weight `lw` (`slot` 0: floor(lod), 1: the
// next), Alg. 2 without the light: visit the footprint's cells, sum their EWA weights, add the
// weight of the top-level (Beckmann) cells to the cache's `beckmann`, and put the dictionary
// cells in the cache until it is full (then record where the per-light scan resumes). Weights
// are stored already divided by the level's weight sum and multiplied by lw, so eval only sums
// weight x SDF over the cache.
fn ch20_fill_level(p: Chermain2020Params, px: Chermain2020Pixel, k: u32, lw: f32, slot: u32) {
    let lv = ch20_level(p, px.uv, px.cov, k);
    let nl = f32(ch20_levels(p));
    let first = ch20_cache.n_cells;
    var sum_w = 0.0;
    var beck = 0.0;
    var count = 0u;
    for (var j = lv.j0; j <= lv.j1; j++) {
        let span = ch20_row(lv, j);
        for (var i = span.x; i <= span.y; i++) {
            if count >= CH20_MAX_CELLS {
                break;
            }
            count++;
            let w = ch20_ewa(lv, i, j);
            if !(w > 0.0) {
                continue;
            }
            sum_w += w;
            let hv = ch20_cell_hash(px.seed, lv.scale, i, j);
            if u32_to_unit(hv.x) >= p.relative_area {
                continue;
            }
            let ld = ch20_cell_ld(p, hv, lv.l_mean);
            if ld >= nl {
                beck += w;
                continue;
            }
            if ch20_cache.rest_level != CH20_NO_REST {
                continue;
            }
            let n = ch20_cache.n_cells;
            if n < CH20_CACHE_USED {
                let rot = ch20_cell_rotation(hv, ld);
                ch20_cells[min(n, CH20_CACHE_CELLS - 1u)] = vec4u(bitcast<u32>(w), rot);
                ch20_cache.n_cells = n + 1u;
            } else {
                ch20_cache.rest_level = k;
                ch20_cache.rest_j = j;
                ch20_cache.rest_i = i;
                ch20_cache.rest_count = count - 1u;
            }
        }
    }
    // Alg. 2's normalization by the weight sum, and Alg. 1's level blend.
    let f = lw / max(sum_w, 1e-30);
    for (var c = first; c < ch20_cache.n_cells; c++) {
        let e = ch20_cells[min(c, CH20_CACHE_CELLS - 1u)];
        ch20_cells[min(c, CH20_CACHE_CELLS - 1u)] = vec4u(bitcast<u32>(bitcast<f32>(e.x) * f), e.yzw);
    }
    ch20_cache.beckmann += beck * f;
    ch20_cache.level_scale[slot] = f;
}

// The light-independent part of both levels' cells (Alg. 1 lines 6-8, Alg. 2, Alg. 3 up to the
// rotation) into the cache, once per pixel.
fn ch20_fill(p: Chermain2020Params, px: Chermain2020Pixel) {
    ch20_cache = Ch20Cache(true, 0u, 0.0, CH20_NO_REST, 0, 0, 0u, vec2f(0.0));
    let k0 = floor(px.lod);
    let lw = px.lod - k0;
    if lw < 1.0 {
        ch20_fill_level(p, px, u32(k0), 1.0 - lw, 0u);
    }
    if lw > 0.0 {
        ch20_fill_level(p, px, u32(k0) + 1u, lw, 1u);
    }
}
