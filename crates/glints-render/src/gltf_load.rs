//! glTF 2.0 import: meshes (positions, normals, UVs, tangents — MikkTSpace where the file has
//! none), node transforms, and metallic-roughness materials: factors and the base colour,
//! metallic-roughness and normal textures (PNG or JPEG; embedded, data URIs or files).
//!
//! Hostile or broken files get a message naming the file and the part that is wrong, never a
//! panic, a hang, an unbounded read or a read outside the file's folder:
//! - every buffer, view and accessor range is checked (with overflow-checked arithmetic) against
//!   the bytes actually present, and every accessor's type against what its attribute allows,
//!   before anything is read;
//! - every float the loader keeps (POSITION, NORMAL, TEXCOORD_0, TANGENT, node transforms,
//!   material factors) is checked finite before any geometry code sees it, and positions and
//!   UVs are bounded ([`MAX_COORD`], [`MAX_UV`]);
//! - reads are bounded: the glTF/GLB file and each buffer by [`MAX_FILE_BYTES`] (a buffer file
//!   is read for exactly its declared `byteLength`; a longer file is fine, a shorter one is
//!   refused), an image file by [`MAX_IMAGE_BYTES`], data URIs by the same limits before they
//!   are decoded, decoded images by [`MAX_TEXTURE_SIZE`] per side;
//! - URIs (RFC 3986 references, percent-decoded as glTF requires) resolve only inside the glTF
//!   file's folder: absolute paths, `..` that leaves the folder and symbolic links that point
//!   out of it are refused, as are other schemes (`http:`, `file:` ...) by name and files that
//!   are not regular files (devices, fifos);
//! - MikkTSpace (the `mikktspace` crate) only ever sees finite, bounded, non-degenerate
//!   triangles (a copy of the index list without triangles of zero area in position or UV);
//!   a bounded per-triangle accumulation (Lengyel 2001) is the fallback frame.
//!
//! Not supported (reported, not silently dropped): textures on a UV set other than TEXCOORD_0,
//! KHR_texture_transform, occlusion and emissive textures, skins, morph targets, sparse
//! accessors, non-triangle primitives.

use crate::error::{Error, Result};
use crate::mesh::{Mesh, Vertex};
use crate::textures::{MaterialTextures, TexImage, Wrap};
use base64::Engine;
use glam::{Mat3A, Mat4, Vec2, Vec3};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A material of the file: its name and metallic-roughness factors.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfMaterial {
    pub name: String,
    pub base_color: [f32; 3],
    pub metallic: f32,
    /// Microfacet alpha = glTF (perceptual) roughness squared.
    pub alpha: f32,
    /// Its textures (None: factors only).
    pub textures: Option<Arc<MaterialTextures>>,
}

/// The largest texture side accepted (wgpu's default limit for 2D textures).
pub const MAX_TEXTURE_SIZE: u32 = 8192;

/// The largest |coordinate| of a position, in the mesh's space and in world space (metres).
/// At 1e7 m an f32 still resolves 1 m, and the products the geometry code forms (cross products,
/// 1e14, and their squared lengths, 1e28) stay far below f32's 3.4e38; a larger scene is almost
/// certainly broken data (or needs re-centring, which this bound asks for).
pub const MAX_COORD: f32 = 1e7;

/// The largest |u| or |v| of a TEXCOORD_0 value. Tiling UVs reach the hundreds; at 1e6 an f32
/// UV resolves only 1/16 of a tile, and the glint methods' cell indices (UV x up to 2^12 cells
/// per unit) stay below 2^32.
pub const MAX_UV: f32 = 1e6;

/// The largest glTF/GLB file and the largest declared buffer `byteLength` (1 GiB; the GPU
/// upload of such a mesh is already far beyond the scenes this renderer is for).
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// The largest encoded image (file or data URI) read for a texture: 256 MiB, which covers an
/// uncompressed-ish PNG of the largest accepted texture (8192² RGBA8 = 256 MiB).
pub const MAX_IMAGE_BYTES: u64 = 256 << 20;

/// One drawable: mesh index, world transform, material index (None = the default material).
#[derive(Clone, Debug)]
pub struct GltfObject {
    pub mesh: usize,
    pub transform: Mat4,
    pub material: Option<usize>,
}

#[derive(Clone, Debug, Default)]
pub struct GltfScene {
    pub meshes: Vec<Mesh>,
    /// Per mesh: whether its primitive has TEXCOORD_0 (false: its UVs are all 0, and UV-based
    /// glint methods fall back; see `Material::uv_less`).
    pub mesh_has_uv: Vec<bool>,
    pub objects: Vec<GltfObject>,
    pub materials: Vec<GltfMaterial>,
    /// What was in the file but is not used (textures, ...), for one notice to the user.
    pub ignored: Vec<String>,
}

/// Loads a `.gltf` or `.glb` file. A panic inside a dependency (the JSON, PNG or JPEG decoders,
/// MikkTSpace), which the checks here are meant to make impossible, is caught as the last line
/// of defence and becomes an error naming the file.
pub fn load(path: &Path) -> Result<GltfScene> {
    let mut opened = Vec::new();
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| load_traced(path, &mut opened))) {
        Ok(r) => r,
        Err(_) => Err(Error::new(format!(
            "glTF file {}: an internal error (a bug, please report it with the file) stopped its import; re-exporting it may help",
            path.display()
        ))),
    }
}

