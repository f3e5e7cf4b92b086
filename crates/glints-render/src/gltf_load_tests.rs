//! Regression tests of issue 15 (hostile glTF input: the loader must not hang, panic, read
//! without bound or read outside the file's folder) and their helpers, shared with the fuzz
//! test (`gltf_fuzz_tests.rs`). Every load runs in a thread under a time limit, so a hang fails
//! the test instead of stalling it.

use super::*;
use std::sync::atomic::{AtomicU32, Ordering};

/// Per-case time limit: a load of these small files takes milliseconds; 5 s is a hang.
pub(super) const CASE_LIMIT: std::time::Duration = std::time::Duration::from_secs(5);

pub(super) fn asset_text(name: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/test").join(name);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// A fresh, empty folder under the system temp folder.
pub(super) fn temp_dir(tag: &str) -> PathBuf {
    static N: AtomicU32 = AtomicU32::new(0);
    let d = std::env::temp_dir().join(format!("glints-gltf-{tag}-{}-{}", std::process::id(), N.fetch_add(1, Ordering::Relaxed)));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const BUF_PREFIX: &str = "\"uri\": \"data:application/octet-stream;base64,";

/// The glTF text split around its (first) embedded buffer: text before the `"uri"` key, the
/// decoded bytes, text after the URI's closing quote.
pub(super) fn split_buffer(text: &str) -> (String, Vec<u8>, String) {
    let start = text.find(BUF_PREFIX).expect("an embedded buffer");
    let b64 = start + BUF_PREFIX.len();
    let end = b64 + text[b64..].find('"').unwrap();
    let bin = base64::engine::general_purpose::STANDARD.decode(&text[b64..end]).unwrap();
    (text[..start].to_string(), bin, text[end + 1..].to_string())
}

/// The text with its buffer replaced by `bin` (embedded again).
pub(super) fn with_buffer(text: &str, bin: &[u8]) -> String {
    let (a, _, b) = split_buffer(text);
    format!("{a}{BUF_PREFIX}{}\"{b}", base64::engine::general_purpose::STANDARD.encode(bin))
}

/// The text with its buffer's URI replaced by `uri` (JSON-escaped here).
pub(super) fn with_buffer_uri(text: &str, uri: &str) -> String {
    let (a, _, b) = split_buffer(text);
    format!("{a}\"uri\": \"{}\"{b}", uri.replace('\\', "\\\\").replace('"', "\\\""))
}

/// The text with the `i`-th image URI (a data URI in textured.gltf) replaced by `uri`.
pub(super) fn with_image_uri(text: &str, i: usize, uri: &str) -> String {
    let key = "\"uri\": \"data:image/png;base64,";
    let start = text.match_indices(key).nth(i).expect("an embedded image").0 + "\"uri\": \"".len();
    let end = start + text[start..].find('"').unwrap();
    format!("{}{}{}", &text[..start], uri.replace('\\', "\\\\").replace('"', "\\\""), &text[end..])
}

/// A GLB of the text (its buffer moved into the binary chunk).
pub(super) fn glb(text: &str) -> Vec<u8> {
    let (a, bin, b) = split_buffer(text);
    // `"byteLength": 980,\n   "uri": ...` -> `"byteLength": 980`: drop the comma before the key.
    let a = a.trim_end().trim_end_matches(',').to_string();
    let mut json = format!("{a}{b}").into_bytes();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let mut bin = bin;
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

/// Appends `item` (JSON) to the top-level array `key` of the (pretty-printed) text.
pub(super) fn append_to_array(text: &str, key: &str, item: &str) -> String {
    let open = text.find(&format!("\"{key}\": [")).unwrap_or_else(|| panic!("no array {key}")) + key.len() + 4;
    let mut depth = 0;
    for (i, c) in text[open + 1..].char_indices() {
        match c {
            '[' | '{' => depth += 1,
            '}' => depth -= 1,
            ']' if depth == 0 => {
                let at = open + 1 + i;
                let body = text[open + 1..at].trim();
                let sep = if body.is_empty() { "" } else { "," };
                return format!("{}{sep}{item}{}", text[..at].trim_end(), &text[at..]);
            }
            ']' => depth -= 1,
            _ => {}
        }
    }
    panic!("array {key} not closed")
}

pub(super) fn put_f32(bin: &mut [u8], offset: usize, v: f32) {
    bin[offset..offset + 4].copy_from_slice(&v.to_le_bytes());
}

/// Runs `f` in its own thread: Err("hang") past `CASE_LIMIT`, Err("panic: ...") on a panic.
pub(super) fn run_bounded<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> std::result::Result<T, String> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
        let _ = tx.send(r);
    });
    match rx.recv_timeout(CASE_LIMIT) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(p)) => Err(format!("panic: {}", p.downcast_ref::<String>().cloned().or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string())).unwrap_or_default())),
        Err(_) => Err(format!("hang (no answer within {CASE_LIMIT:?})")),
    }
}

