//! Checkpoints damaged by the mutations of `impulso_io::mutation` (bits flipped, bytes
//! overwritten, cut short, ranges deleted or spliced, hostile tokens): reading one either
//! fails, or resumes a run that answers in bounded time with a finite objective (or an
//! error). docs/reliability.md lists this guard with the others.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

use impulso_calibration::{
    Calibration, CalibrationSettings, Checkpoint, Layout, ModelTrial, RunControl, RunProgress,
    TrialScore,
};
use impulso_io::mutation::{apply, mutations, within};
use impulso_model::TendonModel;
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};

use crate::common::{
    calibration_trials, sartori2013_layout, stopped_at_first_report, subject, trial, true_subject,
};

/// A synthetic calibration stopped after its first slice: its problem and its checkpoint
/// (JSON).
fn stopped_calibration() -> (Layout, Vec<(ModelTrial, TrialScore)>, Vec<u8>) {
    let start = subject(TendonModel::Rigid);
    let recorded = trial(&true_subject(&start));
    let trials = calibration_trials(&start, &recorded, Default::default());
    let layout = sartori2013_layout(&start);
    let mut settings = CalibrationSettings::recommended();
    settings.anneal.max_evaluations = 200;
    let mut calibration = Calibration::new(layout.clone(), trials.clone(), settings).unwrap();
    let (_, saved) = stopped_at_first_report(&mut calibration);
    (layout, trials, saved.into_bytes())
}

#[test]
fn a_foreign_checkpoint_is_refused_in_plain_words() {
    let (layout, trials, saved) = stopped_calibration();
    let refusal = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut value: serde_json::Value = serde_json::from_slice(&saved).unwrap();
        edit(&mut value);
        let checkpoint: Checkpoint = serde_json::from_value(value).unwrap();
        match Calibration::resume(layout.clone(), trials.clone(), checkpoint) {
            Ok(_) => panic!("resumed"),
            Err(e) => e.to_string(),
        }
    };
    let err = refusal(&|v| v["version"] = serde_json::json!(7));
    assert_eq!(
        err,
        "checkpoint refused: it is in format version 7, this program reads version 1"
    );
    let err = refusal(&|v| {
        let chain = v["chains"][0].clone();
        v["chains"].as_array_mut().unwrap().push(chain);
    });
    assert_eq!(
        err,
        "checkpoint refused: it holds 2 chains, but the settings saved with it say 1"
    );
    let err = refusal(&|v| v["settings"]["seed"] = serde_json::json!(12345));
    assert!(err.contains("it belongs to another calibration"), "{err}");
}

#[test]
fn damaged_checkpoints_are_refused_or_resume_to_a_finite_objective() {
    let (layout, trials, saved) = stopped_calibration();
    let original = Arc::new(saved);
    let problem = Arc::new((layout, trials));
    // How many damaged checkpoints still resumed (the guard must reach the resumed run).
    let resumed_runs = Arc::new(AtomicUsize::new(0));

    // Byte mutations mostly break the JSON or the fingerprint; number replacements keep it
    // readable and reach the resumed run.
    let bytes = TestRunner::new_with_rng(config(128), rng()).run(&mutations(), |m| {
        check(apply(&original, &m), &problem, &resumed_runs)
    });
    let numbers = TestRunner::new_with_rng(config(256), rng()).run(
        &(
            any::<Index>(),
            prop::sample::select(HOSTILE_NUMBERS.to_vec()),
        ),
        |(at, number)| {
            let mut value: serde_json::Value = serde_json::from_slice(&original).unwrap();
            let k = at.index(count_numbers(&value));
            replace_number(&mut value, k, number);
            check(serde_json::to_vec(&value).unwrap(), &problem, &resumed_runs)
        },
    );
    if let Err(e) = bytes {
        panic!("{e}");
    }
    if let Err(e) = numbers {
        panic!("{e}");
    }
    let resumed = resumed_runs.load(Ordering::Relaxed);
    assert!(resumed >= 40, "only {resumed} damaged checkpoints resumed");
}

type Problem = Arc<(Layout, Vec<(ModelTrial, TrialScore)>)>;

/// Numbers put in place of one number of a checkpoint.
const HOSTILE_NUMBERS: [f64; 8] = [
    0.0,
    -1.0,
    1e308,
    -1e308,
    1e-320,
    1e20,
    18446744073709551615.0,
    0.5,
];

fn config(cases: u32) -> Config {
    Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    }
}

fn rng() -> TestRng {
    TestRng::deterministic_rng(RngAlgorithm::ChaCha)
}

fn count_numbers(v: &serde_json::Value) -> usize {
    match v {
        serde_json::Value::Number(_) => 1,
        serde_json::Value::Array(a) => a.iter().map(count_numbers).sum(),
        serde_json::Value::Object(o) => o.values().map(count_numbers).sum(),
        _ => 0,
    }
}

/// Replaces the `k`-th number (depth first) by `number`; returns how many remain to skip.
fn replace_number(v: &mut serde_json::Value, k: usize, number: f64) -> usize {
    match v {
        serde_json::Value::Number(_) => {
            if k == 0 {
                *v = serde_json::json!(number);
                usize::MAX
            } else {
                k - 1
            }
        }
        serde_json::Value::Array(a) => a.iter_mut().fold(k, |k, x| {
            if k == usize::MAX {
                k
            } else {
                replace_number(x, k, number)
            }
        }),
        serde_json::Value::Object(o) => o.values_mut().fold(k, |k, x| {
            if k == usize::MAX {
                k
            } else {
                replace_number(x, k, number)
            }
        }),
        _ => k,
    }
}

/// One damaged checkpoint: refused, or resumed to an answer in bounded time with a finite
/// objective or an error.
fn check(
    damaged: Vec<u8>,
    problem: &Problem,
    resumed_runs: &Arc<AtomicUsize>,
) -> Result<(), TestCaseError> {
    let problem = problem.clone();
    let resumed_runs = resumed_runs.clone();
    let verdict = within("checkpoint", Duration::from_secs(60), move || {
        let Ok(text) = std::str::from_utf8(&damaged) else {
            return Ok(());
        };
        let Ok(checkpoint) = serde_json::from_str::<Checkpoint>(text) else {
            return Ok(());
        };
        let (layout, trials) = &*problem;
        let Ok(mut resumed) = Calibration::resume(layout.clone(), trials.clone(), checkpoint)
        else {
            return Ok(());
        };
        resumed_runs.fetch_add(1, Ordering::Relaxed);
        // However large the saved budget, one slice of evaluations answers.
        let stop = AtomicBool::new(false);
        let mut on_progress = |_: &RunProgress| stop.store(true, Ordering::Relaxed);
        match resumed.run(
            &mut RunControl::new()
                .with_stop(&stop)
                .with_progress(&mut on_progress),
        ) {
            Ok(outcome) if !outcome.best_value.is_finite() => Err(format!(
                "a resumed run gave the objective {} without an error",
                outcome.best_value
            )),
            _ => Ok(()),
        }
    })
    .map_err(TestCaseError::fail)?;
    verdict.map_err(TestCaseError::fail)
}
