// The explicit-flake reference of `glints quality` (SPEC §5), in the spirit of
// W. Jakob, M. Hasan, L.-Q. Yan, J. Lawrence, R. Ramamoorthi, S. Marschner, "Discrete Stochastic
// Microfacet Models", ACM TOG 33(4) 2014: the surface holds discrete flakes, each a tiny mirror
// with a narrow normal lobe; a pixel's value is the sum over the flakes inside its footprint.
//
// The flakes are a Poisson point process in (uv, projected normal) space with intensity
// lambda * D(m) per unit UV area per unit projected-disk area (D cos dw = D dA on the disk, so
// its integral over the disk is lambda). Nothing is stored: the space is cut into UV cells of
// side Q_CELL times normal bins of side Q_BIN in disk coordinates (m.x, m.y); each (cell, bin)
// draws its flake count and its flakes from a hash of its integer coordinates. The count is
// Poisson with the majorant mean lambda * Q_CELL^2 * Q_BIN^2 * Dmax(bin), and each flake is kept
// with probability D(m) / Dmax (thinning, Lewis & Shedler 1979), so the realized process has
// exactly the intensity lambda D(m). The realization is the same for every view, pixel and
// zoom level (no level of detail), which is what the flicker and zoom metrics need of it.
//
// Pixel value (f * cos, unit 1/sr), with the footprint weight k (a Gaussian pixel filter of
// std Q_PIX_SIGMA pixels, mapped to UV by the UV derivatives, truncated at 3 sigma and
// renormalized) and the flake lobe g (a 2D Gaussian of std Q_SIGMA on the disk, truncated at
// 3 sigma and renormalized):
//   D_disc(h) = (1 / lambda) sum_j k(u_j - uv) g(h_disk - m_j)
//   f cos     = D_disc(h) G2(wi, wo) F(wi.h) / (4 cos_o)
// E[D_disc(h)] = (D * g)(h) -> D(h) as Q_SIGMA -> 0, so the footprint average converges to the
// smooth Cook–Torrance BRDF of the same NDF and alpha (tested).
//
// Composed after the common files and these constants (written by quality/kernel.rs):
//   Q_LAMBDA (flakes per unit UV area), Q_CELL (UV), Q_BIN (disk units), Q_SIGMA (disk units),
//   Q_ALPHA (vec2f), Q_NDF, Q_F0, Q_SEED, Q_PIX_SIGMA (pixels), Q_MAX_CELLS (cells per axis),
//   and the environment's QE_* (see "under the environment" below; zero without one).

// 1 - exp(-9/2): the mass of a 2D Gaussian inside 3 sigma (truncation renormalization).
const Q_MASS3: f32 = 0.98889100346;
// Largest flake count drawn in one (cell, bin); the mean is kept far below it by the bin sizes.
const Q_MAX_FLAKES: u32 = 4096u;
// Flakes evaluated per pixel at most. Where a footprint holds more (wide footprints of dense
// configurations), each (cell, bin) evaluates only its first K = Q_BUDGET / (cells x bins)
// flakes and scales their sum by n / K: the flakes of a (cell, bin) are independent and
// identically distributed, so this is an unbiased estimate of the exact sum (relative noise
// about 1 / sqrt(flakes evaluated in the lobe)), and the same first K flakes are used by every
// pixel with the same K. Such pixels are counted (`ref_estimated_pixels`).
const Q_BUDGET: u32 = 32768u;

// The NDF at a point of the projected disk (m.z = sqrt(1 - |m|^2)).
fn q_ndf(m: vec2f) -> f32 {
    let z2 = 1.0 - dot(m, m);
    if z2 <= 0.0 { return 0.0; }
    return ndf_eval(vec3f(m, sqrt(z2)), Q_ALPHA, Q_NDF);
}

// A bound of D over an axis-aligned bin [lo, hi] of the disk: D decreases with |m.x| and |m.y|
// for alpha <= 0.7 (both NDFs), so the point nearest the origin is the maximum; the corners are
// included for larger alpha, and 5 % of margin covers what is left (see docs/quality-method.md).
fn q_dmax(lo: vec2f, hi: vec2f) -> f32 {
    let near = clamp(vec2f(0.0), lo, hi);
    var d = q_ndf(near);
    d = max(d, q_ndf(vec2f(lo.x, lo.y)));
    d = max(d, q_ndf(vec2f(hi.x, lo.y)));
    d = max(d, q_ndf(vec2f(lo.x, hi.y)));
    d = max(d, q_ndf(vec2f(hi.x, hi.y)));
    return d * 1.05;
}

// Uniform in [0, 1) from a running hash state.
fn q_next(state: ptr<function, u32>) -> f32 {
    *state = pcg(*state);
    return u32_to_unit(*state);
}

