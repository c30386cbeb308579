//! The assembled model (`impulso-model`) on real data: gait2392's 34 right-leg MTUs and 6 DOFs
//! built from `fixtures/models/gait2392_thelen2003muscle.osim` (kinematics fitted from the exact
//! paths), EMG-driven by the 9 walk36 envelopes mapped as CEINMS-RT maps them (11 MTUs
//! excited, 23 passive), CEINMS default curves, damping 0.1.
//!
//! * `frame/…`: [`Model::step`] frame by frame over the first 1000 frames of walk36 — joint
//!   angles in, B-spline kinematics (34 lengths, 96 moment arms), delay, activation, Hill-type
//!   MTUs and 6 moments out. Throughput in frames, so the time per element is the time per
//!   frame (peers: the paper's 20.32 ms; CEINMS 0.9 6.1 µs stiff, 176 µs elastic, PEERS.md).
//!   `rigid, CEINMS online` and `elastic, CEINMS online` are the same with CEINMS's online
//!   15-point spline velocity (`ModelOptions::ceinms_online`: the streaming online API a
//!   controller calls sample by sample; elastic with CEINMS's Brent solve to 1e-6 m).
//! * `trial/…`: the whole 61-s walk36 trial (6097 frames): preparing it (kinematics of every
//!   frame, excitations) and [`Model::simulate`] (MTUs on the rayon pool, or on one thread).
//!   Peer: OpenSim 4.6's AnalyzeTool + MuscleAnalysis on the same trial
//!   (`scripts/model_peer_timing.py`).
//!
//! The build machine is shared: besides criterion's wall clock, the single-threaded cases are
//! also timed by the benchmark thread's own CPU time (`… cpu`, Linux
//! `/proc/thread-self/schedstat`, through `iter_custom`), which other jobs do not inflate.

use std::hint::black_box;

