//! Agreement with scipy 1.17 (`fixtures/signal/`, see `scripts/signal_reference.py`).

use impulso_core::TimeSeries;
use impulso_signal::{
    Band, Butterworth, EnvelopeSettings, PeakNormalization, SecondOrderSections, emg_envelope,
    sosfilt_with_state, sosfiltfilt,
};
use serde_json::Value;

use crate::{fixture, relative_error};

struct Design {
    order: usize,
    band: Band,
    fs: f64,
    sos: Vec<[f64; 6]>,
    zi: Vec<[f64; 2]>,
    padlen: usize,
}

fn designs() -> Vec<Design> {
    let text = std::fs::read_to_string(fixture("designs.json")).expect("designs.json");
    let json: Value = serde_json::from_str(&text).expect("json");
    let number = |v: &Value| v.as_f64().expect("number");
    json.as_array()
        .expect("array")
        .iter()
        .map(|d| {
            let wn = &d["wn"];
            let edges = || (number(&wn[0]), number(&wn[1]));
            let band = match d["btype"].as_str().expect("btype") {
                "lowpass" => Band::LowPass {
                    cutoff_hz: number(wn),
                },
                "highpass" => Band::HighPass {
                    cutoff_hz: number(wn),
                },
                "bandpass" => {
                    let (low_hz, high_hz) = edges();
                    Band::BandPass { low_hz, high_hz }
                }
                "bandstop" => {
                    let (low_hz, high_hz) = edges();
                    Band::BandStop { low_hz, high_hz }
                }
                other => panic!("unknown btype {other}"),
            };
            let rows = |key: &str, width: usize| -> Vec<Vec<f64>> {
                d[key]
                    .as_array()
                    .expect("rows")
                    .iter()
                    .map(|r| {
                        let r: Vec<f64> = r.as_array().expect("row").iter().map(number).collect();
                        assert_eq!(r.len(), width);
                        r
                    })
                    .collect()
            };
            Design {
                order: d["order"].as_u64().expect("order") as usize,
                band,
                fs: number(&d["fs"]),
                sos: rows("sos", 6)
                    .into_iter()
                    .map(|r| r.try_into().expect("6"))
                    .collect(),
                zi: rows("zi", 2)
                    .into_iter()
                    .map(|r| r.try_into().expect("2"))
                    .collect(),
                padlen: d["padlen"].as_u64().expect("padlen") as usize,
            }
        })
        .collect()
}

fn read_f64(name: &str) -> Vec<f64> {
    let bytes = std::fs::read(fixture(name)).expect("fixture");
    bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect()
}

/// The raw EMG in volts, channel by channel.
fn raw_emg() -> Vec<Vec<f64>> {
    let bytes = std::fs::read(fixture("raw_emg.i16")).expect("raw_emg.i16");
    let counts: Vec<f64> = bytes
        .chunks_exact(2)
        .map(|c| i16::from_le_bytes([c[0], c[1]]) as f64 * 1e-6)
        .collect();
    counts.chunks(16000).map(<[f64]>::to_vec).collect()
}

fn emg_series() -> TimeSeries {
    let names = ["soleus_r", "med_gas_r", "tib_ant_r", "vas_lat_r"];
    TimeSeries::uniform(
        0.0,
        2000.0,
        names.iter().map(|n| n.to_string()).collect(),
        raw_emg(),
    )
    .expect("series")
}

#[test]
fn butterworth_sections_equal_scipy_to_1e_12() {
    let designs = designs();
    assert_eq!(designs.len(), 96);
    let mut worst = 0.0f64;
    for d in &designs {
        let ours = Butterworth::new(d.order, d.band, d.fs).expect("valid design");
        let rows = ours.sections().rows();
        assert_eq!(rows.len(), d.sos.len(), "{:?} order {}", d.band, d.order);
        for (s, (a, b)) in rows.iter().zip(&d.sos).enumerate() {
            // Relative to the largest coefficient of the numerator (gain may be ~1e-17) and of
            // the denominator separately.
            for range in [0..3, 3..6] {
                let scale = b[range.clone()].iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for i in range {
                    let err = (a[i] - b[i]).abs() / scale;
                    worst = worst.max(err);
                    assert!(
                        err <= 1e-12,
                        "{:?} order {} fs {} section {s} coefficient {i}: {} vs scipy {} ({err:e})",
                        d.band,
                        d.order,
                        d.fs,
                        a[i],
                        b[i]
                    );
                }
            }
        }
        assert_eq!(ours.sections().default_padding(), d.padlen);
        let zi = ours.sections().steady_state();
        let flat = |v: &[[f64; 2]]| v.iter().flatten().copied().collect::<Vec<f64>>();
        let err = relative_error(&flat(&zi), &flat(&d.zi));
        assert!(
            err < 1e-9,
            "sosfilt_zi {:?} order {}: {err:e}",
            d.band,
            d.order
        );
    }
    eprintln!("largest relative coefficient difference from scipy: {worst:e}");
}

