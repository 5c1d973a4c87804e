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
    BuiltinScene {
        name: "quick-cfd",
        toml: include_str!("builtin/quick-cfd.toml"),
    },
];

/// The built-in scene of that name.
pub fn builtin(name: &str) -> Option<&'static BuiltinScene> {
    BUILTIN_SCENES.iter().find(|b| b.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `quick-cfd` is `quick` with the recorded flow: every other line the same, so the two
    /// cannot drift apart.
    #[test]
    fn quick_cfd_is_quick_in_the_recorded_flow() {
        let body = |name: &str| -> Vec<&'static str> {
            let text = builtin(name).unwrap().toml;
            text.lines()
                .skip_while(|l| l.starts_with('#'))
                .filter(|l| !l.starts_with("name =") && !l.starts_with("description ="))
                .collect()
        };
        let (quick, cfd) = (body("quick"), body("quick-cfd"));
        let differ: Vec<_> = quick.iter().zip(&cfd).filter(|(a, b)| a != b).collect();
        assert_eq!(quick.len(), cfd.len());
        assert_eq!(
            differ,
            [(
                &"model = \"potential\"",
                &"model = \"recorded\"            # no path: the recordings shipped with packice"
            )]
        );
    }
}