// Poisson(mu) from uniforms: inversion by sequential search below mu = 30, else the normal
// approximation (relative error of its moments below 1 / sqrt(30) of one standard deviation).
fn q_poisson(mu: f32, state: ptr<function, u32>) -> u32 {
    if mu <= 0.0 { return 0u; }
    if mu > 30.0 {
        let u1 = max(q_next(state), 1e-7);
        let u2 = q_next(state);
        let z = sqrt(-2.0 * log(u1)) * cos(2.0 * PI * u2);
        return u32(clamp(round(mu + sqrt(mu) * z), 0.0, f32(Q_MAX_FLAKES)));
    }
    let u = q_next(state);
    var p = exp(-mu);
    var cdf = p;
    var k = 0u;
    while u > cdf && k < 200u {
        k += 1u;
        p *= mu / f32(k);
        cdf += p;
    }
    return k;
}

fn q_cell_hash(cell: vec2i, bin: vec2i) -> u32 {
    var h = pcg(Q_SEED ^ 0x9e3779b9u);
    h = pcg(h ^ bitcast<u32>(cell.x));
    h = pcg(h ^ bitcast<u32>(cell.y));
    h = pcg(h ^ bitcast<u32>(bin.x));
    h = pcg(h ^ bitcast<u32>(bin.y));
    return h;
}

// ---- shared by the point-light and the area-light reference ----

// A pixel's footprint in UV: the inverse covariance (xx, xy, yy) of its Gaussian filter, the
// filter's normalization, the cells [c0, c1] its 3-sigma box overlaps (at most Q_MAX_CELLS per
// axis about the centre cell: `clipped` = 1 then).
struct QFootprint {
    inv: vec3f,
    norm_k: f32,
    c0: vec2i,
    c1: vec2i,
    clipped: f32,
}

fn q_clip_cells(s: GlintSurface) -> QFootprint {
    // UV covariance of the pixel filter: Sigma = s^2 (dx dx^T + dy dy^T), regularized by a
    // thousandth of a cell so a degenerate footprint stays invertible.
    let s2 = Q_PIX_SIGMA * Q_PIX_SIGMA;
    let reg = (1e-3 * Q_CELL) * (1e-3 * Q_CELL);
    let a = s2 * (s.duv_dx.x * s.duv_dx.x + s.duv_dy.x * s.duv_dy.x) + reg;
    let b = s2 * (s.duv_dx.x * s.duv_dx.y + s.duv_dy.x * s.duv_dy.y);
    let c = s2 * (s.duv_dx.y * s.duv_dx.y + s.duv_dy.y * s.duv_dy.y) + reg;
    let det = max(a * c - b * b, reg * reg);
    var fp: QFootprint;
    fp.inv = vec3f(c, -b, a) / det;
    fp.norm_k = 1.0 / (2.0 * PI * sqrt(det) * Q_MASS3);
    let ext = 3.0 * sqrt(vec2f(a, c));
    fp.c0 = vec2i(floor((s.uv - ext) / Q_CELL));
    fp.c1 = vec2i(floor((s.uv + ext) / Q_CELL));
    fp.clipped = 0.0;
    let centre = vec2i(floor(s.uv / Q_CELL));
    let half = Q_MAX_CELLS / 2;
    if fp.c1.x - fp.c0.x >= Q_MAX_CELLS { fp.c0.x = centre.x - half; fp.c1.x = centre.x + half - 1; fp.clipped = 1.0; }
    if fp.c1.y - fp.c0.y >= Q_MAX_CELLS { fp.c0.y = centre.y - half; fp.c1.y = centre.y + half - 1; fp.clipped = 1.0; }
    return fp;
}

// One flake of cell `cell` and bin [lo, lo + Q_BIN]: its UV position, its normal on the disk,
// and whether thinning keeps it. Draws 5 numbers from the (cell, bin)'s stream, in this order.
struct QFlake {
    pu: vec2f,
    m: vec2f,
    keep: bool,
}

fn q_draw_flake(cell: vec2i, lo: vec2f, dmax: f32, st: ptr<function, u32>) -> QFlake {
    var f: QFlake;
    f.pu = (vec2f(f32(cell.x), f32(cell.y)) + vec2f(q_next(st), q_next(st))) * Q_CELL;
    f.m = lo + vec2f(q_next(st), q_next(st)) * Q_BIN;
    f.keep = q_next(st) * dmax < q_ndf(f.m);
    return f;
}

// What one flake adds to the pixel: (value, weight), (0, 0) for nothing. Point light
// (Q_MODE_POINT): the footprint weight times the flake lobe at the half vector's disk point
// `hd`, weight 1 (one flake in the lobe). Area light (Q_MODE_AREA): the footprint weight times
// the share K of the flake's lobe inside the emitter's half-vector region `rg` times
// G2 F (wo.m) / m.z, weight K (see "under an area light" below). Environment (Q_MODE_ENV): the
// mirror weight G2 F (wo.m) / m.z times the environment's radiance in the flake's mirror
// direction, weight 1 (see "under the environment" below).
const Q_MODE_POINT: u32 = 0u;
const Q_MODE_AREA: u32 = 1u;
const Q_MODE_ENV: u32 = 2u;

