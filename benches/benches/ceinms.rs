//! CEINMS 0.9's open-loop offline run of walk36 (`fixtures/ceinms-reference`): 34 gait2392
//! right-leg MTUs, 1000 frames at 100 Hz, 3 DOFs (59 MTU–DOF pairs) or 6 DOFs (96), stiff or
//! equilibrium-elastic tendon. Times are per frame (`Throughput::Elements(frames)`), the unit
//! of CEINMS's "model work only" figures in `PEERS.md` (6.1 µs stiff, 176 µs elastic).
//!
//! `model work` is `CeinmsModel::run` on a prepared trial (activations, fibre lengths,
//! velocities, forces and torques of every MTU and DOF at every frame), as CEINMS's figure
//! excludes file I/O; `prepare` lays the trial out on CEINMS's frames (done once per trial).
//!
//! `calibration objective` is one annealing move of `impulso ceinms calibrate` on
//! `fixtures/ceinms/ceinmsCalibrationSetup_{stiff,eq}.xml` (147 parameters), evaluated: the
//! per-MTU coordinates in turn, so that each move re-simulates the one MTU it sets, the way
//! `impulso-calibration`'s `calibration/objective evaluation` benchmark measures its own case;
//! the elastic case with CEINMS's Brent solver (the default) and with Newton's
//! (`--equilibrium newton`). Thread CPU time.
//!
//! `calibration run` is the whole of `impulso ceinms calibrate --setup
//! fixtures/ceinms/ceinmsCalibrationSetup_{stiff,eq}.xml` but reading the XML files and
//! writing the subject: the step prepared (`prepare_calibration`: its trial read and laid out),
//! the annealing built with CEINMS's settings and seed 1, the start evaluated and the run to
//! CEINMS's budget (20 581 evaluations) — the library's time for the CLI's problem, to compare
//! with the CLI's whole-process time (issue 19). The process's CPU time (every thread's, as
//! `/usr/bin/time` counts the CLI's user + system time); one sample is one whole run.
//! Measured 2026-12-22 (AMD EPYC, 2 vCPUs shared, load 5–10): stiff 1.89 s, elastic (Brent)
//! 20.0 s; `impulso ceinms calibrate` on the same setups 1.93 s and 19.5 s user + system —
//! the CLI is the library plus file I/O. (The 5.5 s "benchmark" once quoted against it was
//! `calibration/run, CEINMS case and annealing`: gait2392's subject with Newton's equilibrium,
//! another problem; the CLI with `--equilibrium newton` takes 7.9 s.)

use std::hint::black_box;
use std::time::Duration;

use criterion::{
    BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use impulso_anneal::Objective;
use impulso_benches::{cpu_time, fixtures, process_cpu_time};
use impulso_calibration::{Caching, CalibrationObjective, Parallelism, RunControl};
use impulso_ceinms::{
    CalibrationSolver, CeinmsModel, CeinmsTrial, ScheduledTrial, prepare_calibration,
    read_calibration, read_calibration_setup, read_excitation_generator, read_execution,
    read_subject,
};

fn case(dofs: usize, execution: &str) -> (CeinmsModel, CeinmsTrial, ScheduledTrial) {
    let dir = fixtures().join("ceinms-reference/inputs");
    let subject = read_subject(dir.join(format!("subject_{dofs}dof.xml"))).expect("fixture");
    let generator =
        read_excitation_generator(dir.join("excitationGenerator.xml")).expect("fixture");
    let execution = read_execution(dir.join(execution)).expect("fixture");
    let trial = CeinmsTrial::load_file(
        dir.join(format!("trial_{dofs}dof.xml")),
        &subject,
        &generator,
    )
    .expect("fixture");
    let model = CeinmsModel::new(&subject, &execution).expect("valid subject");
    let prepared = model.prepare(&trial).expect("valid trial");
    (model, trial, prepared)
}

/// Benchmarks `work` twice: `wall` (criterion's clock) and `cpu` (the thread's CPU time).
fn both<I>(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    parameter: &str,
    input: &I,
    work: impl Fn(&I),
) {
    group.bench_with_input(
        BenchmarkId::new(format!("wall/{name}"), parameter),
        input,
        |b, i| b.iter(|| work(black_box(i))),
    );
    group.bench_with_input(
        BenchmarkId::new(format!("cpu/{name}"), parameter),
        input,
        |b, i| b.iter_custom(|iters| cpu_time(iters, || work(black_box(i)))),
    );
}

fn open_loop(c: &mut Criterion) {
    let mut group = c.benchmark_group("ceinms/open loop, model work (34 MTUs, 1000 frames)");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(4));
    for (label, execution) in [("stiff", "exec_stiff.xml"), ("elastic", "exec_eq.xml")] {
        for dofs in [3, 6] {
            let (model, _, prepared) = case(dofs, execution);
            group.throughput(Throughput::Elements(prepared.frames() as u64));
            both(&mut group, label, &format!("{dofs} DOF"), &prepared, |p| {
                black_box(model.run(p).expect("run"));
            });
        }
    }
    group.finish();
}

