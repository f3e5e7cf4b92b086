// Forward path: one raster pass; the fragment shader runs the method per pixel.

// Vertex stage: raster.wgsl. Group 0: frame and lights; 2: object.
@group(1) @binding(0) var<uniform> material: Material;
@group(1) @binding(1) var<uniform> params: MethodParams;

@fragment
fn fs_main(i: VsOut) -> @location(0) vec4f {
    let s = make_surface(i.uv, dpdx(i.uv), dpdy(i.uv), i.obj, dpdx(i.obj), dpdy(i.obj),
                         i.world, i.normal, i.tangent, material.seed);
    // Alpha 1 marks covered pixels (the object mask of the tests).
    return vec4f(shade(s, params, material, i.world, vec2u(i.clip.xy)), 1.0);
}
