//! Rooms on disk, so a server restart keeps them: per room a folder with
//! `room.json` (its code, tokens, seats and clock settings), `start.link`
//! (its scenario), `snapshot.link` (the room at a recent step, a share link
//! of version 5) and `ticks.jsonl` (one line per tick since that snapshot
//! that carried inputs, and one a second without: the confirmed step and
//! the inputs stamped in it). The log is appended as the room runs and
//! synced to disk once a second, so a kill loses at most the last second
//! of the room; a line cut short by the kill is ignored on the way back. A
//! new snapshot is written whole before the log is emptied, so a kill
//! between the two leaves ticks the snapshot already holds, which the way
//! back skips.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::protocol::{Stamped, Target};

/// A room's settings and seats, as `room.json` holds them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Meta {
    /// The room's code.
    pub code: String,
    /// The teacher's token.
    pub teacher: String,
    /// Steps a tick.
    pub steps_per_tick: u64,
    /// Whether the clock was stopped.
    pub paused: bool,
    /// Each seat's target, token and name.
    pub seats: Vec<SeatRecord>,
}

/// One seat on disk.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeatRecord {
    /// What it drives.
    pub target: Target,
    /// Its token, once taken.
    pub token: Option<String>,
    /// Its student's name.
    pub name: Option<String>,
}

/// One line of `ticks.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TickRecord {
    /// The step confirmed by the tick.
    pub upto: u64,
    /// The inputs it stamped.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub inputs: Vec<Stamped>,
}

/// A room as read back from disk.
#[derive(Debug)]
pub struct Saved {
    /// Its settings and seats.
    pub meta: Meta,
    /// Its scenario's share link payload.
    pub start: String,
    /// The room at a recent step, as a share link, if one was written.
    pub snapshot: Option<String>,
    /// Every tick that reached the disk, in order.
    pub ticks: Vec<TickRecord>,
}

/// A room's folder, open for appending ticks.
#[derive(Debug)]
pub struct RoomFiles {
    dir: PathBuf,
    ticks: File,
    unsynced: bool,
}

const META: &str = "room.json";
const START: &str = "start.link";
const TICKS: &str = "ticks.jsonl";
const SNAPSHOT: &str = "snapshot.link";

/// Writes `bytes` to `path` through a temporary file and a rename, so a
/// kill leaves the old file or the new one, never half of one.
fn replace(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let tmp = path.with_extension("tmp");
    let mut f = File::create(&tmp)?;
    f.write_all(bytes)?;
    f.sync_all()?;
    fs::rename(&tmp, path)
}

impl RoomFiles {
    /// A new room's folder under `root`, with its settings and scenario.
    ///
    /// # Errors
    /// When the folder or its files cannot be written.
    pub fn create(root: &Path, meta: &Meta, start: &str) -> io::Result<Self> {
        let dir = root.join(&meta.code);
        fs::create_dir_all(&dir)?;
        replace(&dir.join(START), start.as_bytes())?;
        let files = Self::open(dir, true)?;
        files.save_meta(meta)?;
        Ok(files)
    }

    fn open(dir: PathBuf, truncate: bool) -> io::Result<Self> {
        let ticks = OpenOptions::new()
            .create(true)
            .append(!truncate)
            .write(true)
            .truncate(truncate)
            .open(dir.join(TICKS))?;
        Ok(Self {
            dir,
            ticks,
            unsynced: false,
        })
    }

    /// Rewrites `room.json` (a seat taken or freed, the clock stopped).
    ///
    /// # Errors
    /// When it cannot be written.
    pub fn save_meta(&self, meta: &Meta) -> io::Result<()> {
        let json = serde_json::to_vec_pretty(meta).map_err(io::Error::other)?;
        replace(&self.dir.join(META), &json)
    }

    /// Appends one tick (synced with the next [`RoomFiles::sync`]).
    ///
    /// # Errors
    /// When it cannot be written.
    pub fn append(&mut self, tick: &TickRecord) -> io::Result<()> {
        let mut line = serde_json::to_vec(tick).map_err(io::Error::other)?;
        line.push(b'\n');
        self.ticks.write_all(&line)?;
        self.unsynced = true;
        Ok(())
    }

    /// Puts the ticks appended since the last sync on the disk.
    ///
    /// # Errors
    /// When the disk refuses.
    pub fn sync(&mut self) -> io::Result<()> {
        if self.unsynced {
            self.ticks.sync_data()?;
            self.unsynced = false;
        }
        Ok(())
    }

    /// Writes the room at its confirmed step (`link`, a snapshot) and
    /// empties the log, which that step holds.
    ///
    /// # Errors
    /// When either cannot be written; a snapshot written with a log not
    /// emptied is still a room that comes back whole.
    pub fn save_snapshot(&mut self, link: &str) -> io::Result<()> {
        replace(&self.dir.join(SNAPSHOT), link.as_bytes())?;
        *self = Self::open(self.dir.clone(), true)?;
        self.ticks.sync_all()
    }

    /// The room starts over: its snapshot goes and its log is emptied.
    ///
    /// # Errors
    /// When the log cannot be recreated.
    pub fn restart(&mut self) -> io::Result<()> {
        match fs::remove_file(self.dir.join(SNAPSHOT)) {
            Err(e) if e.kind() != io::ErrorKind::NotFound => return Err(e),
            _ => {}
        }
        *self = Self::open(self.dir.clone(), true)?;
        self.ticks.sync_all()
    }

