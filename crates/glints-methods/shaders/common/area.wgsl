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

// ---- Geometry of an emitter (issue 20) ----
//
// Rects are integrated exactly as polygons. A disk is integrated as the regular
// AREA_DISK_EDGES-gon of the same area (radius scaled by sqrt(2π / (N sin(2π/N))), 1.0130016 for
// N = 16), which is exact in the small-light limit; its error against the true disk is measured
// by the `area_*` probe tests (docs: ARCHITECTURE "Area lights"). A sphere is replaced by its
// silhouette disk (the circle where the cone of tangents from the point touches the ball:
// centre c (1 − r²/d²), radius r √(d² − r²) / d), which subtends exactly the sphere's solid angle
// and so has the same integral for any function of direction; a point inside (d ≤ r) is treated
// as if the ball's radius were 0.9999 d.

const AREA_DISK_EDGES: u32 = 16u;
// sqrt(2π / (16 sin(2π / 16))): the 16-gon of this circumradius has the disk's area.
const AREA_DISK_SCALE: f32 = 1.0130016;

// The sphere's silhouette disk as an AREA_DISK light facing the point (ex × ey points back
// toward the point, so the one-sided test passes); other shapes are returned unchanged.
fn area_facing(al: AreaLight) -> AreaLight {
    if al.shape != AREA_SPHERE { return al; }
    let d2 = max(dot(al.center, al.center), 1e-30);
    let d = sqrt(d2);
    let r = min(al.radius, 0.9999 * d);
    let w = al.center / d;
    let c = al.center * (1.0 - r * r / d2);
    let rs = r * sqrt(max(d2 - r * r, 0.0)) / d;
    // Any orthonormal pair (u, v) ⟂ w with u × v = −w (toward the point).
    let a = select(vec3f(1.0, 0.0, 0.0), vec3f(0.0, 1.0, 0.0), abs(w.x) > 0.9);
    let u = normalize(cross(a, w));
    let v = cross(u, w);
    return AreaLight(c, AREA_DISK, u * rs, rs, v * rs, 0.0);
}

// Vertex count of the emitter's polygon (after area_facing): 4 for a rect, AREA_DISK_EDGES else.
fn area_vertex_count(al: AreaLight) -> u32 {
    return select(AREA_DISK_EDGES, 4u, al.shape == AREA_RECT);
}

// Vertex i of the emitter's polygon (after area_facing), counter-clockwise around ex × ey.
fn area_vertex(al: AreaLight, i: u32) -> vec3f {
    return al.center + area_vertex_offset(al, i);
}

// Vertex i relative to the centre. Edge vectors are taken as differences of these (small,
// accurate) offsets, not of the vertices: a vertex carries the rounding of the centre (an ulp of
// the distance, ~1e-7 d), which for a light of size 1e-4 d is 1e-3 of an edge and, through the
// cancellation of the edge sum (terms ~ size / d, sum ~ (size / d)²), an error of order 1 in
// the integral (h/area's shrink test, tests/gpu/area_lights.rs).
fn area_vertex_offset(al: AreaLight, i: u32) -> vec3f {
    if al.shape == AREA_RECT {
        let sx = select(-1.0, 1.0, i == 0u || i == 1u);
        let sy = select(-1.0, 1.0, i == 1u || i == 2u);
        return sx * al.ex + sy * al.ey;
    }
    let t = 2.0 * PI * f32(i) / f32(AREA_DISK_EDGES);
    return AREA_DISK_SCALE * (cos(t) * al.ex + sin(t) * al.ey);
}

// Whether the point (the origin) sees the emitting side (after area_facing).
fn area_faces_point(al: AreaLight) -> bool {
    return dot(al.center, cross(al.ex, al.ey)) < 0.0;
}

// One edge's term of Lambert's / Arvo's boundary integral for ∫ cos θ dω over a spherical
// polygon: the angle between a and b times the z of the unit normal of their great circle
// (a, b need not be unit: the atan2 form is exact for any lengths and stable for short edges).
fn area_edge(a: vec3f, b: vec3f) -> f32 {
    return area_edge_e(a, b, b - a);
}

// The same with the edge vector e = b - a given (accurately) by the caller: cross(a, b) =
// cross(a, e) exactly, without the cancellation of two nearly parallel long vectors.
fn area_edge_e(a: vec3f, b: vec3f, e: vec3f) -> f32 {
    let c = cross(a, e);
    let s = length(c);
    if s < 1e-30 { return 0.0; }
    return atan2(s, dot(a, b)) * c.z / s;
}

