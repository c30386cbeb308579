//! Integration tests of impulso-nmf: planted synergies, scikit-learn on the real fixture
//! envelopes, and the invariants (property tests).

// Helpers outside `#[test]` functions unwrap too: a failure is a failed test.
#![allow(clippy::unwrap_used)]
use impulso_nmf::synthetic::planted;
use impulso_nmf::weights::{self, Modules};
use impulso_nmf::{
    EnvelopeMatrix, Factorisation, Init, NmfSettings, RankChoice, Solver, Stopping, select_rank,
};

fn cosine(a: &[f64], b: &[f64]) -> f64 {
    let dot: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let na: f64 = a.iter().map(|x| x * x).sum::<f64>().sqrt();
    let nb: f64 = b.iter().map(|x| x * x).sum::<f64>().sqrt();
    dot / (na * nb)
}

fn column(w: &[Vec<f64>], j: usize) -> Vec<f64> {
    w.iter().map(|row| row[j]).collect()
}

/// For each true factor, the found factor most similar to it (a permutation, or a failure).
fn match_factors(truth: &[Vec<f64>], found: &[Vec<f64>], k: usize) -> Vec<(usize, f64)> {
    let mut used = vec![false; k];
    (0..k)
        .map(|t| {
            let tc = column(truth, t);
            let (best, sim) = (0..k)
                .filter(|f| !used[*f])
                .map(|f| (f, cosine(&tc, &column(found, f))))
                .fold((usize::MAX, -1.0), |a, b| if b.1 > a.1 { b } else { a });
            used[best] = true;
            (best, sim)
        })
        .collect()
}

mod planted_synergies {
    use super::*;

    #[test]
    fn hals_recovers_planted_weights_and_activations() {
        let (m, k) = (16, 5);
        let p = planted(m, 40 * 101, k, 101, 0.02, 11).unwrap();
        let f = NmfSettings::new(k)
            .check()
            .unwrap()
            .factorise(&p.matrix)
            .unwrap();
        assert!(f.vaf > 0.995, "VAF {}", f.vaf);
        let w = f.weights();
        let matches = match_factors(&p.weights, &w, k);
        for (t, &(found, sim)) in matches.iter().enumerate() {
            assert!(sim > 0.99, "true factor {t} ~ found {found}: cosine {sim}");
            let r = cosine(&p.activations[t], &f.activation(found));
            assert!(r > 0.99, "activation {t}: cosine {r}");
        }
        // Each group's largest weight is on its own planted factor.
        for (i, row) in weights::normalised(&w).iter().enumerate() {
            let own = matches[i % k].0;
            assert_eq!(row[own], 1.0, "group {i}: {row:?}");
        }
        // And the 0.4 cut-off puts it in that factor's module.
        let modules = Modules::assign(&weights::normalised(&w), f.groups(), 0.4).unwrap();
        for (i, a) in modules.assignment.iter().enumerate() {
            assert!(a.contains(&matches[i % k].0), "group {i}: {a:?}");
        }
    }

    #[test]
    fn multiplicative_updates_reach_the_same_fit_more_slowly() {
        let p = planted(8, 20 * 101, 3, 101, 0.01, 3).unwrap();
        let hals = NmfSettings::new(3)
            .check()
            .unwrap()
            .factorise(&p.matrix)
            .unwrap();
        let mu = NmfSettings {
            solver: Solver::Multiplicative,
            max_iterations: 3000,
            ..NmfSettings::new(3)
        }
        .check()
        .unwrap()
        .factorise(&p.matrix)
        .unwrap();
        assert!(mu.vaf > hals.vaf - 1e-3, "MU {} HALS {}", mu.vaf, hals.vaf);
        assert!(hals.vaf >= mu.vaf - 1e-9, "MU {} HALS {}", mu.vaf, hals.vaf);
        let matches = match_factors(&hals.weights(), &mu.weights(), 3);
        assert!(matches.iter().all(|m| m.1 > 0.98), "{matches:?}");
    }

