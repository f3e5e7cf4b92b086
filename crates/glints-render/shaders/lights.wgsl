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

struct Light {
    position: vec3f,
    kind: u32,
    // Linear colour times intensity: W/sr (point, spot) or W/m^2 (directional).
    radiance: vec3f,
    range: f32,
    // Direction the light travels (spot, directional), world space, unit.
    direction: vec3f,
    cos_outer: f32,
    cos_inner: f32,
    _p0: f32,
    _p1: f32,
    _p2: f32,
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

// Builds the method's GlintSurface from interpolated attributes (forward) or the attributes
// rebuilt from the visibility buffer (deferred, lighting.wgsl).
fn make_surface(uv: vec2f, duv_dx: vec2f, duv_dy: vec2f, pos_obj: vec3f, dpos_dx: vec3f, dpos_dy: vec3f,
                world_pos: vec3f, n_in: vec3f, t_in: vec4f, seed: u32) -> GlintSurface {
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
    return s;
}
