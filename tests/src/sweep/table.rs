//! A sweep's table: one CSV row per run, `run`, `runs` and `study` first, the
//! axes' values, the metrics of `formica run --json` in its order, and an
//! `error` for a point that is not a valid scenario. Numbers are written in
//! their shortest exact form, so a row holds the run's bits.

use std::collections::BTreeMap;
use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};

use formica_core::limits::Exceeded;
use formica_core::sim::Simulation;
use serde::de::{Deserialize, Deserializer, MapAccess, Visitor};
use serde_json::Value;

use crate::metrics::{Metrics, MetricsRecorder};

/// Why a table cannot be read or written.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// The file cannot be opened for reading, in the core's words (too
    /// large, not a file, the system's refusal).
    #[error("{}: {message}", .path.display())]
    Open {
        /// The table.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The file is not CSV as a sweep writes it.
    #[error("{}: {source}", .path.display())]
    Csv {
        /// The table.
        path: PathBuf,
        /// The reader's words.
        source: csv::Error,
    },
    /// A CSV file whose header is not a sweep's.
    #[error("{}: is not a formica sweep table (its columns do not start run,runs,study)", .path.display())]
    NotASweep {
        /// The file.
        path: PathBuf,
    },
    /// A row that does not belong.
    #[error("{}: line {line}: {fault}", .path.display())]
    Row {
        /// The table.
        path: PathBuf,
        /// Its line in the file.
        line: u64,
        /// What is wrong with it.
        #[source]
        fault: RowError,
    },
    /// A row cannot be written.
    #[error("cannot write the table: {0}")]
    Write(#[source] csv::Error),
    /// The metrics do not serialise (never for those a run produced).
    #[error("the metrics: {0}")]
    Metrics(#[source] serde_json::Error),
}

/// Why a row does not belong in a table.
#[derive(Debug, PartialEq, Eq, thiserror::Error)]
pub enum RowError {
    /// Not as many cells as columns.
    #[error("{cells} cells where the header has {columns}")]
    Cells {
        /// The row's cells.
        cells: usize,
        /// The header's columns.
        columns: usize,
    },
    /// A `run` that is no number.
    #[error("run `{0}` is not a number")]
    Run(String),
    /// A `runs` that is no number.
    #[error("runs `{0}` is not a number")]
    Runs(String),
    /// A `runs` over what a sweep may run.
    #[error("runs: {0}")]
    Limit(#[source] Exceeded),
    /// A run past its study's end.
    #[error("run {run} of a study of {runs} runs")]
    Beyond {
        /// The row's run.
        run: u64,
        /// The study's runs.
        runs: u64,
    },
    /// A row of another study.
    #[error("a row of study {study} ({runs} runs) among rows of study {table_study} ({table_runs} runs)")]
    OtherStudy {
        /// The row's study.
        study: String,
        /// Its runs.
        runs: u64,
        /// The table's study.
        table_study: String,
        /// Its runs.
        table_runs: u64,
    },
    /// One run with two different rows.
    #[error("run {0} appears twice with different values")]
    Twice(u64),
}

/// A JSON object's members in the order they were written.
struct Ordered(Vec<(String, Value)>);

impl<'de> Deserialize<'de> for Ordered {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Members;
        impl<'de> Visitor<'de> for Members {
            type Value = Ordered;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an object")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Ordered, A::Error> {
                let mut members = Vec::new();
                while let Some(member) = map.next_entry::<String, Value>()? {
                    members.push(member);
                }
                Ok(Ordered(members))
            }
        }
        d.deserialize_map(Members)
    }
}

/// The metrics' members in the order `formica run --json` writes them.
fn members(m: &Metrics) -> Result<Vec<(String, Value)>, TableError> {
    let text = serde_json::to_string(m).map_err(TableError::Metrics)?;
    serde_json::from_str::<Ordered>(&text)
        .map(|o| o.0)
        .map_err(TableError::Metrics)
}

/// The metrics' names, as their columns are headed.
#[must_use]
pub fn metric_names(sim: &Simulation) -> Vec<String> {
    let m = MetricsRecorder::new(sim).finish(sim, 0);
    members(&m)
        .map(|ms| ms.into_iter().map(|(k, _)| k).collect())
        .unwrap_or_default()
}

/// The metrics as cells: numbers exact, words bare, an absent value empty.
///
/// # Errors
/// Never for metrics a run produced (they are plain data).
pub fn metric_cells(m: &Metrics) -> Result<Vec<String>, TableError> {
    Ok(members(m)?
        .into_iter()
        .map(|(_, v)| match v {
            Value::Null => String::new(),
            v => super::axis::cell(&v),
        })
        .collect())
}

/// A table read back: its header and its rows by run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// Column names.
    pub header: Vec<String>,
    /// Rows by their `run`.
    pub rows: BTreeMap<u64, Vec<String>>,
    /// The study every row belongs to (`None` for a table with no rows).
    pub study: Option<String>,
    /// Runs in the whole study, as its rows say.
    pub runs: Option<u64>,
}

