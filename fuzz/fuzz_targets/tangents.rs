//! Feeds arbitrary meshes to the tangent generator (MikkTSpace behind the loader's filter, with
//! the accumulated fallback): the bytes are read as f32 positions and UVs and u8 indices; inputs
//! the loader would refuse (non-finite, beyond the bounds) are skipped, as the loader skips them.
#![no_main]

use glam::{Vec2, Vec3};
use glints_render::gltf_load;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if data.len() < 2 {
        return;
    }
    let nv = 1 + data[0] as usize % 32;
    let nt = 1 + data[1] as usize % 32;
    let floats: Vec<f32> = data[2..].chunks_exact(4).take(nv * 5).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    if floats.len() < nv * 5 || floats.iter().any(|x| !(x.abs() <= gltf_load::MAX_COORD)) {
        return;
    }
    let rest = &data[2 + nv * 20..];
    let idx: Vec<u32> = rest.iter().take(nt * 3).map(|&b| b as u32 % nv as u32).collect();
    if idx.len() < 3 {
        return;
    }
    let idx = &idx[..idx.len() / 3 * 3];
    let p: Vec<Vec3> = (0..nv).map(|i| Vec3::from_slice(&floats[i * 5..i * 5 + 3])).collect();
    let uv: Vec<Vec2> = (0..nv).map(|i| Vec2::from_slice(&floats[i * 5 + 3..i * 5 + 5])).collect();
    let n: Vec<Vec3> = p.iter().map(|v| v.normalize_or(Vec3::Y)).collect();
    let (t, source) = gltf_load::tangents_with_source(&p, &n, &uv, idx);
    assert!(t.iter().all(|v| v.iter().all(|x| x.is_finite())), "non-finite tangent");
    assert_ne!(source, gltf_load::TangentSource::Accumulated, "MikkTSpace failed on filtered input");
});
