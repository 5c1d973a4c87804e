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

/// The files of a set, at `assets/flows/<folder>` in the source tree.
macro_rules! shipped {
    ($folder:literal: $($file:literal),+ $(,)?) => {
        &[$(Shipped {
            file: $file,
            bytes: include_bytes!(concat!("../../assets/flows/", $folder, "/", $file)),
        }),+]
    };
}

const COARSE: &[Shipped] = shipped!("coarse":
    "flow_U0.537.json", "flow_U0.690.json", "flow_U0.997.json", "flow_U1.304.json");

const REFINED_HELD: &[Shipped] = shipped!("refined-held":
    "flow_U0.690.json.gz", "flow_U1.304.json.gz");

impl ShippedRecordings {
    /// Where the set lives in the source tree, for messages.
    pub fn folder(self) -> &'static str {
        match self {
            ShippedRecordings::Coarse => "assets/flows/coarse",
            ShippedRecordings::RefinedHeld => "assets/flows/refined-held",
        }
    }

    fn files(self) -> &'static [Shipped] {
        match self {
            ShippedRecordings::Coarse => COARSE,
            ShippedRecordings::RefinedHeld => REFINED_HELD,
        }
    }

    /// The set's recordings, parsed and checked like a file's.
    pub fn recordings(self) -> Result<Vec<Recording>> {
        self.files()
            .iter()
            .map(|s| {
                let origin = format!("{}/{}", self.folder(), s.file);
                Recording::decode(s.bytes, s.file.ends_with(".gz"), &origin)
            })
            .collect()
    }

    /// The set's file names and bytes, in name order.
    pub fn files_and_bytes(self) -> impl Iterator<Item = (&'static str, &'static [u8])> {
        self.files().iter().map(|s| (s.file, s.bytes))
    }
}
