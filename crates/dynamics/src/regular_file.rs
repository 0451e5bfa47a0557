//! The one way the program reads a file a user names (a URDF, a mesh, a scenario, a sweep
//! file): only a regular file is opened, and at most a stated number of bytes of it. A
//! FIFO would block the open until a writer comes, `/dev/zero` would stream forever, a
//! directory or a socket cannot be read: each is refused by its type, before any read, in
//! one line a caller puts after the file's name.

use std::io::Read;
use std::path::Path;

/// Why a file was not read; `Display` is the problem alone (`is a FIFO (named pipe), not
/// a regular file`), for the caller to put after the file's name and role.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    #[error("cannot be read: {}", crate::error::one_line(&.0.to_string()))]
    Io(#[source] std::io::Error),
    /// A directory, a FIFO, a device or a socket: its kind in words.
    #[error("is {0}, not a regular file")]
    NotRegular(&'static str),
    /// Over `limit` bytes (`len` is what the file claims, or what was read past the limit).
    #[error("is {}, over the {} a {what} may be", size(*.len), size(*.limit))]
    TooLarge {
        len: u64,
        limit: u64,
        what: &'static str,
    },
}

/// `n` bytes in the unit a person reads: `64 MiB`, `1.5 MiB`, `2 GiB`, `900 bytes`.
pub fn size(n: u64) -> String {
    const MIB: u64 = 1 << 20;
    const GIB: u64 = 1 << 30;
    if n >= GIB && n.is_multiple_of(GIB) {
        format!("{} GiB", n / GIB)
    } else if n >= GIB {
        format!("{:.1} GiB", n as f64 / GIB as f64)
    } else if n >= MIB && n.is_multiple_of(MIB) {
        format!("{} MiB", n / MIB)
    } else if n >= MIB {
        format!("{:.1} MiB", n as f64 / MIB as f64)
    } else {
        format!("{n} bytes")
    }
}

/// Reads the regular file `path`, at most `limit` bytes; `what` names the kind of file in
/// the size refusal (`a scenario file may be`).
pub fn read_regular_file(
    path: &Path,
    limit: u64,
    what: &'static str,
) -> Result<Vec<u8>, FileError> {
    let (file, len) = open_regular_file(path)?;
    if len > limit {
        return Err(FileError::TooLarge { len, limit, what });
    }
    let mut bytes = Vec::with_capacity(len.min(limit.saturating_add(1)) as usize);
    // `take` bounds the read even if the file grows meanwhile (or lies about its size, as
    // files under /proc do).
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(FileError::Io)?;
    if bytes.len() as u64 > limit {
        return Err(FileError::TooLarge {
            len: bytes.len() as u64,
            limit,
            what,
        });
    }
    Ok(bytes)
}

/// Opens the regular file `path` for a caller that streams it, and returns it with its
/// size (bytes, as its metadata says): refused by its type, before the open, as
/// [`read_regular_file`] does. The caller bounds what it reads (`Read::take`).
pub fn open_regular_file(path: &Path) -> Result<(std::fs::File, u64), FileError> {
    let meta = std::fs::metadata(path).map_err(FileError::Io)?;
    kind(&meta)?;
    let file = std::fs::File::open(path).map_err(FileError::Io)?;
    // The path may have been replaced between the two calls: check what was opened. (A
    // FIFO swapped in within that window would still block the open itself; std has no
    // portable non-blocking open, and the window is two system calls wide.)
    let meta = file.metadata().map_err(FileError::Io)?;
    kind(&meta)?;
    Ok((file, meta.len()))
}

/// [`read_regular_file`] of UTF-8 text; a file that is not is an I/O error of kind
/// `InvalidData` naming the offset.
pub fn read_regular_text(path: &Path, limit: u64, what: &'static str) -> Result<String, FileError> {
    let bytes = read_regular_file(path, limit, what)?;
    String::from_utf8(bytes).map_err(|e| {
        FileError::Io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        ))
    })
}

/// Whether `path` is a regular file, and if not what it is: for a caller that names a file
/// for later (`Ok(false)`: nothing there).
pub fn regular_file_kind(path: &Path) -> Result<bool, FileError> {
    match std::fs::metadata(path) {
        Ok(meta) => kind(&meta).map(|()| true),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(false),
        Err(e) => Err(FileError::Io(e)),
    }
}

/// Refuses directories, devices, FIFOs and sockets by their type.
fn kind(meta: &std::fs::Metadata) -> Result<(), FileError> {
    let t = meta.file_type();
    if t.is_file() {
        Ok(())
    } else if t.is_dir() {
        Err(FileError::NotRegular("a directory"))
    } else {
        Err(FileError::NotRegular(special_file_kind(&t)))
    }
}

#[cfg(unix)]
fn special_file_kind(t: &std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if t.is_fifo() {
        "a FIFO (named pipe)"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "a special file"
    }
}

#[cfg(not(unix))]
fn special_file_kind(_: &std::fs::FileType) -> &'static str {
    "a special file"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_regular_files_within_the_limit_are_read() {
        let dir = std::env::temp_dir().join(format!("safetrack-regular-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = read_regular_file(&dir, 10, "test file").unwrap_err();
        assert_eq!(e.to_string(), "is a directory, not a regular file");
        let f = dir.join("f");
        std::fs::write(&f, "0123456789a").unwrap();
        let e = read_regular_file(&f, 10, "test file").unwrap_err();
        assert_eq!(
            e.to_string(),
            "is 11 bytes, over the 10 bytes a test file may be"
        );
        assert_eq!(read_regular_file(&f, 11, "test file").unwrap().len(), 11);
        assert!(regular_file_kind(&f).unwrap());
        assert!(!regular_file_kind(&dir.join("none")).unwrap());
        #[cfg(unix)]
        {
            let e = read_regular_file(Path::new("/dev/zero"), 10, "test file").unwrap_err();
            assert_eq!(e.to_string(), "is a character device, not a regular file");
            let fifo = dir.join("pipe");
            let made = std::process::Command::new("mkfifo").arg(&fifo).status();
            if made.is_ok_and(|s| s.success()) {
                // Refused by its type before the open: this returns, it does not block.
                let e = read_regular_file(&fifo, 10, "test file").unwrap_err();
                assert_eq!(e.to_string(), "is a FIFO (named pipe), not a regular file");
                assert!(regular_file_kind(&fifo).is_err());
            }
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
