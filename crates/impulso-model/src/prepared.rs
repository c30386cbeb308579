//! [`PreparedTrial`]: a trial's inputs computed once — the MTU geometry and the excitations of
//! every MTU at every frame — so that a calibration can simulate it again and again.

use impulso_activation::ElectromechanicalDelay;
use impulso_core::TimeSeries;

use crate::drive::ExcitationDrive;
use crate::geometry::TrialGeometry;
use crate::subject::Subject;
use crate::{ExcitationProblem, ModelError, Result, SamplePlace};

/// The inputs of one trial, ready for the model.
///
/// The model runs at the rate of the geometry's frames (the trial's kinematics), which must be
/// uniformly sampled, and the electromechanical delay `d` must be a whole number `D` of
/// samples at that rate (an error says so otherwise: resample the angles first). The
/// activation filter at frame `k` is fed `e(t_k − d)`: the excitation of frame `k − D`, or,
/// for the first `D` frames, the excitation the drive gives at the `D` instants before the
/// first frame (the *pre-roll*: EMG recorded before the kinematics start, or primitives and
/// held values). Stepping a `Model` frame by frame after `Model::preload`ing the pre-roll
/// gives exactly the same numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct PreparedTrial {
    geometry: TrialGeometry,
    rate: f64,
    delay: ElectromechanicalDelay,
    excitations: Vec<Vec<f64>>,
    pre_roll: Vec<Vec<f64>>,
    /// Per MTU: filter inputs stepped before the first frame, no frame logged (a schedule's).
    warm_up: Vec<Vec<f64>>,
    drive: String,
    notes: Vec<String>,
}

impl PreparedTrial {
    /// The geometry and the excitations `drive` gives for `subject`'s MTUs.
    pub fn new(
        subject: &Subject,
        geometry: TrialGeometry,
        drive: &mut dyn ExcitationDrive,
    ) -> Result<Self> {
        let (rate, delay) = model_rate(subject, &geometry)?;
        let n = subject.mtus.len();
        crate::error::check_len("MTUs of the excitation drive", n, drive.n_mtus())?;
        let d = delay.samples();
        let t0 = geometry.time()[0];
        let mut times: Vec<f64> = (0..d).map(|j| t0 - (d - j) as f64 / rate).collect();
        times.extend_from_slice(geometry.time());
        let mut all = vec![Vec::new(); n];
        drive.excitations(&times, &mut all)?;
        let mut excitations = Vec::with_capacity(n);
        let mut pre_roll = Vec::with_capacity(n);
        for (m, mut column) in all.into_iter().enumerate() {
            crate::error::check_len(
                &format!("excitations of MTU '{}'", subject.mtus[m].name),
                times.len(),
                column.len(),
            )?;
            if let Some(k) = column.iter().position(|e| !e.is_finite()) {
                return Err(ModelError::Excitation {
                    mtu: subject.mtus[m].name.clone(),
                    problem: ExcitationProblem::NonFinite {
                        value: column[k],
                        at: SamplePlace::Time(times[k]),
                    },
                });
            }
            let frames = column.split_off(d);
            pre_roll.push(column);
            excitations.push(frames);
        }
        Ok(PreparedTrial {
            geometry,
            rate,
            delay,
            excitations,
            pre_roll,
            warm_up: vec![Vec::new(); n],
            drive: drive.describe(),
            notes: drive.notes(),
        })
    }

    /// The trial that `schedule` lays out: frame `k` (the geometry's) fed sample
    /// `schedule.frames[k]` of `excitations` (per MTU of `subject`, in its order, the samples
    /// the schedule's rows index), after the filter has been stepped through the samples of
    /// `schedule.warm_up`. The electromechanical delay is the schedule's business (its pairing
    /// of samples and frames): the trial has none, and neither has the model built for it
    /// ([`crate::Model::for_trial`]). The frames may be unevenly spaced: the rate is their
    /// mean (1 Hz for one frame); run with [`crate::TimeBase::FrameTimes`] to take each step
    /// from the frame times.
    pub fn scheduled(
        subject: &Subject,
        geometry: TrialGeometry,
        excitations: &[Vec<f64>],
        schedule: &ExcitationSchedule,
        drive: impl Into<String>,
    ) -> Result<Self> {
        let n = subject.mtus.len();
        crate::error::check_len("excitation columns", n, excitations.len())?;
        crate::error::check_len("scheduled frames", geometry.len(), schedule.frames.len())?;
        let time = geometry.time();
        let rate = match time.len() {
            0 | 1 => 1.0,
            k => (k - 1) as f64 / (time[k - 1] - time[0]),
        };
        if !(rate.is_finite() && rate > 0.0) {
            return Err(ModelError::input(
                "scheduled frames",
                "their times must be finite and increasing",
            ));
        }
        let pick = |m: usize, rows: &[usize]| -> Result<Vec<f64>> {
            let column = &excitations[m];
            rows.iter()
                .map(|&r| match column.get(r) {
                    Some(e) if e.is_finite() => Ok(*e),
                    found => Err(ModelError::Excitation {
                        mtu: subject.mtus[m].name.clone(),
                        problem: match found {
                            Some(&value) => ExcitationProblem::NonFinite {
                                value,
                                at: SamplePlace::Sample(r),
                            },
                            None => ExcitationProblem::Missing {
                                sample: r,
                                len: column.len(),
                            },
                        },
                    }),
                })
                .collect()
        };
        Ok(PreparedTrial {
            geometry,
            rate,
            delay: ElectromechanicalDelay::from_seconds(0.0, rate)?,
            excitations: (0..n)
                .map(|m| pick(m, &schedule.frames))
                .collect::<Result<_>>()?,
            pre_roll: vec![Vec::new(); n],
            warm_up: (0..n)
                .map(|m| pick(m, &schedule.warm_up))
                .collect::<Result<_>>()?,
            drive: drive.into(),
            notes: Vec::new(),
        })
    }

