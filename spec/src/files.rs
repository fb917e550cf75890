//! Bounded reading of the files a spec names (the spec itself, a URDF, a
//! CSV trajectory, a DBC): regular files only, the size checked on the
//! opened file before reading, and the read itself bounded, so `/dev/zero`,
//! a named pipe, a directory or a file that grows while it is read cannot
//! hang the checker or exhaust memory.

use std::fmt;
use std::fs::{File, OpenOptions};
use std::io::Read;
use std::path::Path;

/// Largest file a spec may name (URDF, CSV trajectory, DBC): the spec's own
/// limit, [`crate::node::MAX_INPUT_BYTES`]. A URDF or DBC is tens of kB; a
/// CSV at this size holds some 100 000 samples.
pub const MAX_FILE_BYTES: u64 = crate::node::MAX_INPUT_BYTES as u64;

/// Why a file was not read.
#[derive(Debug)]
pub enum FileError {
    /// The operating system refused (missing, permissions, …).
    Io(std::io::Error),
    /// Not a regular file; the payload says what it is ("a directory").
    NotRegular(&'static str),
    /// Larger than the limit (measured on the opened file).
    TooLarge {
        /// The file's size.
        size: u64,
        /// The limit.
        limit: u64,
    },
    /// Within the limit when opened, past it while being read.
    Grew {
        /// The limit.
        limit: u64,
    },
    /// The contents are not UTF-8 text.
    NotUtf8 {
        /// Bytes before the first invalid one.
        valid_up_to: usize,
        /// The valid prefix (for locating the bad byte in the text).
        prefix: String,
    },
}

/// A byte count for people: `52428800 bytes (50.0 MiB)`.
pub fn human_bytes(n: u64) -> String {
    const MIB: f64 = 1024.0 * 1024.0;
    if n >= 1024 * 1024 {
        format!("{n} bytes ({:.1} MiB)", n as f64 / MIB)
    } else if n >= 1024 {
        format!("{n} bytes ({:.1} KiB)", n as f64 / 1024.0)
    } else {
        format!("{n} bytes")
    }
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FileError::Io(e) => write!(f, "{e}"),
            FileError::NotRegular(what) => write!(f, "it is {what}, not a regular file"),
            FileError::Grew { limit } => write!(
                f,
                "it grew past the limit of {} while being read",
                human_bytes(*limit)
            ),
            FileError::TooLarge { size, limit } => write!(
                f,
                "it is {}; the limit is {}",
                human_bytes(*size),
                human_bytes(*limit)
            ),
            FileError::NotUtf8 { valid_up_to, .. } => {
                write!(f, "byte {valid_up_to} is not valid UTF-8")
            }
        }
    }
}

impl std::error::Error for FileError {}

#[cfg(unix)]
fn kind_of(t: std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if t.is_dir() {
        "a directory"
    } else if t.is_fifo() {
        "a named pipe (FIFO)"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    }
}

#[cfg(not(unix))]
fn kind_of(t: std::fs::FileType) -> &'static str {
    if t.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}

/// Opens without blocking: a FIFO put in place after the type check must
/// not hang `open` waiting for a writer (O_NONBLOCK has no effect on
/// regular files).
fn open(path: &Path) -> std::io::Result<File> {
    let mut options = OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    options.open(path)
}

/// Reads a regular file of at most `limit` bytes as UTF-8 text.
///
/// The type is checked before opening (a FIFO would block `open`), then the
/// opened file is checked again (type and size, `fstat`), and the read is
/// bounded to `limit + 1` bytes, so a file that grows meanwhile is refused
/// instead of read.
pub fn read_text(path: &Path, limit: u64) -> Result<String, FileError> {
    let link = std::fs::symlink_metadata(path).map_err(FileError::Io)?;
    let meta = match std::fs::metadata(path) {
        Ok(m) => m,
        Err(e) if link.file_type().is_symlink() && e.kind() == std::io::ErrorKind::NotFound => {
            return Err(FileError::NotRegular(
                "a symbolic link to a file that does not exist",
            ));
        }
        Err(e) => return Err(FileError::Io(e)),
    };
    if !meta.is_file() {
        return Err(FileError::NotRegular(kind_of(meta.file_type())));
    }
    if meta.len() > limit {
        return Err(FileError::TooLarge {
            size: meta.len(),
            limit,
        });
    }
    let file = open(path).map_err(FileError::Io)?;
    let meta = file.metadata().map_err(FileError::Io)?;
    if !meta.is_file() {
        return Err(FileError::NotRegular(kind_of(meta.file_type())));
    }
    if meta.len() > limit {
        return Err(FileError::TooLarge {
            size: meta.len(),
            limit,
        });
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(FileError::Io)?;
    if bytes.len() as u64 > limit {
        return Err(FileError::Grew { limit });
    }
    String::from_utf8(bytes).map_err(|e| {
        let valid_up_to = e.utf8_error().valid_up_to();
        let prefix = String::from_utf8_lossy(&e.as_bytes()[..valid_up_to]).into_owned();
        FileError::NotUtf8 {
            valid_up_to,
            prefix,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limit_is_inclusive_and_utf8_is_checked() {
        let dir = std::env::temp_dir().join(format!("hydrac-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let at = dir.join("ten");
        std::fs::write(&at, "0123456789").unwrap();
        assert_eq!(read_text(&at, 10).unwrap(), "0123456789");
        let e = read_text(&at, 9).unwrap_err();
        assert_eq!(e.to_string(), "it is 10 bytes; the limit is 9 bytes");
        std::fs::write(&at, b"ab\xffc").unwrap();
        assert!(matches!(
            read_text(&at, 10),
            Err(FileError::NotUtf8 { valid_up_to: 2, .. })
        ));
        assert!(matches!(
            read_text(&dir.join("none"), 10),
            Err(FileError::Io(_))
        ));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
