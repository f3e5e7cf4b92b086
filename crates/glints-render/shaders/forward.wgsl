// Forward path: one raster pass; the fragment shader runs the method per pixel.

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<storage, read> lights: array<Light>;
@group(1) @binding(0) var<uniform> material: Material;
@group(1) @binding(1) var<uniform> params: MethodParams;
@group(2) @binding(0) var<uniform> object: Object;

struct VsIn {
    @location(0) position: vec3f,
    @location(1) normal: vec3f,
    @location(2) uv: vec2f,
    @location(3) tangent: vec4f,
}

struct VsOut {
    @builtin(position) clip: vec4f,
    @location(0) world: vec3f,
    @location(1) obj: vec3f,
    @location(2) normal: vec3f,
    @location(3) tangent: vec4f,
    @location(4) uv: vec2f,
}

@vertex
fn vs_main(v: VsIn) -> VsOut {
    let world = object.model * vec4f(v.position, 1.0);
    var o: VsOut;
    o.clip = frame.view_proj * world;
    o.world = world.xyz;
    o.obj = v.position;
    o.normal = (object.normal_mat * vec4f(v.normal, 0.0)).xyz;
    o.tangent = vec4f((object.model * vec4f(v.tangent.xyz, 0.0)).xyz, v.tangent.w);
    o.uv = v.uv;
    return o;
}

@fragment
fn fs_main(i: VsOut) -> @location(0) vec4f {
    let s = make_surface(i.uv, dpdx(i.uv), dpdy(i.uv), i.obj, dpdx(i.obj), dpdy(i.obj),
                         i.world, i.normal, i.tangent, material.seed);
    // Alpha 1 marks covered pixels (the object mask of the tests).
    return vec4f(shade(s, params, material, i.world), 1.0);
}
