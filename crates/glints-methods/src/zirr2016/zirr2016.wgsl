// zirr2016 — T. Zirr, A. S. Kaplanyan, "Real-time Rendering of Procedural Multiscale Materials",
// ACM SIGGRAPH Symposium on Interactive 3D Graphics and Games (I3D) 2016, pp. 139-148.
// Written for the Glints method contract from the paper and NVIDIA's published example shader
// (studied through its port in RoiIam/MastersHDRP); no code is taken from either.
//
// What it computes. The surface is covered with glossy "microdetails": each has its own small
// Beckmann lobe D_l of width mu (micro roughness) around a random orientation; together they
// form the global lobe D_g of width alpha [paper: biscale NDF]. A microdetail either reflects
// with its full peak D_l(0) or not at all, with probability p = D_g(h) / D_l(0) [paper:
// discretization to binary reflection], so
//     D_glint(h) = D_l(0) * (number reflecting) / (number present),     E[D_glint] = D_g(h),
//     f_s cos_i  = F(wi.h) D_glint(h) G2(wi, wo) / (4 cos_o)      (Beckmann G2 of width alpha).
// The number reflecting in a surface cell of N microdetails is binomial B(N, p) [paper:
// counting process], drawn from a hash of the cell and of the half-vector cell.
//
// Steps (prepare = once per pixel, eval = once per light):
//  prepare 1. Pixel footprint in UV: singular values and major axis of the UV Jacobian [paper: footprint].
//          2. Two levels of the 2^k UV grid hierarchy that fit the footprint's short axis best,
//             blended linearly in log2 [paper: multiscale grid hierarchy].
//          3. Cells under the footprint: up to 5 taps along the major axis with tent weights,
//             each a bilinear 2x2 box of cells (bounded work: at most 40 cells) [paper:
//             anisotropic footprint marching].
//          4. Per cell a seed that a coarse cell shares with its lower-left child, so counts of
//             neighbouring levels are consistent [paper: coherent noise across levels].
//             Cells packed per level (eval visits only the filled ones); per level a bound on the
//             trial count (for the shortcut in step 7); the light-independent constants of
//             steps 5-6 (D_l(0), the half-vector cell width).
//  eval    5. Hit probability p = D_g(h) / D_l(0), flattened by the search cone [paper: search cone].
//          6. Half-vector cell: paraboloid map of h, cells of (mu + cone), lattice offset per
//             surface cell [paper: view-dependent counting, perturbed half-vector grid].
//          7. Per (surface cell, half-vector cell): count multiplier (variation), binomial count
//             (exact inverse CDF for small N p, Gaussian beyond) capped by the dynamic range.
//             Exact shortcut: a cell whose uniform lies below a bound on P(count = 0) (Bernoulli's
//             inequality, once per level and light) stops after its hash, an integer compare of
//             the hash's top 24 bits; most cells do.
//          8. Weighted sum, Cook–Torrance with Beckmann G2 and Schlick Fresnel, sanitize.
//
// Deviations from the paper and the authors' code (also on README.md):
//  * Hashes are PCG (hash.wgsl), keyed by (level, cell, material seed); the authors' code used
//    fract(sin(mod(n, 3.14)) * 753.5), which repeats every 157 cells (157 = 50 * 3.14), and a
//    level-free odd-part cell index (i >> findLSB(i)), which gives the cells (i, j), (2i, j),
//    (4i, j), ... of one level the same glint — the grid-aligned glints the thesis reported.
//  * Level correlation keeps the authors' idea (a coarse cell shares its random numbers with one
//    child) but through the cell's corner (level + trailing zeros), never within a level.
//  * The footprint is the exact ellipse of the Jacobian and cells are sampled by taps along its
//    major axis (bilinear box per tap) instead of the authors' skew-corrected AABB march.
//  * Trials below one microdetail keep their expectation (ceil(N) trials with p N / ceil(N),
//    also for N < 1; the authors' code used at least one whole trial, which brightens sparse cells).
//  * The half-vector lattice is offset per surface cell (as in the authors' code), not per screen
//    pixel as the paper words it: a per-pixel offset would give one surface cell different
//    half-vector cells in neighbouring pixels and cut a glint that spans two pixels.
//  * The global lobe can be the material's alpha (default); micro roughness is a fraction of
//    it and isotropic in that fraction; no UV compression for anisotropic lobes (the authors'
//    "texAnisotropy").
//  * Output is f_s cos_i with Beckmann Smith G2 and Schlick Fresnel (the authors' code used a
//    GGX-like geometry term and an extra 1/4), sanitized to finite and non-negative.

