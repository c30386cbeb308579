//! How costs grow (docs/performance.md, "Scaling"; `cargo xtask bench --scaling` runs this
//! file and plots it into docs/figures/):
//!
//! * `scaling/model frame`: one [`Model::step`] (B-spline kinematics, delay, activation,
//!   Hill-type MTUs, moments) against the number of MTUs: gait2392's 34 right-leg MTUs
//!   replicated to 68, 136 and 300 (`… replicated`: the same work per MTU, only the count
//!   grows), and all 92 gait2392 muscles about their 17 DOFs (`… gait2392 92`: both legs and
//!   the trunk, the real full-body set). Joint angles of walk36 (the left leg half a stride
//!   later), smooth synthetic excitations; 200 frames per sample, time per frame
//!   (`Throughput::Elements`), timed by the thread's CPU time (the step runs on one thread).
//! * `scaling/nmf`: NMF of a planted 16 × n matrix (k = 5), a fixed 50 HALS iterations
//!   (scikit-learn's update, `tol = 0`) so that only n changes, on one thread and on the
//!   rayon pool; `scripts/peers/nmf_sklearn.py --scaling` times scikit-learn on the same
//!   matrices and iterations.
//! * `scaling/calibration evaluation, trials`: one annealing move of CEINMS's 147 parameters
//!   (cycling through all coordinates), evaluated over 1, 2, 4 and 8 walk36 stance windows
//!   (0.3 s lead-in each; hip, knee and ankle flexion scored), on one thread.
//! * `scaling/calibration evaluation, parameters` and `scaling/calibration run, parameters`:
//!   the same on 4 stance windows against the number of calibrated parameters (SPEC §9's set
//!   grown entry by entry: strength groups only, then `C1`, `C2`, `A`, `l_ts`, `l_opt` per
//!   MTU: 11 to 181 coordinates); the run is one temperature of Corana's annealing
//!   (`N_S N_T n` = 20 n evaluations), the unit a calibration repeats until it converges.

use std::hint::black_box;
use std::time::Duration;

use criterion::{
    BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use impulso_anneal::{AnnealParams, Objective};
use impulso_benches::calibration::{CEINMS_DOFS, layout, stances};
use impulso_benches::cpu_time;
use impulso_benches::subjects::{
    excitations, gait2392, gait2392_34, gait2392_92, poses, replicated, walk36, with_tendon,
};
use impulso_calibration::{
    Caching, Calibration, CalibrationObjective, CalibrationSettings, Layout, ModelTrial,
    Parallelism, ParameterSet, RunControl, TrialScore,
};
use impulso_model::{Model, ModelOptions, Subject, TendonModel};
use impulso_nmf::{NmfSettings, synthetic::planted};

/// Frames per sample of the model-frame benchmarks.
const FRAMES: usize = 200;

/// MTU counts of the replicated subjects.
const REPLICATED: [usize; 4] = [34, 68, 136, 300];

/// Sample counts of the NMF benchmarks.
const NMF_SAMPLES: [usize; 6] = [1_000, 4_000, 16_000, 64_000, 256_000, 1_000_000];

fn model_frame(c: &mut Criterion) {
    let osim = gait2392();
    let trial = walk36();
    let mut group = c.benchmark_group("scaling/model frame");
    group.sampling_mode(SamplingMode::Flat);
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(4));
    group.throughput(Throughput::Elements(FRAMES as u64));
    let elastic_34 = gait2392_34(&osim, TendonModel::ElasticEquilibrium);
    let elastic_92 = gait2392_92(&osim, TendonModel::ElasticEquilibrium);
    for (label, tendon) in [
        ("elastic", TendonModel::ElasticEquilibrium),
        ("rigid", TendonModel::Rigid),
    ] {
        let base = with_tendon(&elastic_34, tendon);
        let mut cases: Vec<(String, Subject)> = REPLICATED
            .iter()
            .map(|&n| (format!("{label}, replicated, cpu"), replicated(&base, n)))
            .collect();
        cases.push((
            format!("{label}, gait2392 92, cpu"),
            with_tendon(&elastic_92, tendon),
        ));
        for (name, subject) in cases {
            let n = subject.mtus.len();
            let mut model =
                Model::new(&subject, 100.0, ModelOptions::default()).expect("valid subject");
            let angles = poses(&trial, model.angle_dofs(), FRAMES);
            let excitations = excitations(n, FRAMES);
            let mut run = || {
                model.reset();
                let mut total = 0.0;
                for (q, e) in angles.iter().zip(&excitations) {
                    let frame = model.step(black_box(q), black_box(e)).expect("frame");
                    total += frame.moments()[0];
                }
                total
            };
            group.bench_function(BenchmarkId::new(name, n), |b| {
                b.iter_custom(|iters| cpu_time(iters, &mut run))
            });
        }
    }
    group.finish();
}