// ∫ cos θ dω (sr, 0 to π) over the polygon of the emitter (after area_facing) seen through the
// linear map `t` (identity: the emitter itself; an LTC's inverse matrix: its cosine space),
// clipped to the upper half-space z ≥ 0 (the horizon). Each edge is clipped on the fly; a convex
// polygon leaves the half-space at most once and re-enters at most once, and the closing edge
// runs along the horizon from the exit to the entry point. Arvo 1995 / Lambert: the projected
// solid angle is (1/2) |Σ edges|; the sign of the sum is the winding, hence the abs.
fn area_poly_cos_integral(al: AreaLight, t: mat3x3f) -> f32 {
    let n = area_vertex_count(al);
    var sum = 0.0;
    var exit_p = vec3f(0.0);
    var entry_p = vec3f(0.0);
    var crossings = 0u;
    var a = t * area_vertex(al, n - 1u);
    var a_off = area_vertex_offset(al, n - 1u);
    for (var i = 0u; i < n; i++) {
        let b_off = area_vertex_offset(al, i);
        let b = t * (al.center + b_off);
        let e = t * (b_off - a_off);
        a_off = b_off;
        let a_up = a.z >= 0.0;
        let b_up = b.z >= 0.0;
        if a_up && b_up {
            sum += area_edge_e(a, b, e);
        } else if a_up != b_up {
            // The point of the segment on the horizon plane.
            let x = mix(a, b, a.z / (a.z - b.z));
            let xh = vec3f(x.xy, 0.0);
            if a_up {
                sum += area_edge(a, xh);
                exit_p = xh;
            } else {
                sum += area_edge(xh, b);
                entry_p = xh;
            }
            crossings += 1u;
        }
        a = b;
    }
    if crossings >= 2u { sum += area_edge(exit_p, entry_p); }
    return 0.5 * abs(sum);
}

// The emitter's cosine-weighted solid angle above the horizon, ∫ cos θ dω in sr (0 to π):
// Lambert's / Arvo's exact edge integral for the rect (and for the disk's polygon, the sphere's
// silhouette disk's polygon). The Lambertian diffuse term under the light is albedo/π × this × L.
// 0 where the point sees the back of a rect or disk.
fn area_form_factor(light: AreaLight) -> f32 {
    let al = area_facing(light);
    if !area_faces_point(al) { return 0.0; }
    // A tiny light: Ω cos θ of its centre (the edge sum cancels to noise in f32 there).
    let om = area_small_solid_angle(al);
    if om < AREA_SMALL_OMEGA { return om * max(area_center_dir(al).z, 0.0); }
    return area_poly_cos_integral(al, mat3x3f(vec3f(1.0, 0.0, 0.0), vec3f(0.0, 1.0, 0.0), vec3f(0.0, 0.0, 1.0)));
}

// Below this solid angle (sr; angular radius ~0.0056 rad) the helpers use the small-light forms
// (area × cos θ_light / d²), whose relative error there is below 1e-4, where the polygon sums
// lose their digits to cancellation in f32.
const AREA_SMALL_OMEGA: f32 = 1e-4;

// The small-light solid angle of the emitter (after area_facing): its area (rect 4 |ex × ey|,
// disk π |ex × ey|) × |cos θ_light| / d².
fn area_small_solid_angle(al: AreaLight) -> f32 {
    let n = cross(al.ex, al.ey);
    let d2 = max(dot(al.center, al.center), 1e-30);
    let area = select(PI, 4.0, al.shape == AREA_RECT) * length(n);
    return area * abs(dot(n, al.center)) / (max(length(n), 1e-30) * sqrt(d2) * d2);
}

// Solid angle (sr) of the triangle (0, a, b, c) seen from the origin: Van Oosterom & Strackee 1983.
fn area_tri_solid_angle(a: vec3f, b: vec3f, c: vec3f) -> f32 {
    return area_tri_solid_angle_e(a, b, c, b - a, c - a);
}

// The same with the edges e1 = b - a, e2 = c - a given accurately by the caller: the triple
// product a · (b × c) = a · (e1 × e2) exactly, without cancelling long nearly parallel vectors
// (see area_vertex_offset).
fn area_tri_solid_angle_e(a: vec3f, b: vec3f, c: vec3f, e1: vec3f, e2: vec3f) -> f32 {
    let la = length(a);
    let lb = length(b);
    let lc = length(c);
    let num = dot(a, cross(e1, e2));
    let den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
    return abs(2.0 * atan2(num, den));
}

