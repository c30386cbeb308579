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

mod atomic;
mod lock;
mod staged;

use std::ffi::OsString;
use std::fs::File;
use std::path::{Path, PathBuf};

pub use atomic::atomic_write;
pub use lock::OutputLock;
pub use staged::StagedFolder;

use crate::error::{IoError, Result};
use crate::input::refused;
use staged::check_replaceable;

/// The file that marks a folder as an output Impulso wrote, listing its files.
pub const MANIFEST: &str = ".impulso-output";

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
pub(crate) fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

pub(crate) fn file_name_of(path: &Path) -> Result<&std::ffi::OsStr> {
    path.file_name()
        .ok_or_else(|| refused(path, "is not a file name (it ends in '..' or '/')"))
}

/// A hidden sibling of `path`: `.<name>.<tag>`.
pub(crate) fn sibling(path: &Path, tag: &str) -> Result<PathBuf> {
    let mut name = OsString::from(".");
    name.push(file_name_of(path)?);
    name.push(".");
    name.push(tag);
    Ok(parent_of(path).join(name))
}

/// True when `a` and `b` name the same existing file or folder.
pub(crate) fn same_file(a: &Path, b: &Path) -> bool {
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

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The names in `dir`, sorted.
    pub(crate) fn names(dir: &Path) -> Vec<String> {
        let mut n: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        n.sort();
        n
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
}
