//! NMF: scikit-learn's problem sizes, on planted synergies (`impulso_nmf::synthetic`, rebuilt
//! bit for bit by `scripts/peers/planted.py` so that `scripts/peers/nmf_sklearn.py` times
//! scikit-learn on the same matrices).
//!
//! * `scikit-learn rule`: one NNDSVDa start, HALS with scikit-learn's stopping rule
//!   (`solver='cd'`, violation ≤ tol × first), the same iterates as scikit-learn;
//! * `default`: impulso's defaults with one start (relative loss change < 1e-6).

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use impulso_nmf::{NmfSettings, synthetic::planted};

fn nmf(c: &mut Criterion) {
    let mut group = c.benchmark_group("nmf 16x4000 k5");
    let p = planted(16, 4000, 5, 101, 0.02, 1).expect("planted");
    for (name, settings) in [
        (
            "scikit-learn rule tol 1e-4",
            NmfSettings::like_scikit_learn(5, 1e-4, 200),
        ),
        (
            "scikit-learn rule tol 1e-6",
            NmfSettings::like_scikit_learn(5, 1e-6, 2000),
        ),
        (
            "default, one start",
            NmfSettings {
                starts: 1,
                ..NmfSettings::new(5)
            },
        ),
    ] {
        let nmf = settings.check().expect("settings");
        group.bench_with_input(BenchmarkId::new(name, "16x4000"), &p.matrix, |b, v| {
            b.iter(|| nmf.factorise(black_box(v)).expect("factorise"))
        });
    }
    group.finish();

    let mut group = c.benchmark_group("nmf 16x1e6 k5");
    group.sample_size(10);
    let p = planted(16, 1_000_000, 5, 101, 0.02, 1).expect("planted");
    let nmf = NmfSettings::like_scikit_learn(5, 1e-4, 200)
        .check()
        .expect("settings");
    group.bench_with_input(
        BenchmarkId::new("scikit-learn rule tol 1e-4", "16x1000000"),
        &p.matrix,
        |b, v| b.iter(|| nmf.factorise(black_box(v)).expect("factorise")),
    );
    group.finish();
}

criterion_group!(benches, nmf);
criterion_main!(benches);
