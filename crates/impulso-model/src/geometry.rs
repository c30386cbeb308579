//! MTU geometry along a trial: per frame, `l_mt` of every MTU and the moment arm `r` of every
//! (MTU, DOF) pair the subject lists. One type, two sources: the subject's B-splines at the
//! trial's joint angles ([`TrialGeometry::from_angles`]), or lengths and moment arms the caller
//! gives (CEINMS's `lmt.sto` / `ma_<dof>.sto`, OpenSim's MuscleAnalysis files:
//! [`TrialGeometry::prescribed`]).

use impulso_core::TimeSeries;
use impulso_hill::limits;
use impulso_kinematics::{ClampCount, evaluate_trial};

use crate::subject::Subject;
use crate::{ModelError, Result};

/// Frames may differ in time by this much (s) between the lengths and the moment arms.
const TIME_TOLERANCE: f64 = 1e-9;

/// The geometry of a subject's MTUs at every frame of a trial, stored MTU by MTU.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialGeometry {
    time: Vec<f64>,
    pairs: Vec<(usize, usize)>,
    lengths: Vec<Vec<f64>>,
    moment_arms: Vec<Vec<f64>>,
    clamp_counts: Vec<(String, ClampCount)>,
    source: String,
}

impl TrialGeometry {
    /// From the subject's kinematics at `angles` (columns named by DOF, any of its names;
    /// degree columns are converted; DOFs no spline uses may be absent). Angles beyond a
    /// spline's box are clamped to it and counted ([`TrialGeometry::clamp_counts`]).
    pub fn from_angles(subject: &Subject, angles: &TimeSeries) -> Result<Self> {
        let kinematics = subject.kinematics.as_ref().ok_or_else(|| {
            ModelError::input(
                format!("subject '{}'", subject.name),
                "has no kinematics: give the MTU lengths and moment arms (prescribed geometry)",
            )
        })?;
        let from_splines = |e: ModelError| {
            ModelError::input(
                format!("subject '{}', kinematics", subject.name),
                format!("evaluating the B-splines at the trial's angles: {e}"),
            )
        };
        let trial = evaluate_trial(kinematics, angles).map_err(|e| from_splines(e.into()))?;
        let mut geometry =
            Self::prescribed(subject, &trial.lengths, &trial.moment_arms).map_err(from_splines)?;
        geometry.clamp_counts = trial.clamp_counts;
        geometry.source = format!("B-splines ({})", kinematics.source());
        Ok(geometry)
    }

    /// From given lengths (one column per MTU, metres, named by any of its names) and moment
    /// arms (per DOF, its name and a series with one column per MTU, metres, `r = −∂l/∂q`),
    /// all on the same time axis. Every MTU of the subject needs a length, and a moment arm
    /// about each DOF it lists; other columns are ignored.
    pub fn prescribed(
        subject: &Subject,
        lengths: &TimeSeries,
        moment_arms: &[(String, TimeSeries)],
    ) -> Result<Self> {
        let mtus = subject.mtu_set()?;
        let dofs = subject.dof_set()?;
        let column = |series: &TimeSeries, m: usize, what: &str| -> Result<Vec<f64>> {
            mtus[m]
                .all_names()
                .find_map(|n| series.column(n).ok())
                .map(<[f64]>::to_vec)
                .ok_or_else(|| {
                    ModelError::input(
                        format!("MTU '{}'", mtus[m].name),
                        format!("no {what} column (columns: {})", series.names().join(", ")),
                    )
                })
        };
        let time = lengths.time().to_vec();
        let lengths_by_mtu = (0..mtus.len())
            .map(|m| column(lengths, m, "length"))
            .collect::<Result<Vec<_>>>()?;
        let pairs = subject.moment_arm_pairs();
        let mut arms = Vec::with_capacity(pairs.len());
        for &(m, d) in &pairs {
            let dof = &dofs[d];
            let (_, series) = moment_arms
                .iter()
                .find(|(name, _)| dof.all_names().any(|n| n == name))
                .ok_or_else(|| {
                    ModelError::input(
                        format!("MTU '{}', DOF '{}'", mtus[m].name, dof.name),
                        format!(
                            "no moment arms about this DOF (given: {})",
                            moment_arms
                                .iter()
                                .map(|(n, _)| n.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    )
                })?;
            same_time(&time, series.time(), &dof.name)?;
            arms.push(column(
                series,
                m,
                &format!("moment arm about '{}'", dof.name),
            )?);
        }
        if time.is_empty() {
            return Err(ModelError::input("MTU geometry", "has no frame"));
        }
        let implausible = |m: usize, limit: &limits::Limit, values: &[f64]| -> Result<()> {
            limits::check_trace(limit, &time, values)
                .map_err(|reason| ModelError::input(format!("MTU '{}'", mtus[m].name), reason))
        };
        for (m, l) in lengths_by_mtu.iter().enumerate() {
            implausible(m, &limits::MTU_LENGTH, l)?;
        }
        for (&(m, _), r) in pairs.iter().zip(&arms) {
            implausible(m, &limits::MOMENT_ARM, r)?;
        }
        Ok(TrialGeometry {
            time,
            pairs,
            lengths: lengths_by_mtu,
            moment_arms: arms,
            clamp_counts: Vec::new(),
            source: "prescribed lengths and moment arms".into(),
        })
    }

    /// Frame times, s.
    pub fn time(&self) -> &[f64] {
        &self.time
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// True with no frame (never, for a constructed geometry).
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// The (MTU, DOF) pair of each moment arm ([`Subject::moment_arm_pairs`]).
    pub fn pairs(&self) -> &[(usize, usize)] {
        &self.pairs
    }

    /// `l_mt` of MTU `m` at every frame, m.
    ///
    /// # Panics
    ///
    /// If `m` is not below the number of MTUs.
    pub fn mtu_length(&self, m: usize) -> &[f64] {
        &self.lengths[m]
    }

    /// The moment arm of pair `p` at every frame, m.
    ///
    /// # Panics
    ///
    /// If `p` is not below `pairs().len()`.
    pub fn moment_arm(&self, p: usize) -> &[f64] {
        &self.moment_arms[p]
    }

    /// For each DOF a spline uses: how many frames had its angle clamped to a spline's box
    /// (empty for prescribed geometry).
    pub fn clamp_counts(&self) -> &[(String, ClampCount)] {
        &self.clamp_counts
    }

    /// Where the geometry comes from, for reports.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Frames `start..end` only.
    pub fn slice(&self, start: usize, end: usize) -> Result<Self> {
        if start >= end || end > self.len() {
            return Err(ModelError::input(
                "frame range",
                format!("{start}..{end} is not within 0..{}", self.len()),
            ));
        }
        let cut = |v: &Vec<Vec<f64>>| v.iter().map(|c| c[start..end].to_vec()).collect();
        Ok(TrialGeometry {
            time: self.time[start..end].to_vec(),
            pairs: self.pairs.clone(),
            lengths: cut(&self.lengths),
            moment_arms: cut(&self.moment_arms),
            clamp_counts: self.clamp_counts.clone(),
            source: self.source.clone(),
        })
    }
}

fn same_time(expected: &[f64], found: &[f64], dof: &str) -> Result<()> {
    let same = expected.len() == found.len()
        && expected
            .iter()
            .zip(found)
            .all(|(a, b)| (a - b).abs() <= TIME_TOLERANCE);
    if same {
        Ok(())
    } else {
        Err(ModelError::input(
            format!("moment arms about '{dof}'"),
            "their time axis is not that of the MTU lengths",
        ))
    }
}