/// [`load`] without the panic guard, recording in `opened` every file it opens (the glTF file
/// first, canonical paths) — for the fuzz tests, which must see panics and check that nothing
/// outside the file's folder is read.
pub fn load_traced(path: &Path, opened: &mut Vec<PathBuf>) -> Result<GltfScene> {
    let name = path.display().to_string();
    let bytes = read_file(path, Bound::AtMost(MAX_FILE_BYTES), opened).map_err(|e| Error::new(format!("glTF file {name}: {e}; check the path")))?;
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    load_slice(&bytes, dir, &name, opened)
}

/// Loads glTF (JSON) or GLB bytes whose relative URIs resolve inside `dir`; `name` is what the
/// messages call the file. Unguarded like [`load_traced`] (the `cargo fuzz` target's entry).
pub fn load_slice(bytes: &[u8], dir: &Path, name: &str, opened: &mut Vec<PathBuf>) -> Result<GltfScene> {
    let err = |why: String| Error::new(format!("glTF file {name}: {why}"));
    check_glb_header(bytes).map_err(err)?;
    let gltf = parse(bytes).map_err(err)?;
    // Buffers: each holds exactly its declared byteLength.
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    for b in gltf.buffers() {
        let what = format!("buffer {}", b.index());
        let len = b.length() as u64;
        if len > MAX_FILE_BYTES {
            return Err(err(format!("{what} declares {len} bytes, more than the {MAX_FILE_BYTES} supported; split the mesh or check the file")));
        }
        let mut data = match b.source() {
            gltf::buffer::Source::Bin => gltf.blob.clone().ok_or_else(|| err(format!("{what} refers to the binary chunk, which the file lacks")))?,
            gltf::buffer::Source::Uri(uri) => read_uri(uri, dir, &what, Bound::Exactly(len), opened).map_err(err)?,
        };
        if (data.len() as u64) < len {
            return Err(err(format!("{what} has {} bytes but declares {len} (truncated?)", data.len())));
        }
        data.truncate(len as usize);
        buffers.push(data);
    }
    check_accessors(&gltf, &buffers).map_err(err)?;
    // The `gltf` crate's `Image::source` unwraps these (its validation does not check them).
    for (i, img) in gltf.as_json().images.iter().enumerate() {
        match (&img.buffer_view, &img.uri, &img.mime_type) {
            (Some(_), _, None) => return Err(err(format!("image {i} is in a buffer view but has no mimeType; add \"mimeType\": \"image/png\" (or image/jpeg)"))),
            (None, None, _) => return Err(err(format!("image {i} has neither a uri nor a bufferView; give it one"))),
            _ => {}
        }
    }
    let mut out = GltfScene::default();
    if gltf.extensions_used().any(|e| e == "KHR_texture_transform") {
        out.ignored.push("KHR_texture_transform (textures are read untransformed)".into());
    }
    if gltf.skins().len() > 0 {
        out.ignored.push("skins".into());
    }
    let mut images: Vec<Option<Arc<TexImage>>> = vec![None; gltf.textures().len()];
    for m in gltf.materials() {
        let pbr = m.pbr_metallic_roughness();
        let c = pbr.base_color_factor();
        let mname = m.name().map(str::to_string).unwrap_or_else(|| format!("material{}", m.index().unwrap_or(0)));
        // JSON has no NaN, but 1e39 parses as an f32 infinity (and clamp keeps a NaN).
        let factors = [c[0], c[1], c[2], c[3], pbr.metallic_factor(), pbr.roughness_factor()];
        if let Some(i) = factors.iter().position(|x| !x.is_finite()) {
            let which = ["baseColorFactor[0]", "baseColorFactor[1]", "baseColorFactor[2]", "baseColorFactor[3]", "metallicFactor", "roughnessFactor"][i];
            return Err(err(format!("material `{mname}`: {which} is {}, not a finite number; fix the material (factors are 0 to 1)", factors[i])));
        }
        let r = pbr.roughness_factor().clamp(0.0, 1.0);
        let mut tex = MaterialTextures { normal_scale: 1.0, ..Default::default() };
        let mut take = |what: &str, t: gltf::Texture, set: u32, ignored: &mut Vec<String>, opened: &mut Vec<PathBuf>| -> Result<Option<Arc<TexImage>>> {
            if set != 0 {
                ignored.push(format!("material `{mname}`: its {what} texture uses TEXCOORD_{set} (only TEXCOORD_0 is supported)"));
                return Ok(None);
            }
            let i = t.index();
            if images[i].is_none() {
                images[i] = Some(Arc::new(read_texture(&t, &buffers, dir, opened).map_err(|e| err(format!("material `{mname}`, {what} texture {i}: {e}")))?));
            }
            Ok(images[i].clone())
        };
        if let Some(info) = pbr.base_color_texture() {
            tex.base_color = take("base colour", info.texture(), info.tex_coord(), &mut out.ignored, opened)?;
        }
        if let Some(info) = pbr.metallic_roughness_texture() {
            tex.metallic_roughness = take("metallic-roughness", info.texture(), info.tex_coord(), &mut out.ignored, opened)?;
        }
        if let Some(n) = m.normal_texture() {
            tex.normal = take("normal", n.texture(), n.tex_coord(), &mut out.ignored, opened)?;
            tex.normal_scale = n.scale();
            if !tex.normal_scale.is_finite() {
                return Err(err(format!("material `{mname}`: normal texture scale {} is not a finite number", tex.normal_scale)));
            }
        }
        if m.occlusion_texture().is_some() || m.emissive_texture().is_some() {
            out.ignored.push(format!("material `{mname}`: occlusion / emissive textures"));
        }
        out.materials.push(GltfMaterial {
            name: mname,
            base_color: [c[0].clamp(0.0, 1.0), c[1].clamp(0.0, 1.0), c[2].clamp(0.0, 1.0)],
            metallic: pbr.metallic_factor().clamp(0.0, 1.0),
            alpha: (r * r).clamp(glints_methods::material::ALPHA_RANGE.0, 1.0),
            textures: (tex.flags() != 0).then(|| Arc::new(tex)),
        });
    }
    // Primitives become meshes: (mesh index, primitive index) -> our mesh index.
    let mut prim_mesh: Vec<Vec<(usize, Option<usize>)>> = Vec::new();
    for mesh in gltf.meshes() {
        let mut list = Vec::new();
        for prim in mesh.primitives() {
            if prim.mode() != gltf::mesh::Mode::Triangles {
                out.ignored.push(format!("mesh {} primitive {}: mode {:?} (only triangles are drawn)", mesh.index(), prim.index(), prim.mode()));
                continue;
            }
            let (m, has_uv) = read_primitive(&prim, &buffers, &mut out.ignored).map_err(|e| err(format!("mesh {} primitive {}: {e}", mesh.index(), prim.index())))?;
            list.push((out.meshes.len(), prim.material().index()));
            out.meshes.push(m);
            out.mesh_has_uv.push(has_uv);
        }
        prim_mesh.push(list);
    }
    // Nodes of the default scene (or the first), with world transforms. glTF nodes form trees:
    // a node reached twice (a cycle, or a node with two parents) is refused, which also bounds
    // the walk by the number of nodes.
    let scene = gltf.default_scene().or_else(|| gltf.scenes().next());
    let roots: Vec<gltf::Node> = match scene {
        Some(s) => s.nodes().collect(),
        None => gltf.nodes().collect(),
    };
    let mesh_bounds: Vec<(Vec3, Vec3)> = out.meshes.iter().map(bounds).collect();
    let mut seen = vec![false; gltf.nodes().len()];
    let mut stack: Vec<(gltf::Node, Mat4)> = roots.into_iter().map(|n| (n, Mat4::IDENTITY)).collect();
    while let Some((node, parent)) = stack.pop() {
        let ni = node.index();
        if std::mem::replace(&mut seen[ni], true) {
            return Err(err(format!("node {ni} is reached twice (a cycle, or two parents); glTF nodes must form trees")));
        }
        let local = node.transform().matrix();
        if let Some(k) = local.iter().flatten().position(|x| !x.is_finite()) {
            return Err(err(format!("node {ni}: its transform (matrix element {k}, or its translation/rotation/scale) is not finite; fix the node")));
        }
        let world = parent * Mat4::from_cols_array_2d(&local);
        if !world.is_finite() {
            return Err(err(format!("node {ni}: its world transform overflows (scales too large); fix the node transforms")));
        }
        if let Some(mesh) = node.mesh() {
            // The renderer needs the inverse transpose for normals: a singular node (zero scale,
            // which glTF allows for hiding) is left out with a note.
            let det = Mat3A::from_mat4(world).determinant();
            if !(det.abs() > 1e-30 && world.inverse().is_finite()) {
                out.ignored.push(format!("node {ni}: its transform is singular (a zero scale); its mesh is not drawn"));
            } else {
                for &(mi, mat) in &prim_mesh[mesh.index()] {
                    let (lo, hi) = mesh_bounds[mi];
                    let far = corners(lo, hi).map(|c| world.transform_point3(c).abs().max_element()).into_iter().fold(0.0f32, f32::max);
                    if far.is_nan() || far > MAX_COORD {
                        return Err(err(format!("node {ni}: its transform puts mesh {} primitive up to {far:e} m from the origin, beyond the ±{MAX_COORD:e} m supported; scale or re-centre the scene", mesh.index())));
                    }
                    out.objects.push(GltfObject { mesh: mi, transform: world, material: mat });
                }
            }
        }
        stack.extend(node.children().map(|c| (c, world)));
    }
    if out.objects.is_empty() {
        return Err(err("has no mesh to draw in its scene".into()));
    }
    Ok(out)
}

