//! `formica sweep … --slurm DIR` (and `formica arena … --slurm DIR`): the
//! study as a Slurm job array — one shard a task, each reading its index from
//! `SLURM_ARRAY_TASK_ID` — and a merge job that waits for them all, then
//! whatever the command makes of the merged table. Nothing here talks to
//! Slurm; the scripts do.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::study::Study;
use super::StudyArgs;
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
    /// `--threads 0`.
    #[error("--threads 0: a run steps on at least one thread")]
    NoThreads,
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

/// `text` as one word of a shell command: bare when nothing in it is the
/// shell's, else [`quoted`].
fn word(text: &str) -> String {
    let plain = !text.is_empty()
        && !text.starts_with('~')
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=,:+@%".contains(c));
    if plain {
        text.to_owned()
    } else {
        quoted(text)
    }
}

/// A study's command as its job array runs it.
#[derive(Debug)]
pub struct Job {
    /// The command (`sweep`, `arena`): it names the task script
    /// (`NAME.sbatch`), the jobs and the merged table (`NAME.csv`).
    pub name: &'static str,
    /// Its words after the binary for the whole study, paths absolute;
    /// each task adds `--jobs`, `--shard`, `--out` and `--resume`.
    pub command: Vec<String>,
    /// Tasks of the array (`--tasks`).
    pub tasks: Option<u64>,
    /// Runs at once in a task (`--jobs`).
    pub jobs: Option<usize>,
    /// Threads each run steps on (`--threads`): a task asks for jobs ×
    /// threads CPUs.
    pub threads: Option<usize>,
    /// Commands run on the merged table once it holds every run (words
    /// after the binary, in the folder of the scripts).
    pub then: Vec<Vec<String>>,
}

impl Job {
    /// The job of `command` (its words naming the study, before the
    /// options `how` shares with every study: `--seeds`, `--steps`).
    #[must_use]
    pub fn new(name: &'static str, mut command: Vec<String>, how: &StudyArgs) -> Self {
        if let Some(n) = how.seeds {
            command.extend(["--seeds".to_owned(), n.to_string()]);
        }
        if let Some(n) = how.steps {
            command.extend(["--steps".to_owned(), n.to_string()]);
        }
        Self {
            name,
            command,
            tasks: how.tasks,
            jobs: how.jobs,
            threads: how.threads,
            then: Vec::new(),
        }
    }

    /// The merged table's file name.
    #[must_use]
    pub fn table(&self) -> String {
        format!("{}.csv", self.name)
    }
}

/// `path` made absolute, as the scripts name it (a task may run anywhere).
///
/// # Errors
/// A path that does not lead to a file or folder.
pub fn absolute(path: &Path) -> Result<String, SlurmError> {
    std::fs::canonicalize(path)
        .map(|p| p.display().to_string())
        .map_err(|source| SlurmError::Path {
            path: path.to_path_buf(),
            source,
        })
}

/// The binary `formica` (a path) with `words`, as a line of a script.
fn command_line(formica: &str, words: &[String]) -> String {
    let mut line = quoted(formica);
    for w in words {
        let _ = write!(line, " {}", word(w));
    }
    line
}

/// `merge.sbatch`: the merge of the shards in the folder `at`, then what
/// the job does with the merged table.
fn merge_script(job: &Job, formica: &str, at: &str, id: &str) -> String {
    // The glob is the shell's, so it is written bare. Under `set -e` a merge
    // with runs missing (status 1) stops the script before what follows it.
    let mut last = format!(
        "{} sweep merge shard-*.csv --out {}",
        quoted(formica),
        word(&job.table())
    );
    let mut before = String::new();
    for then in &job.then {
        let _ = writeln!(before, "{last}");
        last = command_line(formica, then);
    }
    format!(
        "#!/bin/bash
# Joins the shards of study {id} into {table} and names any run missing.
#SBATCH --job-name=formica-merge-{short}
#SBATCH --output={at}/logs/merge-%j.out
set -euo pipefail
cd {dir}
{before}exec {last}
",
        table = job.table(),
        short = &id[..8],
        dir = quoted(at),
    )
}

