// Scene-side data shared by every pass: the frame and light bindings (group 0), lights, the
// object uniform, and the construction of a GlintSurface. Layouts match
// `glints_render::gpu_types` (checked by a test).

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<storage, read> lights: array<Light>;
// Per culling tile: the number of lights that may reach it, then their indices
// (stride light_count + 1). Written by cull.wgsl.
@group(0) @binding(2) var<storage, read> tile_lights: array<u32>;

const CULL_TILE: u32 = 16u;

const LIGHT_POINT: u32 = 0u;
const LIGHT_SPOT: u32 = 1u;
const LIGHT_DIRECTIONAL: u32 = 2u;
// Area lights (issue 20): kind = LIGHT_RECT + the contract's AREA_* shape (common/area.wgsl).
const LIGHT_RECT: u32 = 3u;
const LIGHT_DISK: u32 = 4u;
const LIGHT_SPHERE: u32 = 5u;

struct Light {
    // Point, spot: the light's position; area lights: the emitter's centre. World space.
    position: vec3f,
    kind: u32,
    // Linear colour times intensity: W/sr (point, spot), W/m^2 (directional), or the emitter's
    // radiance W m^-2 sr^-1 (area lights: power / (pi area), gpu_types::LightGpu::from_light).
    radiance: vec3f,
    range: f32,
    // Direction the light travels (spot, directional), world space, unit; rect and disk: the
    // normal of their emitting side (= normalize(cross(axis_x, axis_y))).
    direction: vec3f,
    cos_outer: f32,
    // Rect: half its width and height along its edges; disk: two perpendicular radii.
    axis_x: vec3f,
    cos_inner: f32,
    axis_y: vec3f,
    // Area lights: the emitter's bounding radius about `position` (rect: half-diagonal; disk,
    // sphere: radius); 0 otherwise. Culling adds it to the range.
    radius: f32,
}

struct Object {
    model: mat4x4f,
    // Inverse transpose of the model matrix (for normals and tangents).
    normal_mat: mat4x4f,
    // Index of the object's material in the scene.
    material: u32,
    // The object's index in the scene's draw order (visibility_layout.wgsl).
    draw: u32,
    // Its mesh in the scene geometry buffer (lighting.wgsl): the word of its first index, and
    // the number of the vertex its indices count from.
    index_word: u32,
    base_vertex: u32,
}

struct LightSample {
    // Unit direction toward the light, world space.
    wi: vec3f,
    // Irradiance on a surface facing the light, W/m^2 per channel.
    irradiance: vec3f,
}

// Point and spot falloff: inverse square times the windowing of Karis 2013 ("Real Shading in
// Unreal Engine 4"), which reaches exactly 0 at the range so culling by range is exact.
fn range_window(d: f32, range: f32) -> f32 {
    let r = d / range;
    let r4 = r * r * r * r;
    let w = clamp(1.0 - r4, 0.0, 1.0);
    return w * w;
}

fn light_sample(l: Light, p: vec3f) -> LightSample {
    if l.kind == LIGHT_DIRECTIONAL {
        return LightSample(-l.direction, l.radiance);
    }
    let v = l.position - p;
    // 1 mm floor: a light on the surface stays finite.
    let d2 = max(dot(v, v), 1e-6);
    let d = sqrt(d2);
    let wi = v / d;
    var e = l.radiance * (range_window(d, l.range) / d2);
    if l.kind == LIGHT_SPOT {
        let c = dot(-wi, l.direction);
        e *= smoothstep(l.cos_outer, l.cos_inner, c);
    }
    return LightSample(wi, e);
}

fn to_tangent(s: GlintSurface, w: vec3f) -> vec3f {
    return vec3f(dot(w, s.t), dot(w, s.b), dot(w, s.n));
}

// ---- area lights (rect, disk, sphere; issue 20) ----

fn is_area_light(l: Light) -> bool {
    return l.kind >= LIGHT_RECT && l.kind <= LIGHT_SPHERE;
}

// Distance from p to the nearest point of the emitter (0 on or inside it).
fn area_distance(l: Light, p: vec3f) -> f32 {
    let v = p - l.position;
    if l.kind == LIGHT_SPHERE {
        return max(length(v) - l.radius, 0.0);
    }
    let h = dot(v, l.direction);
    if l.kind == LIGHT_RECT {
        // In-plane coordinates in units of the half-edges, clamped onto the rectangle.
        let u = clamp(dot(v, l.axis_x) / max(dot(l.axis_x, l.axis_x), 1e-30), -1.0, 1.0);
        let w = clamp(dot(v, l.axis_y) / max(dot(l.axis_y, l.axis_y), 1e-30), -1.0, 1.0);
        return length(v - u * l.axis_x - w * l.axis_y);
    }
    let q = length(v - h * l.direction);
    let out = max(q - l.radius, 0.0);
    return sqrt(h * h + out * out);
}