struct Zirr2016Params {
    material_roughness: u32,
    roughness_x: f32,
    roughness_y: f32,
    micro_roughness: f32,
    search_cone: f32,
    variation: f32,
    dynamic_range: f32,
    density: f32,
}

// Footprint anisotropy kept by the cells: beyond 4:1 the cells grow to a quarter of the major
// axis (the paper limits it at 16; 4 bounds the work at 5 taps per level, see step 3).
const ZIRR2016_MAX_ANISO: f32 = 4.0;
// Taps m = -2..2: the tent of half-length (sig1 + w) / 2 <= 2.5 w holds at most 5 taps w apart.
const ZIRR2016_MAX_HALF_TAPS: u32 = 2u;
// Cells: 5 taps x 4 bilinear cells per level; two levels.
const ZIRR2016_CELLS: u32 = 40u;
// Level range: cells from 2^-24 UV (cell indices stay exact in i32 for |uv| < 128) to 2^24.
const ZIRR2016_LOD_MIN: f32 = -24.0;
const ZIRR2016_LOD_MAX: f32 = 24.0;
// Cell indices are clamped to +-2^30 (finite i32 whatever the UV).
const ZIRR2016_INDEX_MAX: f32 = 1073741824.0;
// Gaussian approximation of the binomial past this expected count N p (the authors' code: 5).
const ZIRR2016_GAUSS_MEAN: f32 = 5.0;
// Terms of the exact inverse CDF: with N p <= 5 / 0.9, P(k > 16) < 1e-4.
const ZIRR2016_MAX_K: u32 = 16u;
// Quantization step of p for the stable binomial (authors' code): powers of 0.9.
const ZIRR2016_P_STEP: f32 = 0.9;
// Largest count multiplier per unit variation: erfinv of the multiplier's largest argument
// 0.999 is 2.3268 (Giles' approximation below gives the same to 1e-6); 2.33 bounds it.
const ZIRR2016_ERFINV_MAX: f32 = 2.33;
// Slack of the zero-count shortcut (see zirr2016_zero_below): the bound 1 - N p / 0.9 on
// P(count = 0) is lowered by 1 % of N p / 0.9 and by 1e-4, far more than the float error of
// exp(N log(1 - p)) (<= 2e-5 relative where N p < 1, even with approximate GPU exp/log).
const ZIRR2016_ZERO_SLACK: f32 = 1.01;
const ZIRR2016_ZERO_ABS: f32 = 1e-4;
// Scale of the paraboloid map (authors' code): a half-vector cell spans (mu + cone) / 0.75 in
// h.xy / (1 + h.z), about 2.7 (mu + cone) radians near the normal.
const ZIRR2016_PARABOLOID_SCALE: f32 = 0.75;

// 2 + 2 + 2 + 1 + 2 + 1 + 40 + 40 = 90 words (32-bit registers per thread if kept on chip).
struct Zirr2016Pixel {
    // Global roughness (material's or the parameters').
    alpha: vec2f,
    // Expected microdetail count of one cell at the fine (x) and coarse (y) level.
    count: vec2f,
    // Per level: max(ceil(count x largest count multiplier), 1), at least the sampler's trial
    // count nt of any cell of the level (the zero-count shortcut in eval).
    trials_max: vec2f,
    // Cells per level actually filled: 4 per tap, taps packed from index 0 (4 .. 20).
    level_cells: u32,
    // mu + search cone per axis (the half-vector cell width x 0.75, step 6) and D_l(0) =
    // 1 / (pi mu_x mu_y) (step 5): light-independent, so computed here.
    mu_cone: vec2f,
    dl0: f32,
    // Per cell: seed and weight (level weight x tap weight x bilinear weight; 0 = unused).
    // Cells 0 .. level_cells - 1 are the fine level, level_cells .. 2 level_cells - 1 the coarse one.
    seed: array<u32, 40>,
    weight: array<f32, 40>,
}