/// Loads `path` under the time limit without the panic guard; the test fails on a hang or a
/// panic. Returns the result (errors as text) and the files opened.
pub(super) fn load_bounded(path: &Path) -> (std::result::Result<GltfScene, String>, Vec<PathBuf>) {
    let p = path.to_path_buf();
    let r = run_bounded(move || {
        let mut opened = Vec::new();
        let r = load_traced(&p, &mut opened).map_err(|e| e.to_string());
        (r, opened)
    });
    r.unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Writes `body` as `name` in a fresh folder and loads it (bounded); the error text, which must
/// name the file.
fn refused(tag: &str, name: &str, body: &[u8]) -> String {
    let dir = temp_dir(tag);
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    let e = load_bounded(&p).0.map(|_| ()).expect_err("should be refused");
    assert!(e.contains(name), "the message names the file: {e}");
    e
}

fn cubes() -> String {
    asset_text("two-cubes.gltf")
}

/// two-cubes.gltf with one float of its buffer replaced (byte offset, value).
fn cubes_with_float(offset: usize, v: f32) -> String {
    let t = cubes();
    let (_, mut bin, _) = split_buffer(&t);
    put_f32(&mut bin, offset, v);
    with_buffer(&t, &bin)
}

// --- point 1: every float checked, positions bounded ---

#[test]
fn gltf_nan_position_is_refused_not_hung() {
    // POSITION is accessor 0 at byte 0 (12 bytes per element): element 5, y.
    let e = refused("nan", "nan-position.gltf", cubes_with_float(5 * 12 + 4, f32::NAN).as_bytes());
    assert!(e.contains("mesh 0 primitive 0") && e.contains("POSITION (accessor 0) element 5") && e.contains("not finite") && e.contains("fix"), "{e}");
}

#[test]
fn gltf_inf_position_no_panic() {
    for v in [f32::INFINITY, f32::NEG_INFINITY] {
        let e = refused("inf", "inf-position.gltf", cubes_with_float(3 * 12, v).as_bytes());
        assert!(e.contains("POSITION (accessor 0) element 3") && e.contains("not finite"), "{e}");
    }
}

#[test]
fn gltf_far_position_is_refused() {
    for v in [1e38f32, 2e7] {
        let e = refused("far", "far-position.gltf", cubes_with_float(7 * 12 + 8, v).as_bytes());
        assert!(e.contains("POSITION (accessor 0) element 7") && e.contains("beyond ±1e7"), "{v}: {e}");
    }
    // At the bound it loads.
    let dir = temp_dir("far-ok");
    std::fs::write(dir.join("ok.gltf"), cubes_with_float(7 * 12 + 8, 9.9e6)).unwrap();
    load_bounded(&dir.join("ok.gltf")).0.unwrap();
}

#[test]
fn gltf_nan_normal_and_uv_are_refused() {
    // NORMAL: accessor 1 at byte 288; TEXCOORD_0: accessor 2 at byte 576 (8 bytes per element).
    let e = refused("nan-n", "nan-normal.gltf", cubes_with_float(288 + 2 * 12, f32::NAN).as_bytes());
    assert!(e.contains("NORMAL (accessor 1) element 2") && e.contains("not finite"), "{e}");
    let e = refused("nan-uv", "inf-uv.gltf", cubes_with_float(576 + 9 * 8 + 4, f32::INFINITY).as_bytes());
    assert!(e.contains("TEXCOORD_0 (accessor 2) element 9") && e.contains("not finite"), "{e}");
    let e = refused("big-uv", "big-uv.gltf", cubes_with_float(576 + 9 * 8, 3e6).as_bytes());
    assert!(e.contains("TEXCOORD_0 (accessor 2) element 9") && e.contains("beyond ±1e6"), "{e}");
}

/// two-cubes.gltf with a TANGENT accessor (index 8, view 8) appended for the cube: 24 unit +x
/// tangents after the 980 bytes, with element `bad` set to `v`.
fn cubes_with_tangents(bad: usize, v: f32) -> String {
    let t = cubes();
    let (_, mut bin, _) = split_buffer(&t);
    for i in 0..24 {
        for (k, c) in [1.0f32, 0.0, 0.0, 1.0].into_iter().enumerate() {
            bin.extend_from_slice(&(if i == bad && k == 0 { v } else { c }).to_le_bytes());
        }
    }
    let t = with_buffer(&t, &bin).replacen("\"byteLength\": 980", &format!("\"byteLength\": {}", bin.len()), 1);
    let t = append_to_array(&t, "bufferViews", "{\"buffer\": 0, \"byteOffset\": 980, \"byteLength\": 384}");
    let t = append_to_array(&t, "accessors", "{\"bufferView\": 8, \"componentType\": 5126, \"count\": 24, \"type\": \"VEC4\"}");
    t.replacen("\"TEXCOORD_0\": 2", "\"TEXCOORD_0\": 2, \"TANGENT\": 8", 1)
}

#[test]
fn gltf_nan_tangent_is_refused() {
    let dir = temp_dir("tangent-ok");
    std::fs::write(dir.join("ok.gltf"), cubes_with_tangents(99, 0.0)).unwrap();
    let s = load_bounded(&dir.join("ok.gltf")).0.unwrap();
    assert!(s.meshes[0].vertices.iter().all(|v| v.tangent == [1.0, 0.0, 0.0, 1.0] || v.normal[0].abs() > 0.5), "the file's tangents are used");
    let e = refused("tangent", "nan-tangent.gltf", cubes_with_tangents(11, f32::NAN).as_bytes());
    assert!(e.contains("TANGENT (accessor 8) element 11") && e.contains("not finite"), "{e}");
}

#[test]
fn gltf_inf_material_factor_is_refused() {
    // JSON has no NaN or infinity, but 1e39 parses as an f32 infinity.
    let e = refused("factor", "inf-roughness.gltf", cubes().replacen("\"roughnessFactor\": 0.4", "\"roughnessFactor\": 1e39", 1).as_bytes());
    assert!(e.contains("material `red`") && e.contains("roughnessFactor") && e.contains("not a finite number"), "{e}");
    let e = refused("factor", "inf-colour.gltf", cubes().replacen("0.6,", "-1e39,", 1).as_bytes());
    assert!(e.contains("baseColorFactor[0]"), "{e}");
}

#[test]
fn gltf_bad_node_transforms_are_refused_or_left_out() {
    let e = refused("node", "inf-translation.gltf", cubes().replacen("-1.2,", "1e39,", 1).as_bytes());
    assert!(e.contains("node 0") && e.contains("not finite"), "{e}");
    // Finite scales whose product overflows, or that put the mesh beyond the bound.
    let t = cubes().replacen("\"translation\": [\n    1.2,", "\"scale\": [1e30, 1e30, 1e30],\n   \"translation\": [\n    1.2,", 1);
    let t = t.replacen("\"scale\": [\n    0.8,\n    0.8,\n    0.8\n   ]", "\"scale\": [1e30, 1e30, 1e30]", 1);
    let e = refused("node", "overflow.gltf", t.as_bytes());
    assert!(e.contains("node 3") && e.contains("overflows"), "{e}");
    let e = refused("node", "far-node.gltf", cubes().replacen("\"scale\": [\n    0.8,\n    0.8,\n    0.8\n   ]", "\"scale\": [1e8, 1, 1]", 1).as_bytes());
    assert!(e.contains("node 3") && e.contains("beyond"), "{e}");
    // A zero scale (glTF's way to hide a node) has no inverse: left out with a note.
    let dir = temp_dir("zero-scale");
    std::fs::write(dir.join("z.gltf"), cubes().replacen("\"scale\": [\n    0.8,\n    0.8,\n    0.8\n   ]", "\"scale\": [0, 0, 0]", 1)).unwrap();
    let s = load_bounded(&dir.join("z.gltf")).0.unwrap();
    assert_eq!(s.objects.len(), 2, "the zero-scale cube is left out");
    assert!(s.ignored.iter().any(|n| n.contains("node 3") && n.contains("singular")), "{:?}", s.ignored);
}

#[test]
fn gltf_node_cycle_and_shared_child_are_refused() {
    // Node 3 (the child cube) gets node 2 (its parent) as a child: a cycle.
    let t = cubes().replacen("\"mesh\": 0,\n   \"translation\": [\n    0,", "\"children\": [2],\n   \"mesh\": 0,\n   \"translation\": [\n    0,", 1);
    let e = refused("cycle", "cycle.gltf", t.as_bytes());
    assert!(e.contains("reached twice"), "{e}");
    // Node 3 listed both as a root and as node 2's child.
    let e = refused("cycle", "two-parents.gltf", cubes().replacen("    1,\n    2\n   ]", "    1,\n    2,\n    3\n   ]", 1).as_bytes());
    assert!(e.contains("node 3 is reached twice"), "{e}");
}

// --- structure: counts, strides, types, GLB header ---

#[test]
fn gltf_accessor_overflowing_count_is_refused() {
    for count in ["4611686018427387904", "18446744073709551615", "4294967295"] {
        let e = refused("count", "huge-count.gltf", cubes().replacen("\"count\": 24", &format!("\"count\": {count}"), 1).as_bytes());
        assert!(e.contains("accessor 0 needs"), "{count}: {e}");
    }
    let e = refused("count", "huge-length.gltf", cubes().replacen("\"byteLength\": 980", "\"byteLength\": 18446744073709551615", 1).as_bytes());
    assert!(e.contains("buffer 0") && e.contains("declares"), "{e}");
    let e = refused("count", "huge-offset.gltf", cubes().replacen("\"byteOffset\": 288", "\"byteOffset\": 18446744073709551615", 1).as_bytes());
    assert!(e.contains("buffer view 1 ends past"), "{e}");
}

#[test]
fn gltf_stride_smaller_than_element_is_refused() {
    let t = cubes().replacen("\"byteLength\": 288,\n   \"target\"", "\"byteLength\": 288,\n   \"byteStride\": 4,\n   \"target\"", 1);
    let e = refused("stride", "stride.gltf", t.as_bytes());
    assert!(e.contains("accessor 0") && e.contains("stride of 4"), "{e}");
}

#[test]
fn gltf_attribute_of_wrong_type_is_refused() {
    // TEXCOORD_0 as unsigned 32-bit (the `gltf` reader ends in `unreachable!` there).
    let t = cubes().replacen("\"bufferView\": 2,\n   \"componentType\": 5126", "\"bufferView\": 2,\n   \"componentType\": 5125", 1);
    let e = refused("type", "uv-u32.gltf", t.as_bytes());
    assert!(e.contains("TEXCOORD_0 (accessor 2)") && e.contains("does not allow"), "{e}");
    let t = cubes().replacen("\"count\": 24,\n   \"type\": \"VEC3\",\n   \"min\"", "\"count\": 24,\n   \"type\": \"VEC2\",\n   \"min\"", 1);
    let e = refused("type", "pos-vec2.gltf", t.as_bytes());
    assert!(e.contains("POSITION (accessor 0)") && e.contains("does not allow"), "{e}");
    let t = cubes().replacen("\"bufferView\": 3,\n   \"componentType\": 5123,\n   \"count\": 36", "\"bufferView\": 3,\n   \"componentType\": 5126,\n   \"count\": 18", 1);
    let e = refused("type", "float-indices.gltf", t.as_bytes());
    assert!(e.contains("indices (accessor 3)"), "{e}");
}

#[test]
fn gltf_glb_loads_like_the_gltf_and_bad_headers_are_refused() {
    let dir = temp_dir("glb");
    let g = glb(&cubes());
    std::fs::write(dir.join("cubes.glb"), &g).unwrap();
    std::fs::write(dir.join("cubes.gltf"), cubes()).unwrap();
    let (a, b) = (load_bounded(&dir.join("cubes.glb")).0.unwrap(), load_bounded(&dir.join("cubes.gltf")).0.unwrap());
    assert_eq!(a.meshes.len(), b.meshes.len());
    assert!(a.meshes.iter().zip(&b.meshes).all(|(x, y)| x.vertices == y.vertices && x.indices == y.indices), "GLB and glTF meshes differ");
    assert_eq!(a.objects.len(), 3);
    for (what, bytes) in [
        ("header length 0", [&g[..8], &0u32.to_le_bytes(), &g[12..]].concat()),
        ("header length 5", [&g[..8], &5u32.to_le_bytes(), &g[12..]].concat()),
        ("header length past the end", [&g[..8], &u32::MAX.to_le_bytes(), &g[12..]].concat()),
        ("version 1", [&g[..4], &1u32.to_le_bytes(), &g[8..]].concat()),
        ("JSON chunk past the end", [&g[..12], &u32::MAX.to_le_bytes(), &g[16..]].concat()),
        ("16 bytes", g[..16].to_vec()),
        ("truncated", g[..g.len() - 100].to_vec()),
    ] {
        let e = refused("glb", "bad.glb", &bytes);
        assert!(e.contains("GLB") || e.contains("malformed") || e.contains("truncated"), "{what}: {e}");
    }
}

// --- point 2: tangents bounded on degenerate input ---

#[test]
fn gltf_degenerate_triangles_get_unit_tangents() {
    // A quad (two proper triangles) plus: a repeated index, a collinear triangle, a triangle of
    // zero UV area, one whose three corners are one point, and a tiny sliver.
    let p = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [2.0, 0.0, 0.0], [0.0, 0.0, 0.0], [1e-30, 0.0, 0.0]];
    let uv = [[0.0f32, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [2.0, 0.0], [0.0, 0.0], [0.0, 0.0]];
    let idx: [u16; 18] = [0, 1, 2, 0, 2, 3, 0, 0, 1, 0, 1, 4, 3, 3, 3, 5, 0, 6];
    let mut bin = Vec::new();
    p.iter().flatten().chain(uv.iter().flatten()).for_each(|x| bin.extend_from_slice(&x.to_le_bytes()));
    idx.iter().for_each(|i| bin.extend_from_slice(&i.to_le_bytes()));
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "TEXCOORD_0": 1}}, "indices": 2}}]}}],
  "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 7, "type": "VEC3", "min": [0, 0, 0], "max": [2, 1, 0]}}, {{"bufferView": 1, "componentType": 5126, "count": 7, "type": "VEC2"}}, {{"bufferView": 2, "componentType": 5123, "count": 18, "type": "SCALAR"}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 84}}, {{"buffer": 0, "byteOffset": 84, "byteLength": 56}}, {{"buffer": 0, "byteOffset": 140, "byteLength": 36}}],
  "buffers": [{{"byteLength": 176, "uri": "data:application/octet-stream;base64,{}"}}]}}"#,
        base64::engine::general_purpose::STANDARD.encode(&bin)
    );
    let dir = temp_dir("degenerate");
    std::fs::write(dir.join("d.gltf"), json).unwrap();
    let s = load_bounded(&dir.join("d.gltf")).0.unwrap();
    for v in &s.meshes[0].vertices {
        let (n, t) = (Vec3::from(v.normal), Vec3::from_slice(&v.tangent[..3]));
        assert!(t.is_finite() && (t.length() - 1.0).abs() < 1e-4 && n.dot(t).abs() < 1e-4, "tangent {t} normal {n}");
    }
    // The quad's tangent follows +u = +x.
    assert!(s.meshes[0].vertices[2].tangent[0] > 0.99, "{:?}", s.meshes[0].vertices[2].tangent);
    // MikkTSpace was given exactly the two proper triangles.
    let (pv, uvv): (Vec<Vec3>, Vec<Vec2>) = (p.iter().map(|&x| Vec3::from(x)).collect(), uv.iter().map(|&x| Vec2::from(x)).collect());
    let idx32: Vec<u32> = idx.iter().map(|&i| i as u32).collect();
    assert_eq!(mikk_input(&pv, &uvv, &idx32), [0, 1, 2, 0, 2, 3]);
    let n = vec![Vec3::Z; 7];
    assert_eq!(tangents_with_source(&pv, &n, &uvv, &idx32).1, TangentSource::Mikk);
    // Without UVs no triangle is proper: MikkTSpace is not called at all.
    assert_eq!(tangents_with_source(&pv, &n, &[Vec2::ZERO; 7], &idx32).1, TangentSource::None);
}

