//! How the subcommands read their inputs and claim their outputs: every input through
//! `impulso_io::input` (regular files only, a size limit, no BOM), every output checked
//! before the work starts (`impulso_io::output`), multi-file outputs written as a whole; and
//! the progress bar of a long step.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use impulso_io::output::{OutputFormat, StagedFolder, check_output_file};
use impulso_primitives::{MtuMapping, PrimitiveSet};

/// The text of an input file.
pub fn read_text(path: &Path) -> Result<String> {
    Ok(impulso_io::read_text(path)?)
}

/// An input file parsed as JSON into `T`; errors name the file, line and column.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let text = read_text(path)?;
    serde_json::from_str(&text).with_context(|| format!("{}", path.display()))
}

/// `<stem>_mapping.json` beside `primitives`: where `impulso primitives` writes the mapping
/// of the primitives it writes to `primitives`.
pub fn mapping_beside(primitives: &Path) -> PathBuf {
    let stem = primitives
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("primitives");
    primitives.with_file_name(format!("{stem}_mapping.json"))
}

/// The primitives in `path` (JSON from `impulso primitives`) and their XP→MTU mapping:
/// `mapping` when given, else the one beside them ([`mapping_beside`]) if it exists, else the
/// paper's Table 1.
pub fn read_primitives(path: &Path, mapping: Option<&Path>) -> Result<(PrimitiveSet, MtuMapping)> {
    let set = read_json(path)?;
    let beside = mapping_beside(path);
    let mapping = match mapping {
        Some(m) => read_json(m)?,
        None if beside.exists() => read_json(&beside)?,
        None => MtuMapping::sartori2013(),
    };
    Ok((set, mapping))
}

/// An OpenSim model read from an input file.
pub fn read_osim(path: &Path) -> Result<impulso_osim::Model> {
    let text = read_text(path)?;
    Ok(impulso_osim::Model::parse(&text, path)?)
}

/// Checks an output file before the work (see `impulso_io::output::check_output_file`).
pub fn output_file(path: &Path, format: OutputFormat, inputs: &[&Path]) -> Result<()> {
    Ok(check_output_file(path, format, inputs)?)
}

/// The context of an error while writing into a staging folder: the files go nowhere.
pub fn unkept(staged: &StagedFolder) -> String {
    let target = staged.target().display();
    format!(
        "writing the outputs into {target} (nothing of this run is kept; {target} is as it was)"
    )
}

/// Claims an output folder before the work: the files go into a staging folder that
/// replaces `path` when [`StagedFolder::commit`] is called.
pub fn output_folder(path: &Path, inputs: &[&Path]) -> Result<StagedFolder> {
    Ok(StagedFolder::create(path, inputs)?)
}

/// The progress bar of a fit over the poses of a model.
pub const POSES: &str = "{msg} [{bar:30}] {pos}/{len} poses";

/// A progress bar of `len` steps (0: set later) drawn by the indicatif `template`, showing
/// `message`.
pub fn progress_bar(len: u64, template: &str, message: &'static str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len).with_message(message);
    bar.set_style(
        indicatif::ProgressStyle::with_template(template)
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}
