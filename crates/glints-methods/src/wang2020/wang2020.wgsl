// wang2020 — B. Wang, H. Deng, N. Holzschuch, "Real-Time Glints Rendering With Pre-Filtered
// Discrete Stochastic Microfacets", Computer Graphics Forum 39(6), 2020, doi 10.1111/cgf.14007.
//
// Discrete stochastic microfacets (Jakob et al. 2014): the surface holds a finite number of
// mirror facets, and the BRDF of a pixel is the share of the footprint's facets whose normals
// fall near the half vector. As in the paper, that count is not searched per pixel but looked
// up in precomputed, pre-filtered counts (table.rs; the README says which parts are ours):
//
// * Footprint hierarchy. A surface cell of LOD l is a square of side 2^l s0 in UV, s0 =
//   density^-1/2, so it holds 4^l facets on average (one at LOD 0). The pixel's LOD puts the
//   footprint (its area-preserving width) at one cell; the value is the bilinear blend of the
//   4 cells around the footprint's centre, at LOD floor(lod) and floor(lod) + 1, blended
//   linearly (8 cells).
// * Facets of a cell: table level j = min(l, 8) (4^j facets), pattern (layer) k and a rotation
//   about the normal by theta, both from the cell's hash (an isotropic Beckmann NDF is
//   rotation-invariant, so a turned pattern is as likely as the pattern).
// * Direction bins: the table counts each pattern's facets on a 64 x 64 grid over the
//   normalized slope r = slope / alpha (r's NDF is Beckmann of alpha 1); the count "near h" is
//   the tent (bilinear) interpolation of that grid at the turned r: each facet reflects over a
//   tent of +-1 bin (0.094 alpha in slope), the method's stand-in for Jakob's cone.
// * Estimate: D_hat(h) = D(h) * sum_c w_c count_c(R_c r) / A_j(|r|), A_j = the count averaged
//   over patterns and angles at that radius (table.rs "Radial profile"); where A_j is below the
//   smooth expectation E_j (few facets per pattern leave radii uncovered), count / E_j plus the
//   smooth floor 1 - A_j / E_j instead (wang2020_ratio). Over the cells' random pattern and
//   angle each term has expectation 1, so the footprint average is exactly the smooth Beckmann
//   lobe (up to the 2.2e-4 of NDF mass beyond |r| = 2.9 and the profile's linear
//   interpolation). Beyond 4^8 facets per cell (LOD > 8) the noise of the 65536-facet
//   patterns is scaled toward 1 by 2^(8 - l), the factor a true 4^l-facet count's relative
//   standard deviation has.
// * The BRDF is Cook-Torrance with D_hat: D_hat G2 F / (4 cos_o) (Smith G2 and Schlick F of
//   the smooth Beckmann lobe at h).
//
// Table (group 1, binding 2): R32Float 2D array, 64 x 594, 16 layers (table.rs "Storage").

struct Wang2020Params {
    log_density: f32,
    footprint_scale: f32,
    max_anisotropy: f32,
    _pad0: u32,
}

@group(1) @binding(2) var wang2020_table: texture_2d_array<f32>;

// table.rs constants (a test in mod.rs checks them against the Rust side).
const WANG2020_LEVELS: u32 = 9u;
const WANG2020_BINS: i32 = 64;
const WANG2020_R_EXTENT: f32 = 3.0;
const WANG2020_RHO_MAX: f32 = 2.9;
const WANG2020_PROFILE: i32 = 128;
const WANG2020_PATTERNS: u32 = 16u;
// Highest LOD used: cells of 4^30 facets; beyond it every value is the smooth lobe to f32.
const WANG2020_LOD_MAX: f32 = 30.0;

const WANG2020_MODE_SMOOTH: u32 = 0u;
const WANG2020_MODE_GLINTS: u32 = 1u;

struct Wang2020Pixel {
    mode: u32,
    // Table level j of the two LODs and their noise scale min(1, 2^(8 - l)).
    level: vec2u,
    noise: vec2f,
    // Per cell (4 at the lower LOD, then 4 at the upper): cos theta, sin theta, weight
    // (bilinear x LOD blend), pattern layer.
    cells: array<vec4f, 8>,
}

