//! The recorded flows' files: finding, reading and fingerprinting them.

use crate::digest::Fnv1a;
use crate::fluid::sampled::Recording;
use crate::math::Real;
use crate::scene::RecordingsSource;
use crate::{Error, Result};

/// The one of `recordings` made at `speed` (m/s, to 1e-9 of it), if there is one.
pub fn recording_at(recordings: &[Recording], speed: Real) -> Option<&Recording> {
    recordings
        .iter()
        .find(|r| (r.speed_mps - speed).abs() <= 1e-9 * speed)
}

/// Where a recorded flow's recordings come from, for messages: the path, or the shipped set.
pub fn recording_source(source: RecordingsSource) -> String {
    match source {
        RecordingsSource::Path(path) => format!("`{}`", path.display()),
        RecordingsSource::Shipped(set) => {
            format!("the shipped set \"{}\" ({})", set.name(), set.folder())
        }
    }
}

/// The recordings of a recorded flow: at a path (see [`read_recordings`]), or a shipped set.
pub fn load_recordings(source: RecordingsSource) -> Result<Vec<Recording>> {
    match source {
        RecordingsSource::Path(path) => read_recordings(path),
        RecordingsSource::Shipped(set) => set.recordings(),
    }
}

/// Fingerprints of the recordings [`load_recordings`] gives for `source` (FNV-1a over each
/// file's name and bytes, as 16 hex digits), each read once.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordingsFingerprints {
    /// The recording a run at the speed asked for replays: a saved result made with another
    /// recording at the same path is not taken for this one's, and recordings of other
    /// speeds added to a folder leave it alone. With no recording at the speed, `all`.
    pub at_speed: String,
    /// Every recording at the path: the key of the runs that studies saved before the key
    /// covered one speed's only.
    pub all: String,
}

/// The [`RecordingsFingerprints`] of `source` for a run at `speed` (m/s).
pub fn recordings_fingerprints(
    source: RecordingsSource,
    speed: Real,
) -> Result<RecordingsFingerprints> {
    let mut at_speed = Fnv1a::default();
    let mut all = Fnv1a::default();
    let mut found = false;
    for source in recording_sources(source)? {
        let recording = source.parse()?;
        if recording_at(std::slice::from_ref(&recording), speed).is_some() {
            source.hash_into(&mut at_speed);
            found = true;
        }
        source.hash_into(&mut all);
    }
    let all = all.hex();
    Ok(RecordingsFingerprints {
        at_speed: if found { at_speed.hex() } else { all.clone() },
        all,
    })
}

/// One recording's file as read: its name, where it is (for messages) and its bytes.
struct Source {
    file_name: String,
    origin: String,
    bytes: Vec<u8>,
}

impl Source {
    /// The recording, checked (gzip-compressed where the name ends in `.gz`).
    fn parse(&self) -> Result<Recording> {
        Recording::decode(&self.bytes, self.file_name.ends_with(".gz"), &self.origin)
    }

    /// Adds its name and bytes to `hash`.
    fn hash_into(&self, hash: &mut Fnv1a) {
        hash.write(self.file_name.as_bytes());
        hash.write(&self.bytes);
    }
}

/// The recordings' files for `source`: the file, the folder's recordings in name order, or
/// the shipped set's.
fn recording_sources(source: RecordingsSource) -> Result<Vec<Source>> {
    match source {
        RecordingsSource::Path(path) => recording_files(path)?
            .into_iter()
            .map(|file| {
                let bytes = std::fs::read(&file).map_err(|e| Error::io("reading", &file, e))?;
                Ok(Source {
                    file_name: file
                        .file_name()
                        .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
                    origin: format!("`{}`", file.display()),
                    bytes,
                })
            })
            .collect(),
        RecordingsSource::Shipped(set) => Ok(set
            .files_and_bytes()
            .map(|(file, bytes)| Source {
                file_name: file.to_string(),
                origin: format!("{}/{file}", set.folder()),
                bytes: bytes.to_vec(),
            })
            .collect()),
    }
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
    use crate::fluid::sampled::{FlowRecorder, RecordedHull};
    use crate::fluid::ship_grid::ShipGrid;
    use crate::scene::ShippedRecordings;

    /// An empty recording's JSON at `speed`.
    fn recording_text(speed: Real, scene: &str) -> String {
        let grid = ShipGrid::covering(0.0, 1.0, 0.0, 1.0, 0.5);
        let hull = RecordedHull {
            lpp_m: 1.0,
            beam_m: 0.2,
            draft_m: 0.05,
            length_m: 1.05,
            volume_m3: 0.008,
        };
        let r = FlowRecorder::new(grid).recording(scene, speed, 0.01, true, hull);
        serde_json::to_string(&r).unwrap()
    }

    #[test]
    fn a_recordings_fingerprint_follows_the_recording_at_its_speed_only() {
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str, text: &str| std::fs::write(dir.path().join(name), text).unwrap();
        let keys = |path: &std::path::Path, speed| {
            recordings_fingerprints(RecordingsSource::Path(path), speed).unwrap()
        };
        write("flow_U1.000.json", &recording_text(1.0, "a"));
        let alone = keys(dir.path(), 1.0);
        assert_eq!(alone.at_speed.len(), 16);
        // A folder of one recording: the key of the runs saved before is the same.
        assert_eq!(alone.all, alone.at_speed);
        write("flow_U2.000.json", &recording_text(2.0, "b"));
        write("notes.txt", "not a recording");
        // Another speed's recording added: the 1 m/s key stays, the whole folder's changes.
        let both = keys(dir.path(), 1.0);
        assert_eq!(both.at_speed, alone.at_speed);
        assert_ne!(both.all, alone.all);
        let two = keys(dir.path(), 2.0);
        assert_ne!(two.at_speed, alone.at_speed);
        assert_eq!(two.all, both.all);
        // Its own recording changed: the key changes, the other speed's stays.
        write("flow_U1.000.json", &recording_text(1.0, "c"));
        assert_ne!(keys(dir.path(), 1.0).at_speed, alone.at_speed);
        assert_eq!(keys(dir.path(), 2.0).at_speed, two.at_speed);
        // One file is keyed by its name and bytes as in its folder.
        let file = dir.path().join("flow_U2.000.json");
        assert_eq!(keys(&file, 2.0).at_speed, two.at_speed);
        // No recording at the speed: every one's.
        let none = keys(dir.path(), 3.0);
        assert_eq!(none.at_speed, none.all);
        let missing = dir.path().join("missing.json");
        assert!(recordings_fingerprints(RecordingsSource::Path(&missing), 1.0).is_err());
        // The shipped ones: one speed's differs from the whole set's, from another's and from
        // another set's at the same speed.
        let shipped =
            |set, speed| recordings_fingerprints(RecordingsSource::Shipped(set), speed).unwrap();
        let coarse = shipped(ShippedRecordings::Coarse, 1.304);
        assert_ne!(coarse.at_speed, coarse.all);
        assert_ne!(
            coarse.at_speed,
            shipped(ShippedRecordings::Coarse, 0.690).at_speed
        );
        assert_ne!(
            coarse.at_speed,
            shipped(ShippedRecordings::RefinedHeld, 1.304).at_speed
        );
    }
}
