//! Outputs are written into a hidden staging folder and moved into place only when
//! complete, so a failure never leaves half-written files behind, and nothing the user
//! keeps in the output folder is touched unless the run writes a file of that name.
//!
//! The staging folder lives on the output's own filesystem, so the final moves are renames
//! (an output folder that is a mount point would otherwise fail with "Invalid cross-device
//! link"): inside the output folder when it exists, beside it when it does not (the rename
//! then creates it on the parent's filesystem). A subfolder of the output that is itself a
//! mount point is still reached by copying, into a temporary file renamed over the target.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use crate::ReportError;

/// The file inside each staging folder that says it is safetrack's, held locked (`flock`)
/// by the process writing it for as long as it lives. A folder whose lock can be taken was
/// left by a process that died (the kernel drops the lock with it, whatever its PID
/// namespace or host, on file systems that share locks); a folder without this file is
/// not provably ours and is never removed.
const LOCK_FILE: &str = ".safetrack-staging.lock";

/// A staging folder for the output folder `out`; removed when dropped (on error too), so
/// only a killed process leaves one behind, and the next [`Staging::new`] removes it.
#[derive(Debug)]
pub struct Staging {
    dir: PathBuf,
    out: PathBuf,
    /// The locked [`LOCK_FILE`]: held until the staging folder is gone.
    _lock: fs::File,
}

impl Staging {
    /// Creates the staging folder for `out` (which must be a folder or not exist), after
    /// removing the stale ones of runs no longer alive.
    pub fn new(out: &Path) -> Result<Staging, ReportError> {
        if out.exists() && !out.is_dir() {
            return Err(ReportError::NotAFolder {
                path: out.to_path_buf(),
            });
        }
        let name = out
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let parent = match out.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        remove_stale(&parent, &name);
        let home = if out.is_dir() {
            remove_stale(out, &name);
            out.to_path_buf()
        } else {
            fs::create_dir_all(&parent).map_err(|e| ReportError::io(&parent, e))?;
            parent
        };
        let stamp = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0);
        let dir = home.join(format!(".{name}.partial-{}-{stamp}", std::process::id()));
        fs::create_dir(&dir).map_err(|e| ReportError::io(&dir, e))?;
        let lock = match lock_folder(&dir) {
            Ok(lock) => lock,
            Err(e) => {
                let _ = fs::remove_dir_all(&dir);
                return Err(ReportError::io(&dir.join(LOCK_FILE), e));
            }
        };
        Ok(Staging {
            dir,
            out: out.to_path_buf(),
            _lock: lock,
        })
    }

    /// The folder to write into.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// A new subfolder of the staging folder.
    pub fn subfolder(&self, name: &str) -> Result<PathBuf, ReportError> {
        let sub = self.dir.join(name);
        fs::create_dir(&sub).map_err(|e| ReportError::io(&sub, e))?;
        Ok(sub)
    }

    /// Moves everything staged into the output folder: a missing output folder is the
    /// staging folder renamed; into an existing one the staged files are merged, folder by
    /// folder, replacing only files of the same name. Refused before anything moves if a
    /// staged file meets a folder of its name or the other way round.
    pub fn commit(self) -> Result<(), ReportError> {
        // The lock file is not an output. Unlinked, the folder is no longer one the cleanup
        // of another run would look at (the lock stays on the open file meanwhile).
        let marker = self.dir.join(LOCK_FILE);
        fs::remove_file(&marker).map_err(|e| ReportError::io(&marker, e))?;
        if !self.out.exists() {
            match fs::rename(&self.dir, &self.out) {
                Ok(()) => return Ok(()),
                // Created meanwhile, or (never on the same filesystem) across devices:
                // merge file by file instead.
                Err(_) if self.out.is_dir() => {}
                Err(e) if e.kind() == io::ErrorKind::CrossesDevices => {
                    fs::create_dir(&self.out).map_err(|e| ReportError::io(&self.out, e))?;
                }
                Err(e) => return Err(ReportError::moving(&self.dir, &self.out, false, e)),
            }
        }
        check_conflicts(&self.dir, &self.out)?;
        merge(&self.dir, &self.out)
        // Drop removes the emptied staging folder.
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        // After a commit by rename the path no longer exists: nothing to remove.
        let _ = fs::remove_dir_all(&self.dir);
    }
}

