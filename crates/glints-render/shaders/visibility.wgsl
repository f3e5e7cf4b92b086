// Deferred path, the one raster pass: depth test (Depth32Float, LESS) and, per pixel, the id of
// the visible triangle (visibility_layout.wgsl) in an R32Uint target. No attribute leaves the
// vertex stage but the position; everything else is rebuilt by lighting.wgsl from the id.
// The module starts with `enable primitive_index;` (renderer.rs `visibility_source`).

// The position as in raster.wgsl `vs_main` (same expression, so forward and deferred cover the
// same pixels with the same depths).
@vertex
fn vs_vis(@location(0) position: vec3f) -> @builtin(position) @invariant vec4f {
    let world = object.model * vec4f(position, 1.0);
    return frame.view_proj * world;
}

@fragment
fn fs_vis(@builtin(primitive_index) tri: u32) -> @location(0) u32 {
    return vis_encode(object.draw, tri);
}