    /// The geometry.
    pub fn geometry(&self) -> &TrialGeometry {
        &self.geometry
    }

    /// Frame times, s.
    pub fn time(&self) -> &[f64] {
        self.geometry.time()
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.geometry.len()
    }

    /// True with no frame (never).
    pub fn is_empty(&self) -> bool {
        self.geometry.is_empty()
    }

    /// The model's sample rate for this trial, Hz.
    pub fn rate(&self) -> f64 {
        self.rate
    }

    /// The electromechanical delay at that rate.
    pub fn delay(&self) -> ElectromechanicalDelay {
        self.delay
    }

    /// Excitation of MTU `m` at each frame time (before the delay).
    ///
    /// # Panics
    /// If `m` is not below the number of MTUs.
    pub fn excitation(&self, m: usize) -> &[f64] {
        &self.excitations[m]
    }

    /// Excitation of MTU `m` at the `D` instants before the first frame.
    ///
    /// # Panics
    /// If `m` is not below the number of MTUs.
    pub fn pre_roll(&self, m: usize) -> &[f64] {
        &self.pre_roll[m]
    }

    /// The pre-roll frame `j` (`0..D`) of every MTU, for `Model::preload`.
    ///
    /// # Panics
    /// If `j` is not below the delay in samples.
    pub fn pre_roll_frame(&self, j: usize) -> Vec<f64> {
        self.pre_roll.iter().map(|p| p[j]).collect()
    }

    /// What the activation filter of MTU `m` is stepped through before the first frame (a
    /// [`PreparedTrial::scheduled`] trial's warm-up; empty otherwise).
    ///
    /// # Panics
    /// If `m` is not below the number of MTUs.
    pub fn warm_up(&self, m: usize) -> &[f64] {
        &self.warm_up[m]
    }

    /// What the activation filter of MTU `m` is fed at each frame: `e(t_k − d)`.
    ///
    /// # Panics
    /// If `m` is not below the number of MTUs.
    pub fn filter_input(&self, m: usize) -> impl Iterator<Item = f64> + '_ {
        let n = self.len() - self.delay.samples().min(self.len());
        self.pre_roll[m]
            .iter()
            .chain(&self.excitations[m][..n])
            .copied()
            .take(self.len())
    }

    /// Frames `start..end` only, e.g. the stances a calibration uses. The pre-roll of the
    /// slice is the excitation of the `D` instants before `start` (the trial's own frames, or
    /// its pre-roll), so frame `start`'s filter input is the same as in the whole trial; the
    /// model's state still starts from rest at `start`.
    pub fn slice(&self, start: usize, end: usize) -> Result<Self> {
        let geometry = self.geometry.slice(start, end)?;
        let d = self.delay.samples();
        let before = |m: usize| -> Vec<f64> {
            (start as isize - d as isize..start as isize)
                .map(|k| {
                    if k >= 0 {
                        self.excitations[m][k as usize]
                    } else {
                        self.pre_roll[m][(k + d as isize) as usize]
                    }
                })
                .collect()
        };
        let n = self.excitations.len();
        Ok(PreparedTrial {
            geometry,
            rate: self.rate,
            delay: self.delay,
            excitations: self
                .excitations
                .iter()
                .map(|e| e[start..end].to_vec())
                .collect(),
            pre_roll: (0..n).map(before).collect(),
            warm_up: if start == 0 {
                self.warm_up.clone()
            } else {
                vec![Vec::new(); n]
            },
            drive: self.drive.clone(),
            notes: self.notes.clone(),
        })
    }

    /// The drive, as it describes itself.
    pub fn drive(&self) -> &str {
        &self.drive
    }

    /// What the drive did to its inputs (resampling, held values).
    pub fn notes(&self) -> &[String] {
        &self.notes
    }
}

/// Which rows of an excitation series feed the activation filters, frame by frame: a run's
/// pairing of excitation samples and frames as data (CEINMS 0.9's, for instance, with its
/// warm-up over the samples before the first frame and its dropped or reused samples).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ExcitationSchedule {
    /// Rows stepped through the filters before the first frame, in order.
    pub warm_up: Vec<usize>,
    /// The row of each frame (the filters step once per frame).
    pub frames: Vec<usize>,
}

/// The model's rate (that of the geometry's frames) and the delay in samples at that rate.
pub(crate) fn model_rate(
    subject: &Subject,
    geometry: &TrialGeometry,
) -> Result<(f64, ElectromechanicalDelay)> {
    let time = TimeSeries::new(geometry.time().to_vec(), Vec::new(), Vec::new())?;
    let rate = time.sample_rate().ok_or_else(|| {
        ModelError::input(
            "trial frames",
            "are not uniformly sampled (or fewer than 2): the model runs at the rate of the \
             trial's kinematics; resample them first (TimeSeries::resample_uniform)",
        )
    })?;
    let delay = delay_at(subject, rate)?;
    Ok((rate, delay))
}

/// The subject's electromechanical delay at `rate`, with an error that says what to do.
pub(crate) fn delay_at(subject: &Subject, rate: f64) -> Result<ElectromechanicalDelay> {
    ElectromechanicalDelay::from_seconds(subject.electromechanical_delay, rate).map_err(|_| {
        ModelError::input(
            "electromechanical delay",
            format!(
                "{} s is {} samples at the model's rate of {rate} Hz (the rate of the trial's \
                 kinematics), not a whole number: resample the kinematics to a rate that makes \
                 it one (e.g. 100, 200 or 1000 Hz for 10 ms)",
                subject.electromechanical_delay,
                subject.electromechanical_delay * rate
            ),
        )
    })
}
