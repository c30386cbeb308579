//! MTU geometry along a trial: per frame, `l_mt` of every MTU and the moment arm `r` of every
//! (MTU, DOF) pair the subject lists. One type, two sources: the subject's B-splines at the
//! trial's joint angles ([`TrialGeometry::from_angles`]), or lengths and moment arms the caller
//! gives (CEINMS's `lmt.sto` / `ma_<dof>.sto`, OpenSim's MuscleAnalysis files:
//! [`TrialGeometry::prescribed`]).
//!
//! A subject's geometry may be personalised ([`PathScale`], issue 20): the B-spline of an MTU's
//! length scaled by a factor `k`, so that its length is `k l(q)` and every moment arm
//! `−∂(k l)/∂q = k r(q)` ([`scale_paths`]). The scaled splines are the subject's kinematics,
//! so every path that evaluates them (whole trials, `Model::step`) sees the same geometry.

use impulso_core::TimeSeries;
use impulso_hill::limits;
use impulso_kinematics::{
    ClampCount, MtuKinematics, MtuSpline, PiecewiseSpline, TensorSpline, evaluate_trial,
};
use serde::{Deserialize, Serialize};

use crate::subject::Subject;
use crate::{ModelError, MtuPart, Result};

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
    from_splines: bool,
}

/// The personalised path of one MTU: its length B-spline scaled by `scale` relative to the
/// model's own geometry (length `k l(q)`, moment arms `k r(q)`). Stored in the subject file
/// (`"path_scales"`), listed only for the MTUs whose scale is not 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathScale {
    /// The MTU (OpenSim or short name).
    pub mtu: String,
    /// `k`, relative to the model's own geometry (1 = unchanged).
    pub scale: f64,
}

/// Path scales must lie in this range (a personalised path more than twice or less than half
/// the model's is not the same muscle).
pub const PATH_SCALE_RANGE: [f64; 2] = [0.5, 2.0];

