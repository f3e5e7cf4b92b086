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

// ---- The LTC's residual, corrected by sampling (issue 20's 1 % goal) ----
//
// An LTC is a transformed clamped cosine: its tail falls like a polynomial, Beckmann's like a
// Gaussian, and at grazing views no 4-parameter LTC follows the lobe's shape. Measured against
// quadrature over real emitters (docs/ltc.md), the table's LTC alone is off by 3.6 % (GGX) and
// 10.4 % (Beckmann) on average, up to 32 %; this is the fit, not a normalization: the f64 CPU
// copy of this code (ltc.rs) gives the same numbers, and the albedo A + B matches quadrature
// to 0.1 % (docs/ltc.md, which also explains `glints quality`'s 0.8993 under rect:1 and
// sphere:0.5). So the LTC serves as a control variate (Heitz et al. 2018 use an analytic
// integral the same way): the integral is
//     n P_LTC + ∫_light (f − n D) dω,
// the residual estimated with fixed points uniform over the light AND points drawn from the
// LTC (multiple importance sampling, balance heuristic, Veach 1995): light samples resolve
// lights small against the lobe, LTC samples lobes small against the light. Deterministic (the same points every pixel: no noise, a
// smooth image). Residual quadrature also removes what the polygon integral cannot see: the
// part of the LTC below the shading horizon, the disk's 16-gon, Schlick's split into A and B.

// Points per strategy: 2 LTC_CV_HALF over the light and as many from the LTC (ltc::CV_HALF, a
// test keeps them equal): 4 LTC_CV_HALF = 48 evaluations of the lobe per area light and call.
// A Hammersley set of LTC_CV_HALF points and its mirror image: over the light (u, v) -> (v, u),
// which is what a mirrored tangent frame does to a rect's edges (area_light_local swaps ex and
// ey), and from the LTC φ -> −φ, what it does to the lobe frame; so a mirrored frame gives the
// same value for a rect (tests/gpu/area_lights.rs). Measured over the issue's sweep: docs/ltc.md.
const LTC_CV_HALF: u32 = 12u;

// Point k < 2 LTC_CV_HALF of the light's set: Hammersley, then the same points swapped.
fn ltc_light_point(k: u32) -> vec2f {
    let j = k % LTC_CV_HALF;
    let u = vec2f((f32(j) + 0.5) / f32(LTC_CV_HALF), f32(reverseBits(j)) * 2.3283064365386963e-10);
    return select(u, u.yx, k >= LTC_CV_HALF);
}

// Point k < 2 LTC_CV_HALF of the LTC's set (u.y is the azimuth / 2π): Hammersley, then mirrored.
fn ltc_lobe_point(k: u32) -> vec2f {
    let j = k % LTC_CV_HALF;
    let u = vec2f((f32(j) + 0.5) / f32(LTC_CV_HALF), f32(reverseBits(j)) * 2.3283064365386963e-10);
    return select(u, vec2f(u.x, 1.0 - u.y), k >= LTC_CV_HALF);
}

// Width of the band at the emitter's edge over which the LTC strategy hands its weight to the
// light strategy (fraction of the half-size / radius / cone; see ltc_residual).
const LTC_CV_FADE: f32 = 0.1;

