//! Scenes: typed, versioned TOML files (see `docs/scenes.md`).
//!
//! A scene is read in three steps, each of which can refuse it with the origin (file or
//! built-in name), the line and column, the dotted key and what was expected:
//! 1. TOML syntax;
//! 2. types and ranges, while deserialising into [`Scene`] (unknown keys are refused);
//! 3. rules that involve several keys (`validate`), such as probabilities that sum to 1.

mod bounded;
mod builtin;
mod config;
mod error;
mod flow;
mod locate;
pub mod overrides;
mod resolved;
mod validate;

pub use bounded::{
    Finite, NonNegative, OpenFraction, PoissonRatio, Positive, Probability, Restitution,
};
pub use builtin::{BUILTIN_SCENES, BuiltinScene, builtin};
pub use config::*;
pub use error::SceneError;
pub use flow::*;
pub use overrides::set_key;
pub use resolved::RESOLVED_SCENE_FILE;

use std::path::{Path, PathBuf};

/// KG = this fraction of the depth when a scene gives no `ship.kg_m` (an assumed value for a
/// laden bulk-carrier model; set `kg_m` to the model's ballasted KG).
pub const DEFAULT_KG_FRACTION_OF_DEPTH: f64 = 0.55;

/// Where a scene came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SceneOrigin {
    /// A scene embedded in the binary.
    Builtin(&'static str),
    /// A file on disk.
    File(PathBuf),
}

impl std::fmt::Display for SceneOrigin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SceneOrigin::Builtin(name) => write!(f, "built-in scene `{name}`"),
            SceneOrigin::File(path) => write!(f, "scene file `{}`", path.display()),
        }
    }
}

/// A scene together with its origin and its text.
#[derive(Clone, Debug)]
pub struct LoadedScene {
    /// The typed, validated scene.
    pub scene: Scene,
    /// Where it came from.
    pub origin: SceneOrigin,
    /// The TOML text it was read from.
    pub source: String,
}

impl LoadedScene {
    /// The folder that relative paths in the scene are relative to.
    pub fn base_dir(&self) -> PathBuf {
        match &self.origin {
            SceneOrigin::Builtin(_) => PathBuf::from("."),
            SceneOrigin::File(path) => path
                .parent()
                .map(Path::to_path_buf)
                .unwrap_or_else(|| PathBuf::from(".")),
        }
    }
}

/// Loads a scene by built-in name or by path. A name that is both a built-in and an existing
/// file is read as the file.
pub fn load(name_or_path: &str) -> Result<LoadedScene, SceneError> {
    let path = Path::new(name_or_path);
    if path.is_file() {
        let source = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        return parse(&source, SceneOrigin::File(path.to_path_buf()));
    }
    if let Some(b) = builtin(name_or_path) {
        return parse(b.toml, SceneOrigin::Builtin(b.name));
    }
    Err(SceneError::NotFound {
        name: name_or_path.to_owned(),
        builtins: BUILTIN_SCENES.iter().map(|b| b.name).collect(),
    })
}

/// Loads a scene as [`load`] does, with the `KEY=VALUE` assignments applied to its text first
/// (see [`overrides`]); the scene is then checked as a whole, as any scene is.
pub fn load_with(name_or_path: &str, assignments: &[String]) -> Result<LoadedScene, SceneError> {
    let loaded = load(name_or_path)?;
    if assignments.is_empty() {
        return Ok(loaded);
    }
    let text =
        overrides::apply(&loaded.source, assignments).map_err(|message| SceneError::Override {
            origin: loaded.origin.to_string(),
            message,
        })?;
    parse(&text, loaded.origin)
}

/// Reads and validates a scene from TOML text.
pub fn parse(source: &str, origin: SceneOrigin) -> Result<LoadedScene, SceneError> {
    let at = |key: String, span: Option<std::ops::Range<usize>>, message: String| {
        SceneError::invalid(&origin, source, key, span, message)
    };
    let deserializer = toml::de::Deserializer::parse(source)
        .map_err(|e| at(String::new(), e.span(), e.message().to_owned()))?;
    let scene: Scene = serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let key = e.path().to_string();
        let inner = e.into_inner();
        at(key, inner.span(), inner.message().to_owned())
    })?;
    // The text as a plain table, for the rules on which keys a table holds (a seed above
    // i64::MAX, which the scene reads as u64, is no TOML integer: then there is no table and
    // only those rules are skipped).
    let table: Option<toml::Table> = toml::from_str(source).ok();
    if let Some(problem) = validate::first_problem(&scene).or_else(|| {
        table
            .as_ref()
            .and_then(|t| validate::flow_key_problem(t, &scene.flow))
    }) {
        let span = locate::span_of(source, &problem.key);
        return Err(at(problem.key, span, problem.message));
    }
    Ok(LoadedScene {
        scene,
        origin,
        source: source.to_owned(),
    })
}