/// The smallest and largest corner of a mesh's positions (zero for an empty mesh).
fn bounds(m: &Mesh) -> (Vec3, Vec3) {
    let mut it = m.vertices.iter().map(|v| Vec3::from(v.position));
    let Some(first) = it.next() else { return (Vec3::ZERO, Vec3::ZERO) };
    it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p)))
}

fn corners(lo: Vec3, hi: Vec3) -> [Vec3; 8] {
    std::array::from_fn(|i| Vec3::new(if i & 1 == 0 { lo.x } else { hi.x }, if i & 2 == 0 { lo.y } else { hi.y }, if i & 4 == 0 { lo.z } else { hi.z }))
}

/// Parses and validates the JSON. `gltf::Gltf::from_slice` validates too, but its check of
/// POSITION's min/max indexes the accessor list with the attribute's index before checking it
/// (a panic on an index past the accessors), so that index is checked here first.
fn parse(bytes: &[u8]) -> std::result::Result<gltf::Gltf, String> {
    use gltf::json::validation::{Checked, Validate};
    let gltf = gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| format!("is malformed or truncated ({e})"))?;
    let root = gltf.as_json();
    for (mi, m) in root.meshes.iter().enumerate() {
        for (pi, p) in m.primitives.iter().enumerate() {
            if let Some(a) = p.attributes.get(&Checked::Valid(gltf::Semantic::Positions))
                && a.value() >= root.accessors.len()
            {
                return Err(format!("mesh {mi} primitive {pi}: POSITION names accessor {}, but the file has {}", a.value(), root.accessors.len()));
            }
        }
    }
    let mut errors = Vec::new();
    root.validate(root, gltf::json::Path::new, &mut |path, e| errors.push(format!("{}: {e}", path())));
    if let Some(first) = errors.first() {
        return Err(format!("is malformed ({first}{})", if errors.len() > 1 { format!(", and {} more problems", errors.len() - 1) } else { String::new() }));
    }
    Ok(gltf)
}

