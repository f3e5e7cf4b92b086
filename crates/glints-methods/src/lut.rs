//! The precomputed-data file format (`glints lut <id>` writes it; docs/lut-format.md).
//!
//! Little-endian: magic `GLINTLUT`, u32 version (1), u32 width, u32 height, u32 layers,
//! u32 format (0 Rgba32Float, 1 R32Float, 2 Rgba32Uint), u32 shape (0 D2, 1 D2Array, 2 D3),
//! u64 seed, u32 name length + UTF-8 method id, u32 length + UTF-8 resource name, then the
//! texels (row-major, layer after layer), then a u64 FNV-1a hash of the texels, so a
//! truncated or corrupt file is detected and reported with the command that regenerates it.

use crate::registry::{LutData, LutFormat, LutShape};

const MAGIC: &[u8; 8] = b"GLINTLUT";
const VERSION: u32 = 1;

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

pub fn encode(method: &str, resource: &str, seed: u64, d: &LutData) -> Vec<u8> {
    let mut v = Vec::with_capacity(d.bytes.len() + 96);
    v.extend_from_slice(MAGIC);
    for x in [VERSION, d.width, d.height, d.layers, d.format as u32, d.shape as u32] {
        v.extend_from_slice(&x.to_le_bytes());
    }
    v.extend_from_slice(&seed.to_le_bytes());
    for s in [method, resource] {
        v.extend_from_slice(&(s.len() as u32).to_le_bytes());
        v.extend_from_slice(s.as_bytes());
    }
    v.extend_from_slice(&d.bytes);
    v.extend_from_slice(&fnv1a(&d.bytes).to_le_bytes());
    v
}

/// A decoded file: which method and resource, its seed, its data.
#[derive(Debug, Clone, PartialEq)]
pub struct LutFile {
    pub method: String,
    pub resource: String,
    pub seed: u64,
    pub data: LutData,
}

/// Decodes a file; the error says what is wrong (the caller adds the file name and the fix).
pub fn decode(bytes: &[u8]) -> Result<LutFile, String> {
    let mut at = 0usize;
    let mut take = |n: usize| -> Result<&[u8], String> {
        let s = bytes.get(at..at + n).ok_or_else(|| format!("truncated at byte {at} (file has {} bytes)", bytes.len()))?;
        at += n;
        Ok(s)
    };
    if take(8)? != MAGIC {
        return Err("not a glints LUT file (bad magic)".into());
    }
    let mut u32s = [0u32; 6];
    for x in &mut u32s {
        *x = u32::from_le_bytes(take(4)?.try_into().unwrap());
    }
    let [version, width, height, layers, format, shape] = u32s;
    if version != VERSION {
        return Err(format!("version {version}, this program reads version {VERSION}"));
    }
    let format = match format {
        0 => LutFormat::Rgba32Float,
        1 => LutFormat::R32Float,
        2 => LutFormat::Rgba32Uint,
        f => return Err(format!("unknown texel format {f}")),
    };
    let shape = match shape {
        0 => LutShape::D2,
        1 => LutShape::D2Array,
        2 => LutShape::D3,
        s => return Err(format!("unknown shape {s}")),
    };
    let seed = u64::from_le_bytes(take(8)?.try_into().unwrap());
    let mut names = Vec::new();
    for _ in 0..2 {
        let n = u32::from_le_bytes(take(4)?.try_into().unwrap()) as usize;
        if n > 256 {
            return Err("corrupt header (name too long)".into());
        }
        names.push(String::from_utf8(take(n)?.to_vec()).map_err(|_| "corrupt header (name not UTF-8)".to_string())?);
    }
    let size = (width as usize).checked_mul(height as usize).and_then(|x| x.checked_mul(layers as usize)).and_then(|x| x.checked_mul(format.bytes_per_texel())).ok_or("corrupt header (size overflows)")?;
    let texels = take(size)?.to_vec();
    let hash = u64::from_le_bytes(take(8)?.try_into().unwrap());
    if hash != fnv1a(&texels) {
        return Err("corrupt data (checksum mismatch)".into());
    }
    if at != bytes.len() {
        return Err(format!("{} unexpected bytes after the data", bytes.len() - at));
    }
    let resource = names.pop().unwrap();
    let method = names.pop().unwrap();
    Ok(LutFile { method, resource, seed, data: LutData { width, height, layers, format, shape, bytes: texels } })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> LutData {
        LutData { width: 3, height: 2, layers: 2, format: LutFormat::R32Float, shape: LutShape::D2Array, bytes: (0..48u8).collect() }
    }

    #[test]
    fn round_trip() {
        let b = encode("m", "r", 42, &sample());
        let f = decode(&b).unwrap();
        assert_eq!((f.method.as_str(), f.resource.as_str(), f.seed), ("m", "r", 42));
        assert_eq!(f.data, sample());
    }

    #[test]
    fn truncation_and_corruption_are_reported() {
        let b = encode("m", "r", 42, &sample());
        for cut in [0, 5, 20, b.len() - 9, b.len() - 1] {
            let e = decode(&b[..cut]).unwrap_err();
            assert!(e.contains("truncated") || e.contains("magic"), "cut {cut}: {e}");
        }
        let mut c = b.clone();
        let n = c.len();
        c[n - 20] ^= 1;
        assert!(decode(&c).unwrap_err().contains("checksum"));
        let mut v = b.clone();
        v[8] = 9;
        assert!(decode(&v).unwrap_err().contains("version"));
    }
}