#[test]
fn accumulated_tangents_agree_with_mikktspace_on_the_cube() {
    // The fallback frame is the same frame where MikkTSpace has nothing to split or weigh.
    let t = cubes();
    let dir = temp_dir("acc");
    std::fs::write(dir.join("c.gltf"), &t).unwrap();
    let s = load_bounded(&dir.join("c.gltf")).0.unwrap();
    let m = &s.meshes[0];
    let p: Vec<Vec3> = m.vertices.iter().map(|v| Vec3::from(v.position)).collect();
    let n: Vec<Vec3> = m.vertices.iter().map(|v| Vec3::from(v.normal)).collect();
    let uv: Vec<Vec2> = m.vertices.iter().map(|v| Vec2::from(v.uv)).collect();
    let acc = accumulated_tangents(&p, &n, &uv, &m.indices);
    for (v, a) in m.vertices.iter().zip(&acc) {
        assert!(Vec3::from_slice(&v.tangent[..3]).dot(Vec3::from_slice(&a[..3])) > 0.999 && v.tangent[3] == a[3], "mikk {:?} accumulated {a:?}", v.tangent);
    }
}

// --- point 3: bounded reads ---

#[test]
fn gltf_buffer_uri_dev_zero_bounded() {
    let dir = temp_dir("zero");
    std::fs::write(dir.join("abs.gltf"), with_buffer_uri(&cubes(), "/dev/zero")).unwrap();
    let (r, opened) = load_bounded(&dir.join("abs.gltf"));
    let e = r.map(|_| ()).unwrap_err();
    assert!(e.contains("buffer 0") && e.contains("absolute path"), "{e}");
    assert_eq!(opened.len(), 1, "only the glTF file is opened: {opened:?}");
    // A link to it inside the folder: the device is outside the folder (and not a regular file).
    std::os::unix::fs::symlink("/dev/zero", dir.join("zero.bin")).unwrap();
    std::fs::write(dir.join("link.gltf"), with_buffer_uri(&cubes(), "zero.bin")).unwrap();
    let e = load_bounded(&dir.join("link.gltf")).0.map(|_| ()).unwrap_err();
    assert!(e.contains("buffer 0") && e.contains("outside the glTF file's folder"), "{e}");
    // An image URI of /dev/zero (textured.gltf's first image).
    std::fs::write(dir.join("img.gltf"), with_image_uri(&asset_text("textured.gltf"), 0, "zero.bin")).unwrap();
    let e = load_bounded(&dir.join("img.gltf")).0.map(|_| ()).unwrap_err();
    assert!(e.contains("image 0") && e.contains("outside the glTF file's folder"), "{e}");
    // The glTF file itself.
    let e = load_traced(Path::new("/dev/zero"), &mut Vec::new()).map(|_| ()).unwrap_err().to_string();
    assert!(e.contains("/dev/zero") && e.contains("not a regular file"), "{e}");
}