/// `kinematics` with the length spline of each listed MTU (index into
/// [`MtuKinematics::mtus`], factor) multiplied by its factor: every coefficient of every piece
/// is scaled, so the length is `k l(q)` and, the moment arms being the spline's gradient, they
/// are `k r(q)` exactly (`r = −∂l/∂q` holds for the scaled path). Everything else (DOFs, boxes,
/// defaults, source) is kept.
pub fn scale_paths(kinematics: &MtuKinematics, factors: &[(usize, f64)]) -> Result<MtuKinematics> {
    let n = kinematics.mtus().len();
    let mut splines: Vec<MtuSpline> = (0..n).map(|m| kinematics.spline(m).clone()).collect();
    for &(m, k) in factors {
        if m >= n || !(k.is_finite() && k > 0.0) {
            return Err(ModelError::input(
                "path scale",
                format!(
                    "{k} for kinematics MTU #{m}: need a finite factor > 0 of one of its {n} MTUs"
                ),
            ));
        }
        let spline = &splines[m].spline;
        let pieces = spline
            .pieces()
            .iter()
            .map(|p| {
                let coefficients = p.coefficients().iter().map(|c| c * k).collect();
                TensorSpline::new(p.axes().to_vec(), coefficients)
            })
            .collect::<std::result::Result<Vec<_>, _>>()?;
        splines[m].spline = PiecewiseSpline::new(spline.counts().to_vec(), pieces)?;
    }
    let scaled = MtuKinematics::new(
        kinematics.dofs().clone(),
        kinematics.mtus().clone(),
        splines,
        kinematics.source(),
    )?;
    Ok(match kinematics.defaults() {
        Some(d) => scaled.with_defaults(d.to_vec())?,
        None => scaled,
    })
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
            Self::assemble(subject, &trial.lengths, &trial.moment_arms).map_err(from_splines)?;
        geometry.clamp_counts = trial.clamp_counts;
        geometry.source = match subject.path_scales.len() {
            0 => format!("B-splines ({})", kinematics.source()),
            n => format!(
                "B-splines ({}), {n} MTU path(s) personalised",
                kinematics.source()
            ),
        };
        geometry.from_splines = true;
        Ok(geometry)
    }

    /// True when the geometry comes from the subject's B-splines ([`TrialGeometry::from_angles`]):
    /// only then can a calibration personalise it ([`PathScale`]).
    pub fn from_subject_splines(&self) -> bool {
        self.from_splines
    }

    /// From given lengths (one column per MTU, metres, named by any of its names) and moment
    /// arms (per DOF, its name and a series with one column per MTU, metres, `r = −∂l/∂q`),
    /// all on the same time axis. Every MTU of the subject needs a length, and a moment arm
    /// about each DOF it lists; other columns are ignored. A subject with personalised paths
    /// ([`Subject::path_scales`]) is refused: its geometry is its scaled B-splines, which given
    /// lengths and moment arms would silently bypass.
    pub fn prescribed(
        subject: &Subject,
        lengths: &TimeSeries,
        moment_arms: &[(String, TimeSeries)],
    ) -> Result<Self> {
        if let Some(p) = subject.path_scales.first() {
            return Err(ModelError::mtu(
                &p.mtu,
                MtuPart::Whole,
                format!(
                    "its path is personalised (path scale {}), which acts on the subject's \
                     B-splines only: prescribed lengths and moment arms cannot carry it (use \
                     the subject's kinematics, or a subject without path_scales)",
                    p.scale
                ),
            ));
        }
        Self::assemble(subject, lengths, moment_arms)
    }

    fn assemble(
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
                    ModelError::mtu(
                        &mtus[m].name,
                        MtuPart::Kinematics,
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
                .ok_or_else(|| ModelError::MomentArm {
                    mtu: mtus[m].name.clone(),
                    dof: dof.name.clone(),
                    reason: format!(
                        "no series about this DOF (given: {})",
                        moment_arms
                            .iter()
                            .map(|(n, _)| n.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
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
                .map_err(|reason| ModelError::mtu(&mtus[m].name, MtuPart::Kinematics, reason))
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
            from_splines: false,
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
            from_splines: self.from_splines,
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
        Err(ModelError::Dof {
            dof: dof.to_string(),
            grid: false,
            reason: "its moment arms' time axis is not that of the MTU lengths".into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use impulso_kinematics::{Axis, EndCondition, NamedSpline};

    use super::*;

    /// A two-DOF MTU (knee and ankle) and a one-DOF one.
    fn kinematics() -> MtuKinematics {
        let knee = Axis::new(-1.3, 0.2, 8).unwrap();
        let ankle = Axis::new(-0.7, 0.5, 8).unwrap();
        let knee_nodes = knee.nodes();
        let gas: Vec<f64> = ankle
            .nodes()
            .iter()
            .flat_map(|&a| {
                knee_nodes
                    .iter()
                    .map(move |&k| 0.45 + 0.02 * k + 0.04 * a + 0.01 * (k * a).sin())
            })
            .collect();
        let sol: Vec<f64> = ankle.nodes().iter().map(|&a| 0.3 + 0.045 * a).collect();
        let named = |mtu: &str, dofs: &[&str], spline| NamedSpline {
            mtu: mtu.into(),
            dofs: dofs.iter().map(|d| d.to_string()).collect(),
            spline,
        };
        let gas = TensorSpline::interpolate(vec![knee, ankle], &gas, EndCondition::NotAKnot);
        let sol = TensorSpline::interpolate(vec![ankle], &sol, EndCondition::NotAKnot);
        MtuKinematics::from_named(
            vec![
                named(
                    "med_gas_r",
                    &["knee_angle_r", "ankle_angle_r"],
                    gas.unwrap().into(),
                ),
                named("soleus_r", &["ankle_angle_r"], sol.unwrap().into()),
            ],
            "test",
        )
        .unwrap()
    }

    /// After scaling, the lengths are k times the model's, and every moment arm is the
    /// negative derivative of the scaled length (central differences) and k times the
    /// model's; an unscaled MTU is untouched, bit for bit.
    #[test]
    fn scaled_paths_keep_the_moment_arm_the_derivative_of_the_length() {
        let own = kinematics();
        let gas = own.mtus().index_of("med_gas_r").unwrap();
        let sol = own.mtus().index_of("soleus_r").unwrap();
        let scaled = scale_paths(&own, &[(gas, 1.15)]).unwrap();
        let knee = own.dofs().index_of("knee_angle_r").unwrap();
        let ankle = own.dofs().index_of("ankle_angle_r").unwrap();
        let (mut a, mut b) = (own.buffer(), scaled.buffer());
        let length = |k: &MtuKinematics, pose: &[f64], m: usize| {
            let mut buffer = k.buffer();
            k.evaluate(pose, &mut buffer).unwrap();
            buffer.lengths()[m]
        };
        for i in 0..20 {
            let mut pose = vec![0.0; own.dofs().len()];
            pose[knee] = -1.2 + 0.07 * i as f64;
            pose[ankle] = -0.6 + 0.05 * i as f64;
            own.evaluate(&pose, &mut a).unwrap();
            scaled.evaluate(&pose, &mut b).unwrap();
            assert!((b.lengths()[gas] - 1.15 * a.lengths()[gas]).abs() < 1e-14);
            assert_eq!(b.lengths()[sol].to_bits(), a.lengths()[sol].to_bits());
            for (p, &(m, d)) in scaled.moment_arm_pairs().iter().enumerate() {
                let k = if m == gas { 1.15 } else { 1.0 };
                assert!((b.moment_arms()[p] - k * a.moment_arms()[p]).abs() < 1e-14);
                let h = 1e-6;
                let (mut up, mut down) = (pose.clone(), pose.clone());
                up[d] += h;
                down[d] -= h;
                let derivative = (length(&scaled, &up, m) - length(&scaled, &down, m)) / (2.0 * h);
                assert!(
                    (b.moment_arms()[p] + derivative).abs() < 1e-8,
                    "MTU {m} DOF {d}: r {} vs -dl/dq {}",
                    b.moment_arms()[p],
                    -derivative
                );
            }
        }
        assert!(scale_paths(&own, &[(gas, 0.0)]).is_err());
        assert!(scale_paths(&own, &[(7, 1.1)]).is_err());
    }
}