/// The hybrid runs of `fixtures/ceinms-reference` (the calibrated subject, online):
/// `exec_hyb_stiff_on.xml` (11 MTUs adjusted), `exec_hyb_synth_stiff_on.xml` (the 23 without
/// EMG synthesised too) and `exec_hyb_eq_on.xml` (11 adjusted, equilibrium-elastic tendon);
/// every frame's objective minimised. Per frame, to compare with CEINMS's simulated annealing
/// on the same files: ≈ 21–23 ms, ≈ 80 ms and ≈ 66 ms per frame (CPU time,
/// `fixtures/ceinms-reference/README.md`, `docs/ceinms.md`).
fn hybrid(c: &mut Criterion) {
    let mut group = c.benchmark_group("ceinms/hybrid run (34 MTUs, 1000 frames)");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(3));
    let dir = fixtures().join("ceinms-reference/inputs");
    let subject = read_subject(dir.join("subject_3dof_calibrated_stiff.xml")).expect("fixture");
    let generator =
        read_excitation_generator(dir.join("excitationGenerator.xml")).expect("fixture");
    let trial =
        CeinmsTrial::load_file(dir.join("trial_3dof.xml"), &subject, &generator).expect("fixture");
    for (label, file) in [
        ("stiff, 11 adjusted", "exec_hyb_stiff_on.xml"),
        (
            "stiff, 11 adjusted + 23 synthesised",
            "exec_hyb_synth_stiff_on.xml",
        ),
        ("equilibrium-elastic, 11 adjusted", "exec_hyb_eq_on.xml"),
    ] {
        let execution = read_execution(dir.join(file)).expect("fixture");
        let model = CeinmsModel::new(&subject, &execution).expect("valid subject");
        let prepared = model.prepare(&trial).expect("valid trial");
        group.throughput(Throughput::Elements(prepared.frames() as u64));
        both(&mut group, label, "3 DOF", &prepared, |p| {
            black_box(model.run(p).expect("run"));
        });
    }
    group.finish();
}

/// Laying a trial out on CEINMS's frames, and one MTU re-simulated over the trial (the unit of
/// work of a calibration move).
fn parts(c: &mut Criterion) {
    let mut group = c.benchmark_group("ceinms/parts (1000 frames)");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(3));
    for (label, execution) in [("stiff", "exec_stiff.xml"), ("elastic", "exec_eq.xml")] {
        let (model, trial, prepared) = case(3, execution);
        group.throughput(Throughput::Elements(prepared.frames() as u64));
        if label == "stiff" {
            both(&mut group, "prepare", "3 DOF", &trial, |t| {
                black_box(model.prepare(t).expect("prepare"));
            });
        }
        let soleus = model
            .mtu_names()
            .iter()
            .position(|&m| m == "soleus_r")
            .expect("soleus_r");
        both(
            &mut group,
            &format!("one MTU/{label}"),
            "soleus_r",
            &prepared,
            |p| {
                black_box(model.simulate_mtu(soleus, p).expect("simulate"));
            },
        );
    }
    group.finish();
}