// ---------------------------------------------------------------------------------------
// Small numerics.

// erfinv(x) for x in (-1, 1): M. Giles, "Approximating the erfinv function", GPU Computing Gems
// Jade Edition, 2011 — its single-precision polynomials (relative error ~1e-7 in f32).
fn zirr2016_erfinv(x: f32) -> f32 {
    var w = -log(max((1.0 - x) * (1.0 + x), 1e-30));
    var q: f32;
    if w < 5.0 {
        w = w - 2.5;
        q = 2.81022636e-08;
        q = 3.43273939e-07 + q * w;
        q = -3.5233877e-06 + q * w;
        q = -4.39150654e-06 + q * w;
        q = 0.00021858087 + q * w;
        q = -0.00125372503 + q * w;
        q = -0.00417768164 + q * w;
        q = 0.246640727 + q * w;
        q = 1.50140941 + q * w;
    } else {
        w = sqrt(w) - 3.0;
        q = -0.000200214257;
        q = 0.000100950558 + q * w;
        q = 0.00134934322 + q * w;
        q = -0.00367342844 + q * w;
        q = 0.00573950773 + q * w;
        q = -0.0076224613 + q * w;
        q = 0.00943887047 + q * w;
        q = 1.00167406 + q * w;
        q = 2.83297682 + q * w;
    }
    return q * x;
}

// log(1 - p) for p in [0, 1): a series where 1 - p would lose p's digits in f32.
fn zirr2016_log1m(p: f32) -> f32 {
    if p < 1e-2 {
        // -(p + p^2/2 + p^3/3 + p^4/4); the next term p^5/5 < 2e-11 relative.
        return -p * (1.0 + p * (0.5 + p * (0.33333334 + p * 0.25)));
    }
    return log(1.0 - p);
}

// Smallest k with u < P(X <= k), X ~ B(n, p), for the two trial probabilities p = (p_hi, p_lo)
// at once (one loop, one division per term for both), n a whole number >= 1 and n p <= 5.6:
// sums the binomial probabilities P(k+1) = P(k) (n - k) / (k + 1) * p / (1 - p) from
// P(0) = (1 - p)^n. Per component the same operations in the same order as one inverse CDF
// alone (a lane stops where that one would break), so the counts are those of two separate
// calls; the fused loop runs max(k_hi, k_lo) terms instead of k_hi + k_lo.
fn zirr2016_binomial_icdf2(u: f32, n: f32, p: vec2f) -> vec2f {
    // p >= 0.999999: count n (only p_hi can be; its lane never runs).
    let certain = p >= vec2f(0.999999);
    var pk = vec2f(exp(n * zirr2016_log1m(min(p.x, 0.999999))), exp(n * zirr2016_log1m(p.y)));
    var cdf = pk;
    let r = p / (1.0 - min(p, vec2f(0.999999)));
    var k = vec2f(0.0);
    var live = !certain;
    for (var i = 0u; i < ZIRR2016_MAX_K; i++) {
        live = live & !(vec2f(u) < cdf);
        if !any(live) { break; }
        // k = i in every live lane.
        let fac = max(n - f32(i), 0.0) / (f32(i) + 1.0);
        pk = select(pk, pk * (fac * r), live);
        k = select(k, k + 1.0, live);
        cdf = select(cdf, cdf + pk, live);
    }
    return select(min(k, vec2f(n)), vec2f(n), certain);
}