fn nmf(c: &mut Criterion) {
    let mut group = c.benchmark_group("scaling/nmf 16 x n, k 5, 50 iterations");
    group.sampling_mode(SamplingMode::Flat);
    group.sample_size(10);
    let nmf = NmfSettings::like_scikit_learn(5, 0.0, 50)
        .check()
        .expect("settings");
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("thread pool");
    for n in NMF_SAMPLES {
        let p = planted(16, n, 5, 101, 0.02, 1).expect("planted");
        group.throughput(Throughput::Elements(n as u64));
        group.measurement_time(Duration::from_secs(if n > 100_000 { 20 } else { 4 }));
        group.bench_with_input(BenchmarkId::new("1 thread", n), &p.matrix, |b, v| {
            b.iter(|| one.install(|| nmf.factorise(black_box(v)).expect("factorise")))
        });
        group.bench_with_input(BenchmarkId::new("rayon", n), &p.matrix, |b, v| {
            b.iter(|| nmf.factorise(black_box(v)).expect("factorise"))
        });
    }
    group.finish();
}

/// Stance windows of the calibration scaling.
const TRIALS: [usize; 4] = [1, 2, 4, 8];

/// A rejected annealing move per call, cycling through every coordinate of `layout`.
fn moves(layout: &Layout, trials: Vec<(ModelTrial, TrialScore)>) -> impl FnMut() -> f64 {
    let mut objective =
        CalibrationObjective::new(layout.clone(), trials, Caching::PerMtu, Parallelism::Serial)
            .expect("objective");
    let start = layout.start();
    let mut x = start.clone();
    objective.evaluate(&x, None);
    objective.accepted(&x, None);
    let coordinates = layout.coordinates().to_vec();
    let mut k = 0;
    move || {
        k += 1;
        let i = k % coordinates.len();
        let c = &coordinates[i];
        x[i] = c.lower + if k % 2 == 0 { 0.37 } else { 0.63 } * (c.upper - c.lower);
        let value = objective.evaluate(black_box(&x), Some(i));
        x[i] = start[i];
        value
    }
}

/// SPEC §9's set grown entry by entry, strength groups first.
fn growing_sets() -> Vec<ParameterSet> {
    let full = ParameterSet::sartori2013().parameters;
    let (strength, per_mtu) = full.split_last().expect("six entries");
    (0..=per_mtu.len())
        .map(|k| ParameterSet {
            parameters: per_mtu[..k]
                .iter()
                .chain(std::iter::once(strength))
                .cloned()
                .collect(),
        })
        .collect()
}

fn calibration(c: &mut Criterion) {
    let osim = gait2392();
    let trial = walk36();
    let dofs: Vec<String> = CEINMS_DOFS.iter().map(|d| d.to_string()).collect();
    let set = impulso_benches::calibration::ceinms_parameters();
    let elastic = gait2392_34(&osim, TendonModel::ElasticEquilibrium);
    let subjects = [
        ("rigid", with_tendon(&elastic, TendonModel::Rigid)),
        ("elastic", elastic),
    ];

    let mut group = c.benchmark_group("scaling/calibration evaluation, trials");
    group.sampling_mode(SamplingMode::Flat);
    group.sample_size(10);
    for (label, subject) in &subjects {
        let layout = layout(subject, &set, &dofs);
        let windows = stances(subject, &trial, 8, &dofs);
        for n in TRIALS {
            let mut run = moves(&layout, windows[..n].to_vec());
            group.bench_function(BenchmarkId::new(format!("{label}, cpu"), n), |b| {
                b.iter_custom(|iters| cpu_time(iters, &mut run))
            });
        }
    }
    group.finish();

    let mut group = c.benchmark_group("scaling/calibration evaluation, parameters");
    group.sampling_mode(SamplingMode::Flat);
    group.sample_size(10);
    let sets = growing_sets();
    for (label, subject) in &subjects {
        let windows = stances(subject, &trial, 4, &dofs);
        for set in &sets {
            let layout = layout(subject, set, &dofs);
            let mut run = moves(&layout, windows.clone());
            group.bench_function(
                BenchmarkId::new(format!("{label}, cpu"), layout.len()),
                |b| b.iter_custom(|iters| cpu_time(iters, &mut run)),
            );
        }
    }
    group.finish();

    let mut group = c.benchmark_group("scaling/calibration run, parameters");
    group.sampling_mode(SamplingMode::Flat);
    group.sample_size(10);
    for (label, subject) in &subjects {
        let windows = stances(subject, &trial, 4, &dofs);
        for set in &sets {
            let layout = layout(subject, set, &dofs);
            let mut settings = CalibrationSettings::recommended();
            settings.parallelism = Parallelism::Serial;
            let per_temperature = (settings.anneal.cycles_per_step_adjustment
                * settings.anneal.step_adjustments_per_temperature
                * layout.len()) as u64;
            settings.anneal = AnnealParams {
                max_evaluations: per_temperature,
                ..settings.anneal
            };
            group.throughput(Throughput::Elements(per_temperature));
            group.bench_function(
                BenchmarkId::new(format!("{label}, one temperature"), layout.len()),
                |b| {
                    b.iter(|| {
                        let mut calibration =
                            Calibration::new(layout.clone(), windows.clone(), settings.clone())
                                .expect("calibration");
                        calibration
                            .run(&mut RunControl::new())
                            .expect("run")
                            .best_value
                    })
                },
            );
        }
    }
    group.finish();
}

criterion_group!(benches, model_frame, nmf, calibration);
criterion_main!(benches);
