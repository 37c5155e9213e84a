//! The replay's binary data: readings as 16-bit millimetres, typed arrays
//! in little-endian bytes, byte planes, zlib and base64.

/// A stored reading for "nothing seen" (`+∞` or at least the beam's range).
pub const READING_NOTHING: u16 = u16::MAX;
/// A stored reading for a faulty one (NaN, negative, `−∞`).
pub const READING_FAULT: u16 = u16::MAX - 1;
/// The largest stored distance `[mm]`; longer readings are clamped to it.
const READING_MAX: u16 = u16::MAX - 2;

/// A reading `d` `[m]` of a beam reaching `range` `[m]`, rounded to the
/// millimetre (so within 0.5 mm), or [`READING_NOTHING`] /
/// [`READING_FAULT`].
pub fn reading_to_mm(d: f64, range: f64) -> u16 {
    if d.is_nan() || d < 0.0 {
        READING_FAULT
    } else if d >= range {
        READING_NOTHING
    } else {
        (d * 1000.0).round().min(f64::from(READING_MAX)) as u16
    }
}

/// The reading `[m]` stored as `mm`: `+∞` for [`READING_NOTHING`], NaN for
/// [`READING_FAULT`].
pub fn reading_from_mm(mm: u16) -> f64 {
    match mm {
        READING_NOTHING => f64::INFINITY,
        READING_FAULT => f64::NAN,
        v => f64::from(v) * 1e-3,
    }
}

/// How a stored array's bytes were rearranged before compression.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Filter {
    /// As they are.
    Plain,
    /// Byte planes: the k-th byte of every element, then the next k.
    Planes,
    /// u16 only: each value minus the one before it (wrapping; the first
    /// as it is), then byte planes.
    DeltaPlanes,
}

impl Filter {
    pub(super) fn word(self) -> &'static str {
        match self {
            Filter::Plain => "plain",
            Filter::Planes => "planes",
            Filter::DeltaPlanes => "delta-planes",
        }
    }
}

/// Little-endian bytes of `f64`s.
pub(super) fn f64_bytes(values: &[f64]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// Little-endian bytes of `f32`s.
pub(super) fn f32_bytes(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// Little-endian bytes of `u16`s.
pub(super) fn u16_bytes(values: &[u16]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// `bytes` (elements of `size` bytes) as byte planes.
pub(super) fn planes(bytes: &[u8], size: usize) -> Vec<u8> {
    let n = bytes.len() / size;
    let mut out = vec![0; bytes.len()];
    for (i, element) in bytes.chunks_exact(size).enumerate() {
        for (k, &b) in element.iter().enumerate() {
            out[k * n + i] = b;
        }
    }
    out
}

/// Each value minus the one before it (wrapping; the first as it is).
pub(super) fn delta(values: &[u16]) -> Vec<u16> {
    let mut out = values.to_vec();
    for i in 1..values.len() {
        out[i] = values[i].wrapping_sub(values[i - 1]);
    }
    out
}

/// The zlib stream (RFC 1950) of `bytes`, as `DecompressionStream("deflate")`
/// reads it.
pub(super) fn zlib(bytes: &[u8]) -> Vec<u8> {
    miniz_oxide::deflate::compress_to_vec_zlib(bytes, 9)
}

/// Standard base64 with padding.
pub(super) fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let v = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[((v >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_known_strings() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
    }

    #[test]
    fn readings_round_to_the_millimetre() {
        assert_eq!(reading_to_mm(1.2344, 10.0), 1234);
        assert_eq!(reading_to_mm(1.2346, 10.0), 1235);
        assert_eq!(reading_to_mm(10.0, 10.0), READING_NOTHING);
        assert_eq!(reading_to_mm(f64::INFINITY, 10.0), READING_NOTHING);
        assert_eq!(reading_to_mm(f64::NAN, 10.0), READING_FAULT);
        assert_eq!(reading_to_mm(-0.1, 10.0), READING_FAULT);
        assert_eq!(reading_to_mm(100.0, 200.0), READING_MAX);
        assert_eq!(reading_from_mm(1234), 1.234);
        assert!(reading_from_mm(READING_FAULT).is_nan());
    }

    #[test]
    fn planes_and_deltas_rearrange() {
        assert_eq!(planes(&[1, 2, 3, 4, 5, 6], 2), vec![1, 3, 5, 2, 4, 6]);
        assert_eq!(delta(&[5, 7, 6, 0]), vec![5, 2, 65535, 65530]);
    }
}
