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

/// A staging folder for the output folder `out`; removed when dropped (on error too), so
/// only a killed process leaves one behind, and the next [`Staging::new`] removes it.
#[derive(Debug)]
pub struct Staging {
    dir: PathBuf,
    out: PathBuf,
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
        Ok(Staging {
            dir,
            out: out.to_path_buf(),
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

/// The process id of a staging folder of output `name`: `.NAME.partial-PID-STAMP`.
fn staging_pid(file_name: &str, name: &str) -> Option<u32> {
    let rest = file_name.strip_prefix(&format!(".{name}.partial-"))?;
    let (pid, stamp) = rest.split_once('-')?;
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if !(digits(pid) && digits(stamp)) {
        return None;
    }
    pid.parse().ok()
}

/// Whether process `pid` may be running. Without /proc nothing can be told, so every
/// process counts as running and no staging folder is removed.
fn running(pid: u32) -> bool {
    if pid == std::process::id() || !Path::new("/proc/self").exists() {
        return true;
    }
    Path::new("/proc").join(pid.to_string()).exists()
}

/// Removes, from `dir`, the staging folders of output `name` left by processes no longer
/// running (killed before they could clean up). Best effort: one that cannot be removed
/// stays, hidden, and does not stop the run.
fn remove_stale(dir: &Path, name: &str) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(pid) = staging_pid(&file_name.to_string_lossy(), name) else {
            continue;
        };
        // A symlink of that name is not ours to follow.
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if is_dir && !running(pid) {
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

    #[test]
    fn only_staging_folders_of_dead_processes_are_removed() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("res");
        fs::create_dir(&out).unwrap();
        // Above any pid_max (2^22): never a running process.
        let dead = ".res.partial-4999999-17";
        let alive = format!(".res.partial-{}-17", std::process::id());
        let others = [
            ".res.partial-notes",
            ".other.partial-4999999-17",
            "res.partial-4999999-1",
        ];
        for dir in [tmp.path(), out.as_path()] {
            for name in [dead, alive.as_str()].into_iter().chain(others) {
                fs::create_dir(dir.join(name)).unwrap();
                fs::write(dir.join(name).join("f"), "x").unwrap();
            }
        }
        // A dead one that is a file is not a staging folder either.
        fs::write(out.join(".res.partial-4999998-1"), "x").unwrap();
        drop(Staging::new(&out).unwrap());
        let mut want: Vec<String> = others.iter().map(|s| s.to_string()).collect();
        want.push(alive.clone());
        want.push("res".into());
        want.sort();
        assert_eq!(names(tmp.path()), want);
        want.retain(|n| n != "res");
        want.push(".res.partial-4999998-1".into());
        want.sort();
        assert_eq!(names(&out), want);
        assert_eq!(staging_pid(".res.partial-12-34", "res"), Some(12));
        assert_eq!(staging_pid(".res.partial-12-", "res"), None);
        assert_eq!(staging_pid(".res.partial--34", "res"), None);
    }
}
