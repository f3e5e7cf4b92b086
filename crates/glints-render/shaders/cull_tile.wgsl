// Geometry of a light-culling tile and the tests that drop a light from it (cull.wgsl builds the
// lists with them, light_stats.wgsl measures them). Every test is conservative: it drops a light
// only where the light contributes exactly 0 to every point the tile can shade, so the culled
// image equals the brute-force one bit for bit:
//   - beyond its range a point or spot light contributes exactly 0 (range_window of lights.wgsl);
//   - outside its outer cone a spot light contributes exactly 0 (smoothstep(cos_outer, cos_inner,
//     c) is 0 for c <= cos_outer, and from_light keeps cos_inner > cos_outer);
//   - an area light contributes exactly 0 beyond `range` of its nearest point (area_window), so
//     outside the sphere of radius range + its bounding radius about its centre, and behind
//     (or in) the plane of a one-sided rect or disk.
// The margins below only widen the tests (they cover rounding between the culling geometry and
// the shading's own reconstruction of the point), so they cost tightness, never correctness.

// Relative margin on every distance compared (rounding of normalize/cross/dot: ~1e-6).
const CULL_REL: f32 = 1e-4;
// Absolute margin in metres: light_sample floors the distance at 1 mm, where its direction (and
// so the cone term) is no longer the exact one; a region within 2 mm of the apex is never dropped.
const CULL_ABS: f32 = 2e-3;
// Margin on a tile's depth-buffer bounds before they are turned into view depths: 16 ulps of a
// depth near 1 (6e-8 each) also covers the cancellation in inverting the projection (~1e-7 in d).
const CULL_DEPTH_EPS: f32 = 1e-6;

// World-space unit direction from the eye through a point of the screen (pixel coordinates).
fn screen_ray(p: vec2f) -> vec3f {
    let ndc = vec2f(p.x / frame.viewport.x * 2.0 - 1.0, 1.0 - p.y / frame.viewport.y * 2.0);
    let far = frame.inv_view_proj * vec4f(ndc, 1.0, 1.0);
    return normalize(far.xyz / far.w - frame.eye);
}

// A tile's view frustum: side planes through the eye (normals into the frustum), the view axis,
// and its corner rays scaled to view depth 1 (a corner at view depth z is eye + corner[k] * z).
struct TileFrustum {
    planes: array<vec3f, 4>,
    forward: vec3f,
    corner: array<vec3f, 4>,
}

fn tile_frustum(t: vec2u) -> TileFrustum {
    let lo = vec2f(t * CULL_TILE);
    let hi = min(vec2f((t + 1u) * CULL_TILE), frame.viewport);
    let rays = array<vec3f, 4>(screen_ray(lo), screen_ray(vec2f(hi.x, lo.y)), screen_ray(hi), screen_ray(vec2f(lo.x, hi.y)));
    let centre = screen_ray(0.5 * (lo + hi));
    var f: TileFrustum;
    f.forward = screen_ray(0.5 * frame.viewport);
    for (var k = 0u; k < 4u; k++) {
        var n = normalize(cross(rays[k], rays[(k + 1u) % 4u]));
        if dot(n, centre) < 0.0 { n = -n; }
        f.planes[k] = n;
        f.corner[k] = rays[k] / dot(rays[k], f.forward);
    }
    return f;
}

// View depth (distance along the view axis from the eye) of the depth-buffer value d.
fn view_depth(f: TileFrustum, d: f32) -> f32 {
    let p = frame.inv_view_proj * vec4f(0.0, 0.0, d, 1.0);
    return dot(p.xyz / p.w - frame.eye, f.forward);
}

// The light's sphere of influence, widened by the margins; c = centre relative to the eye.
// Area lights: range about the nearest emitter point, so range + the bounding radius about the
// centre (l.radius, 0 for point and spot lights).
fn cull_radius(l: Light, c: vec3f) -> f32 {
    let r = l.range + l.radius;
    return r + CULL_REL * (r + length(c)) + CULL_ABS;
}

// A one-sided area light (rect, disk: c its centre relative to the eye) against the part of the
// tile frustum between view depths z0 <= z1: that part is the convex hull of its 8 corners, so
// if every corner lies behind the emitter's plane (beyond the margin) so does every point the
// tile shades there, and area_window gives 0 for all of them.
fn area_front_in_tile(f: TileFrustum, l: Light, c: vec3f, z0: f32, z1: f32) -> bool {
    if l.kind != LIGHT_RECT && l.kind != LIGHT_DISK { return true; }
    let eps = CULL_REL * (l.range + l.radius + length(c)) + CULL_ABS;
    var m = -3.0e38;
    for (var k = 0u; k < 4u; k++) {
        m = max(m, max(dot(f.corner[k] * z0 - c, l.direction), dot(f.corner[k] * z1 - c, l.direction)));
    }
    return m + eps > 0.0;
}