#[test]
fn gltf_fifo_buffer_is_refused_not_blocked() {
    let dir = temp_dir("fifo");
    let ok = std::process::Command::new("mkfifo").arg(dir.join("fifo.bin")).status().map(|s| s.success()).unwrap_or(false);
    if !ok {
        eprintln!("mkfifo is not available: the fifo case is skipped (devices are covered by /dev/zero)");
        return;
    }
    std::fs::write(dir.join("f.gltf"), with_buffer_uri(&cubes(), "fifo.bin")).unwrap();
    let e = load_bounded(&dir.join("f.gltf")).0.map(|_| ()).unwrap_err();
    assert!(e.contains("buffer 0") && e.contains("not a regular file"), "{e}");
}

#[test]
fn gltf_buffer_file_reads_exactly_byte_length() {
    let dir = temp_dir("extfile");
    let (_, bin, _) = split_buffer(&cubes());
    // A 4 GiB file (sparse: no disk used) whose first 980 bytes are the buffer: a longer file is
    // fine in glTF, and only byteLength of it is read (the old loader read all of it).
    let f = std::fs::File::create(dir.join("big.bin")).unwrap();
    std::io::Write::write_all(&mut &f, &bin).unwrap();
    f.set_len(4 << 30).unwrap();
    std::fs::write(dir.join("big.gltf"), with_buffer_uri(&cubes(), "big.bin")).unwrap();
    let (r, opened) = load_bounded(&dir.join("big.gltf"));
    assert_eq!(r.unwrap().objects.len(), 3);
    assert_eq!(opened.len(), 2, "{opened:?}");
    // A shorter file is refused, naming it and both lengths.
    std::fs::write(dir.join("short.bin"), &bin[..500]).unwrap();
    std::fs::write(dir.join("short.gltf"), with_buffer_uri(&cubes(), "short.bin")).unwrap();
    let e = load_bounded(&dir.join("short.gltf")).0.map(|_| ()).unwrap_err();
    assert!(e.contains("short.bin") && e.contains("500 bytes") && e.contains("980"), "{e}");
    // The sparse 4 GiB file is not left in the temp folder.
    let _ = std::fs::remove_dir_all(&dir);
}

