// Light-list statistics of the last frame (`Renderer::light_stats`; not part of a timed frame):
// one 16x16 workgroup per culling tile. For every covered pixel (depth < 1) it rebuilds the
// visible point from the depth buffer and counts the lights with non-zero irradiance there
// (light_sample of lights.wgsl: range window and spot cone, before the surface's cosine —
// culling by position can do no better; area lights: area_window, the range window of the
// distance to the emitter and its one-sidedness). Per tile it writes 5 words: covered pixels, the sum of
// those counts, the lights reaching at least one of its pixels (the tightest list a tile can
// have), the length of its list (tile_lights; every light without culling) and the length the
// frustum-only test gives (light_in_tile_frustum_only: the culling before depth bounds and cones).

@group(1) @binding(0) var depth_tex: texture_depth_2d;
@group(1) @binding(1) var<storage, read_write> stats_out: array<u32>;

var<workgroup> reach_bits: array<atomic<u32>, 8>;
var<workgroup> covered_n: atomic<u32>;
var<workgroup> reach_sum: atomic<u32>;

const STATS_WORDS: u32 = 5u;

@compute @workgroup_size(16, 16)
fn light_stats(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_id) lid: vec3u, @builtin(local_invocation_index) li: u32) {
    let tiles_x = (u32(frame.viewport.x) + CULL_TILE - 1u) / CULL_TILE;
    let tile = wg.y * tiles_x + wg.x;
    if li == 0u {
        atomicStore(&covered_n, 0u);
        atomicStore(&reach_sum, 0u);
    }
    let px = wg.xy * CULL_TILE + lid.xy;
    var covered = false;
    var p = vec3f(0.0);
    if f32(px.x) < frame.viewport.x && f32(px.y) < frame.viewport.y {
        let d = textureLoad(depth_tex, px, 0);
        if d < 1.0 {
            covered = true;
            let ndc = vec2f((f32(px.x) + 0.5) / frame.viewport.x * 2.0 - 1.0, 1.0 - (f32(px.y) + 0.5) / frame.viewport.y * 2.0);
            let h = frame.inv_view_proj * vec4f(ndc, d, 1.0);
            p = h.xyz / h.w;
        }
    }
    var reach = 0u;
    var union_n = 0u;
    for (var first = 0u; first < frame.light_count; first += 256u) {
        if li < 8u { atomicStore(&reach_bits[li], 0u); }
        workgroupBarrier();
        if covered {
            let end = min(first + 256u, frame.light_count);
            for (var i = first; i < end; i++) {
                let l = lights[i];
                var reaches = false;
                if is_area_light(l) {
                    reaches = area_window(l, p) > 0.0 && any(l.radiance != vec3f(0.0));
                } else {
                    reaches = any(light_sample(l, p).irradiance != vec3f(0.0));
                }
                if reaches {
                    reach++;
                    atomicOr(&reach_bits[(i - first) / 32u], 1u << ((i - first) % 32u));
                }
            }
        }
        workgroupBarrier();
        for (var w = 0u; w < 8u; w++) {
            union_n += countOneBits(atomicLoad(&reach_bits[w]));
        }
        workgroupBarrier();
    }
    if covered {
        atomicAdd(&covered_n, 1u);
        atomicAdd(&reach_sum, reach);
    }
    workgroupBarrier();
    if li == 0u {
        let f = tile_frustum(wg.xy);
        var frustum = 0u;
        for (var i = 0u; i < frame.light_count; i++) {
            if light_in_tile_frustum_only(f, lights[i]) { frustum++; }
        }
        var list = frame.light_count;
        if frame.cull_tiles_x != 0u { list = tile_lights[tile * (frame.light_count + 1u)]; }
        let o = tile * STATS_WORDS;
        stats_out[o] = atomicLoad(&covered_n);
        stats_out[o + 1u] = atomicLoad(&reach_sum);
        stats_out[o + 2u] = union_n;
        stats_out[o + 3u] = list;
        stats_out[o + 4u] = frustum;
    }
}
