// The light loop shared by the forward and deferred paths: the method's prepare stage once per
// pixel, then (diffuse + method specular) times irradiance for every point, spot and
// directional light, and (diffuse + the method's area entry point) times radiance for every
// area light (rect, disk, sphere: lights.wgsl).

// Pipeline-overridable constant: each method's forward and deferred lighting pipelines are built
// twice, with GLINTS_ON = true for materials with glints on and false for materials with glints
// off (the benchmark's `<id>:off`). With false the material's `glints` flag is the constant 0, so
// the method's own glints-off branch (its smooth lobe) is the only code left once the driver folds
// constants: the glint code costs no registers and no time there (SPEC §4, glints off ≤ 1.02×
// `none`). The flag itself stays in `Material` for code that runs the method without this pass
// (probe kernels, exported shaders).
override GLINTS_ON: bool = true;

// Pipeline-overridable constant of the breakdown (`glints bench --breakdown`, renderer
// prepare_only.rs): true = the method's prepare stage runs in full (glints on) once per pixel,
// but every light is shaded with the glints-off prepare and eval (the smooth lobe), so the
// image is the glints-off image and the time is the glints-off time plus the prepare stage.
// The full prepare's result feeds method_pixel_sink, compared with a sum it never reaches in
// practice (a compiler can neither fold the test nor skip the prepare it depends on).
override PREPARE_ONLY: bool = false;
const PREPARE_SINK_NEVER: f32 = -3.0e38;

// Radiance leaving the point toward the eye: the method's prepare stage once, then
// (diffuse + method specular) times irradiance for every light of the pixel's culling tile
// (`pixel` in integer coordinates), or for every light when culling is off.
fn shade(s: GlintSurface, p: MethodParams, mat_in: Material, world_pos: vec3f, pixel: vec2u) -> vec3f {
    var m = mat_in;
    if !GLINTS_ON { m.glints = 0u; }
    let px = method_prepare(p, s, m);
    // What the light loop evaluates: the pixel's own material and prepare, or (PREPARE_ONLY)
    // the glints-off ones; without PREPARE_ONLY these are px and m and fold away.
    var m_eval = m;
    var px_eval = px;
    if PREPARE_ONLY {
        m_eval.glints = 0u;
        px_eval = method_prepare(p, s, m_eval);
    }
    var l_out = vec3f(0.0);
    let culled = frame.cull_tiles_x != 0u;
    var count = frame.light_count;
    var base = 0u;
    if culled {
        let tile = (pixel.y / CULL_TILE) * frame.cull_tiles_x + pixel.x / CULL_TILE;
        base = tile * (frame.light_count + 1u);
        count = tile_lights[base];
    }
    for (var k = 0u; k < count; k++) {
        var i = k;
        if culled { i = tile_lights[base + 1u + k]; }
        let l = lights[i];
        if is_area_light(l) {
            // Area light: (diffuse + the method's area entry point, both ∫ f cos dω over the
            // emitter) × its radiance × the range window (0 behind a one-sided emitter).
            let win = area_window(l, world_pos);
            if win <= 0.0 || all(l.radiance == vec3f(0.0)) { continue; }
            let al = area_light_local(s, l, world_pos);
            // Wholly below the horizon (every point's z <= centre z + bounding radius <= 0).
            if al.center.z + l.radius <= 0.0 { continue; }
            let ff = area_form_factor(al);
            let f = diffuse_area(m, al, ff, s.wo) + method_eval_area(p, px_eval, m_eval, al, s.wo);
            l_out += f * (l.radiance * win);
            continue;
        }
        let ls = light_sample(l, world_pos);
        let wi = to_tangent(s, ls.wi);
        if wi.z <= 0.0 || all(ls.irradiance == vec3f(0.0)) {
            continue;
        }
        let f = diffuse_cos(m, wi, s.wo) + method_eval(p, px_eval, m_eval, wi, s.wo);
        l_out += f * ls.irradiance;
    }
    // The environment, one more light (env_light.wgsl): the smooth lobe by the split sum and
    // diffuse from the irradiance map; skipped (uniform branch) in scenes without one.
    if frame.env.enabled != 0u {
        l_out += env_shade(s, m_eval, p, px_eval);
    }
    if PREPARE_ONLY && method_pixel_sink(px) == PREPARE_SINK_NEVER {
        l_out.x += 1e-30;
    }
    // Contract: never NaN or Inf, never negative.
    let finite = all(l_out == l_out) && all(abs(l_out) < vec3f(3.0e38));
    return select(vec3f(0.0), max(l_out, vec3f(0.0)), finite);
}


