// Area lights as the methods see them (issue 20) — the contract's area-light entry point.
//
// An emitter of constant radiance L (W m^-2 sr^-1 per channel; the renderer multiplies by it),
// described RELATIVE TO THE SHADING POINT IN ITS TANGENT FRAME (x = tangent, y = bitangent,
// z = shading normal; world units, not normalized), so a method needs nothing but this struct:
//
// * AREA_RECT:   corners center ± ex ± ey (ex, ey = half the width / height along the edges).
// * AREA_DISK:   the disk center + cos(t) ex + sin(t) ey, |ex| = |ey| = radius, ex ⟂ ey.
// * AREA_SPHERE: the ball of `radius` around center (ex, ey unused, 0).
//
// Rect and disk emit from one side only, toward normalize(cross(ex, ey)); a sphere emits
// outward everywhere. A method's area entry point returns
//
//     <id>_eval_area(p, px, m, light: AreaLight, wo) = ∫_{ω ∈ light} f_s(ω, wo) cos θ(ω) dω
//
// (dimensionless per channel: the specular BRDF × cosine integrated over the solid angle the
// emitter subtends, its back side and the part below the horizon contributing 0). Radiance
// from the light = (diffuse term integrated the same way + that) × L. For a light shrinking to
// a point of the same intensity I = L · A (A = area seen from the point), this tends to
// <id>_eval(wi_center, wo) × A cosθ_light / d² — the point-light result.

const AREA_RECT: u32 = 0u;
const AREA_DISK: u32 = 1u;
const AREA_SPHERE: u32 = 2u;

struct AreaLight {
    center: vec3f,
    shape: u32,
    ex: vec3f,
    radius: f32,
    ey: vec3f,
    _pad: f32,
}