// Whether the ray from the shading point along unit w hits the emitting side of the emitter:
// x = the solid-angle density of uniform sampling of the emitter (area for rect and disk, the
// cone of directions for a sphere) at that direction, y = the edge fade s (1 inside, falling
// linearly to 0 over the LTC_CV_FADE band at the edge); (0, 0) on a miss.
fn area_sample_hit(al: AreaLight, w: vec3f) -> vec2f {
    if al.shape == AREA_SPHERE {
        let d2 = dot(al.center, al.center);
        let d = sqrt(d2);
        let r = min(al.radius, 0.9999 * d);
        let tc = dot(al.center, w);
        if tc <= 0.0 || d2 - tc * tc > r * r { return vec2f(0.0); }
        let cmax = sqrt(max(1.0 - r * r / d2, 0.0));
        let om = 2.0 * PI * max(1.0 - cmax, 1e-12);
        // The cone coordinate of area_sample_at (its u.x): (1 − cos) / (1 − cos β), 1 at the edge.
        let rho = (1.0 - tc / d) / max(1.0 - cmax, 1e-12);
        return vec2f(1.0 / om, clamp((1.0 - rho) / LTC_CV_FADE, 0.0, 1.0));
    }
    let nrm = cross(al.ex, al.ey);
    let dn = dot(w, nrm);
    let cn = dot(al.center, nrm);
    if cn >= 0.0 || dn >= 0.0 { return vec2f(0.0); }
    let t = cn / dn;
    let q = w * t - al.center;
    let ln = length(nrm);
    var fade = 0.0;
    if al.shape == AREA_RECT {
        let a = abs(dot(q, al.ex)) / dot(al.ex, al.ex);
        let b = abs(dot(q, al.ey)) / dot(al.ey, al.ey);
        if a > 1.0 || b > 1.0 { return vec2f(0.0); }
        fade = clamp((1.0 - a) / LTC_CV_FADE, 0.0, 1.0) * clamp((1.0 - b) / LTC_CV_FADE, 0.0, 1.0);
    } else {
        let rho = sqrt(dot(q, q) / dot(al.ex, al.ex));
        if rho > 1.0 { return vec2f(0.0); }
        fade = clamp((1.0 - rho) / LTC_CV_FADE, 0.0, 1.0);
    }
    let area = select(PI, 4.0, al.shape == AREA_RECT) * ln;
    return vec2f(t * t * ln / (area * abs(dn)), fade);
}

// A point of the emitter from u in [0, 1)², uniform over its area (rect, disk) or over the cone
// of directions of a sphere: (unit direction, its solid-angle density, its edge fade), all from
// u, with no ray test, so a point on the edge (u = 0 or 1) counts whatever the rounding.
// Density 0 where the point sees the back of a rect or disk.
struct AreaSample {
    w: vec3f,
    pdf: f32,
    fade: f32,
}

fn area_sample_at(al: AreaLight, u: vec2f) -> AreaSample {
    if al.shape == AREA_SPHERE {
        let d2 = dot(al.center, al.center);
        let d = sqrt(d2);
        let r = min(al.radius, 0.9999 * d);
        let w = al.center / d;
        let cmax = sqrt(max(1.0 - r * r / d2, 0.0));
        let a = select(vec3f(1.0, 0.0, 0.0), vec3f(0.0, 1.0, 0.0), abs(w.x) > 0.9);
        let bu = normalize(cross(a, w));
        let bv = cross(w, bu);
        let c = 1.0 - (1.0 - cmax) * u.x;
        let sn = sqrt(max(1.0 - c * c, 0.0));
        let ph = 2.0 * PI * u.y;
        let om = 2.0 * PI * max(1.0 - cmax, 1e-12);
        // u.x is the cone coordinate (1 − cos) / (1 − cos β) of area_sample_hit.
        return AreaSample(c * w + sn * (cos(ph) * bu + sin(ph) * bv), 1.0 / om, clamp((1.0 - u.x) / LTC_CV_FADE, 0.0, 1.0));
    }
    var ab = 2.0 * u - 1.0;
    var fade = clamp((1.0 - abs(ab.x)) / LTC_CV_FADE, 0.0, 1.0) * clamp((1.0 - abs(ab.y)) / LTC_CV_FADE, 0.0, 1.0);
    if al.shape == AREA_DISK {
        let rr = sqrt(u.x);
        let ph = 2.0 * PI * u.y;
        ab = rr * vec2f(cos(ph), sin(ph));
        fade = clamp((1.0 - rr) / LTC_CV_FADE, 0.0, 1.0);
    }
    let p = al.center + ab.x * al.ex + ab.y * al.ey;
    let d2 = max(dot(p, p), 1e-30);
    let w = p / sqrt(d2);
    let nrm = cross(al.ex, al.ey);
    let ln = length(nrm);
    let dn = dot(w, nrm);
    if dot(al.center, nrm) >= 0.0 || !(dn < 0.0) { return AreaSample(w, 0.0, 0.0); }
    let area = select(PI, 4.0, al.shape == AREA_RECT) * ln;
    return AreaSample(w, d2 * ln / (area * -dn), fade);
}

