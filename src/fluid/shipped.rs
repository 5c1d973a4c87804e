//! The flow recordings shipped with packice, embedded in the binary so that a build with no
//! OpenFOAM replays the CFD's water: the coarse level's open-water flow around the paper's
//! hull (the ship of `quick` and `paper-c60`) at its four speeds, recorded by `packice serve`
//! coupled to `foam_case/Allrun` (how, and what they hold: docs/coupled.md, "The shipped
//! recordings"). A scene uses them with `[flow] model = "recorded"` and no `path`.

use super::sampled::Recording;
use crate::error::Result;

/// Where the shipped recordings live in the source tree, for messages.
pub const SHIPPED_FOLDER: &str = "assets/flows/coarse";

/// One shipped recording: its file name and its JSON text.
struct Shipped {
    file: &'static str,
    text: &'static str,
}

const SHIPPED: &[Shipped] = &[
    Shipped {
        file: "flow_U0.537.json",
        text: include_str!("../../assets/flows/coarse/flow_U0.537.json"),
    },
    Shipped {
        file: "flow_U0.690.json",
        text: include_str!("../../assets/flows/coarse/flow_U0.690.json"),
    },
    Shipped {
        file: "flow_U0.997.json",
        text: include_str!("../../assets/flows/coarse/flow_U0.997.json"),
    },
    Shipped {
        file: "flow_U1.304.json",
        text: include_str!("../../assets/flows/coarse/flow_U1.304.json"),
    },
];

/// The shipped recordings, parsed and checked like a file's.
pub fn shipped_recordings() -> Result<Vec<Recording>> {
    SHIPPED
        .iter()
        .map(|s| Recording::parse(s.text, &format!("{SHIPPED_FOLDER}/{}", s.file)))
        .collect()
}

/// The shipped recordings' file names and texts, in name order.
pub fn shipped_texts() -> impl Iterator<Item = (&'static str, &'static str)> {
    SHIPPED.iter().map(|s| (s.file, s.text))
}
