// Forward path: one raster pass; the fragment shader runs the method per pixel.

// Vertex stage: raster.wgsl. Group 0: frame and lights; 2: object; 3: material textures.
@group(1) @binding(0) var<uniform> material: Material;
@group(1) @binding(1) var<uniform> params: MethodParams;

@fragment
fn fs_main(i: VsOut) -> @location(0) vec4f {
    // Material textures (group 3, material_tex.wgsl; tex_implicit.wgsl ignores the explicit
    // derivatives), rounded by gmat_encode as in the deferred path so both see the same values.
    let ts = tex_sample(i.uv, vec2f(0.0), vec2f(0.0), i.normal, i.tangent);
    var m = material;
    if tex_info.flags != 0u {
        m = gmat_apply(material, gmat_encode(ts.color, ts.metallic, ts.alpha_scale));
    }
    let s = make_surface(i.uv, dpdx(i.uv), dpdy(i.uv), i.obj, dpdx(i.obj), dpdy(i.obj),
                         i.world, ts.normal, i.tangent, m.seed, i.normal, dpdx(i.normal), dpdy(i.normal), ts.slope_cov);
    // Alpha 1 marks covered pixels (the object mask of the tests).
    return vec4f(shade(s, params, m, i.world, vec2u(i.clip.xy)), 1.0);
}
