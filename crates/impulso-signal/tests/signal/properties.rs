//! Invariants of the filters, for random designs and signals.

use impulso_signal::{
    Band, Butterworth, Padding, SecondOrderSections, StreamingFilter, sosfilt, sosfilt_with_state,
    sosfiltfilt, sosfiltfilt_channels,
};
use proptest::prelude::*;

use crate::relative_error;

const SQRT_HALF: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// A design: order 1–8, sample rate 50 Hz–5 kHz, cut-offs between `min_fraction` and 0.9 of
/// Nyquist; a band's upper edge `min_width`–100 % of the way from the lower edge to 0.9·Nyquist.
fn design(min_fraction: f64, min_width: f64) -> impl Strategy<Value = Butterworth> {
    (
        1usize..=8,
        50.0f64..5000.0,
        min_fraction..0.8,
        min_width..1.0,
        0u8..4,
    )
        .prop_map(|(order, fs, fraction, width, kind)| {
            let nyquist = fs / 2.0;
            let f1 = fraction * nyquist;
            let f2 = f1 + width * (0.9 * nyquist - f1);
            let band = match kind {
                0 => Band::LowPass { cutoff_hz: f1 },
                1 => Band::HighPass { cutoff_hz: f1 },
                2 => Band::BandPass {
                    low_hz: f1,
                    high_hz: f2,
                },
                _ => Band::BandStop {
                    low_hz: f1,
                    high_hz: f2,
                },
            };
            Butterworth::new(order, band, fs).expect("valid design")
        })
}

fn signal(len: std::ops::Range<usize>) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-1.0f64..1.0, len)
}

