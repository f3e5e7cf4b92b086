// The visibility buffer (Burns & Hunt, "The Visibility Buffer: A Cache-Friendly Approach to
// Deferred Shading", JCGT 2(2), 2013): one R32Uint per pixel naming the visible triangle.
//   id = ((draw + 1) << VIS_TRIANGLE_BITS) | triangle
// draw = the object's index in the scene's draw order (Object.draw), triangle = the primitive
// index within that draw (@builtin(primitive_index)); id 0 = no object (the clear value).
// Limits (renderer.rs `VIS_MAX_DRAWS`, `VIS_MAX_TRIANGLES`, refused at upload with a message):
// 12 bits of draws -> at most 4095 objects; 20 bits of triangles -> at most 1,048,576
// triangles per mesh.

const VIS_TRIANGLE_BITS: u32 = 20u;
const VIS_TRIANGLE_MASK: u32 = 0xfffffu;

fn vis_encode(draw: u32, triangle: u32) -> u32 {
    return ((draw + 1u) << VIS_TRIANGLE_BITS) | (triangle & VIS_TRIANGLE_MASK);
}

// Draw index of a covered pixel's id (id != 0).
fn vis_draw(id: u32) -> u32 {
    return (id >> VIS_TRIANGLE_BITS) - 1u;
}

fn vis_triangle(id: u32) -> u32 {
    return id & VIS_TRIANGLE_MASK;
}

// `material_method` words (renderer.rs `material_words`): bits 0..30 = the material's
// lighting pipeline slot, bit 31 = the material has textures (lit by a dispatch of its own,
// which binds them).
const MATERIAL_TEXTURED: u32 = 0x80000000u;

// The deferred path's tile grid (classify.wgsl, lighting.wgsl). Layout: `gpu_types::TileInfoGpu`.
struct TileInfo {
    // Tiles per list (= tiles on screen), tiles per row, image width, height.
    n_tiles: u32,
    tiles_x: u32,
    width: u32,
    height: u32,
    // Slot of the lighting pipeline (method and glints on/off: which list, which pixels);
    // unused by classify.
    method: u32,
    // NO_MATERIAL: this dispatch lights the slot's untextured materials; else the one
    // textured material it lights (its textures are group 3).
    material: u32,
    _p0: u32,
    _p1: u32,
}

const NO_MATERIAL: u32 = 0xffffffffu;
