// wang2016 — B. Wang, H. Bowles, "A Robust and Flexible Real-Time Sparkle Effect",
// EGSR 2016 Experimental Ideas & Implementations (and their SIGGRAPH 2015 talk "Sparkly but not
// too sparkly!"), as the thesis ran it (appendix D values; RoiIam/MastersHDRP 15WangGlints.hlsl).
//
// What it computes. Sparkle seeds are spheres on a jittered 3D grid in object space; where the
// surface cuts a sphere, a sparkle shows. The sparkle mask is light-independent (prepare); per
// light the sparkle is the base specular lobe scaled up:
//     f_s cos_i = spec(wi, wo) * (1 + glitter_strength * mask),
// spec = the material's Cook–Torrance term (common/microfacet.wgsl), mask in [0, 1].
//
// Steps (prepare, once per pixel; [paper: ...] names the part each follows):
//  1. Distance bands [paper: grid density and sparkle size from distance]: the grid has
//     N = 60 * density / 1.3^k cells per object unit in band k = floor(log_1.3 z), z the view
//     distance, so a cell and a sparkle keep their size on screen. Bands k and k+1 are blended
//     with the fraction of log_1.3 z (no cut where the band changes).
//  2. Lookup [paper: view-dependent twinkle]: q = R pos_obj * N + seed shift + view_amount * wo
//     (cells; R a fixed rotation); the view offset moves the lookup as the view turns, so
//     sparkles twinkle.
//  3. Jitter the grid CENTRE, not the lookup [paper: jittered grid]: Perlin noise at the cell's
//     centre (noise_density lattice units per cell), amplified by noise_amount, gives the
//     sphere's centre inside the cell.
//  4. EWA-like stretch [paper: anisotropic filtering]: at grazing views the offset's component
//     along the footprint's major axis is scaled by minor/major, which stretches the sphere into
//     an ellipsoid along the axis on which the pixel's footprint is long (stays round on screen).
//  5. mask = max(1 - |offset|^2 / r^2, 0): a round, soft-edged sparkle (not Shopf's star).
//
// Deviations (also on README.md):
//  * The jitter has three components (one noise value, three incommensurate multipliers); the
//    thesis port jitters all three axes by the same value, so its centres lie on the cell diagonal.
//  * The noise coordinate is noise_density per cell. The thesis port samples it at
//    noise_density * (cell centre in object units) * level = noise_density / (15 density) per
//    cell, one noise lattice unit per 750 cells at its defaults: neighbouring cells then get
//    almost the same jitter and the grid shows as a regular lattice (its section 4.4.4 reports
//    such patterns). Its kica2024 multiplies by the jitter scale 75, which gives 0.1 per cell,
//    the value used here.
//  * The lattice is rotated against the object axes (WANG2016_ROT): axis-aligned surfaces
//    would otherwise cut every cell at the same height (no sparkles at some heights, contour
//    rings where a surface is nearly parallel to a lattice plane).
//  * The sphere centre is anywhere in its cell and the offset wraps around the cell (a torus),
//    so every height at which a surface cuts a cell meets a sparkle equally often; kept r from
//    the walls, surfaces running near a wall had none, and curved surfaces showed the lattice's
//    contour rings around the points where they are tangent to a lattice plane.
//  * Bands: log_1.3 of the distance itself (the thesis: log_1.3(0.3 z + 3) with an offset of
//    -0.2); the constant 60 is the thesis's far-field limit 15 * 0.12 / (0.1 * 0.3).
//  * The view offset uses the unit view vector in the tangent frame (the thesis: a fract-warped
//    world view vector); the stretch uses the pixel footprint, as EWA does (the thesis: the view
//    vector's tangential part and |cos|, with an unnormalized vector).
//  * The base specular lobe is kept between sparkles (the thesis replaced it by the sparkles);
//    mask peak 1 instead of the thesis's 20.

struct Wang2016Params {
    glitter_strength: f32,
    anisotropy: u32,
    sparkle_size: f32,
    sparkle_density: f32,
    noise_density: f32,
    noise_amount: f32,
    view_amount: f32,
    _pad0: u32,
}

struct Wang2016Pixel {
    f0: vec3f,
    // Sparkle mask, blended over the two distance bands, in [0, 1].
    mask: f32,
}

// Cells per object unit at 1 world unit of view distance, per unit of density: the far-field
// limit of the thesis's grid density 15 density * 0.12 / (0.1 (0.3 z + 3) - 0.2) -> 60 density / z.
const WANG2016_CELLS: f32 = 60.0;
// Ratio of the grid scale between bands (the thesis's 1.3: it divides log2 by 0.37851 = log2 1.3).
const WANG2016_BAND_BASE: f32 = 1.3;
const WANG2016_INV_LN_BAND: f32 = 3.8113641; // 1 / ln 1.3
// View distance kept in [1e-3, 1e30] world units: bands -26..263, cell counts finite in f32.
const WANG2016_Z_MIN: f32 = 1e-3;
const WANG2016_Z_MAX: f32 = 1e30;
// Sparkle radius^2 in cells^2 = 0.2 size density^2 (the thesis's 1 - adjust_sparkle_size), so
// the radius in object units, sqrt(0.2 size) z / 60, does not depend on the density. At most
// 0.25 (radius half a cell).
const WANG2016_SIZE_SCALE: f32 = 0.2;
const WANG2016_R2_MAX: f32 = 0.25;
// Largest stretch: footprints longer than 16x their width are stretched 16x (cos 86.4 deg).
const WANG2016_MIN_RATIO: f32 = 0.0625;

