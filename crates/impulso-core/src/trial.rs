//! A recorded trial: what one walking or running bout gives the model.
//!
//! Joint angles are required (radians, one column per DOF); EMG envelopes, inverse-dynamics
//! moments (N·m, one column per DOF) and ground reactions are optional; stance phases are found
//! from the ground reactions or given. [`Trial::check`] verifies that the parts agree: angles in
//! radians, time bases that overlap, moments on the DOFs that the angles give.

use crate::error::{Error, Result};
use crate::events::{Stance, StanceDetector};
use crate::series::{TimeSeries, Unit};

/// One trial of one subject.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Trial {
    /// A name for reports (e.g. `walk36`).
    pub name: String,
    /// Joint angles, radians, columns named by DOF.
    pub angles: TimeSeries,
    /// EMG envelopes, columns named by channel (usually normalised to [0, 1]).
    pub emg: Option<TimeSeries>,
    /// Experimental (inverse-dynamics) joint moments, N·m, columns named by DOF.
    pub moments: Option<TimeSeries>,
    /// Ground reaction forces, N.
    pub ground_reaction: Option<TimeSeries>,
    /// Stance phases, in time order.
    pub stances: Vec<Stance>,
}

impl Trial {
    /// A trial with angles only.
    pub fn new(name: impl Into<String>, angles: TimeSeries) -> Self {
        Trial {
            name: name.into(),
            angles,
            emg: None,
            moments: None,
            ground_reaction: None,
            stances: Vec::new(),
        }
    }

    /// Finds the stance phases from the ground-reaction column `vertical` (e.g.
    /// `ground_force_vy`), replacing any already set, and returns how many were found.
    pub fn detect_stances(&mut self, vertical: &str, detector: &StanceDetector) -> Result<usize> {
        let grf = self
            .ground_reaction
            .as_ref()
            .ok_or_else(|| Error::Empty(format!("ground reactions of trial '{}'", self.name)))?;
        self.stances = detector.detect(grf.time(), grf.column(vertical)?)?;
        Ok(self.stances.len())
    }

    /// Checks that the parts of the trial fit together.
    pub fn check(&self) -> Result<()> {
        if self.angles.is_empty() {
            return Err(Error::Empty(format!(
                "joint angles of trial '{}'",
                self.name
            )));
        }
        if let Some(i) = self.angles.units().iter().position(|&u| u == Unit::Degree) {
            return Err(Error::invalid(
                format!("unit of angle '{}'", self.angles.names()[i]),
                "degrees",
                "angles inside Impulso are radians: convert with TimeSeries::to_radians",
            ));
        }
        let (a0, a1) = self.angles.span().unwrap_or((0.0, 0.0));
        let parts = [
            ("EMG", self.emg.as_ref()),
            ("moments", self.moments.as_ref()),
            ("ground reactions", self.ground_reaction.as_ref()),
        ];
        for (what, part) in parts {
            let Some(series) = part else { continue };
            let (b0, b1) = series
                .span()
                .ok_or_else(|| Error::Empty(format!("{what} of trial '{}'", self.name)))?;
            if b1 < a0 || b0 > a1 {
                return Err(Error::invalid(
                    format!("time base of {what}"),
                    format!("[{b0}, {b1}] s"),
                    format!("does not overlap the joint angles' [{a0}, {a1}] s"),
                ));
            }
        }
        if let Some(moments) = &self.moments {
            for name in moments.names() {
                if self.angles.column_index(name).is_none() {
                    return Err(Error::MissingColumn {
                        name: name.clone(),
                        available: self.angles.names().join(", "),
                    });
                }
            }
        }
        for w in self.stances.windows(2) {
            if w[1].start < w[0].end {
                return Err(Error::invalid(
                    "stances",
                    format!("{:?} and {:?}", w[0], w[1]),
                    "overlap or are out of order",
                ));
            }
        }
        Ok(())
    }
}