// --- point 4: URIs inside the folder ---

#[test]
fn gltf_uri_outside_folder_refused() {
    let root = temp_dir("outside");
    let dir = root.join("gl").join("sub");
    std::fs::create_dir_all(&dir).unwrap();
    let (_, bin, _) = split_buffer(&cubes());
    std::fs::write(root.join("canary.bin"), &bin).unwrap();
    std::os::unix::fs::symlink(root.join("canary.bin"), dir.join("link-out.bin")).unwrap();
    std::os::unix::fs::symlink(&root, dir.join("up")).unwrap();
    let cases = [
        ("/etc/passwd", "absolute path"),
        ("../../../../etc/passwd", "leaves the glTF file's folder"),
        ("../../canary.bin", "leaves the glTF file's folder"),
        ("%2e%2e/%2E%2E/canary.bin", "leaves the glTF file's folder"),
        ("a/../../../canary.bin", "leaves the glTF file's folder"),
        ("..\\..\\canary.bin", "leaves the glTF file's folder"),
        ("%2Fetc%2Fpasswd", "absolute path"),
        ("link-out.bin", "outside the glTF file's folder"),
        ("up/canary.bin", "outside the glTF file's folder"),
        ("C:\\Windows\\x.bin", "absolute (drive) path"),
        ("buf.bin?x=1", "query"),
        ("%zz.bin", "percent escape"),
        ("%ff.bin", "not UTF-8"),
    ];
    let canon = dir.canonicalize().unwrap();
    for (uri, needle) in cases {
        std::fs::write(dir.join("x.gltf"), with_buffer_uri(&cubes(), uri)).unwrap();
        let (r, opened) = load_bounded(&dir.join("x.gltf"));
        let e = r.map(|_| ()).expect_err(uri);
        assert!(e.contains("buffer 0") && e.contains(needle), "{uri}: {e}");
        assert!(opened.iter().all(|p| p.starts_with(&canon)), "{uri}: opened {opened:?}");
    }
    // Image URIs follow the same rules.
    let t = asset_text("textured.gltf");
    for (i, uri) in [(0, "../../../../etc/shadow"), (1, "/etc/passwd"), (2, "link-out.bin")] {
        std::fs::write(dir.join("t.gltf"), with_image_uri(&t, i, uri)).unwrap();
        let (r, opened) = load_bounded(&dir.join("t.gltf"));
        let e = r.map(|_| ()).expect_err(uri);
        assert!(e.contains(&format!("image {i}")) && (e.contains("folder") || e.contains("absolute")), "{uri}: {e}");
        assert!(opened.iter().all(|p| p.starts_with(&canon)), "{uri}: opened {opened:?}");
    }
}

