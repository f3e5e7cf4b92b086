// A Unity Shader Graph Custom Function (type File, name GlintsDeliot2023) around an exported
// glint method; the same shape serves any engine that takes HLSL functions. Generate first:
//
//     glints export --target hlsl --method deliot2023 --out <this folder>/generated
//
// Unity binds textures by name and has no register spaces: declare the method's texture here
// and turn the exported declaration off with its _DECLARED macro. Import deliot2023-
// deliot2023_noise.exr as an R32G32B32A32_UInt texture (point filtering, no mipmaps, no
// compression) and assign it to the material property `deliot2023_noise`.
Texture2D<uint4> deliot2023_noise;
#define DELIOT2023_NOISE_DECLARED
#include "generated/deliot2023.hlsl"

// Inputs as Shader Graph gives them: UV0, object-space position, world-space normal, tangent
// (w = bitangent sign) and view direction (toward the eye), the main light's direction (toward
// the light) and colour (irradiance, W/m^2 in HDRP's physical units). Output: the glinty
// specular radiance from that light; add it to the lit result (Emission) and set the Lit
// specular to 0 so the base lobe is not counted twice.
void GlintsDeliot2023_float(float2 UV, float3 PositionOS, float3 NormalWS, float4 TangentWS, float3 ViewDirWS,
                            float3 LightDirWS, float3 LightColor, float3 BaseColor, float Metallic, float Alpha, float ViewDistance,
                            float LogDensity, float MicrofacetRoughness, float DensityRandomization, float Seed,
                            out float3 Specular)
{
    float3 n = normalize(NormalWS);
    float3 t = normalize(TangentWS.xyz - n * dot(n, TangentWS.xyz));
    float3 b = cross(n, t) * (TangentWS.w < 0.0 ? -1.0 : 1.0);
    float3 v = normalize(ViewDirWS);
    float3 wo = float3(dot(v, t), dot(v, b), max(dot(v, n), 1e-4));
    wo = normalize(wo);
    float3 wi = float3(dot(LightDirWS, t), dot(LightDirWS, b), dot(LightDirWS, n));

    GlintSurface s;
    s.uv = UV;
    s.duv_dx = ddx(UV);
    s.duv_dy = ddy(UV);
    s.pos_obj = PositionOS;
    s.dpos_dx = ddx(PositionOS);
    s.dpos_dy = ddy(PositionOS);
    s.view_dist = ViewDistance; // eye to point, world units
    s.seed = (uint)Seed;
    s.t = t;
    s.b = b;
    s.n = n;
    s.wo = wo;
    // The unit normal's derivatives in the tangent frame (the curvature over the pixel;
    // chermain2021's geometric glint anti-aliasing reads them, deliot2023 does not).
    float3 dnx = ddx(n);
    float3 dny = ddy(n);
    s.dn = float4(dot(dnx, t), dot(dnx, b), dot(dny, t), dot(dny, b));
    // The normal map's slope covariance over the pixel (LEAN moments; chermain2021 reads it):
    // none here.
    s.slope_cov = float3(0.0, 0.0, 0.0);

    Material m;
    m.base_color = BaseColor;
    m.metallic = Metallic;
    m.alpha = float2(Alpha, Alpha); // microfacet alpha = perceptual roughness squared
    m.ndf = 0u;                     // GGX
    m.diffuse = 0u;
    m.f0_dielectric = 0.04;
    m.seed = (uint)Seed;
    m.glints = 1u;
    m._pad = 0u;

    // Parameters (units, ranges, defaults: `glints methods deliot2023`).
    Deliot2023Params p;
    p.screen_space_scale = 1.5;
    p.log_microfacet_density = LogDensity;
    p.microfacet_roughness = MicrofacetRoughness;
    p.density_randomization = DensityRandomization;
    p.unbiased_count = 1u;
    p._pad0_ = 0u; // naga appends _ to names ending in a digit
    p._pad1_ = 0u;
    p._pad2_ = 0u;

    Deliot2023Pixel px = deliot2023_prepare(p, s, m);
    Specular = deliot2023_eval(p, px, m, wi, wo) * LightColor;
}

#ifdef GLINTS_EXAMPLE_ENTRY
// Only for checking that this file compiles outside Unity (the export tests do).
float4 example_main(float2 uv : TEXCOORD0, float3 pos : TEXCOORD1, float3 nrm : TEXCOORD2, float4 tan : TEXCOORD3) : SV_Target
{
    float3 spec;
    GlintsDeliot2023_float(uv, pos, nrm, tan, float3(0, 0, 1), normalize(float3(0.3, 0.2, 1)), float3(1, 1, 1),
                           float3(0.9, 0.7, 0.3), 1.0, 0.3, 5.0, 20.0, 0.3, 0.5, 7.0, spec);
    return float4(spec, 1.0);
}
#endif
