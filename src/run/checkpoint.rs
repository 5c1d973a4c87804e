//! Checkpoints of a speed, for a restart, and the log of the frames written.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::speed::SpeedRunner;
use super::speed_record::Progress;
use crate::dem::floes::FloeSimState;
use crate::math::Real;
use crate::{Error, Result};

/// The format of the floe state in a checkpoint, raised whenever it changes: 2 since the
/// state is derived from the floe engine's stores (format 1, unnumbered, cannot be resumed);
/// 3 since it keeps the count of frozen floes found within the hull's reach; 4 since the
/// stage seconds hold their parts (the format is positional: an older state cannot be read).
pub const CHECKPOINT_FORMAT: u32 = 4;

/// What a checkpoint records as its writer: the packice version and the checkpoint format
/// (a restart needs both the same).
pub(crate) fn checkpoint_writer() -> String {
    format!(
        "{} (checkpoint format {CHECKPOINT_FORMAT})",
        env!("CARGO_PKG_VERSION")
    )
}

/// A speed's state at a coupling boundary, for a restart.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SpeedCheckpoint {
    /// The packice that wrote it and the checkpoint format (a restart needs the same; see
    /// [`CHECKPOINT_FORMAT`]).
    pub packice_version: String,
    /// Ship speed, m/s.
    pub speed_mps: Real,
    /// DEM steps of the whole speed.
    pub total_steps: usize,
    /// The floes.
    pub sim: FloeSimState,
    /// The loop and the ship.
    pub progress: Progress,
    /// The frames written so far (kept for the caller that writes them).
    pub frames: FrameLog,
}

/// The frames a run has written: how many, when the next is due, and the `.pvd` entries.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct FrameLog {
    /// Frames written.
    pub written: usize,
    /// Simulated time of the next frame, s.
    pub next_s: Real,
    /// The collection so far.
    pub entries: Vec<FrameEntry>,
}

/// One frame file written: its time, its part and its file name, as a `.pvd` collection lists
/// it ([`crate::output::vtk::write_pvd`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameEntry {
    /// Simulated time, s.
    pub time_s: Real,
    /// Part (0: floes, 1: hull).
    pub part: u32,
    /// File name relative to the `.pvd`.
    pub file: String,
}

impl SpeedCheckpoint {
    /// Writes the checkpoint to `path` (through a temporary file, so that an interrupted
    /// write never replaces a good checkpoint).
    pub fn write(&self, path: &std::path::Path) -> Result<()> {
        write_postcard(self, path)
    }

    /// Reads a checkpoint written by [`Self::write`].
    pub fn read(path: &std::path::Path) -> Result<Self> {
        read_postcard(path, &checkpoint_writer())
    }
}

/// Writes `value` to `path` as postcard, through a temporary file (an interrupted write never
/// replaces a good file).
pub(crate) fn write_postcard<T: Serialize>(value: &T, path: &std::path::Path) -> Result<()> {
    let bytes = postcard::to_stdvec(value)
        .map_err(|e| Error::Setup(format!("encoding the checkpoint: {e}")))?;
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, bytes).map_err(|e| Error::io("writing", &tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io("writing", path, e))
}

/// Reads a checkpoint whose first field is its writer (`writer` for this packice): one of
/// another packice or format is refused naming both writers.
pub(crate) fn read_postcard<T: serde::de::DeserializeOwned>(
    path: &std::path::Path,
    writer: &str,
) -> Result<T> {
    let bytes = std::fs::read(path).map_err(|e| Error::io("reading", path, e))?;
    postcard::from_bytes(&bytes).map_err(|e| {
        // A checkpoint of another packice or format: its writer, the first field, says.
        let found = postcard::take_from_bytes::<String>(&bytes)
            .ok()
            .map(|(w, _)| w)
            .filter(|w| w.len() < 96 && w.starts_with(|c: char| c.is_ascii_digit()));
        match found {
            Some(w) if w != writer => Error::Setup(format!(
                "`{}` was written by packice {w}, this is {writer}: it cannot be resumed",
                path.display(),
            )),
            _ => Error::Setup(format!(
                "`{}` is not a packice checkpoint: {e}",
                path.display()
            )),
        }
    })
}

impl SpeedRunner {
    /// What a restart needs to continue this speed bit for bit (the wall time so far
    /// included).
    pub fn checkpoint(&self) -> SpeedCheckpoint {
        let mut progress = self.progress.clone();
        progress.wall_before_s = self.wall_s();
        SpeedCheckpoint {
            packice_version: checkpoint_writer(),
            speed_mps: self.speed_mps,
            total_steps: self.steps,
            sim: self.sim.save_state(),
            progress,
            frames: FrameLog::default(),
        }
    }

    /// Continues from `checkpoint`, which must be of this speed and set-up.
    pub fn restore(&mut self, checkpoint: SpeedCheckpoint) -> Result<()> {
        if checkpoint.packice_version != checkpoint_writer() {
            return Err(Error::Setup(format!(
                "the checkpoint was written by packice {}, this is {}",
                checkpoint.packice_version,
                checkpoint_writer()
            )));
        }
        if checkpoint.speed_mps != self.speed_mps || checkpoint.total_steps != self.steps {
            return Err(Error::Setup(format!(
                "the checkpoint is of {} m/s over {} steps, not {} m/s over {}",
                checkpoint.speed_mps, checkpoint.total_steps, self.speed_mps, self.steps
            )));
        }
        self.sim
            .restore_state(checkpoint.sim)
            .map_err(|e| Error::Setup(format!("checkpoint: {e}")))?;
        self.progress = checkpoint.progress;
        self.started = Instant::now();
        Ok(())
    }
}
