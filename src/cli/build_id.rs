//! Which build of packice is running: its version and a digest of its own executable. A
//! study keeps it with each saved run, so that a run made by another build (other physics,
//! perhaps) is not mixed into a table silently.

use std::sync::OnceLock;

/// What [`this_build`] says where the executable cannot be read.
const UNREADABLE: &str = "unreadable";

/// "packice VERSION, executable DIGEST" (the digest: FNV-1a, 64 bits, of the file's bytes,
/// read through `/proc/self/exe` where there is one, so that a rebuild after the start does
/// not change it; "unreadable" where the executable cannot be read).
pub fn this_build() -> &'static str {
    static BUILD: OnceLock<String> = OnceLock::new();
    BUILD.get_or_init(|| {
        let bytes = std::fs::read("/proc/self/exe")
            .or_else(|_| std::env::current_exe().and_then(std::fs::read));
        let digest =
            bytes.map_or_else(|_| UNREADABLE.to_owned(), |b| format!("{:016x}", fnv1a(&b)));
        format!("packice {}, executable {digest}", env!("CARGO_PKG_VERSION"))
    })
}

/// Whether a run saved with `build` was made by this build (never where either executable
/// was unreadable: then nothing says they are the same).
pub fn same_build(build: &str) -> bool {
    build == this_build() && !build.ends_with(UNREADABLE)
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

    #[test]
    fn an_unreadable_executable_matches_no_saved_run() {
        assert!(same_build(this_build()) || this_build().ends_with(UNREADABLE));
        assert!(!same_build("packice 0.1.0, executable unreadable"));
    }
}
