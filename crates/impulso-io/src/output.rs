//! Writing outputs so that a run never loses data or leaves a mix:
//!
//! * [`check_output_file`] / [`check_output_folder`]: an output checked before any work is
//!   done: never one of the inputs, a file where a file is meant (not a folder, device or
//!   FIFO), an extension that matches the format, a folder one can write into;
//! * [`atomic_write`]: one file written whole or not at all (a temporary sibling, flushed,
//!   then renamed; the temporary file is locked while it is written, so that a later write
//!   of the same file removes the ones a killed process left behind);
//! * [`StagedFolder`]: the files of a multi-file output written into a temporary sibling
//!   folder, which replaces the output folder in one rename when all are written: a failed
//!   run leaves the previous output (or nothing), never some files of each;
//! * [`OutputLock`]: one process at a time writes an output (a lock file beside it, with the
//!   owner's pid, held with an OS advisory lock that dies with the process).

use std::ffi::OsString;
use std::fs::File;
use std::io::{Read as _, Seek as _, Write as _};
use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::error::{IoError, Result};
use crate::input::refused;

/// The file that marks a folder as an output Impulso wrote, listing its files.
pub const MANIFEST: &str = ".impulso-output";

/// A staging folder without its manifest is left to its writer this long before it is
/// considered stale (it is created and locked within microseconds).
const UNLOCKED_GRACE: Duration = Duration::from_secs(600);

/// The format of an output file, which fixes the extensions it may have.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputFormat {
    /// OpenSim storage: `.sto` or `.mot`.
    Storage,
    /// A time series, as storage or CSV by its extension: `.sto`, `.mot` or `.csv`.
    Series,
    /// Comma-separated values: `.csv`.
    Csv,
    /// JSON: `.json`.
    Json,
    /// SVG figure: `.svg`.
    Svg,
    /// XML (CEINMS files): `.xml`.
    Xml,
}

impl OutputFormat {
    /// The extensions a file of this format may have (lower case, without the dot).
    pub fn extensions(self) -> &'static [&'static str] {
        match self {
            OutputFormat::Storage => &["sto", "mot"],
            OutputFormat::Series => &["sto", "mot", "csv"],
            OutputFormat::Csv => &["csv"],
            OutputFormat::Json => &["json"],
            OutputFormat::Svg => &["svg"],
            OutputFormat::Xml => &["xml"],
        }
    }

    fn describe(self) -> &'static str {
        match self {
            OutputFormat::Storage => "an OpenSim storage file",
            OutputFormat::Series => "a time series (OpenSim storage or CSV)",
            OutputFormat::Csv => "a CSV file",
            OutputFormat::Json => "a JSON file",
            OutputFormat::Svg => "an SVG figure",
            OutputFormat::Xml => "an XML file",
        }
    }
}

/// The folder a path is in (`.` for a bare name).
fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

fn file_name_of(path: &Path) -> Result<&std::ffi::OsStr> {
    path.file_name()
        .ok_or_else(|| refused(path, "is not a file name (it ends in '..' or '/')"))
}

/// A hidden sibling of `path`: `.<name>.<tag>`.
fn sibling(path: &Path, tag: &str) -> Result<PathBuf> {
    let mut name = OsString::from(".");
    name.push(file_name_of(path)?);
    name.push(".");
    name.push(tag);
    Ok(parent_of(path).join(name))
}

/// True when `a` and `b` name the same existing file or folder.
fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

fn check_not_input(output: &Path, inputs: &[&Path]) -> Result<()> {
    for input in inputs {
        if same_file(output, input) {
            return Err(refused(
                output,
                format!(
                    "is also an input ({}): refusing to overwrite it",
                    input.display()
                ),
            ));
        }
    }
    Ok(())
}

