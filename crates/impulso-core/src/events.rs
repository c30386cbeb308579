//! Gait events and stance phases from the vertical ground reaction force (SPEC §2).
//!
//! A stance begins when the vertical force rises through `threshold` (20 N by default) and ends
//! when it falls through `threshold − hysteresis`; both instants are interpolated linearly
//! between samples. Stances shorter than `min_duration` (0.2 s) or cut by either end of the
//! recording are dropped.
//!
//! On an instrumented treadmill the other foot often lands partly on this foot's belt. Those
//! contacts come half a stride after this foot's own, so two stances of one foot must start at
//! least `min_stride_fraction` (70 %) of the stride period apart. The stride period is the
//! median interval between the contacts of at least half the 90th-percentile impulse; where contacts conflict,
//! the set with the largest total impulse (∫F dt) is kept (weighted interval scheduling). In the
//! run81 fixture this removes about 40 other-foot contacts (peaks of 120–1190 N against ~1400 N)
//! and keeps every right-foot stance, even the one that carried only 1080 N.
//!
//! ```
//! use impulso_core::events::StanceDetector;
//! let time: Vec<f64> = (0..300).map(|i| i as f64 * 0.01).collect();
//! // One 0.8-s contact from t = 1.0 s to t = 1.8 s.
//! let force: Vec<f64> = time.iter().map(|&t| if (1.0..1.8).contains(&t) { 700.0 } else { 0.0 }).collect();
//! let stances = StanceDetector::default().detect(&time, &force).unwrap();
//! assert_eq!(stances.len(), 1);
//! assert!((stances[0].duration() - 0.8).abs() < 0.02);
//! ```

use crate::error::{Error, Result, ensure_finite};

/// One stance phase: from foot strike to foot off, in seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Stance {
    /// Foot strike.
    pub start: f64,
    /// Foot off.
    pub end: f64,
}

impl Stance {
    /// Duration in seconds.
    pub fn duration(&self) -> f64 {
        self.end - self.start
    }

    /// The time at `percent` (0–100) of this stance.
    pub fn time_at(&self, percent: f64) -> f64 {
        self.start + percent / 100.0 * self.duration()
    }
}

/// Settings of the stance detector, checked at construction.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StanceDetector {
    /// Force above which the foot is on the ground, N.
    pub threshold: f64,
    /// The force must fall this far below `threshold` to end a stance, N.
    pub hysteresis: f64,
    /// Shorter stances are dropped, s.
    pub min_duration: f64,
    /// Two stances must start at least this fraction of the stride period apart; conflicting
    /// contacts are resolved by impulse (0 keeps every contact).
    pub min_stride_fraction: f64,
}

impl Default for StanceDetector {
    fn default() -> Self {
        StanceDetector {
            threshold: 20.0,
            hysteresis: 5.0,
            min_duration: 0.2,
            min_stride_fraction: 0.7,
        }
    }
}

impl StanceDetector {
    /// A detector with the given settings, validated.
    pub fn new(
        threshold: f64,
        hysteresis: f64,
        min_duration: f64,
        min_stride_fraction: f64,
    ) -> Result<Self> {
        if !(threshold.is_finite() && threshold > 0.0) {
            return Err(Error::invalid(
                "threshold",
                threshold,
                "must be a positive force in N",
            ));
        }
        if !(hysteresis.is_finite() && (0.0..threshold).contains(&hysteresis)) {
            return Err(Error::invalid(
                "hysteresis",
                hysteresis,
                format!("must be in [0, threshold = {threshold}) N"),
            ));
        }
        if !(min_duration.is_finite() && min_duration >= 0.0) {
            return Err(Error::invalid(
                "min_duration",
                min_duration,
                "must be >= 0 s",
            ));
        }
        if !(0.0..1.0).contains(&min_stride_fraction) {
            return Err(Error::invalid(
                "min_stride_fraction",
                min_stride_fraction,
                "must be in [0, 1)",
            ));
        }
        Ok(StanceDetector {
            threshold,
            hysteresis,
            min_duration,
            min_stride_fraction,
        })
    }

    /// Finds the complete stances in a vertical force signal.
    pub fn detect(&self, time: &[f64], vertical_force: &[f64]) -> Result<Vec<Stance>> {
        if time.len() != vertical_force.len() {
            return Err(Error::LengthMismatch {
                what: "vertical force".into(),
                expected: time.len(),
                found: vertical_force.len(),
            });
        }
        if time.is_empty() {
            return Err(Error::Empty("vertical force".into()));
        }
        ensure_finite("time", time)?;
        ensure_finite("vertical force", vertical_force)?;
        let on = self.threshold;
        let off = self.threshold - self.hysteresis;
        let crossing = |i: usize, level: f64| {
            let (f0, f1) = (vertical_force[i - 1], vertical_force[i]);
            let w = if f1 != f0 {
                (level - f0) / (f1 - f0)
            } else {
                1.0
            };
            time[i - 1] + w.clamp(0.0, 1.0) * (time[i] - time[i - 1])
        };
        // A contact already under way at the first sample is cut by the file: skip it.
        let mut in_stance = vertical_force[0] >= on;
        let mut cut = in_stance;
        let mut start = f64::NAN;
        // (stance, impulse) of every complete contact.
        let mut contacts = Vec::new();
        let mut impulse = 0.0;
        for i in 1..time.len() {
            let f = vertical_force[i];
            if !in_stance && f >= on {
                in_stance = true;
                cut = false;
                start = crossing(i, on);
                impulse = 0.0;
            } else if in_stance && f < off {
                in_stance = false;
                if !cut {
                    let end = crossing(i, off);
                    if end - start >= self.min_duration {
                        contacts.push((Stance { start, end }, impulse));
                    }
                }
                cut = false;
            }
            if in_stance {
                impulse += 0.5 * (f + vertical_force[i - 1]) * (time[i] - time[i - 1]);
            }
        }
        // A stance still open at the last sample is cut by the file's end: dropped.
        Ok(self.one_foot(contacts))
    }

