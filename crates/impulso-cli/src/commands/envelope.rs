//! `impulso envelope`: EMG linear envelopes from raw EMG (SPEC §3).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use impulso_core::TimeSeries;
use impulso_io::output::OutputFormat;
use impulso_io::storage::{Storage, WriteOptions};
use impulso_signal::{Envelope, EnvelopeSettings, PeakNormalization};

/// Turn raw EMG into linear envelopes (band-pass, rectify, low-pass, peak-normalise; zero lag)
///
/// Remove each channel's offset (mean), band-pass (default 30–450 Hz), full-wave rectify,
/// low-pass (default 6 Hz), all Butterworth filters of order 4 applied forward and backward
/// (zero lag, exactly scipy.signal.sosfiltfilt of butter(..., output='sos')), then divide each
/// channel by its peak.
///
/// INPUT is raw EMG: an OpenSim storage (.sto, .mot) or a CSV file with time (s) in the first
/// column and one column per channel, or the analog channels of a C3D file. The samples must be
/// equally spaced in time. The output keeps the channel names; it is an OpenSim storage
/// (.sto/.mot) or CSV (.csv) by its extension, and is written whole or not at all.
///
/// The order N is scipy's: a band-pass of order 4 has 8 poles. Forward-backward filtering
/// doubles the roll-off and puts the cut-off at -6 dB.
///
/// To normalise several trials of a subject to the same peaks, run the trial with the highest
/// activity (or a maximum voluntary contraction) with --save-peaks, then the others with
/// --peaks.
///
/// Example: impulso envelope walk01.c3d -o emg_envelopes.sto --channels soleus,tib_ant
/// --resample 100
#[derive(Debug, clap::Args)]
#[command(verbatim_doc_comment)]
pub struct Args {
    /// Raw EMG (.sto, .mot, .csv with time first, or .c3d analog channels).
    input: PathBuf,
    /// Output file (.sto, .mot or .csv).
    #[arg(short, long, value_name = "OUTPUT")]
    output: PathBuf,
    /// Channels to process, comma separated (C3D analog labels or column names); default all.
    #[arg(long, value_delimiter = ',', value_name = "A,B,...")]
    channels: Vec<String>,
    /// Band-pass edges in Hz (both below half the sample rate).
    #[arg(long, num_args = 2, value_names = ["LOW", "HIGH"], default_values_t = [30.0, 450.0])]
    bandpass: Vec<f64>,
    /// Skip the band-pass (for EMG already band-passed by the amplifier).
    #[arg(long, conflicts_with = "bandpass")]
    no_bandpass: bool,
    /// Low-pass cut-off of the rectified EMG, Hz.
    #[arg(long, value_name = "HZ", default_value_t = 6.0)]
    lowpass: f64,
    /// Order N of both Butterworth filters (1-24).
    #[arg(long, value_name = "N", default_value_t = 4)]
    order: usize,
    /// Normalise each channel to its peak over this trial (peak), to the peaks in a file given
    /// with --peaks, or not at all (none).
    #[arg(long, value_enum, default_value_t = Normalize::Peak)]
    normalize: Normalize,
    /// Divide by the peaks in this CSV (columns channel,peak, as --save-peaks writes it)
    /// instead of this trial's own peaks.
    #[arg(long, value_name = "PEAKS.csv")]
    peaks: Option<PathBuf>,
    /// Write the peaks used (or this trial's peaks with --normalize none) to this CSV.
    #[arg(long, value_name = "PEAKS.csv")]
    save_peaks: Option<PathBuf>,
    /// Resample the envelopes to this rate (Hz) with a not-a-knot cubic spline, e.g. the
    /// kinematics' 100 Hz.
    #[arg(long, value_name = "HZ")]
    resample: Option<f64>,
    /// Filter causally (forward only, as a real-time system must) instead of zero lag.
    #[arg(long)]
    causal: bool,
    /// Keep each channel's offset (do not subtract the mean first).
    #[arg(long)]
    keep_offset: bool,
}

