// deliot2023 — T. Deliot, L. Belcour, "Real-Time Rendering of Glinty Appearances using
// Distributed Binomial Laws on Anisotropic Grids", Computer Graphics Forum 42(8), HPG 2023.
// With the fixes published with the authors' code (tomix1024/AreaLightGlintsUnityProject):
// the count after the gate excludes the gated microfacet, the gate is continuous for N < 1,
// and the output is sanitized to finite and non-negative.
//
// What it computes. A glint NDF D_g(h) replaces D(h) in Cook–Torrance:
//     f_s cos_i = F(wi.h) D_g(h) G2(wi, wo) / (4 cos_o),
//     D_g(h) = D(0) / R * sum_grids sum_cells weight * X / N,
// where a surface cell holds N microfacets, each of which reflects h with probability
// p = R D(h) / D(0) (the paper's model: a binomial law B(N, p) per surface cell and slope cell), X is a
// sample of that law, R is `microfacet_roughness`. E[X] = N p makes E[D_g] = D(h): the target
// NDF D(h) and the maximum NDF D(0) are the material's base lobe (m.alpha, m.ndf).
//
// Steps ([paper: ...] names the part of the paper each follows; prepare = once per pixel,
// eval = once per light):
//  prepare 1. Footprint ellipse of the pixel in UV [paper: exact pixel footprint]: the exact ellipse of the Jacobian.
//          2. LOD from the minor axis times the screen-space scale [paper: LOD grid].
//          3. Anisotropy ratio = major/minor, in powers of two [paper: anisotropic grids, ratio].
//          4. Orientation of the major axis, on an angular lattice that refines with the ratio [paper: anisotropic grids, rotation].
//          5. Tetrahedral interpolation over (orientation, ratio, LOD): 4 grids with weights [paper: tetrahedral interpolation].
//          6. Per grid: rotated, scaled simplex grid of surface cells, 3 cells with barycentrics [paper: simplex grid];
//             per cell a seeded log-normal density [paper: density randomization] and a random slope-lattice offset.
//  eval    7. p = R D(h)/D(0); per cell: slope cell of h, one noise texel = 4 slope cells [paper: slope grid, noise texture].
//          8. Binomial count approximation per slope cell [paper: binomial approximation]: gate + Gaussian for the rest.
//          9. Bilinear over the slope cells, sum over cells and grids, Cook–Torrance, sanitize.
//
// Deviations from the paper (also on README.md):
//  * `unbiased_count` (default on) rescales each cell's count by N p / E[approximate count] so the
//    expectation is exactly N p; the paper's approximation is biased (up to +33 % near N p = 1.4).
//  * The orientation/ratio/LOD prisms are split into tetrahedra by a vertex order (the standard
//    "staircase" split), not by the paper's hand-written case table; both are continuous.
//  * Slope cells use the signed projected slope (the authors' code mirrors it with abs()).
//  * A surface cell's area is that of its simplex-lattice vertex (sqrt(3)/2 of the rectangle),
//    so the density is literally per unit UV area; the authors' code uses the rectangle.
//  * LOD clamped to [-24, 24], ratio to [1, 1024], counts to [e^-40, e^80]: finite in f32.