// Seed shift of the grid in cells (per material seed and band/grid index): up to 2^12 cells
// with 12 fractional bits, so two objects with the same positions see unrelated cells and
// unrelated noise.
fn wang2016_seed_shift(seed: u32, k: u32) -> vec3f {
    let h = pcg3d(vec3u(seed, k, 0x5eedu));
    return vec3f(h >> vec3u(8u)) * (1.0 / 4096.0);
}

// A fixed rotation of the lattice against the object axes (the unit quaternion of 1 radian about
// (1, 2, 3) / sqrt 14): planes parallel to the object axes (floors, cube faces) cut the lattice
// at a generic angle. Unrotated, such a plane sits at one height in every cell, so its sparkle
// count depends on that height (none where it runs between the layers of spheres) and the
// surface shows the lattice's contour rings where it is nearly parallel to a lattice plane.
// (columns of the rotation matrix; orthonormal to 1e-7)
const WANG2016_ROT: mat3x3f = mat3x3f(
    vec3f(0.5731379, 0.7403488, -0.3512785),
    vec3f(-0.6090066, 0.6716445, 0.4219059),
    vec3f(0.5482918, -0.0278793, 0.8358223),
);

// Band index and blend weight of the upper band at view distance z.
fn wang2016_band(z: f32) -> vec2f {
    let zc = clamp(z, WANG2016_Z_MIN, WANG2016_Z_MAX);
    let l = log(zc) * WANG2016_INV_LN_BAND;
    let k = floor(l);
    return vec2f(k, l - k);
}

// Sparkle radius^2 in cells^2.
fn wang2016_r2(size: f32, density: f32) -> f32 {
    return min(WANG2016_SIZE_SCALE * size * density * density, WANG2016_R2_MAX);
}

// One grid at band k, split in two so kica2024 can read the jitter noise from its texture:
// `wang2016_cell` finds the cell (step 2) and where to read the noise, `wang2016_sparkle` takes
// the noise value and gives the mask (steps 3-5).
struct SparkleCell {
    // Noise coordinate of the cell's centre, and the offset of the lookup from the cell corner.
    noise_at: vec3f,
    local: vec3f,
}

fn wang2016_cell(pos: vec3f, wo: vec3f, k: f32, density: f32, view_amount: f32, shift: vec3f, noise_density: f32) -> SparkleCell {
    let n_cells = WANG2016_CELLS * density * exp(-k / WANG2016_INV_LN_BAND);
    let q = (WANG2016_ROT * pos) * n_cells + shift + view_amount * wo;
    let cell = floor(q);
    return SparkleCell(noise_density * (cell + 0.5), q - cell);
}

// The pixel footprint's major axis in lattice coordinates (rotated like the lookup) and
// minor/major (step 4).
fn wang2016_footprint(s: GlintSurface) -> vec4f {
    let fp = sparkle_footprint(s.dpos_dx, s.dpos_dy, WANG2016_MIN_RATIO);
    return vec4f(WANG2016_ROT * fp.xyz, fp.w);
}

fn wang2016_sparkle(local: vec3f, noise: f32, noise_amount: f32, r2: f32, fp: vec4f, stretch: bool) -> f32 {
    // The centre anywhere in the cell, the offset taken on the torus of the cell (o - round(o),
    // each component in [-0.5, 0.5]): the chance that a surface cutting the cell at some height
    // meets the sparkle is the same at every height. A centre kept r from the walls (the sparkle
    // never cut) makes it zero where the surface runs near a wall, which drew contour rings of
    // the lattice on curved surfaces around the points tangent to a lattice plane (issue 19).
    // The price: a sparkle near a wall shows as two caps at opposite walls of its cell.
    let centre = sparkle_jitter3(noise_amount * noise);
    var o = local - centre;
    o -= round(o);
    if stretch {
        // Scale the component along the major axis by minor/major (step 4).
        o += (fp.w - 1.0) * dot(o, fp.xyz) * fp.xyz;
    }
    return max(1.0 - dot(o, o) / r2, 0.0);
}

fn wang2016_prepare(p: Wang2016Params, s: GlintSurface, m: Material) -> Wang2016Pixel {
    var px: Wang2016Pixel;
    px.f0 = material_f0(m);
    px.mask = 0.0;
    if m.glints == 0u { return px; }
    let band = wang2016_band(s.view_dist);
    let r2 = wang2016_r2(p.sparkle_size, p.sparkle_density);
    let fp = wang2016_footprint(s);
    var mask = 0.0;
    for (var j = 0u; j < 2u; j++) {
        let k = band.x + f32(j);
        let w = select(1.0 - band.y, band.y, j == 1u);
        let shift = wang2016_seed_shift(s.seed, bitcast<u32>(i32(k)));
        let c = wang2016_cell(s.pos_obj, s.wo, k, p.sparkle_density, p.view_amount, shift, p.noise_density);
        mask += w * wang2016_sparkle(c.local, perlin3(c.noise_at), p.noise_amount, r2, fp, p.anisotropy != 0u);
    }
    px.mask = clamp(mask, 0.0, 1.0);
    return px;
}

fn wang2016_eval(p: Wang2016Params, px: Wang2016Pixel, m: Material, wi: vec3f, wo: vec3f) -> vec3f {
    let spec = microfacet_specular_cos(wi, wo, m.alpha, m.ndf, px.f0);
    return spec * (1.0 + p.glitter_strength * px.mask);
}