/// One move of `impulso ceinms calibrate`'s annealer, evaluated (see the module documentation).
fn calibration(c: &mut Criterion) {
    let mut group = c.benchmark_group(
        "ceinms/calibration objective, one MTU re-simulated (147 parameters, 1000 frames)",
    );
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(3));
    let dir = fixtures().join("ceinms");
    for (label, setup, solver) in [
        (
            "stiff",
            "ceinmsCalibrationSetup_stiff.xml",
            CalibrationSolver::Ceinms,
        ),
        (
            "elastic, Brent",
            "ceinmsCalibrationSetup_eq.xml",
            CalibrationSolver::Ceinms,
        ),
        (
            "elastic, Newton",
            "ceinmsCalibrationSetup_eq.xml",
            CalibrationSolver::Newton,
        ),
    ] {
        let setup = read_calibration_setup(dir.join(setup)).expect("fixture");
        let subject = read_subject(&setup.subject).expect("fixture");
        let generator = read_excitation_generator(&setup.excitation_generator).expect("fixture");
        let calibration = read_calibration(&setup.calibration).expect("fixture");
        let prepared =
            prepare_calibration(&subject, &generator, &calibration, 0, solver).expect("fixture");
        let layout = prepared.layout.clone();
        let start = layout.start();
        let per_mtu: Vec<usize> = (0..layout.len())
            .filter(|&i| layout.coordinates()[i].quantity.needs_simulation())
            .collect();
        let mut objective = CalibrationObjective::new(
            layout.clone(),
            prepared.trials,
            Caching::PerMtu,
            Parallelism::Serial,
        )
        .expect("objective");
        let mut x = start.clone();
        objective.evaluate(&x, None);
        objective.accepted(&x, None);
        let mut k = 0;
        let mut run = || {
            k += 1;
            let i = per_mtu[k % per_mtu.len()];
            let c = &layout.coordinates()[i];
            let f = if k % 2 == 0 { 0.37 } else { 0.63 };
            x[i] = c.lower + f * (c.upper - c.lower);
            let value = objective.evaluate(black_box(&x), Some(i));
            x[i] = start[i];
            value
        };
        group.bench_function(BenchmarkId::new(label, layout.len()), |b| {
            b.iter_custom(|iters| cpu_time(iters, &mut run))
        });
    }
    group.finish();
}

/// `impulso ceinms calibrate`'s whole run on the fixtures, file I/O aside (see the module
/// documentation).
fn calibration_run(c: &mut Criterion) {
    let mut group = c.benchmark_group(
        "ceinms/calibration run, impulso ceinms calibrate's problem (147 parameters, 1000 frames)",
    );
    group
        .sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .measurement_time(Duration::from_secs(60));
    let dir = fixtures().join("ceinms");
    for (label, setup) in [
        ("stiff", "ceinmsCalibrationSetup_stiff.xml"),
        ("elastic, Brent", "ceinmsCalibrationSetup_eq.xml"),
    ] {
        let setup = read_calibration_setup(dir.join(setup)).expect("fixture");
        let subject = read_subject(&setup.subject).expect("fixture");
        let generator = read_excitation_generator(&setup.excitation_generator).expect("fixture");
        let calibration = read_calibration(&setup.calibration).expect("fixture");
        let run = || {
            let prepared = prepare_calibration(
                &subject,
                &generator,
                &calibration,
                0,
                CalibrationSolver::Ceinms,
            )
            .expect("fixture");
            let start = prepared.layout.start();
            let mut annealing = prepared
                .annealing(&calibration.annealing, 1)
                .expect("annealing");
            annealing.evaluate(&start).expect("start");
            let outcome = annealing.run(&mut RunControl::new()).expect("run");
            black_box(outcome.best_value)
        };
        group.bench_function(
            BenchmarkId::new(format!("cpu/{label}"), "20581 evaluations"),
            |b| b.iter_custom(|iters| process_cpu_time(iters, &run)),
        );
    }
    group.finish();
}

criterion_group!(
    benches,
    open_loop,
    hybrid,
    parts,
    calibration,
    calibration_run
);
criterion_main!(benches);
