//! `packice study --emit list|slurm`: the runs a study still has to make, written as a job
//! list for a cluster or a big node instead of run in turn. Each line runs one of them
//! (`packice study ... --job K`) into the study's own folder, where the same study command
//! then finds it saved and collects the table.

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};

/// The job list's form.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Emit {
    /// `jobs.txt`, one shell command a line (`bash jobs.txt`, or `parallel < jobs.txt`).
    List,
    /// `jobs.txt` and `study.sbatch`, a Slurm job array of one run a task.
    Slurm,
}

/// The job list file in the study's folder.
pub const JOB_LIST_FILE: &str = "jobs.txt";
/// The Slurm script in the study's folder.
pub const SBATCH_FILE: &str = "study.sbatch";

/// Writes the job list of the runs `indices` (the study's `--job` numbers) into `out`, from
/// the study's command line `args` (the program's arguments after its name); returns the
/// files written.
pub fn emit(
    format: Emit,
    out: &Path,
    args: &[String],
    indices: &[usize],
) -> Result<Vec<std::path::PathBuf>> {
    let cwd = std::env::current_dir().context("finding the current folder")?;
    let exe = std::env::current_exe().context("finding the packice binary")?;
    let base = study_args(args);
    let mut text = String::new();
    for &k in indices {
        let mut line = format!(
            "cd {} && {}",
            quote(&cwd.to_string_lossy()),
            quote(&exe.to_string_lossy())
        );
        for a in base
            .iter()
            .map(String::as_str)
            .chain(["--threads", "1", "--job"])
        {
            line.push(' ');
            line.push_str(&quote(a));
        }
        line.push_str(&format!(" {k}\n"));
        text.push_str(&line);
    }
    let list = out.join(JOB_LIST_FILE);
    write(&list, &text)?;
    let mut written = vec![list.clone()];
    if format == Emit::Slurm {
        let logs = out.join("logs");
        std::fs::create_dir_all(&logs).with_context(|| format!("creating `{}`", logs.display()))?;
        let abs = |p: &Path| {
            if p.is_absolute() {
                p.to_path_buf()
            } else {
                cwd.join(p)
            }
        };
        let script = format!(
            "#!/bin/bash\n\
             # One run of the packice study a task: line SLURM_ARRAY_TASK_ID of {JOB_LIST_FILE}.\n\
             # When the tasks are done, the study's own command (without --emit) collects them.\n\
             #SBATCH --job-name=packice-study\n\
             #SBATCH --array=1-{n}\n\
             #SBATCH --ntasks=1\n\
             #SBATCH --cpus-per-task=1\n\
             set -euo pipefail\n\
             exec >> {logs}/run-\"$SLURM_ARRAY_TASK_ID\".log 2>&1\n\
             line=$(sed -n \"${{SLURM_ARRAY_TASK_ID}}p\" {list})\n\
             eval \"$line\"\n",
            n = indices.len(),
            logs = quote(&abs(&logs).to_string_lossy()),
            list = quote(&abs(&list).to_string_lossy()),
        );
        let path = out.join(SBATCH_FILE);
        write(&path, &script)?;
        written.push(path);
    }
    Ok(written)
}

/// The study's arguments without `--emit` and `--threads` (and their values), which each
/// line sets itself.
fn study_args(args: &[String]) -> Vec<String> {
    let mut kept = Vec::new();
    let mut skip = false;
    for a in args {
        if std::mem::take(&mut skip) {
            continue;
        }
        match a.as_str() {
            "--emit" | "--threads" | "--job" => skip = true,
            _ if a.starts_with("--emit=")
                || a.starts_with("--threads=")
                || a.starts_with("--job=") => {}
            _ => kept.push(a.clone()),
        }
    }
    kept
}

/// `text` as one word of a POSIX shell.
fn quote(text: &str) -> String {
    format!("'{}'", text.replace('\'', r"'\''"))
}

fn write(path: &Path, text: &str) -> Result<()> {
    let mut file =
        std::fs::File::create(path).with_context(|| format!("writing `{}`", path.display()))?;
    file.write_all(text.as_bytes())
        .with_context(|| format!("writing `{}`", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_drops_the_flags_it_sets_and_quotes_every_word() {
        let args: Vec<String> = [
            "study",
            "my scene.toml",
            "--knob",
            "dt",
            "--emit",
            "slurm",
            "--threads=4",
            "--set",
            "name='x'",
        ]
        .map(String::from)
        .to_vec();
        assert_eq!(
            study_args(&args),
            [
                "study",
                "my scene.toml",
                "--knob",
                "dt",
                "--set",
                "name='x'"
            ]
        );
        assert_eq!(quote("name='x'"), r"'name='\''x'\'''");
    }
}