/// Checks that a folder exists and a file can be created in it (by creating and removing a
/// probe file).
fn check_writable_folder(dir: &Path, for_output: &Path) -> Result<()> {
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => {
            return Err(refused(
                for_output,
                format!("cannot be written: {} is not a folder", dir.display()),
            ));
        }
        Err(e) => {
            return Err(refused(
                for_output,
                format!("cannot be written: the folder {}: {e}", dir.display()),
            ));
        }
    }
    let probe = dir.join(format!(".impulso-probe.{}.tmp", std::process::id()));
    match File::create(&probe) {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => Err(refused(
            for_output,
            format!("cannot be written: the folder {}: {e}", dir.display()),
        )),
    }
}

/// Checks an output file before any work: its extension fits `format`; it is not one of
/// `inputs`; if it exists it is a regular file (not a folder, device or FIFO); its folder
/// exists and can be written into.
pub fn check_output_file(path: &Path, format: OutputFormat, inputs: &[&Path]) -> Result<()> {
    let name = file_name_of(path)?;
    let extension = Path::new(name)
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !extension
        .as_deref()
        .is_some_and(|e| format.extensions().contains(&e))
    {
        let allowed: Vec<String> = format
            .extensions()
            .iter()
            .map(|e| format!(".{e}"))
            .collect();
        let allowed = match allowed.split_last() {
            Some((last, rest)) if !rest.is_empty() => vec![rest.join(", "), last.clone()],
            _ => allowed,
        };
        return Err(refused(
            path,
            format!(
                "the output is {} and must end in {}",
                format.describe(),
                allowed.join(" or ")
            ),
        ));
    }
    check_not_input(path, inputs)?;
    if let Ok(meta) = std::fs::metadata(path) {
        if meta.is_dir() {
            return Err(refused(
                path,
                "is a folder; give the name of the file to write",
            ));
        }
        if !meta.is_file() {
            return Err(refused(
                path,
                "is not a regular file (a device, FIFO or socket): refused as an output",
            ));
        }
    }
    check_writable_folder(parent_of(path), path)
}

/// Checks an output folder before any work: not a file; not one of `inputs` and holding
/// none of them; new, empty, or an output Impulso wrote (see [`StagedFolder`]); its parent
/// writable (the parent is created when missing).
pub fn check_output_folder(path: &Path, inputs: &[&Path]) -> Result<()> {
    file_name_of(path)?;
    check_not_input(path, inputs)?;
    if let Ok(canonical) = path.canonicalize() {
        for input in inputs {
            if input
                .canonicalize()
                .is_ok_and(|i| i.starts_with(&canonical))
            {
                return Err(refused(
                    path,
                    format!(
                        "holds an input ({}): write the outputs to another folder",
                        input.display()
                    ),
                ));
            }
        }
    }
    check_replaceable(path)?;
    let parent = parent_of(path);
    std::fs::create_dir_all(parent).map_err(|e| IoError::os(parent, e))?;
    check_writable_folder(parent, path)
}

/// The files an output folder's manifest lists.
fn manifest_files(dir: &Path) -> Option<Vec<String>> {
    let mut text = String::new();
    File::open(dir.join(MANIFEST))
        .ok()?
        .read_to_string(&mut text)
        .ok()?;
    let mut lines = text.lines();
    (lines.next() == Some(MANIFEST_HEADER)).then(|| lines.map(str::to_string).collect())
}

const MANIFEST_HEADER: &str = "impulso output: these files were written together";

