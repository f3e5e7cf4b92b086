//! Bounded fuzz test of the glTF/GLB loader (issue 15), run in CI as a normal test.
//!
//! N = [`CASES`] = 4000 loader cases and [`MESH_CASES`] = 600 tangent cases, from the fixed seed
//! [`SEED`] (xorshift64*, below), mutating assets/test/two-cubes.gltf and textured.gltf, each as
//! glTF with embedded buffers, as GLB and (two-cubes) with an external buffer file: byte flips,
//! truncations, extreme floats written into the binary buffer (NaN, ±inf, ±1e38, 1e7 and past
//! it, denormals, -0), byte flips in the buffer, JSON numbers replaced by huge or odd values
//! (counts, byteLength, offsets, indices, strides), hostile buffer and image URIs (/dev/zero,
//! /etc/passwd, `..` escapes, percent-encoded `..`, symbolic links out of the folder, a fifo,
//! `file:`, `http:`, bad data URIs). Each case runs in its own thread under a 5 s limit and
//! without the loader's panic guard; the test fails on any panic, any hang, any file opened
//! outside the case's folder, and any loaded mesh with a non-finite or out-of-bound value.
//! About 10 s in a debug build (opt-level 1) on 2 cores. For longer runs: `fuzz/` (cargo fuzz,
//! docs/fuzzing.md).

use super::tests::{CASE_LIMIT, append_to_array, asset_text, glb, put_f32, run_bounded, split_buffer, temp_dir, with_buffer, with_buffer_uri, with_image_uri};
use super::*;

/// The seed of every case (change it to explore; a failure message names the case number).
pub const SEED: u64 = 0x676c_7466_0015_2026;
/// Loader cases.
pub const CASES: usize = 4000;
/// Random meshes given to the tangent generator directly.
pub const MESH_CASES: usize = 600;

/// xorshift64* (Vigna 2016): small, fast, fixed sequence per seed.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn pick<'a, T>(&mut self, v: &'a [T]) -> &'a T {
        &v[self.below(v.len())]
    }
}

const EXTREME_FLOATS: &[f32] = &[f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1e38, -1e38, f32::MAX, 1e7, 1.0000001e7, -3e7, 1e-45, 1e-40, -0.0, 0.0, 1e-30, 65504.0, 16777217.0];

const ODD_NUMBERS: &[&str] = &["0", "-1", "1", "3", "255", "65535", "65536", "2147483647", "4294967295", "4294967296", "18446744073709551615", "99999999999999999999", "1e39", "-1e39", "1e-45", "0.5", "1073741824", "1073741825"];

/// Buffer / image URIs a hostile file might use; the case folder holds `link-out.bin` (a link
/// to the canary outside it), `zero.bin` (a link to /dev/zero), `up` (a link to the folder
/// above), `fifo.bin` (where mkfifo exists) and `buf.bin` (the real buffer).
const HOSTILE_URIS: &[&str] = &[
    "/dev/zero",
    "/etc/passwd",
    "../../../../etc/passwd",
    "../../../../etc/shadow",
    "../canary.bin",
    "../../x",
    "%2e%2e/canary.bin",
    "%2E%2E%2Fcanary.bin",
    "sub/%2e%2e/%2e%2e/canary.bin",
    "link-out.bin",
    "up/canary.bin",
    "up/work/buf.bin",
    "zero.bin",
    "fifo.bin",
    "file:///etc/passwd",
    "file:../canary.bin",
    "http://example.com/buf.bin",
    "https://example.com/buf.bin",
    "C:\\Windows\\win.ini",
    "\\\\server\\share\\x.bin",
    ".",
    "",
    "./",
    "buf.bin%00.png",
    "%",
    "%g0",
    "data:application/octet-stream;base64,!!!!",
    "data:,plain",
    "data:application/octet-stream;base64,",
    "buf.bin",
    "./buf.bin",
    "sub/../buf.bin",
];

