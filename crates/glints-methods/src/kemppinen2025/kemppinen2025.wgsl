// kemppinen2025 — P. Kemppinen, L. Paulin, T. Thonat, J.-M. Thiery, J. Lehtinen, T. Boubekeur,
// "Evaluating and Sampling Glinty NDFs in Constant Time", SIGGRAPH Asia 2025.
//
// The surface is a 4D point process: every point is a facet with a position (2D UV, or 3D
// object space in the UV-free mode) and a normal, stored as a point of the unit square
// ("angular square") that a measure-preserving map sends onto the hemisphere. The process
// lives on an implicit multiscale grid: at level l the spatial cells are 2^l / sqrt(N) wide and
// the angular cells 2^-l, and every (spatial cell, angular cell) pair holds exactly one facet,
// placed by a hash of the pair (no memory, no precomputation). The footprint picks the level so
// that a spatial cell is a few filter widths wide; then a constant number of pairs (2x2 spatial
// x 2x2 angular per level, 2x2x2 x 2x2 in the UV-free mode, two levels) holds every facet
// likely to light the pixel. Facets outside those cells are added in expectation ("mean-field"
// compensation, the paper's compensation term), so the estimate converges to the smooth NDF
// D(h) of the base material as the footprint grows.
//
// Our choices where we differ from the authors' shader (all documented in README.md):
//  * angular square: the measure-preserving map (stretched normal for GGX, the Gaussian slope
//    CDF for Beckmann) followed by Shirley & Chiu's concentric map (JGT 2(3) 1997), so the unit
//    square is the whole hemisphere and the density of facets in it is uniform: square area per
//    steradian is exactly D(h) cos(theta_h). The authors use a Lambert disk inside the square.
//  * compensation of BOTH the spatial and angular tails (authors: angular only), and the level
//    blend uses a linear ramp whose expectation is known in closed form (authors: smoothstep),
//    so the expected NDF is D(h) exactly, up to the axis-aligned approximation of the spatial
//    block mass (see kemppinen2025_block_mass_s).
//  * the angular lattice is not clamped to the square: the facets beyond it only contribute
//    their kernels' tails, which keeps the expectation exact near grazing half-vectors.

// Lowest and highest grid level. Level 0 has one angular cell (the whole hemisphere); above 20
// the angular cells (2^-20 of the square) approach f32 resolution of the square coordinate.
const KEMPPINEN2025_LEVEL_MIN: f32 = 0.0;
const KEMPPINEN2025_LEVEL_MAX: f32 = 20.0;
// Width of the level-blend ramp (the authors' smoothstep spans r +- 0.1).
const KEMPPINEN2025_RAMP: f32 = 0.2;
// Floor of the kernels' variance, in cell units squared: keeps inverses finite for degenerate
// footprints; any floor keeps the expectation exact (every kernel stays normalized).
const KEMPPINEN2025_VAR_FLOOR: f32 = 1e-6;
// Variance of the filter across the surface in the UV-free mode, in cell units squared:
// 1/(2 pi) makes the peak of the normal Gaussian 1/cell, so a facet lying on the surface weighs
// as much as in the 2D mode (same density per unit area). The 2D mode uses the same value on a
// dummy third axis, which cancels.
const KEMPPINEN2025_NORMAL_VAR: f32 = 0.15915494309189535;
// Largest facet-kernel std in the angular square: a kernel wider than a quarter of the
// hemisphere's map is no glint any more.
const KEMPPINEN2025_SIGMA_A_MAX: f32 = 0.25;
// Largest kernel std once widened by an area light's half-vector region (eval_area): the whole
// square; a wider kernel puts its mass in the compensation term anyway.
const KEMPPINEN2025_SIGMA_AREA_MAX: f32 = 1.0;