// Zero-count shortcut, exact (it changes no result). The exact branch of the sampler below draws
// from B(nt, q) at q = p_hi and q = p_lo < p_hi, p_hi the power of 0.9 at or above the trial
// probability pt, so nt q <= nt pt / 0.9. Its inverse CDF returns 0 when u < P(0) = (1 - q)^nt,
// and (1 - q)^nt >= 1 - nt q (Bernoulli's inequality, nt a whole number): so u < 1 - nt pt / 0.9
// gives count 0 at both powers. `bound` is nt pt or anything larger; the result (less the slack
// for float rounding) is negative once bound >= 0.9 / 1.01, so the Gaussian branch (N p > 5) and
// p >= 1 (count N) never take it.
fn zirr2016_zero_below(bound: f32) -> f32 {
    return 1.0 - ZIRR2016_ZERO_SLACK * (bound / ZIRR2016_P_STEP) - ZIRR2016_ZERO_ABS;
}

// Sample of B(n, p) from the uniform u [paper: counting process; the authors' code's "stable
// binomial"]. Real n becomes ceil(n) trials with p n / ceil(n) (same expectation n p, also for
// n < 1). Small n p: the exact inverse CDF at the two powers of 0.9 around p, blended in log p,
// so the count moves continuously with p (no sudden pops as the light moves). Larger n p:
// a Gaussian with the binomial's mean and variance, clamped to [0, n]. Monotone in u, which
// couples the counts of cells that share u (coherent levels, step 4).
fn zirr2016_binomial(u: f32, n: f32, p: f32) -> f32 {
    if !(n > 0.0) || !(p > 0.0) { return 0.0; }
    if p >= 1.0 { return n; }
    let mean = n * p;
    if mean > ZIRR2016_GAUSS_MEAN {
        let sd = sqrt(mean * (1.0 - p));
        // erfinv(2u - 1) * sqrt(2) is the standard normal quantile; u kept inside (0, 1).
        let g = 1.4142135623730951 * zirr2016_erfinv(clamp(2.0 * u - 1.0, -0.999999, 0.999999));
        return clamp(mean + sd * g, 0.0, n);
    }
    let nt = max(ceil(n), 1.0);
    let pt = min(p * n / nt, 1.0);
    // Count 0 for sure (zirr2016_zero_below): skips the logs and exps below.
    if u < zirr2016_zero_below(nt * pt) { return 0.0; }
    // e = log_0.9(pt) >= 0; p_hi = 0.9^floor(e) >= pt > p_lo = 0.9 p_hi.
    let e = max(log2(pt) / log2(ZIRR2016_P_STEP), 0.0);
    let e0 = floor(e);
    let p_hi = exp2(e0 * log2(ZIRR2016_P_STEP));
    let p_lo = p_hi * ZIRR2016_P_STEP;
    let k = zirr2016_binomial_icdf2(u, nt, vec2f(p_hi, p_lo));
    return mix(k.x, k.y, e - e0);
}

// ---------------------------------------------------------------------------------------
// prepare

// Seed of cell (i, j) of level `level` [paper: coherent noise]. The cell's lower-left corner
// (i, j) 2^level is written canonically as (i >> t, j >> t) at level + t, t = the trailing zeros
// common to i and j: a coarse cell and its lower-left child (2i, 2j) have the same corner, hence
// the same seed and the same random numbers, so a glint of the child is also one of its parent
// (the binomial is monotone in u). Two cells of one level never share a corner, so never a seed.
fn zirr2016_cell_seed(i: i32, j: i32, level: i32, material_seed: u32) -> u32 {
    let t = min(min(countTrailingZeros(bitcast<u32>(i)), countTrailingZeros(bitcast<u32>(j))), 31u);
    let ci = i >> t;
    let cj = j >> t;
    let cl = level + i32(t);
    return pcg3d(vec3u(bitcast<u32>(ci), bitcast<u32>(cj), pcg(bitcast<u32>(cl) ^ pcg(material_seed)))).x;
}

