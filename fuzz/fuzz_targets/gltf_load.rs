//! Feeds arbitrary bytes to the glTF/GLB loader as a file in an empty folder (so relative URIs
//! resolve, and fail, there). Fails on a panic (libFuzzer reports it), a hang (`-timeout=`),
//! a file opened outside the folder, or a loaded mesh with a non-finite or out-of-bound value.
#![no_main]

use glints_render::gltf_load;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let dir = std::env::temp_dir().join("glints-fuzz-gltf");
    std::fs::create_dir_all(&dir).expect("a temp folder");
    let inside = dir.canonicalize().expect("a temp folder");
    let mut opened = Vec::new();
    let r = gltf_load::load_slice(data, &dir, "fuzz input", &mut opened);
    assert!(opened.iter().all(|p| p.starts_with(&inside)), "opened outside the folder: {opened:?}");
    if let Ok(s) = r {
        for m in &s.meshes {
            for v in &m.vertices {
                assert!(v.position.iter().all(|x| x.abs() <= gltf_load::MAX_COORD), "{v:?}");
                assert!(v.normal.iter().chain(&v.tangent).chain(&v.uv).all(|x| x.is_finite()), "{v:?}");
            }
            assert!(m.indices.iter().all(|&i| (i as usize) < m.vertices.len()));
        }
        assert!(s.objects.iter().all(|o| o.transform.is_finite()));
    }
});