#[test]
fn gltf_uri_other_schemes_refused_by_name() {
    let dir = temp_dir("scheme");
    for (uri, scheme) in [("http://example.com/buf.bin", "http"), ("https://example.com/b.bin", "https"), ("file:///etc/passwd", "file"), ("FTP://x/y", "FTP"), ("urn:x-y:z", "urn")] {
        std::fs::write(dir.join("s.gltf"), with_buffer_uri(&cubes(), uri)).unwrap();
        let e = load_bounded(&dir.join("s.gltf")).0.map(|_| ()).unwrap_err();
        assert!(e.contains(&format!("buffer 0: URI scheme `{scheme}` is not supported")) && e.contains("relative path"), "{uri}: {e}");
    }
}

#[test]
fn gltf_uri_percent_encoding_is_decoded_inside_the_folder() {
    let dir = temp_dir("percent");
    let (_, bin, _) = split_buffer(&cubes());
    std::fs::create_dir_all(dir.join("sub folder")).unwrap();
    std::fs::write(dir.join("sub folder").join("my buf#1.bin"), &bin).unwrap();
    for uri in ["sub%20folder/my%20buf%231.bin", "./sub%20folder/../sub%20folder/my%20buf%231.bin", "sub folder/my buf%231.bin"] {
        std::fs::write(dir.join("p.gltf"), with_buffer_uri(&cubes(), uri)).unwrap();
        let (r, opened) = load_bounded(&dir.join("p.gltf"));
        assert_eq!(r.unwrap_or_else(|e| panic!("{uri}: {e}")).objects.len(), 3, "{uri}");
        assert!(opened[1].ends_with("sub folder/my buf#1.bin"), "{uri}: {opened:?}");
    }
    // An external image through the same rules (textured.gltf's first image as a file).
    let t = asset_text("textured.gltf");
    let start = t.find("\"uri\": \"data:image/png;base64,").unwrap() + "\"uri\": \"data:image/png;base64,".len();
    let png = base64::engine::general_purpose::STANDARD.decode(&t[start..start + t[start..].find('"').unwrap()]).unwrap();
    std::fs::write(dir.join("checker image.png"), png).unwrap();
    std::fs::write(dir.join("t.gltf"), with_image_uri(&t, 0, "checker%20image.png")).unwrap();
    let s = load_bounded(&dir.join("t.gltf")).0.unwrap();
    assert_eq!(s.materials[0].textures.as_ref().unwrap().base_color.as_ref().unwrap().width, 64);
}