fn zirr2016_prepare(p: Zirr2016Params, s: GlintSurface, m: Material) -> Zirr2016Pixel {
    var px: Zirr2016Pixel;
    var alpha = vec2f(p.roughness_x, p.roughness_y);
    if p.material_roughness != 0u { alpha = m.alpha; }
    px.alpha = clamp(alpha, vec2f(0.01), vec2f(1.0));
    if m.glints == 0u { return px; }

    // 1. Footprint [paper: footprint]. The pixel (unit square, unit disk) maps to UV through
    // J = [duv_dx duv_dy]; the singular values sig1 >= sig2 of J are the widths of its image
    // along the major and minor axes (common/footprint.wgsl).
    let fp = footprint_axes(s.duv_dx, s.duv_dy, vec2f(1.0, 0.0));
    let sig1 = fp.major;
    let sig2 = fp.minor;
    let axis = fp.axis;

    // 2. Levels [paper: multiscale grid hierarchy]: cells of 2^level UV, the pair around the
    // footprint width w along its short axis (at least a quarter of the long axis), blended
    // linearly in log2 w. Fine cells are (w/2, w] wide, coarse ones (w, 2w].
    let w = max(sig2, sig1 / ZIRR2016_MAX_ANISO);
    let lod = clamp(log2(max(w, 1e-30)), ZIRR2016_LOD_MIN, ZIRR2016_LOD_MAX);
    let l0 = floor(lod);
    let lt = lod - l0;
    let uv = select(vec2f(0.0), s.uv, abs(s.uv) < vec2f(1e30)); // NaN/Inf UV: shade as 0

    // 3. Taps along the major axis [paper: anisotropic footprint]: at m w, m = -M..M, with tent
    // weights 1 - |m| w / L over the footprint's half-length plus half a tap, L = (sig1 + w) / 2.
    // M is the largest m with a positive weight, so taps enter and leave with weight 0 and the
    // pixel value is continuous in the footprint; an isotropic footprint has one tap (M = 0), so
    // the major axis, undefined there, never matters. The same taps serve both levels.
    let half = max(0.5 * (sig1 + w), 1e-30); // > 0 also for zero derivatives
    let mhalf = u32(clamp(ceil(half / max(w, 1e-30)) - 1.0, 0.0, f32(ZIRR2016_MAX_HALF_TAPS)));
    var tsum = 0.0;
    for (var k = 0u; k <= 2u * ZIRR2016_MAX_HALF_TAPS; k++) {
        let mm = f32(k) - f32(ZIRR2016_MAX_HALF_TAPS);
        if abs(mm) <= f32(mhalf) { tsum += max(1.0 - abs(mm) * w / half, 0.0); }
    }

    // Taps k = 2 - mhalf .. 2 + mhalf are packed from index 0 of each level: eval visits only
    // the 4 (2 mhalf + 1) cells per level that a tap fills.
    let k0 = ZIRR2016_MAX_HALF_TAPS - mhalf;
    px.level_cells = 4u * (2u * mhalf + 1u);
    // Steps 5-6's light-independent part: microdetail width mu = micro_roughness * alpha.
    let mu = max(px.alpha * p.micro_roughness, vec2f(1e-4));
    px.dl0 = 1.0 / (PI * mu.x * mu.y);
    px.mu_cone = mu + vec2f(p.search_cone);
    // Largest count multiplier: 1 + |variation| erfinv(x) for x <= 0.999; the folded ones are < 1.
    let mls_max = max(1.0 + abs(p.variation) * ZIRR2016_ERFINV_MAX, 1.0);
    for (var lv = 0u; lv < 2u; lv++) {
        let level = l0 + f32(lv);
        let cell = exp2(level);
        let lweight = select(1.0 - lt, lt, lv == 1u);
        for (var k = 0u; k <= 2u * ZIRR2016_MAX_HALF_TAPS; k++) {
            let mm = f32(k) - f32(ZIRR2016_MAX_HALF_TAPS);
            if abs(mm) > f32(mhalf) { continue; }
            let tw = max(1.0 - abs(mm) * w / half, 0.0) / tsum;
            let pos = uv + axis * (mm * w);
            // Bilinear box of one cell around the tap: the 2x2 cells whose centres surround it.
            let q = pos / cell - 0.5;
            let base = clamp(floor(q), vec2f(-ZIRR2016_INDEX_MAX), vec2f(ZIRR2016_INDEX_MAX));
            let f = clamp(q - base, vec2f(0.0), vec2f(1.0));
            let ib = vec2i(base);
            for (var c = 0u; c < 4u; c++) {
                let o = vec2i(i32(c & 1u), i32(c >> 1u));
                let bw = select(1.0 - f.x, f.x, o.x == 1) * select(1.0 - f.y, f.y, o.y == 1);
                let idx = px.level_cells * lv + 4u * (k - k0) + c;
                px.seed[idx] = zirr2016_cell_seed(ib.x + o.x, ib.y + o.y, i32(level), s.seed);
                px.weight[idx] = lweight * bw * tw;
            }
        }
        // Expected number of microdetails in one cell of this level.
        let lc = clamp(p.density * cell * cell, 0.0, 1e30);
        if lv == 0u { px.count.x = lc; } else { px.count.y = lc; }
        // A cell's trials nt = max(ceil(ns), 1), ns = n max(mls, 1e-12) <= n mls_max (eval;
        // ZIRR2016_ERFINV_MAX's margin covers the rounding of ns).
        let tm = max(ceil(lc * mls_max), 1.0);
        if lv == 0u { px.trials_max.x = tm; } else { px.trials_max.y = tm; }
    }
    return px;
}

