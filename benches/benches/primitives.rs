//! Primitives: the Gaussian fit of one real factor (annealer + polish), and the XP-driven
//! excitation of the 34 gait2392 MTUs at one frame.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use impulso_benches::fixtures;
use impulso_core::ids::gait2392;
use impulso_primitives::{
    FitParams, FitSettings, MtuMapping, Primitive, PrimitiveSet, StancePhase, XpDrive, fit_gaussian,
};

fn primitives(c: &mut Criterion) {
    let table = impulso_io::csv::read_table(fixtures().join("primitives/nmf_k5_factors.csv"))
        .expect("fixture");
    let percent = table.column("percent").expect("column");
    let mut group = c.benchmark_group("Gaussian fit of one factor (101 points)");
    group.sample_size(10);
    for chains in [1u32, 4] {
        let settings: FitSettings = FitParams {
            chains,
            ..Default::default()
        }
        .check()
        .expect("settings");
        for factor in ["factor1", "factor4"] {
            let curve = table.column(&format!("{factor}_mean")).expect("column");
            group.bench_with_input(
                BenchmarkId::new(format!("{chains} chain(s)"), factor),
                &curve,
                |b, curve| {
                    b.iter(|| {
                        fit_gaussian(factor, black_box(&percent), black_box(curve), &settings)
                    })
                },
            );
        }
    }
    group.finish();

    let set = PrimitiveSet::new(
        (1..=5)
            .map(|k| {
                Primitive::gaussian(
                    format!("XP{k}"),
                    0.3 + 0.1 * k as f64,
                    18.0 * k as f64,
                    9.0,
                    -0.01,
                )
            })
            .collect(),
    )
    .expect("set");
    let mtus = gait2392::mtus();
    let mut drive = XpDrive::new(set, &MtuMapping::sartori2013(), &mtus).expect("drive");
    let mut out = vec![0.0; mtus.len()];
    let mut frame = 0usize;
    c.bench_function("XP excitations of 34 MTUs at one frame (Table 1)", |b| {
        b.iter(|| {
            frame = (frame + 1) % 62;
            let phase = StancePhase::new(0.01 * frame as f64, 0.62).expect("inside the stance");
            drive.excitations(black_box(phase), &mut out);
            black_box(out[0])
        })
    });
}

criterion_group!(benches, primitives);
criterion_main!(benches);
