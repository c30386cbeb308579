//! The Rust side of the bindings' overhead measurement (`python/bench/overhead.py` runs the same
//! work through the bindings and starts this for the comparison): a whole-trial open-loop run and
//! a calibration, timed the same way.
//!
//! `cargo run -p impulso-py --example overhead -- SUBJECT.json FIXTURES_DIR EVALUATIONS REPEATS`
//! prints `run <seconds per run> <CPU seconds per run>` and
//! `calibrate <seconds> <best value> <CPU seconds>`. CPU time is the sum over the process's
//! threads of `/proc/self/task/*/schedstat`'s time on a CPU (NaN where there is none), read the
//! same way by the Python side: on a loaded machine it is what each side used, waits excluded.

use std::path::PathBuf;
use std::time::Instant;

use impulso_calibration::{
    CalibrationProblem, CalibrationSettings, ParameterSet, RunControl, Window,
};
use impulso_core::StanceDetector;
use impulso_io::TrialFiles;
use impulso_model::{
    EmgDrive, EmgMapping, Model, ModelOptions, PreparedTrial, Subject, TrialGeometry,
};

type Failure = Box<dyn std::error::Error>;

fn main() -> Result<(), Failure> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [subject, fixtures, evaluations, repeats] = args.as_slice() else {
        return Err("usage: overhead SUBJECT.json FIXTURES_DIR EVALUATIONS REPEATS".into());
    };
    let subject = Subject::from_json(&impulso_io::read_text(std::path::Path::new(subject))?)?;
    let rt = PathBuf::from(fixtures).join("ceinmsrt-lowerlimb");
    let mapping_text = impulso_io::read_text(&rt.join("emg_mapping.json"))?;
    let detector = StanceDetector::default();
    let load =
        |name: &str| impulso_io::load_trial(name, &TrialFiles::ceinms_rt(rt.join(name)), &detector);
    let (walk45, walk36, run81) = (load("walk45")?, load("walk36")?, load("run81")?);

    // A whole-trial run, as Model.run does it from a subject, a trial and the mapping's text.
    let repeats: usize = repeats.parse()?;
    // The best of `repeats`, as the Python side takes (not the mean, which a shared machine's
    // slow runs inflate).
    let (mut best, mut best_cpu) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..repeats {
        let (start, cpu) = (Instant::now(), cpu_seconds());
        let mapping = EmgMapping::from_json(&mapping_text)?;
        let emg = walk45.emg.clone().ok_or("walk45 has no EMG")?;
        let mut drive = EmgDrive::new(&subject, emg, &mapping)?;
        let geometry = TrialGeometry::from_angles(&subject, &walk45.angles)?;
        let prepared = PreparedTrial::new(&subject, geometry, &mut drive)?;
        let model = Model::for_trial(&subject, &prepared, ModelOptions::default())?;
        std::hint::black_box(model.simulate(&prepared)?);
        best = best.min(start.elapsed().as_secs_f64());
        best_cpu = best_cpu.min(cpu_seconds() - cpu);
    }
    println!("run {best} {best_cpu}");

    // A calibration, as calibrate() does it: stances 10 and 30 of walk36 and run81, 0.3 s lead-in.
    let (start, cpu) = (Instant::now(), cpu_seconds());
    let mapping = EmgMapping::from_json(&mapping_text)?;
    let dofs = subject.dofs.clone();
    let mut problem = CalibrationProblem::new(&subject, &dofs);
    let layout = problem.layout(&ParameterSet::sartori2013())?;
    for trial in [&walk36, &run81] {
        for i in [10, 30] {
            let s = trial.stances[i];
            let emg = trial.emg.clone().ok_or("no EMG")?;
            let mut drive = EmgDrive::new(&subject, emg, &mapping)?;
            let window = Window {
                start: s.start,
                end: s.end,
                lead_in: 0.3,
            };
            problem.add_window(format!("{}#{i}", trial.name), trial, window, &mut drive)?;
        }
    }
    let mut settings = CalibrationSettings::recommended();
    settings.anneal.max_evaluations = evaluations.parse()?;
    let mut calibration = problem.calibration(layout.clone(), settings)?;
    std::hint::black_box(calibration.evaluate(&layout.start())?);
    let outcome = calibration.run(&mut RunControl::new())?;
    std::hint::black_box(layout.calibrated_subject(&outcome.best, &subject)?);
    println!(
        "calibrate {} {} {}",
        start.elapsed().as_secs_f64(),
        outcome.best_value,
        cpu_seconds() - cpu
    );
    Ok(())
}

/// CPU time used so far by all the process's threads, s: the first field (ns) of each
/// `/proc/self/task/<tid>/schedstat`; NaN without them (not Linux).
fn cpu_seconds() -> f64 {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else {
        return f64::NAN;
    };
    let mut ns = 0.0;
    for task in tasks.flatten() {
        let Ok(text) = std::fs::read_to_string(task.path().join("schedstat")) else {
            return f64::NAN;
        };
        match text.split_whitespace().next().map(str::parse::<f64>) {
            Some(Ok(v)) => ns += v,
            _ => return f64::NAN,
        }
    }
    ns * 1e-9
}
