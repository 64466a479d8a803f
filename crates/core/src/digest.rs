//! FNV-1a (64 bit) fingerprints: of numbers, how files record which grasps or demonstrations
//! they were made from, so that a rerun can tell whether its inputs changed; of bytes, the
//! per-object and per-key seeds.

const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const PRIME: u64 = 0x0000_0100_0000_01b3;

/// FNV-1a over the little-endian bytes of each value's bits, in order.
pub fn fnv1a_f64(values: impl IntoIterator<Item = f64>) -> u64 {
    values
        .into_iter()
        .fold(OFFSET, |h, v| eat(h, &v.to_bits().to_le_bytes()))
}

/// FNV-1a over `bytes` (the seeds derived from object ids and keys).
pub fn fnv1a_bytes(bytes: &[u8]) -> u64 {
    eat(OFFSET, bytes)
}

fn eat(mut h: u64, bytes: &[u8]) -> u64 {
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(PRIME);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_fnv1a_by_definition_and_sees_every_bit() {
        // FNV-1a 64 of no bytes is the offset basis; of the eight zero bytes of 0.0, the value
        // a direct Python loop over the definition gives.
        assert_eq!(fnv1a_f64([]), OFFSET);
        assert_eq!(fnv1a_f64([0.0]), 0xa8c7_f832_281a_39c5);
        assert_ne!(fnv1a_f64([0.0]), fnv1a_f64([-0.0]));
        assert_ne!(fnv1a_f64([1.0, 2.0]), fnv1a_f64([2.0, 1.0]));
        // The published FNV-1a 64 test vector of "a", and the bytes of 0.0 as bytes.
        assert_eq!(fnv1a_bytes(b""), OFFSET);
        assert_eq!(fnv1a_bytes(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a_bytes(&[0; 8]), fnv1a_f64([0.0]));
    }
}
