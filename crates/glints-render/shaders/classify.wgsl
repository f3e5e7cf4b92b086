// Deferred path, tile classification: one 16x16 workgroup per screen tile builds the set of
// lighting pipelines its pixels use (`material_method`: a pipeline slot per material, the
// method's registry index for glints on, plus 16 for glints off; renderer.rs `pipeline_slot`)
// and appends the tile to each of those pipelines' lists; the lists' counters are the x of each
// pipeline's indirect dispatch. Uncovered pixels are written as
// transparent black here (the lighting pipelines touch only their own method's pixels).


// Group 0 is the frame (lights.wgsl); group 1:
@group(1) @binding(0) var<storage, read> gbuffer: array<GPixel>;
@group(1) @binding(1) var depth_tex: texture_depth_2d;
@group(1) @binding(2) var<storage, read_write> tiles: array<u32>;
@group(1) @binding(3) var<storage, read_write> dispatch_args: array<atomic<u32>>;
@group(1) @binding(4) var hdr_out: texture_storage_2d<rgba16float, write>;
@group(1) @binding(5) var<storage, read> material_method: array<u32>;
@group(1) @binding(6) var<uniform> info: TileInfo;

var<workgroup> tile_mask: atomic<u32>;

@compute @workgroup_size(16, 16)
fn classify(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_id) lid: vec3u, @builtin(local_invocation_index) li: u32) {
    if li == 0u { atomicStore(&tile_mask, 0u); }
    workgroupBarrier();
    let px = wg.xy * 16u + lid.xy;
    if px.x < info.width && px.y < info.height {
        if textureLoad(depth_tex, px, 0) < 1.0 {
            let mat = gbuffer_material(gbuffer[px.y * info.width + px.x]);
            atomicOr(&tile_mask, 1u << material_method[mat]);
        } else {
            textureStore(hdr_out, px, vec4f(0.0));
        }
    }
    workgroupBarrier();
    if li == 0u {
        var m = atomicLoad(&tile_mask);
        let tile = wg.y * info.tiles_x + wg.x;
        while m != 0u {
            let method = firstTrailingBit(m);
            let slot = atomicAdd(&dispatch_args[3u * method], 1u);
            tiles[method * info.n_tiles + slot] = tile;
            m &= m - 1u;
        }
    }
}
