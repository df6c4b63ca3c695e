//! The GLB container (glTF 2.0 §4): a 12-byte header (`glTF`, version 2, total length), a
//! JSON chunk padded with spaces to 4 bytes, and an optional BIN chunk padded with zeros.

use super::ImportError;
use super::error::FilePosition;

const MAGIC: u32 = 0x4654_6C67; // "glTF"
const CHUNK_JSON: u32 = 0x4E4F_534A; // "JSON"
const CHUNK_BIN: u32 = 0x004E_4942; // "BIN\0"

/// The bytes of a GLB file holding `json` and `bin`. `bin` may be empty (then no BIN chunk
/// is written).
#[must_use]
pub fn to_glb(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let pad = |n: usize| (4 - n % 4) % 4;
    let json_len = json.len() + pad(json.len());
    let bin_len = bin.len() + pad(bin.len());
    let total = 12 + 8 + json_len + if bin.is_empty() { 0 } else { 8 + bin_len };
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(&MAGIC.to_le_bytes());
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json_len as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
    out.extend_from_slice(json);
    out.resize(out.len() + pad(json.len()), b' ');
    if !bin.is_empty() {
        out.extend_from_slice(&(bin_len as u32).to_le_bytes());
        out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
        out.extend_from_slice(bin);
        out.resize(out.len() + pad(bin.len()), 0);
    }
    out
}

/// Whether `bytes` start with the GLB magic.
#[must_use]
pub fn is_glb(bytes: &[u8]) -> bool {
    bytes.get(..4) == Some(&MAGIC.to_le_bytes()[..])
}

fn bad(offset: usize, message: impl Into<String>) -> ImportError {
    ImportError::Malformed {
        format: "GLB",
        at: FilePosition::ByteOffset(offset),
        message: message.into(),
    }
}

fn u32_at(bytes: &[u8], offset: usize) -> Result<u32, ImportError> {
    bytes
        .get(offset..offset + 4)
        .and_then(|b| <[u8; 4]>::try_from(b).ok())
        .map(u32::from_le_bytes)
        .ok_or_else(|| bad(offset, "the file ends inside a header"))
}

/// Splits a GLB file into its JSON chunk and its BIN chunk (if any).
///
/// # Errors
/// [`ImportError::Malformed`] with the byte offset: wrong magic or version, a length that
/// does not match, a chunk running past the end, a first chunk that is not JSON.
pub fn from_glb(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), ImportError> {
    if u32_at(bytes, 0)? != MAGIC {
        return Err(bad(0, "not a GLB file (no `glTF` magic)"));
    }
    let version = u32_at(bytes, 4)?;
    if version != 2 {
        return Err(bad(
            4,
            format!("GLB version {version}; only version 2 is read"),
        ));
    }
    let length = u32_at(bytes, 8)? as usize;
    if length > bytes.len() {
        return Err(bad(
            8,
            format!(
                "the header says {length} bytes but the file has {}",
                bytes.len()
            ),
        ));
    }
    let bytes = &bytes[..length];
    let mut offset = 12;
    let mut json = None;
    let mut bin = None;
    while offset < bytes.len() {
        let len = u32_at(bytes, offset)? as usize;
        let kind = u32_at(bytes, offset + 4)?;
        let start = offset + 8;
        let data = start
            .checked_add(len)
            .and_then(|end| bytes.get(start..end))
            .ok_or_else(|| {
                bad(
                    offset,
                    format!("a chunk of {len} bytes runs past the end of the file"),
                )
            })?;
        match (kind, json.is_some()) {
            (CHUNK_JSON, false) => json = Some(data),
            (_, false) => return Err(bad(offset + 4, "the first chunk is not JSON")),
            (CHUNK_BIN, true) if bin.is_none() => bin = Some(data),
            _ => {} // Unknown chunks are skipped (glTF 2.0 §4.4.3).
        }
        offset = start + len;
    }
    let json = json.ok_or_else(|| bad(12, "no JSON chunk"))?;
    Ok((json, bin))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_with_padding() {
        let glb = to_glb(b"{\"a\":1}", &[1, 2, 3]);
        assert_eq!(glb.len() % 4, 0);
        let (json, bin) = from_glb(&glb).unwrap();
        assert_eq!(json, b"{\"a\":1} ");
        assert_eq!(bin.unwrap(), &[1, 2, 3, 0]);
    }

    #[test]
    fn truncations_are_errors() {
        let glb = to_glb(b"{}", &[9; 10]);
        for n in 0..glb.len() {
            assert!(from_glb(&glb[..n]).is_err(), "{n}");
        }
    }
}