struct Deliot2023Params {
    screen_space_scale: f32,
    log_microfacet_density: f32,
    microfacet_roughness: f32,
    density_randomization: f32,
    unbiased_count: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

// The noise texture (noise.rs): texel (x, y) = the (uniform, Gaussian) pairs of slope cells
// (x+dx, y+dy), component 2 dx + dy, each unpack2x16float(word) = vec2f(uniform, gaussian).
@group(1) @binding(2) var deliot2023_noise: texture_2d<u32>;

// Per-cell log density clamp (Rust: deliot2023::LOG_DENSITY_MIN/MAX; a test checks they agree).
const DELIOT2023_LOG_DENSITY_MIN: f32 = 0.0;
const DELIOT2023_LOG_DENSITY_MAX: f32 = 50.0;
// LOD range: cells from 2^-24 (6e-8 UV: cell ids stay exact in f32/i32 for |uv| < 128) to 2^24.
const DELIOT2023_LOD_MIN: f32 = -24.0;
const DELIOT2023_LOD_MAX: f32 = 24.0;
// Largest anisotropy ratio (2^10): ~1/cos(89.95 deg); beyond it the cells are shorter than the
// footprint, which only lowers the variance reduction, not the expectation.
const DELIOT2023_MAX_RATIO: f32 = 1024.0;
// Log microfacet count per cell kept in [-40, 80]: 1/N and N stay far inside f32 (max 3.4e38).
const DELIOT2023_LOG_COUNT_MIN: f32 = -40.0;
const DELIOT2023_LOG_COUNT_MAX: f32 = 80.0;
// sqrt(3)/2: area of one vertex of the unit equilateral (simplex) lattice = the lattice determinant.
const DELIOT2023_SIMPLEX_AREA: f32 = 0.8660254037844386;
// 1/sqrt(3) and 2/sqrt(3): skew of the equilateral lattice onto the unit square lattice
// (basis (1, 0), (1/2, sqrt(3)/2) becomes (1, 0), (0, 1)).
const DELIOT2023_INV_SQRT3: f32 = 0.5773502691896258;
const DELIOT2023_TWO_INV_SQRT3: f32 = 1.1547005383792515;

// 12 surface cells per pixel: 4 grids (tetrahedron vertices) x 3 simplex vertices.
struct Deliot2023Pixel {
    // Per cell: x = blended count N_b = N * grid weight (drives the binomial law),
    // y = simplex barycentric / N (turns a count into a fraction), zw = slope-lattice offset
    // in slope cells (a random texel and sub-cell shift per surface cell).
    cells: array<vec4f, 12>,
    // D(0) of the base lobe (the "max NDF" of step 7): light-independent, so evaluated once here.
    d_max: f32,
}

// ---------------------------------------------------------------------------------------
// Small numerics.

// log(1 - p) for p in [0, 1): a series where 1 - p would lose p's digits in f32.
fn deliot2023_log1m(p: f32) -> f32 {
    if p < 1e-2 {
        // -(p + p^2/2 + p^3/3 + p^4/4); the next term p^5/5 < 2e-11 relative.
        return -p * (1.0 + p * (0.5 + p * (0.33333334 + p * 0.25)));
    }
    return log(1.0 - p);
}

// exp(x) - 1 for x <= 0, accurate for small |x| (Taylor, next term x^5/120 < 1e-12).
fn deliot2023_expm1(x: f32) -> f32 {
    if x > -1e-2 {
        return x * (1.0 + x * 0.5 * (1.0 + x * (1.0 / 3.0) * (1.0 + x * 0.25)));
    }
    return exp(x) - 1.0;
}

// E[max(m + s G, 0)], G ~ N(0, 1): s phi(m/s) + m Phi(m/s) (mean of a rectified Gaussian).
fn deliot2023_rectified_mean(m: f32, s: f32) -> f32 {
    // Beyond 8 standard deviations phi and 1 - Phi are < 1e-15: the mean is max(m, 0) to f32
    // precision, and the two transcendentals below are skipped (the common case for large N).
    if s < 1e-12 || abs(m) > 8.0 * s { return max(m, 0.0); }
    let x = m / s;
    // phi(x) = exp(-x^2/2) / sqrt(2 pi); Phi(x) = (1 + erf(x / sqrt(2))) / 2.
    let e = exp(-0.5 * min(x * x, 200.0));
    let pdf = e * 0.3989422804014327;
    // erf(a), a = x / sqrt(2), by Abramowitz & Stegun 7.1.26 with the constants of `erf_approx`
    // (common/microfacet.wgsl, max abs error 1.5e-7): sign(a) (1 - t poly(t) exp(-a^2)),
    // t = 1 / (1 + 0.3275911 |a|). Its exp(-a^2) is exp(-x^2/2) = e above, so one exp serves
    // both (erf_approx would compute it again; the two differ only by float rounding).
    let a = abs(x) * 0.7071067811865476;
    let t = 1.0 / (1.0 + 0.3275911 * a);
    let poly = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
    let cdf = 0.5 * (1.0 + sign(x) * (1.0 - poly * e));
    return max(s * pdf + m * cdf, 0.0);
}

// ---------------------------------------------------------------------------------------
// prepare

// Grid vertex of the (orientation, ratio) lattice: level j (ratio 2^j) and angle index k.
// At level j >= 1 there are 4 * 2^j angles, k * 45deg / 2^j in [0, 180); level 0 is isotropic
// (one vertex, no rotation). The key orders vertices for the tetrahedral split.
fn deliot2023_key(j: u32, k: u32) -> u32 {
    return (j << 16u) | k;
}

// Angle of lattice vertex (j, k) in radians.
fn deliot2023_angle(j: u32, k: u32) -> f32 {
    if j == 0u { return 0.0; }
    return PI * f32(k) / f32(4u << j);
}

fn deliot2023_prepare(p: Deliot2023Params, s: GlintSurface, m: Material) -> Deliot2023Pixel {
    var px: Deliot2023Pixel;
    if m.glints == 0u { return px; }
    px.d_max = ndf_eval(vec3f(0.0, 0.0, 1.0), m.alpha, m.ndf);

    // 1. Footprint ellipse [paper: exact pixel footprint]: the exact ellipse of the Jacobian,
    // its semi-axes and major axis (common/footprint.wgsl).
    let fp = footprint_axes(s.duv_dx, s.duv_dy, vec2f(0.0, 1.0));
    let major = fp.major;
    let minor = fp.minor;
    let axis = fp.axis;

    // 2. LOD [paper: LOD grid]: cells as wide as the minor axis times the screen-space scale, in powers of
    // two, blended between the two nearest levels.
    let lod = clamp(log2(max(minor * p.screen_space_scale, 1e-30)), DELIOT2023_LOD_MIN, DELIOT2023_LOD_MAX);
    let lod0 = floor(lod);
    let lod_t = lod - lod0;

    // 3. Anisotropy ratio [paper: anisotropic grids], between powers of two r0 = 2^j0 and 2 r0.
    let ratio = clamp(major / max(minor, 1e-30), 1.0, DELIOT2023_MAX_RATIO);
    let j0 = u32(clamp(floor(log2(ratio)), 0.0, 10.0));
    let r0 = f32(1u << j0);
    let ratio_t = clamp((ratio - r0) / r0, 0.0, 1.0);

    // 4. Orientation [paper: anisotropic grids]: angle of the major axis from +v, in [0, pi) (an axis has no sign).
    var theta = atan2(-axis.x, axis.y);
    theta = theta - PI * floor(theta / PI);
    let turn = clamp(theta / PI, 0.0, 0.99999994); // fraction of 180 deg

    // 5. Tetrahedral interpolation [paper: tetrahedral interpolation]. The (orientation, ratio) cell is a triangle of the
    // lattice (three vertices, barycentrics tw), the LOD adds a third dimension: a prism. The
    // prism is split into three tetrahedra by the order of its vertices ("staircase" split):
    // lifting vertices to the upper LOD in key order gives the same diagonal on every shared
    // face, hence a continuous, piecewise-linear blend of 4 grids.
    var tj: array<u32, 3>;
    var tk: array<u32, 3>;
    var tw: array<f32, 3>;
    if j0 == 0u {
        // Isotropic corner: the level-0 vertex (no rotation) and two neighbours of level 1.
        let q = turn * 8.0;
        let k = u32(floor(q)) % 8u;
        let x = q - floor(q);
        tj = array<u32, 3>(0u, 1u, 1u);
        tk = array<u32, 3>(0u, k, (k + 1u) % 8u);
        tw = array<f32, 3>(1.0 - ratio_t, ratio_t * (1.0 - x), ratio_t * x);
    } else {
        // Angles at level j0 are 45deg/r0 apart, at level j0 + 1 half that: the cell
        // [k0, k0 + 1] has vertices b = k0, d = k0 + 1 below and a = 2k0, c = 2k0 + 1, e = 2k0 + 2
        // above, split into triangles (b, a, c), (b, d, c), (d, e, c).
        let n0 = 4u << j0;
        let q = turn * f32(n0);
        let k0 = u32(floor(q)) % n0;
        let x = q - floor(q);
        let y = ratio_t;
        let n1 = 2u * n0;
        if x <= 0.5 * y {
            tj = array<u32, 3>(j0, j0 + 1u, j0 + 1u);
            tk = array<u32, 3>(k0, 2u * k0, 2u * k0 + 1u);
            tw = array<f32, 3>(1.0 - y, y - 2.0 * x, 2.0 * x);
        } else if x >= 1.0 - 0.5 * y {
            tj = array<u32, 3>(j0, j0 + 1u, j0 + 1u);
            tk = array<u32, 3>((k0 + 1u) % n0, (2u * k0 + 2u) % n1, 2u * k0 + 1u);
            tw = array<f32, 3>(1.0 - y, y - 2.0 * (1.0 - x), 2.0 * (1.0 - x));
        } else {
            tj = array<u32, 3>(j0, j0, j0 + 1u);
            tk = array<u32, 3>(k0, (k0 + 1u) % n0, 2u * k0 + 1u);
            tw = array<f32, 3>(max(1.0 - x - 0.5 * y, 0.0), max(x - 0.5 * y, 0.0), y);
        }
    }
    // Sort the three vertices by key (three compare-exchanges).
    for (var it = 0u; it < 3u; it++) {
        let i = select(0u, 1u, it == 1u);
        let ka = deliot2023_key(tj[i], tk[i]);
        let kb = deliot2023_key(tj[i + 1u], tk[i + 1u]);
        if ka > kb {
            let sj = tj[i]; tj[i] = tj[i + 1u]; tj[i + 1u] = sj;
            let sk = tk[i]; tk[i] = tk[i + 1u]; tk[i + 1u] = sk;
            let sw = tw[i]; tw[i] = tw[i + 1u]; tw[i + 1u] = sw;
        }
    }
    // Lift in order: vertex i takes upper-LOD weight t_i = min(w_i, what is left of lod_t).
    // The tetrahedron is the set of the (at most) four non-zero (vertex, LOD) weights.
    var gv: array<u32, 4>;  // index into tj/tk
    var gl: array<f32, 4>;  // LOD level of the grid
    var gw: array<f32, 4>;  // weight
    let z = lod_t;
    let lod1 = lod0 + 1.0;
    if z <= tw[0] {
        gv = array<u32, 4>(0u, 0u, 1u, 2u);
        gl = array<f32, 4>(lod0, lod1, lod0, lod0);
        gw = array<f32, 4>(tw[0] - z, z, tw[1], tw[2]);
    } else if z <= tw[0] + tw[1] {
        let t1 = z - tw[0];
        gv = array<u32, 4>(0u, 1u, 1u, 2u);
        gl = array<f32, 4>(lod1, lod0, lod1, lod0);
        gw = array<f32, 4>(tw[0], tw[1] - t1, t1, tw[2]);
    } else {
        let t2 = max(z - tw[0] - tw[1], 0.0);
        gv = array<u32, 4>(0u, 1u, 2u, 2u);
        gl = array<f32, 4>(lod1, lod1, lod0, lod1);
        gw = array<f32, 4>(tw[0], tw[1], max(tw[2] - t2, 0.0), t2);
    }

    // 6. Surface cells of each grid [paper: simplex grid, density randomization].
    let noise_size = vec2f(textureDimensions(deliot2023_noise));
    for (var g = 0u; g < 4u; g++) {
        let j = tj[gv[g]];
        let k = tk[gv[g]];
        let level = gl[g];
        let w = max(gw[g], 0.0);
        // A grid of weight 0 holds no microfacets in the blend: its cells stay (0, 0, 0, 0),
        // which eval skips, so their hashes and Box–Muller are not computed.
        if !(w > 0.0) { continue; }
        // Grid frame: rotate UV by -phi so the grid's long (v) axis lies along the major axis,
        // then scale to cells of 2^level x 2^level * ratio.
        let phi = deliot2023_angle(j, k);
        let c = cos(phi);
        let sn = sin(phi);
        let cell = exp2(level);
        let r = f32(1u << j);
        let guv = vec2f(c * s.uv.x + sn * s.uv.y, -sn * s.uv.x + c * s.uv.y) / vec2f(cell, cell * r);
        // Seed of this grid: LOD level, lattice vertex and the material seed (decorrelates objects).
        let gseed = pcg3d(vec3u(bitcast<u32>(i32(level)), deliot2023_key(j, k), s.seed)).x;
        // Simplex (equilateral triangle) lattice: skew to the square lattice, pick the triangle.
        let sk = vec2f(guv.x - DELIOT2023_INV_SQRT3 * guv.y, DELIOT2023_TWO_INV_SQRT3 * guv.y);
        let base = floor(sk);
        let f = sk - base;
        let ib = vec2i(base);
        var ids: array<vec2i, 3>;
        var bary: vec3f;
        if f.x + f.y < 1.0 {
            ids = array<vec2i, 3>(ib, ib + vec2i(1, 0), ib + vec2i(0, 1));
            bary = vec3f(1.0 - f.x - f.y, f.x, f.y);
        } else {
            ids = array<vec2i, 3>(ib + vec2i(1, 1), ib + vec2i(0, 1), ib + vec2i(1, 0));
            bary = vec3f(f.x + f.y - 1.0, 1.0 - f.x, 1.0 - f.y);
        }
        // UV area of one lattice vertex: sqrt(3)/2 of the cell rectangle 2^level x 2^level r.
        let log_area = log(DELIOT2023_SIMPLEX_AREA) + (2.0 * level * 0.6931471805599453 + log(r));
        for (var v = 0u; v < 3u; v++) {
            let hv = pcg3d(vec3u(bitcast<u32>(ids[v].x), bitcast<u32>(ids[v].y), gseed));
            // Per-cell log density [paper: density randomization]: Gaussian by Box–Muller from two
            // uniforms (1 - u in (0, 1] keeps the log finite), clamped as in the authors' code.
            let u1 = 1.0 - u32_to_unit(hv.x);
            let u2 = u32_to_unit(hv.y);
            let gauss = sqrt(-2.0 * log(u1)) * cos(2.0 * PI * u2);
            let log_density = clamp(p.log_microfacet_density + p.density_randomization * gauss, DELIOT2023_LOG_DENSITY_MIN, DELIOT2023_LOG_DENSITY_MAX);
            let n = exp(clamp(log_area + log_density, DELIOT2023_LOG_COUNT_MIN, DELIOT2023_LOG_COUNT_MAX));
            // Random offset of the slope lattice, uniform over the texture (16 bits per axis).
            let off = vec2f(f32(hv.z & 0xffffu), f32(hv.z >> 16u)) * (1.0 / 65536.0) * noise_size;
            px.cells[3u * g + v] = vec4f(n * w, bary[v] / n, off);
        }
    }
    return px;
}

// ---------------------------------------------------------------------------------------
// eval

// 8. Sampled counts of n microfacets hitting with probability p, for four slope cells with
// uniforms u and Gaussians g [paper: binomial approximation]: X = gate * (1 + Y). The gate says "at least one hit"
// (probability P1 = 1 - (1-p)^n); Y ~ N((n-1)p, (n-1)p(1-p)) counts the others, clamped to
// [0, n - 1] (fix: the gated microfacet is not counted again). For n < 1 the gate probability
// is n p (fix: continuous at n = 1, where both are p).
// `log1m_p` = log(1 - p), the same for every cell: computed once per light by the caller.
fn deliot2023_counts(u: vec4f, g: vec4f, n: f32, p: f32, log1m_p: f32, unbiased: bool) -> vec4f {
    var p1: f32;
    if n < 1.0 {
        p1 = n * p;
    } else {
        p1 = -deliot2023_expm1(n * log1m_p);
    }
    // Smoothed gate (authors' code): a ramp of half-width w around P1 instead of a step, so a
    // glint fades in and out as h moves; w <= min(P1, 1 - P1), so E[gate] = P1 exactly.
    let w = 0.1 * clamp(10.0 * p1, 0.0, 1.0) * clamp(10.0 * (1.0 - p1), 0.0, 1.0);
    var gate: vec4f;
    if w > 1e-7 {
        gate = clamp((vec4f(p1 + w) - u) / (2.0 * w), vec4f(0.0), vec4f(1.0));
    } else {
        gate = select(vec4f(0.0), vec4f(1.0), u < vec4f(p1));
    }
    // All four gates closed (the common case away from a glint): the counts are 0 whatever Y
    // and the unbiasing factor k are (both finite), so their sqrt, exps and divisions are skipped.
    if all(gate == vec4f(0.0)) { return vec4f(0.0); }
    let rest = max(n - 1.0, 0.0);
    let mu = rest * p;
    let sigma = sqrt(rest * p * (1.0 - p));
    let y = clamp(vec4f(mu) + sigma * g, vec4f(0.0), vec4f(rest));
    var k = 1.0;
    if unbiased {
        // E[X] = P1 (1 + E[clamp(Y)]) with E[clamp(Z, 0, U)] = E[max(Z, 0)] - E[max(Z - U, 0)];
        // scale it to the binomial mean n p.
        let ey = max(deliot2023_rectified_mean(mu, sigma) - deliot2023_rectified_mean(mu - rest, sigma), 0.0);
        let e = p1 * (1.0 + ey);
        k = select(1.0, n * p / e, e > 1e-30);
    }
    return gate * (vec4f(1.0) + y) * k;
}

// Steps 7-9 for one light: the sum over the pixel's 12 cells of weight × (bilinear sampled
// count of microfacets hitting with probability `hit`) around `slope` (h.xy / R). Its
// expectation is `hit` (the weights × counts sum to 1 with `unbiased_count`).
fn deliot2023_sum(px: Deliot2023Pixel, slope: vec2f, hit: f32, unbiased: bool) -> f32 {
    let size = vec2i(textureDimensions(deliot2023_noise));
    // Texel wrap: for a power-of-two size (noise.rs: 512) x & (size - 1) is the non-negative
    // x mod size of two's complement, exactly ((x % size) + size) % size without two integer
    // divisions per axis and cell; other sizes keep the modulo (a uniform branch).
    let pow2 = all((size & (size - vec2i(1))) == vec2i(0));
    // log(1 - p): depends only on the light, shared by the 12 cells.
    let log1m_p = deliot2023_log1m(hit);
    // Closed-gate bound (exact skip, below): a cell's gates are all closed when its smallest
    // uniform is >= 2 P1, P1 <= n (-log(1 - p)) (1 - (1-p)^n <= -n log(1-p) for the exp branch,
    // n p <= -n log(1-p) for n < 1). `gate_bound` = 2 (1 + 2e-3) (-log(1 - p)): the 2e-3 covers
    // the rounding of P1, of w <= P1 (so P1 + w <= 2 P1) and of the GPU's exp (rel. <= 1e-4 here).
    let gate_bound = -2.004 * log1m_p;
    var cells = px.cells;
    var sum = 0.0;
    for (var c = 0u; c < 12u; c++) {
        let cell = cells[c];
        if !(cell.x > 0.0) { continue; } // zero grid weight: no microfacets in this blend
        let sp = slope + cell.zw;
        let sf = floor(sp);
        let st = sp - sf;
        var texel = vec2i(sf) & (size - vec2i(1));
        if !pow2 { texel = ((vec2i(sf) % size) + size) % size; }
        let t = textureLoad(deliot2023_noise, texel, 0);
        let q0 = unpack2x16float(t.x);
        let q1 = unpack2x16float(t.y);
        let q2 = unpack2x16float(t.z);
        let q3 = unpack2x16float(t.w);
        let u = vec4f(q0.x, q1.x, q2.x, q3.x);
        // Exact skip: every uniform at or above 2 P1 (>= P1 + w) closes all four gates, so
        // deliot2023_counts would return exactly 0 (and 0 adds nothing to the sum); this saves
        // its exp and gate arithmetic in most cells away from a glint (small n p). A NaN bound
        // compares false and takes the full path.
        if min(min(u.x, u.y), min(u.z, u.w)) >= gate_bound * cell.x { continue; }
        let x = deliot2023_counts(u, vec4f(q0.y, q1.y, q2.y, q3.y), cell.x, hit, log1m_p, unbiased);
        // 9. Bilinear over the four slope cells: components (00, 01, 10, 11) = (dx, dy).
        let v = mix(mix(x.x, x.z, st.x), mix(x.y, x.w, st.x), st.y);
        sum += cell.y * v;
    }
    return sum;
}

fn deliot2023_eval(p: Deliot2023Params, px: Deliot2023Pixel, m: Material, wi: vec3f, wo: vec3f) -> vec3f {
    if m.glints == 0u {
        return microfacet_specular_cos(wi, wo, m.alpha, m.ndf, material_f0(m));
    }
    if wi.z <= 0.0 || wo.z <= 0.0 { return vec3f(0.0); }
    let h = normalize(wi + wo);
    let rr = p.microfacet_roughness;
    // 7. Hit probability of one microfacet [paper: target and max NDF]: R D(h) / D(0), D the base lobe; <= R.
    let d_max = px.d_max;
    let hit = clamp(rr * ndf_eval(h, m.alpha, m.ndf) / d_max, 0.0, rr);
    if !(hit > 0.0) { return vec3f(0.0); }
    // Slope lattice: cells of width R in the projected half vector h.xy [paper: slope grid].
    let sum = deliot2023_sum(px, h.xy / rr, hit, p.unbiased_count != 0u);
    let d_glint = sum * d_max / rr;
    let f = fresnel_schlick(material_f0(m), dot(wi, h));
    let g2 = smith_g2(wi, wo, m.alpha, m.ndf);
    let res = f * (d_glint * g2 / (4.0 * max(wo.z, COS_EPS)));
    // Fix: finite and non-negative whatever happened upstream (NaN compares false).
    let ok = (res >= vec3f(0.0)) & (res < vec3f(1e30));
    return select(vec3f(0.0), res, ok);
}

// ---------------------------------------------------------------------------------------
// Area lights: Kneiphof & Klein, "Real-Time Rendering of Glints in the Presence of Area
// Lights", PG 2024 (arXiv 2408.13611), on this method's counting; our own formulation.
//
// The expected radiance is the smooth lobe's integral over the emitter, I (LTC:
// area_smooth_specular). The glints are one binomial count per cell, as for a point light, but
// with the probability that a microfacet's normal falls in the light's half-vector region H:
//  * the region's size in slope cells: K = Ω_h cos θh / R², Ω_h = Ω / (4 ω·h) the half-vector
//    solid angle of the light (Ω its solid angle, at the representative direction ω), cos θh
//    projecting it onto the slope plane h.xy where cells are R wide;
//  * K <= DELIOT2023_AREA_SWITCH (1: H within about one slope cell) — the cap approximation,
//    the NDF locally constant over H: the point-light eval at ω times Ω (exact as the light
//    shrinks, and the same counts as the point light);
//  * K > 1 — LTC: the probability mass of H, p_H = ∫_H D cos θh dΩ_h, from the LTC integral of
//    the lobe with F = 1 (I₁ = ∫ D G2 / (4 cos θo) dω) as p_H ≈ I₁ cos θo cos θh / (G2 ω·h) at
//    ω; spread over the K cells of probability R D/D(0) each, the cell's count has probability
//    hit = p_H / (D(0) R) (<= 1), which at K = 1 is the point light's R D(h)/D(0) again (the
//    switch is continuous up to D's variation over H); the glint value is I × (sum / hit), whose
//    expectation is I. A larger light: a larger hit, more microfacets lit per cell, more and
//    steadier sparkles, converging to the smooth I.
// The counts use the random numbers of the slope cell of ω's half vector (one cell, as the
// authors' code): the pattern moves with the light's centre, not with its shape.
const DELIOT2023_AREA_SWITCH: f32 = 1.0;

fn deliot2023_eval_area(p: Deliot2023Params, px: Deliot2023Pixel, m: Material, light: AreaLight, wo: vec3f) -> vec3f {
    let f0 = material_f0(m);
    // The lobe's integral is linear in F0 (Schlick: F = F0 (1 - s) + s), so one LTC call with
    // F0 = (0, 1, ·) gives the integrals for F0 = 0 (x) and F0 = 1 (y: I₁ below) and the
    // material's is their blend: one call of 48 lobe evaluations a light instead of two.
    let i01 = area_smooth_specular(light, wo, m.alpha, m.ndf, vec3f(0.0, 1.0, 0.0));
    let smooth_i = max(mix(vec3f(i01.x), vec3f(i01.y), f0), vec3f(0.0));
    if m.glints == 0u { return smooth_i; }
    if wo.z <= 0.0 { return vec3f(0.0); }
    let omega = area_solid_angle(light);
    if !(omega > 0.0) { return vec3f(0.0); }
    let w = area_representative_dir(light, wo, m.alpha);
    // A light whose representative direction is below the horizon: its smooth lobe (no glints).
    if w.z <= 0.0 { return smooth_i; }
    let h = normalize(w + wo);
    let rr = p.microfacet_roughness;
    let wh = max(dot(w, h), COS_EPS);
    let k_cells = omega * h.z / (4.0 * wh * rr * rr);
    if k_cells <= DELIOT2023_AREA_SWITCH {
        return deliot2023_eval(p, px, m, w, wo) * omega;
    }
    let i1 = i01.y;
    let g2 = max(smith_g2(w, wo, m.alpha, m.ndf), 1e-6);
    let p_h = i1 * wo.z * h.z / (g2 * wh);
    let hit = clamp(p_h / (px.d_max * rr), 0.0, 1.0);
    if !(hit > 0.0) { return vec3f(0.0); }
    let sum = deliot2023_sum(px, h.xy / rr, hit, p.unbiased_count != 0u);
    let res = smooth_i * (sum / hit);
    let ok = (res >= vec3f(0.0)) & (res < vec3f(1e30));
    return select(vec3f(0.0), res, ok);
}

// ---------------------------------------------------------------------------------------
// Environment lighting: Kneiphof & Klein, "Real-time Image-based Lighting of Glints", EGSR 2025
// (CGF, doi:10.1111/cgf.70175, arXiv 2507.02674), on this method's cells; our own formulation.
//
// The renderer gives the probabilities prob[k] that one microfacet of the pixel reflects region
// k of the environment (the region indicators filtered with the NDF) and the regions' radiance
// levels (common/env_regions.wgsl). A surface cell's microfacets are shared among the four
// regions by a multinomial law, sampled hierarchically as three binomials [paper: hierarchical
// multinomial sampling]: regions {0, 1} against {2, 3}, then 0 against 1 among the first part's
// microfacets and 2 against 3 among the second's; each binomial by a dual-gated Gaussian
// [paper: dual-gated Gaussian approximation] (below). The result is
//     G = sum_cells weight * sum_k X_k level[k] / sum_k prob[k] level[k],
// the factor on the smooth split-sum specular; E[G] = 1 with `unbiased_count` (each binomial's
// two counts rescaled to their exact means, which the hierarchy passes on), so the footprint
// average is the split sum.
//
// Microfacet count: the point light's count N of a cell (prepare) is the number that can hit
// one slope cell, hit probability R D(h)/D(0); a sun of half-vector solid angle Ω_h, treated as
// an area light, hits it with probability P_H/(D(0) R) (deliot2023_eval_area), where P_H =
// ∫_H D cos θh dΩ_h is the physical probability of one microfacet. So N counts microfacets in
// units of D(0) R: the cell holds N / (D(0) R) microfacets, each reflecting region k with the
// physical probability prob[k]. The sun region then sparkles with the same counts as the same
// sun as an area light.
//
// Random numbers: one noise texel per surface cell (its random slope-lattice offset cell.zw,
// no slope: an environment has no single half vector), three (uniform, Gaussian) pairs of its
// four. Turning the environment changes prob at each pixel, hence which cells pass the gates:
// the glints move with the regions' reflections.

// Largest half-width of a smoothed gate (probability units): a glint fades in and out over
// ±0.05 of its gate probability as prob changes, instead of popping (deliot2023_counts uses
// 0.1 with the same rule w <= the probabilities on either side, which keeps E[gate] exact).
const DELIOT2023_ENV_GATE_W: f32 = 0.05;

// E[clamp(Z, lo, hi)] for Z ~ N(mu, s^2) (lo <= hi).
fn deliot2023_clamped_mean(mu: f32, s: f32, lo: f32, hi: f32) -> f32 {
    return lo + deliot2023_rectified_mean(mu - lo, s) - deliot2023_rectified_mean(mu - hi, s);
}

// 1 for u < t - w, 0 for u > t + w, linear between; a plain step u < t for w ~ 0. Its mean over
// u uniform in [0, 1) is t exactly when w <= min(t, 1 - t).
fn deliot2023_ramp_below(u: f32, t: f32, w: f32) -> f32 {
    if w > 1e-7 { return clamp((t + w - u) / (2.0 * w), 0.0, 1.0); }
    return select(0.0, 1.0, u < t);
}

// Dual-gated Gaussian binomial [paper: dual-gated Gaussian approximation of the binomial]:
// n microfacets (real, >= 0), each "positive" with probability q; returns (positive, negative)
// counts. Two gates on the uniform u: all n positive (probability q^n), at least one positive
// (1 - (1-q)^n); between them the "central" case (at least one of each) counts the other
// n - 2 by a Gaussian N((n-2) q, (n-2) q (1-q)), clamped so both counts stay >= 1. For n <= 1
// there is one (fractional) microfacet: positive with probability q. The smaller of q and 1 - q
// is the one gated near u = 0, where the noise texture's f16 uniforms are finest.
fn deliot2023_dual_gated(u: f32, g: f32, n: f32, q_in: f32, unbiased: bool) -> vec2f {
    let q_all = clamp(q_in, 0.0, 1.0);
    if !(n > 0.0) { return vec2f(0.0); }
    if q_all <= 0.0 { return vec2f(0.0, n); }
    if q_all >= 1.0 { return vec2f(n, 0.0); }
    let flip = q_all > 0.5;
    let q = select(q_all, 1.0 - q_all, flip);
    let nm = max(n, 1.0);
    // P(all positive) and P(at least one positive); for n <= 1 both are q.
    let p_all = exp(nm * log(q));
    let p_some = -deliot2023_expm1(nm * deliot2023_log1m(q));
    let c = max(p_some - p_all, 0.0);
    // Gate half-widths: inside [0, 1], and the two ramps never overlap (each <= c/2); for
    // c = 0 the two gates are one, of one width.
    var w_all = min(DELIOT2023_ENV_GATE_W, min(p_all, 1.0 - p_some));
    var w_some = w_all;
    if c > 0.0 {
        w_all = min(DELIOT2023_ENV_GATE_W, min(p_all, 0.5 * c));
        w_some = min(DELIOT2023_ENV_GATE_W, min(1.0 - p_some, 0.5 * c));
    }
    let gate_some = deliot2023_ramp_below(u, p_some, w_some);
    if gate_some == 0.0 && !unbiased {
        return select(vec2f(0.0, n), vec2f(n, 0.0), flip);
    }
    let gate_all = deliot2023_ramp_below(u, p_all, w_all);
    let central = max(gate_some - gate_all, 0.0);
    // Central case: one positive and one negative microfacet fixed, the rest Gaussian; for
    // 1 < n < 2 both counts are n/2 (continuous at n = 1 and n = 2).
    let lo = min(1.0, 0.5 * n);
    let hi = n - lo;
    let rest = n - 2.0 * lo;
    let mu = lo + rest * q;
    let s = sqrt(rest * q * (1.0 - q));
    let x = clamp(mu + s * g, lo, hi);
    var pos = gate_all * n + central * x;
    var neg = (1.0 - gate_some) * n + central * (n - x);
    if unbiased {
        // The exact means of the two counts under this law (E[gate] is the gate probability:
        // the ramps are symmetric), rescaled to the binomial's n q and n (1 - q).
        let ex = deliot2023_clamped_mean(mu, s, lo, hi);
        let e_pos = p_all * n + c * ex;
        let e_neg = (1.0 - p_some) * n + c * (n - ex);
        pos *= select(1.0, n * q / e_pos, e_pos > 1e-30);
        neg *= select(1.0, n * (1.0 - q) / e_neg, e_neg > 1e-30);
    }
    return select(vec2f(pos, neg), vec2f(neg, pos), flip);
}

fn deliot2023_eval_env(p: Deliot2023Params, px: Deliot2023Pixel, m: Material, regions: EnvRegions, wo: vec3f) -> f32 {
    if m.glints == 0u || wo.z <= 0.0 { return 1.0; }
    let level = max(regions.level, vec4f(0.0));
    let pr = max(regions.prob, vec4f(0.0));
    let total = pr.x + pr.y + pr.z + pr.w;
    if !(total > 0.0) { return 1.0; }
    let q = pr / total;
    let mean = dot(q, level);
    // An environment of one level (or black): every microfacet reflects the same radiance, no glints.
    if !(mean > 0.0) { return 1.0; }
    // Binomial probabilities of the hierarchy (a part of probability 0 gets no microfacets, so
    // its split is irrelevant: 0.5).
    let q_a = q.x + q.y;
    let q_b = q.z + q.w;
    let q_0a = select(0.5, q.x / q_a, q_a > 1e-30);
    let q_2b = select(0.5, q.z / q_b, q_b > 1e-30);
    // N / (D(0) R) microfacets per cell (see above).
    let unit = max(px.d_max * p.microfacet_roughness, 1e-30);
    let unbiased = p.unbiased_count != 0u;
    let size = vec2i(textureDimensions(deliot2023_noise));
    var cells = px.cells;
    var sum = 0.0;
    for (var c = 0u; c < 12u; c++) {
        let cell = cells[c];
        if !(cell.x > 0.0) { continue; }
        let n = cell.x / unit;
        // cell.zw is in [0, size): floor is a texel; the modulo guards the upper edge's rounding.
        let texel = vec2i(floor(cell.zw)) % size;
        let t = textureLoad(deliot2023_noise, texel, 0);
        let r0 = unpack2x16float(t.x);
        let r1 = unpack2x16float(t.y);
        let r2 = unpack2x16float(t.z);
        let ab = deliot2023_dual_gated(r0.x, r0.y, n, q_a, unbiased);
        let x01 = deliot2023_dual_gated(r1.x, r1.y, ab.x, q_0a, unbiased);
        let x23 = deliot2023_dual_gated(r2.x, r2.y, ab.y, q_2b, unbiased);
        sum += cell.y * unit * dot(vec4f(x01, x23), level);
    }
    let res = sum / mean;
    return select(0.0, res, res >= 0.0 && res < 1e30);
}
