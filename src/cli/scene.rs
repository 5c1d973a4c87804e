//! `packice scene list | show NAME`.

use anyhow::{Result, bail};
use clap::Subcommand;

use packice::scene::{BUILTIN_SCENES, SceneOrigin, builtin, parse};

/// Built-in scenes.
#[derive(Subcommand)]
pub enum Command {
    /// List the built-in scenes with their descriptions.
    List,
    /// Print a built-in scene's TOML (redirect it to a file to make your own scene).
    Show {
        /// Name of a built-in scene (see `packice scene list`).
        name: String,
    },
}

pub fn run(cmd: Command) -> Result<()> {
    match cmd {
        Command::List => {
            for b in BUILTIN_SCENES {
                let scene = parse(b.toml, SceneOrigin::Builtin(b.name))?.scene;
                println!("{:<12} {}", b.name, scene.description);
            }
        }
        Command::Show { name } => match builtin(&name) {
            Some(b) => print!("{}", b.toml),
            None => bail!(
                "no built-in scene named `{name}` (built-in scenes: {})",
                BUILTIN_SCENES
                    .iter()
                    .map(|b| b.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        },
    }
    Ok(())
}