    /// Keeps the contacts of one foot: the heaviest set whose starts are at least
    /// `min_stride_fraction` of a stride apart.
    fn one_foot(&self, contacts: Vec<(Stance, f64)>) -> Vec<Stance> {
        let Some(stride) = stride_period(&contacts) else {
            return contacts.into_iter().map(|c| c.0).collect();
        };
        let gap = self.min_stride_fraction * stride;
        let n = contacts.len();
        // best[j]: the largest total impulse using contacts 0..j; take[j]: contact j-1 is in it.
        let mut best = vec![0.0; n + 1];
        let mut take = vec![false; n + 1];
        let mut previous = vec![0usize; n + 1];
        for j in 1..=n {
            let (stance, weight) = contacts[j - 1];
            // Contacts 0..p start at least `gap` before this one.
            let p = contacts[..j - 1].partition_point(|c| c.0.start <= stance.start - gap);
            previous[j] = p;
            let with = weight + best[p];
            if with > best[j - 1] {
                best[j] = with;
                take[j] = true;
            } else {
                best[j] = best[j - 1];
            }
        }
        let mut kept = Vec::new();
        let mut j = n;
        while j > 0 {
            if take[j] {
                kept.push(contacts[j - 1].0);
                j = previous[j];
            } else {
                j -= 1;
            }
        }
        kept.reverse();
        kept
    }
}

/// The median interval between consecutive contacts of at least half the 90th-percentile
/// impulse, when there are at least three of them.
fn stride_period(contacts: &[(Stance, f64)]) -> Option<f64> {
    let mut impulses: Vec<f64> = contacts.iter().map(|c| c.1).collect();
    impulses.sort_by(f64::total_cmp);
    let high = *impulses.get(impulses.len() * 9 / 10)?;
    let strong: Vec<f64> = contacts
        .iter()
        .filter(|c| c.1 >= 0.5 * high)
        .map(|c| c.0.start)
        .collect();
    if strong.len() < 3 {
        return None;
    }
    let mut intervals: Vec<f64> = strong.windows(2).map(|w| w[1] - w[0]).collect();
    intervals.sort_by(f64::total_cmp);
    Some(intervals[intervals.len() / 2])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gait(n_steps: usize) -> (Vec<f64>, Vec<f64>) {
        // 1.1-s strides, 0.65-s stances, half-sine force of 800 N, starting mid-stance.
        let dt = 0.001;
        let n = (n_steps as f64 * 1.1 / dt) as usize;
        let time: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
        let force = time
            .iter()
            .map(|&t| {
                let phase = (t + 0.3) % 1.1;
                if phase < 0.65 {
                    800.0 * (std::f64::consts::PI * phase / 0.65).sin() + 30.0
                } else {
                    2.0
                }
            })
            .collect();
        (time, force)
    }

    #[test]
    fn counts_complete_stances_only() {
        let (time, force) = gait(10);
        let stances = StanceDetector::default().detect(&time, &force).unwrap();
        // The first contact is cut by the start, the last stride may be cut by the end.
        assert!(
            stances.len() == 9 || stances.len() == 8,
            "{}",
            stances.len()
        );
        for s in &stances {
            assert!((s.duration() - 0.65).abs() < 0.01, "{s:?}");
        }
    }

    #[test]
    fn low_bumps_between_stances_are_not_stances() {
        let (time, mut force) = gait(10);
        // A 130-N, 0.3-s bump in every swing phase.
        for (t, f) in time.iter().zip(force.iter_mut()) {
            let phase = (t + 0.3) % 1.1;
            if (0.7..1.0).contains(&phase) {
                *f = 130.0 * (std::f64::consts::PI * (phase - 0.7) / 0.3).sin() + 2.0;
            }
        }
        let all = StanceDetector {
            min_stride_fraction: 0.0,
            ..StanceDetector::default()
        };
        let with_bumps = all.detect(&time, &force).unwrap().len();
        let real = StanceDetector::default().detect(&time, &force).unwrap();
        assert!(with_bumps >= 16, "{with_bumps}");
        assert!(real.len() <= 9 && real.len() >= 8, "{}", real.len());
    }

    #[test]
    fn short_blips_and_bad_settings() {
        let time: Vec<f64> = (0..100).map(|i| i as f64 * 0.01).collect();
        let force: Vec<f64> = time
            .iter()
            .map(|&t| if (0.5..0.6).contains(&t) { 500.0 } else { 0.0 })
            .collect();
        assert!(
            StanceDetector::default()
                .detect(&time, &force)
                .unwrap()
                .is_empty()
        );
        assert!(StanceDetector::new(20.0, 25.0, 0.2, 0.3).is_err());
        assert!(StanceDetector::new(20.0, 5.0, 0.2, 1.5).is_err());
        let mut bad = force.clone();
        bad[3] = f64::NAN;
        assert!(StanceDetector::default().detect(&time, &bad).is_err());
    }
}
