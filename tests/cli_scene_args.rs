//! The arguments that name a scene and change it are one definition shared by `run`,
//! `study`, `serve` and `check`: each takes `--set`, applies it before anything else, and
//! refuses a bad value with the same message, before it writes any output.

mod common;

use common::{packice, stderr_of_failure};

/// Each command that sails a scene, with the arguments it needs besides the scene.
const COMMANDS: [&[&str]; 4] = [
    &["run", "--speeds", "1.0"],
    &["study", "--knob", "dt"],
    &["serve", "--speed", "1.0", "--endpoint", "tcp://127.0.0.1:1"],
    &["check"],
];

#[test]
fn every_command_applies_set_to_its_scene_and_refuses_a_bad_value_alike() {
    let dir = tempfile::tempdir().unwrap();
    let mut messages = Vec::new();
    for (k, args) in COMMANDS.iter().enumerate() {
        let out_dir = dir.path().join(format!("out{k}"));
        let mut command = packice();
        command
            .args(*args)
            .args(["quick", "--set", "ice.thickness_m=-0.02"]);
        if args[0] != "check" {
            command.arg("--out").arg(&out_dir);
        }
        let err = stderr_of_failure(&command.output().unwrap());
        assert!(
            err.contains("key `ice.thickness_m`") && err.contains("expected a finite number > 0"),
            "{}: {err}",
            args[0]
        );
        assert!(
            !out_dir.exists(),
            "{} wrote {} before it refused its scene",
            args[0],
            out_dir.display()
        );
        messages.push(err);
    }
    assert!(
        messages.iter().all(|m| *m == messages[0]),
        "the messages differ: {messages:#?}"
    );
}

#[test]
fn a_resumed_run_takes_its_scene_and_changes_from_its_folder_only() {
    let dir = tempfile::tempdir().unwrap();
    for extra in [
        &["--set", "ice.thickness_m=0.03"][..],
        &["--seed", "4"],
        &["quick"],
    ] {
        let err = stderr_of_failure(
            &packice()
                .arg("run")
                .arg("--resume")
                .arg(dir.path())
                .args(extra)
                .output()
                .unwrap(),
        );
        assert!(err.contains("cannot be used with"), "{extra:?}: {err}");
    }
}