// Cell (ix, iy) of LOD l: pattern layer and rotation from pcg3d of its integer coordinates,
// the LOD and the material's seed.
fn wang2020_cell(ix: i32, iy: i32, l: u32, seed: u32) -> vec3f {
    let hv = pcg3d(vec3u(bitcast<u32>(ix), bitcast<u32>(iy), (l * 0x9E3779B9u) ^ seed));
    let theta = 2.0 * PI * u32_to_unit(hv.y);
    return vec3f(cos(theta), sin(theta), f32(hv.x >> 28u));
}

fn wang2020_prepare(p: Wang2020Params, s: GlintSurface, m: Material) -> Wang2020Pixel {
    var px: Wang2020Pixel;
    px.mode = WANG2020_MODE_SMOOTH;
    if m.glints == 0u {
        return px;
    }
    // Footprint width: the area-preserving width sqrt(major minor) of the UV ellipse's
    // semi-axes (2x: the diameter), with the minor axis raised to major / max_anisotropy.
    let fp = footprint_axes(s.duv_dx, s.duv_dy, vec2f(1.0, 0.0));
    let aniso = clamp(p.max_anisotropy, 1.0, 64.0);
    let width = 2.0 * sqrt(fp.major * max(fp.minor, fp.major / aniso)) * clamp(p.footprint_scale, 0.01, 100.0);
    let ld = clamp(p.log_density, 0.0, 60.0);
    // log2 of the footprint in units of s0 = exp(-ld / 2): log2(width) + ld / (2 ln 2).
    let lod_raw = log2(max(width, 1e-30)) + ld * 0.7213475204444817;
    // NaN (bad derivatives or parameters) or no footprint: the smooth lobe.
    if !(lod_raw > -1e30 && lod_raw < 1e30) {
        return px;
    }
    let lod = clamp(lod_raw, 0.0, WANG2020_LOD_MAX);
    let l0 = u32(floor(lod));
    let t = lod - f32(l0);
    px.mode = WANG2020_MODE_GLINTS;
    for (var k = 0u; k < 2u; k++) {
        let l = min(l0 + k, u32(WANG2020_LOD_MAX));
        px.level[k] = min(l, WANG2020_LEVELS - 1u);
        px.noise[k] = min(1.0, exp2(f32(WANG2020_LEVELS - 1u) - f32(l)));
        let wl = select(1.0 - t, t, k == 1u);
        // Cell coordinates: UV in cells of side 2^l s0, centred on the cell centres.
        let side = exp2(f32(l) - 0.5 * ld * 1.4426950408889634);
        let c = clamp(s.uv / side - 0.5, vec2f(-1e9), vec2f(1e9));
        let i0 = floor(c);
        let f = c - i0;
        for (var q = 0u; q < 4u; q++) {
            let dx = q & 1u;
            let dy = q >> 1u;
            let wx = select(1.0 - f.x, f.x, dx == 1u);
            let wy = select(1.0 - f.y, f.y, dy == 1u);
            let cell = wang2020_cell(i32(i0.x) + i32(dx), i32(i0.y) + i32(dy), l, s.seed);
            px.cells[k * 4u + q] = vec4f(cell.xy, wl * wx * wy, cell.z);
        }
    }
    return px;
}

// Tent (bilinear) interpolation of pattern `layer`'s count grid of level j at r.
fn wang2020_count(layer: i32, j: u32, r: vec2f) -> f32 {
    let bw = 2.0 * WANG2020_R_EXTENT / f32(WANG2020_BINS);
    let x = (r + WANG2020_R_EXTENT) / bw - 0.5;
    let x0 = floor(x);
    let f = x - x0;
    let i0 = vec2i(x0);
    let row = i32(j) * WANG2020_BINS;
    var v = 0.0;
    for (var q = 0; q < 4; q++) {
        let d = vec2i(q & 1, q >> 1);
        let i = i0 + d;
        if all(i >= vec2i(0)) && all(i < vec2i(WANG2020_BINS)) {
            let w = select(1.0 - f.x, f.x, d.x == 1) * select(1.0 - f.y, f.y, d.y == 1);
            v += w * textureLoad(wang2020_table, vec2i(i.x, row + i.y), layer, 0).x;
        }
    }
    return v;
}

