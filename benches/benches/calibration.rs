//! One evaluation of the calibration objective on the full problem of `impulso calibrate`'s
//! figure: the 34-MTU, 6-DOF gait2392 subject (elastic or rigid tendons), EMG-driven, on the six
//! calibration stances of the fixture (stances 10 and 30 of walk36, walk45 and run81, each with
//! 0.3 s of lead-in: 523 simulated frames, 343 scored), SPEC §9's 181 coordinates.
//!
//! Three kinds of evaluation, as the annealer makes them:
//! * `c1 move`: one MTU's filter coefficient changes — that MTU is re-simulated on the six
//!   stances, the two DOFs it spans are summed again;
//! * `strength move`: a strength group changes — nothing is re-simulated;
//! * `full`: every coordinate changes (the first evaluation, a restart, or every evaluation of
//!   an annealer without the cache) — all 34 MTUs are re-simulated.
//!
//! Each with the trials evaluated one after the other (`serial`) or in parallel (`trials`).
//! Wall clock: on a machine shared with other jobs, read the serial figures.

use std::hint::black_box;
use std::sync::Arc;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use impulso_anneal::Objective;
use impulso_benches::fixtures;
use impulso_calibration::{
    Caching, CalibrationObjective, Layout, ModelTrial, ObjectiveSettings, Parallelism,
    ParameterSet, SubjectTable, TrialScore, Window, window_trial,
};
use impulso_core::StanceDetector;
use impulso_io::{TrialFiles, load_trial};
use impulso_model::{
    EmgDrive, EmgMapping, Model, ModelOptions, OsimSubjectOptions, Subject, Tendon,
    subject_from_osim,
};

fn subject() -> Subject {
    let osim =
        impulso_osim::Model::from_file(fixtures().join("models/gait2392_thelen2003muscle.osim"))
            .expect("fixture");
    subject_from_osim(&osim, &OsimSubjectOptions::default(), &|_, _| {})
        .expect("gait2392 subject")
        .0
}

fn trials(subject: &Subject) -> Vec<(ModelTrial, TrialScore)> {
    let model = Arc::new(Model::new(subject, 100.0, ModelOptions::default()).expect("model"));
    let mut out = Vec::new();
    for task in ["walk36", "walk45", "run81"] {
        let files = TrialFiles::ceinms_rt(fixtures().join("ceinmsrt-lowerlimb").join(task));
        let trial = load_trial(task, &files, &StanceDetector::default()).expect("fixture");
        let emg = trial.emg.clone().expect("EMG");
        let mapping = EmgMapping::by_name(subject, emg.names()).expect("mapping");
        for i in [10, 30] {
            let s = trial.stances[i];
            let mut drive = EmgDrive::new(subject, emg.clone(), &mapping).expect("drive");
            out.push(
                window_trial(
                    format!("{task}#{i}"),
                    subject,
                    model.clone(),
                    &trial,
                    Window {
                        start: s.start,
                        end: s.end,
                        lead_in: 0.3,
                    },
                    &mut drive,
                    &subject.dofs,
                    ObjectiveSettings::default(),
                )
                .expect("calibration trial"),
            );
        }
    }
    out
}

fn evaluation(c: &mut Criterion) {
    let elastic = subject();
    let mut rigid = elastic.clone();
    rigid.tendon = Tendon::Rigid;
    let mut group = c.benchmark_group("calibration objective (34 MTUs, 6 DOFs, 6 stances)");
    for (tendon, subject) in [("elastic", &elastic), ("rigid", &rigid)] {
        let trials = trials(subject);
        let layout = Layout::resolve(
            &ParameterSet::sartori2013(),
            &SubjectTable::from_subject(subject).expect("table"),
            &subject.dofs,
        )
        .expect("layout");
        let start = layout.start();
        let find = |label: &str| {
            layout
                .coordinates()
                .iter()
                .position(|c| c.label == label)
                .expect("coordinate")
        };
        let c1 = find("c1[soleus_r]");
        let strength = find("strength[uniarticular plantar flexors]");
        for (parallel, parallelism) in [
            ("serial", Parallelism::Serial),
            ("trials", Parallelism::Trials),
        ] {
            let mut objective = CalibrationObjective::new(
                layout.clone(),
                trials.clone(),
                Caching::PerMtu,
                parallelism,
            )
            .expect("objective");
            objective.evaluate(&start, None);
            objective.accepted(&start, None);
            for (kind, coordinate, value) in [
                ("c1 move", Some(c1), -0.3),
                ("strength move", Some(strength), 1.3),
            ] {
                let mut x = start.clone();
                x[coordinate.expect("a move")] = value;
                group.bench_function(
                    BenchmarkId::new(format!("{tendon}/{kind}"), parallel),
                    |b| b.iter(|| objective.evaluate(black_box(&x), coordinate)),
                );
            }
            let x: Vec<f64> = layout
                .coordinates()
                .iter()
                .map(|c| c.lower + 0.4 * (c.upper - c.lower))
                .collect();
            group.bench_function(BenchmarkId::new(format!("{tendon}/full"), parallel), |b| {
                b.iter(|| objective.evaluate(black_box(&x), None))
            });
        }
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = evaluation
}
criterion_main!(benches);
