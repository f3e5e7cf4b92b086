// Linearly transformed cosines (Heitz, Dupuy, Hill & Neubelt, SIGGRAPH 2016): the smooth
// Cook–Torrance lobe integrated over an area light (issue 20). The fitted table is ours
// (`glints lut ltc`, glints-methods/src/ltc.rs, docs/ltc.md); this file only reads it.
//
// The table reaches the shader through `fn ltc_fetch(layer: u32, ix: u32, iy: u32) -> vec4f`,
// which is NOT defined in the library's files but by whoever composes the module
// (`shaders::ltc_texture_wgsl`: a texture_2d_array<f32> at the composer's binding, read with
// textureLoad), so method code stays free of global bindings. Texel (ix, iy) of layer 2·ndf
// holds (m00, m02, m11, m20) of M⁻¹ (m22 = 1, other entries 0) for roughness column ix and view
// row iy; layer 2·ndf + 1 holds (A, B): ∫ f_s cos = F0 A + B over the hemisphere (Schlick).
// Rows: iy / (N − 1) = √(1 − cos θo); columns: ix / (N − 1) = √((α − α_min) / (1 − α_min)).
// Bilinear interpolation of the entries (as Heitz et al. filter their texture).

const LTC_N: u32 = 32u;
const LTC_ALPHA_MIN: f32 = 0.01;

struct Ltc {
    // M⁻¹ in the lobe frame (wo in the xz-plane, x toward wo's azimuth).
    minv: mat3x3f,
    // ∫ f_s cos over the hemisphere = F0 a + b.
    a: f32,
    b: f32,
}

fn ltc_lookup(ndf: u32, cos_o: f32, alpha: f32) -> Ltc {
    let n1 = f32(LTC_N - 1u);
    let fy = sqrt(clamp(1.0 - cos_o, 0.0, 1.0)) * n1;
    let fx = sqrt(clamp((alpha - LTC_ALPHA_MIN) / (1.0 - LTC_ALPHA_MIN), 0.0, 1.0)) * n1;
    let x0 = min(u32(fx), LTC_N - 2u);
    let y0 = min(u32(fy), LTC_N - 2u);
    let tx = clamp(fx - f32(x0), 0.0, 1.0);
    let ty = clamp(fy - f32(y0), 0.0, 1.0);
    let l = 2u * min(ndf, 1u);
    let m = mix(mix(ltc_fetch(l, x0, y0), ltc_fetch(l, x0 + 1u, y0), tx), mix(ltc_fetch(l, x0, y0 + 1u), ltc_fetch(l, x0 + 1u, y0 + 1u), tx), ty);
    let s = mix(mix(ltc_fetch(l + 1u, x0, y0), ltc_fetch(l + 1u, x0 + 1u, y0), tx), mix(ltc_fetch(l + 1u, x0, y0 + 1u), ltc_fetch(l + 1u, x0 + 1u, y0 + 1u), tx), ty);
    // Columns of M⁻¹ = [[m00, 0, m02], [0, m11, 0], [m20, 0, 1]].
    let minv = mat3x3f(vec3f(m.x, 0.0, m.w), vec3f(0.0, m.z, 0.0), vec3f(m.y, 0.0, 1.0));
    return Ltc(minv, s.x, s.y);
}

// R^T: turns the tangent frame about z so that wo's azimuth is +x (the table's frame).
fn ltc_frame(wo: vec3f) -> mat3x3f {
    let lxy = length(wo.xy);
    let c = select(1.0, wo.x / lxy, lxy > 1e-7);
    let s = select(0.0, wo.y / lxy, lxy > 1e-7);
    return mat3x3f(vec3f(c, -s, 0.0), vec3f(s, c, 0.0), vec3f(0.0, 0.0, 1.0));
}

// The probability mass of the fitted LTC over the emitter: the emitter's polygon through
// M⁻¹ R^T, clipped to the horizon, cosine-integrated, over π. 0 for the back of a rect or disk.
fn ltc_light_mass(light: AreaLight, wo: vec3f, ltc: Ltc) -> f32 {
    let al = area_facing(light);
    if !area_faces_point(al) { return 0.0; }
    return clamp(area_poly_cos_integral(al, ltc.minv * ltc_frame(wo)) * INV_PI, 0.0, 1.0);
}

// The LTC's density at direction w (tangent frame): D_o(M⁻¹w / |M⁻¹w|) |det M⁻¹| / |M⁻¹w|³.
fn ltc_density(ltc: Ltc, wo: vec3f, w: vec3f) -> f32 {
    let l = ltc.minv * (ltc_frame(wo) * w);
    let n = length(l);
    if !(n > 1e-20) { return 0.0; }
    return max(l.z / n, 0.0) * INV_PI * abs(determinant(ltc.minv)) / (n * n * n);
}

// ∫ over the emitter of the Cook–Torrance specular × cos θ (microfacet_specular_cos with this
// alpha, NDF and F0), dimensionless per channel: the smooth lobe of every method under the
// light. LTC: the light's mass P under the fitted distribution times the albedo F0 A + B.
// A light small against the lobe (angular radius ρ = √(Ω/π) below 1/8 of the reflected lobe's
// width 2α) takes the point-light value lobe(wc) Ω instead: the lobe is nearly constant over it,
// this is the exact small-light limit, and the polygon integral of a tiny polygon loses its
// digits to cancellation in f32. Anisotropic alpha is looked up at √(αx αy) (ltc.rs's module
// doc). Error against quadrature: docs/ltc.md.
fn area_smooth_specular(light: AreaLight, wo: vec3f, alpha: vec2f, ndf: u32, f0: vec3f) -> vec3f {
    if wo.z <= 0.0 { return vec3f(0.0); }
    let a_iso = sqrt(max(alpha.x * alpha.y, 0.0));
    let omega = area_solid_angle(light);
    if sqrt(omega * INV_PI) < 0.25 * max(a_iso, 1e-4) {
        return microfacet_specular_cos(area_center_dir(light), wo, alpha, ndf, f0) * omega;
    }
    let ltc = ltc_lookup(ndf, wo.z, a_iso);
    return (f0 * ltc.a + vec3f(ltc.b)) * ltc_light_mass(light, wo, ltc);
}
