// The object uniform (group 2) of both raster passes and the forward vertex stage (the visibility pass has its own, visibility.wgsl).

@group(2) @binding(0) var<uniform> object: Object;

struct VsIn {
    @location(0) position: vec3f,
    @location(1) normal: vec3f,
    @location(2) uv: vec2f,
    @location(3) tangent: vec4f,
}

struct VsOut {
    // Invariant: the same position as the visibility pass (visibility.wgsl).
    @builtin(position) @invariant clip: vec4f,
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