/// A GLB header the `gltf` crate can split without arithmetic surprises: 12 bytes, a total
/// length from 20 (header and one chunk header) to the bytes present, version 2.
fn check_glb_header(bytes: &[u8]) -> std::result::Result<(), String> {
    if !bytes.starts_with(b"glTF") {
        return Ok(());
    }
    if bytes.len() < 20 {
        return Err(format!("is a truncated GLB ({} bytes; a GLB has at least a 12-byte header and an 8-byte chunk header)", bytes.len()));
    }
    let word = |i: usize| u32::from_le_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    let (version, length) = (word(4), word(8) as usize);
    if version != 2 {
        return Err(format!("is a GLB of version {version}; only glTF 2.0 is supported"));
    }
    if length < 20 || length > bytes.len() {
        return Err(format!("is a GLB whose header declares {length} bytes, but it has {} (truncated?)", bytes.len()));
    }
    Ok(())
}

/// Every accessor inside its view and every view inside its buffer (overflow-checked), each
/// element no larger than its view's stride, and no sparse accessors (not supported).
fn check_accessors(gltf: &gltf::Gltf, buffers: &[Vec<u8>]) -> std::result::Result<(), String> {
    for view in gltf.views() {
        let blen = buffers.get(view.buffer().index()).map_or(0, |b| b.len());
        let end = view.offset().checked_add(view.length());
        if end.is_none_or(|e| e > blen) {
            return Err(format!("buffer view {} ends past byte {} of buffer {}, which has {blen}", view.index(), view.offset().saturating_add(view.length()), view.buffer().index()));
        }
    }
    for a in gltf.accessors() {
        if a.sparse().is_some() {
            return Err(format!("accessor {} is sparse, which is not supported; re-export without sparse accessors", a.index()));
        }
        let Some(view) = a.view() else {
            return Err(format!("accessor {} has no buffer view (sparse accessors are not supported)", a.index()));
        };
        let stride = view.stride().unwrap_or(a.size());
        if stride < a.size() {
            return Err(format!("accessor {}: its {}-byte elements do not fit buffer view {}'s stride of {stride} bytes", a.index(), a.size(), view.index()));
        }
        let need = if a.count() == 0 { Some(0) } else { (a.count() - 1).checked_mul(stride).and_then(|x| x.checked_add(a.offset())).and_then(|x| x.checked_add(a.size())) };
        if need.is_none_or(|n| n > view.length()) {
            return Err(format!("accessor {} needs {} bytes of buffer view {}, which has {}", a.index(), need.map_or("more than 2^64".into(), |n| n.to_string()), view.index(), view.length()));
        }
    }
    Ok(())
}

/// How much of a file to read.
#[derive(Clone, Copy, Debug)]
enum Bound {
    /// A buffer: exactly its declared byteLength (a longer file is fine, a shorter one is not).
    Exactly(u64),
    /// The glTF file or an image: the whole file, refused when larger than this.
    AtMost(u64),
}

/// Reads a regular file within `bound`, recording its canonical path in `opened` first. Devices,
/// fifos and folders are refused before they are opened (reading /dev/zero would never end).
fn read_file(p: &Path, bound: Bound, opened: &mut Vec<PathBuf>) -> std::result::Result<Vec<u8>, String> {
    let meta = std::fs::metadata(p).map_err(|e| format!("{} cannot be read ({e})", p.display()))?;
    if !meta.is_file() {
        return Err(format!("{} is not a regular file (a folder, device or fifo)", p.display()));
    }
    opened.push(p.canonicalize().unwrap_or_else(|_| p.to_path_buf()));
    let f = std::fs::File::open(p).map_err(|e| format!("{} cannot be read ({e})", p.display()))?;
    let limit = match bound {
        Bound::Exactly(n) => n,
        Bound::AtMost(n) => n + 1,
    };
    let mut data = Vec::with_capacity(meta.len().min(limit) as usize);
    f.take(limit).read_to_end(&mut data).map_err(|e| format!("{} cannot be read ({e})", p.display()))?;
    match bound {
        Bound::Exactly(n) if (data.len() as u64) < n => Err(format!("{} has {} bytes but the buffer declares {n} (truncated?)", p.display(), data.len())),
        Bound::AtMost(n) if data.len() as u64 > n => Err(format!("{} is larger than the {n} bytes supported", p.display())),
        _ => Ok(data),
    }
}

