// Hybrid near/far glints (issue 24; the thesis's proposed future work, §4.4.7): the band
// measure, the blend weight and the band's debug colours, shared by every near+far pair. The
// pair's own structs, prepare and eval are generated (glints_methods::hybrid); README.md there
// argues the choices.

// The transition measure: expected microfacets (or flakes) in the pixel's footprint, N =
// density x the pixel's UV area. The pixel square maps to UV through the Jacobian
// J = [duv_dx duv_dy]; its area is |det J| = major x minor of footprint_axes (the product of J's
// singular values). `density` is the near method's mean microfacet density per unit UV area,
// set from its parameters on the CPU (hybrid::near_density). Where N is large a single
// microfacet is far below a pixel and the near method's glints have averaged into its
// statistics: that is where a cheap far method can take over.
fn hybrid_flakes_per_pixel(density: f32, s: GlintSurface) -> f32 {
    let f = footprint_axes(s.duv_dx, s.duv_dy, vec2f(1.0, 0.0));
    return density * f.major * f.minor;
}

// The far method's weight: 0 (near only) up to `start` microfacets per pixel, 1 (far only) from
// `end`, linear in ln N between. A zoom by a factor k multiplies N by k^2, so along a zoom the
// weight moves by the same amount every step: the change of the mean between near and far is
// spread evenly over the band. NaN or non-positive N gives 0 (the near method).
fn hybrid_weight(n: f32, start: f32, end: f32) -> f32 {
    if !(n > start) { return 0.0; }
    if n >= end { return 1.0; }
    return clamp(log(n / start) / log(end / start), 0.0, 1.0);
}

// Ordered per-pixel choice (blend = dither): 1 (far) where a hash of the surface cell is below
// w, else 0 (near), so each pixel in the band runs ONE method and the fraction of far pixels
// is w on average (the mean stays continuous; no two glint patterns overlaid). The cell is the
// UV square of the footprint's octave (2^ceil(log2 major)): it moves with the surface, not the
// screen, so the choice does not crawl while the camera moves within an octave.
fn hybrid_dither(w: f32, s: GlintSurface) -> f32 {
    if w <= 0.0 || w >= 1.0 { return w; }
    let f = footprint_axes(s.duv_dx, s.duv_dy, vec2f(1.0, 0.0));
    let lvl = ceil(log2(max(f.major, 1e-20)));
    let cell = floor(s.uv / exp2(lvl));
    let h = pcg3d(vec3u(vec2u(vec2i(cell)), bitcast<u32>(i32(lvl)) ^ (s.seed * 2654435761u)));
    return select(0.0, 1.0, u32_to_unit(h.x) < w);
}

// The band's debug view (band_view = 1): the specular term tinted and a tinted diffuse-like
// term added (`cos_in`: cos theta_i for a point light, the emitter's form factor for an area
// light; 2/pi of it, so the zones show on surfaces whose diffuse term dominates): red where
// only the near method runs, green where only the far one does, yellow in the band.
fn hybrid_show(view: u32, w: f32, f: vec3f, cos_in: f32) -> vec3f {
    if view == 0u { return f; }
    var tint = vec3f(1.0, 1.0, 0.05);
    if w <= 0.0 { tint = vec3f(1.0, 0.05, 0.05); }
    if w >= 1.0 { tint = vec3f(0.05, 1.0, 0.05); }
    return (f + vec3f(2.0 * INV_PI * max(cos_in, 0.0))) * tint;
}
