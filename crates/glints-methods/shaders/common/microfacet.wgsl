// Microfacet building blocks (anisotropic GGX and Beckmann), in the tangent frame of frame.wgsl.
//
// References:
//  - B. Walter et al., "Microfacet Models for Refraction through Rough Surfaces", EGSR 2007:
//    the Beckmann and GGX NDFs and their Smith Lambda functions.
//  - E. Heitz, "Understanding the Masking-Shadowing Function in Microfacet-Based BRDFs",
//    JCGT 3(2) 2014: height-correlated Smith G2 = 1 / (1 + Lambda(wo) + Lambda(wi)) (eq. 99),
//    anisotropic alpha along a direction (eq. 80).
//  - C. Schlick, "An Inexpensive BRDF Model for Physically-based Rendering", CGF 13(3) 1994.
//  - B. Burley, "Physically Based Shading at Disney", SIGGRAPH 2012 course (diffuse, eq. in §5.3).
// Independent CPU versions live in glints-methods/src/reference.rs and are compared to these
// by probe-kernel tests.

// GGX (Trowbridge–Reitz) NDF, anisotropic: D(h) = 1 / (pi ax ay cos^4 (1 + tan^2 term)^2).
fn ndf_ggx(h: vec3f, alpha: vec2f) -> f32 {
    if h.z <= 0.0 { return 0.0; }
    let x = h.x / alpha.x;
    let y = h.y / alpha.y;
    let d = x * x + y * y + h.z * h.z;
    return 1.0 / (PI * alpha.x * alpha.y * d * d);
}

// Beckmann NDF, anisotropic: D(h) = exp(-tan^2 term) / (pi ax ay cos^4).
fn ndf_beckmann(h: vec3f, alpha: vec2f) -> f32 {
    if h.z <= 0.0 { return 0.0; }
    let c2 = h.z * h.z;
    let e = (h.x * h.x / (alpha.x * alpha.x) + h.y * h.y / (alpha.y * alpha.y)) / c2;
    return exp(-e) / (PI * alpha.x * alpha.y * c2 * c2);
}

fn ndf_eval(h: vec3f, alpha: vec2f, ndf: u32) -> f32 {
    if ndf == NDF_BECKMANN { return ndf_beckmann(h, alpha); }
    return ndf_ggx(h, alpha);
}

// alpha * tan(theta) of direction w, with alpha projected on w's azimuth (Heitz 2014 eq. 80).
fn alpha_tan(w: vec3f, alpha: vec2f) -> f32 {
    let sx = w.x * alpha.x;
    let sy = w.y * alpha.y;
    return sqrt(sx * sx + sy * sy) / max(abs(w.z), COS_EPS);
}

// erf with Abramowitz & Stegun 7.1.26 (max abs error 1.5e-7) — enough for Lambda.
fn erf_approx(x: f32) -> f32 {
    let s = sign(x);
    let a = abs(x);
    let t = 1.0 / (1.0 + 0.3275911 * a);
    let poly = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
    return s * (1.0 - poly * exp(-a * a));
}

fn lambda_ggx(w: vec3f, alpha: vec2f) -> f32 {
    let at = alpha_tan(w, alpha);
    return 0.5 * (sqrt(1.0 + at * at) - 1.0);
}

fn lambda_beckmann(w: vec3f, alpha: vec2f) -> f32 {
    let at = alpha_tan(w, alpha);
    if at < 1e-6 { return 0.0; }
    let a = 1.0 / at;
    // Walter 2007 eq. 27: Lambda = (erf(a) - 1)/2 + exp(-a^2) / (2 a sqrt(pi)).
    return max(0.5 * (erf_approx(a) - 1.0) + exp(-a * a) / (2.0 * a * 1.7724538509055159), 0.0);
}

fn smith_lambda(w: vec3f, alpha: vec2f, ndf: u32) -> f32 {
    if ndf == NDF_BECKMANN { return lambda_beckmann(w, alpha); }
    return lambda_ggx(w, alpha);
}

// Height-correlated masking-shadowing (Heitz 2014 eq. 99).
fn smith_g2(wi: vec3f, wo: vec3f, alpha: vec2f, ndf: u32) -> f32 {
    return 1.0 / (1.0 + smith_lambda(wi, alpha, ndf) + smith_lambda(wo, alpha, ndf));
}

fn smith_g1(w: vec3f, alpha: vec2f, ndf: u32) -> f32 {
    return 1.0 / (1.0 + smith_lambda(w, alpha, ndf));
}

fn fresnel_schlick(f0: vec3f, cos_theta: f32) -> vec3f {
    let c = clamp(1.0 - cos_theta, 0.0, 1.0);
    let c2 = c * c;
    return f0 + (vec3f(1.0) - f0) * (c2 * c2 * c);
}

// Cook–Torrance specular times cos(theta_i): D G2 F / (4 cos_o). Zero below the horizon.
fn microfacet_specular_cos(wi: vec3f, wo: vec3f, alpha: vec2f, ndf: u32, f0: vec3f) -> vec3f {
    if wi.z <= 0.0 || wo.z <= 0.0 { return vec3f(0.0); }
    let h = normalize(wi + wo);
    let d = ndf_eval(h, alpha, ndf);
    let g = smith_g2(wi, wo, alpha, ndf);
    let f = fresnel_schlick(f0, dot(wi, h));
    return f * (d * g / (4.0 * max(wo.z, COS_EPS)));
}

// Diffuse BRDF times cos(theta_i) of the base material; metals have none.
fn diffuse_cos(m: Material, wi: vec3f, wo: vec3f) -> vec3f {
    if wi.z <= 0.0 || wo.z <= 0.0 { return vec3f(0.0); }
    let albedo = m.base_color * (1.0 - m.metallic);
    if m.diffuse == DIFFUSE_BURLEY {
        // Burley 2012: f_d = albedo/pi (1 + (F90-1)(1-cos_i)^5)(1 + (F90-1)(1-cos_o)^5),
        // F90 = 0.5 + 2 roughness cos_d^2 with roughness = sqrt(alpha) (Burley's "roughness").
        let h = normalize(wi + wo);
        let cos_d = dot(wi, h);
        let r = sqrt(0.5 * (m.alpha.x + m.alpha.y));
        let f90 = 0.5 + 2.0 * r * cos_d * cos_d;
        let fi = 1.0 + (f90 - 1.0) * pow(1.0 - wi.z, 5.0);
        let fo = 1.0 + (f90 - 1.0) * pow(1.0 - wo.z, 5.0);
        return albedo * (INV_PI * fi * fo * wi.z);
    }
    return albedo * (INV_PI * wi.z);
}
