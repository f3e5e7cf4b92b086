// Deferred path, lighting in compute: this module is composed per method; it runs over the
// tiles classification listed for the method's slot (indirect dispatch, one workgroup per
// tile) and shades the pixels whose material uses the slot. A tile holding two slots is in
// both lists; each pipeline writes only its own pixels. Per pixel it rebuilds, from the
// visibility buffer's triangle id, what the forward path's rasterizer interpolates (the
// GlintSurface of the method contract and the textured material).

@group(1) @binding(0) var<storage, read> materials: array<Material>;
@group(1) @binding(1) var<storage, read> method_params: array<MethodParams>;
@group(2) @binding(0) var vis: texture_2d<u32>;
@group(2) @binding(1) var<storage, read> tiles: array<u32>;
@group(2) @binding(2) var hdr_out: texture_storage_2d<rgba16float, write>;
@group(2) @binding(3) var<storage, read> material_method: array<u32>;
// Storage, not uniform, as Frame and TexInfo here (renderer bindings.rs `lighting_frame`).
@group(2) @binding(4) var<storage, read> info: TileInfo;
@group(2) @binding(5) var<storage, read> objects: array<Object>;
// The scene's vertices (VERTEX_WORDS words each: position, normal, uv, tangent as f32, the
// layout of mesh.rs `Vertex`), then its indices (renderer.rs `upload`).
@group(2) @binding(6) var<storage, read> geometry: array<u32>;
// Group 3: the textures of the dispatch's material (material_tex.wgsl, tex_grad.wgsl).

const VERTEX_WORDS: u32 = 12u;

fn geom_f2(w: u32) -> vec2f {
    return bitcast<vec2f>(vec2u(geometry[w], geometry[w + 1u]));
}

fn geom_f3(w: u32) -> vec3f {
    return bitcast<vec3f>(vec3u(geometry[w], geometry[w + 1u], geometry[w + 2u]));
}

fn geom_f4(w: u32) -> vec4f {
    return bitcast<vec4f>(vec4u(geometry[w], geometry[w + 1u], geometry[w + 2u], geometry[w + 3u]));
}

// Perspective-correct barycentrics of the point of the triangle seen at NDC `q`. The clip
// (x, y, w) of the vertices are the columns of M; the triangle's point M b is seen at q iff it
// is parallel to (q, 1), so b is proportional to M^-1 (q, 1) = adj(M) (q, 1) / det(M), whose rows
// are c0 = v1 x v2, c1 = v2 x v0, c2 = v0 x v1 (2D homogeneous rasterization: Olano & Greer,
// "Triangle Scan Conversion using 2D Homogeneous Coordinates", HWWS 1997). Normalizing to
// sum 1 fixes the scale; no division by w, so vertices behind the eye are handled too.
fn bary_at(c0: vec3f, c1: vec3f, c2: vec3f, q: vec2f) -> vec3f {
    let h = vec3f(q, 1.0);
    let e = vec3f(dot(c0, h), dot(c1, h), dot(c2, h));
    let sum = e.x + e.y + e.z;
    // A covered pixel never sees the triangle edge-on (sum 0); the guard keeps NaN out anyway.
    return select(vec3f(1.0 / 3.0), e / sum, abs(sum) > 0.0);
}

// What the forward path's rasterizer interpolates (raster.wgsl VsOut), rebuilt for one pixel,
// with the screen derivatives of uv and of the object-space position.
struct Rebuilt {
    uv: vec2f,
    duv_dx: vec2f,
    duv_dy: vec2f,
    obj: vec3f,
    dobj_dx: vec3f,
    dobj_dy: vec3f,
    world: vec3f,
    normal: vec3f,
    // Screen derivatives of `normal` (the interpolated vertex normal, not normalized).
    dnormal_dx: vec3f,
    dnormal_dy: vec3f,
    tangent: vec4f,
}

