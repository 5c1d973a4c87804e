//! Scenes embedded in the binary (`packice scene list`, `packice scene show NAME`).

/// A built-in scene.
#[derive(Clone, Copy, Debug)]
pub struct BuiltinScene {
    /// Name, as given on the command line.
    pub name: &'static str,
    /// One line on what it is for.
    pub summary: &'static str,
    /// The TOML text.
    pub toml: &'static str,
}

/// Every built-in scene.
pub const BUILTIN_SCENES: &[BuiltinScene] = &[
    BuiltinScene {
        name: "paper-c60",
        summary: "the paper's full set-up: 57 m x 7 m tank, 21 m x 7 m ice field at C = 60 %, four speeds",
        toml: include_str!("builtin/paper-c60.toml"),
    },
    BuiltinScene {
        name: "quick",
        summary: "the same physics on a 6 m x 3.5 m ice field, rounded plates at twice the step: four speeds in about 6 minutes",
        toml: include_str!("builtin/quick.toml"),
    },
];

/// The built-in scene of that name.
pub fn builtin(name: &str) -> Option<&'static BuiltinScene> {
    BUILTIN_SCENES.iter().find(|b| b.name == name)
}
