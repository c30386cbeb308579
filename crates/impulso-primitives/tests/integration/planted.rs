//! Gaussians planted in noise are recovered; a factor with a burst at each end of stance is
//! reported as not one impulse, with the two impulses that describe it.

use impulso_primitives::{
    FitSettings, Gaussian, Impulse, Primitive, PrimitiveSet, StancePhase, TwoGaussians, fit_factor,
};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::percent;

/// Gaussian noise of standard deviation `sd` (Box–Muller), seeded.
fn noise(seed: u64, n: usize, sd: f64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let (u, v): (f64, f64) = (rng.random::<f64>().max(1e-300), rng.random::<f64>());
            sd * (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
        })
        .collect()
}

#[test]
fn planted_gaussians_with_noise_are_recovered() {
    let t = percent();
    let cases = [
        Gaussian {
            h: 0.60,
            b: 35.0,
            c: 8.0,
            s: 0.02,
        },
        Gaussian {
            h: 0.30,
            b: 70.0,
            c: 15.0,
            s: -0.05,
        },
        Gaussian {
            h: 0.90,
            b: 12.0,
            c: 5.0,
            s: 0.0,
        },
        Gaussian {
            h: 0.45,
            b: 88.0,
            c: 11.0,
            s: -0.10,
        },
        Gaussian {
            h: 0.25,
            b: 50.0,
            c: 20.0,
            s: -0.02,
        },
    ];
    let sd = 0.01;
    for (k, truth) in cases.iter().enumerate() {
        let curve: Vec<f64> = t
            .iter()
            .zip(noise(k as u64, t.len(), sd))
            .map(|(&x, e)| truth.value(x).max(0.0) + e)
            .collect();
        let fit = fit_factor("planted", &t, &curve, &FitSettings::default()).unwrap();
        let g = fit.single.gaussian;
        assert!(fit.single_impulse, "case {k}: {fit:?}");
        assert!(
            (g.h - truth.h).abs() < 0.05 * truth.h + 0.01,
            "case {k}: h {g:?} vs {truth:?}"
        );
        assert!(
            (g.b - truth.b).abs() < 0.5,
            "case {k}: b {g:?} vs {truth:?}"
        );
        assert!(
            (g.c - truth.c).abs() < 0.06 * truth.c,
            "case {k}: c {g:?} vs {truth:?}"
        );
        assert!(
            (g.s - truth.s).abs() < 0.01,
            "case {k}: s {g:?} vs {truth:?}"
        );
        // The residual is the noise: RMSE within 20 % of its SD.
        assert!(
            (fit.single.quality.rmse - sd).abs() < 0.2 * sd,
            "case {k}: {:?}",
            fit.single.quality
        );
        assert!(fit.single.quality.r2 > 0.95);
    }
}

#[test]
fn bursts_at_both_ends_are_reported_not_forced() {
    let t = percent();
    let truth = TwoGaussians {
        first: Impulse {
            h: 0.40,
            b: 3.0,
            c: 6.0,
        },
        second: Impulse {
            h: 0.30,
            b: 96.0,
            c: 7.0,
        },
        s: -0.02,
    };
    let curve: Vec<f64> = t
        .iter()
        .zip(noise(99, t.len(), 0.005))
        .map(|(&x, e)| truth.value(x) + e)
        .collect();
    let fit = fit_factor("two-ended", &t, &curve, &FitSettings::default()).unwrap();
    assert!(!fit.single_impulse, "{fit:?}");
    assert!(fit.single.quality.r2 < 0.7);
    let two = fit.two.unwrap();
    assert!(two.quality.r2 > 0.98, "{two:?}");
    assert!(
        (two.gaussians.first.b - 3.0).abs() < 1.0 && (two.gaussians.second.b - 96.0).abs() < 1.0,
        "{two:?}"
    );
    let pattern = fit.pattern.as_deref().unwrap();
    assert!(
        pattern.starts_with("bursts at both ends of stance"),
        "{pattern}"
    );
    // The primitive keeps the paper's single Gaussian unless asked, and records the finding.
    let kept = Primitive::from_fit(&fit, None, &t, false);
    let note = kept.not_single_impulse.as_ref().unwrap();
    assert!(!note.using_two && kept.second.is_none());
    assert_eq!(kept.r2, fit.single.quality.r2);
    let used = Primitive::from_fit(&fit, None, &t, true);
    assert!(used.second.is_some() && used.r2 > 0.98);
    let at = |p: &Primitive, x: f64| p.excitation(StancePhase::from_percent(x).unwrap());
    assert!((at(&used, 96.0) - truth.value(96.0)).abs() < 0.02);
    // Both survive the JSON round trip.
    let set = PrimitiveSet::new(vec![kept, {
        let mut u = used;
        u.name = "other".into();
        u
    }])
    .unwrap();
    let back: PrimitiveSet = serde_json::from_str(&serde_json::to_string(&set).unwrap()).unwrap();
    assert_eq!(back, set);
}

#[test]
fn invalid_primitive_files_are_refused() {
    let good = serde_json::to_value(
        PrimitiveSet::new(vec![Primitive::gaussian("XP1", 0.5, 20.0, 5.0, 0.0)]).unwrap(),
    )
    .unwrap();
    let mut bad = good.clone();
    bad["primitives"][0]["c"] = serde_json::json!(0.0);
    let err = serde_json::from_value::<PrimitiveSet>(bad)
        .unwrap_err()
        .to_string();
    assert!(err.contains("c of primitive 'XP1'"), "{err}");
    let mut twice = good.clone();
    let first = twice["primitives"][0].clone();
    twice["primitives"].as_array_mut().unwrap().push(first);
    assert!(serde_json::from_value::<PrimitiveSet>(twice).is_err());
    assert!(StancePhase::new(0.1, 0.0).is_err());
    assert!(StancePhase::new(f64::NAN, 1.0).is_err());
}

proptest! {
    /// Any primitive, any instant of any stance: the excitation is in [0, 1], and depends only
    /// on the fraction of stance elapsed (time-scaled only, as the paper).
    #[test]
    fn excitation_is_clamped_and_only_time_scaled(
        h in -2.0f64..3.0, b in -20.0f64..120.0, c in 0.5f64..60.0, s in -1.0f64..1.0,
        fraction in 0.0f64..=1.0, d1 in 0.05f64..3.0, d2 in 0.05f64..3.0,
    ) {
        let p = Primitive::gaussian("XP", h, b, c, s);
        let e1 = p.excitation(StancePhase::new(fraction * d1, d1).unwrap());
        let e2 = p.excitation(StancePhase::new(fraction * d2, d2).unwrap());
        prop_assert!((0.0..=1.0).contains(&e1));
        prop_assert!((e1 - e2).abs() < 1e-12);
        prop_assert!((e1 - p.curve(100.0 * fraction).clamp(0.0, 1.0)).abs() < 1e-12);
    }
}