fn q_flake_value(f: QFlake, uv: vec2f, fp: QFootprint, hd: vec2f, mode: u32, rg: QRegion, wo: vec3f) -> vec2f {
    if !f.keep { return vec2f(0.0); }
    let du = f.pu - uv;
    let q = fp.inv.x * du.x * du.x + 2.0 * fp.inv.y * du.x * du.y + fp.inv.z * du.y * du.y;
    if q >= 9.0 { return vec2f(0.0); }
    if mode == Q_MODE_POINT {
        let dm = hd - f.m;
        let g = dot(dm, dm) / (Q_SIGMA * Q_SIGMA);
        return select(vec2f(0.0), vec2f(exp(-0.5 * q - 0.5 * g), 1.0), g < 9.0);
    }
    let mz = sqrt(max(1.0 - dot(f.m, f.m), 0.0));
    if mz <= 0.0 { return vec2f(0.0); }
    let m = vec3f(f.m, mz);
    let om = dot(wo, m);
    if om <= 0.0 { return vec2f(0.0); }
    let r = 2.0 * om * m - wo;
    if r.z <= 0.0 { return vec2f(0.0); }
    if mode == Q_MODE_AREA {
        let k = q_region_share(rg, r);
        if k <= 0.0 { return vec2f(0.0); }
        return vec2f(exp(-0.5 * q) * k * smith_g2(r, wo, Q_ALPHA, Q_NDF) * fresnel_schlick(vec3f(Q_F0), om).x * om / mz, k);
    }
    let l = qe_radiance(normalize(qe_t * r.x + qe_b * r.y + qe_n * r.z));
    if !(l > 0.0) { return vec2f(0.0); }
    return vec2f(exp(-0.5 * q) * smith_g2(r, wo, Q_ALPHA, Q_NDF) * fresnel_schlick(vec3f(Q_F0), om).x * om / mz * l, 1.0);
}

// Loop iterations one invocation may spend before it stops and asks to be resumed. Mesa's
// llvmpipe (lavapipe, the CI driver) caps the loop iterations of one shader invocation at
// 65535 in total, over all its loops (gallivm's loop limiter, shared by every loop of the
// function and counted per SIMD vector), and past the cap every loop silently exits after one
// iteration: flakes were lost (the area reference read 0.71 of the quadrature alone and 0.47
// with 16 pixels sharing a workgroup, whose lanes' loops add up; a probe loop of 400 × 400 ran
// 65209 times). So the reference runs in passes: each invocation counts its iterations
// (3 + Poisson count + flakes drawn per (cell, bin)) and stops at this budget, returning where
// to resume; the host (kernel.rs) dispatches the unfinished pixels again and sums. 12000 per
// lane leaves the vector's count, which takes the largest lane's inner loops, below the cap
// with margin (measured ratio vector / lane about 2.3 for 8-lane vectors).
const Q_ITER_BUDGET: u32 = 12000u;
// `next` when a pixel is done.
const Q_DONE: u32 = 0xffffffffu;

// The sum over the flakes of the footprint's cells and the normal bins [b0, b1] of
// q_flake_value, from the (bin, cell) pair `start` of the flat order (bin-major) until done or
// until Q_ITER_BUDGET: (sum, flakes that contributed (under an area light: the sum of their shares K;
// scaled by n / (flakes evaluated) as the sum is where estimated), 1 if estimated from a subset (Q_BUDGET),
// the pair to resume from or Q_DONE). One loop for both lights, so both see the same
// flakes (same hash, same draws); each (cell, bin) draws from its own hash, so the order and
// the passes do not change which flakes are seen.
struct QSum {
    sum: f32,
    hits: f32,
    estimated: f32,
    next: u32,
}

fn q_flake_sum(uv: vec2f, fp: QFootprint, b0: vec2i, b1: vec2i, hd: vec2f, mode: u32, rg: QRegion, wo: vec3f, start: u32) -> QSum {
    let ncx = u32(fp.c1.x - fp.c0.x + 1);
    let ncy = u32(fp.c1.y - fp.c0.y + 1);
    let nby = u32(b1.y - b0.y + 1);
    let ncells = ncx * ncy;
    let total = ncells * u32(b1.x - b0.x + 1) * nby;
    let kmax = max(Q_BUDGET / max(total, 1u), 1u);
    var estimated = 0.0;
    var sum = 0.0;
    var hits = 0.0;
    var next = Q_DONE;
    var it = 0u;
    var last_bin = Q_DONE;
    var lo = vec2f(0.0);
    var dmax = 0.0;
    for (var j = start; j < total; j += 1u) {
        if it >= Q_ITER_BUDGET {
            next = j;
            break;
        }
        it += 3u;
        let jb = j / ncells;
        let jc = j - jb * ncells;
        let bin = vec2i(b0.x + i32(jb / nby), b0.y + i32(jb % nby));
        if jb != last_bin {
            last_bin = jb;
            lo = vec2f(f32(bin.x), f32(bin.y)) * Q_BIN;
            dmax = q_dmax(lo, lo + vec2f(Q_BIN));
        }
        if dmax > 0.0 {
            let mu = Q_LAMBDA * Q_CELL * Q_CELL * Q_BIN * Q_BIN * dmax;
            let cell = vec2i(fp.c0.x + i32(jc / ncy), fp.c0.y + i32(jc % ncy));
            var st = q_cell_hash(cell, bin);
            let n = q_poisson(mu, &st);
            // Under the environment the bins that can reflect the sun are summed whole (its
            // few bright flakes make the glints; a subset scaled up would make false ones).
            let whole = mode == Q_MODE_ENV && all(bin >= qe_sun_b0) && all(bin <= qe_sun_b1);
            let ne = select(min(n, kmax), n, whole);
            it += min(n, 200u) + ne;
            if ne < n { estimated = 1.0; }
            var part = vec2f(0.0);
            for (var k = 0u; k < ne; k += 1u) {
                let v = q_flake_value(q_draw_flake(cell, lo, dmax, &st), uv, fp, hd, mode, rg, wo);
                if v.x > 0.0 {
                    part += v;
                }
            }
            part *= f32(n) / f32(max(ne, 1u));
            sum += part.x;
            hits += part.y;
        }
    }
    return QSum(sum, hits, estimated, next);
}