// A_j(rho): level j's radial profile, linear between its 128 samples (layer 0).
fn wang2020_profile(j: u32, rho: f32) -> f32 {
    let x = rho / WANG2020_RHO_MAX * f32(WANG2020_PROFILE - 1);
    let m0 = min(i32(floor(x)), WANG2020_PROFILE - 2);
    let f = x - f32(m0);
    let base = i32(WANG2020_LEVELS) * WANG2020_BINS + 2 * i32(j);
    let a = textureLoad(wang2020_table, vec2i(m0 % WANG2020_BINS, base + m0 / WANG2020_BINS), 0, 0).x;
    let m1 = m0 + 1;
    let b = textureLoad(wang2020_table, vec2i(m1 % WANG2020_BINS, base + m1 / WANG2020_BINS), 0, 0).x;
    return mix(a, b, f);
}

// The footprint's facet density relative to the smooth NDF at r (expectation 1).
fn wang2020_ratio(px: Wang2020Pixel, r: vec2f) -> f32 {
    let rho = length(r);
    if !(rho < WANG2020_RHO_MAX) {
        return 0.0;
    }
    // The smooth expectation of a level-j tent count at |r| = rho: 4^j facets times the r-space
    // Beckmann density exp(-rho^2) / pi times a bin's area (the split below is exact for any
    // positive value; this one makes the smooth floor appear only where the patterns lack facets).
    let bw = 2.0 * WANG2020_R_EXTENT / f32(WANG2020_BINS);
    let e1 = exp(-rho * rho) * INV_PI * bw * bw;
    var ratio = 0.0;
    for (var k = 0u; k < 2u; k++) {
        let j = px.level[k];
        let a = wang2020_profile(j, rho);
        let e = e1 * exp2(2.0 * f32(j));
        var sum = 0.0;
        var wsum = 0.0;
        for (var q = 0u; q < 4u; q++) {
            let c = px.cells[k * 4u + q];
            if c.z > 0.0 {
                let rr = vec2f(c.x * r.x - c.y * r.y, c.y * r.x + c.x * r.y);
                sum += c.z * wang2020_count(i32(c.w), j, rr);
                wsum += c.z;
            }
        }
        if wsum > 0.0 {
            // Where the patterns hold at least the smooth count (A >= E) the count over A; where
            // they hold fewer (at few facets per pattern, e.g. no level-0 facet near r = 0), the
            // count over E plus the missing share 1 - A / E as a smooth floor. Either way the
            // expectation over a cell's pattern and angle is exactly 1 per unit weight:
            // A / max(A, E) + max(0, 1 - A / E) = 1.
            let v = sum / max(a, e) + wsum * max(0.0, 1.0 - a / e);
            // The noise about wsum scaled as a 4^l-facet count's (1 up to LOD 8).
            ratio += wsum + (v - wsum) * px.noise[k];
        }
    }
    return ratio;
}

fn wang2020_eval(p: Wang2020Params, px: Wang2020Pixel, m: Material, wi: vec3f, wo: vec3f) -> vec3f {
    let lobe = microfacet_specular_cos(wi, wo, m.alpha, NDF_BECKMANN, material_f0(m));
    if px.mode == WANG2020_MODE_SMOOTH || !(wi.z > 0.0 && wo.z > 0.0) {
        return lobe;
    }
    let h = normalize(wi + wo);
    if !(h.z > 1e-4) {
        return vec3f(0.0);
    }
    let alpha = clamp(m.alpha, vec2f(1e-3), vec2f(4.0));
    let r = (-h.xy / h.z) / alpha;
    let v = lobe * wang2020_ratio(px, r);
    return select(vec3f(0.0), v, (v >= vec3f(0.0)) & (v < vec3f(1e30)));
}