/// The bytes a buffer's or image's URI stands for: a base64 `data:` URI decoded, or a file
/// inside `dir` (see [`resolve_uri`]). `what` names the buffer or image in messages.
fn read_uri(uri: &str, dir: &Path, what: &str, bound: Bound, opened: &mut Vec<PathBuf>) -> std::result::Result<Vec<u8>, String> {
    // A data URI may hold more than a buffer's byteLength (the rest is unused, as for files).
    let max = match bound {
        Bound::Exactly(_) => MAX_FILE_BYTES,
        Bound::AtMost(n) => n,
    };
    if uri.get(..5).is_some_and(|s| s.eq_ignore_ascii_case("data:")) {
        let (_, b64) = uri[5..].split_once(";base64,").ok_or_else(|| format!("{what}: only base64 data URIs are supported"))?;
        // Decoded size before decoding: 3 bytes per 4 characters.
        let decoded = b64.len() as u64 / 4 * 3;
        if decoded > max.saturating_add(3) {
            return Err(format!("{what}: its data URI holds about {decoded} bytes, more than the {max} expected"));
        }
        return base64::engine::general_purpose::STANDARD.decode(b64).map_err(|e| format!("{what}: bad base64 data ({e})"));
    }
    let p = resolve_uri(uri, dir).map_err(|e| format!("{what}: {e}"))?;
    read_file(&p, bound, opened).map_err(|e| format!("{what}: file {e}; check that it sits beside the glTF file"))
}

/// Resolves a relative URI reference to a file inside `dir` (the glTF file's folder), as glTF
/// requires (RFC 3986: percent-encoded UTF-8, `/` separated). Refused: any scheme other than
/// `data:` (by name), absolute paths, a query or fragment, `..` that leaves the folder, and a
/// path whose symbolic links lead outside the folder (both canonicalized, then compared).
pub fn resolve_uri(uri: &str, dir: &Path) -> std::result::Result<PathBuf, String> {
    let fix = "put the file beside the glTF file (or in a folder below it) and use a relative path";
    // RFC 3986 §3.1: scheme = ALPHA *( ALPHA / DIGIT / "+" / "-" / "." ), then ':'.
    if let Some((scheme, _)) = uri.split_once(':') {
        let is_scheme = scheme.chars().next().is_some_and(|c| c.is_ascii_alphabetic()) && scheme.chars().all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c));
        if is_scheme && scheme.len() == 1 {
            return Err(format!("URI `{uri}` is an absolute (drive) path; {fix}"));
        }
        if is_scheme {
            return Err(format!("URI scheme `{scheme}` is not supported; {fix}"));
        }
    }
    if uri.contains(['?', '#']) {
        return Err(format!("URI `{uri}` has a query (?) or fragment (#), which names no file; percent-encode such characters in file names (%3F, %23)"));
    }
    let decoded = percent_decode(uri).ok_or_else(|| format!("URI `{uri}` has a bad percent escape or is not UTF-8 once decoded (a % must be followed by two hex digits)"))?;
    if decoded.contains('\0') {
        return Err(format!("URI `{uri}` contains a NUL character"));
    }
    if decoded.starts_with(['/', '\\']) {
        return Err(format!("URI `{uri}` is an absolute path; {fix}"));
    }
    // Lexically inside the folder: `..` may only undo a folder named before it.
    let mut parts: Vec<&str> = Vec::new();
    for c in decoded.split(['/', '\\']) {
        match c {
            "" | "." => {}
            ".." => {
                if parts.pop().is_none() {
                    return Err(format!("URI `{uri}` leaves the glTF file's folder (`..`); {fix}"));
                }
            }
            c => parts.push(c),
        }
    }
    if parts.is_empty() {
        return Err(format!("URI `{uri}` names no file"));
    }
    let p = parts.iter().fold(dir.to_path_buf(), |p, c| p.join(c));
    // Physically inside the folder: symbolic links resolved on both sides.
    let real_dir = dir.canonicalize().map_err(|e| format!("the glTF file's folder {} cannot be read ({e})", dir.display()))?;
    let real = p.canonicalize().map_err(|e| format!("file {} cannot be read ({e}); check that it sits beside the glTF file", p.display()))?;
    if !real.starts_with(&real_dir) {
        return Err(format!("URI `{uri}` resolves to {}, outside the glTF file's folder (through a symbolic link); {fix}", real.display()));
    }
    Ok(real)
}

/// RFC 3986 percent-decoding to UTF-8; None for a bad escape or bytes that are not UTF-8.
fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = |c: u8| (c as char).to_digit(16);
            let (h, l) = (hex(*b.get(i + 1)?)?, hex(*b.get(i + 2)?)?);
            out.push((h * 16 + l) as u8);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// Decodes a texture's image (PNG or JPEG) to RGBA8, with its sampler's wrap modes. The side
