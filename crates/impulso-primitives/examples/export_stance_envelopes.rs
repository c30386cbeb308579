//! Writes the stance-normalised EMG envelopes of the three CEINMS-RT fixture trials as one CSV
//! (`source,stance,start_s,end_s,percent,<9 channels>`), exactly as `impulso_io::load_trial`
//! and `impulso_core::normalize` give them, for `scripts/primitives_reference.py` to factorise
//! with scikit-learn.
//!
//! `cargo run -p impulso-primitives --example export_stance_envelopes -- OUT.csv`

use std::fmt::Write as _;
use std::path::PathBuf;

use impulso_core::{StanceDetector, normalize::normalize_stances};
use impulso_io::{TrialFiles, load_trial};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .ok_or("usage: export_stance_envelopes OUT.csv")?;
    let fixtures =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/ceinmsrt-lowerlimb");
    let mut text = String::new();
    for source in ["walk36", "walk45", "run81"] {
        let trial = load_trial(
            source,
            &TrialFiles::ceinms_rt(fixtures.join(source)),
            &StanceDetector::default(),
        )?;
        let emg = trial.emg.as_ref().ok_or("the trial has no EMG")?;
        if text.is_empty() {
            writeln!(
                text,
                "source,stance,start_s,end_s,percent,{}",
                emg.names().join(",")
            )?;
        }
        let cycles = normalize_stances(emg, &trial.stances, 101)?;
        for (k, (cycle, stance)) in cycles.iter().zip(&trial.stances).enumerate() {
            for i in 0..cycle.len() {
                write!(
                    text,
                    "{source},{k},{},{},{}",
                    stance.start,
                    stance.end,
                    cycle.time()[i]
                )?;
                for column in cycle.columns() {
                    write!(text, ",{}", column[i])?;
                }
                text.push('\n');
            }
        }
        eprintln!("{source}: {} stances", trial.stances.len());
    }
    std::fs::write(out, text)?;
    Ok(())
}