// ---------------------------------------------------------------------------------------
// eval

// Steps 6-7 for one half vector h and hit probability `hit`: the weighted sum over the pixel's
// cells of the reflecting fraction kc / ns (capped at dynamic_range * hit). Its expectation is
// `hit` (the weights sum to 1), up to the cap. Shared by the point eval and the area eval.
fn zirr2016_count_sum(p: Zirr2016Params, px: Zirr2016Pixel, h: vec3f, hit: f32) -> f32 {
    // 6. Half-vector cell [paper: view-dependent counting]: paraboloid map h.xy / (1 + h.z)
    // (about uniform in solid angle), cells (mu + cone) / 0.75 wide.
    let hp = ZIRR2016_PARABOLOID_SCALE * h.xy / ((1.0 + h.z) * px.mu_cone);
    // In 16.16 fixed point, once per light: a cell's lattice offset is its seed's two 16-bit
    // halves / 65536, so its half-vector cell floor(hp + off) is (floor(hp 65536) + half) >> 16
    // (arithmetic shift = floor division; exact, where the float sum hp + off rounds). |hp| <=
    // 0.75 / 1e-4 (|h.xy| / (1 + h.z) <= 1, mu >= 1e-4), so |hp| 65536 < 4.9e8 fits an i32.
    let hq = vec2i(clamp(floor(hp * 65536.0), vec2f(-ZIRR2016_INDEX_MAX), vec2f(ZIRR2016_INDEX_MAX)));
    let cap = p.dynamic_range * hit;
    // Per level, once per light: below this uniform a cell's count is 0 whatever its count
    // multiplier (zirr2016_zero_below with nt pt <= trials_max p, as pt <= p): most cells stop
    // after their hash, before the erfinv and the binomial sampler. Exact: no result changes.
    // As an integer bound on the hash's top 24 bits: u = (x >> 8) / 2^24 (u32_to_unit) is below
    // z exactly when the integer x >> 8 is below ceil(z 2^24) (z 2^24 is exact in f32).
    let zero_below = vec2f(zirr2016_zero_below(px.trials_max.x * hit), zirr2016_zero_below(px.trials_max.y * hit));
    let zero_below_q = vec2u(clamp(ceil(zero_below * 16777216.0), vec2f(0.0), vec2f(16777216.0)));
    var seeds = px.seed;
    var weights = px.weight;
    var sum = 0.0;
    let cells = min(2u * px.level_cells, ZIRR2016_CELLS);
    for (var c = 0u; c < cells; c++) {
        let w = weights[c];
        if !(w > 0.0) { continue; }
        let seed = seeds[c];
        let fine = c < px.level_cells;
        // Lattice offset of this surface cell (its seed's two 16-bit halves) [paper: perturbed
        // half-vector grid]: glints of different cells switch at different h, never all at once.
        let cone = (hq + vec2i(i32(seed & 0xffffu), i32(seed >> 16u))) >> vec2u(16u);
        let hv = pcg3d(vec3u(seed, bitcast<u32>(cone.x), bitcast<u32>(cone.y)));
        if (hv.x >> 8u) < select(zero_below_q.y, zero_below_q.x, fine) { continue; }
        let n = select(px.count.y, px.count.x, fine);
        let u = u32_to_unit(hv.x);
        // 7. Count multiplier [paper: variation of microdetails]: 1 + variation erfinv(2u - 1);
        // negatives folded into (0, 1) as in the authors' code (few, bright microdetails).
        var mls = 1.0 + p.variation * zirr2016_erfinv(mix(-0.999, 0.999, u32_to_unit(hv.y)));
        if mls <= 0.0 { mls = fract(mls) / (1.0 - mls); }
        let ns = n * max(mls, 1e-12);
        let kc = zirr2016_binomial(u, ns, hit);
        // No reflecting microdetail: the term below is w min(0 / ns, cap) = 0 (ns > 0).
        if kc == 0.0 { continue; }
        // Reflecting fraction, capped at dynamic_range * p [paper: dynamic range].
        sum += w * min(kc / ns, cap);
    }
    return sum;
}

