//! The EMG envelopes of the scaled subject, made from the raw 2 kHz recording
//! (`fixtures/rajagopal-walk/emg_walk_raw_2000Hz.csv`, A/D counts) with `impulso-signal`'s
//! envelope pipeline as SPEC §3 and the CEINMS-RT path define it (offset removal, band-pass
//! 30–450 Hz, full-wave rectification, low-pass 6 Hz, Butterworth order 4 forward and backward),
//! normalised to each channel's peak over the trial, then sampled at the kinematics' frames.
//! Their agreement with the envelopes the distribution ships (its own processing,
//! `emg_walk_envelopes.csv`) is measured per channel on the shipped samples.

use std::path::Path;

use anyhow::{Context, Result, ensure};
use impulso_core::metrics::pearson;
use impulso_core::{Agreement, TimeSeries, Unit};
use impulso_signal::{EnvelopeSettings, PeakNormalization, emg_envelope};

/// The raw recording, relative to the dataset's folder.
pub const RAW: &str = "emg_walk_raw_2000Hz.csv";
/// The distribution's envelopes, relative to the dataset's folder.
pub const SHIPPED: &str = "emg_walk_envelopes.csv";

/// One channel's agreement between Impulso's envelope and the shipped one.
pub struct ChannelAgreement {
    /// The channel (SOL, GAS, …).
    pub channel: String,
    /// Pearson's r.
    pub r: f64,
    /// R² (r squared, the paper's measure) and NRMSD (of the shipped range).
    pub agreement: Agreement,
    /// The shipped envelope's largest value over the trial (1 would be the same
    /// normalisation; the distribution normalised over more than this trial).
    pub shipped_peak: f64,
}

/// The envelopes the validation uses and how they compare with the shipped ones.
pub struct Envelopes {
    /// Peak-normalised envelopes at `at` (the kinematics' frames), dimensionless.
    pub series: TimeSeries,
    /// Per channel, in the raw file's order.
    pub agreement: Vec<ChannelAgreement>,
}

/// Envelopes of every channel of `dir/RAW`, sampled at `at`, and their agreement with
/// `dir/SHIPPED`.
pub fn from_raw(dir: &Path, at: &[f64]) -> Result<Envelopes> {
    let raw_path = dir.join(RAW);
    let raw = impulso_io::read_series(&raw_path)?;
    let envelopes = emg_envelope(&raw, &EnvelopeSettings::default())
        .with_context(|| format!("{}: envelopes", raw_path.display()))?;
    let peaks = PeakNormalization::from_trials(&[&envelopes])
        .with_context(|| format!("{}: peak normalisation", raw_path.display()))?;
    let normalised = peaks.apply(&envelopes)?.with_units(Unit::Dimensionless);
    let shipped_path = dir.join(SHIPPED);
    let shipped = impulso_io::read_series(&shipped_path)?;
    let (start, end) = normalised.span().context("no raw EMG samples")?;
    let span = shipped.span().context("no shipped envelope samples")?;
    ensure!(
        start <= span.0 + 1e-9 && end >= span.1 - 1e-9,
        "{}: {start}–{end} s does not cover {} ({}–{} s)",
        raw_path.display(),
        shipped_path.display(),
        span.0,
        span.1
    );
    let ours = normalised.resample_at(shipped.time())?;
    let agreement = normalised
        .names()
        .iter()
        .map(|channel| {
            let theirs = shipped
                .column(channel)
                .with_context(|| format!("{}: no channel '{channel}'", shipped_path.display()))?;
            let mine = ours.column(channel)?;
            Ok(ChannelAgreement {
                channel: channel.clone(),
                r: pearson(mine, theirs)?,
                agreement: Agreement::between(mine, theirs)?,
                shipped_peak: theirs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Envelopes {
        series: normalised.resample_at(at)?,
        agreement,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validate::data::root;

    /// The pipeline is the paper's, the distribution's processing its own: the two must still
    /// describe the same muscle activity (every channel correlates, r ≥ 0.8, most r ≥ 0.95),
    /// and the
    /// envelopes are normalised (peak 1 over the trial) and never negative beyond the
    /// zero-phase filter's undershoot.
    #[test]
    fn envelopes_from_the_raw_emg_follow_the_shipped_ones() {
        let dir = root().join("fixtures/rajagopal-walk");
        let at: Vec<f64> = (0..239).map(|k| k as f64 * 0.01).collect();
        let e = from_raw(&dir, &at).unwrap();
        assert_eq!(e.agreement.len(), 10);
        let mut r: Vec<f64> = e.agreement.iter().map(|c| c.r).collect();
        for c in &e.agreement {
            assert!(c.r >= 0.8, "{}: r = {}", c.channel, c.r);
            assert!(c.shipped_peak > 0.0 && c.shipped_peak.is_finite());
        }
        r.sort_by(f64::total_cmp);
        assert!(r[5] >= 0.95, "median r {}", r[5]);
        for column in e.series.columns() {
            let peak = column.iter().copied().fold(f64::MIN, f64::max);
            assert!(peak <= 1.0 + 1e-12 && peak > 0.5, "peak {peak}");
            assert!(column.iter().all(|&v| v > -0.05), "undershoot");
        }
    }
}
