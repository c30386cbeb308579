//! Reading input files defensively: only regular files are opened (a folder, a device such as
//! `/dev/zero`, a FIFO or a socket is refused before anything is read, so nothing can grow
//! without end or block forever), files larger than a stated limit are refused unless the
//! limit is raised, and text loses a leading UTF-8 byte-order mark (as editors on Windows
//! write it).
//!
//! ```
//! let dir = tempfile::tempdir().unwrap();
//! let path = dir.path().join("subject.json");
//! std::fs::write(&path, "\u{feff}{\"name\": 1}").unwrap();
//! assert_eq!(impulso_io::input::read_text(&path).unwrap(), "{\"name\": 1}");
//! let err = impulso_io::input::read_text(dir.path()).unwrap_err();
//! assert!(err.to_string().contains("is a folder"), "{err}");
//! ```

use std::io::Read as _;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{IoError, Result};
use crate::text::parse_error;

/// The default largest input file, bytes (2 GiB): far above any trial, model or subject file
/// (a 10-minute MuscleAnalysis of 90 muscles at 1 kHz is about 0.8 GB), far below what would
/// exhaust the memory of a workstation once parsed.
pub const DEFAULT_MAX_INPUT_BYTES: u64 = 2 << 30;

static MAX_INPUT_BYTES: AtomicU64 = AtomicU64::new(DEFAULT_MAX_INPUT_BYTES);

/// Sets the largest input file this process reads, bytes (the CLI's `--max-input-mb`).
pub fn set_max_input_bytes(bytes: u64) {
    MAX_INPUT_BYTES.store(bytes, Ordering::Relaxed);
}

/// The largest input file this process reads, bytes.
pub fn max_input_bytes() -> u64 {
    MAX_INPUT_BYTES.load(Ordering::Relaxed)
}

/// Builds a refusal of `path`.
pub(crate) fn refused(path: &Path, reason: impl Into<String>) -> IoError {
    IoError::Refused {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

fn mebibytes(bytes: u64) -> String {
    format!("{:.1} MiB", bytes as f64 / f64::from(1u32 << 20))
}

/// Checks that `path` is a regular file (after following links) no larger than
/// [`max_input_bytes`], without opening it; returns its size.
pub fn check_input(path: &Path) -> Result<u64> {
    check_input_within(path, max_input_bytes())
}

/// [`check_input`] with the limit given.
pub(crate) fn check_input_within(path: &Path, limit: u64) -> Result<u64> {
    let meta = std::fs::metadata(path).map_err(|e| IoError::os(path, e))?;
    if meta.is_dir() {
        return Err(refused(path, "is a folder, where a file is expected"));
    }
    if !meta.is_file() {
        return Err(refused(
            path,
            "is not a regular file (a device, FIFO or socket): refused as an input, since it \
             could block or never end",
        ));
    }
    if meta.len() > limit {
        return Err(refused(
            path,
            format!(
                "is {} ({} bytes), over the input size limit of {} (raise it with \
                 `impulso --max-input-mb N`)",
                mebibytes(meta.len()),
                meta.len(),
                mebibytes(limit)
            ),
        ));
    }
    Ok(meta.len())
}

/// Reads a whole input file after [`check_input`]; a file that grows past the limit while it
/// is read is refused too.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    let size = check_input(path)?;
    let limit = max_input_bytes();
    let file = std::fs::File::open(path).map_err(|e| IoError::os(path, e))?;
    let capacity = usize::try_from(size).unwrap_or(0);
    let mut bytes = Vec::with_capacity(capacity);
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| IoError::os(path, e))?;
    if bytes.len() as u64 > limit {
        return Err(refused(
            path,
            format!(
                "grew past the input size limit of {} while it was read",
                mebibytes(limit)
            ),
        ));
    }
    Ok(bytes)
}

/// Reads a text input file: [`read_bytes`], then UTF-8 (an error names the line and column
/// of the first byte that is not), without a leading byte-order mark.
pub fn read_text(path: &Path) -> Result<String> {
    let bytes = read_bytes(path)?;
    let mut text = String::from_utf8(bytes).map_err(|e| {
        let valid = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        // Safe to decode: the prefix is valid UTF-8 by construction.
        let prefix = String::from_utf8_lossy(valid);
        let line = prefix.matches('\n').count() + 1;
        let column = prefix.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        parse_error(
            path,
            line,
            column,
            "not UTF-8 text (is this a binary file?)".into(),
        )
    })?;
    if text.starts_with('\u{feff}') {
        text.drain(..'\u{feff}'.len_utf8());
    }
    Ok(text)
}

/// `text` without a leading UTF-8 byte-order mark.
pub fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_with_a_bom_reads_without_it_and_binary_is_located() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.sto");
        std::fs::write(&p, "\u{feff}x\nendheader\n").unwrap();
        assert_eq!(read_text(&p).unwrap(), "x\nendheader\n");
        std::fs::write(&p, b"ab\ncd\xffe").unwrap();
        let err = read_text(&p).unwrap_err().to_string();
        assert!(err.contains("a.sto:2:3: not UTF-8"), "{err}");
        assert_eq!(strip_bom("\u{feff}{}"), "{}");
    }

    #[cfg(unix)]
    #[test]
    fn devices_are_refused_without_reading() {
        let err = read_bytes(Path::new("/dev/zero")).unwrap_err().to_string();
        assert!(err.contains("not a regular file"), "{err}");
    }

    #[test]
    fn files_over_the_limit_are_refused_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("big.sto");
        std::fs::write(&p, vec![b'x'; 3000]).unwrap();
        assert_eq!(check_input_within(&p, 3000).unwrap(), 3000);
        let err = check_input_within(&p, 2999).unwrap_err().to_string();
        assert!(
            err.contains("over the input size limit") && err.contains("--max-input-mb"),
            "{err}"
        );
    }
}
