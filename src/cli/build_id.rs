//! Which build of packice is running: its version and a digest of its own executable. A
//! study keeps it with each saved run, so that a run made by another build (other physics,
//! perhaps) is not mixed into a table silently.

use std::sync::OnceLock;

/// "packice VERSION, executable DIGEST" (the digest: FNV-1a, 64 bits, of the file's bytes;
/// "unreadable" where the executable cannot be read).
pub fn this_build() -> &'static str {
    static BUILD: OnceLock<String> = OnceLock::new();
    BUILD.get_or_init(|| {
        let digest = std::env::current_exe().and_then(std::fs::read).map_or_else(
            |_| "unreadable".to_owned(),
            |bytes| format!("{:016x}", fnv1a(&bytes)),
        );
        format!("packice {}, executable {digest}", env!("CARGO_PKG_VERSION"))
    })
}

/// FNV-1a over `bytes`, 64 bits.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_has_its_published_values() {
        // From the FNV reference test vectors.
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x8594_4171_f739_67e8);
    }
}