// What one pass of the reference gives for a pixel: (value, number of flakes evaluated that
// contributed, 1 if the footprint was clipped to Q_MAX_CELLS cells per axis, 1 if the sum was
// estimated from a subset (Q_BUDGET)), and the (bin, cell) pair the next pass resumes from
// (Q_DONE: finished). Values and counts of the passes add up.
struct QPass {
    r: vec4f,
    next: u32,
}

// The reference f * cos for one pixel, from pair `start` on (0: the first pass). `s` holds
// uv, its derivatives; vectors in the tangent frame.
fn reference_eval(s: GlintSurface, wi: vec3f, wo: vec3f, start: u32) -> QPass {
    if wi.z <= 0.0 || wo.z <= 0.0 { return QPass(vec4f(0.0), Q_DONE); }
    let h = normalize(wi + wo);
    let fp = q_clip_cells(s);
    let norm_g = 1.0 / (2.0 * PI * Q_SIGMA * Q_SIGMA * Q_MASS3);
    // Normal bins overlapping the 3-sigma disk of the flake lobe around h.
    let hd = h.xy;
    let b0 = vec2i(floor((hd - 3.0 * Q_SIGMA) / Q_BIN));
    let b1 = vec2i(floor((hd + 3.0 * Q_SIGMA) / Q_BIN));
    var no_light: QRegion;
    let r = q_flake_sum(s.uv, fp, b0, b1, hd, Q_MODE_POINT, no_light, wo, start);
    let d_disc = r.sum * fp.norm_k * norm_g / Q_LAMBDA;
    let f = fresnel_schlick(vec3f(Q_F0), dot(wi, h)).x;
    let v = d_disc * smith_g2(wi, wo, Q_ALPHA, Q_NDF) * f / (4.0 * max(wo.z, COS_EPS));
    return QPass(vec4f(select(0.0, v, v == v && v < 3.0e38), r.hits, fp.clipped, r.estimated), r.next);
}