/// limit is enforced by the decoder before it allocates the pixels.
fn read_texture(t: &gltf::Texture, buffers: &[Vec<u8>], dir: &Path, opened: &mut Vec<PathBuf>) -> std::result::Result<TexImage, String> {
    let img = t.source();
    let what = format!("image {}", img.index());
    let bytes: Vec<u8> = match img.source() {
        gltf::image::Source::View { view, .. } => {
            let b = buffers.get(view.buffer().index()).ok_or_else(|| format!("{what} refers to a missing buffer"))?;
            let end = view.offset().checked_add(view.length()).filter(|&e| e <= b.len());
            let end = end.ok_or_else(|| format!("{what}: buffer view {} ends past the {}-byte buffer", view.index(), b.len()))?;
            b[view.offset()..end].to_vec()
        }
        gltf::image::Source::Uri { uri, .. } => read_uri(uri, dir, &what, Bound::AtMost(MAX_IMAGE_BYTES), opened)?,
    };
    let cannot = |e: &dyn std::fmt::Display| format!("{what} cannot be decoded ({e}); PNG and JPEG are supported, sides 1 to {MAX_TEXTURE_SIZE}");
    let mut reader = image::ImageReader::new(std::io::Cursor::new(&bytes)).with_guessed_format().map_err(|e| cannot(&e))?;
    if !matches!(reader.format(), Some(image::ImageFormat::Png | image::ImageFormat::Jpeg)) {
        return Err(cannot(&"not a PNG or JPEG file"));
    }
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_TEXTURE_SIZE);
    limits.max_image_height = Some(MAX_TEXTURE_SIZE);
    // Room for the largest accepted image at 16 bits per RGBA channel (512 MiB).
    limits.max_alloc = Some(4 * 2 * (MAX_TEXTURE_SIZE as u64).pow(2));
    reader.limits(limits);
    let decoded = reader.decode().map_err(|e| cannot(&e))?;
    let (w, h) = (decoded.width(), decoded.height());
    if w == 0 || h == 0 || w > MAX_TEXTURE_SIZE || h > MAX_TEXTURE_SIZE {
        return Err(format!("{what} is {w}x{h}; sides from 1 to {MAX_TEXTURE_SIZE} are supported (scale it down)"));
    }
    let wrap = |m: gltf::texture::WrappingMode| match m {
        gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
        gltf::texture::WrappingMode::MirroredRepeat => Wrap::Mirror,
        gltf::texture::WrappingMode::ClampToEdge => Wrap::Clamp,
    };
    let s = t.sampler();
    Ok(TexImage { width: w, height: h, rgba8: decoded.to_rgba8().into_raw(), wrap: [wrap(s.wrap_s()), wrap(s.wrap_t())] })
}

/// The accessor types glTF 2.0 (§3.7.2.1) allows for the attributes read here: the `gltf`
/// crate's readers assume them (and some end in `unreachable!` otherwise).
fn check_attribute(prim: &gltf::Primitive, sem: gltf::Semantic, label: &str) -> std::result::Result<(), String> {
    use gltf::accessor::{DataType as D, Dimensions as N};
    let Some(a) = prim.get(&sem) else { return Ok(()) };
    let (t, n, norm) = (a.data_type(), a.dimensions(), a.normalized());
    let ok = match sem {
        gltf::Semantic::Positions | gltf::Semantic::Normals => (t, n) == (D::F32, N::Vec3),
        gltf::Semantic::Tangents => (t, n) == (D::F32, N::Vec4),
        gltf::Semantic::TexCoords(_) => n == N::Vec2 && (t == D::F32 || (norm && matches!(t, D::U8 | D::U16))),
        _ => true,
    };
    if !ok {
        return Err(format!("{label} (accessor {}) is {t:?} {n:?}{}, which glTF does not allow for it", a.index(), if norm { " normalized" } else { "" }));
    }
    if a.count() == 0 {
        return Err(format!("{label} (accessor {}) has no elements", a.index()));
    }
    Ok(())
}

/// The first element of an attribute with a non-finite value, or with a value beyond `bound`.
fn check_floats<const K: usize>(v: &[[f32; K]], bound: f32, label: &str, accessor: Option<usize>, fix: &str) -> std::result::Result<(), String> {
    let Some(i) = v.iter().position(|e| e.iter().any(|x| x.is_nan() || x.abs() > bound)) else { return Ok(()) };
    let acc = accessor.map_or(String::new(), |a| format!(" (accessor {a})"));
    let why = if v[i].iter().all(|x| x.is_finite()) { format!("beyond ±{bound:e}") } else { "not finite".into() };
    Err(format!("{label}{acc} element {i} is {:?}, {why}; {fix}", v[i]))
}