impl Table {
    /// Reads the table at `path`.
    ///
    /// # Errors
    /// An unreadable file, a header that is not a sweep's, a row whose
    /// `run`, `runs` or `study` does not fit, or one run twice with two
    /// different rows.
    pub fn read(path: &Path) -> Result<Self, TableError> {
        let csv_error = |source| TableError::Csv {
            path: path.to_path_buf(),
            source,
        };
        let file = formica_core::capped::open(path, formica_core::limits::Limit::TableBytes)
            .map_err(|message| TableError::Open {
                path: path.to_path_buf(),
                message,
            })?;
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .from_reader(file);
        let header: Vec<String> = reader
            .headers()
            .map_err(csv_error)?
            .iter()
            .map(String::from)
            .collect();
        if header.get(..3) != Some(&["run".to_owned(), "runs".into(), "study".into()][..]) {
            return Err(TableError::NotASweep {
                path: path.to_path_buf(),
            });
        }
        let mut table = Self {
            header,
            ..Self::default()
        };
        for record in reader.records() {
            let record = record.map_err(csv_error)?;
            let row: Vec<String> = record.iter().map(String::from).collect();
            let line = record.position().map_or(0, csv::Position::line);
            table.insert(row).map_err(|fault| TableError::Row {
                path: path.to_path_buf(),
                line,
                fault,
            })?;
        }
        Ok(table)
    }

    /// Adds a row, checking that it belongs to the table's study.
    ///
    /// # Errors
    /// See [`Table::read`].
    pub fn insert(&mut self, row: Vec<String>) -> Result<(), RowError> {
        if row.len() != self.header.len() {
            return Err(RowError::Cells {
                cells: row.len(),
                columns: self.header.len(),
            });
        }
        let run: u64 = row[0].parse().map_err(|_| RowError::Run(row[0].clone()))?;
        let runs: u64 = row[1].parse().map_err(|_| RowError::Runs(row[1].clone()))?;
        formica_core::limits::Limit::SweepRuns
            .check(runs)
            .map_err(RowError::Limit)?;
        if run >= runs {
            return Err(RowError::Beyond { run, runs });
        }
        match (&self.study, self.runs) {
            (Some(study), Some(n)) if *study != row[2] || n != runs => {
                return Err(RowError::OtherStudy {
                    study: row[2].clone(),
                    runs,
                    table_study: study.clone(),
                    table_runs: n,
                })
            }
            _ => {
                self.study = Some(row[2].clone());
                self.runs = Some(runs);
            }
        }
        if let Some(old) = self.rows.get(&run) {
            if *old != row {
                return Err(RowError::Twice(run));
            }
        }
        self.rows.insert(run, row);
        Ok(())
    }
}

/// Writes a table row by row, each one flushed as it is written so that a
/// stopped sweep keeps what it finished.
pub struct TableWriter {
    csv: csv::Writer<Box<dyn Write + Send>>,
}

impl TableWriter {
    /// A table with `header` on `out`.
    ///
    /// # Errors
    /// The header cannot be written.
    pub fn new(out: Box<dyn Write + Send>, header: &[String]) -> Result<Self, TableError> {
        let mut w = Self {
            csv: csv::WriterBuilder::new().from_writer(out),
        };
        w.row(header)?;
        Ok(w)
    }

    /// A writer adding rows to a table whose header is already written.
    #[must_use]
    pub fn continuing(out: Box<dyn Write + Send>) -> Self {
        Self {
            csv: csv::WriterBuilder::new().from_writer(out),
        }
    }

    /// Writes one row and flushes it.
    ///
    /// # Errors
    /// The output cannot be written.
    pub fn row(&mut self, cells: &[String]) -> Result<(), TableError> {
        self.csv
            .write_record(cells)
            .and_then(|()| self.csv.flush().map_err(csv::Error::from))
            .map_err(TableError::Write)
    }
}

/// Runs `0..runs` not in `have`, as ranges `a-b` for the message of a merge.
#[must_use]
pub fn missing_runs(runs: u64, have: &BTreeMap<u64, Vec<String>>) -> (u64, String) {
    let mut spans: Vec<(u64, u64)> = Vec::new();
    let mut count = 0;
    for r in (0..runs).filter(|r| !have.contains_key(r)) {
        count += 1;
        match spans.last_mut() {
            Some((_, end)) if *end + 1 == r => *end = r,
            _ => spans.push((r, r)),
        }
    }
    let text = spans
        .iter()
        .map(|&(a, b)| {
            if a == b {
                a.to_string()
            } else {
                format!("{a}-{b}")
            }
        })
        .collect::<Vec<_>>()
        .join(", ");
    (count, text)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Table {
        Table {
            header: ["run", "runs", "study", "x"].map(String::from).to_vec(),
            ..Table::default()
        }
    }
    fn row(cells: &[&str]) -> Vec<String> {
        cells.iter().map(|&c| c.to_owned()).collect()
    }

    #[test]
    fn rows_must_belong_to_one_study() {
        let mut t = table();
        assert_eq!(t.insert(row(&["0", "4", "aa", "1"])), Ok(()));
        assert_eq!(
            t.insert(row(&["0", "4", "aa", "1"])),
            Ok(()),
            "the same row twice is one row"
        );
        let e = |t: &mut Table, r: &[&str]| {
            t.insert(row(r))
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default()
        };
        assert!(e(&mut t, &["0", "4", "aa", "2"]).contains("twice with different"));
        assert!(e(&mut t, &["1", "4", "bb", "1"]).contains("study bb"));
        assert!(e(&mut t, &["1", "5", "aa", "1"]).contains("5 runs"));
        assert!(e(&mut t, &["4", "4", "aa", "1"]).contains("run 4 of a study of 4"));
        assert!(e(&mut t, &["x", "4", "aa", "1"]).contains("not a number"));
        assert!(e(&mut t, &["1", "4", "aa"]).contains("3 cells"));
        assert_eq!(t.rows.len(), 1);
    }

    #[test]
    fn missing_runs_are_spans() {
        let mut have = BTreeMap::new();
        for r in [0, 3, 4, 8] {
            have.insert(r, Vec::new());
        }
        assert_eq!(missing_runs(10, &have), (6, "1-2, 5-7, 9".to_owned()));
        assert_eq!(missing_runs(1, &have), (0, String::new()));
    }
}