// Parameters (table and units: mod.rs, `glint_params!`; layout checked against it by tests).
struct Kemppinen2025Params {
    log_density: f32,
    microfacet_roughness: f32,
    filter_size: f32,
    particle_saturation: f32,
    uv_free: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

struct Kemppinen2025Pixel {
    // Per level: x = level l, y = expected presence E(w) of its facets (0 = level skipped),
    // z = spatial resolution (cells per UV or object unit), w = roulette weight w.
    level: array<vec4f, 2>,
    // Per level: inverse covariance of the pixel filter in spatial-cell units.
    inv_cov: array<mat3x3f, 2>,
    // Per level: xyz = position minus its nearest cell corner (cell units), w = normalization
    // 1 / ((2 pi)^(3/2) sqrt(det cov)).
    frac: array<vec4f, 2>,
    // Per level: mass of the filter inside the evaluated block of spatial cells.
    mass_s: vec2f,
    // 4 spatial cells (UV) or 8 (UV-free).
    cells_s: u32,
    // (cos, sin) of the angle from the tangent frame's x to the azimuth reference of the facet
    // normals: (1, 0) in the UV mode; in the UV-free mode with isotropic roughness, the
    // UV-independent frame of kemppinen2025_reference.
    rot: vec2f,
    // Index 8 k + js (level k, spatial cell js < cells_s <= 8): the first hash round of the
    // facets of that spatial cell (kemppinen2025_cell_hash). It depends on the spatial cell, the
    // level and the seed only, so prepare computes it once; per light, kemppinen2025_facet does
    // the two rounds that depend on the angular cell (which follows h). 16 x 3 words.
    hash_s: array<vec3u, 16>,
}

// ---------------------------------------------------------------------------------------
// Small numerics.

fn kemppinen2025_phi(x: f32) -> f32 {
    return 0.5 + 0.5 * erf_approx(x * 0.7071067811865476);
}

// Mass of N(0, sigma^2) over [lo, hi].
fn kemppinen2025_interval(lo: f32, hi: f32, sigma: f32) -> f32 {
    return max(kemppinen2025_phi(hi / sigma) - kemppinen2025_phi(lo / sigma), 0.0);
}

// Q(u) = integral of the ramp clamp(t / RAMP + 1/2, 0, 1) from -inf to u.
fn kemppinen2025_ramp_integral(u: f32) -> f32 {
    let d = KEMPPINEN2025_RAMP;
    if u <= -0.5 * d { return 0.0; }
    if u >= 0.5 * d { return u; }
    let a = u + 0.5 * d;
    return a * a / (2.0 * d);
}

// Roulette [paper: level blend]: a facet of a level with weight w is present with amount
// p(w, r) = clamp((w - t)/RAMP + 1/2, 0, 1), threshold t = RAMP/2 + (1 - RAMP) r, r uniform
// per facet. p(0, r) = 0 and p(1, r) = 1, and glints fade in over a short range of w
// instead of cross-fading all at once (no popping, no ghosting).
fn kemppinen2025_presence(w: f32, r: f32) -> f32 {
    let d = KEMPPINEN2025_RAMP;
    let t = 0.5 * d + (1.0 - d) * r;
    return clamp((w - t) / d + 0.5, 0.0, 1.0);
}

// E_r[p(w, r)] = (Q(w - RAMP/2) - Q(w - 1 + RAMP/2)) / (1 - RAMP): w on [RAMP, 1 - RAMP],
// and E(w) + E(1 - w) = 1 exactly (the ramp is odd about its centre), so two blended levels
// always sum to one facet per pair in expectation.
fn kemppinen2025_expected_presence(w: f32) -> f32 {
    let d = KEMPPINEN2025_RAMP;
    return (kemppinen2025_ramp_integral(w - 0.5 * d) - kemppinen2025_ramp_integral(w - 1.0 + 0.5 * d)) / (1.0 - d);
}

fn kemppinen2025_inverse3(a: mat3x3f, det: f32) -> mat3x3f {
    // Adjugate / det (WGSL has no inverse()); a is symmetric positive definite here.
    let c0 = cross(a[1], a[2]);
    let c1 = cross(a[2], a[0]);
    let c2 = cross(a[0], a[1]);
    return transpose(mat3x3f(c0, c1, c2)) * (1.0 / det);
}

// ---------------------------------------------------------------------------------------
// The angular square: h <-> y in [0, 1]^2, area-preserving up to the constant D(h) cos(theta_h).

// Shirley & Chiu concentric map, square [-1, 1]^2 -> unit disk, and its inverse.
fn kemppinen2025_square_to_disk(s: vec2f) -> vec2f {
    if s.x == 0.0 && s.y == 0.0 { return vec2f(0.0); }
    var r: f32;
    var phi: f32;
    if abs(s.x) > abs(s.y) {
        r = s.x;
        phi = 0.7853981633974483 * (s.y / s.x);
    } else {
        r = s.y;
        phi = 1.5707963267948966 - 0.7853981633974483 * (s.x / s.y);
    }
    return r * vec2f(cos(phi), sin(phi));
}

fn kemppinen2025_disk_to_square(x: vec2f) -> vec2f {
    let r = length(x);
    if r == 0.0 { return vec2f(0.0); }
    var phi = atan2(x.y, x.x);
    if phi < -0.7853981633974483 { phi += 2.0 * PI; }
    let q = 0.7853981633974483;
    if phi < q { return vec2f(r, r * phi / q); }
    if phi < 3.0 * q { return vec2f(-r * (phi - 2.0 * q) / q, r); }
    if phi < 5.0 * q { return vec2f(-r, -r * (phi - 4.0 * q) / q); }
    return vec2f(r * (phi - 6.0 * q) / q, -r);
}

// Half-vector -> unit disk, uniform disk <-> facet normals distributed as D(h) cos(theta_h).
// GGX: the stretched normal's xy (a cosine-distributed stretched normal is GGX; Heitz 2014 §5).
// Beckmann: stretched slopes m are Gaussian, P(|m| < r) = 1 - exp(-r^2), so radius
// sqrt(1 - exp(-|m|^2)) along m is uniform on the disk.
fn kemppinen2025_to_disk(h: vec3f, alpha: vec2f, ndf: u32) -> vec2f {
    let hz = max(h.z, 1e-7);
    if ndf == NDF_BECKMANN {
        let m = vec2f(h.x / alpha.x, h.y / alpha.y) / hz;
        let t2 = dot(m, m);
        var q: f32;
        if t2 < 1e-4 {
            q = sqrt(1.0 - 0.5 * t2 + t2 * t2 / 6.0);  // sqrt((1 - e^-t2)/t2), series
        } else if t2 > 80.0 {
            q = inverseSqrt(t2);                      // e^-t2 below f32 resolution
        } else {
            q = sqrt((1.0 - exp(-t2)) / t2);
        }
        return m * q;
    }
    return normalize(vec3f(h.x / alpha.x, h.y / alpha.y, hz)).xy;
}

fn kemppinen2025_from_disk(x: vec2f, alpha: vec2f, ndf: u32) -> vec3f {
    let r2 = min(dot(x, x), 1.0 - 1e-7);
    if ndf == NDF_BECKMANN {
        var t2: f32;
        if r2 < 1e-4 { t2 = r2 + 0.5 * r2 * r2; } else { t2 = -log(1.0 - r2); }
        var k = 1.0;
        if r2 > 0.0 { k = sqrt(t2 / r2); }
        let m = x * k;
        return normalize(vec3f(m.x * alpha.x, m.y * alpha.y, 1.0));
    }
    let u = vec3f(x, sqrt(max(1.0 - dot(x, x), 0.0)));
    return normalize(vec3f(u.x * alpha.x, u.y * alpha.y, u.z));
}

fn kemppinen2025_to_square(h: vec3f, alpha: vec2f, ndf: u32) -> vec2f {
    return clamp(0.5 * kemppinen2025_disk_to_square(kemppinen2025_to_disk(h, alpha, ndf)) + 0.5, vec2f(0.0), vec2f(1.0));
}

fn kemppinen2025_from_square(y: vec2f, alpha: vec2f, ndf: u32) -> vec3f {
    return kemppinen2025_from_disk(kemppinen2025_square_to_disk(2.0 * y - 1.0), alpha, ndf);
}

// Square area per steradian of half-vectors at h: disk area pi D cos dw over the square's
// 1 = pi / pi, so dA_square = D(h) cos(theta_h) dw.
fn kemppinen2025_jacobian(h: vec3f, alpha: vec2f, ndf: u32) -> f32 {
    return ndf_eval(h, alpha, ndf) * max(h.z, 0.0);
}

// Std of one facet's kernel in the square: microfacet_roughness radians at h, through the local
// scale sqrt(dA_square / dw) [paper: the authors' sigma_a = d * glint_alpha^2].
fn kemppinen2025_sigma_a(p: Kemppinen2025Params, h: vec3f, alpha: vec2f, ndf: u32) -> f32 {
    return clamp(p.microfacet_roughness * sqrt(kemppinen2025_jacobian(h, alpha, ndf)), 1e-6, KEMPPINEN2025_SIGMA_A_MAX);
}

// ---------------------------------------------------------------------------------------
// The implicit point process: one facet per (spatial cell, angular cell, level).

struct Kemppinen2025Facet {
    // Position in its spatial cell, [0, 1)^3 (z unused in the UV mode).
    pos: vec3f,
    // Position in its angular cell, [0, 1)^2.
    dir: vec2f,
    // Roulette threshold, uniform [0, 1), and the key of the colour hue's hash.
    roulette: f32,
    hue_key: u32,
}

// pcg3d (hash.wgsl) of the spatial cell salted with level and seed: the first of the facet's
// hash rounds (light-independent: prepare stores it in Kemppinen2025Pixel.hash_s).
// Constants: odd 32-bit mixers.
fn kemppinen2025_cell_hash(cs: vec3i, level: f32, seed: u32) -> vec3u {
    let l = u32(level);
    return pcg3d(vec3u(bitcast<u32>(cs.x) ^ seed, bitcast<u32>(cs.y) ^ (l * 0x9E3779B9u), bitcast<u32>(cs.z) + 0x85EBCA6Bu * (l + 1u)));
}

// The facet of (spatial cell, angular cell ca): pcg3d of the angular cell salted with the cell
// hash a, then a third round gives the remaining numbers. The hue's own hash is
// kemppinen2025_hue (only coloured particles need it).
// Its two light-dependent hash rounds as raw words (kemppinen2025_ndf reads them directly).
fn kemppinen2025_hash_b(a: vec3u, ca: vec2i) -> vec3u {
    return pcg3d(vec3u(bitcast<u32>(ca.x) ^ a.x, bitcast<u32>(ca.y) ^ a.y, a.z));
}

fn kemppinen2025_hash_c(b: vec3u) -> vec3u {
    return pcg3d(b ^ vec3u(0x68E31DA4u, 0xB5297A4Du, 0x1B56C4E9u));
}

fn kemppinen2025_facet(a: vec3u, ca: vec2i) -> Kemppinen2025Facet {
    let b = kemppinen2025_hash_b(a, ca);
    let c = kemppinen2025_hash_c(b);
    var f: Kemppinen2025Facet;
    f.pos = vec3f(u32_to_unit(b.x), u32_to_unit(b.y), u32_to_unit(b.z));
    f.dir = vec2f(u32_to_unit(c.x), u32_to_unit(c.y));
    f.roulette = u32_to_unit(c.z);
    f.hue_key = b.x ^ c.y;
    return f;
}

fn kemppinen2025_hue(f: Kemppinen2025Facet) -> f32 {
    return hash_unit(f.hue_key);
}

// Colour of a particle (individually coloured particles): 1 + s cos(2 pi (hue - k/3)) per
// channel k. Each channel averages to exactly 1 over the hue, so colours leave the expected BRDF
// unchanged; s <= 1 keeps them non-negative.
fn kemppinen2025_colour(hue: f32, s: f32) -> vec3f {
    let a = 2.0 * PI * hue;
    return vec3f(1.0) + s * cos(vec3f(a, a - 2.0943951023931953, a - 4.1887902047863905));
}

// Offsets of the evaluated spatial cells: j's bits pick the lower (-1) or upper (0) cell on
// each axis around the nearest corner.
fn kemppinen2025_offset_s(j: u32) -> vec3i {
    return vec3i(i32(j & 1u), i32((j >> 1u) & 1u), i32((j >> 2u) & 1u)) - vec3i(1, 1, 1);
}

// Azimuth reference of the UV-free mode: a tangent built from the normal alone, so the facet
// normals do not follow the UV tangents (which turn or jump at UV seams, and a rotation of
// the frame moves every half-vector to other angular cells). Frisvad's construction (JGT 16(2)
// 2012, "Building an orthonormal basis from a 3D unit vector without normalization") with the
// axes permuted so its one singular direction is world -y (surfaces facing straight down).
// The normal is world-space (the contract has no object frame for normals): rotating an
// object re-rolls its glints' normals; static and moving-without-rotation objects are stable.
fn kemppinen2025_reference(s: GlintSurface) -> vec2f {
    let n = s.n;
    let c = 1.0 + n.y;
    var t: vec3f;
    if c < 1e-4 {
        t = vec3f(1.0, 0.0, 0.0);
    } else {
        // Frisvad in (a, b, c) = (x, z, y): t = (1 - a^2/(1+c), -a b/(1+c), -a).
        t = vec3f(1.0 - n.x * n.x / c, -n.x, -n.x * n.z / c);
    }
    let r = vec2f(dot(t, s.t), dot(t, s.b));
    let l = length(r);
    return select(vec2f(1.0, 0.0), r / l, l > 1e-6);
}

// Half-vector from the tangent frame to the reference frame (isotropic roughness only) and back.
fn kemppinen2025_to_ref(px: Kemppinen2025Pixel, h: vec3f) -> vec3f {
    return vec3f(px.rot.x * h.x + px.rot.y * h.y, -px.rot.y * h.x + px.rot.x * h.y, h.z);
}

fn kemppinen2025_from_ref(px: Kemppinen2025Pixel, h: vec3f) -> vec3f {
    return vec3f(px.rot.x * h.x - px.rot.y * h.y, px.rot.y * h.x + px.rot.x * h.y, h.z);
}

// ---------------------------------------------------------------------------------------
// Prepare: footprint, levels, spatial cell block (light-independent).

fn kemppinen2025_prepare(p: Kemppinen2025Params, s: GlintSurface, m: Material) -> Kemppinen2025Pixel {
    var px: Kemppinen2025Pixel;
    let seed = m.seed * 0x27D4EB2Du + 0x165667B1u;
    px.rot = vec2f(1.0, 0.0);
    if m.glints == 0u { return px; }
    // Anisotropic lobes are defined in the UV tangent frame and keep it.
    if p.uv_free != 0u && m.alpha.x == m.alpha.y {
        px.rot = kemppinen2025_reference(s);
    }

    // 1. Spatial coordinate and its per-pixel Jacobian: UV (z = 0), or object-space position
    // in the UV-free mode (no seams where the UVs have them). |values| beyond 1e15 mean
    // nothing and would overflow the squares.
    let big = 1e15;
    var x: vec3f;
    var a: vec3f;
    var b: vec3f;
    var n = vec3f(0.0, 0.0, 1.0);
    if p.uv_free != 0u {
        x = s.pos_obj;
        a = clamp(s.dpos_dx, vec3f(-big), vec3f(big));
        b = clamp(s.dpos_dy, vec3f(-big), vec3f(big));
        px.cells_s = 8u;
    } else {
        x = vec3f(s.uv, 0.0);
        a = vec3f(clamp(s.duv_dx, vec2f(-big), vec2f(big)), 0.0);
        b = vec3f(clamp(s.duv_dy, vec2f(-big), vec2f(big)), 0.0);
        px.cells_s = 4u;
    }
    // Pixel filter: a Gaussian of std filter_size pixels mapped through [a b]
    // [paper: pixel filter sigma_s = (f J)(f J)^T]. Its major semi-axis sets the level.
    let f = p.filter_size;
    let g00 = dot(a, a);
    let g01 = dot(a, b);
    let g11 = dot(b, b);
    let tr = 0.5 * (g00 + g11);
    let lmax = tr + sqrt(max(tr * tr - (g00 * g11 - g01 * g01), 0.0));
    let major = f * sqrt(max(lmax, 0.0));
    if p.uv_free != 0u {
        let c = cross(a, b);
        let cl = length(c);
        // No tangent plane (parallel or zero derivatives): the across-surface term is isotropic.
        n = select(vec3f(0.0), c / cl, cl > 1e-30 && cl < 1e30);
    }

    // 2. Level [paper: QueryLod]: lambda = log2(major * sqrt(N)) + 2^f, so a spatial cell is
    // 2^(2^f) filter stds wide (3.1 at f = 0.7); the two nearest levels are blended.
    let res = exp(0.5 * p.log_density); // sqrt(N): finest cells per unit
    let lambda = clamp(log2(max(major * res, 1e-30)) + exp2(f), KEMPPINEN2025_LEVEL_MIN, KEMPPINEN2025_LEVEL_MAX);
    let l0 = floor(lambda);
    let t = lambda - l0;
    for (var k = 0u; k < 2u; k++) {
        let l = l0 + f32(k);
        let w = select(1.0 - t, t, k == 1u);
        let res_s = res * exp2(-l);
        px.level[k] = vec4f(l, kemppinen2025_expected_presence(w), res_s, w);
        // 3. Filter covariance in this level's cell units, plus the across-surface term
        // (UV-free) or the dummy third axis (UV), plus the floor.
        let ac = a * (f * res_s);
        let bc = b * (f * res_s);
        // Footprints beyond 1e4 cells are all compensation: cap so the squares stay finite.
        let acn = ac * min(1.0, 1e4 / max(length(ac), 1e-30));
        let bcn = bc * min(1.0, 1e4 / max(length(bc), 1e-30));
        var cov = mat3x3f(acn * acn.x + bcn * bcn.x, acn * acn.y + bcn * bcn.y, acn * acn.z + bcn * bcn.z);
        if p.uv_free != 0u && dot(n, n) > 0.0 {
            cov += KEMPPINEN2025_NORMAL_VAR * mat3x3f(n * n.x, n * n.y, n * n.z);
        } else if p.uv_free != 0u {
            cov += KEMPPINEN2025_NORMAL_VAR * mat3x3f(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        } else {
            cov[2][2] += KEMPPINEN2025_NORMAL_VAR;
        }
        cov += KEMPPINEN2025_VAR_FLOOR * mat3x3f(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        let det = max(determinant(cov), 1e-30);
        px.inv_cov[k] = kemppinen2025_inverse3(cov, det);
        // 4. Nearest cell corner and the offset from it (cell units, in [-1/2, 1/2]).
        let tc = x * res_s;
        let base = round(tc);
        let fr = select(tc - base, vec3f(tc.xy - base.xy, 0.0), p.uv_free == 0u);
        let base_i = vec3i(clamp(base, vec3f(-2e9), vec3f(2e9)));
        for (var js = 0u; js < px.cells_s; js++) {
            px.hash_s[8u * k + js] = kemppinen2025_cell_hash(base_i + kemppinen2025_offset_s(js), l, seed);
        }
        px.frac[k] = vec4f(fr, 1.0 / (15.749609945722419 * sqrt(det))); // (2 pi)^(3/2)
        // 5. Filter mass inside the evaluated block [corner - 1, corner + 1) on each axis, from the
        // marginal stds (exact for axis-aligned footprints; an approximation otherwise).
        var ms = kemppinen2025_interval(-1.0 - fr.x, 1.0 - fr.x, sqrt(cov[0][0])) * kemppinen2025_interval(-1.0 - fr.y, 1.0 - fr.y, sqrt(cov[1][1]));
        if p.uv_free != 0u {
            ms *= kemppinen2025_interval(-1.0 - fr.z, 1.0 - fr.z, sqrt(cov[2][2]));
        }
        px.mass_s[k] = ms;
    }
    return px;
}

// ---------------------------------------------------------------------------------------
// The filtered NDF at h.

struct Kemppinen2025Ndf {
    // D(h) of the footprint, per colour channel (particles may be coloured).
    d: vec3f,
    // Facets evaluated (the constant cost the tests check).
    visited: u32,
    // The filtered sum alone, d / D_smooth(h) (expectation 1; kemppinen2025_eval_area's factor).
    s: vec3f,
}

// Kernel product of one facet without the level's constant normalizations (Kemppinen2025Pixel
// frac.w and the angular norm_a, applied once per level by kemppinen2025_ndf):
// presence x exp(-(spatial quadratic form q + angular |da|^2 / var) / 2). One exp for both
// kernels: exp(-q/2) exp(-r/2) = exp(-(q + r)/2). q and |da|^2 / var come in units of 2^-24
// cell (see kemppinen2025_ndf), with the form's matrix and 1 / var scaled by 2^-48: the same
// products.
fn kemppinen2025_facet_g(pres: f32, q: f32, da_q: vec2f, inv_va_q: f32) -> f32 {
    return pres * exp(-0.5 * (q + dot(da_q, da_q) * inv_va_q));
}

// Colour of one facet term (particle_saturation > 0 only: at 0 every colour is exactly 1, and
// kemppinen2025_ndf sums the plain terms, skipping the hue hash and three cosines).
fn kemppinen2025_facet_colour(p: Kemppinen2025Params, b: vec3u, c: vec3u) -> vec3f {
    return kemppinen2025_colour(hash_unit(b.x ^ c.y), p.particle_saturation);
}

// Units of 2^-24 cell: a facet's position and direction in its cell are its hash words' top
// 24 bits times 2^-24 (u32_to_unit); offsets are taken in units of 2^-24 cell instead (the
// integers as they are, the pixel's offsets and cell corners times 2^24, the quadratic forms'
// matrices times 2^-48). Scaling by powers of two is exact in f32 (|offsets| < 2^26 cannot
// overflow; a matrix entry would underflow only below 3e-24, and the diagonal is >= 5e-9 even
// for the largest footprints (covariance <= 2e8), so such an entry moves q by less than its
// rounding), so every sum and product is the former one times a power of two and rounds the
// same: the same result, 4 multiplies fewer per facet.
const KEMPPINEN2025_Q: f32 = 16777216.0;
const KEMPPINEN2025_Q2_INV: f32 = 3.552713678800501e-15; // 2^-48

fn kemppinen2025_ndf(p: Kemppinen2025Params, px: Kemppinen2025Pixel, m: Material, h_tan: vec3f) -> Kemppinen2025Ndf {
    return kemppinen2025_ndf_wide(p, px, m, h_tan, 0.0);
}

// The filtered NDF with every facet's angular kernel widened by the variance `extra_var` (in
// units of the angular square, squared): a facet kernel convolved with a region of that
// second moment (kemppinen2025_eval_area). 0: the plain filtered NDF, the same operations.
fn kemppinen2025_ndf_wide(p: Kemppinen2025Params, px: Kemppinen2025Pixel, m: Material, h_tan: vec3f, extra_var: f32) -> Kemppinen2025Ndf {
    var out: Kemppinen2025Ndf;
    out.d = vec3f(0.0);
    if h_tan.z <= 0.0 { return out; }
    let h = kemppinen2025_to_ref(px, h_tan);
    let y = kemppinen2025_to_square(h, m.alpha, m.ndf);
    // D(h) once: the kernel width (kemppinen2025_sigma_a, through the Jacobian D cos) and the
    // final scale share it.
    let d_smooth = ndf_eval(h, m.alpha, m.ndf);
    var sigma_a = clamp(p.microfacet_roughness * sqrt(d_smooth * max(h.z, 0.0)), 1e-6, KEMPPINEN2025_SIGMA_A_MAX);
    if extra_var > 0.0 {
        sigma_a = min(sqrt(sigma_a * sigma_a + extra_var), KEMPPINEN2025_SIGMA_AREA_MAX);
    }
    var sum = vec3f(0.0);
    for (var k = 0u; k < 2u; k++) {
        let lv = px.level[k];
        if lv.y <= 0.0 { continue; }
        // Angular cells of this level: res_a = 2^l per unit of the square.
        let res_a = exp2(lv.x);
        let ta = y * res_a;
        let base_a = round(ta);
        let fa = ta - base_a;
        let sa = max(sigma_a * res_a, 1e-3);
        let inv_va = 1.0 / (sa * sa);
        let norm_a = inv_va / (2.0 * PI);
        let ba = vec2i(base_a);
        let fs = px.frac[k];
        let ic = px.inv_cov[k] * KEMPPINEN2025_Q2_INV;
        // The UV mode's filter has no cross terms with its dummy third axis (prepare) and the
        // offsets' z is 0 there, so its quadratic form is the 2x2 block's, exactly.
        let ic2 = mat2x2f(ic[0].xy, ic[1].xy);
        // Units of 2^-24 cell (KEMPPINEN2025_Q).
        let fs_q = fs.xyz * KEMPPINEN2025_Q;
        let fa_q = fa * KEMPPINEN2025_Q;
        let inv_va_q = inv_va * KEMPPINEN2025_Q2_INV;
        let coloured = p.particle_saturation != 0.0;
        var lsum = vec3f(0.0);
        var gsum = 0.0;
        for (var ja = 0u; ja < 4u; ja++) {
            let oa = vec2i(i32(ja & 1u), i32(ja >> 1u)) - vec2i(1, 1);
            let ca = ba + oa;
            let oa_q = vec2f(oa) * KEMPPINEN2025_Q;
            // Two copies of the spatial loop with constant trip counts (4 or 8 cells), so the
            // cell hashes are read at constant indices.
            if px.cells_s == 4u {
                for (var js = 0u; js < 4u; js++) {
                    let b = kemppinen2025_hash_b(px.hash_s[8u * k + js], ca);
                    let c = kemppinen2025_hash_c(b);
                    let pres = kemppinen2025_presence(lv.w, u32_to_unit(c.z));
                    if pres <= 0.0 { continue; }
                    // Offsets from the facet (position b.xy, direction c.xy), spatial and angular.
                    let ds = fs_q.xy - (vec2f(kemppinen2025_offset_s(js).xy) * KEMPPINEN2025_Q + vec2f(b.xy >> vec2u(8u)));
                    let da = fa_q - (oa_q + vec2f(c.xy >> vec2u(8u)));
                    let g = kemppinen2025_facet_g(pres, dot(ds, ic2 * ds), da, inv_va_q);
                    if coloured { lsum += g * kemppinen2025_facet_colour(p, b, c); } else { gsum += g; }
                }
            } else {
                for (var js = 0u; js < 8u; js++) {
                    let b = kemppinen2025_hash_b(px.hash_s[8u * k + js], ca);
                    let c = kemppinen2025_hash_c(b);
                    let pres = kemppinen2025_presence(lv.w, u32_to_unit(c.z));
                    if pres <= 0.0 { continue; }
                    let ds = fs_q - (vec3f(kemppinen2025_offset_s(js)) * KEMPPINEN2025_Q + vec3f(b >> vec3u(8u)));
                    let da = fa_q - (oa_q + vec2f(c.xy >> vec2u(8u)));
                    let g = kemppinen2025_facet_g(pres, dot(ds, ic * ds), da, inv_va_q);
                    if coloured { lsum += g * kemppinen2025_facet_colour(p, b, c); } else { gsum += g; }
                }
            }
        }
        // One of the two sums is zero (x + 0 = x: the same as summing vec3f(g) per facet).
        lsum += vec3f(gsum);
        out.visited += 4u * px.cells_s;
        sum += (fs.w * norm_a) * lsum;
        // Compensation [paper: glint_compensation]: the facets outside the evaluated block, in
        // expectation. Per unit (cell x cell) every pair holds one facet, so the expected sum
        // of all kernels is 1; the block holds mass_s * mass_a of it.
        let mass_a = kemppinen2025_interval(-1.0 - fa.x, 1.0 - fa.x, sa) * kemppinen2025_interval(-1.0 - fa.y, 1.0 - fa.y, sa);
        sum += vec3f(lv.y * max(1.0 - px.mass_s[k] * mass_a, 0.0));
    }
    // In cell units the kernels' normalizations and the facet density cancel
    // (res_s^2 res_a^2 = N per unit UV area and unit square), so D = D_smooth(h) * sum.
    out.d = d_smooth * sum;
    out.s = sum;
    return out;
}

fn kemppinen2025_eval(p: Kemppinen2025Params, px: Kemppinen2025Pixel, m: Material, wi: vec3f, wo: vec3f) -> vec3f {
    if m.glints == 0u {
        return microfacet_specular_cos(wi, wo, m.alpha, m.ndf, material_f0(m));
    }
    if wi.z <= 0.0 || wo.z <= 0.0 { return vec3f(0.0); }
    let h = normalize(wi + wo);
    let d = kemppinen2025_ndf(p, px, m, h).d;
    // Cook–Torrance with the filtered NDF, the base lobe's Smith G2 and Schlick's Fresnel.
    let g = smith_g2(wi, wo, m.alpha, m.ndf);
    let fr = fresnel_schlick(material_f0(m), dot(wi, h));
    return max(fr * d * (g / (4.0 * max(wo.z, COS_EPS))), vec3f(0.0));
}

// Area lights (issue 20): the probability of a facet's normal falling in the light's
// half-vector region H (Kneiphof & Klein 2024's idea, on this method's point process; our own
// formulation). The square is measure-preserving: square area per steradian of half vectors is
// D(h) cos θh, so H maps to a region of area a_H = ∫_H D cos θh dω_h of the square, around the
// half vector h of the representative direction ω. A facet reflects light of the emitter where
// its angular kernel overlaps that region: the kernel convolved with the region's indicator. We
// approximate the region by an isotropic disk of area a_H around y(h) (a cap, as deliot2023's
// small-light case) and the convolution by a Gaussian of the same second moment: each kernel's
// variance grows by the disk's per-axis variance a_H / (4π) (kemppinen2025_ndf_wide). The
// widened kernels stay normalized and the compensation term uses the same width, so the filtered
// sum keeps its expectation 1, and the value is
//     I × sum_wide(h),     I = ∫ f_s cos dω over the light (LTC, area_smooth_specular),
// whose expectation is I. a_H comes from I as p_H in deliot2023_eval_area:
// a_H ≈ (I / F) cos θo cos θh / (G2 ω·h) (channel sums, F and G2 at ω). As the light shrinks,
// a_H → 0, the kernels are the point light's and I → the point eval's smooth value × Ω: the
// point-light image. No switch: the widening is continuous in the light's size. Larger lights
// light more facets per pixel (more, dimmer-per-facet glints), converging to I.
fn kemppinen2025_eval_area(p: Kemppinen2025Params, px: Kemppinen2025Pixel, m: Material, light: AreaLight, wo: vec3f) -> vec3f {
    let f0 = material_f0(m);
    let smooth_i = area_smooth_specular(light, wo, m.alpha, m.ndf, f0);
    if m.glints == 0u { return smooth_i; }
    if wo.z <= 0.0 { return vec3f(0.0); }
    let w = area_representative_dir(light, wo, m.alpha);
    if w.z <= 0.0 { return smooth_i; }
    let h = normalize(w + wo);
    if !(h.z > COS_EPS) { return smooth_i; }
    let wh = max(dot(w, h), COS_EPS);
    let f = fresnel_schlick(f0, wh);
    let i1 = (smooth_i.x + smooth_i.y + smooth_i.z) / max(f.x + f.y + f.z, 1e-6);
    let g2 = max(smith_g2(w, wo, m.alpha, m.ndf), 1e-6);
    let a_h = clamp(i1 * wo.z * h.z / (g2 * wh), 0.0, 1.0);
    let s = kemppinen2025_ndf_wide(p, px, m, h, a_h * (0.25 * INV_PI)).s;
    let res = smooth_i * s;
    let ok = (res >= vec3f(0.0)) & (res < vec3f(1e30));
    return select(vec3f(0.0), res, ok);
}

// ---------------------------------------------------------------------------------------
// Importance sampling [paper: sampling]. A mixture with an exact pdf, constant cost:
//  1. pick a level with probability E(w) (the same split as the NDF);
//  2. pick y0 uniform in the square (= the smooth lobe, pdf D cos) and its nearest angular
//     corner v; among the 4 x cells_s facets around v pick one uniformly and accept it with
//     probability a = presence x (filter value / filter peak) in [0, 1];
//  3. accepted: y uniform in a disk of radius R = 2 sigma_a (at most one angular cell and 1/2)
//     around the facet, folded back into the square at its edges; rejected: y = y0.
// pdf_y(y) sums, per level, the facets of the 3x3 angular cells around y (the only ones whose
// disk can reach y) with their selection probabilities, plus the rejection mass at y0 = y.
// It integrates to 1 over the square, hence pdf_h = pdf_y D(h) cos(theta_h) to 1 over the
// hemisphere. It follows the facets the filter sees, not exactly the NDF's Gaussian kernels.

struct Kemppinen2025Sample {
    // Sampled half-vector and the reflected direction (tangent frame).
    h: vec3f,
    wi: vec3f,
    // pdf of h and of wi per steradian; pdf_wi = 0 when wi is below the horizon.
    pdf_h: f32,
    pdf_wi: f32,
}

// Length of the part of [0, 1] that rounds to corner i of a lattice of res cells.
fn kemppinen2025_corner_len(i: i32, res: f32) -> f32 {
    let fi = f32(i);
    if fi < 0.0 || fi > res { return 0.0; }
    if fi == 0.0 || fi == res { return 0.5 / res; }
    return 1.0 / res;
}

// Acceptance of a facet (step 2) and its disk radius in the square.
fn kemppinen2025_accept(px: Kemppinen2025Pixel, k: u32, js: u32, fac: Kemppinen2025Facet) -> f32 {
    let os = kemppinen2025_offset_s(js);
    var ds = px.frac[k].xyz - (vec3f(os) + fac.pos);
    if px.cells_s == 4u { ds.z = 0.0; }
    return kemppinen2025_presence(px.level[k].w, fac.roulette) * exp(-0.5 * dot(ds, px.inv_cov[k] * ds));
}

fn kemppinen2025_radius(p: Kemppinen2025Params, m: Material, yk: vec2f, res_a: f32) -> f32 {
    let hk = kemppinen2025_from_square(clamp(yk, vec2f(0.0), vec2f(1.0)), m.alpha, m.ndf);
    // At least a quarter cell: near grazing (J -> 0) the kernels shrink to nothing, and a disk
    // far below a cell would only make the pdf spiky; at most one cell (the pdf then needs only
    // the 3x3 cells around y) and 1/2 (one fold at the square's edges suffices).
    return clamp(2.0 * kemppinen2025_sigma_a(p, hk, m.alpha, m.ndf), 0.25 / res_a, min(0.5, 1.0 / res_a));
}

// Density at y of a uniform disk (centre c, radius r) folded into [0, 1]^2: the disk's value at
// y and at y's mirror images across the edges.
fn kemppinen2025_folded_disk(y: vec2f, c: vec2f, r: f32) -> f32 {
    var hits = 0.0;
    let xs = array<f32, 3>(y.x, -y.x, 2.0 - y.x);
    let ys = array<f32, 3>(y.y, -y.y, 2.0 - y.y);
    for (var i = 0u; i < 3u; i++) {
        for (var j = 0u; j < 3u; j++) {
            let d = vec2f(xs[i], ys[j]) - c;
            if dot(d, d) < r * r { hits += 1.0; }
        }
    }
    return hits / (PI * r * r);
}

// pdf of the sampler per unit square area at y.
fn kemppinen2025_pdf_square(p: Kemppinen2025Params, px: Kemppinen2025Pixel, m: Material, y: vec2f) -> f32 {
    var pdf = 0.0;
    let ek = vec2f(px.level[0].y, px.level[1].y);
    let etot = ek.x + ek.y;
    let kc = f32(4u * px.cells_s);
    for (var k = 0u; k < 2u; k++) {
        if ek[k] <= 0.0 { continue; }
        let lv = px.level[k];
        let res_a = exp2(lv.x);
        var lev = 0.0;
        // Facets whose disks can reach y: angular cells within one cell of y's.
        let cy = vec2i(floor(y * res_a));
        for (var i = 0u; i < 9u; i++) {
            let c = cy + vec2i(i32(i % 3u), i32(i / 3u)) - vec2i(1, 1);
            // Selection weight: the corners whose neighbourhood holds cell c are c and c + 1.
            let sel = (kemppinen2025_corner_len(c.x, res_a) + kemppinen2025_corner_len(c.x + 1, res_a))
                    * (kemppinen2025_corner_len(c.y, res_a) + kemppinen2025_corner_len(c.y + 1, res_a));
            if sel <= 0.0 { continue; }
            for (var js = 0u; js < px.cells_s; js++) {
                let fac = kemppinen2025_facet(px.hash_s[8u * k + js], c);
                let acc = kemppinen2025_accept(px, k, js, fac);
                if acc <= 0.0 { continue; }
                let yk = (vec2f(c) + fac.dir) / res_a;
                lev += sel / kc * acc * kemppinen2025_folded_disk(y, yk, kemppinen2025_radius(p, m, yk, res_a));
            }
        }
        // Rejection: y0 = y, whose corner is round(y res_a).
        let v = vec2i(round(y * res_a));
        var acc_sum = 0.0;
        for (var ja = 0u; ja < 4u; ja++) {
            let c = v + vec2i(i32(ja & 1u), i32(ja >> 1u)) - vec2i(1, 1);
            for (var js = 0u; js < px.cells_s; js++) {
                let fac = kemppinen2025_facet(px.hash_s[8u * k + js], c);
                acc_sum += kemppinen2025_accept(px, k, js, fac);
            }
        }
        lev += max(1.0 - acc_sum / kc, 0.0);
        pdf += ek[k] / etot * lev;
    }
    return pdf;
}

// pdf of kemppinen2025_sample's half-vector, per steradian.
fn kemppinen2025_pdf_h(p: Kemppinen2025Params, px: Kemppinen2025Pixel, m: Material, h_tan: vec3f) -> f32 {
    if h_tan.z <= 0.0 { return 0.0; }
    let h = kemppinen2025_to_ref(px, h_tan);
    if m.glints == 0u || px.level[0].y + px.level[1].y <= 0.0 {
        return kemppinen2025_jacobian(h, m.alpha, m.ndf);
    }
    let y = kemppinen2025_to_square(h, m.alpha, m.ndf);
    return kemppinen2025_pdf_square(p, px, m, y) * kemppinen2025_jacobian(h, m.alpha, m.ndf);
}

// Samples a half-vector for direction wo (tangent frame) from uniforms u (4) and u2 (2), all
// in [0, 1). Returns h, the reflected wi and both pdfs (per steradian).
fn kemppinen2025_sample(p: Kemppinen2025Params, px: Kemppinen2025Pixel, m: Material, wo: vec3f, u: vec4f, u2: vec2f) -> Kemppinen2025Sample {
    var y = u.yz;
    let e0 = px.level[0].y;
    let etot = e0 + px.level[1].y;
    if m.glints != 0u && etot > 0.0 {
        // 1. Level, then a facet index from the same uniform, rescaled.
        var k = 0u;
        var uk = u.x * etot;
        if uk >= e0 { k = 1u; uk = (uk - e0) / max(etot - e0, 1e-30); } else { uk = uk / max(e0, 1e-30); }
        let lv = px.level[k];
        let res_a = exp2(lv.x);
        let kc = 4u * px.cells_s;
        let idx = min(u32(uk * f32(kc)), kc - 1u);
        let ja = idx / px.cells_s;
        let js = idx % px.cells_s;
        // 2. Corner of y0 and the chosen facet around it.
        let v = vec2i(round(u.yz * res_a));
        let c = v + vec2i(i32(ja & 1u), i32(ja >> 1u)) - vec2i(1, 1);
        let fac = kemppinen2025_facet(px.hash_s[8u * k + js], c);
        if u.w < kemppinen2025_accept(px, k, js, fac) {
            // 3. Uniform in the facet's disk, folded into the square.
            let yk = (vec2f(c) + fac.dir) / res_a;
            let r = kemppinen2025_radius(p, m, yk, res_a) * sqrt(u2.x);
            let phi = 2.0 * PI * u2.y;
            var z = yk + r * vec2f(cos(phi), sin(phi));
            z = select(z, -z, z < vec2f(0.0));
            z = select(z, 2.0 - z, z > vec2f(1.0));
            y = clamp(z, vec2f(0.0), vec2f(1.0));
        }
    }
    var out: Kemppinen2025Sample;
    out.h = kemppinen2025_from_ref(px, kemppinen2025_from_square(y, m.alpha, m.ndf));
    out.pdf_h = kemppinen2025_pdf_h(p, px, m, out.h);
    let c = dot(wo, out.h);
    out.wi = 2.0 * c * out.h - wo;
    if c > 0.0 && out.wi.z > 0.0 {
        out.pdf_wi = out.pdf_h / (4.0 * c);
    }
    return out;
}