fn zirr2016_eval(p: Zirr2016Params, px: Zirr2016Pixel, m: Material, wi: vec3f, wo: vec3f) -> vec3f {
    let alpha = px.alpha;
    if m.glints == 0u {
        // Glints off: the smooth lobe the glints converge to.
        return microfacet_specular_cos(wi, wo, alpha, NDF_BECKMANN, material_f0(m));
    }
    if wi.z <= 0.0 || wo.z <= 0.0 { return vec3f(0.0); }
    let h = normalize(wi + wo);
    if !(h.z > COS_EPS) { return vec3f(0.0); }

    // 5. Hit probability of one microdetail [paper: biscale NDF, discretization]:
    // p = D_g(h) / D_l(0), D_g the Beckmann lobe of width alpha, D_l(0) = 1 / (pi mu_x mu_y) the
    // peak of a microdetail's lobe of width mu = micro_roughness * alpha (prepare).
    let dl0 = px.dl0;
    var hit = ndf_beckmann(h, alpha) / dl0;
    // Search cone [paper: search cone; authors' code, phenomenological]: a wider cone catches
    // more microdetails; p moves toward 1 by the cone's projected area cone^2 / (4 (wi.h) h.z).
    let area = p.search_cone * p.search_cone / (4.0 * max(dot(wi, h), COS_EPS) * h.z);
    hit = min(mix(hit, 1.0, clamp(area, 0.0, 1.0)), 1.0);
    if !(hit > 0.0) { return vec3f(0.0); }

    let sum = zirr2016_count_sum(p, px, h, hit);
    // No glint under any cell: the result below is 0 (or a non-finite value sanitized to 0).
    if sum == 0.0 { return vec3f(0.0); }

    // 8. D_glint = D_l(0) * fraction; Cook–Torrance with the Beckmann lobe's G2 and Schlick F.
    let d = dl0 * sum;
    let f = fresnel_schlick(material_f0(m), dot(wi, h));
    let g2 = smith_g2(wi, wo, alpha, NDF_BECKMANN);
    let res = f * (d * g2 / (4.0 * max(wo.z, COS_EPS)));
    let ok = (res >= vec3f(0.0)) & (res < vec3f(1e30));
    return select(vec3f(0.0), res, ok);
}

