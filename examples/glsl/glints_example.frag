#version 450
#extension GL_GOOGLE_include_directive : require
// A complete fragment shader using an exported glint method (here deliot2023; any method's
// file works the same way, only the struct and function names change). One directional light,
// Lambert + glinty specular, linear radiance out. Generate the library first:
//
//     glints export --target glsl --method deliot2023 --out examples/glsl/generated
//
// then compile: glslangValidator -G glints_example.frag (OpenGL 4.5) or -V (Vulkan).
// The library declares the method's texture (`deliot2023_noise`, an RGBA32UI 2-D texture at
// binding DELIOT2023_NOISE_BINDING, default 4) and every function; see docs/integration.md.

#include "generated/deliot2023.glsl"

// From the vertex shader. World-space normal and tangent (w = bitangent sign, MikkTSpace).
layout(location = 0) in vec2 v_uv;
layout(location = 1) in vec3 v_pos_obj;
layout(location = 2) in vec3 v_pos_world;
layout(location = 3) in vec3 v_normal;
layout(location = 4) in vec4 v_tangent;

layout(location = 0) out vec4 o_radiance;

layout(std140, binding = 0) uniform Frame {
    vec3 eye_world;
    uint material_seed;
    // Direction toward the light (world, unit) and its irradiance (W/m^2, RGB).
    vec3 light_dir;
    float _pad0;
    vec3 light_irradiance;
    float _pad1;
} frame;

layout(std140, binding = 1) uniform MaterialBlock { Material material; };
layout(std140, binding = 2) uniform ParamsBlock { Deliot2023Params params; };

vec3 to_tangent(vec3 w, vec3 t, vec3 b, vec3 n) { return vec3(dot(w, t), dot(w, b), dot(w, n)); }

void main() {
    // Orthonormal tangent frame: t follows increasing u, b increasing v, n the shading normal.
    vec3 n = normalize(v_normal);
    vec3 t = normalize(v_tangent.xyz - n * dot(n, v_tangent.xyz));
    vec3 b = cross(n, t) * (v_tangent.w < 0.0 ? -1.0 : 1.0);
    vec3 to_eye = frame.eye_world - v_pos_world;
    float dist = length(to_eye);
    vec3 wo = to_tangent(to_eye / dist, t, b, n);
    wo.z = max(wo.z, 1e-4); // silhouettes: keep the view above the horizon
    wo = normalize(wo);
    vec3 wi = to_tangent(frame.light_dir, t, b, n);

    // Per-pixel derivatives drive the methods' level of detail: use the hardware ones. The unit
    // normal's, in the tangent frame, are the curvature over the pixel (chermain2021's GGAA).
    vec3 dnx = dFdx(n);
    vec3 dny = dFdy(n);
    vec4 dn = vec4(dot(dnx, t), dot(dnx, b), dot(dny, t), dot(dny, b));
    GlintSurface s = GlintSurface(v_uv, dFdx(v_uv), dFdy(v_uv), v_pos_obj, dFdx(v_pos_obj), dFdy(v_pos_obj),
                                  dist, frame.material_seed, t, b, n, wo, dn,
                                  vec3(0.0)); // slope_cov: this example has no normal map (LEAN)
    Deliot2023Pixel px = deliot2023_prepare(params, s, material);   // once per pixel
    vec3 f = diffuse_cos(material, wi, wo) + deliot2023_eval(params, px, material, wi, wo); // per light
    o_radiance = vec4(f * frame.light_irradiance, 1.0);
}