// Sphere (centre c relative to the eye, radius r) against the tile's side planes and the view
// depths [z0, z1] (forward path: z0 = 0, z1 = infinity: the half-space in front of the eye).
fn sphere_in_tile(f: TileFrustum, c: vec3f, r: f32, z0: f32, z1: f32) -> bool {
    var keep = true;
    for (var k = 0u; k < 4u; k++) {
        keep = keep && dot(f.planes[k], c) >= -r;
    }
    let zc = dot(c, f.forward);
    return keep && zc + r >= z0 && zc - r <= z1;
}

// Spot cone against the part of the tile frustum between view depths z0 <= z1: that part is the
// convex hull of its 8 corners, so the sphere through them about their mean bounds it. The
// sphere (centre s, radius rs, relative to the apex) misses the cone {x : dot(x, dir) >=
// |x| cos θ} iff its distance to the cone exceeds rs: in the plane of the axis and s, with a the
// axial and b the radial coordinate of s, the nearest cone point is on the boundary ray
// (cos θ, sin θ) when a cos θ + b sin θ >= 0 — distance b cos θ - a sin θ — else the apex —
// distance |s| (the cone is convex because θ < 90°; wider cones are never dropped).
fn cone_reaches(f: TileFrustum, l: Light, c: vec3f, z0: f32, z1: f32) -> bool {
    if l.kind != LIGHT_SPOT || l.cos_outer <= 0.0 { return true; }
    let mean = 0.25 * (f.corner[0] + f.corner[1] + f.corner[2] + f.corner[3]);
    let zm = 0.5 * (z0 + z1);
    var rs = 0.0;
    for (var k = 0u; k < 4u; k++) {
        rs = max(rs, max(length(f.corner[k] * z0 - mean * zm), length(f.corner[k] * z1 - mean * zm)));
    }
    let s = mean * zm - c;
    let len = length(s);
    rs += CULL_REL * (rs + len) + CULL_ABS;
    let a = dot(s, l.direction);
    let b = sqrt(max(len * len - a * a, 0.0));
    let cos_t = l.cos_outer;
    let sin_t = sqrt(max(1.0 - cos_t * cos_t, 0.0));
    let dist = select(len, b * cos_t - a * sin_t, a * cos_t + b * sin_t >= 0.0);
    return dist <= rs;
}

// The spot's reach (the spherical sector: apex, axis, outer cone, range) against one plane,
// inside where dot(n, x) + off >= 0 (x relative to the eye): whether some sector point is inside.
// The sector's greatest dot(n, x) is at the apex or at range along the cone direction nearest n:
// for an axis at angle α to n, that direction makes α - θ with n, or is n itself when α <= θ
// (dot(n, axis) >= cos θ).
fn sector_meets_plane(n: vec3f, off: f32, c: vec3f, l: Light, eps: f32) -> bool {
    let cd = dot(n, l.direction);
    let ct = l.cos_outer;
    var m = 1.0;
    if cd < ct {
        m = cd * ct + sqrt(max(1.0 - cd * cd, 0.0)) * sqrt(max(1.0 - ct * ct, 0.0));
    }
    return dot(n, c) + off + l.range * max(m, 0.0) + eps >= 0.0;
}

// The spot's sector against the tile's side planes and its view depths [z0, z1].
fn sector_in_tile(f: TileFrustum, l: Light, c: vec3f, z0: f32, z1: f32) -> bool {
    if l.kind != LIGHT_SPOT || l.cos_outer <= 0.0 { return true; }
    let eps = CULL_REL * (l.range + length(c)) + CULL_ABS;
    var keep = sector_meets_plane(f.forward, -z0, c, l, eps) && sector_meets_plane(-f.forward, z1, c, l, eps);
    for (var k = 0u; k < 4u; k++) {
        keep = keep && sector_meets_plane(f.planes[k], 0.0, c, l, eps);
    }
    return keep;
}

// Whether light l may reach a point of the tile with view depth in [z0, z1] (a tile with no
// depth bounds: z0 = 0, z1 = a huge value). Directional lights reach every tile.
fn light_in_tile(f: TileFrustum, l: Light, z0: f32, z1: f32) -> bool {
    if l.kind == LIGHT_DIRECTIONAL { return true; }
    let c = l.position - frame.eye;
    let r = cull_radius(l, c);
    if !sphere_in_tile(f, c, r, z0, z1) { return false; }
    if !sector_in_tile(f, l, c, z0, z1) { return false; }
    // The cone only matters where the sphere and the depth range overlap.
    let zc = dot(c, f.forward);
    let za = max(max(z0, zc - r), 0.0);
    let zb = min(z1, zc + r);
    if is_area_light(l) { return area_front_in_tile(f, l, c, za, zb); }
    return cone_reaches(f, l, c, za, zb);
}

// The test before depth bounds and cones (kept for the statistics: lights per tile "before").
fn light_in_tile_frustum_only(f: TileFrustum, l: Light) -> bool {
    if l.kind == LIGHT_DIRECTIONAL { return true; }
    let c = l.position - frame.eye;
    return sphere_in_tile(f, c, l.range + l.radius, 0.0, 3.0e38);
}
