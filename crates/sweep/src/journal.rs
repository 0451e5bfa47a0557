//! The journal: one JSON line per finished case, appended and synced to disk as soon as
//! the case is done, so an interrupted sweep (Ctrl-C, kill -9, a node lost) keeps every
//! case it finished, and a sweep run again with the same `--out` does only the others.
//! The tables are rebuilt from it.
//!
//! The first line names the sweep (`fingerprint`, case count, shard); a journal of another
//! sweep is refused. A last line cut short by a crash is dropped (its case runs again); a
//! case found twice keeps its first row. The file is locked while a sweep writes it, so two
//! processes on one folder cannot both run its cases.

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde_json::json;

use crate::table::{Cell, Row};
use crate::SweepError;

/// Largest journal read back, bytes: 4 GiB, some 1.6 million cases of 2.5 kB (every row
/// is decoded into memory to rebuild the tables).
pub const MAX_JOURNAL_BYTES: u64 = 4 << 30;

/// What a journal belongs to.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    pub fingerprint: String,
    pub cases: u64,
    /// `K/N`, or `None` for the whole sweep.
    pub shard: Option<String>,
}

pub struct Journal {
    path: PathBuf,
    file: Mutex<File>,
}

impl Journal {
    /// Opens (creating if needed) the journal at `path` for `header`, locks it, and returns
    /// it with the rows already in it, by case id.
    pub fn open(path: &Path, header: &Header) -> Result<(Journal, BTreeMap<u64, Row>), SweepError> {
        let io = |what: &str, e: std::io::Error| {
            SweepError::Other(format!(
                "{}: cannot {what} the journal: {e}",
                path.display()
            ))
        };
        // A FIFO there would block the open, a device stream forever: the type first, as
        // for every file the program reads (dynamics::regular_file).
        dynamics::regular_file_kind(path).map_err(|e| {
            SweepError::Other(format!(
                "{}: {e}; a sweep's journal is a file it writes: choose another --out",
                path.display()
            ))
        })?;
        let mut file = OpenOptions::new()
            .read(true)
            .append(true)
            .create(true)
            .open(path)
            .map_err(|e| io("open", e))?;
        lock(&file, path)?;
        let len = file.metadata().map_err(|e| io("read", e))?.len();
        let too_large = |len: u64| {
            SweepError::Other(format!(
                "{}: {}; nothing was run: a sweep this large runs as shards (--shard K/N), \
                 each with a journal of its own",
                path.display(),
                dynamics::FileError::TooLarge {
                    len,
                    limit: MAX_JOURNAL_BYTES,
                    what: "sweep journal",
                }
            ))
        };
        if len > MAX_JOURNAL_BYTES {
            return Err(too_large(len));
        }
        let mut text = String::new();
        // `take`: the file cannot grow past the bound while it is read (it is locked, but
        // the lock is advisory).
        (&mut file)
            .take(MAX_JOURNAL_BYTES + 1)
            .read_to_string(&mut text)
            .map_err(|e| io("read", e))?;
        if text.len() as u64 > MAX_JOURNAL_BYTES {
            return Err(too_large(text.len() as u64));
        }
        // Only complete lines count: a write cut by a crash leaves a tail without '\n'.
        let complete = text.rfind('\n').map_or(0, |i| i + 1);
        if complete < text.len() {
            file.set_len(complete as u64)
                .map_err(|e| io("truncate", e))?;
            file.seek(SeekFrom::End(0)).map_err(|e| io("seek", e))?;
        }
        let mut rows = BTreeMap::new();
        let mut lines = text[..complete].lines().enumerate();
        match lines.next() {
            None => {
                let line = json!({
                    "safetrack_sweep_journal": 1,
                    "fingerprint": header.fingerprint,
                    "cases": header.cases,
                    "shard": header.shard,
                });
                append_line(&mut file, &line.to_string()).map_err(|e| io("write", e))?;
            }
            Some((_, first)) => {
                let found = parse_header(first).ok_or_else(|| {
                    SweepError::Other(format!(
                        "{}:1: not a sweep journal; refusing to touch this folder: choose another --out",
                        path.display()
                    ))
                })?;
                if found != *header {
                    return Err(SweepError::Other(format!(
                        "{}: holds the results of another sweep (fingerprint {} of {} cases{}, this one {} of {} cases{}): \
                         nothing was run; choose another --out, or remove the folder to start over",
                        path.display(),
                        found.fingerprint,
                        found.cases,
                        found.shard.map(|s| format!(", shard {s}")).unwrap_or_default(),
                        header.fingerprint,
                        header.cases,
                        header.shard.clone().map(|s| format!(", shard {s}")).unwrap_or_default(),
                    )));
                }
            }
        }
        for (i, line) in lines {
            let value: serde_json::Value = serde_json::from_str(line).map_err(|e| {
                SweepError::Other(format!(
                    "{}:{}: not a journal row: {e}",
                    path.display(),
                    i + 1
                ))
            })?;
            let row = decode(&value);
            let id = row.as_ref().and_then(|r| match r.get("case_id") {
                Some(Cell::Int(id)) if *id >= 0 && (*id as u64) < header.cases => Some(*id as u64),
                _ => None,
            });
            match (id, row) {
                (Some(id), Some(row)) => {
                    rows.entry(id).or_insert(row);
                }
                _ => {
                    return Err(SweepError::Other(format!(
                        "{}:{}: a journal row without a valid case_id",
                        path.display(),
                        i + 1
                    )))
                }
            }
        }
        Ok((
            Journal {
                path: path.to_path_buf(),
                file: Mutex::new(file),
            },
            rows,
        ))
    }

