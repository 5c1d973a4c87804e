//! The flow recordings shipped with packice, embedded in the binary so that a build with no
//! OpenFOAM replays the CFD's water: the open-water flow around the paper's hull (the ship of
//! `quick` and `paper-c60`), recorded by `packice serve` coupled to `foam_case/Allrun`, in two
//! sets (how, and what they hold: docs/coupled.md, "The shipped recordings" and "Mesh
//! levels"). A scene uses them with `[flow] model = "recorded"` and no `path`; `shipped`
//! names the set (`coarse` by default).

use super::sampled::Recording;
use crate::error::Result;
use crate::scene::ShippedRecordings;

/// One shipped recording: its file name and its bytes (JSON, gzipped where the name ends in
/// `.gz`).
struct Shipped {
    file: &'static str,
    bytes: &'static [u8],
}

/// A set's folder in the source tree and its files, embedded from there.
struct ShippedSet {
    folder: &'static str,
    files: &'static [Shipped],
}

/// The set in `assets/flows/<folder>`, from the files named (the folder is a literal, as
/// `include_bytes!` needs; a test ties it to the set's scene name).
macro_rules! shipped {
    ($folder:literal: $($file:literal),+ $(,)?) => {
        ShippedSet {
            folder: concat!("assets/flows/", $folder),
            files: &[$(Shipped {
                file: $file,
                bytes: include_bytes!(concat!("../../assets/flows/", $folder, "/", $file)),
            }),+],
        }
    };
}

const COARSE: ShippedSet = shipped!("coarse":
    "flow_U0.537.json", "flow_U0.690.json", "flow_U0.997.json", "flow_U1.304.json");

const REFINED_HELD: ShippedSet = shipped!("refined-held":
    "flow_U0.690.json.gz", "flow_U0.997.json.gz", "flow_U1.304.json.gz");

impl ShippedRecordings {
    fn set(self) -> &'static ShippedSet {
        match self {
            ShippedRecordings::Coarse => &COARSE,
            ShippedRecordings::RefinedHeld => &REFINED_HELD,
        }
    }

    /// Where the set lives in the source tree (`assets/flows/<name>`), for messages.
    pub fn folder(self) -> &'static str {
        self.set().folder
    }

    /// The set's recordings, parsed and checked like a file's.
    pub fn recordings(self) -> Result<Vec<Recording>> {
        self.set()
            .files
            .iter()
            .map(|s| {
                let origin = format!("{}/{}", self.folder(), s.file);
                Recording::decode(s.bytes, s.file.ends_with(".gz"), &origin)
            })
            .collect()
    }

    /// The set's file names and bytes, in name order.
    pub fn files_and_bytes(self) -> impl Iterator<Item = (&'static str, &'static [u8])> {
        self.set().files.iter().map(|s| (s.file, s.bytes))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_set_lives_in_the_folder_of_its_scene_name() {
        for set in ShippedRecordings::ALL {
            assert_eq!(set.folder(), format!("assets/flows/{}", set.name()));
        }
    }
}
