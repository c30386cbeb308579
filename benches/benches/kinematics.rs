//! Musculotendon kinematics by B-splines: one frame of the 34 gait2392 MTU lengths and their 96
//! spanned moment arms, and the whole 61-s walk36 trial, against the exact path computation of
//! `impulso-osim` on the same poses (and, in docs/kinematics.md, OpenSim 4.6's 0.9 ms per frame
//! by central differences and 6.0 ms with `computeMomentArm`, PEERS.md). Also the fit itself.
//!
//! The splines are fitted from the model outside the timed closures, as
//! `impulso kinematics fit` does (box and intervals of docs/kinematics.md; splines split at the
//! conditional path points; the kink scan is left out here, it adds a few breaks only).
//!
//! `…, SIMD lanes, 1000 poses, cpu` and `…, scalar kernel, 1000 poses, cpu`: the same 1000 poses
//! through `MtuKinematics::evaluate` (the tensor products on SIMD lanes) and through
//! `evaluate_scalar` (the scalar reference kernel), by the thread's CPU time: the kernel's
//! speed-up measured in one run, for the whole set and for the MTUs of each dimension.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use impulso_benches::{cpu_time, fixtures};
use impulso_core::ids::gait2392;
use impulso_kinematics::{Axis, FrameBuffer, GridOptions, GridSpec, MtuKinematics, fit_grid};
use impulso_model::OsimLengthSampler;
use impulso_osim::{Model, PathPointKind, motion::Motion};

/// Box (degrees) and intervals per DOF of the recommended gait2392 fit.
const BOX: [(f64, f64, usize); 6] = [
    (-40.0, 130.0, 12),
    (-50.0, 40.0, 12),
    (-50.0, 50.0, 12),
    (-120.0, 10.0, 18),
    (-60.0, 50.0, 12),
    (-35.0, 35.0, 12),
];

/// The first 1000 walk36 poses through `set`, by the SIMD kernel or the scalar reference.
fn thousand_poses(
    set: &MtuKinematics,
    poses: &[f64],
    frame: &mut FrameBuffer,
    scalar: bool,
) -> f64 {
    let mut total = 0.0;
    for pose in poses.chunks_exact(6).take(1000) {
        let pose = black_box(pose);
        if scalar {
            set.evaluate_scalar(pose, frame).expect("finite pose");
        } else {
            set.evaluate(pose, frame).expect("finite pose");
        }
        total += frame.lengths()[0];
    }
    total
}

fn fit(model: &Model) -> MtuKinematics {
    fit_with(model, 1, &GridOptions::default())
}

/// The fit with every DOF's intervals divided by `coarsen` (to show what memory costs).
fn fit_with(model: &Model, coarsen: usize, options: &GridOptions) -> MtuKinematics {
    let (dofs, mtus) = (gait2392::dofs(), gait2392::mtus());
    let column = |name: &str| model.coordinate_index(name).expect("gait2392 coordinate");
    let columns: Vec<usize> = dofs.iter().map(|d| column(&d.name)).collect();
    let ours = |c: usize| columns.iter().position(|&x| x == c);
    let spans: Vec<Vec<usize>> = mtus
        .iter()
        .map(|m| {
            model
                .spanned_coordinates(&m.name)
                .expect("muscle")
                .into_iter()
                .filter_map(ours)
                .collect()
        })
        .collect();
    let breaks: Vec<Vec<(usize, f64)>> = mtus
        .iter()
        .map(|m| {
            let points = &model.muscle(&m.name).expect("muscle").path_points;
            points
                .iter()
                .filter_map(|p| match &p.kind {
                    PathPointKind::Conditional { coordinate, range } => {
                        ours(column(coordinate)).map(|d| (d, *range))
                    }
                    _ => None,
                })
                .flat_map(|(d, [lo, hi])| [(d, lo - 1e-5), (d, hi + 1e-5)])
                .collect()
        })
        .collect();
    let axes = BOX
        .iter()
        .map(|&(lo, hi, n)| {
            Axis::new(lo.to_radians(), hi.to_radians(), (n / coarsen).max(3)).expect("axis")
        })
        .collect();
    let spec = GridSpec::new(dofs, axes, vec![0.0; 6]).expect("grid");
    let none: [&str; 0] = [];
    let evaluator = model.evaluator(&mtus.names(), &none).expect("evaluator");
    let sampler = OsimLengthSampler::new(&evaluator, model.default_coordinates(), columns);
    fit_grid(&spec, mtus, &spans, &breaks, &sampler, options, &|_, _| {}).expect("fit")
}