// ---------------------------------------------------------------------------------------
// Area lights (issue 20): the counting of Kneiphof & Klein 2024 (PG 2024, arXiv 2408.13611)
// carried over to this method's binary microdetails; our own formulation.
//
// A microdetail reflects light of the emitter toward wo when its normal lies in the light's
// half-vector region H (solid angle Ω_h = Ω / (4 ω·h) at the representative direction ω, Ω the
// light's solid angle). Its own lobe covers 1 / D_l(0) sr, so the region spans
// K = Ω_h D_l(0) microdetail lobes:
//  * K <= ZIRR2016_AREA_SWITCH (1): the cap approximation, D_g locally constant over H: the
//    point-light eval at ω times Ω (exactly the point light as the light shrinks);
//  * K > 1: the probability that a microdetail's normal falls in H, p_H = ∫_H D_g dω_h, is
//    taken from the smooth integral I = ∫ f_s cos dω over the light (LTC, area_smooth_specular):
//    I ≈ F G2 (ω·h) / cos θo ∫_H D_g dω_h, so p_H ≈ (I / F) cos θo / (G2 ω·h) (channel sums,
//    F and G2 at ω). Each cell's count is binomial with that probability (the search cone
//    widens it as for a point light), and the value is I × (count fraction sum / p_H), whose
//    expectation is I (times the search cone's brightening, as for a point light). At K = 1,
//    p_H = D_g(h) / D_l(0), the point light's probability, and the value is the point eval × Ω:
//    the switch is continuous up to D_g's variation over H.
// The counts use the random numbers of ω's half-vector cell, so the pattern follows the light's
// centre; a larger light lights more microdetails per cell (more, steadier glints).
const ZIRR2016_AREA_SWITCH: f32 = 1.0;

fn zirr2016_eval_area(p: Zirr2016Params, px: Zirr2016Pixel, m: Material, light: AreaLight, wo: vec3f) -> vec3f {
    let alpha = px.alpha;
    let f0 = material_f0(m);
    let smooth_i = area_smooth_specular(light, wo, alpha, NDF_BECKMANN, f0);
    if m.glints == 0u { return smooth_i; }
    if wo.z <= 0.0 { return vec3f(0.0); }
    let omega = area_solid_angle(light);
    if !(omega > 0.0) { return vec3f(0.0); }
    let w = area_representative_dir(light, wo, alpha);
    // Representative direction below the horizon: the smooth lobe (no glints).
    if w.z <= 0.0 { return smooth_i; }
    let h = normalize(w + wo);
    if !(h.z > COS_EPS) { return smooth_i; }
    let wh = max(dot(w, h), COS_EPS);
    let k_lobes = omega * px.dl0 / (4.0 * wh);
    if k_lobes <= ZIRR2016_AREA_SWITCH {
        return zirr2016_eval(p, px, m, w, wo) * omega;
    }
    let f = fresnel_schlick(f0, wh);
    let i1 = (smooth_i.x + smooth_i.y + smooth_i.z) / max(f.x + f.y + f.z, 1e-6);
    let g2 = max(smith_g2(w, wo, alpha, NDF_BECKMANN), 1e-6);
    let p_h = min(i1 * wo.z / (g2 * wh), 1.0);
    if !(p_h > 0.0) { return vec3f(0.0); }
    // The search cone as in zirr2016_eval, at ω.
    let cone = p.search_cone * p.search_cone / (4.0 * wh * h.z);
    let hit = min(mix(p_h, 1.0, clamp(cone, 0.0, 1.0)), 1.0);
    let sum = zirr2016_count_sum(p, px, h, hit);
    if sum == 0.0 { return vec3f(0.0); }
    let res = smooth_i * (sum / p_h);
    let ok = (res >= vec3f(0.0)) & (res < vec3f(1e30));
    return select(vec3f(0.0), res, ok);
}
