//! OpenSim model import: one frame of the 34 gait2392 MTU lengths and their 96 spanned moment
//! arms (the six right-leg DOFs) on real walking poses, against OpenSim 4.6's 0.9 ms per frame
//! (lengths + moment arms by central differences) and 6.0 ms (`computeMomentArm`), PEERS.md.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use impulso_benches::fixtures;
use impulso_core::ids::gait2392;
use impulso_osim::{Model, motion::Motion};

fn osim(c: &mut Criterion) {
    let path = fixtures().join("models/gait2392_thelen2003muscle.osim");
    let text = std::fs::read_to_string(&path).expect("fixture");
    c.bench_function("parse gait2392 .osim (92 muscles, 23 coordinates)", |b| {
        b.iter(|| Model::parse(black_box(&text), "gait2392.osim"))
    });

    let model = Model::parse(&text, &path).expect("model");
    let storage = impulso_io::read_storage(fixtures().join("ceinmsrt-lowerlimb/walk36/ik.sto"))
        .expect("fixture");
    let motion =
        Motion::from_series(&model, &storage.series, storage.in_degrees()).expect("motion");
    let muscles: Vec<&str> = gait2392::MTUS.iter().map(|m| m.0).collect();
    let dofs: Vec<&str> = gait2392::DOFS.iter().map(|d| d.0).collect();
    // 1000 real walking poses, cycled through so that no branch predictor learns one pose.
    let poses: Vec<Vec<f64>> = (0..1000).map(|i| motion.pose(i).to_vec()).collect();

    let mut group = c.benchmark_group("gait2392 34 MTUs, one frame");
    for (label, columns) in [
        ("lengths", &dofs[..0]),
        ("lengths + 96 moment arms (6 DOFs)", &dofs[..]),
    ] {
        let mut evaluator = model.evaluator(&muscles, columns).expect("evaluator");
        impulso_benches::bench_mtu_frames(
            &mut group,
            BenchmarkId::new(label, muscles.len()),
            &mut evaluator,
            &poses,
        );
    }
    group.finish();

    let mut evaluator = model.evaluator(&muscles, &dofs).expect("evaluator");
    c.bench_function(
        "walk36: 6097 frames, 34 lengths + 96 moment arms each",
        |b| b.iter(|| evaluator.evaluate_motion(black_box(&motion), |_| {})),
    );
}

criterion_group!(benches, osim);
criterion_main!(benches);