// ∫_light (f − n D) dω by multiple importance sampling of the light's points and the LTC's,
// per channel (f = microfacet_specular_cos with f0, n = f0 A + B). The weights are the balance
// heuristic's, w_D = s N pd / (N pl + N pd), w_L = 1 − w_D, with the edge fade s of
// area_sample_hit: they sum to 1 over the emitter, so the estimate stays unbiased, and w_D
// falls to 0 at the edge, so an LTC point crossing the edge (a tiny move of the shading point:
// forward vs deferred, a mirrored frame) changes nothing instead of adding or removing its
// whole term. Light points are on the emitter by construction (area_sample_at, no ray test:
// a point on the edge once flipped with rounding, 1.2 % between forward and deferred). So the
// result is continuous in the shading point.
fn ltc_residual(light: AreaLight, wo: vec3f, alpha: vec2f, ndf: u32, f0: vec3f, ltc: Ltc) -> vec3f {
    let ns = f32(2u * LTC_CV_HALF);
    let n = f0 * ltc.a + vec3f(ltc.b);
    var acc = vec3f(0.0);
    // M (the LTC's forward map, lobe frame) and R (lobe frame -> tangent frame).
    let m = ltc_inverse(ltc.minv);
    let fr = transpose(ltc_frame(wo));
    for (var k = 0u; k < 2u * LTC_CV_HALF; k++) {
        // From the light: weight w_L / (N pl).
        let sl = area_sample_at(light, ltc_light_point(k));
        if sl.pdf > 0.0 {
            let pd = ltc_density(ltc, wo, sl.w);
            let w_l = 1.0 - sl.fade * pd / (sl.pdf + pd);
            acc += (microfacet_specular_cos(sl.w, wo, alpha, ndf, f0) - n * pd) * (w_l / (ns * sl.pdf));
        }
        // From the LTC (a cosine-distributed direction through M): weight w_D / (N pd).
        let u = ltc_lobe_point(k);
        let rr = sqrt(u.x);
        let ph = 2.0 * PI * u.y;
        let wd = fr * normalize(m * vec3f(rr * cos(ph), rr * sin(ph), sqrt(max(1.0 - u.x, 0.0))));
        let hd = area_sample_hit(light, wd);
        if hd.y > 0.0 {
            let pd = ltc_density(ltc, wo, wd);
            acc += (microfacet_specular_cos(wd, wo, alpha, ndf, f0) - n * pd) * (hd.y / (ns * (hd.x + pd)));
        }
    }
    return acc;
}

// M from M⁻¹ = [[m00, 0, m02], [0, m11, 0], [m20, 0, 1]] (block inverse of the xz part).
fn ltc_inverse(minv: mat3x3f) -> mat3x3f {
    let a = minv[0].x;
    let b = minv[2].x;
    let c = minv[0].z;
    let det = a - b * c;
    let id = select(0.0, 1.0 / det, abs(det) > 1e-30);
    let iy = select(0.0, 1.0 / minv[1].y, abs(minv[1].y) > 1e-30);
    // Inverse of [[a, b], [c, 1]] (rows) = [[1, -b], [-c, a]] / det; columns below.
    return mat3x3f(vec3f(id, 0.0, -c * id), vec3f(0.0, iy, 0.0), vec3f(-b * id, 0.0, a * id));
}

// ∫ over the emitter of the Cook–Torrance specular × cos θ (microfacet_specular_cos with this
// alpha, NDF and F0), dimensionless per channel: the smooth lobe of every method under the
// light. LTC: the light's mass P under the fitted distribution times the albedo F0 A + B, plus
// the sampled residual (ltc_residual, above; clamped at 0, which an estimate of a non-negative
// integral may undershoot only where both are ~0).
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
    let v = (f0 * ltc.a + vec3f(ltc.b)) * ltc_light_mass(light, wo, ltc) + ltc_residual(light, wo, alpha, ndf, f0, ltc);
    return max(v, vec3f(0.0));
}