// ---- under an area light (issue 20) ----
//
// Each flake keeps its lobe g (the same as under a point light) and reflects the part of the
// emitter its lobe covers: with H the emitter's half-vector region on the disk (the disk
// points of h = normalize(w + wo) for the emitter's directions w), the flake's share is
//   K_j = ∫_H g(x - m_j) dA_x,
// and, with the footprint weight k, the pixel value (∫ f cos dω over the emitter, the
// contract's method_eval_area; unitless) is
//   (1 / lambda) sum_j k(u_j - uv) K_j G2(r_j, wo) F(wo.m_j) (wo.m_j) / (wo.z m_j.z),
// r_j = 2 (wo.m_j) m_j - wo the flake's mirror direction. This is the point-light value
// D_disc(h) G2 F / (4 wo.z) integrated over the emitter, dω = 4 (wo.h) dω_h = 4 (wo.h) dA / h.z,
// with G2, F and (wo.h) / h.z taken at the flake's normal (they vary little across one lobe).
// Its mean over the flake process is ∫_H (D * g) G2 F (wo.h) / (wo.z h.z) dA: the smooth BRDF
// integrated over the light, up to the lobe's blur (as for the point light). Limits: a light
// much smaller than the lobe gives K_j -> A_H g(h_c - m_j), which is the point-light reference
// of the light's centre times the solid angle (A_H (wo.h) / h.z = Ω / 4) — the same glints;
// a lobe much narrower than the light gives K_j -> [r_j hits the emitter], a mirror flake.
// (An earlier version used mirror flakes under every area light; then a small light lit a
// few flakes at full radiance where the point light lit many through their lobes, and the
// glint counts of every method read 0.05-0.11 of the reference's, docs/quality.md.)
//
// K is computed in the emitter's own coordinates, where H is a unit square (rect: the ray
// r_j hits the emitter's plane at c + s ex + t ey, H is |s|, |t| <= 1) or a unit disk (sphere:
// the central projection of r_j onto the plane tangent to the sphere's direction wc, over
// tan beta, beta the angular radius; H is |u| <= 1), so the region itself is exact; the lobe
// is carried there by the half-vector map linearized over the emitter (secants across it:
// the disk offsets of the edge midpoints, or of the cap's rim points), so near H's boundary
// the lobe's width is the one at the light's centre. Rect: the region is a parallelogram
// spanned by the secants a, b (disk units per unit s, t), and K = strip_s strip_t, each the
// share of the lobe between two opposite edges (perpendicular distances (1 -+ s) |a x b| / |b|,
// an erf each); exact for a rectangle, and for a parallelogram its integral over the flake's
// position is still exactly the region's area (energy kept), only the kernel's shape is skewed.
// Sphere: the image of the unit disk under A = [a b] is an ellipse with the semi-axes of A's
// singular values along its singular vectors, so in the singular frame the isotropic lobe has
// stds Q_SIGMA / S_i per axis; K is its integral over the unit disk, an 8-point Gauss–Legendre
// rule across the ±3 std window of the narrower axis (substituted v = sin φ to remove the
// chord's square-root end points) of the erf chord along the other, renormalized by the
// window's mass erf(3 / √2) (absolute error below 0.004 against a 3000-point rule over the
// range of stds and positions, measured in Python). Where the linearization does not hold
// (the shading point inside the emitter's bound, or the emitter reaching -wo), and for disk
// lights (not among `glints quality --light`'s), the mirror rule K = [r_j hits the emitter].
//
// The normal bins searched cover every half-vector of the emitter and the lobe's reach
// (3.5 Q_SIGMA) around them: the emitter's directions lie in the cone of half-angle
// beta = asin(R / |c|) about the centre direction (R the bounding radius), and along a great
// circle from the centre direction the half-vector h = normalize(w + wo) moves at most
// 1 / (2 cos(theta / 2)) as fast as w (theta the angle between w and wo; the tangential
// stretch of the half-angle map), so within beta / (2 cos((theta_c + beta) / 2)) of the
// centre's half-vector; disk coordinates move no more than the angle. Where the cone reaches
// -wo (theta_c + beta >= pi, or the point inside R), the whole disk is searched.

// Whether the ray from the origin along unit r hits the emitter from its emitting side.
fn q_area_hit(al: AreaLight, r: vec3f) -> bool {
    if al.shape == AREA_SPHERE {
        let tc = dot(al.center, r);
        if tc <= 0.0 { return false; }
        let d2 = dot(al.center, al.center) - tc * tc;
        return d2 <= al.radius * al.radius;
    }
    let nrm = cross(al.ex, al.ey);
    // Emitting side toward nrm: the point must be in front (dot(-c, nrm) > 0) and the ray
    // travel against nrm.
    let dn = dot(r, nrm);
    let cn = dot(al.center, nrm);
    if cn >= 0.0 || dn >= 0.0 { return false; }
    let t = cn / dn;
    let q = r * t - al.center;
    if al.shape == AREA_RECT {
        return abs(dot(q, al.ex)) <= dot(al.ex, al.ex) && abs(dot(q, al.ey)) <= dot(al.ey, al.ey);
    }
    return dot(q, q) <= al.radius * al.radius;
}

// The bounding radius of the emitter about al.center.
fn q_area_bound(al: AreaLight) -> f32 {
    if al.shape == AREA_RECT { return max(length(al.ex + al.ey), length(al.ex - al.ey)); }
    return al.radius;
}

// How K is computed for one pixel (see above).
const Q_REG_RECT: u32 = 0u;
const Q_REG_CAP: u32 = 1u;
const Q_REG_MIRROR: u32 = 2u;
// erf(3 / sqrt(2)): the mass of a 1D Gaussian within 3 std (the cap rule's window).
const Q_MASS1D3: f32 = 0.99730020393;
const Q_INV_SQRT2: f32 = 0.70710678118;
const Q_INV_SQRT_PI: f32 = 0.56418958354;

struct QRegion {
    kind: u32,
    al: AreaLight,
    // Rect: 1 / (std sqrt 2) of the lobe across the s and t edges in units of s and t
    // (perpendicular disk distance per unit / (Q_SIGMA sqrt 2)). Cap: the lobe's std along the
    // ellipse's two principal axes in units of the semi-axes.
    k: vec2f,
    // Cap: the tangent basis at wc, tan beta, the principal frame (cos, sin) in u.
    wc: vec3f,
    e1: vec3f,
    e2: vec3f,
    tanb: f32,
    rot: vec2f,
}

// The disk point of the half vector of direction p (not normalized) and wo.
fn q_hdisk(p: vec3f, wo: vec3f) -> vec2f {
    return normalize(normalize(p) + wo).xy;
}

