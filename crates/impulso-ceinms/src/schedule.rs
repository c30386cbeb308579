//! How CEINMS 0.9 pairs EMG samples with MTU frames offline (`ModelEvaluationOffline`), as
//! data: which EMG sample drives each frame, which ones warm the filter up before the first
//! frame, and at what time each frame is logged.
//!
//! Times are compared with CEINMS's tolerance of 1e-4 s (`TimeCompare`): `a < b` means
//! `a < b` and `|a − b| > 1e-4`. With `emgTime = t_EMG + emDelay`:
//!
//! 1. before the first frame, every EMG sample whose `emgTime` is earlier than the first
//!    frame's time is filtered (activation updated and pushed): the **pre-roll**;
//! 2. each frame (MTU lengths and moment arms at `t`) takes the first EMG sample whose
//!    `emgTime` is not earlier than `t`; samples passed over on the way are dropped (after the
//!    first frame they never reach the filter), and when the EMG is slower than the frames the
//!    same sample drives several frames. The filter steps once per frame;
//! 3. the frame is logged at that sample's `emgTime`, not at `t`;
//! 4. the run stops after the frame that used the last EMG sample, or after the last frame.
//!
//! The external torque of a frame is the first torque sample not earlier than `t` (or the
//! last one). Use the frame's `emg` index into the excitation rows, `lmt` into the length and
//! moment-arm rows.

/// CEINMS's tolerance on time comparisons, s (`COMPARE_TOLERANCE`).
pub const TIME_TOLERANCE: f64 = 1e-4;

/// `a` earlier than `b` as CEINMS compares times.
pub(crate) fn earlier(a: f64, b: f64) -> bool {
    (a - b).abs() > TIME_TOLERANCE && a < b
}

/// One model frame of a CEINMS offline run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScheduledFrame {
    /// Row of the MTU lengths and moment arms.
    pub lmt: usize,
    /// Row of the excitations.
    pub emg: usize,
    /// Logged time: the EMG sample's time plus the electromechanical delay.
    pub time: f64,
    /// Row of the external torques, when there are any.
    pub torque: Option<usize>,
}

/// The pairing of a whole offline run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Schedule {
    /// EMG rows filtered before the first frame, in order.
    pub pre_roll: Vec<usize>,
    /// The frames, in order.
    pub frames: Vec<ScheduledFrame>,
}

impl Schedule {
    /// CEINMS's pairing of MTU frames at `lmt_time` with EMG samples at `emg_time` (both
    /// increasing) for the delay `em_delay`, and of external torques at `torque_time`.
    pub fn ceinms(
        lmt_time: &[f64],
        emg_time: &[f64],
        em_delay: f64,
        torque_time: Option<&[f64]>,
    ) -> Schedule {
        let mut schedule = Schedule::default();
        if lmt_time.is_empty() || emg_time.is_empty() {
            return schedule;
        }
        let mut next_emg = 0;
        let mut current_emg: Option<usize> = None;
        let mut emg_at = f64::NEG_INFINITY;
        let mut first_frame_reached = false;
        let mut next_torque = 0;
        let mut current_torque = None;
        let mut torque_at = f64::NEG_INFINITY;
        for (lmt, &t) in lmt_time.iter().enumerate() {
            if let Some(times) = torque_time {
                while earlier(torque_at, t) && next_torque < times.len() {
                    current_torque = Some(next_torque);
                    torque_at = times[next_torque];
                    next_torque += 1;
                }
            }
            while earlier(emg_at, t) {
                // CEINMS reads past the end of its EMG queue here; Impulso stops.
                if next_emg == emg_time.len() {
                    return schedule;
                }
                current_emg = Some(next_emg);
                emg_at = emg_time[next_emg] + em_delay;
                if !earlier(emg_at, t) {
                    first_frame_reached = true;
                }
                if !first_frame_reached {
                    schedule.pre_roll.push(next_emg);
                }
                next_emg += 1;
            }
            let Some(emg) = current_emg else {
                return schedule;
            };
            schedule.frames.push(ScheduledFrame {
                lmt,
                emg,
                time: emg_at,
                torque: current_torque,
            });
            if next_emg == emg_time.len() {
                break;
            }
        }
        schedule
    }

    /// True when each frame takes the EMG sample right after the previous frame's (no sample
    /// dropped, none reused): then CEINMS's preparatory pass (`initOfflineCurve`) filters the
    /// EMG exactly as the main pass does, and its fibre lengths are the main pass's.
    pub fn is_one_to_one(&self) -> bool {
        let start = self.pre_roll.len();
        self.frames
            .iter()
            .enumerate()
            .all(|(i, f)| f.emg == start + i)
    }

    /// The logged times.
    pub fn times(&self) -> Vec<f64> {
        self.frames.iter().map(|f| f.time).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(start: f64, n: usize, dt: f64) -> Vec<f64> {
        (0..n).map(|i| start + i as f64 * dt).collect()
    }

    #[test]
    fn the_fixture_layout() {
        // EMG from 0, frames from 0.01, delay 0.01: frame k takes EMG sample k.
        let s = Schedule::ceinms(&grid(0.01, 1000, 0.01), &grid(0.0, 1001, 0.01), 0.01, None);
        assert!(s.pre_roll.is_empty());
        assert_eq!(s.frames.len(), 1000);
        assert!(
            s.frames
                .iter()
                .enumerate()
                .all(|(k, f)| f.emg == k && f.lmt == k)
        );
        assert!((s.frames[0].time - 0.01).abs() < 1e-15);
        assert!(s.is_one_to_one());
    }

    #[test]
    fn early_emg_warms_up_and_late_emg_ends_the_run() {
        // EMG from -0.05: five samples of pre-roll before the frame at 0.01.
        let s = Schedule::ceinms(&grid(0.01, 10, 0.01), &grid(-0.05, 12, 0.01), 0.01, None);
        assert_eq!(s.pre_roll, vec![0, 1, 2, 3, 4]);
        assert_eq!(s.frames[0].emg, 5);
        // 12 EMG samples, 5 + 1 used by the first frame: 6 more frames, then the EMG ends.
        assert_eq!(s.frames.len(), 7);
        assert!(s.is_one_to_one());
    }

    #[test]
    fn faster_emg_is_subsampled_and_slower_emg_reused() {
        let fast = Schedule::ceinms(&grid(0.0, 5, 0.01), &grid(0.0, 50, 0.001), 0.0, None);
        assert_eq!(
            fast.frames.iter().map(|f| f.emg).collect::<Vec<_>>(),
            vec![0, 10, 20, 30, 40]
        );
        assert!(!fast.is_one_to_one());
        let slow = Schedule::ceinms(&grid(0.0, 4, 0.01), &grid(0.0, 3, 0.02), 0.0, None);
        assert_eq!(
            slow.frames
                .iter()
                .map(|f| (f.emg, f.time))
                .collect::<Vec<_>>(),
            vec![(0, 0.0), (1, 0.02), (1, 0.02), (2, 0.04)]
        );
    }

    #[test]
    fn torques_and_tolerance() {
        let torque = grid(0.01, 3, 0.01);
        // An EMG time 5e-5 s early still counts as "not earlier".
        let s = Schedule::ceinms(
            &[0.01, 0.02, 0.03],
            &[0.00995, 0.02, 0.03],
            0.0,
            Some(&torque),
        );
        assert_eq!(s.frames[0].emg, 0);
        assert!(s.pre_roll.is_empty());
        assert_eq!(
            s.frames.iter().map(|f| f.torque).collect::<Vec<_>>(),
            vec![Some(0), Some(1), Some(2)]
        );
    }
}
