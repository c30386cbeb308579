//! Calibration (`impulso-calibration`) on CEINMS's case of `PEERS.md`: walk36 0.01–10 s
//! (1000 frames at 100 Hz), the 34 gait2392 right-leg MTUs (generic parameters, kinematics
//! fitted from the .osim), EMG-driven as CEINMS-RT maps the 9 envelopes, hip, knee and ankle
//! flexion scored with CEINMS's objective, CEINMS's 147 parameters (`C1, C2, A, l_ts` per MTU,
//! 11 strength groups).
//!
//! * `calibration/objective evaluation …`: one annealing move, evaluated. `any coordinate`
//!   cycles through all 147 coordinates (a strength move re-simulates nothing, any other move
//!   the one MTU it sets: the average an annealer sees; CEINMS: 1.19 ms stiff, 8.36 ms elastic
//!   per evaluation); `one MTU re-simulated` cycles through the per-MTU coordinates only;
//!   `no caching` re-simulates all 34 MTUs at every move (`Caching::Off`, what an annealer
//!   that knows nothing of the model costs). Thread CPU time; the move is then rejected (an
//!   accepted move adds a buffer swap).
//! * `calibration/run …`: a whole calibration with CEINMS's annealing (T0 = 20, r_T = 0.1,
//!   N_S = 10, N_T = 2) and its evaluation count (20 581; CEINMS: 24.5 s stiff, 172.1 s
//!   elastic), and a calibration as the paper's fifth test times it (21 h 24 min on eight
//!   calibration trials): eight walk36 stance windows (0.3 s lead-in each), hip, knee and
//!   ankle flexion, SPEC §9's 181 parameters, [`CalibrationSettings::recommended`] (budget
//!   60 000 evaluations), trials in parallel, elastic tendons.

use std::hint::black_box;
use std::time::Duration;

use criterion::{
    BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use impulso_anneal::{AnnealParams, Objective};
use impulso_benches::calibration::{CEINMS_DOFS, ceinms_case, ceinms_parameters, layout, stances};
use impulso_benches::cpu_time;
use impulso_benches::subjects::{gait2392, gait2392_34, walk36, with_tendon};
use impulso_calibration::{
    Caching, Calibration, CalibrationObjective, CalibrationSettings, ObjectiveKind, Parallelism,
    ParameterSet, RunControl,
};
use impulso_model::{Subject, TendonModel};

/// CEINMS's evaluation count in PEERS.md.
const CEINMS_EVALUATIONS: u64 = 20_581;

/// The gait2392 subject with each tendon model.
fn subjects() -> [(&'static str, Subject); 2] {
    let elastic = gait2392_34(&gait2392(), TendonModel::ElasticEquilibrium);
    [
        ("rigid", with_tendon(&elastic, TendonModel::Rigid)),
        ("elastic", elastic),
    ]
}

fn evaluation(c: &mut Criterion) {
    let trial = walk36();
    let dofs: Vec<String> = CEINMS_DOFS.iter().map(|d| d.to_string()).collect();
    let mut group = c.benchmark_group(
        "calibration/objective evaluation, CEINMS case (34 MTUs, 1000 frames, 3 DOFs)",
    );
    group.sampling_mode(SamplingMode::Flat);
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(4));
    for (label, subject) in subjects() {
        let case = ceinms_case(&subject, &trial);
        let layout = layout(&subject, &ceinms_parameters(), &dofs);
        let n = layout.len();
        let start = layout.start();
        let every: Vec<usize> = (0..n).collect();
        let per_mtu: Vec<usize> = (0..n)
            .filter(|&i| layout.coordinates()[i].quantity.needs_simulation())
            .collect();
        for (name, caching, moves) in [
            ("any coordinate", Caching::PerMtu, &every),
            ("one MTU re-simulated", Caching::PerMtu, &per_mtu),
            ("no caching", Caching::Off, &every),
        ] {
            let mut objective = CalibrationObjective::new(
                layout.clone(),
                vec![case.clone()],
                caching,
                Parallelism::Serial,
            )
            .expect("objective");
            let mut x = start.clone();
            objective.evaluate(&x, None);
            objective.accepted(&x, None);
            let coordinates = layout.coordinates();
            let mut k = 0;
            let mut run = || {
                k += 1;
                let i = moves[k % moves.len()];
                let c = &coordinates[i];
                let f = if k % 2 == 0 { 0.37 } else { 0.63 };
                x[i] = c.lower + f * (c.upper - c.lower);
                let value = objective.evaluate(black_box(&x), Some(i));
                x[i] = start[i];
                value
            };
            group.bench_function(BenchmarkId::new(format!("{label}, {name}, cpu"), n), |b| {
                b.iter_custom(|iters| cpu_time(iters, &mut run))
            });
        }
    }
    group.finish();
}

fn run(c: &mut Criterion) {
    let trial = walk36();
    let dofs: Vec<String> = CEINMS_DOFS.iter().map(|d| d.to_string()).collect();
    let mut group = c.benchmark_group("calibration/run, CEINMS case and annealing");
    group.sampling_mode(SamplingMode::Flat);
    group.sample_size(10);
    group.throughput(Throughput::Elements(CEINMS_EVALUATIONS));
    for (label, subject) in subjects() {
        let case = ceinms_case(&subject, &trial);
        let layout = layout(&subject, &ceinms_parameters(), &dofs);
        let mut settings = CalibrationSettings::recommended();
        settings.anneal = AnnealParams {
            initial_temperature: 20.0,
            temperature_reduction: 0.1,
            cycles_per_step_adjustment: 10,
            step_adjustments_per_temperature: 2,
            max_evaluations: CEINMS_EVALUATIONS,
            ..settings.anneal
        };
        settings.objective.kind = ObjectiveKind::Ceinms;
        group.measurement_time(Duration::from_secs(match subject.tendon {
            TendonModel::Rigid => 15,
            TendonModel::ElasticEquilibrium => 40,
        }));
        group.bench_function(
            BenchmarkId::new(format!("{label}, 20581 evaluations"), layout.len()),
            |b| {
                b.iter(|| {
                    let mut calibration =
                        Calibration::new(layout.clone(), vec![case.clone()], settings.clone())
                            .expect("calibration");
                    calibration
                        .run(&mut RunControl::new())
                        .expect("run")
                        .best_value
                })
            },
        );
    }
    group.finish();
}

fn paper_run(c: &mut Criterion) {
    let trial = walk36();
    let dofs: Vec<String> = CEINMS_DOFS.iter().map(|d| d.to_string()).collect();
    let [_, (_, subject)] = subjects();
    let windows = stances(&subject, &trial, 8, &dofs);
    let layout = layout(&subject, &ParameterSet::sartori2013(), &dofs);
    let settings = CalibrationSettings::recommended();
    let calibrate = || {
        let mut calibration = Calibration::new(layout.clone(), windows.clone(), settings.clone())
            .expect("calibration");
        calibration.run(&mut RunControl::new()).expect("run")
    };
    let outcome = calibrate();
    eprintln!(
        "8 stance windows, {} parameters: {} evaluations, objective {:.4}",
        layout.len(),
        outcome.evaluations,
        outcome.best_value
    );
    let mut group = c.benchmark_group("calibration/run, 8 stance windows, recommended settings");
    group.sampling_mode(SamplingMode::Flat);
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(60));
    group.throughput(Throughput::Elements(outcome.evaluations));
    group.bench_function(BenchmarkId::new("elastic, rayon", layout.len()), |b| {
        b.iter(|| calibrate().best_value)
    });
    group.finish();
}

criterion_group!(benches, evaluation, run, paper_run);
criterion_main!(benches);