/// Refuses an existing `path` that is not a folder, or that holds anything its manifest does
/// not list (files Impulso did not write would be lost when it is replaced).
fn check_replaceable(path: &Path) -> Result<()> {
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(_) => return Ok(()),
    };
    if !meta.is_dir() {
        return Err(refused(
            path,
            "exists and is not a folder; give a folder to write the outputs into",
        ));
    }
    let listed = manifest_files(path).unwrap_or_default();
    let mut foreign = Vec::new();
    for entry in std::fs::read_dir(path).map_err(|e| IoError::os(path, e))? {
        let entry = entry.map_err(|e| IoError::os(path, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let is_file = entry.file_type().is_ok_and(|t| t.is_file());
        if name != MANIFEST && !(is_file && listed.contains(&name)) {
            foreign.push(name);
        }
    }
    if foreign.is_empty() {
        return Ok(());
    }
    foreign.sort();
    let shown = foreign.len().min(5);
    Err(refused(
        path,
        format!(
            "holds {} entr{} Impulso did not write there ({}{}): it would replace the whole \
             folder, so give a new or empty folder, or one an earlier run wrote",
            foreign.len(),
            if foreign.len() == 1 { "y" } else { "ies" },
            foreign[..shown].join(", "),
            if foreign.len() > shown { ", …" } else { "" }
        ),
    ))
}

/// Removes what killed writers left beside `path`: temporary files (`.<name>.<pid>.tmp`)
/// nobody holds locked, staging folders whose manifest nobody holds locked, and folders of
/// an interrupted replacement (`.<name>.<pid>.old`).
fn remove_stale_siblings(path: &Path) {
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

/// A multi-file output written as a whole: files go into a hidden sibling folder
/// (`.<name>.<pid>.tmp`), which [`StagedFolder::commit`] renames over the output folder.
/// Dropped without a commit (an error on the way), the staging folder is removed and the
/// output folder is as it was.
///
/// The output folder, when it exists, must be empty or one Impulso wrote: a manifest
/// (`.impulso-output`) lists the files of a run, and a folder holding anything else is
/// refused (replacing it would lose those files).
#[derive(Debug)]
pub struct StagedFolder {
    target: PathBuf,
    staging: PathBuf,
    marker: Option<File>,
}

impl StagedFolder {
    /// Checks `target` (see [`check_output_folder`]), removes stale staging folders beside it
    /// and creates a new one.
    pub fn create(target: &Path, inputs: &[&Path]) -> Result<StagedFolder> {
        check_output_folder(target, inputs)?;
        remove_stale_siblings(target);
        let staging = sibling(target, &format!("{}.tmp", std::process::id()))?;
        if staging.exists() {
            let _ = std::fs::remove_dir_all(&staging);
        }
        std::fs::create_dir(&staging).map_err(|e| IoError::os(&staging, e))?;
        // The lock is best effort, as in `atomic_write`.
        let marker = File::create(staging.join(MANIFEST)).map(|f| {
            let _ = f.lock();
            f
        });
        match marker {
            Ok(marker) => Ok(StagedFolder {
                target: target.to_path_buf(),
                staging,
                marker: Some(marker),
            }),
            Err(e) => {
                let _ = std::fs::remove_dir_all(&staging);
                Err(IoError::os(&staging, e))
            }
        }
    }

    /// Where to write the files (the staging folder).
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The output folder the files will be in.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Writes the manifest and puts the staging folder in place of the output folder.
    pub fn commit(mut self) -> Result<()> {
        let mut names: Vec<String> = std::fs::read_dir(&self.staging)
            .map_err(|e| IoError::os(&self.staging, e))?
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n != MANIFEST)
            .collect();
        names.sort();
        let os = |e| IoError::os(&self.staging, e);
        if let Some(marker) = &mut self.marker {
            marker.set_len(0).map_err(os)?;
            marker.rewind().map_err(os)?;
            writeln!(marker, "{MANIFEST_HEADER}").map_err(os)?;
            for n in &names {
                writeln!(marker, "{n}").map_err(os)?;
            }
            marker.sync_all().map_err(os)?;
        }
        if let Ok(dir) = File::open(&self.staging) {
            let _ = dir.sync_all();
        }
        let target = &self.target;
        if std::fs::symlink_metadata(target).is_ok() {
            // Re-checked: something may have been added since the run began.
            check_replaceable(target)?;
            let old = sibling(target, &format!("{}.old", std::process::id()))?;
            std::fs::rename(target, &old).map_err(|e| IoError::os(target, e))?;
            if let Err(e) = std::fs::rename(&self.staging, target) {
                let _ = std::fs::rename(&old, target);
                return Err(IoError::os(target, e));
            }
            let _ = std::fs::remove_dir_all(&old);
        } else {
            std::fs::rename(&self.staging, target).map_err(|e| IoError::os(target, e))?;
        }
        self.marker = None;
        Ok(())
    }
}

impl Drop for StagedFolder {
    fn drop(&mut self) {
        if self.marker.is_some() {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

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

    fn names(dir: &Path) -> Vec<String> {
        let mut n: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        n.sort();
        n
    }

    #[test]
    fn a_failed_multi_file_output_leaves_the_previous_run_whole() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let first = StagedFolder::create(&out, &[]).unwrap();
        for name in ["a.sto", "b.sto", "c.sto"] {
            atomic_write(&first.path().join(name), b"first").unwrap();
        }
        first.commit().unwrap();
        assert_eq!(names(&out), [MANIFEST, "a.sto", "b.sto", "c.sto"]);

        // A second run that fails after one of its files: dropped without a commit.
        let second = StagedFolder::create(&out, &[]).unwrap();
        atomic_write(&second.path().join("a.sto"), b"second").unwrap();
        drop(second);
        assert_eq!(std::fs::read(out.join("a.sto")).unwrap(), b"first");
        assert_eq!(names(dir.path()), ["out"]);

        // A run that completes replaces every file: nothing of the first run stays.
        let third = StagedFolder::create(&out, &[]).unwrap();
        atomic_write(&third.path().join("d.sto"), b"third").unwrap();
        third.commit().unwrap();
        assert_eq!(names(&out), [MANIFEST, "d.sto"]);
        assert_eq!(names(dir.path()), ["out"]);
    }

    #[test]
    fn an_output_folder_with_foreign_files_or_inputs_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let trial = dir.path().join("walk36");
        std::fs::create_dir(&trial).unwrap();
        std::fs::write(trial.join("ik.sto"), "x").unwrap();
        let err = StagedFolder::create(&trial, &[]).unwrap_err().to_string();
        assert!(
            err.contains("ik.sto") && err.contains("did not write"),
            "{err}"
        );
        let err = StagedFolder::create(&trial, &[&trial.join("ik.sto")])
            .unwrap_err()
            .to_string();
        assert!(err.contains("holds an input"), "{err}");
        let err = StagedFolder::create(&trial.join("ik.sto"), &[])
            .unwrap_err()
            .to_string();
        assert!(err.contains("is not a folder"), "{err}");
        // Nothing was created on the way.
        assert_eq!(names(dir.path()), ["walk36"]);
    }

    #[test]
    fn output_files_are_checked_before_the_work() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("mine.sto");
        std::fs::write(&input, "x").unwrap();
        let check = |p: &Path, f| check_output_file(p, f, &[&input]).map_err(|e| e.to_string());
        let err = check(&input, OutputFormat::Storage).unwrap_err();
        assert!(err.contains("is also an input"), "{err}");
        let err = check(&dir.path().join("mine.c3d"), OutputFormat::Series).unwrap_err();
        assert!(err.contains("must end in .sto, .mot or .csv"), "{err}");
        let err = check(dir.path(), OutputFormat::Json).unwrap_err();
        assert!(err.contains("must end in .json"), "{err}");
        let folder = dir.path().join("result.json");
        std::fs::create_dir(&folder).unwrap();
        let err = check(&folder, OutputFormat::Json).unwrap_err();
        assert!(err.contains("is a folder"), "{err}");
        let err = check(&dir.path().join("no/such/x.json"), OutputFormat::Json).unwrap_err();
        assert!(err.contains("cannot be written"), "{err}");
        check(&dir.path().join("fine.JSON"), OutputFormat::Json).unwrap();
    }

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
