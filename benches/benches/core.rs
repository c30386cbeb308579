//! Core: storage parsing, stance detection and time normalisation on a real 60-s trial.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use impulso_benches::fixtures;
use impulso_core::{StanceDetector, normalize::time_normalize};

fn core(c: &mut Criterion) {
    let dir = fixtures().join("ceinmsrt-lowerlimb/walk36");
    let text = std::fs::read_to_string(dir.join("ik.sto")).expect("fixture");
    c.bench_function("parse ik.sto (6097 rows x 7)", |b| {
        b.iter(|| impulso_io::storage::parse_storage(black_box(&text), "ik.sto".as_ref()))
    });
    let grf = impulso_io::read_series(dir.join("XLD.mot")).expect("fixture");
    let fy = grf.column("ground_force_vy").expect("column").to_vec();
    let detector = StanceDetector::default();
    c.bench_function("stances of a 61-s trial", |b| {
        b.iter(|| detector.detect(black_box(grf.time()), black_box(&fy)))
    });
    let angles = impulso_io::read_series(dir.join("ik.sto")).expect("fixture");
    let stances = detector.detect(grf.time(), &fy).expect("stances");
    c.bench_function("time-normalise 6 angles of one stance to 101 points", |b| {
        b.iter(|| time_normalize(black_box(&angles), stances[3], 101))
    });
}

criterion_group!(benches, core);
criterion_main!(benches);
