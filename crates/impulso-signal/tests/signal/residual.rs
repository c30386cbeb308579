//! Winter's residual analysis on a signal of known content plus white noise.

use impulso_signal::{ResidualSettings, residual_analysis};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// 10 s at 100 Hz of marker-like motion (1, 2.5 and 4 Hz) plus Gaussian white noise of rms
/// `sigma` (Box–Muller on a seeded ChaCha generator).
fn noisy_marker(sigma: f64, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..1000)
        .map(|i| {
            let t = i as f64 / 100.0;
            let tau = std::f64::consts::TAU;
            let motion = 0.30 * (tau * 1.0 * t).sin()
                + 0.10 * (tau * 2.5 * t + 0.4).sin()
                + 0.05 * (tau * 4.0 * t + 1.1).sin();
            let (u, v): (f64, f64) = (rng.random_range(1e-12..1.0), rng.random());
            motion + sigma * (-2.0 * u.ln()).sqrt() * (tau * v).cos()
        })
        .collect()
}

#[test]
fn noise_level_and_cut_off_of_a_known_signal() {
    let sigma = 0.01;
    let x = noisy_marker(sigma, 7);
    let settings = ResidualSettings::for_rate(100.0);
    let analysis = residual_analysis(&x, 100.0, &settings).unwrap();
    assert_eq!(analysis.cutoffs_hz.len(), analysis.residuals.len());
    assert_eq!(analysis.cutoffs_hz[0], 0.5);
    // The residual falls as the cut-off rises.
    assert!(analysis.residuals.windows(2).all(|w| w[1] <= w[0] + 1e-12));
    // The line's intercept estimates the noise rms (sample rms of white noise within ~5 %;
    // the line's curvature adds a little).
    let a = analysis.noise.intercept;
    assert!(
        (a - sigma).abs() < 0.15 * sigma,
        "intercept {a} vs noise rms {sigma}"
    );
    assert!(analysis.noise.slope < 0.0);
    // The cut-off keeps the 4-Hz content and stays below the noise region.
    let fc = analysis.cutoff_hz;
    assert!(fc > 4.0 && fc < settings.noise_from_hz, "cut-off {fc} Hz");
}

#[test]
fn more_noise_gives_a_lower_cut_off() {
    let settings = ResidualSettings::for_rate(100.0);
    let mut previous = f64::INFINITY;
    for sigma in [0.002, 0.01, 0.03] {
        let analysis = residual_analysis(&noisy_marker(sigma, 11), 100.0, &settings).unwrap();
        assert!(
            analysis.cutoff_hz < previous,
            "sigma {sigma}: {}",
            analysis.cutoff_hz
        );
        previous = analysis.cutoff_hz;
    }
}

#[test]
fn pure_noise_has_no_signal_region() {
    // White noise alone: the residual is below the line's intercept from the start, so the
    // chosen cut-off is the lowest one scanned.
    let x: Vec<f64> = noisy_marker(1.0, 3).iter().map(|v| v * 100.0).collect();
    let analysis = residual_analysis(&x, 100.0, &ResidualSettings::for_rate(100.0)).unwrap();
    assert!(analysis.cutoff_hz < 2.0, "{}", analysis.cutoff_hz);
}