/// Writes into a fresh staging folder with `fill`, then moves it into `out` (see
/// [`Staging::commit`]). On error the staging folder is removed and `out` is untouched.
pub fn write_atomically(
    out: &Path,
    fill: impl FnOnce(&Path) -> Result<(), ReportError>,
) -> Result<(), ReportError> {
    let staging = Staging::new(out)?;
    fill(staging.path())?;
    staging.commit()
}

/// Creates the locked [`LOCK_FILE`] in the new folder `dir`. It is locked under a
/// temporary name and then renamed into place, so that no other process ever sees the
/// marker unlocked while this one lives.
fn lock_folder(dir: &Path) -> io::Result<fs::File> {
    let tmp = dir.join(format!("{LOCK_FILE}.new"));
    let file = fs::File::create(&tmp)?;
    file.lock()?;
    io::Write::write_all(
        &mut &file,
        b"safetrack staging folder: removed by the next run to this output once no process \
          holds this file's lock\n",
    )?;
    fs::rename(&tmp, dir.join(LOCK_FILE))?;
    Ok(file)
}

/// Whether `file_name` is a staging folder's name for output `name`:
/// `.NAME.partial-PID-STAMP` (a first filter: the lock decides).
fn is_staging_name(file_name: &str, name: &str) -> bool {
    let Some(rest) = file_name.strip_prefix(&format!(".{name}.partial-")) else {
        return false;
    };
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    rest.split_once('-')
        .is_some_and(|(pid, stamp)| digits(pid) && digits(stamp))
}

/// The lock of the staging folder `dir`, taken, if the folder is provably dead: it holds
/// our [`LOCK_FILE`] and its lock can be taken. A folder without it (a user's own folder of
/// a matching name), one whose lock is held (a live run, in this PID namespace or another,
/// on this host or another) and one whose lock cannot be tried (a file system without
/// locks) are left. The caller removes the folder while it holds the returned lock.
fn dead_lock(dir: &Path) -> Option<fs::File> {
    let marker = dir.join(LOCK_FILE);
    // A symlink in its place is not ours to follow.
    if !fs::symlink_metadata(&marker).is_ok_and(|m| m.is_file()) {
        return None;
    }
    let file = fs::File::open(&marker).ok()?;
    file.try_lock().ok()?;
    Some(file)
}

/// Removes, from `dir`, the staging folders of output `name` left by processes that died
/// (killed before they could clean up). Best effort: one that cannot be removed stays,
/// hidden, and does not stop the run.
fn remove_stale(dir: &Path, name: &str) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        if !is_staging_name(&entry.file_name().to_string_lossy(), name) {
            continue;
        }
        // A symlink of that name is not ours to follow.
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if !is_dir {
            continue;
        }
        if let Some(_held) = dead_lock(&entry.path()) {
            let _ = fs::remove_dir_all(entry.path());
        }
    }
}

/// A staged file over an existing folder, or a staged folder over an existing file, would
/// lose the user's entry: refuse before moving anything.
fn check_conflicts(from: &Path, to: &Path) -> Result<(), ReportError> {
    for entry in fs::read_dir(from).map_err(|e| ReportError::io(from, e))? {
        let entry = entry.map_err(|e| ReportError::io(from, e))?;
        let target = to.join(entry.file_name());
        let staged_dir = entry
            .file_type()
            .map_err(|e| ReportError::io(&entry.path(), e))?
            .is_dir();
        let Ok(existing) = fs::metadata(&target) else {
            continue;
        };
        match (staged_dir, existing.is_dir()) {
            (true, true) => check_conflicts(&entry.path(), &target)?,
            (true, false) => return Err(ReportError::NotAFolder { path: target }),
            (false, true) => return Err(ReportError::NotAFile { path: target }),
            (false, false) => {}
        }
    }
    Ok(())
}

