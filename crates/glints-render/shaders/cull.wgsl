// Tiled light culling (both paths): one 16x16 workgroup per screen tile lists the lights that
// may reach it (the tests of cull_tile.wgsl: range sphere against the tile's side planes, spot
// cone against the tile's bounding sphere). The deferred path has the depth buffer before this
// pass, so its entry point first reduces the tile's pixels to their depth bounds (a tree
// reduction in workgroup memory over the depths' bits: non-negative floats order as their bits;
// 256 workgroup atomics on one address serialised and cost 0.36 ms a 4K frame on an H200,
// session 8) and also drops lights
// whose sphere misses the tile's depth range (2.5D culling: Harada et al. 2012, "Forward+");
// a tile without geometry gets an empty list (no pixel of it is shaded). The forward path has
// no depth before its raster pass and tests against the whole frustum in front of the eye.
// Every test is exact (cull_tile.wgsl), so the culled image equals the brute-force one.
//
// The 256 threads test 256 lights at a time; the list keeps light index order (so the shading
// sums lights in the same order as without culling): each kept light finds its slot from the
// bits of the lights kept before it in a workgroup bit set.

@group(1) @binding(0) var<storage, read_write> tile_lights_out: array<u32>;
@group(1) @binding(1) var depth_tex: texture_depth_2d;

var<workgroup> depth_lo: array<u32, 256>;
var<workgroup> depth_hi: array<u32, 256>;
var<workgroup> keep_bits: array<atomic<u32>, 8>;

// Writes the tile's list: lights that pass light_in_tile for view depths [z0, z1]; none when
// `empty`. Called by every thread of the workgroup (uniform control flow: it has barriers).
fn build_list(t: vec2u, li: u32, z0: f32, z1: f32, empty: bool) {
    let f = tile_frustum(t);
    let base = (t.y * frame.cull_tiles_x + t.x) * (frame.light_count + 1u);
    var total = 0u;
    for (var first = 0u; first < frame.light_count; first += 256u) {
        let i = first + li;
        var keep = false;
        if i < frame.light_count && !empty {
            keep = light_in_tile(f, lights[i], z0, z1);
        }
        if li < 8u { atomicStore(&keep_bits[li], 0u); }
        workgroupBarrier();
        if keep { atomicOr(&keep_bits[li / 32u], 1u << (li % 32u)); }
        workgroupBarrier();
        var before = 0u;
        var kept = 0u;
        for (var w = 0u; w < 8u; w++) {
            let bits = atomicLoad(&keep_bits[w]);
            if w < li / 32u {
                before += countOneBits(bits);
            } else if w == li / 32u {
                before += countOneBits(bits & ((1u << (li % 32u)) - 1u));
            }
            kept += countOneBits(bits);
        }
        if keep { tile_lights_out[base + 1u + total + before] = i; }
        total += kept;
        workgroupBarrier();
    }
    if li == 0u { tile_lights_out[base] = total; }
}

@compute @workgroup_size(16, 16)
fn cull_forward(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_index) li: u32) {
    build_list(wg.xy, li, 0.0, 3.0e38, false);
}

@compute @workgroup_size(16, 16)
fn cull_deferred(@builtin(workgroup_id) wg: vec3u, @builtin(local_invocation_id) lid: vec3u, @builtin(local_invocation_index) li: u32) {
    // Each thread's pixel: its depth's bits, or the empty interval (lo > hi) without geometry.
    var lo = 0xffffffffu;
    var hi = 0u;
    let px = wg.xy * CULL_TILE + lid.xy;
    if f32(px.x) < frame.viewport.x && f32(px.y) < frame.viewport.y {
        let d = textureLoad(depth_tex, px, 0);
        // Cleared depth (1) = no geometry: the lighting pass skips those pixels too.
        if d < 1.0 {
            lo = bitcast<u32>(max(d, 0.0)) & 0x7fffffffu;
            hi = lo;
        }
    }
    depth_lo[li] = lo;
    depth_hi[li] = hi;
    workgroupBarrier();
    // Halve the live range each step: 8 steps for 256 threads, no two threads on one address.
    for (var n = 128u; n > 0u; n >>= 1u) {
        if li < n {
            depth_lo[li] = min(depth_lo[li], depth_lo[li + n]);
            depth_hi[li] = max(depth_hi[li], depth_hi[li + n]);
        }
        workgroupBarrier();
    }
    let lo_bits = depth_lo[0];
    let hi_bits = depth_hi[0];
    let empty = lo_bits > hi_bits;
    var z0 = 0.0;
    var z1 = 3.0e38;
    if !empty {
        let f = tile_frustum(wg.xy);
        let d0 = max(bitcast<f32>(lo_bits) - CULL_DEPTH_EPS, 0.0);
        let d1 = bitcast<f32>(hi_bits) + CULL_DEPTH_EPS;
        let m = CULL_REL * length(frame.eye);
        z0 = max(view_depth(f, d0) * (1.0 - CULL_REL) - m, 0.0);
        // At the far plane and beyond, no upper bound.
        if d1 < 1.0 { z1 = view_depth(f, d1) * (1.0 + CULL_REL) + m; }
    }
    build_list(wg.xy, li, z0, z1, empty);
}