#[test]
fn sosfilt_and_sosfiltfilt_equal_scipy_on_a_short_signal() {
    let x = read_f64("short_signal.f64");
    let outputs = read_f64("short_outputs.f64");
    let designs: Vec<Design> = designs().into_iter().filter(|d| d.fs == 2000.0).collect();
    assert_eq!(outputs.len(), designs.len() * 2 * x.len());
    let mut refs = outputs.chunks(x.len());
    let (mut worst_zero_phase, mut worst_causal) = (0.0f64, 0.0f64);
    for d in &designs {
        let sos = SecondOrderSections::from_rows(&d.sos).expect("scipy sos");
        let (zero_phase, causal) = (refs.next().expect("ref"), refs.next().expect("ref"));
        let y = sosfiltfilt(&sos, &x).expect("sosfiltfilt");
        let err = relative_error(&y, zero_phase);
        assert!(
            err < 1e-9,
            "sosfiltfilt {:?} order {}: {err:e}",
            d.band,
            d.order
        );
        worst_zero_phase = worst_zero_phase.max(err);
        let mut zi: Vec<[f64; 2]> = sos
            .steady_state()
            .iter()
            .map(|z| [z[0] * x[0], z[1] * x[0]])
            .collect();
        let y = sosfilt_with_state(&sos, &x, &mut zi).expect("sosfilt");
        let err = relative_error(&y, causal);
        assert!(
            err < 1e-9,
            "sosfilt {:?} order {}: {err:e}",
            d.band,
            d.order
        );
        worst_causal = worst_causal.max(err);
    }
    eprintln!(
        "short signal, 32 designs: sosfiltfilt {worst_zero_phase:e}, sosfilt {worst_causal:e}"
    );
}

#[test]
fn raw_emg_filters_and_envelopes_equal_scipy() {
    let raw = raw_emg();
    let outputs = read_f64("raw_emg_outputs.f64");
    let refs: Vec<&[f64]> = outputs.chunks(16000).collect();
    let bp = Butterworth::band_pass(4, 30.0, 450.0, 2000.0)
        .expect("design")
        .into_sections();

    let mut zi: Vec<[f64; 2]> = bp
        .steady_state()
        .iter()
        .map(|z| [z[0] * raw[0][0], z[1] * raw[0][0]])
        .collect();
    let causal = sosfilt_with_state(&bp, &raw[0], &mut zi).expect("sosfilt");
    let err = relative_error(&causal, refs[0]);
    eprintln!("causal band-pass vs scipy: {err:e}");
    assert!(err < 1e-9);

    let zero_phase = sosfiltfilt(&bp, &raw[1]).expect("sosfiltfilt");
    let err = relative_error(&zero_phase, refs[1]);
    eprintln!("zero-phase band-pass vs scipy: {err:e}");
    assert!(err < 1e-9);

    let envelopes = emg_envelope(&emg_series(), &EnvelopeSettings::default()).expect("envelope");
    for (channel, reference) in [(0, refs[2]), (2, refs[3])] {
        let err = relative_error(envelopes.column_at(channel), reference);
        eprintln!("envelope of channel {channel} vs scipy: {err:e}");
        assert!(err < 1e-9);
    }
}

#[test]
fn normalised_resampled_envelopes_equal_scipy() {
    let table = std::fs::read_to_string(fixture("envelope_100hz.csv")).expect("csv");
    let mut lines = table.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().expect("number")).collect())
        .collect();
    let time: Vec<f64> = rows.iter().map(|r| r[0]).collect();

    let envelopes = emg_envelope(&emg_series(), &EnvelopeSettings::default()).expect("envelope");
    let peaks = PeakNormalization::from_trials(&[&envelopes]).expect("peaks");
    let aligned = peaks
        .apply(&envelopes)
        .expect("normalise")
        .resample_at(&time)
        .expect("resample");
    for (c, name) in header.iter().enumerate().skip(1) {
        let reference: Vec<f64> = rows.iter().map(|r| r[c]).collect();
        let err = relative_error(aligned.column(name).expect("channel"), &reference);
        eprintln!("normalised 100-Hz envelope {name} vs scipy: {err:e}");
        assert!(err < 1e-9, "{name}: {err:e}");
    }
}