    /// Appends one finished case and syncs it to disk before returning.
    pub fn append(&self, row: &Row) -> Result<(), SweepError> {
        let line = encode(row).to_string();
        let mut file = self.file.lock().unwrap_or_else(|p| p.into_inner());
        append_line(&mut file, &line).map_err(|e| {
            SweepError::Other(format!(
                "{}: cannot write the journal: {e}",
                self.path.display()
            ))
        })
    }
}

fn append_line(file: &mut File, line: &str) -> std::io::Result<()> {
    // One write of the whole line: a process killed between cases leaves whole lines.
    let mut buf = String::with_capacity(line.len() + 1);
    buf.push_str(line);
    buf.push('\n');
    file.write_all(buf.as_bytes())?;
    file.sync_data()
}

/// A row as a journal line: `{"case_id": N, "cells": [[name, type, text], …]}`, type one of
/// `n` (missing), `b`, `i`, `f`, `s`. Floats are written in Rust's shortest exact form and
/// read back with Rust's exact parser, so a row read from the journal is bit for bit the
/// row that was run.
fn encode(row: &Row) -> serde_json::Value {
    let cells: Vec<serde_json::Value> = row
        .iter()
        .map(|(k, c)| {
            let (t, text) = match c {
                Cell::Null => ("n", String::new()),
                Cell::Bool(b) => ("b", b.to_string()),
                Cell::Int(i) => ("i", i.to_string()),
                Cell::Float(x) => ("f", format!("{x:?}")),
                Cell::Str(s) => ("s", s.clone()),
            };
            json!([k, t, text])
        })
        .collect();
    json!({ "case_id": row.get("case_id").and_then(|c| match c { Cell::Int(i) => Some(*i), _ => None }), "cells": cells })
}

fn decode(v: &serde_json::Value) -> Option<Row> {
    let mut row = Row::new();
    for cell in v.get("cells")?.as_array()? {
        let [k, t, text] = cell.as_array()?.as_slice() else {
            return None;
        };
        let (k, text) = (k.as_str()?.to_string(), text.as_str()?);
        let c = match t.as_str()? {
            "n" => Cell::Null,
            "b" => Cell::Bool(text.parse().ok()?),
            "i" => Cell::Int(text.parse().ok()?),
            // Rust's parser reads `NaN`, `inf` and `-inf` as `{:?}` writes them.
            "f" => Cell::Float(text.parse().ok()?),
            "s" => Cell::Str(text.to_string()),
            _ => return None,
        };
        row.insert(k, c);
    }
    Some(row)
}

fn parse_header(line: &str) -> Option<Header> {
    let v: serde_json::Value = serde_json::from_str(line).ok()?;
    if v.get("safetrack_sweep_journal")?.as_u64()? != 1 {
        return None;
    }
    Some(Header {
        fingerprint: v.get("fingerprint")?.as_str()?.to_string(),
        cases: v.get("cases")?.as_u64()?,
        shard: v.get("shard")?.as_str().map(String::from),
    })
}

/// An exclusive advisory lock held as long as the file is open (released by the kernel
/// when the process dies, even by kill -9).
#[cfg(unix)]
fn lock(file: &File, path: &Path) -> Result<(), SweepError> {
    use std::os::unix::io::AsRawFd;
    // SAFETY: flock on a descriptor this File owns; no memory is passed.
    let rc = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
    if rc == 0 {
        return Ok(());
    }
    let e = std::io::Error::last_os_error();
    if e.raw_os_error() == Some(libc::EWOULDBLOCK) {
        return Err(SweepError::Other(format!(
            "{}: another sweep is writing this folder now; nothing was run",
            path.display()
        )));
    }
    // A filesystem without locks (some network mounts): go on unlocked.
    Ok(())
}

