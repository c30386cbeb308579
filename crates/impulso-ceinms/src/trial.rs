//! A CEINMS trial loaded from its `inputData` file: the `.sto` columns picked by name for the
//! subject's MTUs and DOFs, as CEINMS's `LmtMaFromStorageFile`, `EMGFromFile` and
//! `ExternalTorquesFromStorageFile` pick them.
//!
//! * lengths: one column per subject MTU, by name (extra columns are ignored);
//! * moment arms: one file per subject DOF, one column per MTU of that DOF, by name; the
//!   moment-arm rows must be the length rows (same count, same times);
//! * excitations: one column per input signal of the excitation generator, by name, turned into
//!   one excitation per subject MTU by the generator's weights;
//! * external torques (optional): column `<dof>_moment` for each DOF.

use std::path::Path;

use impulso_core::TimeSeries;
use impulso_hill::limits;

use crate::error::{CeinmsError, Result};
use crate::excitation::ExcitationGenerator;
use crate::input_data::InputData;
use crate::subject::CeinmsSubject;

/// The data of one trial, arranged for the subject.
#[derive(Debug, Clone, PartialEq)]
pub struct CeinmsTrial {
    /// MTU lengths, m: one column per subject MTU, in the subject's order.
    pub mtu_lengths: TimeSeries,
    /// Moment arms, m: one series per subject DOF (subject order), one column per MTU of the
    /// DOF (the DOF's order), at the times of [`CeinmsTrial::mtu_lengths`].
    pub moment_arms: Vec<TimeSeries>,
    /// The input signals of the excitation generator, as read (generator order).
    pub input_signals: TimeSeries,
    /// The excitation of every subject MTU at the input signals' times (subject order):
    /// weighted sums, not yet clamped to `[0, 1]`.
    pub excitations: TimeSeries,
    /// External torques, N·m, one column per subject DOF named after the DOF, when the trial
    /// has them.
    pub external_torques: Option<TimeSeries>,
}

impl CeinmsTrial {
    /// Loads the files of `input` for `subject`, excitations made by `generator`.
    pub fn load(
        input: &InputData,
        subject: &CeinmsSubject,
        generator: &ExcitationGenerator,
    ) -> Result<Self> {
        let mtu_names: Vec<&str> = subject.mtu_names();
        let lmt_path = &input.muscle_tendon_length_file;
        let lengths = impulso_io::read_storage(lmt_path)?.series;
        let mtu_lengths = pick(&lengths, &mtu_names, lmt_path, |m| format!("MTU '{m}'"))?;

        let mut moment_arms = Vec::with_capacity(subject.dofs.len());
        for dof in &subject.dofs {
            let path = input.moment_arms_file(&dof.name).ok_or_else(|| {
                CeinmsError::mismatch(format!(
                    "the trial has no moment-arm file for DOF '{}' (CEINMS: \"Could not find moment arm file for {} degree of freedom\")",
                    dof.name, dof.name
                ))
            })?;
            let arms = impulso_io::read_storage(path)?.series;
            let names: Vec<&str> = dof.mtus.iter().map(String::as_str).collect();
            let arms = pick(&arms, &names, path, |m| {
                format!("MTU '{m}' (it spans DOF '{}')", dof.name)
            })?;
            same_rows(&mtu_lengths, &arms, lmt_path, path)?;
            moment_arms.push(arms);
        }

        let emg_path = &input.excitations_file;
        let emg = impulso_io::read_storage(emg_path)?.series;
        let signal_names: Vec<&str> = generator.input_signals.iter().map(String::as_str).collect();
        let input_signals = pick(&emg, &signal_names, emg_path, |s| {
            format!("input signal '{s}' of the excitation generator")
        })?;
        let excitations = weighted_excitations(&input_signals, generator, &mtu_names)?;

        let external_torques = match &input.external_torques_file {
            // CEINMS runs without external torques when the file does not exist.
            Some(path) if path.exists() => {
                let torques = impulso_io::read_storage(path)?.series;
                let wanted: Vec<String> = subject
                    .dofs
                    .iter()
                    .map(|d| format!("{}_moment", d.name))
                    .collect();
                let mut picked = pick(&torques, &wanted, path, |c| format!("torque '{c}'"))?;
                for dof in &subject.dofs {
                    picked
                        .rename(&format!("{}_moment", dof.name), dof.name.clone())
                        .map_err(|e| CeinmsError::data(path, e.to_string()))?;
                }
                Some(picked)
            }
            _ => None,
        };
        check_plausible(&mtu_lengths, &limits::MTU_LENGTH, lmt_path)?;
        for (dof, arms) in subject.dofs.iter().zip(&moment_arms) {
            let path = input.moment_arms_file(&dof.name).unwrap_or(lmt_path);
            check_plausible(arms, &limits::MOMENT_ARM, path)?;
        }
        Ok(CeinmsTrial {
            mtu_lengths,
            moment_arms,
            input_signals,
            excitations,
            external_torques,
        })
    }