/// Writes `NAME.sbatch`, `merge.sbatch` and `submit.sh` into `dir`.
///
/// # Errors
/// A file that cannot be written, or paths that cannot be made absolute.
pub fn write(study: &Study, job: &Job, dir: &Path) -> Result<String, SlurmError> {
    if job.tasks == Some(0) {
        return Err(SlurmError::NoTasks);
    }
    if job.jobs == Some(0) {
        return Err(SlurmError::NoJobs);
    }
    let tasks = job.tasks.unwrap_or(DEFAULT_TASKS).clamp(1, study.runs());
    let jobs = job.jobs.unwrap_or(1);
    let threads = match job.threads {
        Some(0) => return Err(SlurmError::NoThreads),
        t => t.unwrap_or(1),
    };
    // A task's runs at once: its CPUs over the threads each run steps on.
    let (cpus, task_jobs) = if threads == 1 {
        (jobs, format!("\"${{SLURM_CPUS_PER_TASK:-{jobs}}}\""))
    } else {
        let cpus = jobs * threads;
        (
            cpus,
            format!(
                "\"$(( ${{SLURM_CPUS_PER_TASK:-{cpus}}} / {threads} > 0 ? ${{SLURM_CPUS_PER_TASK:-{cpus}}} / {threads} : 1 ))\" --threads {threads}"
            ),
        )
    };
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
    let name = job.name;
    let id = study.id();
    let short = &id[..8];
    let array = format!(
        "#!/bin/bash
# formica {name} as a Slurm job array: study {id}, {runs} runs in {tasks} shards.
# Submit it with submit.sh, which queues the merge after it.
#SBATCH --job-name=formica-{name}-{short}
#SBATCH --array=0-{last}
#SBATCH --cpus-per-task={cpus}
#SBATCH --output={at}/logs/{name}-%A_%a.out
set -euo pipefail
shard=\"${{SLURM_ARRAY_TASK_ID:?run this as a task of a Slurm job array}}\"
# --resume: a task that is requeued keeps the rows it had finished.
exec {command} \\
  --jobs {task_jobs} --shard \"$shard/{tasks}\" \\
  --out {dir}/shard-\"$shard\".csv --resume
",
        runs = study.runs(),
        last = tasks - 1,
        dir = quoted(&at),
        command = command_line(&formica, &job.command),
    );
    let merge = merge_script(job, &formica, &at, id);
    let submit = format!(
        "#!/bin/sh
# Queues the job array of study {id} and, after every task of it, the merge.
# ./submit.sh --wait returns when the merge has finished.
set -eu
cd {dir}
array=$(sbatch --parsable {name}.sbatch)
array=${{array%%;*}}
echo \"array job $array: {tasks} tasks\"
# afterany: the merge runs even when a task failed, and names the runs missing.
sbatch --parsable \"$@\" --dependency=afterany:\"$array\" merge.sbatch
echo \"the table: \"{dir}/{table}
",
        table = job.table(),
        dir = quoted(&at),
    );
    let array_name = format!("{name}.sbatch");
    for (file, text) in [
        (array_name.as_str(), &array),
        ("merge.sbatch", &merge),
        ("submit.sh", &submit),
    ] {
        let path = dir.join(file);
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
    use super::{quoted, word};

    #[test]
    fn quoting_survives_quotes_and_spaces() {
        assert_eq!(quoted("a b"), "'a b'");
        assert_eq!(quoted("it's"), r"'it'\''s'");
    }

    #[test]
    fn plain_words_stay_bare_and_others_are_quoted() {
        assert_eq!(word("--param"), "--param");
        assert_eq!(
            word("controller.kind=potential,flocking"),
            "controller.kind=potential,flocking"
        );
        assert_eq!(word("/a/b c.toml"), "'/a/b c.toml'");
        assert_eq!(word("~x"), "'~x'");
        assert_eq!(word("$HOME"), "'$HOME'");
        assert_eq!(word(""), "''");
    }
}
