//! Errors in reading a scene.

use std::path::PathBuf;

use super::SceneOrigin;

/// A scene that could not be read, or that is invalid.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// Neither a file nor a built-in scene has that name.
    #[error("no scene file or built-in scene named `{name}` (built-in scenes: {})", builtins.join(", "))]
    NotFound {
        /// What was asked for.
        name: String,
        /// The built-in names.
        builtins: Vec<&'static str>,
    },
    /// The file could not be read.
    #[error("reading scene file `{}`: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A `--set KEY=VALUE` could not be applied.
    #[error("{origin}: {message}")]
    Override {
        /// Where the scene came from.
        origin: String,
        /// What was wrong.
        message: String,
    },
    /// The text is not a valid scene.
    #[error(
        "{origin}, line {line}, column {column}{}: {message}\n{line:>5} | {excerpt}",
        key_part(key)
    )]
    Invalid {
        /// Where the scene came from.
        origin: String,
        /// Dotted key of the faulty value (`ice.classes[2].probability`), empty when the
        /// syntax itself is wrong.
        key: String,
        /// 1-based line of the faulty value.
        line: usize,
        /// 1-based column of the faulty value.
        column: usize,
        /// What was wrong and what was expected.
        message: String,
        /// The text of that line.
        excerpt: String,
    },
}

fn key_part(key: &str) -> String {
    if key.is_empty() || key == "." {
        String::new()
    } else {
        format!(", key `{key}`")
    }
}

impl SceneError {
    pub(super) fn invalid(
        origin: &SceneOrigin,
        source: &str,
        key: String,
        span: Option<std::ops::Range<usize>>,
        message: String,
    ) -> Self {
        let offset = span.map(|s| s.start.min(source.len())).unwrap_or(0);
        let before = &source[..offset];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
        let column = source[line_start..offset].chars().count() + 1;
        let excerpt = source[line_start..]
            .lines()
            .next()
            .unwrap_or("")
            .trim_end()
            .to_owned();
        SceneError::Invalid {
            origin: origin.to_string(),
            key,
            line,
            column,
            message: message.trim_end().to_owned(),
            excerpt,
        }
    }
}