/// The largest |input|, |output| or |state| of the sections over a forward pass through `x`
/// and a backward pass through its output: the magnitude the filter's rounding scales with.
fn peak_state(sos: &SecondOrderSections, x: &[f64]) -> f64 {
    let mut peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut pass = |input: &[f64]| -> Vec<f64> {
        let mut filter = StreamingFilter::new(sos.clone());
        let mut output = Vec::with_capacity(input.len());
        for &v in input {
            let y = filter.push(v).expect("finite input");
            let states = filter.state();
            peak = states
                .iter()
                .flatten()
                .fold(peak.max(y.abs()), |m, s| m.max(s.abs()));
            output.push(y);
        }
        output
    };
    let forward = pass(x);
    let reversed: Vec<f64> = forward.into_iter().rev().collect();
    pass(&reversed);
    peak
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn gains_at_zero_and_at_the_cut_offs(filter in design(0.01, 0.1)) {
        let sos = filter.sections();
        let fs = filter.sample_rate_hz();
        let dc = sos.dc_gain();
        match filter.band() {
            Band::LowPass { cutoff_hz } => {
                prop_assert!((dc - 1.0).abs() < 1e-9, "low-pass DC gain {dc}");
                prop_assert!((sos.gain_at(cutoff_hz, fs) - SQRT_HALF).abs() < 1e-9);
            }
            Band::HighPass { cutoff_hz } => {
                prop_assert!(dc.abs() < 1e-9, "high-pass DC gain {dc}");
                prop_assert!((sos.gain_at(cutoff_hz, fs) - SQRT_HALF).abs() < 1e-9);
            }
            Band::BandPass { low_hz, high_hz } => {
                prop_assert!(dc.abs() < 1e-9, "band-pass DC gain {dc}");
                prop_assert!((sos.gain_at(low_hz, fs) - SQRT_HALF).abs() < 1e-7);
                prop_assert!((sos.gain_at(high_hz, fs) - SQRT_HALF).abs() < 1e-7);
            }
            Band::BandStop { low_hz, high_hz } => {
                prop_assert!((dc - 1.0).abs() < 1e-9, "band-stop DC gain {dc}");
                prop_assert!((sos.gain_at(low_hz, fs) - SQRT_HALF).abs() < 1e-7);
                prop_assert!((sos.gain_at(high_hz, fs) - SQRT_HALF).abs() < 1e-7);
            }
        }
        // Never more than unit gain (Butterworth is maximally flat, no ripple).
        for i in 0..=50 {
            let f = fs / 2.0 * i as f64 / 50.0;
            prop_assert!(sos.gain_at(f, fs) <= 1.0 + 1e-9);
        }
    }

    #[test]
    fn impulse_responses_decay(filter in design(0.01, 0.1)) {
        let sos = filter.sections();
        prop_assert!(sos.sections().iter().all(|s| s.is_stable()));
        let mut impulse = vec![0.0; 40_000];
        impulse[0] = 1.0;
        let h = sosfilt(sos, &impulse).unwrap();
        let peak = h.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let tail = h[h.len() - 100..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        prop_assert!(tail <= 1e-6 * peak, "tail {tail:e} vs peak {peak:e}");
    }

    #[test]
    fn zero_phase_keeps_a_symmetric_pulse_symmetric(filter in design(0.05, 0.5), width in 2.0f64..30.0) {
        let n = 4001;
        let centre = n / 2;
        let x: Vec<f64> = (0..n)
            .map(|i| (-((i as f64 - centre as f64) / width).powi(2)).exp())
            .collect();
        let y = sosfiltfilt(filter.sections(), &x).unwrap();
        // Relative to the output, with a rounding floor relative to the input (peak 1): a
        // high-pass of a wide pulse can leave almost nothing.
        let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let tolerance = 1e-9 * scale + 1e-13;
        for k in 1..1500 {
            let asymmetry = (y[centre + k] - y[centre - k]).abs();
            prop_assert!(asymmetry <= tolerance, "k {k}: {asymmetry:e} of {scale:e}");
        }
    }

    #[test]
    fn zero_phase_filtering_is_linear(
        filter in design(0.01, 0.1),
        x in signal(300..600),
        a in -3.0f64..3.0,
        b in -3.0f64..3.0,
    ) {
        let w: Vec<f64> = x.iter().enumerate().map(|(i, v)| v * (i as f64 * 0.1).cos()).collect();
        let combined: Vec<f64> = x.iter().zip(&w).map(|(x, w)| a * x + b * w).collect();
        let sos = filter.sections();
        let (fx, fw) = (sosfiltfilt(sos, &x).unwrap(), sosfiltfilt(sos, &w).unwrap());
        let expected: Vec<f64> = fx.iter().zip(&fw).map(|(x, w)| a * x + b * w).collect();
        let got = sosfiltfilt(sos, &combined).unwrap();
        // Rounding happens in the sections' states, which grow with the input, not with the
        // output, which a stop band can make arbitrarily small: the bound is relative to the
        // largest state of a forward and a backward pass. Poles within 0.05 of Nyquist of
        // z = 1 amplify it further (an order-8 band-stop from 0.01 of Nyquist reached 6e-8 in
        // 20 000 cases; 60 000 cases above 0.05 stayed under 1e-9): a wider bound there, still
        // far below what a non-linearity (an error of the signal's own size) would give.
        let lowest = match filter.band() {
            Band::LowPass { cutoff_hz } | Band::HighPass { cutoff_hz } => cutoff_hz,
            Band::BandPass { low_hz, .. } | Band::BandStop { low_hz, .. } => low_hz,
        };
        let bound = if lowest >= 0.05 * filter.sample_rate_hz() / 2.0 { 1e-9 } else { 1e-6 };
        let scale = peak_state(sos, &x).max(peak_state(sos, &w)) * (a.abs() + b.abs());
        let err = got.iter().zip(&expected).fold(0.0f64, |m, (g, e)| m.max((g - e).abs()));
        prop_assert!(err <= bound * scale.max(1e-300), "{err:e} of {scale:e}");
    }

    #[test]
    fn streaming_and_blocks_equal_batch_exactly(
        filter in design(0.01, 0.1),
        x in signal(1..500),
        split in 0usize..500,
    ) {
        let sos: &SecondOrderSections = filter.sections();
        let batch = sosfilt(sos, &x).unwrap();
        let mut stream = StreamingFilter::new(sos.clone());
        let pushed: Vec<f64> = x.iter().map(|&v| stream.push(v).unwrap()).collect();
        prop_assert_eq!(&pushed, &batch);
        let split = split.min(x.len());
        let mut state = vec![[0.0; 2]; sos.len()];
        let mut blocks = sosfilt_with_state(sos, &x[..split], &mut state).unwrap();
        blocks.extend(sosfilt_with_state(sos, &x[split..], &mut state).unwrap());
        prop_assert_eq!(&blocks, &batch);
        prop_assert_eq!(state, stream.state());
    }

    #[test]
    fn many_channels_equal_one_at_a_time(
        filter in design(0.01, 0.1),
        channels in prop::collection::vec(signal(300..301), 1..10),
    ) {
        let sos = filter.sections();
        let refs: Vec<&[f64]> = channels.iter().map(Vec::as_slice).collect();
        let together = sosfiltfilt_channels(sos, &refs, Padding::default()).unwrap();
        for (c, y) in channels.iter().zip(&together) {
            let alone = sosfiltfilt(sos, c).unwrap();
            prop_assert_eq!(&alone, y);
        }
    }
}

#[test]
fn a_step_settles_to_the_dc_gain() {
    let sos = Butterworth::low_pass(4, 6.0, 2000.0)
        .unwrap()
        .into_sections();
    let step = vec![1.0; 20_000];
    let y = sosfilt(&sos, &step).unwrap();
    assert!(relative_error(&y[19_000..], &[1.0; 1000]) < 1e-12);
}
