//! Scenes embedded in the binary (`packice scene list`, `packice scene show NAME`).

/// A built-in scene.
#[derive(Clone, Copy, Debug)]
pub struct BuiltinScene {
    /// Name, as given on the command line.
    pub name: &'static str,
    /// The TOML text.
    pub toml: &'static str,
}

/// Every built-in scene.
pub const BUILTIN_SCENES: &[BuiltinScene] = &[
    BuiltinScene {
        name: "paper-c60",
        toml: include_str!("builtin/paper-c60.toml"),
    },
    BuiltinScene {
        name: "quick",
        toml: include_str!("builtin/quick.toml"),
    },
];

/// The built-in scene of that name.
pub fn builtin(name: &str) -> Option<&'static BuiltinScene> {
    BUILTIN_SCENES.iter().find(|b| b.name == name)
}