    #[test]
    fn the_vaf_curve_finds_the_planted_rank() {
        let p = planted(10, 20 * 101, 4, 101, 0.02, 5).unwrap();
        let mut seen = Vec::new();
        let template = NmfSettings {
            starts: 2,
            ..NmfSettings::new(1)
        };
        let sel = select_rank(&p.matrix, &template, RankChoice::Threshold(0.99), |pt| {
            seen.push(pt.rank)
        })
        .unwrap();
        assert_eq!(seen, (1..=10).collect::<Vec<_>>());
        let vaf: Vec<f64> = sel.curve.iter().map(|p| p.vaf).collect();
        // The planted rank is where the curve bends: below it VAF < 0.99, from it on > 0.99.
        assert!(vaf[2] < 0.99 && vaf[3] > 0.99, "{vaf:?}");
        assert_eq!(sel.chosen.rank(), 4);
        assert!(sel.threshold_reached);
        for w in vaf.windows(2) {
            assert!(w[1] >= w[0] - 1e-4, "{vaf:?}");
        }
        for p in &sel.curve {
            assert!(p.vaf_centred <= p.vaf, "{p:?}");
        }
        let fixed = select_rank(&p.matrix, &template, RankChoice::Fixed(2), |_| {}).unwrap();
        assert_eq!(fixed.chosen.rank(), 2);
        assert!(select_rank(&p.matrix, &template, RankChoice::Fixed(11), |_| {}).is_err());
        assert!(select_rank(&p.matrix, &template, RankChoice::Threshold(1.5), |_| {}).is_err());
    }

    #[test]
    fn planted_matrix_is_the_one_numpy_rebuilds() {
        // Written by scripts/peers/planted.py (numpy) for planted(16, 4000, 5, 101, 0.02, 1).
        let p = planted(16, 4000, 5, 101, 0.02, 1).unwrap();
        assert_eq!(p.matrix.get(3, 1234).to_bits(), 0x3FBA_9B68_ADAA_9311);
        assert_eq!(impulso_nmf::synthetic::uniform(0, 0, 0), 0.8833108082136426);
        assert_eq!(
            impulso_nmf::synthetic::uniform(12345, 4, 987654321),
            0.0771838828495649
        );
    }
}

mod scikit_learn {
    //! fixtures/nmf/ holds scikit-learn 1.9's NMF (`init='nndsvda'`, `solver='cd'`) on the real
    //! envelopes of the fixture, written by scripts/nmf_sklearn_fixture.py.
    use super::*;
    use impulso_core::StanceDetector;
    use impulso_io::csv::read_table;
    use impulso_io::{TrialFiles, load_trial};
    use impulso_nmf::segments::{MatrixBuilder, SegmentedMatrix};
    use std::path::PathBuf;