/// How the envelopes are normalised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Normalize {
    /// Divide by each channel's peak.
    Peak,
    /// Leave the envelopes in the input's units.
    None,
}

fn has_extension(path: &Path, ext: &str) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

/// Reads the raw EMG (all channels or those asked for).
fn read_raw(path: &Path, channels: &[String]) -> Result<TimeSeries> {
    let series = if has_extension(path, "c3d") {
        impulso_io::c3d::read_c3d_analog(path)?.series
    } else {
        impulso_io::read_series(path)?
    };
    if channels.is_empty() {
        return Ok(series);
    }
    series
        .select(channels)
        .with_context(|| format!("{}: choosing --channels", path.display()))
}

fn read_peaks(path: &Path) -> Result<PeakNormalization> {
    let table = impulso_io::csv::read_table(path)?;
    let channels = table
        .text_column("channel")?
        .into_iter()
        .map(str::to_string)
        .collect();
    let peaks = table.column("peak")?;
    PeakNormalization::new(channels, peaks).with_context(|| format!("{}", path.display()))
}

fn write_peaks(path: &Path, peaks: &PeakNormalization) -> Result<()> {
    let mut text = String::from("channel,peak\n");
    for (c, p) in peaks.channels().iter().zip(peaks.peaks()) {
        text.push_str(&format!("{c},{}\n", impulso_io::format_number(*p)));
    }
    impulso_io::atomic_write(path, text.as_bytes())?;
    Ok(())
}

