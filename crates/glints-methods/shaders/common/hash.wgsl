// Integer hashes for procedural methods.
// M. Jarzynski, M. Olano, "Hash Functions for GPU Rendering", JCGT 9(3) 2020: PCG (best
// quality/speed balance among 1D hashes in their study) and pcg3d.

fn pcg(v: u32) -> u32 {
    let state = v * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

fn pcg3d(v_in: vec3u) -> vec3u {
    var v = v_in * 1664525u + 1013904223u;
    v.x += v.y * v.z;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    v ^= v >> vec3u(16u);
    v.x += v.y * v.z;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    return v;
}

// Uniform float in [0, 1) from the top 24 bits (exactly representable in f32).
fn u32_to_unit(x: u32) -> f32 {
    return f32(x >> 8u) * (1.0 / 16777216.0);
}

fn hash_unit(v: u32) -> f32 {
    return u32_to_unit(pcg(v));
}