// The derivatives are those of the triangle's own interpolants between the pixel and its
// neighbour in its 2x2 quad, evaluated on the triangle's plane (analytically, from the clip-space
// vertices, whatever triangle covers the neighbour): even x: f(x + 1) - f(x), odd x:
// f(x) - f(x - 1), the same in y. That is what the hardware's fine dpdx/dpdy give the forward
// fragment shader (helper invocations extrapolate the same triangle), so the two paths see the
// same footprints; being per triangle, they do not break at triangle edges or UV seams, where
// differences of neighbouring pixels' attributes would.
fn rebuild(o: Object, tri: u32, px: vec2u) -> Rebuilt {
    var p: array<vec3f, 3>;
    var n: array<vec3f, 3>;
    var uv: array<vec2f, 3>;
    var t: array<vec4f, 3>;
    var h: array<vec3f, 3>;
    for (var k = 0u; k < 3u; k++) {
        let w = (geometry[o.index_word + 3u * tri + k] + o.base_vertex) * VERTEX_WORDS;
        p[k] = geom_f3(w);
        n[k] = geom_f3(w + 3u);
        uv[k] = geom_f2(w + 6u);
        t[k] = geom_f4(w + 8u);
        // As raster.wgsl vs_main.
        let clip = frame.view_proj * (o.model * vec4f(p[k], 1.0));
        h[k] = vec3f(clip.x, clip.y, clip.w);
    }
    let c0 = cross(h[1], h[2]);
    let c1 = cross(h[2], h[0]);
    let c2 = cross(h[0], h[1]);
    // Pixel centre in NDC, and one pixel step in x and y.
    let q = vec2f((f32(px.x) + 0.5) / frame.viewport.x * 2.0 - 1.0, 1.0 - (f32(px.y) + 0.5) / frame.viewport.y * 2.0);
    let step = vec2f(2.0 / frame.viewport.x, -2.0 / frame.viewport.y);
    let odd = (px & vec2u(1u)) == vec2u(1u);
    let b = bary_at(c0, c1, c2, q);
    let bx = bary_at(c0, c1, c2, q + vec2f(select(step.x, -step.x, odd.x), 0.0));
    let by = bary_at(c0, c1, c2, q + vec2f(0.0, select(step.y, -step.y, odd.y)));
    let dbx = select(bx - b, b - bx, odd.x);
    let dby = select(by - b, b - by, odd.y);
    let muv = mat3x2f(uv[0], uv[1], uv[2]);
    let mp = mat3x3f(p[0], p[1], p[2]);
    var r: Rebuilt;
    r.uv = muv * b;
    r.duv_dx = muv * dbx;
    r.duv_dy = muv * dby;
    r.obj = mp * b;
    r.dobj_dx = mp * dbx;
    r.dobj_dy = mp * dby;
    r.world = (o.model * vec4f(r.obj, 1.0)).xyz;
    // Normals and tangents are linear in the vertices: transform the interpolated one.
    let mn = mat3x3f(n[0], n[1], n[2]);
    r.normal = (o.normal_mat * vec4f(mn * b, 0.0)).xyz;
    r.dnormal_dx = (o.normal_mat * vec4f(mn * dbx, 0.0)).xyz;
    r.dnormal_dy = (o.normal_mat * vec4f(mn * dby, 0.0)).xyz;
    let tw = vec3f(t[0].w, t[1].w, t[2].w);
    r.tangent = vec4f((o.model * vec4f(mat3x3f(t[0].xyz, t[1].xyz, t[2].xyz) * b, 0.0)).xyz, dot(tw, b));
    return r;
}

@compute @workgroup_size(16, 16)
fn light_main(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_id) lid: vec3u) {
    let tile = tiles[info.method * info.n_tiles + wg.x];
    let px = vec2u(tile % info.tiles_x, tile / info.tiles_x) * 16u + lid.xy;
    if px.x >= info.width || px.y >= info.height { return; }
    let id = textureLoad(vis, px, 0).x;
    if id == 0u { return; }
    let o = objects[vis_draw(id)];
    let mat = o.material;
    // Untextured dispatch: the slot's materials without textures (a textured one's word has
    // MATERIAL_TEXTURED set, so it differs from the slot); textured: its one material.
    if info.material == NO_MATERIAL {
        if material_method[mat] != info.method { return; }
    } else if mat != info.material {
        return;
    }
    let a = rebuild(o, vis_triangle(id), px);
    var m = materials[mat];
    // As forward.wgsl: textures sampled (here with the analytic derivatives) and rounded.
    let ts = tex_sample(a.uv, a.duv_dx, a.duv_dy, a.normal, a.tangent);
    if tex_info.flags != 0u {
        m = gmat_apply(m, gmat_encode(ts.color, ts.metallic, ts.alpha_scale));
    }
    let s = make_surface(a.uv, a.duv_dx, a.duv_dy, a.obj, a.dobj_dx, a.dobj_dy, a.world, ts.normal, a.tangent, m.seed, a.normal, a.dnormal_dx, a.dnormal_dy, ts.slope_cov);
    textureStore(hdr_out, px, vec4f(shade(s, method_params[mat], m, a.world, px), 1.0));
}