    /// Loads a trial from the path of its `inputData` XML file.
    pub fn load_file(
        input_data: impl AsRef<Path>,
        subject: &CeinmsSubject,
        generator: &ExcitationGenerator,
    ) -> Result<Self> {
        let input = crate::input_data::read_input_data(input_data)?;
        Self::load(&input, subject, generator)
    }
}

/// Every column of `series` (one per MTU) within `limit` (`impulso_hill::limits`).
fn check_plausible(series: &TimeSeries, limit: &limits::Limit, path: &Path) -> Result<()> {
    for (name, column) in series.names().iter().zip(series.columns()) {
        limits::check_trace(limit, series.time(), column)
            .map_err(|reason| CeinmsError::data(path, format!("MTU '{name}': {reason}")))?;
    }
    Ok(())
}

/// The columns `names` of `series`, in that order; a missing one is an error naming it.
fn pick<S: AsRef<str>>(
    series: &TimeSeries,
    names: &[S],
    path: &Path,
    what: impl Fn(&str) -> String,
) -> Result<TimeSeries> {
    if let Some(missing) = names
        .iter()
        .map(AsRef::as_ref)
        .find(|n| series.column_index(n).is_none())
    {
        return Err(CeinmsError::data(
            path,
            format!("no column '{missing}' for {}", what(missing)),
        ));
    }
    series
        .select(names)
        .map_err(|e| CeinmsError::data(path, e.to_string()))
}

fn same_rows(lengths: &TimeSeries, arms: &TimeSeries, lmt: &Path, ma: &Path) -> Result<()> {
    if lengths.len() != arms.len() {
        return Err(CeinmsError::data(
            ma,
            format!(
                "{} rows, but the MTU lengths ({}) have {} (CEINMS reads them frame by frame together)",
                arms.len(),
                lmt.display(),
                lengths.len()
            ),
        ));
    }
    if let Some(i) = (0..lengths.len()).find(|&i| lengths.time()[i] != arms.time()[i]) {
        return Err(CeinmsError::data(
            ma,
            format!(
                "row {} is at t = {} s, but the MTU lengths' row is at {} s",
                i + 1,
                arms.time()[i],
                lengths.time()[i]
            ),
        ));
    }
    Ok(())
}

/// The excitations of `mtus` from the input signals (columns in the generator's order).
pub(crate) fn weighted_excitations(
    signals: &TimeSeries,
    generator: &ExcitationGenerator,
    mtus: &[&str],
) -> Result<TimeSeries> {
    let inputs = generator.inputs_for(mtus)?;
    let mut columns = vec![vec![0.0; signals.len()]; mtus.len()];
    let mut sample = vec![0.0; signals.n_columns()];
    let mut excitation = vec![0.0; mtus.len()];
    for i in 0..signals.len() {
        signals.row_into(i, &mut sample);
        ExcitationGenerator::excite(&inputs, &sample, &mut excitation);
        for (column, e) in columns.iter_mut().zip(&excitation) {
            column[i] = *e;
        }
    }
    TimeSeries::new(
        signals.time().to_vec(),
        mtus.iter().map(|m| m.to_string()).collect(),
        columns,
    )
    .map_err(|e| CeinmsError::mismatch(e.to_string()))
}
