//! `formica sweep … --slurm DIR`: the study as a Slurm job array — one shard
//! a task, each reading its index from `SLURM_ARRAY_TASK_ID` — and a merge
//! job that waits for them all. Nothing here talks to Slurm; the scripts do.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::study::Study;
use super::SweepArgs;
use crate::output::OutputError;

/// Why a study's job array cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum SlurmError {
    /// `--tasks 0`.
    #[error("--tasks 0: a job array needs at least one task")]
    NoTasks,
    /// `--jobs 0`.
    #[error("--jobs 0: a task needs at least one thread")]
    NoJobs,
    /// The folder cannot be made.
    #[error("{}: cannot create: {source}", .dir.display())]
    Create {
        /// The folder.
        dir: PathBuf,
        /// The system's words.
        source: std::io::Error,
    },
    /// A path that cannot be made absolute, or a script not made executable.
    #[error("{}: {source}", .path.display())]
    Path {
        /// The path.
        path: PathBuf,
        /// The system's words.
        source: std::io::Error,
    },
    /// A folder whose path an `#SBATCH` line cannot hold.
    #[error("--slurm {}: `{character}` in the folder's path cannot be written in an #SBATCH line; choose a plain path", .dir.display())]
    Unplain {
        /// The folder, as given.
        dir: PathBuf,
        /// The first character it cannot hold.
        character: char,
    },
    /// The running binary cannot be found (the scripts call it).
    #[error("cannot find the formica binary: {0}")]
    Binary(#[source] std::io::Error),
    /// A script cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Tasks of the array when `--tasks` does not say.
const DEFAULT_TASKS: u64 = 16;

/// `text` quoted for a POSIX shell.
fn quoted(text: &str) -> String {
    format!("'{}'", text.replace('\'', r"'\''"))
}

fn absolute(path: &Path) -> Result<String, SlurmError> {
    std::fs::canonicalize(path)
        .map(|p| p.display().to_string())
        .map_err(|source| SlurmError::Path {
            path: path.to_path_buf(),
            source,
        })
}

/// Writes `sweep.sbatch`, `merge.sbatch` and `submit.sh` into `dir`.
///
/// # Errors
/// A file that cannot be written, or paths that cannot be made absolute.
pub fn write(study: &Study, args: &SweepArgs, dir: &Path) -> Result<String, SlurmError> {
    if args.tasks == Some(0) {
        return Err(SlurmError::NoTasks);
    }
    if args.jobs == Some(0) {
        return Err(SlurmError::NoJobs);
    }
    let tasks = args.tasks.unwrap_or(DEFAULT_TASKS).clamp(1, study.runs());
    let jobs = args.jobs.unwrap_or(1);
    std::fs::create_dir_all(dir.join("logs")).map_err(|source| SlurmError::Create {
        dir: dir.to_path_buf(),
        source,
    })?;
    let at = absolute(dir)?;
    // `#SBATCH` lines are not read by a shell: the folder must need no quoting there.
    if let Some(c) = at
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || "/._-+,=@~:".contains(*c)))
    {
        return Err(SlurmError::Unplain {
            dir: dir.to_path_buf(),
            character: c,
        });
    }
    let formica = std::env::current_exe()
        .map_err(SlurmError::Binary)
        .and_then(|p| absolute(&p))?;
    let scenario = absolute(args.scenario.as_deref().unwrap_or(Path::new("")))?;
    let mut sweep = format!("{} sweep {}", quoted(&formica), quoted(&scenario));
    for p in &args.params {
        let _ = write!(sweep, " --param {}", quoted(p));
    }
    if let Some(n) = args.seeds {
        let _ = write!(sweep, " --seeds {n}");
    }
    if let Some(n) = args.steps {
        let _ = write!(sweep, " --steps {n}");
    }
    let id = study.id();
    let short = &id[..8];
    let array = format!(
        "#!/bin/bash
# formica sweep as a Slurm job array: study {id}, {runs} runs in {tasks} shards.
# Submit it with submit.sh, which queues the merge after it.
#SBATCH --job-name=formica-sweep-{short}
#SBATCH --array=0-{last}
#SBATCH --cpus-per-task={jobs}
#SBATCH --output={at}/logs/sweep-%A_%a.out
set -euo pipefail
shard=\"${{SLURM_ARRAY_TASK_ID:?run this as a task of a Slurm job array}}\"
# --resume: a task that is requeued keeps the rows it had finished.
exec {sweep} \\
  --jobs \"${{SLURM_CPUS_PER_TASK:-{jobs}}}\" --shard \"$shard/{tasks}\" \\
  --out {dir}/shard-\"$shard\".csv --resume
",
        runs = study.runs(),
        last = tasks - 1,
        dir = quoted(&at),
    );
    let merge = format!(
        "#!/bin/bash
# Joins the shards of study {id} into sweep.csv and names any run missing.
#SBATCH --job-name=formica-merge-{short}
#SBATCH --output={at}/logs/merge-%j.out
set -euo pipefail
cd {dir}
exec {formica} sweep merge shard-*.csv --out sweep.csv
",
        dir = quoted(&at),
        formica = quoted(&formica),
    );
    let submit = format!(
        "#!/bin/sh
# Queues the job array of study {id} and, after every task of it, the merge.
# ./submit.sh --wait returns when the merge has finished.
set -eu
cd {dir}
array=$(sbatch --parsable sweep.sbatch)
array=${{array%%;*}}
echo \"array job $array: {tasks} tasks\"
# afterany: the merge runs even when a task failed, and names the runs missing.
sbatch --parsable \"$@\" --dependency=afterany:\"$array\" merge.sbatch
echo \"the table: \"{dir}/sweep.csv
",
        dir = quoted(&at),
    );
    for (name, text) in [
        ("sweep.sbatch", &array),
        ("merge.sbatch", &merge),
        ("submit.sh", &submit),
    ] {
        let path = dir.join(name);
        crate::output::refuse_clashes(&study.inputs(), &[("--slurm", &path)])?;
        crate::output::write(&path, text.as_bytes())?;
        executable(&path)?;
    }
    Ok(format!(
        "study {id}: {} runs in a Slurm array of {tasks} tasks; submit with {at}/submit.sh",
        study.runs()
    ))
}

#[cfg(unix)]
fn executable(path: &Path) -> Result<(), SlurmError> {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755)).map_err(|source| {
        SlurmError::Path {
            path: path.to_path_buf(),
            source,
        }
    })
}

#[cfg(not(unix))]
fn executable(_: &Path) -> Result<(), SlurmError> {
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::quoted;

    #[test]
    fn quoting_survives_quotes_and_spaces() {
        assert_eq!(quoted("a b"), "'a b'");
        assert_eq!(quoted("it's"), r"'it'\''s'");
    }
}
