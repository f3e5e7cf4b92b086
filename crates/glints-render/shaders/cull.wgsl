// Tiled light culling (both paths): one thread per 16x16-pixel screen tile lists the lights
// whose sphere of influence (centre, range) can touch the tile's view frustum. The test is
// conservative — a listed light may still contribute nothing — and exact where it matters:
// a light is dropped only if its range sphere lies wholly outside a side plane of the tile or
// behind the eye, and beyond its range a light contributes exactly 0 (range_window), so the
// culled image equals the brute-force one. Directional lights are in every list. No depth
// bounds are used, so the forward path needs no depth prepass for it.

@group(1) @binding(0) var<storage, read_write> tile_lights_out: array<u32>;

// World-space unit direction from the eye through a point of the screen (pixel coordinates).
fn screen_ray(p: vec2f) -> vec3f {
    let ndc = vec2f(p.x / frame.viewport.x * 2.0 - 1.0, 1.0 - p.y / frame.viewport.y * 2.0);
    let far = frame.inv_view_proj * vec4f(ndc, 1.0, 1.0);
    return normalize(far.xyz / far.w - frame.eye);
}

@compute @workgroup_size(64)
fn cull(@builtin(global_invocation_id) id: vec3u) {
    let tiles_x = frame.cull_tiles_x;
    let tiles_y = (u32(frame.viewport.y) + CULL_TILE - 1u) / CULL_TILE;
    let tile = id.x;
    if tile >= tiles_x * tiles_y { return; }
    let t = vec2u(tile % tiles_x, tile / tiles_x);
    let lo = vec2f(t * CULL_TILE);
    let hi = min(vec2f((t + 1u) * CULL_TILE), frame.viewport);
    let corners = array<vec3f, 4>(screen_ray(lo), screen_ray(vec2f(hi.x, lo.y)), screen_ray(hi), screen_ray(vec2f(lo.x, hi.y)));
    let centre = screen_ray(0.5 * (lo + hi));
    let forward = screen_ray(0.5 * frame.viewport);
    // Side planes through the eye, normals pointing into the tile's frustum.
    var planes: array<vec3f, 4>;
    for (var k = 0u; k < 4u; k++) {
        var n = normalize(cross(corners[k], corners[(k + 1u) % 4u]));
        if dot(n, centre) < 0.0 { n = -n; }
        planes[k] = n;
    }
    let base = tile * (frame.light_count + 1u);
    var count = 0u;
    for (var i = 0u; i < frame.light_count; i++) {
        let l = lights[i];
        var keep = true;
        if l.kind != LIGHT_DIRECTIONAL {
            let c = l.position - frame.eye;
            keep = dot(c, forward) >= -l.range;
            for (var k = 0u; k < 4u; k++) {
                keep = keep && dot(planes[k], c) >= -l.range;
            }
        }
        if keep {
            tile_lights_out[base + 1u + count] = i;
            count++;
        }
    }
    tile_lights_out[base] = count;
}