// The share of a 1D Gaussian centred at c (offset in units where 1 / (std sqrt 2) = k) inside
// [-hw, hw]: (erf((hw - c) k) + erf((hw + c) k)) / 2; for a strip much narrower than the
// Gaussian its first-order form (2 hw k / sqrt(pi)) exp(-(c k)^2), which the difference of two
// erfs near each other would lose to rounding.
fn q_strip(c: f32, hw: f32, k: f32) -> f32 {
    if hw * k < 1e-2 { return 2.0 * hw * k * Q_INV_SQRT_PI * exp(-(c * k) * (c * k)); }
    return max(0.5 * (erf_approx((hw - c) * k) + erf_approx((hw + c) * k)), 0.0);
}

// One node of the cap rule: the window [lo, hi] of angles φ (v = sin φ along the narrow axis),
// Gauss–Legendre node x in [-1, 1].
fn q_cap_node(x: f32, lo: f32, hi: f32, mu: vec2f, sd: vec2f) -> f32 {
    let ph = 0.5 * (lo + hi) + 0.5 * (hi - lo) * x;
    let v = sin(ph);
    let c = cos(ph);
    let z = (v - mu.x) / sd.x;
    let n = exp(-0.5 * z * z) / (sd.x * sqrt(2.0 * PI));
    return n * q_strip(mu.y, c, Q_INV_SQRT2 / sd.y) * c;
}

// The integral over the unit disk of a Gaussian of mean mu and axis stds sd (the narrower
// first), by the 8-point Gauss–Legendre rule over the ±3 std window of the first axis.
fn q_disk_share(mu: vec2f, sd: vec2f) -> f32 {
    let lo = asin(clamp(mu.x - 3.0 * sd.x, -1.0, 1.0));
    let hi = asin(clamp(mu.x + 3.0 * sd.x, -1.0, 1.0));
    if hi <= lo { return 0.0; }
    // Nodes and weights of the 8-point rule (Abramowitz & Stegun 25.4.30).
    var acc = 0.3626837833783620 * (q_cap_node(-0.1834346424956498, lo, hi, mu, sd) + q_cap_node(0.1834346424956498, lo, hi, mu, sd));
    acc += 0.3137066458778873 * (q_cap_node(-0.5255324099163290, lo, hi, mu, sd) + q_cap_node(0.5255324099163290, lo, hi, mu, sd));
    acc += 0.2223810344533745 * (q_cap_node(-0.7966664774136267, lo, hi, mu, sd) + q_cap_node(0.7966664774136267, lo, hi, mu, sd));
    acc += 0.1012285362903763 * (q_cap_node(-0.9602898564975363, lo, hi, mu, sd) + q_cap_node(0.9602898564975363, lo, hi, mu, sd));
    return clamp(acc * 0.5 * (hi - lo) / Q_MASS1D3, 0.0, 1.0);
}

// K for one flake of mirror direction r (unit, above the horizon).
fn q_region_share(rg: QRegion, r: vec3f) -> f32 {
    if rg.kind == Q_REG_MIRROR { return select(0.0, 1.0, q_area_hit(rg.al, r)); }
    if rg.kind == Q_REG_RECT {
        let nrm = cross(rg.al.ex, rg.al.ey);
        let dn = dot(r, nrm);
        if dn >= 0.0 { return 0.0; }
        let q = r * (dot(rg.al.center, nrm) / dn) - rg.al.center;
        let st = vec2f(dot(q, rg.al.ex) / dot(rg.al.ex, rg.al.ex), dot(q, rg.al.ey) / dot(rg.al.ey, rg.al.ey));
        // Beyond 3.5 std of the lobe outside an edge: nothing (below 3e-4 of a flake).
        if any((abs(st) - 1.0) * rg.k > vec2f(3.5 * Q_INV_SQRT2)) { return 0.0; }
        return q_strip(st.x, 1.0, rg.k.x) * q_strip(st.y, 1.0, rg.k.y);
    }
    let rc = dot(r, rg.wc);
    if rc <= 0.0 { return 0.0; }
    let u = vec2f(dot(r, rg.e1), dot(r, rg.e2)) / (rc * rg.tanb);
    let mu = vec2f(rg.rot.x * u.x + rg.rot.y * u.y, -rg.rot.y * u.x + rg.rot.x * u.y);
    let smax = max(rg.k.x, rg.k.y);
    let d = length(mu);
    if d >= 1.0 + 3.5 * smax { return 0.0; }
    if d <= 1.0 - 3.5 * smax { return 1.0; }
    // A region far smaller than the lobe (both stds above 5 semi-axes): the lobe is flat across
    // it, K = the unit disk's area times the lobe's density at mu, exp(-|mu / sd|² / 2) /
    // (2 sd.x sd.y); relative error about 1 / (4 sd²) (exactly that at mu = 0), below 1 %.
    if min(rg.k.x, rg.k.y) >= 5.0 {
        let z = mu / rg.k;
        return exp(-0.5 * dot(z, z)) / (2.0 * rg.k.x * rg.k.y);
    }
    // The narrower axis first (the rule's window along it).
    if rg.k.x <= rg.k.y { return q_disk_share(mu, rg.k); }
    return q_disk_share(mu.yx, rg.k.yx);
}