fn read_primitive(prim: &gltf::Primitive, buffers: &[Vec<u8>], ignored: &mut Vec<String>) -> std::result::Result<(Mesh, bool), String> {
    let fix = "fix or re-export the mesh";
    for (sem, label) in [(gltf::Semantic::Positions, "POSITION"), (gltf::Semantic::Normals, "NORMAL"), (gltf::Semantic::Tangents, "TANGENT"), (gltf::Semantic::TexCoords(0), "TEXCOORD_0")] {
        check_attribute(prim, sem, label)?;
    }
    let acc = |s: gltf::Semantic| prim.get(&s).map(|a| a.index());
    if let Some(a) = prim.indices() {
        use gltf::accessor::{DataType as D, Dimensions as N};
        if a.dimensions() != N::Scalar || !matches!(a.data_type(), D::U8 | D::U16 | D::U32) {
            return Err(format!("indices (accessor {}) are {:?} {:?}; glTF allows unsigned 8, 16 or 32-bit scalars", a.index(), a.data_type(), a.dimensions()));
        }
    }
    let reader = prim.reader(|b| buffers.get(b.index()).map(|v| v.as_slice()));
    let positions: Vec<[f32; 3]> = reader.read_positions().ok_or("no POSITION attribute (or its data is missing)")?.collect();
    check_floats(&positions, MAX_COORD, "POSITION", acc(gltf::Semantic::Positions), &format!("{fix} (positions are metres, at most {MAX_COORD:e} from the origin)"))?;
    let positions: Vec<Vec3> = positions.into_iter().map(Vec3::from).collect();
    let n = positions.len();
    let indices: Vec<u32> = match reader.read_indices() {
        Some(i) => i.into_u32().collect(),
        None => (0..n as u32).collect(),
    };
    if !indices.len().is_multiple_of(3) {
        return Err(format!("{} indices is not a whole number of triangles", indices.len()));
    }
    if let Some(bad) = indices.iter().find(|&&i| i as usize >= n) {
        return Err(format!("index {bad} is past the {n} vertices"));
    }
    let has_uv = reader.read_tex_coords(0).is_some();
    let uvs: Vec<Vec2> = match reader.read_tex_coords(0) {
        Some(t) => {
            let uv: Vec<[f32; 2]> = t.into_f32().collect();
            check_floats(&uv, MAX_UV, "TEXCOORD_0", acc(gltf::Semantic::TexCoords(0)), fix)?;
            uv.into_iter().map(Vec2::from).collect()
        }
        None => {
            ignored.push("a primitive without TEXCOORD_0 (its UVs are 0: a UV-based glint method on it uses its UV-free mode or its smooth lobe; see docs/scene-format.md)".into());
            vec![Vec2::ZERO; n]
        }
    };
    let normals: Vec<Vec3> = match reader.read_normals() {
        Some(r) => {
            let nr: Vec<[f32; 3]> = r.collect();
            check_floats(&nr, f32::MAX, "NORMAL", acc(gltf::Semantic::Normals), fix)?;
            nr.into_iter().map(|v| unit_or_y(Vec3::from(v))).collect()
        }
        None => smooth_normals(&positions, &indices),
    };
    if uvs.len() != n || normals.len() != n {
        return Err("attributes have different vertex counts".into());
    }
    let tangents: Vec<[f32; 4]> = match reader.read_tangents() {
        Some(t) => {
            let t: Vec<[f32; 4]> = t.collect();
            check_floats(&t, f32::MAX, "TANGENT", acc(gltf::Semantic::Tangents), fix)?;
            if t.len() != n {
                return Err("attributes have different vertex counts".into());
            }
            t
        }
        None => tangents(&positions, &normals, &uvs, &indices),
    };
    let vertices = (0..n)
        .map(|i| {
            let nrm = normals[i];
            let mut t = Vec3::from_slice(&tangents[i][..3]);
            t -= nrm * nrm.dot(t);
            let t = if t.is_finite() && t.length_squared() > 1e-12 { t.normalize() } else { nrm.any_orthonormal_vector() };
            let w = if tangents[i][3] < 0.0 { -1.0 } else { 1.0 };
            Vertex { position: positions[i].into(), normal: nrm.into(), uv: uvs[i].into(), tangent: [t.x, t.y, t.z, w] }
        })
        .collect();
    Ok((Mesh { vertices, indices }, has_uv))
}

/// Area-weighted vertex normals (the glTF spec asks for flat normals when none are given;
/// smooth ones keep glints continuous across shared vertices, and flat faces stay flat).
fn smooth_normals(p: &[Vec3], idx: &[u32]) -> Vec<Vec3> {
    let mut n = vec![Vec3::ZERO; p.len()];
    for t in idx.chunks(3) {
        let (a, b, c) = (t[0] as usize, t[1] as usize, t[2] as usize);
        let f = (p[b] - p[a]).cross(p[c] - p[a]);
        for v in [a, b, c] {
            n[v] += f;
        }
    }
    n.into_iter().map(unit_or_y).collect()
}

/// `v` normalized, or +y where it has no direction. Scaled by its largest component first, so
/// that a tiny vector (whose squared length underflows, or is a denormal of few bits) still
/// normalizes to unit length.
fn unit_or_y(v: Vec3) -> Vec3 {
    let m = v.abs().max_element();
    if !(m > 0.0 && m.is_finite()) {
        return Vec3::Y;
    }
    (v / m).normalize_or(Vec3::Y)
}

/// Whether a triangle has a usable area both in position and in UV: the sine of its angle at
/// the first corner above 1e-6 in each (f32 resolves about 6e-8; below 1e-6 the tangent of a
/// triangle is rounding noise). Zero-length edges and repeated indices fail it.
pub fn triangle_is_proper(p: [Vec3; 3], uv: [Vec2; 3]) -> bool {
    let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
    let (d1, d2) = (uv[1] - uv[0], uv[2] - uv[0]);
    let (sp, su) = (e1.cross(e2).length(), d1.perp_dot(d2).abs());
    let (lp, lu) = (e1.length() * e2.length(), d1.length() * d2.length());
    sp.is_finite() && su.is_finite() && lp > 0.0 && lu > 0.0 && sp > 1e-6 * lp && su > 1e-6 * lu
}

/// The index list MikkTSpace is given: the triangles of `idx` that are [proper](triangle_is_proper),
/// with all indices inside `p`. `p`, `n` and `uv` must be finite (checked by the loader).
pub fn mikk_input(p: &[Vec3], uv: &[Vec2], idx: &[u32]) -> Vec<u32> {
    idx.chunks_exact(3)
        .filter(|t| {
            let i = [t[0] as usize, t[1] as usize, t[2] as usize];
            i.iter().all(|&k| k < p.len() && k < uv.len()) && triangle_is_proper(i.map(|k| p[k]), i.map(|k| uv[k]))
        })
        .flatten()
        .copied()
        .collect()
}

struct MikkInput<'a> {
    p: &'a [Vec3],
    n: &'a [Vec3],
    uv: &'a [Vec2],
    idx: &'a [u32],
    out: Vec<[f32; 4]>,
}

