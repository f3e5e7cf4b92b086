// Deferred path, tile classification: one 16x16 workgroup per screen tile reads the visibility
// buffer, builds the set of lighting pipeline slots its pixels use (draw -> Object.material ->
// `material_method`: the slot of the material's method and glints flag, renderer.rs
// `pipeline_slot`), and appends the tile to each of those slots' lists; the lists' counters are
// the x of each slot's indirect dispatch. The set is SLOT_WORDS words of 32 bits (composed by
// renderer.rs `classify_source` from the registry's slot count, so any number of methods fits).
// Uncovered pixels are written as transparent black here (the lighting pipelines touch only
// their own pixels).

// Group 0 is the frame (lights.wgsl); group 1:
@group(1) @binding(0) var vis: texture_2d<u32>;
// The depth of the visibility pass (not read here: covered pixels are the non-zero ids; bound
// for depth-bounded light culling, which reads it in this stage).
@group(1) @binding(1) var depth_tex: texture_depth_2d;
@group(1) @binding(2) var<storage, read_write> tiles: array<u32>;
@group(1) @binding(3) var<storage, read_write> dispatch_args: array<atomic<u32>>;
@group(1) @binding(4) var hdr_out: texture_storage_2d<rgba16float, write>;
@group(1) @binding(5) var<storage, read> material_method: array<u32>;
@group(1) @binding(6) var<uniform> info: TileInfo;
@group(1) @binding(7) var<storage, read> objects: array<Object>;

var<workgroup> tile_mask: array<atomic<u32>, SLOT_WORDS>;

@compute @workgroup_size(16, 16)
fn classify(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_id) lid: vec3u, @builtin(local_invocation_index) li: u32) {
    if li < SLOT_WORDS { atomicStore(&tile_mask[li], 0u); }
    workgroupBarrier();
    let px = wg.xy * 16u + lid.xy;
    if px.x < info.width && px.y < info.height {
        let id = textureLoad(vis, px, 0).x;
        if id != 0u {
            let slot = material_method[objects[vis_draw(id)].material] & ~MATERIAL_TEXTURED;
            atomicOr(&tile_mask[slot / 32u], 1u << (slot % 32u));
        } else {
            textureStore(hdr_out, px, vec4f(0.0));
        }
    }
    workgroupBarrier();
    // One thread per word of the set appends the tile to the lists of that word's slots.
    if li < SLOT_WORDS {
        var m = atomicLoad(&tile_mask[li]);
        let tile = wg.y * info.tiles_x + wg.x;
        while m != 0u {
            let slot = li * 32u + firstTrailingBit(m);
            let n = atomicAdd(&dispatch_args[3u * slot], 1u);
            tiles[slot * info.n_tiles + n] = tile;
            m &= m - 1u;
        }
    }
}