// Solid angle (sr) the emitter subtends (after area_facing; horizon not clipped): the polygon as
// a triangle fan; 0 where the point sees the back. Exact for a rect and for the sphere's disk
// polygon up to the polygon's area match (see above).
fn area_solid_angle(light: AreaLight) -> f32 {
    let al = area_facing(light);
    if !area_faces_point(al) { return 0.0; }
    let om = area_small_solid_angle(al);
    if om < AREA_SMALL_OMEGA { return om; }
    let n = area_vertex_count(al);
    let o0 = area_vertex_offset(al, 0u);
    let v0 = al.center + o0;
    var s = 0.0;
    for (var i = 1u; i + 1u < n; i++) {
        let o1 = area_vertex_offset(al, i);
        let o2 = area_vertex_offset(al, i + 1u);
        s += area_tri_solid_angle_e(v0, al.center + o1, al.center + o2, o1 - o0, o2 - o0);
    }
    return s;
}

// The "most representative point" of the emitter for a lobe around the mirror direction
// r = reflect(−wo, z) (Karis 2013, "Real Shading in Unreal Engine 4", area lights): the point
// of the emitter nearest to the ray along r — for a rect or disk the ray's hit on the light's
// plane clamped into the shape (the centre's projection where the ray runs parallel or away),
// for a sphere the point of the ball nearest to the ray. Returned as a unit direction in the
// tangent frame; if that direction is below the horizon, the emitter's centre direction.
fn area_karis_dir(al: AreaLight, wo: vec3f) -> vec3f {
    let r = vec3f(-wo.x, -wo.y, wo.z);
    var p = al.center;
    if al.shape == AREA_SPHERE {
        let along = dot(al.center, r);
        let to_ray = r * max(along, 0.0) - al.center;
        p = al.center + to_ray * clamp(al.radius / max(length(to_ray), 1e-30), 0.0, 1.0);
    } else {
        let nrm = cross(al.ex, al.ey);
        let den = dot(r, nrm);
        var q = al.center;
        if abs(den) > 1e-30 {
            let t = dot(al.center, nrm) / den;
            if t > 0.0 { q = r * t; }
        }
        let ex2 = max(dot(al.ex, al.ex), 1e-30);
        let ey2 = max(dot(al.ey, al.ey), 1e-30);
        var u = dot(q - al.center, al.ex) / ex2;
        var v = dot(q - al.center, al.ey) / ey2;
        if al.shape == AREA_RECT {
            u = clamp(u, -1.0, 1.0);
            v = clamp(v, -1.0, 1.0);
        } else {
            let l = length(vec2f(u, v));
            if l > 1.0 { u /= l; v /= l; }
        }
        p = al.center + u * al.ex + v * al.ey;
    }
    let l = length(p);
    var w = select(vec3f(0.0, 0.0, 1.0), p / l, l > 1e-30);
    if w.z <= 0.0 { w = area_center_dir(al); }
    return w;
}

fn area_center_dir(al: AreaLight) -> vec3f {
    let lc = length(al.center);
    return select(vec3f(0.0, 0.0, 1.0), al.center / lc, lc > 1e-30);
}

// The representative direction for a lobe of roughness alpha: the emitter's centre direction
// while the light is small against the lobe (angular radius ρ = √(Ω/π) below a quarter of the
// reflected lobe's width 2α, where the lobe is nearly constant over the light and the centre is
// the point-light limit exactly), Karis's point once ρ exceeds the width, linear in between
// (and renormalized): so the approximation is continuous and exact as the light shrinks.
fn area_representative_dir(al: AreaLight, wo: vec3f, alpha: vec2f) -> vec3f {
    let wc = area_center_dir(al);
    let rho = sqrt(area_solid_angle(al) * INV_PI);
    let width = 2.0 * max(sqrt(max(alpha.x * alpha.y, 0.0)), 1e-4);
    let s = clamp((rho / width - 0.25) / 0.75, 0.0, 1.0);
    if s <= 0.0 { return wc; }
    let w = wc + s * (area_karis_dir(al, wo) - wc);
    let l = length(w);
    return select(wc, w / l, l > 1e-20);
}

// ---- The smooth lobe under an area light ----

// The smooth lobe integrated over the emitter, `area_smooth_specular(light, wo, alpha, ndf, f0)`,
// is in ltc.wgsl (composed with a method: it reads the LTC table).

// The weight the adapter's representative-point fallback multiplies `method_eval(wr, wo)` by:
// the smooth lobe's integral over the emitter (`integral`) over the lobe's value at wr (`lobe`),
// channel sums — an effective solid angle, so the glints' footprint average keeps the smooth
// integral's energy; capped at 2π (no light can weigh more than the hemisphere) and the
// emitter's solid angle where the lobe vanishes at wr.
fn area_point_weight(light: AreaLight, integral: vec3f, lobe: vec3f) -> f32 {
    let sl = lobe.x + lobe.y + lobe.z;
    if !(sl > 1e-20) { return area_solid_angle(light); }
    return min((integral.x + integral.y + integral.z) / sl, 2.0 * PI);
}