    fn fixtures() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
    }

    /// The 9 channels of walk36, walk45 and run81, cut into stances and time-normalised.
    fn fixture_matrix() -> SegmentedMatrix {
        let mut builder = MatrixBuilder::new().clip_negative(true);
        for name in ["walk36", "walk45", "run81"] {
            let dir = fixtures().join("ceinmsrt-lowerlimb").join(name);
            let trial = load_trial(
                name,
                &TrialFiles::ceinms_rt(&dir),
                &StanceDetector::default(),
            )
            .unwrap();
            let emg = trial.emg.as_ref().unwrap();
            builder
                .add_stances(name, name, emg, &trial.stances, 101)
                .unwrap();
        }
        builder.build().unwrap()
    }

    struct Reference {
        k: usize,
        vaf_default: f64,
        vaf_centred_default: f64,
        iterations_default: usize,
        vaf_tight: f64,
    }

    fn reference() -> Vec<Reference> {
        let t = read_table(fixtures().join("nmf/sklearn_fixture_vaf.csv")).unwrap();
        let col = |n: &str| t.column(n).unwrap();
        let (k, vd, vcd, it, vt) = (
            col("k"),
            col("vaf_default"),
            col("vaf_centred_default"),
            col("n_iter_default"),
            col("vaf_tight"),
        );
        (0..t.len())
            .map(|i| Reference {
                k: k[i] as usize,
                vaf_default: vd[i],
                vaf_centred_default: vcd[i],
                iterations_default: it[i] as usize,
                vaf_tight: vt[i],
            })
            .collect()
    }

    #[test]
    fn the_matrix_is_the_one_scikit_learn_factorised() {
        let built = fixture_matrix();
        let v = &built.matrix;
        assert_eq!((v.n_groups(), v.n_samples()), (9, 181 * 101));
        let t = read_table(fixtures().join("nmf/fixture_matrix.csv")).unwrap();
        let groups = t.text_column("group").unwrap();
        let (sum, sq, max, at) = (
            t.column("sum").unwrap(),
            t.column("sum_of_squares").unwrap(),
            t.column("max").unwrap(),
            t.column("value_at_1000").unwrap(),
        );
        for (i, g) in groups.iter().enumerate() {
            assert_eq!(&v.groups()[i], g);
            let row = v.row(i);
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-11 * b.abs().max(1e-3);
            assert!(close(row.iter().sum(), sum[i]), "{g}: sum");
            assert!(
                close(row.iter().map(|x| x * x).sum(), sq[i]),
                "{g}: sum of squares"
            );
            assert!(
                close(row.iter().fold(0.0, |a: f64, b| a.max(*b)), max[i]),
                "{g}: max"
            );
            assert!(
                close(row[1000], at[i]),
                "{g}: value 1000 {} {}",
                row[1000],
                at[i]
            );
        }
    }

    #[test]
    fn same_algorithm_same_numbers_as_scikit_learn() {
        let built = fixture_matrix();
        for r in reference().iter().filter(|r| [2, 5, 9].contains(&r.k)) {
            let f = NmfSettings::like_scikit_learn(r.k, 1e-4, 200)
                .check()
                .unwrap()
                .factorise(&built.matrix)
                .unwrap();
            eprintln!(
                "k = {}: impulso {:.12} ({} iterations), scikit-learn {:.12} ({})",
                r.k, f.vaf, f.iterations, r.vaf_default, r.iterations_default
            );
            assert!(
                (f.vaf - r.vaf_default).abs() < 1e-6,
                "k = {}: {} vs scikit-learn {}",
                r.k,
                f.vaf,
                r.vaf_default
            );
            assert!((f.vaf_centred - r.vaf_centred_default).abs() < 1e-6);
            assert!(
                f.iterations.abs_diff(r.iterations_default) <= 2,
                "k = {}",
                r.k
            );
        }
    }

    #[test]
    fn default_settings_are_no_worse_than_scikit_learn() {
        let built = fixture_matrix();
        let template = NmfSettings {
            starts: 1,
            ..NmfSettings::new(1)
        };
        let sel =
            select_rank(&built.matrix, &template, RankChoice::Threshold(0.8), |_| {}).unwrap();
        eprintln!("k  impulso (1 start, loss 1e-6)  scikit-learn tol 1e-4 / tol 1e-8");
        for (p, r) in sel.curve.iter().zip(reference()) {
            eprintln!(
                "{}  {:.6} ({:>4} it)  {:.6} / {:.6}",
                p.rank, p.vaf, p.iterations, r.vaf_default, r.vaf_tight
            );
            assert_eq!(p.rank, r.k);
            assert!(
                p.vaf >= r.vaf_default - 0.002,
                "k = {}: VAF {} < scikit-learn {} - 0.002",
                p.rank,
                p.vaf,
                r.vaf_default
            );
            // Within 0.002 of scikit-learn run to 1e-8 / 5000 iterations, too.
            assert!(p.vaf >= r.vaf_tight - 0.002, "k = {}", p.rank);
        }
        assert_eq!(sel.chosen.rank(), 1, "one synergy already explains > 80 %");
    }
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    fn small_matrix() -> impl Strategy<Value = EnvelopeMatrix> {
        (2usize..6, 8usize..40).prop_flat_map(|(m, n)| {
            proptest::collection::vec(0.0f64..1.0, m * n).prop_map(move |data| {
                // Sparse-ish, as envelopes are: a third of the entries small.
                let data = data
                    .into_iter()
                    .map(|x| if x < 0.3 { x * 0.01 } else { x })
                    .collect();
                EnvelopeMatrix::from_column_major((0..m).map(|i| format!("g{i}")).collect(), data)
                    .unwrap()
            })
        })
    }

    fn settings(solver: Solver, k: usize, seed: u64) -> NmfSettings {
        NmfSettings {
            solver,
            seed,
            starts: 2,
            max_iterations: 300,
            stopping: Stopping::RelativeLoss { tol: 1e-9 },
            ..NmfSettings::new(k)
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        #[test]
        fn factors_are_non_negative_and_finite(v in small_matrix(), seed in 0u64..1000, mu in any::<bool>()) {
            let k = v.n_groups().min(3);
            let solver = if mu { Solver::Multiplicative } else { Solver::Hals };
            let f = settings(solver, k, seed).check().unwrap().factorise(&v).unwrap();
            for row in f.weights() {
                prop_assert!(row.iter().all(|x| x.is_finite() && *x >= 0.0));
            }
            for j in 0..k {
                prop_assert!(f.activation(j).iter().all(|x| x.is_finite() && *x >= 0.0));
            }
            prop_assert!(f.vaf <= 1.0 + 1e-12 && f.vaf >= 0.0, "{}", f.vaf);
        }

        #[test]
        fn the_loss_never_rises(v in small_matrix(), seed in 0u64..1000, mu in any::<bool>()) {
            let k = v.n_groups().min(3);
            let solver = if mu { Solver::Multiplicative } else { Solver::Hals };
            for init in [Init::Nndsvda, Init::Random] {
                let f = NmfSettings { starts: 1, init, ..settings(solver, k, seed) }
                    .check().unwrap().factorise(&v).unwrap();
                // Rounding of the loss from the products is ~1e-16 of ‖V‖².
                let slack = 1e-12 * v.sum_of_squares();
                for w in f.history.windows(2) {
                    prop_assert!(w[1] <= w[0] + slack, "{:?}: {} rose to {}", init, w[0], w[1]);
                }
            }
        }

        #[test]
        fn rescaling_w_d_and_d_inverse_h_changes_nothing_that_matters(
            v in small_matrix(), seed in 0u64..1000, d in proptest::collection::vec(0.01f64..100.0, 3)
        ) {
            let k = v.n_groups().min(3);
            let f = settings(Solver::Hals, k, seed).check().unwrap().factorise(&v).unwrap();
            let mut g = f.clone();
            g.scale_factors(&d[..k]);
            let h: Vec<Vec<f64>> = (0..k).map(|j| g.activation(j)).collect();
            let rebuilt = Factorisation::from_parts(&v, &g.weights(), &h).unwrap();
            prop_assert!((rebuilt.vaf - f.vaf).abs() < 1e-9);
            prop_assert!((rebuilt.vaf_centred - f.vaf_centred).abs() < 1e-9 * f.vaf_centred.abs().max(1.0));
            // Peak-scaled weights do not depend on the split of scale between W and H…
            let a = weights::peak_scaled_weights(&f);
            let b = weights::peak_scaled_weights(&g);
            for (ra, rb) in a.iter().zip(&b) {
                for (x, y) in ra.iter().zip(rb) {
                    prop_assert!((x - y).abs() < 1e-9, "{:?} {:?}", a, b);
                }
            }
            // … and after the canonical scaling W̄ is the same again.
            g.unit_activations();
            let (na, nb) = (weights::normalised(&f.weights()), weights::normalised(&g.weights()));
            for (ra, rb) in na.iter().zip(&nb) {
                for (x, y) in ra.iter().zip(rb) {
                    prop_assert!((x - y).abs() < 1e-9);
                }
            }
        }

        #[test]
        fn reordering_is_a_permutation(v in small_matrix(), seed in 0u64..100) {
            let k = v.n_groups().min(3);
            let f = settings(Solver::Hals, k, seed).check().unwrap().factorise(&v).unwrap();
            let mut g = f.clone();
            let order: Vec<usize> = (0..k).rev().collect();
            g.reorder(&order).unwrap();
            for (new, &old) in order.iter().enumerate() {
                prop_assert_eq!(g.activation(new), f.activation(old));
                prop_assert_eq!(g.weight(0, new), f.weight(0, old));
            }
            prop_assert!(g.reorder(&[0, 0, 1][..k]).is_err() || k == 1);
        }
    }

    #[test]
    fn identical_seeds_give_identical_results_whatever_the_threads() {
        let p = planted(12, 7 * 1024 + 33, 4, 101, 0.05, 9).unwrap();
        let nmf = NmfSettings {
            seed: 42,
            ..NmfSettings::new(4)
        }
        .check()
        .unwrap();
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| nmf.factorise(&p.matrix).unwrap())
        };
        let one = run(1);
        let two = run(2);
        let again = run(3);
        assert_eq!(one, two);
        assert_eq!(one, again);
        let other = NmfSettings {
            seed: 43,
            init: Init::Random,
            ..NmfSettings::new(4)
        };
        let other = other.check().unwrap().factorise(&p.matrix).unwrap();
        assert_ne!(one.weights(), other.weights());
    }

    #[test]
    fn settings_are_validated() {
        assert!(NmfSettings::new(0).check().is_err());
        assert!(
            NmfSettings {
                starts: 0,
                ..NmfSettings::new(2)
            }
            .check()
            .is_err()
        );
        assert!(
            NmfSettings {
                max_iterations: 0,
                ..NmfSettings::new(2)
            }
            .check()
            .is_err()
        );
        let bad_tol = NmfSettings {
            stopping: Stopping::Violation { tol: f64::NAN },
            ..NmfSettings::new(2)
        };
        let err = bad_tol.check().unwrap_err().to_string();
        assert!(err.contains("tolerance"), "{err}");
        let v = EnvelopeMatrix::from_rows(vec!["a".into()], &[vec![1.0, 2.0]]).unwrap();
        let err = NmfSettings::new(2)
            .check()
            .unwrap()
            .factorise(&v)
            .unwrap_err()
            .to_string();
        assert!(err.contains("rank"), "{err}");
        let zero = EnvelopeMatrix::from_rows(vec!["a".into()], &[vec![0.0, 0.0]]).unwrap();
        assert!(
            NmfSettings::new(1)
                .check()
                .unwrap()
                .factorise(&zero)
                .is_err()
        );
    }
}
