// Glints shading conventions — stated once, here, for every method and pass.
//
// * Vectors handed to a method (`wi`, `wo`, `GlintSurface.wo`) are unit vectors in the
//   TANGENT FRAME of the shading point: x = tangent (direction of increasing u), y = bitangent
//   (increasing v), z = shading normal. `wi` points toward the light, `wo` toward the eye.
// * `<id>_prepare(p, s, m)` runs once per pixel and holds the light-independent work
//   (footprint, LOD, grid cells, seeds, densities). `<id>_eval(p, px, m, wi, wo)` runs once
//   per light and returns the SPECULAR reflectance times the cosine, f_s(wi, wo) * cos(theta_i),
//   unit 1/sr. Radiance from one light = (diffuse_term + eval) * E, where E is the light's
//   irradiance on a surface facing it (W/m^2). The diffuse term is the renderer's, not the method's.
// * Roughness is the microfacet alpha (distribution width), never "perceptual" roughness.
// * Densities are per unit UV area; object-space methods measure in object units.
// * Every output is finite and non-negative; a method must not write NaN or Inf.

const PI: f32 = 3.141592653589793;
const INV_PI: f32 = 0.3183098861837907;

// What any method may need about the shading point. Filled by the pass (forward: from the
// rasterizer and screen derivatives; deferred: from the G-buffer) — the same values either way.
struct GlintSurface {
    // Texture coordinates (UV units).
    uv: vec2f,
    // Screen-space derivatives of uv, per pixel step in x and in y.
    duv_dx: vec2f,
    duv_dy: vec2f,
    // Object-space position (object units) and its per-pixel screen derivatives.
    pos_obj: vec3f,
    dpos_dx: vec3f,
    dpos_dy: vec3f,
    // Distance from the eye to the point, world units.
    view_dist: f32,
    // The material's seed: decorrelates objects that share UVs.
    seed: u32,
    // Orthonormal tangent frame in world space (n = shading normal).
    t: vec3f,
    b: vec3f,
    n: vec3f,
    // Direction toward the eye, tangent frame.
    wo: vec3f,
    // Screen derivatives of the interpolated (vertex) normal, per pixel step, in the tangent
    // frame: (dn/dx . t, dn/dx . b, dn/dy . t, dn/dy . b) of the unit normal (1/pixel). The
    // surface's curvature over the pixel: chermain2021's geometric glint anti-aliasing reads it.
    // The normal map's variation is not in it. 0 where the caller has none (flat surfaces,
    // the export's example kernel).
    dn: vec4f,
    // The normal map's slope covariance over the pixel, (var_x, var_y, cov_xy) of the slopes
    // (-n_x/n_z, -n_y/n_z) in the tangent frame, slope^2: the LEAN-filtered normal map
    // (Olano & Baker 2010), from its MIP-mapped first and second moments. chermain2021 widens
    // its roughness by it (its §6); the other methods ignore it. 0 without a normal map.
    slope_cov: vec3f,
}

// The material every method sits on (uniform, group 1 binding 0). Layout is checked
// against the Rust struct `glints_methods::MaterialGpu` by a test.
struct Material {
    // Linear base colour (albedo for dielectrics, F0 for metals).
    base_color: vec3f,
    // 0 = dielectric, 1 = metal.
    metallic: f32,
    // Microfacet alpha along tangent (x) and bitangent (y).
    alpha: vec2f,
    // 0 = GGX, 1 = Beckmann.
    ndf: u32,
    // 0 = Lambert, 1 = Burley.
    diffuse: u32,
    // F0 of the dielectric part (0.04 = index of refraction 1.5).
    f0_dielectric: f32,
    seed: u32,
    // 1 = glints on; 0 = the method's glint term is skipped (benchmark "glints off").
    glints: u32,
    _pad: u32,
}

const NDF_GGX: u32 = 0u;
const NDF_BECKMANN: u32 = 1u;
const DIFFUSE_LAMBERT: u32 = 0u;
const DIFFUSE_BURLEY: u32 = 1u;

fn material_f0(m: Material) -> vec3f {
    return mix(vec3f(m.f0_dielectric), m.base_color, m.metallic);
}

// A tiny positive floor for cosines: keeps grazing configurations finite.
const COS_EPS: f32 = 1e-4;