fn kinematics(c: &mut Criterion) {
    let model =
        Model::from_file(fixtures().join("models/gait2392_thelen2003muscle.osim")).expect("model");
    let storage = impulso_io::read_storage(fixtures().join("ceinmsrt-lowerlimb/walk36/ik.sto"))
        .expect("fixture");
    let motion =
        Motion::from_series(&model, &storage.series, storage.in_degrees()).expect("motion");
    let kin = fit(&model);
    let columns: Vec<usize> = gait2392::DOFS
        .iter()
        .map(|d| model.coordinate_index(d.0).expect("coordinate"))
        .collect();
    // Every frame of walk36 (61 s at 100 Hz) as a 6-DOF pose; the single-frame benchmarks
    // cycle through the first 1000 so that no branch predictor learns one pose.
    let motion_ref = &motion;
    let poses: Vec<f64> = (0..motion.len())
        .flat_map(|f| columns.iter().map(move |&c| motion_ref.pose(f)[c]))
        .collect();
    let n_frames = motion.len();

    let mut group = c.benchmark_group("gait2392 34 MTUs + 96 moment arms, one frame");
    // The same splines on coarser grids: the work per frame is the same, the memory is not.
    let coarse = fit_with(
        &model,
        2,
        &GridOptions {
            refine: [2, 1, 1, 1],
            ..GridOptions::default()
        },
    );
    for set in [&kin, &coarse] {
        let mut frame = set.buffer();
        let mut i = 0;
        let id = BenchmarkId::new("B-splines (coefficients)", set.n_coefficients());
        group.bench_function(id, |b| {
            b.iter(|| {
                i = (i + 1) % 1000;
                set.evaluate(black_box(&poses[i * 6..i * 6 + 6]), &mut frame)
                    .expect("finite pose");
                black_box(frame.lengths()[0] + frame.moment_arms()[95])
            })
        });
        // The SIMD kernel against the scalar reference, 1000 poses per sample, by the thread's
        // CPU time (the machine is shared).
        for (kernel, scalar) in [("SIMD lanes", false), ("scalar kernel", true)] {
            let id = BenchmarkId::new(
                format!("B-splines (coefficients), {kernel}, 1000 poses, cpu"),
                set.n_coefficients(),
            );
            let mut run = || thousand_poses(set, &poses, &mut frame, scalar);
            group.bench_function(id, |b| b.iter_custom(|iters| cpu_time(iters, &mut run)));
        }
    }
    // The share of each spline dimension.
    for dims in 1..=4 {
        let keep: Vec<usize> = (0..34)
            .filter(|&m| kin.spline(m).dofs.len() == dims)
            .collect();
        let sub = MtuKinematics::new(
            kin.dofs().clone(),
            kin.mtus()
                .subset(
                    &keep
                        .iter()
                        .map(|&m| kin.mtus()[m].name.clone())
                        .collect::<Vec<_>>(),
                )
                .expect("names of the set"),
            keep.iter().map(|&m| kin.spline(m).clone()).collect(),
            "subset",
        )
        .expect("subset");
        let mut frame = sub.buffer();
        let mut i = 0;
        group.bench_function(
            BenchmarkId::new(
                format!("only {dims}-D ({} MTUs)", keep.len()),
                sub.n_coefficients(),
            ),
            |b| {
                b.iter(|| {
                    i = (i + 1) % 1000;
                    sub.evaluate(black_box(&poses[i * 6..i * 6 + 6]), &mut frame)
                        .expect("finite pose");
                    black_box(frame.lengths()[0])
                })
            },
        );
        for (kernel, scalar) in [("SIMD lanes", false), ("scalar kernel", true)] {
            let id = BenchmarkId::new(
                format!(
                    "only {dims}-D ({} MTUs), {kernel}, 1000 poses, cpu",
                    keep.len()
                ),
                sub.n_coefficients(),
            );
            let mut run = || thousand_poses(&sub, &poses, &mut frame, scalar);
            group.bench_function(id, |b| b.iter_custom(|iters| cpu_time(iters, &mut run)));
        }
    }
    let muscles: Vec<&str> = gait2392::MTUS.iter().map(|m| m.0).collect();
    let dofs: Vec<&str> = gait2392::DOFS.iter().map(|d| d.0).collect();
    let mut exact = model.evaluator(&muscles, &dofs).expect("evaluator");
    let mut j = 0;
    group.bench_function(BenchmarkId::new("exact paths (impulso-osim)", 34), |b| {
        b.iter(|| {
            j = (j + 1) % 1000;
            let f = exact
                .evaluate(black_box(motion.pose(j)))
                .expect("finite pose");
            black_box(f.length(0) + f.moment_arms()[0])
        })
    });
    group.finish();

    // On a machine shared with other jobs the mean is inflated; the fastest of many short
    // bursts (1000 frames each) is what one undisturbed core does.
    let burst = |f: &mut dyn FnMut(usize)| {
        (0..200)
            .map(|_| {
                let start = std::time::Instant::now();
                for k in 0..1000 {
                    f(k);
                }
                start.elapsed().as_secs_f64() / 1000.0
            })
            .fold(f64::INFINITY, f64::min)
    };
    let mut frame = kin.buffer();
    let spline = burst(&mut |k| {
        kin.evaluate(black_box(&poses[k * 6..k * 6 + 6]), &mut frame)
            .expect("finite pose");
    });
    let exact_min = burst(&mut |k| {
        black_box(
            exact
                .evaluate(black_box(motion.pose(k)))
                .expect("finite pose")
                .length(0),
        );
    });
    println!(
        "fastest burst, per frame: B-splines {:.2} µs, exact paths {:.2} µs (ratio {:.2})",
        spline * 1e6,
        exact_min * 1e6,
        exact_min / spline
    );

    let mut group = c.benchmark_group("walk36 trial, 34 MTUs + 96 moment arms per frame");
    group.sample_size(20);
    group.bench_function(BenchmarkId::new("B-splines, rayon", n_frames), |b| {
        b.iter(|| {
            kin.evaluate_frames(black_box(&poses))
                .expect("finite poses")
        })
    });
    group.bench_function(BenchmarkId::new("B-splines, one thread", n_frames), |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for pose in poses.chunks_exact(6) {
                kin.evaluate(black_box(pose), &mut frame)
                    .expect("finite pose");
                sum += frame.lengths()[0];
            }
            sum
        })
    });
    group.bench_function(
        BenchmarkId::new("exact paths (impulso-osim)", n_frames),
        |b| {
            b.iter(|| {
                exact
                    .evaluate_motion(black_box(&motion), |_| {})
                    .expect("motion")
            })
        },
    );
    group.finish();

    let mut group = c.benchmark_group("fit 34 gait2392 MTUs from the model");
    group.sample_size(10);
    group.bench_function(BenchmarkId::new("grid fit", kin.n_coefficients()), |b| {
        b.iter(|| fit(black_box(&model)))
    });
    group.finish();
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