// The reference ∫ f cos dω over the emitter for one pixel, from pair `start` on: (value,
// the flakes' summed shares K, clipped, estimated) and where to resume, as reference_eval.
fn reference_eval_area(s: GlintSurface, al: AreaLight, wo: vec3f, start: u32) -> QPass {
    if wo.z <= 0.0 { return QPass(vec4f(0.0), Q_DONE); }
    let dist = length(al.center);
    let rb = q_area_bound(al);
    // Wholly below the horizon, or a rect seen from its back: nothing.
    if al.center.z + rb <= 0.0 { return QPass(vec4f(0.0), Q_DONE); }
    if al.shape != AREA_SPHERE && dot(al.center, cross(al.ex, al.ey)) >= 0.0 { return QPass(vec4f(0.0), Q_DONE); }
    var rg: QRegion;
    rg.al = al;
    rg.kind = Q_REG_MIRROR;
    // The disk box of the emitter's half-vectors (see above).
    var lo_d = vec2f(-1.0);
    var hi_d = vec2f(1.0);
    if dist > rb {
        let beta = asin(clamp(rb / dist, 0.0, 1.0));
        let wc = al.center / dist;
        let theta_c = acos(clamp(dot(wc, wo), -1.0, 1.0));
        let th = theta_c + beta;
        if th < PI - 1e-3 {
            let hc = normalize(wc + wo);
            let ext = beta / (2.0 * cos(0.5 * th)) * 1.001 + 1e-6 + 3.5 * Q_SIGMA;
            lo_d = max(hc.xy - ext, vec2f(-1.0));
            hi_d = min(hc.xy + ext, vec2f(1.0));
            if al.shape == AREA_SPHERE {
                // The cap's tangent basis (e1 toward wo) and the ellipse of its half vectors.
                var e1 = wo - wc * dot(wo, wc);
                if dot(e1, e1) < 1e-12 { e1 = select(cross(wc, vec3f(0.0, 0.0, 1.0)), cross(wc, vec3f(1.0, 0.0, 0.0)), abs(wc.z) > 0.9); }
                e1 = normalize(e1);
                let e2 = cross(wc, e1);
                let tb = tan(beta);
                let a = 0.5 * (q_hdisk(wc + tb * e1, wo) - q_hdisk(wc - tb * e1, wo));
                let b = 0.5 * (q_hdisk(wc + tb * e2, wo) - q_hdisk(wc - tb * e2, wo));
                // Singular values and right singular vectors of [a b]: the eigen-decomposition
                // of its Gram matrix [[p, q], [q, r]].
                let p = dot(a, a);
                let q = dot(a, b);
                let r = dot(b, b);
                let disc = sqrt(0.25 * (p - r) * (p - r) + q * q);
                let s1 = sqrt(max(0.5 * (p + r) + disc, 0.0));
                let s2 = sqrt(max(0.5 * (p + r) - disc, 0.0));
                let ang = 0.5 * atan2(2.0 * q, p - r);
                if s2 > 0.0 {
                    rg.kind = Q_REG_CAP;
                    rg.wc = wc;
                    rg.e1 = e1;
                    rg.e2 = e2;
                    rg.tanb = tb;
                    rg.rot = vec2f(cos(ang), sin(ang));
                    rg.k = Q_SIGMA / vec2f(s1, s2);
                }
            } else if al.shape == AREA_RECT {
                let a = 0.5 * (q_hdisk(al.center + al.ex, wo) - q_hdisk(al.center - al.ex, wo));
                let b = 0.5 * (q_hdisk(al.center + al.ey, wo) - q_hdisk(al.center - al.ey, wo));
                let cr = abs(a.x * b.y - a.y * b.x);
                if cr > 0.0 {
                    rg.kind = Q_REG_RECT;
                    rg.k = vec2f(cr / length(b), cr / length(a)) * (Q_INV_SQRT2 / Q_SIGMA);
                }
            }
        }
    }
    let fp = q_clip_cells(s);
    let r = q_flake_sum(s.uv, fp, vec2i(floor(lo_d / Q_BIN)), vec2i(floor(hi_d / Q_BIN)), vec2f(0.0), Q_MODE_AREA, rg, wo, start);
    let v = r.sum * fp.norm_k / (Q_LAMBDA * max(wo.z, COS_EPS));
    return QPass(vec4f(select(0.0, v, v == v && v < 3.0e38), r.hits, fp.clipped, r.estimated), r.next);
}

