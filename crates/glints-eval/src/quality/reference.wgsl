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
//   Q_ALPHA (vec2f), Q_NDF, Q_F0, Q_SEED, Q_PIX_SIGMA (pixels), Q_MAX_CELLS (cells per axis).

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

// What one flake adds to the pixel (0: nothing; a contribution is > 0). Point light
// (`area` false): the footprint weight times the flake lobe at the half vector's disk point
// `hd`. Area light: the footprint weight times G2 F (wo.m) / m.z when the flake's mirror
// direction hits the emitter `al` (see "under an area light" below).
fn q_flake_value(f: QFlake, uv: vec2f, fp: QFootprint, hd: vec2f, area: bool, al: AreaLight, wo: vec3f) -> f32 {
    if !f.keep { return 0.0; }
    let du = f.pu - uv;
    let q = fp.inv.x * du.x * du.x + 2.0 * fp.inv.y * du.x * du.y + fp.inv.z * du.y * du.y;
    if q >= 9.0 { return 0.0; }
    if !area {
        let dm = hd - f.m;
        let g = dot(dm, dm) / (Q_SIGMA * Q_SIGMA);
        return select(0.0, exp(-0.5 * q - 0.5 * g), g < 9.0);
    }
    let mz = sqrt(max(1.0 - dot(f.m, f.m), 0.0));
    if mz <= 0.0 { return 0.0; }
    let m = vec3f(f.m, mz);
    let om = dot(wo, m);
    if om <= 0.0 { return 0.0; }
    let r = 2.0 * om * m - wo;
    if r.z <= 0.0 || !q_area_hit(al, r) { return 0.0; }
    return exp(-0.5 * q) * smith_g2(r, wo, Q_ALPHA, Q_NDF) * fresnel_schlick(vec3f(Q_F0), om).x * om / mz;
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
// until Q_ITER_BUDGET: (sum, flakes that contributed, 1 if estimated from a subset (Q_BUDGET),
// the pair to resume from or Q_DONE). One loop for both lights, so both see the same
// flakes (same hash, same draws); each (cell, bin) draws from its own hash, so the order and
// the passes do not change which flakes are seen.
struct QSum {
    sum: f32,
    hits: f32,
    estimated: f32,
    next: u32,
}

fn q_flake_sum(uv: vec2f, fp: QFootprint, b0: vec2i, b1: vec2i, hd: vec2f, area: bool, al: AreaLight, wo: vec3f, start: u32) -> QSum {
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
            let ne = min(n, kmax);
            it += min(n, 200u) + ne;
            if ne < n { estimated = 1.0; }
            var part = 0.0;
            for (var k = 0u; k < ne; k += 1u) {
                let v = q_flake_value(q_draw_flake(cell, lo, dmax, &st), uv, fp, hd, area, al, wo);
                if v > 0.0 {
                    part += v;
                    hits += 1.0;
                }
            }
            sum += part * (f32(n) / f32(max(ne, 1u)));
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
    var no_light: AreaLight;
    let r = q_flake_sum(s.uv, fp, b0, b1, hd, false, no_light, wo, start);
    let d_disc = r.sum * fp.norm_k * norm_g / Q_LAMBDA;
    let f = fresnel_schlick(vec3f(Q_F0), dot(wi, h)).x;
    let v = d_disc * smith_g2(wi, wo, Q_ALPHA, Q_NDF) * f / (4.0 * max(wo.z, COS_EPS));
    return QPass(vec4f(select(0.0, v, v == v && v < 3.0e38), r.hits, fp.clipped, r.estimated), r.next);
}

// ---- under an area light (issue 20) ----
//
// Each flake is a mirror: it reflects the emitter toward the eye exactly when its mirror
// direction r = 2 (wo.m) m - wo hits the emitter's emitting side (ray/rect, ray/disk,
// ray/sphere from the shading point). The flake lobe is not used here: the light's extent is
// the smoothing, and a mirror flake is the exact limit of the point-light reference's lobe
// (Q_SIGMA -> 0). With the footprint weight k, the pixel value (∫ f cos dω over the emitter, the
// contract's method_eval_area; unitless) is
//   (1 / lambda) sum_j k(u_j - uv) [r_j hits] G2(r_j, wo) F(wo.m_j) (wo.m_j) / (wo.z m_j.z),
// whose mean over the flake process is ∫_H D(m) G2 F (wo.m) / wo.z dω_m over the half-vectors H
// of the emitter = ∫_light D G2 F / (4 wo.z) dω (dω = 4 (wo.h) dω_h): the smooth BRDF
// integrated over the light, as the point-light reference's mean is the smooth BRDF.
//
// The normal bins searched cover every half-vector of the emitter: its directions lie in the
// cone of half-angle beta = asin(R / |c|) about the centre direction (R the bounding radius),
// and along a great circle from the centre direction the half-vector h = normalize(w + wo)
// moves at most 1 / (2 cos(theta / 2)) as fast as w (theta the angle between w and wo; the
// tangential stretch of the half-angle map), so within beta / (2 cos((theta_c + beta) / 2)) of
// the centre's half-vector; disk coordinates move no more than the angle. Where the cone
// reaches -wo (theta_c + beta >= pi, or the point inside R), the whole disk is searched.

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

// The reference ∫ f cos dω over the emitter for one pixel, from pair `start` on: (value,
// flakes that reflect it, clipped, estimated) and where to resume, as reference_eval.
fn reference_eval_area(s: GlintSurface, al: AreaLight, wo: vec3f, start: u32) -> QPass {
    if wo.z <= 0.0 { return QPass(vec4f(0.0), Q_DONE); }
    let dist = length(al.center);
    let rb = q_area_bound(al);
    // Wholly below the horizon: nothing.
    if al.center.z + rb <= 0.0 { return QPass(vec4f(0.0), Q_DONE); }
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
            let ext = beta / (2.0 * cos(0.5 * th)) * 1.001 + 1e-6;
            lo_d = max(hc.xy - ext, vec2f(-1.0));
            hi_d = min(hc.xy + ext, vec2f(1.0));
        }
    }
    let fp = q_clip_cells(s);
    let r = q_flake_sum(s.uv, fp, vec2i(floor(lo_d / Q_BIN)), vec2i(floor(hi_d / Q_BIN)), vec2f(0.0), true, al, wo, start);
    let v = r.sum * fp.norm_k / (Q_LAMBDA * max(wo.z, COS_EPS));
    return QPass(vec4f(select(0.0, v, v == v && v < 3.0e38), r.hits, fp.clipped, r.estimated), r.next);
}