use criterion::{
    BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use impulso_benches::cpu_time;
use impulso_benches::subjects::{ceinms_rt_mapping as mapping, gait2392, gait2392_34, walk36};
use impulso_core::Trial;
use impulso_model::{
    EmgDrive, EmgMapping, Model, ModelOptions, PreparedTrial, Subject, TendonModel, TrialGeometry,
};

/// Frames of the per-frame benchmark.
const FRAMES: usize = 1000;

fn prepare(subject: &Subject, trial: &Trial, mapping: &EmgMapping) -> PreparedTrial {
    let geometry = TrialGeometry::from_angles(subject, &trial.angles).expect("geometry");
    let emg = trial.emg.clone().expect("walk36 has EMG");
    let mut drive = EmgDrive::new(subject, emg, mapping).expect("drive");
    PreparedTrial::new(subject, geometry, &mut drive).expect("trial")
}

fn model(c: &mut Criterion) {
    let elastic = gait2392_34(&gait2392(), TendonModel::ElasticEquilibrium);
    let mut rigid = elastic.clone();
    rigid.tendon = TendonModel::Rigid;
    let trial = walk36();
    let mapping = mapping(&elastic, trial.emg.as_ref().expect("EMG").names());
    let prepared = prepare(&elastic, &trial, &mapping);

    // Frame by frame: inputs laid out as a controller would receive them.
    let n = elastic.mtus.len();
    let angle_names: Vec<String> = Model::new(&elastic, prepared.rate(), ModelOptions::default())
        .expect("model")
        .angle_dofs()
        .to_vec();
    let angles: Vec<Vec<f64>> = (0..FRAMES)
        .map(|k| {
            angle_names
                .iter()
                .map(|d| trial.angles.column(d).expect("angle")[k])
                .collect()
        })
        .collect();
    let excitations: Vec<Vec<f64>> = (0..FRAMES)
        .map(|k| (0..n).map(|m| prepared.excitation(m)[k]).collect())
        .collect();
    let geometry: Vec<(Vec<f64>, Vec<f64>)> = (0..FRAMES)
        .map(|k| {
            let g = prepared.geometry();
            (
                (0..n).map(|m| g.mtu_length(m)[k]).collect(),
                (0..g.pairs().len()).map(|p| g.moment_arm(p)[k]).collect(),
            )
        })
        .collect();
    let (angles, excitations, geometry) = (&angles, &excitations, &geometry);
    let mut group = c.benchmark_group("frame: step, 34 MTUs x 6 DOFs, kinematics included");
    group.sampling_mode(SamplingMode::Flat);
    group.throughput(Throughput::Elements(FRAMES as u64));
    for (label, subject, options) in [
        ("elastic", &elastic, ModelOptions::default()),
        ("rigid", &rigid, ModelOptions::default()),
        (
            "rigid, CEINMS online",
            &rigid,
            ModelOptions::ceinms_online(),
        ),
        (
            "elastic, CEINMS online",
            &elastic,
            ModelOptions::ceinms_online(),
        ),
    ] {
        let mut model = Model::new(subject, prepared.rate(), options).expect("model");
        let mut run = move || {
            model.reset();
            let mut total = 0.0;
            for (q, e) in angles.iter().zip(excitations) {
                total += model
                    .step(black_box(q), black_box(e))
                    .expect("frame")
                    .moments()[4];
            }
            total
        };
        group.bench_function(BenchmarkId::new(format!("{label} wall"), FRAMES), |b| {
            b.iter(&mut run)
        });
        group.bench_function(BenchmarkId::new(format!("{label} cpu"), FRAMES), |b| {
            b.iter_custom(|iters| cpu_time(iters, &mut run))
        });
        // The same frames with the geometry given: the difference is the kinematics.
        let mut model = Model::new(subject, prepared.rate(), options).expect("model");
        let mut run = move || {
            model.reset();
            let mut total = 0.0;
            for ((l, r), e) in geometry.iter().zip(excitations) {
                total += model
                    .step_prescribed(black_box(l), black_box(r), black_box(e))
                    .expect("frame")
                    .moments()[4];
            }
            total
        };
        group.bench_function(
            BenchmarkId::new(format!("{label}, geometry given, cpu"), FRAMES),
            |b| b.iter_custom(|iters| cpu_time(iters, &mut run)),
        );
    }
    group.finish();

    // The whole trial.
    let frames = prepared.len();
    let mut group = c.benchmark_group("trial: walk36, 61 s");
    group.sampling_mode(SamplingMode::Flat);
    group.sample_size(10);
    group.throughput(Throughput::Elements(frames as u64));
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("thread pool");
    group.bench_function(
        BenchmarkId::new("prepare (kinematics + EMG), wall", frames),
        |b| b.iter(|| prepare(black_box(&elastic), &trial, &mapping).len()),
    );
    group.bench_function(
        BenchmarkId::new("prepare (kinematics + EMG), one thread, cpu", frames),
        |b| {
            b.iter_custom(|iters| {
                one.install(|| cpu_time(iters, || prepare(&elastic, &trial, &mapping).len()))
            })
        },
    );
    for (label, subject) in [("elastic", &elastic), ("rigid", &rigid)] {
        let model = Model::for_trial(subject, &prepared, ModelOptions::default()).expect("model");
        group.bench_function(
            BenchmarkId::new(format!("simulate {label}, rayon"), frames),
            |b| b.iter(|| model.simulate(black_box(&prepared)).expect("run").len()),
        );
        let run = || model.simulate(black_box(&prepared)).expect("run").len();
        group.bench_function(
            BenchmarkId::new(format!("simulate {label}, one thread, wall"), frames),
            |b| b.iter(|| one.install(run)),
        );
        // Timed on the pool's one thread, where all the work is done.
        group.bench_function(
            BenchmarkId::new(format!("simulate {label}, one thread, cpu"), frames),
            |b| b.iter_custom(|iters| one.install(|| cpu_time(iters, run))),
        );
    }
    group.finish();
}

criterion_group!(benches, model);
criterion_main!(benches);
