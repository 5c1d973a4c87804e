//! The recorded flows' files: finding, reading and fingerprinting them.

use crate::digest::Fnv1a;
use crate::fluid::sampled::Recording;
use crate::fluid::shipped::{SHIPPED_FOLDER, shipped_recordings, shipped_texts};
use crate::math::Real;
use crate::{Error, Result};

/// The one of `recordings` made at `speed` (m/s, to 1e-9 of it), if there is one.
pub fn recording_at(recordings: &[Recording], speed: Real) -> Option<&Recording> {
    recordings
        .iter()
        .find(|r| (r.speed_mps - speed).abs() <= 1e-9 * speed)
}

/// Where a recorded flow's recordings come from, for messages: `path`, or the shipped ones.
pub fn recording_source(path: Option<&std::path::Path>) -> String {
    match path {
        Some(path) => format!("`{}`", path.display()),
        None => format!("the recordings shipped with packice ({SHIPPED_FOLDER})"),
    }
}

/// The recordings of a recorded flow: at `path` (see [`read_recordings`]), or the shipped
/// ones where there is none.
pub fn load_recordings(path: Option<&std::path::Path>) -> Result<Vec<Recording>> {
    match path {
        Some(path) => read_recordings(path),
        None => shipped_recordings(),
    }
}

/// A fingerprint of the recordings [`load_recordings`] reads for `path` (FNV-1a over their
/// names and bytes, as 16 hex digits): a saved result made with other recordings at the
/// same path is not taken for this one's.
pub fn recordings_fingerprint(path: Option<&std::path::Path>) -> Result<String> {
    let mut hash = Fnv1a::default();
    match path {
        Some(path) => {
            for file in recording_files(path)? {
                let bytes = std::fs::read(&file).map_err(|e| Error::io("reading", &file, e))?;
                hash.write(file.file_name().map_or(&[][..], |n| n.as_encoded_bytes()));
                hash.write(&bytes);
            }
        }
        None => {
            for (file, text) in shipped_texts() {
                hash.write(file.as_bytes());
                hash.write(text.as_bytes());
            }
        }
    }
    Ok(hash.hex())
}

/// The recording at `path`, or every `flow_U*.json` in the folder `path`.
fn read_recordings(path: &std::path::Path) -> Result<Vec<Recording>> {
    recording_files(path)?
        .iter()
        .map(|f| Recording::read(f))
        .collect()
}

/// The file `path`, or the `flow_U*.json` and `flow_U*.json.gz` files of the folder `path`
/// in name order.
fn recording_files(path: &std::path::Path) -> Result<Vec<std::path::PathBuf>> {
    if !path.is_dir() {
        return Ok(vec![path.to_path_buf()]);
    }
    let mut files: Vec<_> = std::fs::read_dir(path)
        .map_err(|e| Error::io("reading", path, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name().and_then(|n| n.to_str()).is_some_and(|n| {
                n.starts_with("flow_U") && (n.ends_with(".json") || n.ends_with(".json.gz"))
            })
        })
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(Error::Setup(format!(
            "the folder `{}` holds no flow recording (flow_U<speed>.json or .json.gz)",
            path.display()
        )));
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_recordings_fingerprint_changes_with_any_byte_and_ignores_other_files() {
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str, text: &str| std::fs::write(dir.path().join(name), text).unwrap();
        write("flow_U1.000.json", "{\"a\": 1}");
        write("flow_U2.000.json", "{\"b\": 2}");
        let first = recordings_fingerprint(Some(dir.path())).unwrap();
        assert_eq!(first.len(), 16);
        assert_eq!(recordings_fingerprint(Some(dir.path())).unwrap(), first);
        write("notes.txt", "not a recording");
        assert_eq!(recordings_fingerprint(Some(dir.path())).unwrap(), first);
        write("flow_U2.000.json", "{\"b\": 3}");
        assert_ne!(recordings_fingerprint(Some(dir.path())).unwrap(), first);
        // One file, and the shipped set, have their own.
        let one = recordings_fingerprint(Some(&dir.path().join("flow_U1.000.json"))).unwrap();
        assert_ne!(one, first);
        assert_ne!(recordings_fingerprint(None).unwrap(), first);
        assert!(recordings_fingerprint(Some(&dir.path().join("missing.json"))).is_err());
    }
}