/// Positions of JSON number tokens outside strings (the base64 data is inside strings).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let (mut out, mut i, mut in_str) = (Vec::new(), 0, false);
    while i < b.len() {
        let c = b[i];
        if in_str {
            if c == b'\\' {
                i += 1;
            } else if c == b'"' {
                in_str = false;
            }
            i += 1;
        } else if c == b'"' {
            in_str = true;
            i += 1;
        } else if c == b'-' || c.is_ascii_digit() {
            let s = i;
            while i < b.len() && (b[i].is_ascii_digit() || b"-+.eE".contains(&b[i])) {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Form {
    Embedded,
    Glb,
    External,
}

/// One mutated case: the bytes of the file to load, its name, the external buffer (if any),
/// and a description for failure messages.
struct Case {
    name: &'static str,
    bytes: Vec<u8>,
    buf_bin: Option<Vec<u8>>,
    what: String,
}

fn make_case(rng: &mut Rng, bases: &[(&str, String)]) -> Case {
    let (base_name, base) = rng.pick(bases);
    let textured = base_name.starts_with("textured");
    let form = *rng.pick(&if textured { vec![Form::Embedded, Form::Glb] } else { vec![Form::Embedded, Form::Glb, Form::External] });
    let mut text = base.clone();
    let mut what = format!("{base_name} as {form:?}:");
    // Text-level mutations (0 to 3 of them).
    for _ in 0..rng.below(4) {
        match rng.below(5) {
            0 | 1 => {
                let (_, mut bin, _) = split_buffer(&text);
                for _ in 0..1 + rng.below(6) {
                    let off = rng.below(bin.len() / 4) * 4;
                    let v = *rng.pick(EXTREME_FLOATS);
                    put_f32(&mut bin, off, v);
                    what += &format!(" f32 {v:e} at buffer byte {off};");
                }
                text = with_buffer(&text, &bin);
            }
            2 => {
                let (_, mut bin, _) = split_buffer(&text);
                for _ in 0..1 + rng.below(8) {
                    let off = rng.below(bin.len());
                    bin[off] ^= 1 << rng.below(8);
                    what += &format!(" buffer bit flip at {off};");
                }
                text = with_buffer(&text, &bin);
            }
            3 => {
                let spans = number_spans(&text);
                let (s, e) = *rng.pick(&spans);
                let n = *rng.pick(ODD_NUMBERS);
                what += &format!(" number `{}` at {s} -> {n};", &text[s..e]);
                text = format!("{}{n}{}", &text[..s], &text[e..]);
            }
            _ => {
                let images = text.matches("\"uri\": \"data:image/png;base64,").count();
                if images > 0 && rng.below(2) == 0 {
                    let i = rng.below(images);
                    let uri = *rng.pick(HOSTILE_URIS);
                    what += &format!(" image {i} uri `{uri}`;");
                    text = with_image_uri(&text, i, uri);
                } else if form == Form::External {
                    // Applied below, where the buffer's URI is set.
                    what += " (buffer uri below);";
                } else {
                    // A node sharing a child, or a sparse accessor (structural oddities).
                    if rng.below(2) == 0 {
                        text = append_to_array(&text, "nodes", "{\"children\": [0], \"mesh\": 0}");
                        what += " extra node;";
                    } else {
                        text = append_to_array(&text, "accessors", "{\"bufferView\": 0, \"componentType\": 5126, \"count\": 2, \"type\": \"VEC3\", \"sparse\": {\"count\": 1, \"indices\": {\"bufferView\": 3, \"componentType\": 5123}, \"values\": {\"bufferView\": 0}}}");
                        what += " sparse accessor;";
                    }
                }
            }
        }
    }
    let (name, mut bytes, buf_bin) = match form {
        Form::Embedded => ("case.gltf", text.into_bytes(), None),
        Form::Glb => ("case.glb", glb(&text), None),
        Form::External => {
            let (_, bin, _) = split_buffer(&text);
            let uri = if rng.below(2) == 0 { *rng.pick(HOSTILE_URIS) } else { "buf.bin" };
            what += &format!(" buffer uri `{uri}`;");
            ("case.gltf", with_buffer_uri(&text, uri).into_bytes(), Some(bin))
        }
    };
    // Byte-level mutations of the file itself (0 to 2).
    for _ in 0..rng.below(3) {
        if rng.below(3) == 0 {
            let n = rng.below(bytes.len() + 1);
            bytes.truncate(n);
            what += &format!(" truncated to {n};");
        } else {
            for _ in 0..1 + rng.below(8) {
                if bytes.is_empty() {
                    break;
                }
                let off = rng.below(bytes.len());
                bytes[off] = if rng.below(2) == 0 { rng.next() as u8 } else { bytes[off] ^ (1 << rng.below(8)) };
                what += &format!(" byte {off} changed;");
            }
        }
    }
    Case { name, bytes, buf_bin, what }
}

/// The properties a successful load must have: every value finite, positions and UVs bounded,
/// unit normals and tangents, indices inside the mesh, finite invertible transforms.
fn check_scene(s: &GltfScene) -> std::result::Result<(), String> {
    for (mi, m) in s.meshes.iter().enumerate() {
        for (i, v) in m.vertices.iter().enumerate() {
            let (p, n, t) = (Vec3::from(v.position), Vec3::from(v.normal), Vec3::from_slice(&v.tangent[..3]));
            // `within` is false for NaN.
            let within = |x: f32, bound: f32| x.abs() <= bound;
            if !within(p.abs().max_element(), MAX_COORD) || !Vec2::from(v.uv).is_finite() || !within(n.length() - 1.0, 1e-3) || !within(t.length() - 1.0, 1e-3) || v.tangent[3].abs() != 1.0 {
                return Err(format!("mesh {mi} vertex {i}: {v:?}"));
            }
        }
        if m.indices.iter().any(|&i| i as usize >= m.vertices.len()) {
            return Err(format!("mesh {mi}: an index past its vertices"));
        }
    }
    for o in &s.objects {
        if o.mesh >= s.meshes.len() || !o.transform.is_finite() || !o.transform.inverse().is_finite() {
            return Err(format!("object {o:?}"));
        }
    }
    Ok(())
}

#[test]
fn gltf_fuzz_bounded() {
    let started = std::time::Instant::now();
    let bases = [("two-cubes", asset_text("two-cubes.gltf")), ("textured", asset_text("textured.gltf"))];
    let root = temp_dir("fuzz");
    let work = root.join("work");
    std::fs::create_dir_all(work.join("sub")).unwrap();
    let (_, canary, _) = split_buffer(&bases[0].1);
    std::fs::write(root.join("canary.bin"), &canary).unwrap();
    std::os::unix::fs::symlink(root.join("canary.bin"), work.join("link-out.bin")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", work.join("zero.bin")).unwrap();
    std::os::unix::fs::symlink(&root, work.join("up")).unwrap();
    let _ = std::process::Command::new("mkfifo").arg(work.join("fifo.bin")).status();
    let inside = work.canonicalize().unwrap();
    let mut rng = Rng(SEED);
    let (mut loaded, mut refused) = (0usize, 0usize);
    let mut failures: Vec<String> = Vec::new();
    for k in 0..CASES {
        let case = make_case(&mut rng, &bases);
        let path = work.join(case.name);
        std::fs::write(&path, &case.bytes).unwrap();
        std::fs::write(work.join("buf.bin"), case.buf_bin.as_deref().unwrap_or(&canary)).unwrap();
        let p = path.clone();
        let r = run_bounded(move || {
            let mut opened = Vec::new();
            let r = load_traced(&p, &mut opened);
            (r.map(|s| check_scene(&s)), opened)
        });
        let (r, opened) = match r {
            Ok(v) => v,
            Err(e) => {
                // A hung case's thread keeps running; the next cases still run (own files).
                failures.push(format!("fuzz case {k} (seed {SEED:#x}): {e}; {}", case.what));
                continue;
            }
        };
        if let Some(out) = opened.iter().find(|p| !p.starts_with(&inside)) {
            failures.push(format!("fuzz case {k}: opened {} outside the folder; {}", out.display(), case.what));
        }
        match r {
            Ok(Ok(())) => loaded += 1,
            Ok(Err(bad)) => failures.push(format!("fuzz case {k}: loaded with a bad value: {bad}; {}", case.what)),
            Err(e) => {
                let e = e.to_string();
                if !e.contains(case.name) {
                    failures.push(format!("fuzz case {k}: the message does not name the file: {e}"));
                }
                refused += 1;
            }
        }
    }
    assert!(failures.is_empty(), "{} of {CASES} fuzz cases failed:\n{}", failures.len(), failures.iter().take(12).cloned().collect::<Vec<_>>().join("\n"));
    // Tangents on random finite meshes (duplicate points, slivers, zero UV area, extremes within
    // the bounds): MikkTSpace must finish without a panic or failure, and every tangent is finite
    // (vertices where it gives NaN take the accumulated frame).
    let palette = [0.0f32, 1.0, -1.0, 0.5, 1e-30, 1e-45, 1e7, -1e7, 3.0, 1e-7];
    let (mut fallbacks, mut patched) = (0, 0);
    for k in 0..MESH_CASES {
        let nv = 1 + rng.below(12);
        let p: Vec<Vec3> = (0..nv).map(|_| Vec3::new(*rng.pick(&palette), *rng.pick(&palette), *rng.pick(&palette))).collect();
        let uv: Vec<Vec2> = (0..nv).map(|_| Vec2::new(*rng.pick(&palette[..6]), *rng.pick(&palette[..6]))).collect();
        let idx: Vec<u32> = (0..3 * (1 + rng.below(16))).map(|_| rng.below(nv) as u32).collect();
        let n = smooth_normals(&p, &idx);
        let input = format!("positions {p:?} uvs {uv:?} indices {idx:?}");
        let (t, source) = run_bounded(move || tangents_with_source(&p, &n, &uv, &idx)).unwrap_or_else(|e| panic!("tangent case {k}: {e}; {input}"));
        assert!(t.iter().all(|v| v.iter().all(|x| x.is_finite())), "tangent case {k}: non-finite tangent; {input}");
        match source {
            TangentSource::Accumulated => {
                eprintln!("tangent case {k}: MikkTSpace failed; {input}");
                fallbacks += 1;
            }
            TangentSource::MikkPatched(_) => patched += 1,
            _ => {}
        }
    }
    eprintln!(
        "glTF fuzz: {CASES} cases (seed {SEED:#x}): {loaded} loaded, {refused} refused, 0 panics, 0 hangs (limit {CASE_LIMIT:?}), 0 reads outside the folder; {MESH_CASES} tangent cases, {fallbacks} MikkTSpace failures, {patched} with vertices patched from the fallback frame; {:.1} s",
        started.elapsed().as_secs_f32()
    );
    assert_eq!(fallbacks, 0, "MikkTSpace panicked or failed on filtered input");
    // The mutations must exercise both outcomes, or the test shows nothing.
    assert!(loaded > CASES / 20 && refused > CASES / 4, "{loaded} loaded, {refused} refused");
    let _ = std::fs::remove_dir_all(&root);
}