/// Moves every entry of `from` into `to`: folders merged recursively, files replaced.
fn merge(from: &Path, to: &Path) -> Result<(), ReportError> {
    for entry in fs::read_dir(from).map_err(|e| ReportError::io(from, e))? {
        let entry = entry.map_err(|e| ReportError::io(from, e))?;
        let (source, target) = (entry.path(), to.join(entry.file_name()));
        let is_dir = entry
            .file_type()
            .map_err(|e| ReportError::io(&source, e))?
            .is_dir();
        if is_dir && target.is_dir() {
            merge(&source, &target)?;
        } else if is_dir {
            match fs::rename(&source, &target) {
                Ok(()) => {}
                Err(e) if e.kind() == io::ErrorKind::CrossesDevices => {
                    fs::create_dir(&target).map_err(|e| ReportError::io(&target, e))?;
                    merge(&source, &target)?;
                }
                Err(e) => return Err(ReportError::moving(&source, &target, false, e)),
            }
        } else {
            move_file(&source, &target)?;
        }
    }
    Ok(())
}

/// Renames `from` over `to`; across filesystems (`to` inside a mount point below the
/// output folder) copies it into a temporary file beside `to` and renames that, so `to`
/// is still replaced in one step.
fn move_file(from: &Path, to: &Path) -> Result<(), ReportError> {
    match fs::rename(from, to) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == io::ErrorKind::CrossesDevices => {
            let name = to.file_name().unwrap_or_default().to_string_lossy();
            let tmp = to.with_file_name(format!(".{name}.partial-{}", std::process::id()));
            let copied = fs::copy(from, &tmp).and_then(|_| fs::rename(&tmp, to));
            if copied.is_err() {
                let _ = fs::remove_file(&tmp);
            }
            copied.map_err(|e| ReportError::moving(from, to, true, e))
        }
        Err(e) => Err(ReportError::moving(from, to, false, e)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[cfg(unix)]
    fn device(p: &Path) -> u64 {
        use std::os::unix::fs::MetadataExt;
        fs::metadata(p).unwrap().dev()
    }

    #[test]
    fn an_existing_output_folder_holds_its_own_staging() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("res");
        fs::create_dir(&out).unwrap();
        let staging = Staging::new(&out).unwrap();
        assert_eq!(staging.path().parent(), Some(out.as_path()));
        #[cfg(unix)]
        assert_eq!(device(staging.path()), device(&out));
        fs::write(staging.path().join("a.txt"), "new").unwrap();
        staging.commit().unwrap();
        assert_eq!(names(&out), vec!["a.txt"]);
    }

    #[test]
    fn a_missing_output_folder_is_the_staging_folder_renamed() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("deep/res");
        let staging = Staging::new(&out).unwrap();
        assert_eq!(staging.path().parent(), out.parent());
        fs::write(staging.path().join("a.txt"), "new").unwrap();
        staging.commit().unwrap();
        assert_eq!(names(&out), vec!["a.txt"]);
        assert_eq!(names(&tmp.path().join("deep")), vec!["res"]);
    }

    #[test]
    fn merging_replaces_only_the_files_written() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("res");
        fs::create_dir_all(out.join("sub")).unwrap();
        fs::write(out.join("sub/notes.txt"), "mine").unwrap();
        fs::write(out.join("sub/a.txt"), "old").unwrap();
        fs::write(out.join("top.txt"), "mine too").unwrap();
        write_atomically(&out, |stage| {
            fs::create_dir(stage.join("sub")).unwrap();
            fs::write(stage.join("sub/a.txt"), "new").unwrap();
            fs::write(stage.join("b.txt"), "new").unwrap();
            Ok(())
        })
        .unwrap();
        assert_eq!(names(&out), vec!["b.txt", "sub", "top.txt"]);
        assert_eq!(names(&out.join("sub")), vec!["a.txt", "notes.txt"]);
        assert_eq!(fs::read_to_string(out.join("sub/a.txt")).unwrap(), "new");
        assert_eq!(
            fs::read_to_string(out.join("sub/notes.txt")).unwrap(),
            "mine"
        );
    }

    #[test]
    fn a_file_over_a_folder_is_refused_before_anything_moves() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("res");
        fs::create_dir_all(out.join("b.txt")).unwrap();
        let err = write_atomically(&out, |stage| {
            fs::write(stage.join("a.txt"), "new").unwrap();
            fs::write(stage.join("b.txt"), "new").unwrap();
            Ok(())
        })
        .unwrap_err();
        assert!(err.to_string().contains("b.txt"), "{err}");
        assert!(err.to_string().contains("is a folder"), "{err}");
        assert_eq!(names(&out), vec!["b.txt"]);
        assert!(out.join("b.txt").is_dir());
    }

    #[test]
    fn a_failed_fill_leaves_nothing() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("res");
        fs::create_dir(&out).unwrap();
        fs::write(out.join("keep.txt"), "x").unwrap();
        let err = write_atomically(&out, |stage| {
            fs::write(stage.join("a.txt"), "new").unwrap();
            Err(ReportError::NotAFolder {
                path: stage.to_path_buf(),
            })
        });
        assert!(err.is_err());
        assert_eq!(names(&out), vec!["keep.txt"]);
        assert_eq!(names(tmp.path()), vec!["res"]);
    }

    /// A staging folder as a run leaves it: our lock file inside, and a file.
    fn staging_folder(dir: &Path, name: &str) -> PathBuf {
        let d = dir.join(name);
        fs::create_dir(&d).unwrap();
        fs::write(d.join(LOCK_FILE), "").unwrap();
        fs::write(d.join("log.csv"), "x").unwrap();
        d
    }

    /// Issue 22: the cleanup went by the name and a PID it could not see across PID
    /// namespaces or hosts. Only a folder with our lock file whose lock is free is removed:
    /// never a user's folder of a matching name, never a live run's (its lock held, here
    /// by this test through a second open file, as a process elsewhere would hold it).
    #[test]
    fn only_staging_folders_whose_lock_is_free_are_removed() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("res");
        fs::create_dir(&out).unwrap();
        let mut held = Vec::new();
        for dir in [tmp.path(), out.as_path()] {
            staging_folder(dir, ".res.partial-4999999-17");
            let live = staging_folder(dir, ".res.partial-1-17");
            let lock = fs::File::open(live.join(LOCK_FILE)).unwrap();
            lock.lock().unwrap();
            held.push(lock);
            // A user's folder of a staging name, with a dead PID, and other names.
            for name in [
                ".res.partial-4999999-1",
                ".res.partial-notes",
                ".other.partial-4999999-17",
                "res.partial-4999999-1",
            ] {
                fs::create_dir(dir.join(name)).unwrap();
                fs::write(dir.join(name).join("f"), "x").unwrap();
            }
            // A symlink where the lock file would be is not followed.
            let linked = dir.join(".res.partial-4999998-2");
            fs::create_dir(&linked).unwrap();
            #[cfg(unix)]
            std::os::unix::fs::symlink(out.join("nowhere"), linked.join(LOCK_FILE)).unwrap();
        }
        // A dead one that is a file is not a staging folder either.
        fs::write(out.join(".res.partial-4999998-1"), "x").unwrap();
        let staging = Staging::new(&out).unwrap();
        // Its own is locked: another run's cleanup leaves it.
        remove_stale(&out, "res");
        assert!(staging.path().join(LOCK_FILE).is_file());
        drop(staging);
        let kept = [
            ".other.partial-4999999-17",
            ".res.partial-1-17",
            ".res.partial-4999998-2",
            ".res.partial-4999999-1",
            ".res.partial-notes",
            "res.partial-4999999-1",
        ];
        let mut want: Vec<String> = kept.iter().map(|s| s.to_string()).collect();
        want.push("res".into());
        want.sort();
        assert_eq!(names(tmp.path()), want);
        want.retain(|n| n != "res");
        want.push(".res.partial-4999998-1".into());
        want.sort();
        assert_eq!(names(&out), want);
        assert_eq!(
            fs::read_to_string(out.join(".res.partial-4999999-1/f")).unwrap(),
            "x"
        );
        // Once the live run ends (its lock released), its folder goes with the next run.
        drop(held);
        drop(Staging::new(&out).unwrap());
        assert!(!out.join(".res.partial-1-17").exists());
        assert!(is_staging_name(".res.partial-12-34", "res"));
        assert!(!is_staging_name(".res.partial-12-", "res"));
        assert!(!is_staging_name(".res.partial--34", "res"));
    }

    /// The lock file is the staging folder's, never an output: a commit by rename and one
    /// by merge leave none in the output folder.
    #[test]
    fn the_lock_file_never_reaches_the_output() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("res");
        for _ in 0..2 {
            write_atomically(&out, |d| {
                fs::write(d.join("a.txt"), "a").map_err(|e| ReportError::io(d, e))
            })
            .unwrap();
            assert_eq!(names(&out), vec!["a.txt".to_string()]);
        }
    }
}
