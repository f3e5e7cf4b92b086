// The deferred path's G-buffer: one 64-byte texel per pixel in a storage buffer, holding what
// the method contract needs (GlintSurface) so that lighting in compute sees the same values as
// the forward path's fragment shader:
//   w0 = uv.x, uv.y, duv_dx.x, duv_dx.y          (f32 bits: UV footprints need full precision)
//   w1 = duv_dy.x, duv_dy.y, pos_obj.x, pos_obj.y (f32)
//   w2 = pos_obj.z, view_dist (f32), dpos_dx.xy, (dpos_dx.z, dpos_dy.x) (2 x f16 each)
//   w3 = dpos_dy.yz (2 x f16), oct(n), oct(t) (2 x snorm16 each), material word
// material word: bits 0..30 = material index, bit 31 = bitangent sign (1 = negative).
// The world position is not stored: it is the eye plus view_dist along the pixel-centre ray.
// Pixels no object covers are recognized by depth 1 (the far plane), not by G-buffer contents.

struct GPixel {
    w0: vec4u,
    w1: vec4u,
    w2: vec4u,
    w3: vec4u,
}

// The material texel (only where the scene has textured materials; otherwise the buffer is a
// 16-byte placeholder and arrayLength tells lighting not to read it): what the material
// textures made of the pixel's material (material_tex.wgsl, TexSample), 16 bytes:
//   colour multiplier r, g, b and metallic multiplier (4 x f16), alpha multiplier (f32), unused.
// The textured normal needs no room: it is the G-buffer's normal.
fn gmat_encode(color: vec3f, metallic: f32, alpha_scale: f32) -> vec4u {
    return vec4u(pack2x16float(color.rg), pack2x16float(vec2f(color.b, metallic)), bitcast<u32>(alpha_scale), 0u);
}

// The material `m` with a material texel applied (glTF: texture times factor).
fn gmat_apply(m: Material, g: vec4u) -> Material {
    var r = m;
    let rg = unpack2x16float(g.x);
    let bm = unpack2x16float(g.y);
    r.base_color = m.base_color * vec3f(rg, bm.x);
    r.metallic = m.metallic * bm.y;
    // ALPHA_RANGE (glints_methods::material): alpha stays in [0.001, 1].
    r.alpha = clamp(m.alpha * bitcast<f32>(g.z), vec2f(0.001), vec2f(1.0));
    return r;
}

// Octahedral unit-vector encoding (Meyer et al. 2010; Cigolle et al., JCGT 3(2) 2014).
fn oct_encode(n: vec3f) -> vec2f {
    let p = n.xy / (abs(n.x) + abs(n.y) + abs(n.z));
    if n.z >= 0.0 { return p; }
    return (vec2f(1.0) - abs(p.yx)) * select(vec2f(-1.0), vec2f(1.0), p >= vec2f(0.0));
}

fn oct_decode(e: vec2f) -> vec3f {
    var n = vec3f(e, 1.0 - abs(e.x) - abs(e.y));
    let t = max(-n.z, 0.0);
    n.x += select(t, -t, n.x >= 0.0);
    n.y += select(t, -t, n.y >= 0.0);
    return normalize(n);
}

// f16 holds |x| <= 65504: clamp so huge derivatives stay finite.
fn pack_h2(a: f32, b: f32) -> u32 {
    return pack2x16float(clamp(vec2f(a, b), vec2f(-65504.0), vec2f(65504.0)));
}

fn gbuffer_encode(s: GlintSurface, material: u32, tangent_sign: f32) -> GPixel {
    var g: GPixel;
    g.w0 = bitcast<vec4u>(vec4f(s.uv, s.duv_dx));
    g.w1 = bitcast<vec4u>(vec4f(s.duv_dy, s.pos_obj.xy));
    g.w2 = vec4u(bitcast<u32>(s.pos_obj.z), bitcast<u32>(s.view_dist), pack_h2(s.dpos_dx.x, s.dpos_dx.y), pack_h2(s.dpos_dx.z, s.dpos_dy.x));
    let sign_bit = select(0u, 0x80000000u, tangent_sign < 0.0);
    g.w3 = vec4u(pack_h2(s.dpos_dy.y, s.dpos_dy.z), pack2x16snorm(oct_encode(s.n)), pack2x16snorm(oct_encode(s.t)), (material & 0x7fffffffu) | sign_bit);
    return g;
}

fn gbuffer_material(g: GPixel) -> u32 {
    return g.w3.w & 0x7fffffffu;
}

fn gbuffer_view_dist(g: GPixel) -> f32 {
    return bitcast<f32>(g.w2.y);
}

// Rebuilds the GlintSurface from a texel; `world` = pixel_ray_point(px, gbuffer_view_dist(g)).
fn gbuffer_decode(g: GPixel, world: vec3f, seed: u32) -> GlintSurface {
    let a = bitcast<vec4f>(g.w0);
    let b = bitcast<vec4f>(g.w1);
    let pos_z = bitcast<f32>(g.w2.x);
    let dx_xy = unpack2x16float(g.w2.z);
    let dxz_dyx = unpack2x16float(g.w2.w);
    let dy_yz = unpack2x16float(g.w3.x);
    let n = oct_decode(unpack2x16snorm(g.w3.y));
    let t = oct_decode(unpack2x16snorm(g.w3.z));
    let sign = select(1.0, -1.0, (g.w3.w & 0x80000000u) != 0u);
    return make_surface(a.xy, a.zw, b.xy, vec3f(b.zw, pos_z), vec3f(dx_xy, dxz_dyx.x), vec3f(dxz_dyx.y, dy_yz),
                        world, n, vec4f(t, sign), seed);
}

// The point at distance `dist` from the eye along the ray through the centre of pixel `px`.
fn pixel_ray_point(px: vec2u, dist: f32) -> vec3f {
    let ndc = vec2f((f32(px.x) + 0.5) / frame.viewport.x * 2.0 - 1.0, 1.0 - (f32(px.y) + 0.5) / frame.viewport.y * 2.0);
    let far = frame.inv_view_proj * vec4f(ndc, 1.0, 1.0);
    let dir = normalize(far.xyz / far.w - frame.eye);
    return frame.eye + dir * dist;
}

// The deferred path's tile grid (classify.wgsl, deferred.wgsl). Layout: `gpu_types::TileInfoGpu`.
struct TileInfo {
    // Tiles per method list (= tiles on screen), tiles per row, image width, height.
    n_tiles: u32,
    tiles_x: u32,
    width: u32,
    height: u32,
    // Slot of the lighting pipeline (method and glints on/off: which list, which pixels); unused by classify.
    method: u32,
    _p0: u32,
    _p1: u32,
    _p2: u32,
}
