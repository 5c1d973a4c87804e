//! A 64-bit FNV-1a digest: the fingerprint of the files a saved result depends on (a study's
//! recordings, the executable that made a run). Not cryptographic: it tells files apart, it
//! does not guard against tampering.

/// 64-bit FNV-1a, fed in pieces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fnv1a(u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Fnv1a(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a {
    /// Feeds `bytes`.
    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }

    /// The digest of `bytes` alone.
    pub fn of(bytes: &[u8]) -> Self {
        let mut h = Fnv1a::default();
        h.write(bytes);
        h
    }

    /// The digest so far, as 16 hex digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn it_has_the_published_values_whether_fed_at_once_or_in_pieces() {
        // From the FNV reference test vectors.
        assert_eq!(Fnv1a::of(b"").0, 0xcbf2_9ce4_8422_2325);
        assert_eq!(Fnv1a::of(b"a").0, 0xaf63_dc4c_8601_ec8c);
        assert_eq!(Fnv1a::of(b"foobar").0, 0x8594_4171_f739_67e8);
        let mut h = Fnv1a::default();
        h.write(b"foo");
        h.write(b"bar");
        assert_eq!(h, Fnv1a::of(b"foobar"));
        assert_eq!(h.hex(), "85944171f73967e8");
    }
}
