//! The library's error type. Every failure that bad input can cause is an [`Error`] with
//! enough context to fix the input; the hot paths of the simulation cannot fail.

use std::path::PathBuf;

use crate::ice_field::GenerationShortfall;
use crate::scene::SceneError;

/// Any error the packice library reports.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A scene file or built-in scene could not be read or is invalid.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The ice field generator could not place every floe the scene asks for.
    #[error(transparent)]
    Generation(#[from] GenerationShortfall),
    /// Reading or writing a file failed.
    #[error("{action} `{path}`: {source}")]
    Io {
        /// What was being done ("writing", "reading", ...).
        action: &'static str,
        /// The file concerned.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A simulation blew up (NaN or runaway; the message names the body, time and quantity).
    #[error("simulation stopped: {0}")]
    Blowup(String),
    /// A simulation cannot start as the scene asks (e.g. an unstable time step, with the
    /// limit it needs).
    #[error("cannot start: {0}")]
    Setup(String),
    /// Drawing a picture failed.
    #[error("drawing `{path}`: {message}")]
    Plot {
        /// The image file concerned.
        path: PathBuf,
        /// What the plotting backend said.
        message: String,
    },
}

impl Error {
    /// Wraps an I/O error with the file it concerns.
    pub fn io(action: &'static str, path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            action,
            path: path.into(),
            source,
        }
    }
}

/// Result with the library's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