// What an area light's contribution at p is multiplied by: Karis's range window of the
// distance to the emitter (exactly 0 at `range` and beyond, so culling by the sphere of radius
// range + radius about the centre is exact), and exactly 0 where the emitter cannot be seen
// from its emitting side: behind or in the plane of a rect or disk, inside a sphere (whose
// surface emits outward). Also what light_stats counts as "reaches the point".
fn area_window(l: Light, p: vec3f) -> f32 {
    let v = p - l.position;
    if l.kind == LIGHT_SPHERE {
        if dot(v, v) <= l.radius * l.radius { return 0.0; }
    } else if dot(v, l.direction) <= 0.0 {
        return 0.0;
    }
    return range_window(area_distance(l, p), l.range);
}

// The contract's AreaLight (common/area.wgsl) for the light seen from the surface point p:
// centre relative to p and axes, in the surface's tangent frame. The frame is a rotation, or a
// reflection where the tangent's sign flips the bitangent (mirrored UVs); a reflection turns
// cross(ex, ey) to the back side, so ex and ey are then swapped (the same rectangle or disk,
// its emitting side kept).
fn area_light_local(s: GlintSurface, l: Light, p: vec3f) -> AreaLight {
    var al: AreaLight;
    al.center = to_tangent(s, l.position - p);
    al.shape = l.kind - LIGHT_RECT;
    al.ex = vec3f(0.0);
    al.ey = vec3f(0.0);
    al.radius = 0.0;
    al._pad = 0.0;
    if l.kind == LIGHT_SPHERE {
        al.radius = l.radius;
        return al;
    }
    if l.kind == LIGHT_DISK { al.radius = l.radius; }
    let ex = to_tangent(s, l.axis_x);
    let ey = to_tangent(s, l.axis_y);
    let mirrored = dot(cross(s.t, s.b), s.n) < 0.0;
    al.ex = select(ex, ey, mirrored);
    al.ey = select(ey, ex, mirrored);
    return al;
}

// The base material's diffuse term integrated over the emitter: ∫ f_d cos dω. Lambert: exactly
// albedo/pi × the cosine-weighted solid angle `ff` (area_form_factor). Burley: its
// retro-reflection factors evaluated once, at the direction of the emitter's centre (clamped
// just above the horizon), times the same integral — an approximation, exact in the limit of
// a small light and within Burley's own angular variation (a few per cent) across the emitter.
fn diffuse_area(m: Material, al: AreaLight, ff: f32, wo: vec3f) -> vec3f {
    var wr = al.center / max(length(al.center), 1e-30);
    wr.z = max(wr.z, 1e-3);
    wr = normalize(wr);
    return diffuse_cos(m, wr, wo) * (ff / wr.z);
}

// Builds the method's GlintSurface from interpolated attributes (forward) or the attributes
// rebuilt from the visibility buffer (deferred, lighting.wgsl).
// `n_geo` is the interpolated vertex normal (world, not normalized) and `dn_dx`, `dn_dy` its
// screen derivatives (GlintSurface.dn); `n_in` the shading normal (normal-mapped where textured)
// and `slope_cov` the normal map's filtered slope covariance (TexSample.slope_cov).
fn make_surface(uv: vec2f, duv_dx: vec2f, duv_dy: vec2f, pos_obj: vec3f, dpos_dx: vec3f, dpos_dy: vec3f,
                world_pos: vec3f, n_in: vec3f, t_in: vec4f, seed: u32,
                n_geo: vec3f, dn_dx: vec3f, dn_dy: vec3f, slope_cov: vec3f) -> GlintSurface {
    var n = normalize(n_in);
    var t = t_in.xyz - n * dot(n, t_in.xyz);
    if dot(t, t) < 1e-12 {
        // Degenerate tangent: any unit vector perpendicular to n.
        t = select(vec3f(1.0, 0.0, 0.0), vec3f(0.0, 1.0, 0.0), abs(n.x) > 0.9);
        t = t - n * dot(n, t);
    }
    t = normalize(t);
    let b = cross(n, t) * select(1.0, -1.0, t_in.w < 0.0);
    let to_eye = frame.eye - world_pos;
    let dist = length(to_eye);
    var s: GlintSurface;
    s.uv = uv;
    s.duv_dx = duv_dx;
    s.duv_dy = duv_dy;
    s.pos_obj = pos_obj;
    s.dpos_dx = dpos_dx;
    s.dpos_dy = dpos_dy;
    s.view_dist = dist;
    s.seed = seed;
    s.t = t;
    s.b = b;
    s.n = n;
    var wo = vec3f(dot(to_eye, t), dot(to_eye, b), dot(to_eye, n)) / max(dist, 1e-12);
    // Interpolated normals can face slightly away at silhouettes: keep wo above the horizon.
    wo.z = max(wo.z, COS_EPS);
    s.wo = normalize(wo);
    // Derivatives of the unit vertex normal: d(n / |n|) = (dn - u (u . dn)) / |n|, u = n / |n|,
    // in the tangent frame. Non-finite (degenerate triangles): 0, i.e. no curvature.
    let len = max(length(n_geo), 1e-20);
    let u = n_geo / len;
    let ux = (dn_dx - u * dot(u, dn_dx)) / len;
    let uy = (dn_dy - u * dot(u, dn_dy)) / len;
    let dn = vec4f(dot(ux, t), dot(ux, b), dot(uy, t), dot(uy, b));
    s.dn = select(vec4f(0.0), dn, abs(dn) < vec4f(1e30));
    s.slope_cov = slope_cov;
    return s;
}