#[test]
fn gltf_image_that_is_not_png_or_jpeg_is_refused() {
    let t = asset_text("textured.gltf");
    // A GIF header (the decoder for it is not even built) and random bytes.
    for data in ["R0lGODlhAQABAAAAACw=", "AAECAwQFBgcICQ=="] {
        let e = refused("img", "gif.gltf", with_image_uri(&t, 0, &format!("data:image/png;base64,{data}")).as_bytes());
        assert!(e.contains("image 0 cannot be decoded") && e.contains("PNG and JPEG"), "{e}");
    }
}

// --- point 5: missing TEXCOORD_0 ---

/// two-cubes.gltf whose cube mesh has no TEXCOORD_0 (the floor keeps its UVs).
pub(super) fn cubes_without_uv() -> String {
    let t = cubes();
    let u = t.replacen("\"NORMAL\": 1,\n      \"TEXCOORD_0\": 2", "\"NORMAL\": 1", 1);
    assert_ne!(t, u);
    u
}

#[test]
fn gltf_missing_uv_falls_back_per_method() {
    let dir = temp_dir("nouv");
    let p = dir.join("nouv.gltf");
    std::fs::write(&p, cubes_without_uv()).unwrap();
    let g = load_bounded(&p).0.unwrap();
    assert_eq!(g.mesh_has_uv, [false, true]);
    let mut scene = crate::Scene::load(p.to_str().unwrap()).unwrap();
    // The cubes get a UV-less copy of `red`; the floor keeps `blue`.
    let names: Vec<&str> = scene.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["red", "blue", "red (no UV)"]);
    let cubes: Vec<usize> = scene.objects.iter().filter(|o| o.mesh == crate::mesh::MeshKind::Imported(0)).map(|o| o.material).collect();
    assert_eq!(cubes, [2, 2]);
    for id in ["deliot2023", "zirr2016", "chermain2020", "kemppinen2025", "wang2016", "none"] {
        let m = glints_methods::method(id).unwrap();
        scene.set_method(m, "default").unwrap();
        let (red, nouv) = (&scene.materials[0], &scene.materials[2]);
        assert!(red.glints_active(), "{id}: a material with UVs keeps its glints");
        match id {
            "deliot2023" | "zirr2016" | "chermain2020" => assert!(!nouv.glints_active(), "{id}: falls back to its smooth lobe"),
            "kemppinen2025" => {
                assert!(nouv.glints_active() && nouv.params.get("uv_free") == Some(1.0), "{id}: its UV-free mode");
                assert_eq!(red.params.get("uv_free"), Some(0.0));
            }
            _ => assert!(nouv.glints_active(), "{id} needs no UVs"),
        }
        let mut n = nouv.clone();
        let note = n.apply_uv_fallback();
        match id {
            "kemppinen2025" => assert!(note.as_deref().is_some_and(|s| s.contains("UV-free mode") && s.contains("red (no UV)")), "{note:?}"),
            "wang2016" | "none" => assert_eq!(note, None),
            _ => assert!(note.as_deref().is_some_and(|s| s.contains("glints are off") && s.contains(id)), "{note:?}"),
        }
    }
}