    /// The room is closed: its folder goes.
    ///
    /// # Errors
    /// When it cannot be removed.
    pub fn remove(self) -> io::Result<()> {
        fs::remove_dir_all(&self.dir)
    }
}

/// Every room saved under `root`, each with its folder open for more
/// ticks; a folder that does not read as a room is named in the errors and
/// left alone.
pub fn load_all(root: &Path) -> (Vec<(Saved, RoomFiles)>, Vec<String>) {
    let (mut rooms, mut errors) = (Vec::new(), Vec::new());
    let Ok(entries) = fs::read_dir(root) else {
        return (rooms, errors);
    };
    let mut dirs: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    for dir in dirs {
        match load(&dir) {
            Ok(saved) => match RoomFiles::open(dir.clone(), false) {
                Ok(files) => rooms.push((saved, files)),
                Err(e) => errors.push(format!("{}: {e}", dir.display())),
            },
            Err(e) => errors.push(format!("{}: {e}", dir.display())),
        }
    }
    (rooms, errors)
}

fn load(dir: &Path) -> io::Result<Saved> {
    let meta: Meta =
        serde_json::from_slice(&fs::read(dir.join(META))?).map_err(io::Error::other)?;
    let start = fs::read_to_string(dir.join(START))?.trim().to_owned();
    let snapshot = match fs::read_to_string(dir.join(SNAPSHOT)) {
        Ok(s) => Some(s.trim().to_owned()),
        Err(e) if e.kind() == io::ErrorKind::NotFound => None,
        Err(e) => return Err(e),
    };
    let mut ticks = Vec::new();
    if let Ok(f) = File::open(dir.join(TICKS)) {
        for line in BufReader::new(f).lines() {
            let Ok(line) = line else { break };
            // The last line a kill cut short does not parse: the log ends before it.
            let Ok(tick) = serde_json::from_str::<TickRecord>(&line) else {
                break;
            };
            ticks.push(tick);
        }
    }
    Ok(Saved {
        meta,
        start,
        snapshot,
        ticks,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use formica_core::share::Event;

    fn meta() -> Meta {
        Meta {
            code: "ABCD2345".into(),
            teacher: "t".into(),
            steps_per_tick: 5,
            paused: false,
            seats: vec![SeatRecord {
                target: Target::Leader,
                token: Some("s".into()),
                name: Some("Ana".into()),
            }],
        }
    }

    #[test]
    fn a_room_comes_back_as_written_and_a_torn_last_line_is_dropped() {
        let root = tempfile::tempdir().expect("a folder");
        let mut files = RoomFiles::create(root.path(), &meta(), "LINK").expect("writes");
        let first = TickRecord {
            upto: 5,
            inputs: vec![Stamped {
                step: 0,
                seat: Some(0),
                seq: None,
                input: Event::Drive { vx: 1.0, vy: 0.5 },
            }],
        };
        files.append(&first).expect("appends");
        files
            .append(&TickRecord {
                upto: 10,
                inputs: vec![],
            })
            .expect("appends");
        files.sync().expect("syncs");
        // A kill in the middle of a line.
        let mut log = OpenOptions::new()
            .append(true)
            .open(root.path().join("ABCD2345").join(TICKS))
            .expect("opens");
        log.write_all(b"{\"upto\":15,\"inp").expect("writes");
        drop(log);
        let (rooms, errors) = load_all(root.path());
        assert!(errors.is_empty(), "{errors:?}");
        assert_eq!(rooms.len(), 1);
        let (saved, _) = &rooms[0];
        assert_eq!(saved.meta, meta());
        assert_eq!(saved.start, "LINK");
        assert_eq!(saved.snapshot, None);
        assert_eq!(
            saved.ticks,
            vec![
                first,
                TickRecord {
                    upto: 10,
                    inputs: vec![]
                }
            ]
        );
    }

    #[test]
    fn a_folder_that_is_no_room_is_named_and_skipped() {
        let root = tempfile::tempdir().expect("a folder");
        fs::create_dir(root.path().join("junk")).expect("mkdir");
        fs::write(root.path().join("junk").join(META), "not json").expect("writes");
        RoomFiles::create(root.path(), &meta(), "LINK").expect("writes");
        let (rooms, errors) = load_all(root.path());
        assert_eq!(rooms.len(), 1);
        assert_eq!(errors.len(), 1);
        assert!(errors[0].contains("junk"), "{errors:?}");
    }

    /// A snapshot replaces the log it holds; a restart takes both away.
    #[test]
    fn a_snapshot_empties_the_log_and_a_restart_removes_it() {
        let root = tempfile::tempdir().expect("a folder");
        let mut files = RoomFiles::create(root.path(), &meta(), "LINK").expect("writes");
        let tick = |upto| TickRecord {
            upto,
            inputs: vec![],
        };
        files.append(&tick(5)).expect("appends");
        files.save_snapshot("SNAP5").expect("writes");
        files.append(&tick(10)).expect("appends");
        files.sync().expect("syncs");
        let (rooms, _) = load_all(root.path());
        assert_eq!(rooms[0].0.snapshot.as_deref(), Some("SNAP5"));
        assert_eq!(rooms[0].0.ticks, vec![tick(10)]);
        files.restart().expect("restarts");
        let (rooms, _) = load_all(root.path());
        assert_eq!(rooms[0].0.snapshot, None);
        assert!(rooms[0].0.ticks.is_empty());
    }
}
