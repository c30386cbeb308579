//! A multi-file output written as a whole: a staging folder renamed over the output folder.

use std::fs::File;
use std::io::{Read as _, Seek as _, Write as _};
use std::path::{Path, PathBuf};

use super::atomic::remove_stale_siblings;
use super::{MANIFEST, check_output_folder, sibling};
use crate::error::{IoError, Result};
use crate::input::refused;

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
pub(crate) fn check_replaceable(path: &Path) -> Result<()> {
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(_) => return Ok(()),
    };
    if meta.is_symlink() {
        // Replacing the link would leave the folder it points to as it was.
        return Err(refused(
            path,
            "is a symbolic link: give the folder it points to",
        ));
    }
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
        let marker = File::create(staging.join(MANIFEST)).inspect(|f| {
            let _ = f.lock();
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

#[cfg(test)]
mod tests {
    use super::*;

    use crate::output::tests::names;

    #[test]
    fn a_failed_multi_file_output_leaves_the_previous_run_whole() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let first = StagedFolder::create(&out, &[]).unwrap();
        for name in ["a.sto", "b.sto", "c.sto"] {
            super::super::atomic_write(&first.path().join(name), b"first").unwrap();
        }
        first.commit().unwrap();
        assert_eq!(names(&out), [MANIFEST, "a.sto", "b.sto", "c.sto"]);

        // A second run that fails after one of its files: dropped without a commit.
        let second = StagedFolder::create(&out, &[]).unwrap();
        super::super::atomic_write(&second.path().join("a.sto"), b"second").unwrap();
        drop(second);
        assert_eq!(std::fs::read(out.join("a.sto")).unwrap(), b"first");
        assert_eq!(names(dir.path()), ["out"]);

        // A run that completes replaces every file: nothing of the first run stays.
        let third = StagedFolder::create(&out, &[]).unwrap();
        super::super::atomic_write(&third.path().join("d.sto"), b"third").unwrap();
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

    #[cfg(unix)]
    #[test]
    fn a_symbolic_link_as_output_folder_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real");
        std::fs::create_dir(&real).unwrap();
        let link = dir.path().join("link");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        let err = StagedFolder::create(&link, &[]).unwrap_err().to_string();
        assert!(err.contains("symbolic link"), "{err}");
    }
}
