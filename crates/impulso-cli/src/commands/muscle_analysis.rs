//! OpenSim MuscleAnalysis-style files, shared by `impulso mtu` and `impulso kinematics`:
//! `DIR/<stem>_MuscleAnalysis_Length.sto` and one
//! `DIR/<stem>_MuscleAnalysis_MomentArm_<coordinate>.sto` per coordinate, one column per muscle,
//! metres, as OpenSim's AnalyzeTool writes them.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use impulso_core::TimeSeries;
use impulso_io::storage::{Storage, WriteOptions, write_storage};

const LENGTH_SUFFIX: &str = "_MuscleAnalysis_Length.sto";
const MOMENT_ARM_INFIX: &str = "_MuscleAnalysis_MomentArm_";

/// Writes the lengths and the moment arms (`(coordinate, series)`) into `dir` (the staging
/// folder of the output), each file atomically. Returns the file names written, in order.
pub fn write(
    dir: &Path,
    stem: &str,
    lengths: TimeSeries,
    moment_arms: Vec<(String, TimeSeries)>,
) -> Result<Vec<String>> {
    let mut written = Vec::with_capacity(1 + moment_arms.len());
    let files = std::iter::once((format!("{stem}_MuscleAnalysis_Length"), lengths)).chain(
        moment_arms
            .into_iter()
            .map(|(coordinate, series)| (format!("{stem}{MOMENT_ARM_INFIX}{coordinate}"), series)),
    );
    for (name, series) in files {
        let mut storage = Storage::new(name.as_str(), series);
        storage.header.in_degrees = Some(false);
        storage
            .header
            .extra
            .push("Units are S.I. units (second, meters, Newtons, ...)".into());
        write_storage(
            dir.join(format!("{name}.sto")),
            &storage,
            &WriteOptions::default(),
        )?;
        written.push(format!("{name}.sto"));
    }
    Ok(written)
}

/// Reads a lengths file and the moment arm files beside it: for
/// `<stem>_MuscleAnalysis_Length.sto`, every `<stem>_MuscleAnalysis_MomentArm_<coordinate>.sto`
/// (OpenSim's names); for any other name (e.g. CEINMS's `lmt.sto`), every `ma_<coordinate>.sto`
/// in the same folder. Returns the lengths and `(coordinate, moment arms)` sorted by coordinate.
pub fn read(lengths: &Path) -> Result<(TimeSeries, Vec<(String, TimeSeries)>)> {
    let name = lengths
        .file_name()
        .and_then(|n| n.to_str())
        .with_context(|| format!("{}: not a file name", lengths.display()))?;
    let prefix = match name.strip_suffix(LENGTH_SUFFIX) {
        Some(stem) => format!("{stem}{MOMENT_ARM_INFIX}"),
        None => "ma_".to_string(),
    };
    let dir = match lengths.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut arms = Vec::new();
    for entry in std::fs::read_dir(&dir).with_context(|| format!("listing {}", dir.display()))? {
        let path = entry?.path();
        let Some(file) = path.file_name().and_then(|n| n.to_str()) else {
            continue;
        };
        if let Some(coordinate) = file
            .strip_prefix(prefix.as_str())
            .and_then(|r| r.strip_suffix(".sto"))
        {
            arms.push((coordinate.to_string(), impulso_io::read_series(&path)?));
        }
    }
    if arms.is_empty() {
        bail!(
            "no moment arm files {}<coordinate>.sto beside {}",
            prefix,
            lengths.display()
        );
    }
    arms.sort_by(|a, b| a.0.cmp(&b.0));
    Ok((impulso_io::read_series(lengths)?, arms))
}
