//! One process at a time writes an output: a lock file beside it, held with an OS advisory
//! lock.

use std::fs::File;
use std::io::{Read as _, Seek as _, Write as _};
use std::path::{Path, PathBuf};

use super::sibling;
use crate::error::{IoError, Result};
use crate::input::refused;

/// An exclusive claim on an output: a lock file `.<name>.lock` beside it holding the owner's
/// pid, locked with an OS advisory lock (released by the OS if the process dies, so a
/// killed run never blocks the next). Removed when dropped.
#[derive(Debug)]
pub struct OutputLock {
    path: PathBuf,
    file: Option<File>,
}

impl OutputLock {
    /// Claims `output`, or says which process holds it.
    pub fn acquire(output: &Path) -> Result<OutputLock> {
        let path = sibling(output, "lock")?;
        // A holder that finishes removes the file: what was opened may then be a removed
        // file, so the claim is checked against the path and taken again when it differs.
        for _ in 0..8 {
            let mut file = File::options()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(|e| IoError::os(&path, e))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(std::fs::TryLockError::WouldBlock) => {
                    let mut owner = String::new();
                    let _ = file.read_to_string(&mut owner);
                    let owner = owner.trim();
                    return Err(refused(
                        output,
                        format!(
                            "is being written by another impulso process{} (lock file {}): \
                             wait for it to finish, or choose another output",
                            if owner.is_empty() {
                                String::new()
                            } else {
                                format!(" (pid {owner})")
                            },
                            path.display()
                        ),
                    ));
                }
                // A file system without locks (some network mounts): the pid file still
                // says who writes, but a second writer cannot be kept out.
                Err(std::fs::TryLockError::Error(e))
                    if e.kind() == std::io::ErrorKind::Unsupported => {}
                Err(std::fs::TryLockError::Error(e)) => return Err(IoError::os(&path, e)),
            }
            if !same_open_file(&file, &path) {
                continue;
            }
            let os = |e| IoError::os(&path, e);
            file.set_len(0).map_err(os)?;
            file.rewind().map_err(os)?;
            writeln!(file, "{}", std::process::id()).map_err(os)?;
            return Ok(OutputLock {
                path,
                file: Some(file),
            });
        }
        Err(refused(
            output,
            format!("could not take the lock {}", path.display()),
        ))
    }
}

#[cfg(unix)]
fn same_open_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt as _;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_open_file(_file: &File, path: &Path) -> bool {
    path.exists()
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        // Removed while still locked, then unlocked by closing.
        let _ = std::fs::remove_file(&self.path);
        self.file = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_writer_of_an_output_is_refused_until_the_first_is_done() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("calibrated.json");
        let first = OutputLock::acquire(&out).unwrap();
        let lock_file = dir.path().join(".calibrated.json.lock");
        assert_eq!(
            std::fs::read_to_string(&lock_file).unwrap().trim(),
            std::process::id().to_string()
        );
        let err = OutputLock::acquire(&out).unwrap_err().to_string();
        assert!(
            err.contains("another impulso process")
                && err.contains(&std::process::id().to_string()),
            "{err}"
        );
        drop(first);
        assert!(!lock_file.exists());
        let again = OutputLock::acquire(&out).unwrap();
        drop(again);
    }
}
