//! Activation and Hill-type MTUs on CEINMS's walk36 inputs: the 34 gait2392 right-leg MTUs
//! (generic parameters, CEINMS default curves, damping 0.1), 1000 frames at 100 Hz. Times are
//! per MTU-frame (`Throughput::Elements`), the unit CEINMS's and OpenSim's figures in
//! `PEERS.md` are converted to.
//!
//! Every benchmark runs twice: `wall/…` with criterion's wall clock, and `cpu/…` with the
//! benchmark thread's own CPU time (Linux `/proc/thread-self/schedstat`), which a machine
//! shared with other jobs does not inflate. On an idle machine the two agree.

use std::hint::black_box;
use std::sync::Arc;

use criterion::measurement::{Measurement, WallTime};
use criterion::{
    BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use impulso_activation::{ActivationParameters, ActivationSet, Startup};
use impulso_benches::{ThreadCpu, fixtures};
use impulso_hill::{
    CurveSet, Mtu, MtuOptions, MtuParameters, SplineCurves, TendonModel, Thelen2003Parameters,
};
use impulso_osim::motion::Motion;

/// Walk36 poses of the 92-muscle static equilibrium.
const POSES: usize = 200;

struct Inputs {
    names: Vec<String>,
    params: Vec<MtuParameters>,
    lmt: Vec<Vec<f64>>,
    activation: Vec<Vec<f64>>,
    frames: usize,
}

fn inputs() -> Inputs {
    let table = impulso_io::csv::read_table(
        fixtures().join("opensim-reference/muscle_params_gait2392.csv"),
    )
    .expect("fixture");
    let names: Vec<String> = table
        .text_column("osim_name")
        .expect("column")
        .into_iter()
        .map(String::from)
        .collect();
    let col = |c: &str| table.column(c).expect("column");
    let (f0, lopt, lts, phi) = (
        col("max_isometric_force_N"),
        col("optimal_fiber_length_m"),
        col("tendon_slack_length_m"),
        col("pennation_angle_at_optimal_rad"),
    );
    let params = (0..names.len())
        .map(|i| {
            MtuParameters::new(names[i].clone(), f0[i], lopt[i], lts[i], phi[i]).with_damping(0.1)
        })
        .collect();
    let dir = fixtures().join("ceinms-reference");
    let lmt_series = impulso_io::read_series(dir.join("inputs/lmt.sto")).expect("fixture");
    let act_series =
        impulso_io::read_series(dir.join("outputs-stiff/Activations.sto")).expect("fixture");
    let lmt = names
        .iter()
        .map(|n| lmt_series.column(n).expect("column").to_vec())
        .collect();
    let activation = names
        .iter()
        .map(|n| {
            act_series
                .column(n)
                .expect("column")
                .iter()
                .map(|a| a.abs())
                .collect()
        })
        .collect();
    Inputs {
        frames: lmt_series.len(),
        names,
        params,
        lmt,
        activation,
    }
}

fn model(inputs: &Inputs, curves: &CurveSet, options: MtuOptions) -> Vec<Mtu> {
    inputs
        .params
        .iter()
        .map(|p| Mtu::new(p.clone(), curves.clone(), options).expect("valid MTU"))
        .collect()
}

/// Every muscle of the gait2392 model with OpenSim's Thelen2003 curves, and its MTU lengths
/// at the first [`POSES`] right-leg poses of walk36 (other coordinates at their defaults;
/// exact paths, `impulso-osim`), pose after pose.
fn all_muscles(curves: &CurveSet) -> (Vec<Mtu>, Vec<Vec<f64>>) {
    let model = impulso_benches::subjects::gait2392();
    let storage = impulso_io::read_storage(fixtures().join("ceinmsrt-lowerlimb/walk36/ik.sto"))
        .expect("fixture");
    let motion =
        Motion::from_series(&model, &storage.series, storage.in_degrees()).expect("motion");
    let names: Vec<&str> = model.muscles().iter().map(|m| m.name.as_str()).collect();
    let none: [&str; 0] = [];
    let mut evaluator = model.evaluator(&names, &none).expect("evaluator");
    let lengths = (0..POSES)
        .map(|i| {
            evaluator
                .evaluate(motion.pose(i))
                .expect("walk36 pose")
                .lengths()
                .to_vec()
        })
        .collect();
    let mtus = model
        .muscles()
        .iter()
        .map(|m| {
            let p = &m.parameters;
            let p = MtuParameters::new(
                m.name.clone(),
                p.max_isometric_force(),
                p.optimal_fiber_length(),
                p.tendon_slack_length(),
                p.pennation_angle_at_optimal(),
            )
            .with_damping(0.0)
            .with_optimal_length_change(0.0);
            Mtu::new(p, curves.clone(), MtuOptions::opensim_thelen2003()).expect("valid MTU")
        })
        .collect();
    (mtus, lengths)
}

/// Every MTU, every frame, from fresh states: what one open-loop trial costs.
fn run(mtus: &[Mtu], inputs: &Inputs) -> f64 {
    let mut states: Vec<_> = mtus.iter().map(Mtu::new_state).collect();
    let mut total = 0.0;
    for f in 0..inputs.frames {
        for (m, (mtu, state)) in mtus.iter().zip(states.iter_mut()).enumerate() {
            let out = mtu
                .step(state, inputs.lmt[m][f], inputs.activation[m][f], 0.01)
                .expect("valid frame");
            total += out.force;
        }
    }
    total
}

fn hill_wall(c: &mut Criterion<WallTime>) {
    hill(c, "wall");
}

fn hill_cpu(c: &mut Criterion<ThreadCpu>) {
    hill(c, "cpu");
}

fn hill<M: Measurement>(c: &mut Criterion<M>, clock: &str) {
    let inputs = inputs();
    let n = inputs.names.len();
    let curves = CurveSet::Spline(Arc::new(SplineCurves::ceinms_default()));
    let mut group = c.benchmark_group(format!("{clock}/hill step (34 MTUs x 1000 frames)"));
    // Equal, long samples: the CPU clock ticks at scheduler resolution.
    group.sampling_mode(SamplingMode::Flat);
    group.throughput(Throughput::Elements((n * inputs.frames) as u64));
    for (label, tendon) in [
        ("rigid", TendonModel::Rigid),
        ("elastic", TendonModel::ElasticEquilibrium),
    ] {
        let mtus = model(&inputs, &curves, MtuOptions::ceinms(tendon));
        group.bench_with_input(BenchmarkId::new(label, n), &mtus, |b, mtus| {
            b.iter(|| run(black_box(mtus), &inputs))
        });
    }
    group.finish();

    // Static equilibrium with OpenSim's Thelen2003 curves (OpenSim's equilibrateMuscles).
    let thelen = CurveSet::thelen2003(Thelen2003Parameters::GAIT2392).expect("valid curves");
    let mtus: Vec<Mtu> = inputs
        .params
        .iter()
        .map(|p| {
            let p = p.clone().with_damping(0.0).with_optimal_length_change(0.0);
            Mtu::new(p, thelen.clone(), MtuOptions::opensim_thelen2003()).expect("valid MTU")
        })
        .collect();
    let mut group = c.benchmark_group(format!("{clock}/Thelen2003 static equilibrium"));
    // Equal, long samples: the CPU clock ticks at scheduler resolution.
    group.sampling_mode(SamplingMode::Flat);
    group.throughput(Throughput::Elements(n as u64));
    group.bench_with_input(BenchmarkId::new("one pose", n), &mtus, |b, mtus| {
        b.iter(|| {
            mtus.iter()
                .enumerate()
                .map(|(m, mtu)| {
                    mtu.static_equilibrium(inputs.lmt[m][0], 0.5)
                        .expect("valid frame")
                        .force
                })
                .sum::<f64>()
        })
    });
    // All 92 gait2392 muscles at walk36 poses, one pose per iteration, as
    // scripts/peers/opensim_equilibrium.py times OpenSim's equilibrateMuscles (activation 0.5).
    let (all, lengths) = all_muscles(&thelen);
    group.throughput(Throughput::Elements(all.len() as u64));
    let mut pose = 0;
    group.bench_with_input(
        BenchmarkId::new("walk36 poses, all muscles", all.len()),
        &all,
        |b, mtus| {
            b.iter(|| {
                pose = (pose + 1) % POSES;
                mtus.iter()
                    .zip(&lengths[pose])
                    .map(|(mtu, &l)| {
                        mtu.static_equilibrium(black_box(l), 0.5)
                            .expect("valid frame")
                            .force
                    })
                    .sum::<f64>()
            })
        },
    );
    group.finish();

    // Activation: the 34 filters, one frame at a time over the trial.
    let mut set = ActivationSet::new(
        inputs
            .names
            .iter()
            .map(|name| (name.clone(), ActivationParameters::CEINMS_DEFAULT)),
        Startup::Ceinms,
    )
    .expect("valid parameters");
    let frames: Vec<Vec<f64>> = (0..inputs.frames)
        .map(|f| (0..n).map(|m| inputs.activation[m][f]).collect())
        .collect();
    let mut group = c.benchmark_group(format!("{clock}/activation step (34 MTUs x 1000 frames)"));
    // Equal, long samples: the CPU clock ticks at scheduler resolution.
    group.sampling_mode(SamplingMode::Flat);
    group.throughput(Throughput::Elements((n * inputs.frames) as u64));
    group.bench_function(BenchmarkId::new("streaming", n), |b| {
        let mut out = vec![0.0; n];
        b.iter(|| {
            set.reset();
            for e in &frames {
                set.step(black_box(e), &mut out).expect("valid excitation");
            }
            out[0]
        })
    });
    group.finish();
}

criterion_group!(wall, hill_wall);
criterion_group! {
    name = cpu;
    config = Criterion::default().with_measurement(ThreadCpu);
    targets = hill_cpu
}
criterion_main!(wall, cpu);
