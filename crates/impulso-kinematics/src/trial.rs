//! A whole trial at once: joint angles in, MuscleAnalysis-style lengths and moment arms out.

use impulso_core::ids::{DofSet, Identity};
use impulso_core::{TimeSeries, Unit};

use crate::error::Result;
use crate::set::{ClampCount, MtuKinematics};

/// Lengths and moment arms along a trial, laid out as OpenSim's MuscleAnalysis writes them.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialKinematics {
    /// One column per MTU (metres), named as the set's MTUs.
    pub lengths: TimeSeries,
    /// For each DOF some MTU spans, in DOF order: that DOF's name and a series with one column
    /// per MTU (metres; exactly 0 for MTUs that do not span it, as OpenSim writes them).
    pub moment_arms: Vec<(String, TimeSeries)>,
    /// For each DOF used by some spline: its name and how many frames were clamped.
    pub clamp_counts: Vec<(String, ClampCount)>,
    /// The DOFs the splines use that the trial has no column for, each with the value it was
    /// held at: the model's default when the set keeps defaults
    /// ([`MtuKinematics::defaults`]), else 0.
    pub held: Vec<(String, f64)>,
    /// True when DOFs were held but the set keeps no defaults (so at 0, which may not be the
    /// model's default).
    pub held_without_defaults: bool,
}

/// The column of `series` that holds DOF `dof`, found by any of its names.
pub(crate) fn dof_column(series: &TimeSeries, dof: &Identity) -> Option<usize> {
    dof.all_names().find_map(|name| series.column_index(name))
}

/// Frame-major poses (`out[f * dofs.len() + i]`, radians) from the angle columns of `series`
/// for the DOFs `needed`; other DOFs are 0. Degree columns are converted. Fails naming the
/// first needed DOF that has no column.
pub(crate) fn poses(series: &TimeSeries, dofs: &DofSet, needed: &[usize]) -> Result<Vec<f64>> {
    let (out, missing) = poses_holding_missing(series, dofs, needed, None);
    match missing.first() {
        Some(&d) => Err(impulso_core::Error::MissingColumn {
            name: dofs[d].name.clone(),
            available: series.names().join(", "),
        }
        .into()),
        None => Ok(out),
    }
}

/// The poses of `series` (radians) for the DOFs `needed`, frame-major; a DOF without a column
/// is held at its default (`defaults`, per DOF) or 0 and returned in the second list.
fn poses_holding_missing(
    series: &TimeSeries,
    dofs: &DofSet,
    needed: &[usize],
    defaults: Option<&[f64]>,
) -> (Vec<f64>, Vec<usize>) {
    let radians = series.to_radians();
    let n = dofs.len();
    let mut out = vec![0.0; radians.len() * n];
    let mut missing = Vec::new();
    for &d in needed {
        let Some(column) = dof_column(&radians, &dofs[d]) else {
            if let Some(defaults) = defaults {
                for f in 0..radians.len() {
                    out[f * n + d] = defaults[d];
                }
            }
            missing.push(d);
            continue;
        };
        for (f, &q) in radians.column_at(column).iter().enumerate() {
            out[f * n + d] = q;
        }
    }
    (out, missing)
}

/// Evaluates `kinematics` at every frame of `angles` (columns named by any name of the DOFs;
/// `inDegrees` columns converted). A DOF the splines use but `angles` lacks is held at the
/// model's default when the set keeps defaults (a fit from a model), else at 0, and listed in
/// [`TrialKinematics::held`].
pub fn evaluate_trial(kinematics: &MtuKinematics, angles: &TimeSeries) -> Result<TrialKinematics> {
    let dofs = kinematics.dofs();
    let used = kinematics.used_dofs();
    let defaults = kinematics.defaults();
    let (poses, missing) = poses_holding_missing(angles, dofs, &used, defaults);
    let frames = kinematics.evaluate_frames(&poses)?;
    let names: Vec<String> = kinematics
        .mtus()
        .names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    let (n_mtus, n_frames) = (names.len(), frames.n_frames);
    let time = angles.time().to_vec();
    let lengths: Vec<Vec<f64>> = (0..n_mtus)
        .map(|m| {
            (0..n_frames)
                .map(|f| frames.lengths[f * n_mtus + m])
                .collect()
        })
        .collect();
    let lengths = TimeSeries::with_all(
        time.clone(),
        names.clone(),
        vec![Unit::Metre; n_mtus],
        lengths,
    )?;
    let pairs = kinematics.moment_arm_pairs();
    let mut moment_arms = Vec::new();
    for &d in &used {
        let mut columns = vec![vec![0.0; n_frames]; n_mtus];
        for (p, &(m, dof)) in pairs.iter().enumerate() {
            if dof == d {
                for (f, v) in columns[m].iter_mut().enumerate() {
                    *v = frames.moment_arms[f * pairs.len() + p];
                }
            }
        }
        let series = TimeSeries::with_all(
            time.clone(),
            names.clone(),
            vec![Unit::Metre; n_mtus],
            columns,
        )?;
        moment_arms.push((dofs[d].name.clone(), series));
    }
    let clamp_counts = used
        .iter()
        .map(|&d| (dofs[d].name.clone(), frames.clamp_counts[d]))
        .collect();
    Ok(TrialKinematics {
        lengths,
        moment_arms,
        clamp_counts,
        held: missing
            .iter()
            .map(|&d| (dofs[d].name.clone(), defaults.map_or(0.0, |v| v[d])))
            .collect(),
        held_without_defaults: !missing.is_empty() && defaults.is_none(),
    })
}
