// none — the "Lit" baseline of the thesis (its unmodified HDRP Lit specular).
//
// Cook–Torrance microfacet specular with the material's own NDF (GGX or Beckmann),
// height-correlated Smith masking and Schlick Fresnel (see common/microfacet.wgsl for the
// references). No glints: this is what every glint method is measured against.

struct NoneParams {
    // WGSL has no empty structs; padding to 16 bytes, unused.
    _unused0: u32,
    _unused1: u32,
    _unused2: u32,
    _unused3: u32,
}

struct NonePixel {
    f0: vec3f,
}

fn none_prepare(p: NoneParams, s: GlintSurface, m: Material) -> NonePixel {
    return NonePixel(material_f0(m));
}

fn none_eval(p: NoneParams, px: NonePixel, m: Material, wi: vec3f, wo: vec3f) -> vec3f {
    return microfacet_specular_cos(wi, wo, m.alpha, m.ndf, px.f0);
}