impl mikktspace::Geometry for MikkInput<'_> {
    fn num_faces(&self) -> usize {
        self.idx.len() / 3
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.p[self.idx[face * 3 + vert] as usize].into()
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.n[self.idx[face * 3 + vert] as usize].into()
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.uv[self.idx[face * 3 + vert] as usize].into()
    }
    fn set_tangent_encoded(&mut self, tangent: [f32; 4], face: usize, vert: usize) {
        // Indexed vertices shared by faces get the last face's tangent (MikkTSpace splits
        // vertices where tangents differ; for shared vertices they agree up to rounding).
        self.out[self.idx[face * 3 + vert] as usize] = tangent;
    }
}

/// Which tangent generator made a mesh's tangents (for tests).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TangentSource {
    /// MikkTSpace (Mikkelsen 2008), the glTF-specified way, on the proper triangles.
    Mikk,
    /// MikkTSpace, with this many vertices (its output not finite) from the accumulated frame.
    MikkPatched(usize),
    /// The bounded per-triangle accumulation for every vertex (MikkTSpace panicked or failed).
    Accumulated,
    /// No proper triangle (e.g. no UVs): every vertex gets a frame from its normal alone.
    None,
}

/// Tangents for a mesh without them: MikkTSpace on the proper triangles (see [`mikk_input`]),
/// the accumulated frame where it fails. Vertices of no proper triangle keep (1,0,0,1), which
/// the caller orthogonalizes against the normal (or replaces by any vector orthogonal to it).
pub fn tangents(p: &[Vec3], n: &[Vec3], uv: &[Vec2], idx: &[u32]) -> Vec<[f32; 4]> {
    tangents_with_source(p, n, uv, idx).0
}

pub fn tangents_with_source(p: &[Vec3], n: &[Vec3], uv: &[Vec2], idx: &[u32]) -> (Vec<[f32; 4]>, TangentSource) {
    let kept = mikk_input(p, uv, idx);
    let default = vec![[1.0, 0.0, 0.0, 1.0]; p.len()];
    if kept.is_empty() || n.len() != p.len() || uv.len() != p.len() || !p.iter().chain(n).all(|v| v.is_finite()) || !uv.iter().all(|v| v.is_finite()) {
        return (default, TangentSource::None);
    }
    let mut g = MikkInput { p, n, uv, idx: &kept, out: default };
    // Its inputs are finite, bounded and non-degenerate, which is what the crate's hang (NaN in
    // MergeVertsFast) and panics (infinities in its grid, index out of bounds) needed; the
    // unwind guard stays as the last line of defence, with the accumulated frame behind it.
    let ran = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| mikktspace::generate_tangents(&mut g)));
    if !matches!(ran, Ok(true)) {
        return (accumulated_tangents(p, n, uv, &kept), TangentSource::Accumulated);
    }
    // MikkTSpace normalizes without a check in places: where the UV gradient is parallel to the
    // normal (possible on finite input) a vertex gets a NaN tangent. Those vertices only take
    // the accumulated frame.
    let bad: Vec<usize> = (0..g.out.len()).filter(|&i| !g.out[i].iter().all(|x| x.is_finite())).collect();
    if bad.is_empty() {
        return (g.out, TangentSource::Mikk);
    }
    let acc = accumulated_tangents(p, n, uv, &kept);
    for &i in &bad {
        g.out[i] = acc[i];
    }
    (g.out, TangentSource::MikkPatched(bad.len()))
}

/// Per-vertex tangents by accumulating each triangle's UV-gradient frame (Lengyel, "Computing
/// Tangent Space Basis Vectors for an Arbitrary Mesh", 2001), Gram-Schmidt against the normal,
/// handedness from the bitangent: one pass over the triangles, no search, no recursion.
pub fn accumulated_tangents(p: &[Vec3], n: &[Vec3], uv: &[Vec2], idx: &[u32]) -> Vec<[f32; 4]> {
    let mut t = vec![Vec3::ZERO; p.len()];
    let mut b = vec![Vec3::ZERO; p.len()];
    for tri in idx.chunks_exact(3) {
        let i = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
        if i.iter().any(|&k| k >= p.len() || k >= uv.len()) {
            continue;
        }
        let (e1, e2) = (p[i[1]] - p[i[0]], p[i[2]] - p[i[0]]);
        let (d1, d2) = (uv[i[1]] - uv[i[0]], uv[i[2]] - uv[i[0]]);
        let det = d1.perp_dot(d2);
        if det.is_nan() || det == 0.0 {
            continue;
        }
        // T = (e1 d2.y - e2 d1.y) / det; multiplied by |det| instead (a weight by UV area),
        // which never divides by a small determinant.
        let (ft, fb) = ((e1 * d2.y - e2 * d1.y) * det.signum(), (e2 * d1.x - e1 * d2.x) * det.signum());
        if ft.is_finite() && fb.is_finite() {
            for k in i {
                t[k] += ft;
                b[k] += fb;
            }
        }
    }
    (0..p.len())
        .map(|k| {
            let nk = n.get(k).copied().unwrap_or(Vec3::Y);
            let tk = (t[k] - nk * nk.dot(t[k])).normalize_or(nk.any_orthonormal_vector());
            let w = if nk.cross(tk).dot(b[k]) < 0.0 { -1.0 } else { 1.0 };
            [tk.x, tk.y, tk.z, w]
        })
        .collect()
}

#[cfg(test)]
#[path = "gltf_load_tests.rs"]
mod tests;

#[cfg(test)]
#[path = "gltf_fuzz_tests.rs"]
mod fuzz_tests;