// ---- under the environment (issue 21) ----
//
// Each flake is a mirror reflecting the environment's radiance in its mirror direction
// r = 2 (wo.m) m - wo: the area light's estimator with the emitter's indicator replaced by
// the radiance L(r) (the environment is at infinity, so r alone says what a flake sees).
// With the footprint weight k the pixel value is
//   (1 / lambda) sum_j k(u_j - uv) L(r_j) G2(r_j, wo) F(wo.m_j) (wo.m_j) / (wo.z m_j.z),
// whose mean over the flake process is ∫ D G2 F L / (4 wo.z) dω: the smooth BRDF integrated
// over the environment (as under an area light; no lobe blur). Every flake reflects something,
// so the normal bins searched are all those where D is not negligible: the disk box of half
// side QE_BOX (kernel.rs: Beckmann tan θ <= 4 alpha, where D / D(0) = exp(-16); GGX the whole
// disk, its tails being heavy). The environment is the procedural sky (env.rs Sky), one
// channel, evaluated exactly per flake (no texels): sky and ground by Sky::sky_radiance, the
// sun as a disc of radiance QE_SUN_L about QE_SUN_DIR (world, the environment's rotation
// applied) of angular radius acos(QE_SUN_COS). The work per pixel is the flakes of its
// footprint: Q_BUDGET bounds it as for the other lights, except in the few normal bins that
// can reflect the sun (its half-vector box, as an area light's), whose flakes are all summed:
// so a pixel's sun flakes are exact and only the sky's many dim flakes may be a scaled subset
// (`estimated`); a deterministic seed as always.

// The pixel's tangent frame in world space (set by reference_eval_env).
var<private> qe_t: vec3f;
var<private> qe_b: vec3f;
var<private> qe_n: vec3f;
// Flakes of this pass that reflect the sun (what reference_eval_env reports as its count).
var<private> qe_sun_hits: f32;
// The normal bins that can reflect the sun (inclusive; empty without one): q_flake_sum
// evaluates every flake of these, never a Q_BUDGET subset.
var<private> qe_sun_b0: vec2i;
var<private> qe_sun_b1: vec2i;

// Sky and ground radiance in world direction d (unit; the sky depends on d.y only, so the
// rotation about +y does not change it): mix(horizon, zenith, y^0.4) above, ground below.
fn qe_sky(d: vec3f) -> f32 {
    if d.y >= 0.0 { return mix(QE_HORIZON, QE_ZENITH, pow(max(d.y, 1e-30), 0.4)); }
    return QE_GROUND;
}

// The environment's radiance in world direction d (unit): the sky plus the sun disc.
fn qe_radiance(d: vec3f) -> f32 {
    var l = qe_sky(d);
    if QE_SUN_L > 0.0 && dot(d, QE_SUN_DIR) >= QE_SUN_COS {
        l += QE_SUN_L;
        qe_sun_hits += 1.0;
    }
    return l;
}

// The reference ∫ f cos L dω over the environment for one pixel, from pair `start` on:
// (value, flakes evaluated that reflect the sun, clipped, estimated) and where to resume, as
// reference_eval.
fn reference_eval_env(s: GlintSurface, wo: vec3f, start: u32) -> QPass {
    if wo.z <= 0.0 { return QPass(vec4f(0.0), Q_DONE); }
    qe_sun_hits = 0.0;
    qe_t = s.t;
    qe_b = s.b;
    qe_n = s.n;
    let fp = q_clip_cells(s);
    var no_light: QRegion;
    let b = vec2f(QE_BOX);
    // The sun's half-vectors, as an area light's (reference_eval_area): the disc is the cone
    // of half-angle beta about its direction wc, whose half-vectors lie within
    // beta / (2 cos((theta_c + beta) / 2)) of wc's (theta_c the angle between wc and wo).
    qe_sun_b0 = vec2i(1);
    qe_sun_b1 = vec2i(0);
    if QE_SUN_L > 0.0 {
        let wc = normalize(vec3f(dot(QE_SUN_DIR, s.t), dot(QE_SUN_DIR, s.b), dot(QE_SUN_DIR, s.n)));
        let beta = acos(clamp(QE_SUN_COS, -1.0, 1.0));
        let th = acos(clamp(dot(wc, wo), -1.0, 1.0)) + beta;
        var lo_d = vec2f(-1.0);
        var hi_d = vec2f(1.0);
        if th < PI - 1e-3 {
            let hc = normalize(wc + wo);
            let ext = beta / (2.0 * cos(0.5 * th)) * 1.001 + 1e-6;
            lo_d = max(hc.xy - ext, vec2f(-1.0));
            hi_d = min(hc.xy + ext, vec2f(1.0));
        }
        qe_sun_b0 = vec2i(floor(lo_d / Q_BIN));
        qe_sun_b1 = vec2i(floor(hi_d / Q_BIN));
    }
    let r = q_flake_sum(s.uv, fp, vec2i(floor(-b / Q_BIN)), vec2i(floor(b / Q_BIN)), vec2f(0.0), Q_MODE_ENV, no_light, wo, start);
    let v = r.sum * fp.norm_k / (Q_LAMBDA * max(wo.z, COS_EPS));
    return QPass(vec4f(select(0.0, v, v == v && v < 3.0e38), qe_sun_hits, fp.clipped, r.estimated), r.next);
}
