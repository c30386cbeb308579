//! One file written whole or not at all, and what killed writers left behind removed.

use std::fs::File;
use std::io::Write as _;
use std::path::Path;
use std::time::Duration;

use super::{MANIFEST, parent_of, sibling};
use crate::error::{IoError, Result};

/// A staging folder without its manifest is left to its writer this long before it is
/// considered stale (it is created and locked within microseconds).
const UNLOCKED_GRACE: Duration = Duration::from_secs(600);

/// Removes what killed writers left beside `path`: temporary files (`.<name>.<pid>.tmp`)
/// nobody holds locked, staging folders whose manifest nobody holds locked, and folders of
/// an interrupted replacement (`.<name>.<pid>.old`).
pub(crate) fn remove_stale_siblings(path: &Path) {
    let (Some(name), Ok(entries)) = (
        path.file_name().and_then(|n| n.to_str()),
        std::fs::read_dir(parent_of(path)),
    ) else {
        return;
    };
    let prefix = format!(".{name}.");
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(rest) = file_name.to_str().and_then(|n| n.strip_prefix(&prefix)) else {
            continue;
        };
        let Some((pid, kind)) = rest.split_once('.') else {
            continue;
        };
        if pid.parse::<u32>().is_err() || !matches!(kind, "tmp" | "old") {
            continue;
        }
        let stale = entry.path();
        let Ok(file_type) = entry.file_type() else {
            continue;
        };
        if file_type.is_file() && kind == "tmp" {
            if unlocked(&stale) {
                let _ = std::fs::remove_file(&stale);
            }
        } else if file_type.is_dir() {
            let abandoned = kind == "old"
                || match File::open(stale.join(MANIFEST)) {
                    Ok(marker) => marker.try_lock().is_ok(),
                    Err(_) => older_than(&stale, UNLOCKED_GRACE),
                };
            if abandoned {
                let _ = std::fs::remove_dir_all(&stale);
            }
        }
    }
}

fn unlocked(path: &Path) -> bool {
    File::options()
        .write(true)
        .open(path)
        .is_ok_and(|f| f.try_lock().is_ok())
}

fn older_than(path: &Path, age: Duration) -> bool {
    std::fs::metadata(path)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| t.elapsed().ok())
        .is_some_and(|elapsed| elapsed > age)
}

/// Writes `bytes` to `path` atomically: into a temporary file beside it (locked while it is
/// written), flushed to disk, then renamed over `path`. A reader never sees a half-written
/// file, and a crash leaves the old file intact; temporary files that killed processes left
/// beside `path` are removed first.
pub fn atomic_write(path: &Path, bytes: &[u8]) -> Result<()> {
    remove_stale_siblings(path);
    let tmp = sibling(path, &format!("{}.tmp", std::process::id()))?;
    let result = (|| {
        let mut file = File::create(&tmp)?;
        // Best effort: where the file system has no locks, a temporary file is never taken
        // for a stale one either (its lock cannot be taken), so nothing is lost.
        let _ = file.lock();
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        IoError::os(path, e)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::output::tests::names;

    #[test]
    fn temporary_files_of_killed_writers_are_removed_and_live_ones_kept() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("subject.json");
        // What a SIGKILL during a write leaves: an unlocked temporary file.
        let stale = dir.path().join(".subject.json.999999.tmp");
        std::fs::write(&stale, vec![b'x'; 1000]).unwrap();
        // A writer still at work holds its temporary file locked.
        let live = dir.path().join(".subject.json.999998.tmp");
        let held = File::create(&live).unwrap();
        held.lock().unwrap();
        // A killed run's staging folder (its manifest unlocked) and an unrelated file.
        let staging = dir.path().join(".subject.json.999997.tmp");
        std::fs::create_dir(&staging).unwrap();
        std::fs::write(staging.join(MANIFEST), "").unwrap();
        std::fs::write(dir.path().join(".other.json.999999.tmp"), "x").unwrap();
        atomic_write(&target, b"{}").unwrap();
        assert_eq!(
            names(dir.path()),
            [
                ".other.json.999999.tmp",
                ".subject.json.999998.tmp",
                "subject.json"
            ]
        );
        drop(held);
    }
}
