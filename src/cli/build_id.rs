//! Which build of packice is running: its version and a digest of its own executable. A
//! study keeps it with each saved run, so that a run made by another build (other physics,
//! perhaps) is not mixed into a table silently.

use std::sync::OnceLock;

use packice::digest::Fnv1a;

/// What [`this_build`] says where the executable cannot be read.
const UNREADABLE: &str = "unreadable";

/// "packice VERSION, executable DIGEST" (the digest: [`Fnv1a`] of the file's bytes,
/// read through `/proc/self/exe` where there is one, so that a rebuild after the start does
/// not change it; "unreadable" where the executable cannot be read).
pub fn this_build() -> &'static str {
    static BUILD: OnceLock<String> = OnceLock::new();
    BUILD.get_or_init(|| {
        let bytes = std::fs::read("/proc/self/exe")
            .or_else(|_| std::env::current_exe().and_then(std::fs::read));
        let digest = bytes.map_or_else(|_| UNREADABLE.to_owned(), |b| Fnv1a::of(&b).hex());
        format!("packice {}, executable {digest}", env!("CARGO_PKG_VERSION"))
    })
}

/// Whether a run saved with `build` was made by this build (never where either executable
/// was unreadable: then nothing says they are the same).
pub fn same_build(build: &str) -> bool {
    build == this_build() && !build.ends_with(UNREADABLE)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unreadable_executable_matches_no_saved_run() {
        assert!(same_build(this_build()) || this_build().ends_with(UNREADABLE));
        assert!(!same_build("packice 0.1.0, executable unreadable"));
    }
}
