//! Bounded input: every file agripath reads (scenarios, elevation models, radar scans,
//! plans, vectors, jobs) goes through [`open_plain`] and [`read_limited`], so a path that is
//! a device (`/dev/zero`), a pipe or a folder is refused with a clear error instead of
//! blocking or reading forever, and a file larger than its kind's limit is refused while it
//! is read, before it fills memory.

use std::fs::File;
use std::io::Read;
use std::path::Path;

/// Why an input could not be read.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The file could not be opened or read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A device, pipe, socket or folder where a file was expected.
    #[error("{path}: not a plain file ({kind}); give a file")]
    NotAFile {
        /// The file.
        path: String,
        /// What it is.
        kind: &'static str,
    },
    /// More bytes than the limit for its kind.
    #[error("{path}: larger than the limit of {limit} bytes for {what}")]
    TooLarge {
        /// The file.
        path: String,
        /// The limit, bytes.
        limit: u64,
        /// What kind of input.
        what: &'static str,
    },
}

/// What a path is, when it is not a plain file.
fn kind(meta: &std::fs::Metadata) -> Option<&'static str> {
    use std::os::unix::fs::FileTypeExt;
    let t = meta.file_type();
    if t.is_file() {
        None
    } else if t.is_dir() {
        Some("a folder")
    } else if t.is_fifo() {
        Some("a pipe")
    } else if t.is_char_device() || t.is_block_device() {
        Some("a device")
    } else if t.is_socket() {
        Some("a socket")
    } else {
        Some("not a regular file")
    }
}

/// Opens `path` for reading if it is (or links to) a plain file, checking first, so that a
/// pipe is never opened (opening one blocks until a writer comes); returns it with its size.
pub fn open_plain(path: &Path) -> Result<(File, u64), InputError> {
    let name = || path.display().to_string();
    let meta = std::fs::metadata(path).map_err(|source| InputError::Io {
        path: name(),
        source,
    })?;
    if let Some(kind) = kind(&meta) {
        return Err(InputError::NotAFile { path: name(), kind });
    }
    let file = File::open(path).map_err(|source| InputError::Io {
        path: name(),
        source,
    })?;
    // The file opened may differ from the one checked (a race): check it again.
    let meta = file.metadata().map_err(|source| InputError::Io {
        path: name(),
        source,
    })?;
    if let Some(kind) = kind(&meta) {
        return Err(InputError::NotAFile { path: name(), kind });
    }
    Ok((file, meta.len()))
}

/// Reads the plain file `path` whole, refusing it once more than `limit` bytes were read
/// (the size is checked first, and the read is bounded too, should the file grow).
pub fn read_limited(path: &Path, limit: u64, what: &'static str) -> Result<Vec<u8>, InputError> {
    let too_large = || InputError::TooLarge {
        path: path.display().to_string(),
        limit,
        what,
    };
    let (file, len) = open_plain(path)?;
    if len > limit {
        return Err(too_large());
    }
    let mut bytes = Vec::new();
    bytes
        .try_reserve_exact(len as usize)
        .map_err(|_| too_large())?;
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|source| InputError::Io {
            path: path.display().to_string(),
            source,
        })?;
    if bytes.len() as u64 > limit {
        return Err(too_large());
    }
    Ok(bytes)
}

/// [`read_limited`] as UTF-8 text; a file that is not is refused without showing it.
pub fn read_text_limited(
    path: &Path,
    limit: u64,
    what: &'static str,
) -> Result<String, InputError> {
    let bytes = read_limited(path, limit, what)?;
    String::from_utf8(bytes).map_err(|e| InputError::Io {
        path: path.display().to_string(),
        source: std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
        ),
    })
}