#[cfg(not(unix))]
fn lock(_file: &File, _path: &Path) -> Result<(), SweepError> {
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> Header {
        Header {
            fingerprint: "abc".into(),
            cases: 3,
            shard: None,
        }
    }

    fn row(id: i64) -> Row {
        Row::from([
            ("case_id".to_string(), Cell::Int(id)),
            ("x".to_string(), Cell::Float(0.5)),
        ])
    }

    #[test]
    fn torn_last_line_is_dropped_and_duplicates_keep_the_first() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("journal.jsonl");
        {
            let (j, rows) = Journal::open(&path, &header()).unwrap();
            assert!(rows.is_empty());
            j.append(&row(0)).unwrap();
            j.append(&row(2)).unwrap();
        }
        // A second copy of case 0 and a line cut short, as a crash mid-write would leave.
        let mut f = OpenOptions::new().append(true).open(&path).unwrap();
        f.write_all(b"{\"case_id\":0,\"cells\":[[\"case_id\",\"i\",\"0\"],[\"x\",\"f\",\"9.0\"]]}\n{\"case_id\":1,\"ce")
            .unwrap();
        drop(f);
        let (j, rows) = Journal::open(&path, &header()).unwrap();
        assert_eq!(rows.keys().copied().collect::<Vec<_>>(), [0, 2]);
        assert_eq!(rows[&0]["x"], Cell::Float(0.5));
        j.append(&row(1)).unwrap();
        drop(j);
        let (_, rows) = Journal::open(&path, &header()).unwrap();
        assert_eq!(rows.keys().copied().collect::<Vec<_>>(), [0, 1, 2]);
    }

    #[test]
    fn floats_read_back_bit_for_bit() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("journal.jsonl");
        let xs = [
            0.1 + 0.2,
            1e-300,
            -5e-324,
            123456.789e10,
            f64::NAN,
            f64::INFINITY,
        ];
        let mut r = row(0);
        for (i, x) in xs.iter().enumerate() {
            r.insert(format!("x{i}"), Cell::Float(*x));
        }
        Journal::open(&path, &header())
            .unwrap()
            .0
            .append(&r)
            .unwrap();
        let (_, rows) = Journal::open(&path, &header()).unwrap();
        for (i, x) in xs.iter().enumerate() {
            let Cell::Float(y) = rows[&0][&format!("x{i}")] else {
                panic!()
            };
            assert_eq!(x.to_bits(), y.to_bits(), "x{i}");
        }
    }

    #[test]
    fn another_sweep_and_a_second_writer_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("journal.jsonl");
        let (j, _) = Journal::open(&path, &header()).unwrap();
        let e = Journal::open(&path, &header()).err().unwrap().to_string();
        assert!(e.contains("another sweep is writing"), "{e}");
        drop(j);
        let other = Header {
            fingerprint: "def".into(),
            ..header()
        };
        let e = Journal::open(&path, &other).err().unwrap().to_string();
        assert!(e.contains("another sweep"), "{e}");
    }

    /// Issue 22: a journal is read with a size limit, as every file the program reads; a
    /// larger one is refused, unread, naming the file, its size, the limit and the fix.
    #[test]
    fn a_journal_over_its_size_limit_is_refused_unread() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("journal.jsonl");
        // Sparse: nothing is written.
        File::create(&path)
            .unwrap()
            .set_len(MAX_JOURNAL_BYTES + (1 << 29))
            .unwrap();
        let e = Journal::open(&path, &header())
            .err()
            .expect("refused")
            .to_string();
        assert!(
            e.contains(
                "journal.jsonl: is 4.5 GiB, over the 4 GiB a sweep journal may be; nothing was run"
            ) && e.contains("--shard K/N"),
            "{e}"
        );
        assert!(!e.contains('\n'));
    }

    /// Issue 22: a FIFO where the journal goes blocked the open; refused by its type.
    #[cfg(unix)]
    #[test]
    fn a_journal_path_that_is_a_fifo_is_refused_without_blocking() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("journal.jsonl");
        let made = std::process::Command::new("mkfifo").arg(&path).status();
        assert!(made.is_ok_and(|s| s.success()), "mkfifo");
        let header = Header {
            fingerprint: "f".into(),
            cases: 1,
            shard: None,
        };
        let e = Journal::open(&path, &header)
            .err()
            .expect("refused")
            .to_string();
        assert!(
            e.contains(
                "journal.jsonl: is a FIFO (named pipe), not a regular file; a sweep's journal"
            ),
            "{e}"
        );
    }
}