/// Runs the pipeline and writes the envelopes.
pub fn run(args: Args) -> Result<()> {
    let mut inputs = vec![args.input.as_path()];
    inputs.extend(args.peaks.as_deref());
    crate::files::output_file(&args.output, OutputFormat::Series, &inputs)?;
    if let Some(path) = &args.save_peaks {
        crate::files::output_file(path, OutputFormat::Csv, &inputs)?;
    }
    let raw = read_raw(&args.input, &args.channels)?;
    let rate =
        impulso_signal::sample_rate(&raw).with_context(|| format!("{}", args.input.display()))?;
    let settings = EnvelopeSettings {
        remove_offset: !args.keep_offset,
        band_pass_hz: (!args.no_bandpass).then(|| (args.bandpass[0], args.bandpass[1])),
        band_pass_order: args.order,
        low_pass_hz: Some(args.lowpass),
        low_pass_order: args.order,
        zero_lag: !args.causal,
    };
    let envelope = Envelope::new(&settings, rate)
        .with_context(|| format!("{} (sampled at {rate:.6} Hz)", args.input.display()))?;
    let mut series = envelope
        .apply(&raw)
        .with_context(|| format!("{}", args.input.display()))?;

    let own_peaks = || PeakNormalization::from_trials(&[&series]);
    let peaks = match (&args.peaks, args.normalize) {
        (Some(path), Normalize::Peak) => Some(read_peaks(path)?),
        (Some(_), Normalize::None) => bail!("--peaks needs --normalize peak"),
        (None, Normalize::Peak) => Some(own_peaks()?),
        (None, Normalize::None) => None,
    };
    if let Some(path) = &args.save_peaks {
        let saved = match &peaks {
            Some(p) => p.clone(),
            None => own_peaks()?,
        };
        write_peaks(path, &saved)?;
    }
    if let Some(peaks) = &peaks {
        series = peaks
            .apply(&series)
            .with_context(|| "normalising to the peaks")?;
    }
    if let Some(hz) = args.resample {
        series = series
            .resample_uniform(hz)
            .with_context(|| format!("resampling to {hz} Hz"))?;
    }

    let filters = match settings.band_pass_hz {
        Some((low, high)) => format!("band-pass {low}-{high} Hz, "),
        None => String::new(),
    };
    let description = format!(
        "impulso envelope of {}: {}{}rectified, low-pass {} Hz, order {}, {}{}{}",
        args.input.display(),
        if settings.remove_offset {
            "offset removed, "
        } else {
            ""
        },
        filters,
        args.lowpass,
        args.order,
        if settings.zero_lag {
            "zero lag"
        } else {
            "causal"
        },
        if peaks.is_some() {
            ", normalised to peak"
        } else {
            ""
        },
        args.resample
            .map(|hz| format!(", resampled to {hz} Hz"))
            .unwrap_or_default(),
    );
    if has_extension(&args.output, "csv") {
        impulso_io::csv::write_csv_series(&args.output, &series)?;
    } else {
        let mut storage = Storage::new("EMG envelopes", series);
        storage.header.extra.push(description.clone());
        impulso_io::write_storage(&args.output, &storage, &WriteOptions::default())?;
    }
    eprintln!(
        "{}: {} channels at {rate} Hz -> {} ({description})",
        args.input.display(),
        raw.n_columns(),
        args.output.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Debug, Parser)]
    struct Cli {
        #[command(flatten)]
        args: Args,
    }

    fn fixture(name: &str) -> String {
        format!(
            "{}/../../fixtures/signal/{name}",
            env!("CARGO_MANIFEST_DIR")
        )
    }

    fn run_with(args: &[&str]) -> Result<()> {
        let mut all = vec!["envelope"];
        all.extend_from_slice(args);
        run(Cli::try_parse_from(all)?.args)
    }

    #[test]
    fn c3d_to_normalised_storage_at_100_hz() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("env.sto");
        let peaks = dir.path().join("peaks.csv");
        run_with(&[
            &fixture("raw_emg.c3d"),
            "-o",
            out.to_str().unwrap(),
            "--channels",
            "tib_ant_r,soleus_r",
            "--resample",
            "100",
            "--save-peaks",
            peaks.to_str().unwrap(),
        ])
        .unwrap();
        let written = impulso_io::read_storage(&out).unwrap();
        assert_eq!(written.series.names(), &["tib_ant_r", "soleus_r"]);
        assert_eq!(written.series.len(), 200);
        let max = written
            .series
            .column("soleus_r")
            .unwrap()
            .iter()
            .cloned()
            .fold(f64::MIN, f64::max);
        assert!((max - 1.0).abs() < 0.01, "{max}");
        assert!(written.header.extra[0].contains("band-pass 30-450 Hz"));
        let saved = read_peaks(&peaks).unwrap();
        assert_eq!(saved.channels(), &["tib_ant_r", "soleus_r"]);

        // The same peaks applied again give the same file.
        let again = dir.path().join("again.csv");
        run_with(&[
            &fixture("raw_emg.c3d"),
            "-o",
            again.to_str().unwrap(),
            "--channels",
            "tib_ant_r,soleus_r",
            "--resample",
            "100",
            "--peaks",
            peaks.to_str().unwrap(),
        ])
        .unwrap();
        let csv = impulso_io::read_series(&again).unwrap();
        assert_eq!(csv.columns(), written.series.columns());
    }

    #[test]
    fn clear_errors() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("env.sto");
        let out = out.to_str().unwrap();
        let err = run_with(&[&fixture("raw_emg.c3d"), "-o", out, "--lowpass", "1500"]).unwrap_err();
        assert!(format!("{err:#}").contains("Nyquist"), "{err:#}");
        let err = run_with(&[&fixture("raw_emg.c3d"), "-o", out, "--channels", "x"]).unwrap_err();
        assert!(
            format!("{err:#}").contains("no column named 'x'"),
            "{err:#}"
        );
        let err = run_with(&[&fixture("raw_emg.c3d"), "-o", out, "--order", "0"]).unwrap_err();
        assert!(format!("{err:#}").contains("between 1 and 24"), "{err:#}");
        let bumpy = dir.path().join("bumpy.csv");
        std::fs::write(&bumpy, "time,a\n0,1\n0.001,2\n0.0025,3\n0.003,4\n").unwrap();
        let err = run_with(&[bumpy.to_str().unwrap(), "-o", out]).unwrap_err();
        assert!(format!("{err:#}").contains("not equally spaced"), "{err:#}");
    }
}
