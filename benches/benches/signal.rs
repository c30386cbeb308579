//! Signal: the EMG envelope of 16 channels x 60 s at 2000 Hz (band-pass 30-450 Hz N = 4 zero
//! phase, rectification, low-pass 6 Hz N = 4 zero phase), the figure PEERS.md gives for scipy
//! (`scripts/peers/signal_envelope_scipy.py` measures scipy on the same work), plus one
//! channel's zero-phase band-pass and the streaming filter's per-sample cost.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use impulso_signal::{Butterworth, Envelope, EnvelopeSettings, StreamingFilter, sosfiltfilt};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const RATE: f64 = 2000.0;

/// `channels` x `seconds` of white noise (uniform, seeded), volts-sized.
fn raw(channels: usize, seconds: usize) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    (0..channels)
        .map(|_| {
            (0..seconds * RATE as usize)
                .map(|_| rng.random_range(-1e-4..1e-4))
                .collect()
        })
        .collect()
}

fn signal(c: &mut Criterion) {
    // The same work as scipy's: no offset removal (the band-pass removes it anyway).
    let settings = EnvelopeSettings {
        remove_offset: false,
        ..EnvelopeSettings::default()
    };
    let envelope = Envelope::new(&settings, RATE).expect("design");
    let single = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");

    let mut group = c.benchmark_group("envelope 60 s at 2 kHz");
    group.sample_size(20);
    for channels in [1, 4, 16] {
        let data = raw(channels, 60);
        let refs: Vec<&[f64]> = data.iter().map(Vec::as_slice).collect();
        group.throughput(Throughput::Elements((channels * 120_000) as u64));
        group.bench_with_input(BenchmarkId::new("1 thread", channels), &refs, |b, refs| {
            b.iter(|| single.install(|| envelope.apply_channels(black_box(refs))))
        });
        group.bench_with_input(BenchmarkId::new("rayon", channels), &refs, |b, refs| {
            b.iter(|| envelope.apply_channels(black_box(refs)))
        });
    }
    group.finish();

    let band_pass = Butterworth::band_pass(4, 30.0, 450.0, RATE)
        .expect("design")
        .into_sections();
    let one = raw(1, 60).remove(0);
    c.bench_function(
        "sosfiltfilt band-pass N=4, one channel, 60 s at 2 kHz",
        |b| b.iter(|| sosfiltfilt(&band_pass, black_box(&one))),
    );
    let mut stream = StreamingFilter::new(band_pass);
    let mut i = 0;
    c.bench_function("streaming band-pass N=4, one sample", |b| {
        b.iter(|| {
            i = (i + 1) % one.len();
            stream.push(black_box(one[i]))
        })
    });
}

criterion_group!(benches, signal);
criterion_main!(benches);
