//! The EMG-assisted frame solver: bounds, never worse than its start, deterministic, and at
//! least as good as an exhaustive grid on small problems; weights and roles checked.

use impulso_activation::shape;
use impulso_model::{
    FrameProblem, FrameSolver, HybridMtuProblem, HybridRole, HybridRoles, HybridWeights,
    ModelError, hybrid_objective,
};
use proptest::prelude::*;

/// A random frame: `n` MTUs over 3 DOFs whose forces are nonlinear in the excitation
/// (`F = F_max (a(e) f + p)`, `a` CEINMS's exponential shape).
#[derive(Debug, Clone)]
struct Frame {
    f_max: Vec<f64>,
    active: Vec<f64>,
    passive: Vec<f64>,
    shape: Vec<f64>,
    arms: Vec<f64>,
    tracked: Vec<Option<f64>>,
    fixed: Vec<f64>,
    target: Vec<f64>,
    weights: HybridWeights,
    warm: Vec<f64>,
}

impl Frame {
    fn force(&self, i: usize, e: f64) -> f64 {
        self.f_max[i] * (shape(e, self.shape[i]) * self.active[i] + self.passive[i])
    }

    fn problem(&self) -> FrameProblem<'_> {
        FrameProblem {
            fixed_moments: &self.fixed,
            target_moments: &self.target,
            fixed_excitation_squares: 0.3,
            arms: &self.arms,
            tracked: &self.tracked,
            weights: self.weights,
        }
    }

    fn objective(&self, x: &[f64]) -> f64 {
        let errors = (0..3).map(|j| {
            self.fixed[j] - self.target[j]
                + (0..x.len())
                    .map(|i| self.arms[i * 3 + j] * self.force(i, x[i]))
                    .sum::<f64>()
        });
        let squares = x.iter().copied().chain([0.3f64.sqrt()]);
        let adjusted = x
            .iter()
            .zip(&self.tracked)
            .filter_map(|(e, t)| t.map(|t| (*e, t)));
        hybrid_objective(self.weights, errors, squares, adjusted)
    }

    fn solve(&self) -> (Vec<f64>, f64, f64) {
        let mut solver = FrameSolver::new(self.f_max.len(), 3);
        let mut x = self.warm.clone();
        let s = solver.solve(&self.problem(), &|i, e| self.force(i, e), &mut x);
        (x, s.objective, s.start_objective)
    }
}

fn frame(n: std::ops::Range<usize>) -> impl Strategy<Value = Frame> {
    n.prop_flat_map(|n| {
        (
            prop::collection::vec(
                (200.0..3000.0f64, 0.3..1.0f64, 0.0..0.2f64, -2.9..0.0f64),
                n,
            ),
            prop::collection::vec(-0.06..0.06f64, 3 * n),
            prop::collection::vec(prop::option::of(0.0..1.0f64), n),
            prop::collection::vec(-100.0..100.0f64, 6),
            (0.01..10.0f64, 0.0..10.0f64, 0.0..20.0f64),
            prop::collection::vec(-0.2..1.2f64, n),
        )
    })
    .prop_map(|(mtus, arms, tracked, moments, (a, b, g), warm)| Frame {
        f_max: mtus.iter().map(|m| m.0).collect(),
        active: mtus.iter().map(|m| m.1).collect(),
        passive: mtus.iter().map(|m| m.2).collect(),
        shape: mtus.iter().map(|m| m.3).collect(),
        arms,
        tracked,
        fixed: moments[..3].to_vec(),
        target: moments[3..].to_vec(),
        weights: HybridWeights::new(a, b, g).unwrap(),
        warm,
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn bounds_start_and_determinism(f in frame(1..35)) {
        let (x, objective, start) = f.solve();
        prop_assert!(x.iter().all(|e| (0.0..=1.0).contains(e)), "{x:?}");
        // The reported objective is the true one at x.
        prop_assert!((objective - f.objective(&x)).abs() <= 1e-9 * objective.max(1.0));
        // Never above the warm start (clamped into the box) nor the EMG start.
        let warm: Vec<f64> = f.warm.iter().map(|e| e.clamp(0.0, 1.0)).collect();
        prop_assert!(objective <= f.objective(&warm) * (1.0 + 1e-12));
        prop_assert!(objective <= start);
        let emg: Vec<f64> = warm.iter().zip(&f.tracked).map(|(w, t)| t.unwrap_or(*w)).collect();
        prop_assert!(objective <= f.objective(&emg) * (1.0 + 1e-12));
        let again = f.solve();
        prop_assert_eq!(x, again.0);
        prop_assert_eq!(objective.to_bits(), again.1.to_bits());
    }

    #[test]
    fn at_least_as_good_as_a_grid(f in frame(1..3)) {
        let (_, objective, _) = f.solve();
        let n = f.f_max.len();
        let steps = 200;
        let mut best = f64::INFINITY;
        let mut x = vec![0.0; n];
        for k in 0..(steps + 1usize).pow(n as u32) {
            let mut rest = k;
            for e in x.iter_mut() {
                *e = (rest % (steps + 1)) as f64 / steps as f64;
                rest /= steps + 1;
            }
            best = best.min(f.objective(&x));
        }
        // The grid's best, less what a grid step can miss of a smooth optimum.
        prop_assert!(objective <= best * (1.0 + 1e-9) + 1e-9, "{objective} > grid {best}");
    }
}

/// A force flat at rest (`F = 1000 e³`): at the EMG (0.01) the moment error's pull on the
/// excitation (0.9) is below `γ` (10), so the EMG is a local minimum that no descent leaves;
/// the moment asks for `e ≈ 0.84`, where the objective is ~90 times lower. The solver's
/// single-MTU escapes must find it, from the EMG as from the warm start.
#[test]
fn a_minimum_across_the_emg_kink_is_found() {
    let force = |_: usize, e: f64| 1000.0 * e * e * e;
    let arms = [0.05, 0.0, 0.0];
    let problem = FrameProblem {
        fixed_moments: &[0.0; 3],
        target_moments: &[30.0, 0.0, 0.0],
        fixed_excitation_squares: 0.0,
        arms: &arms,
        tracked: &[Some(0.01)],
        weights: HybridWeights::new(1.0, 2.0, 10.0).unwrap(),
    };
    let objective = |e: f64| {
        hybrid_objective(
            problem.weights,
            [0.05 * force(0, e) - 30.0, 0.0, 0.0],
            [e],
            [(e, 0.01)],
        )
    };
    let grid = (0..=1000)
        .map(|k| objective(k as f64 / 1000.0))
        .fold(f64::INFINITY, f64::min);
    for warm in [0.01, 0.0] {
        let mut x = [warm];
        let s = FrameSolver::new(1, 3).solve(&problem, &force, &mut x);
        assert!(x[0] > 0.8 && x[0] < 0.9, "from {warm}: e = {}", x[0]);
        assert!(
            s.objective <= grid * (1.0 + 1e-9),
            "{} > grid {grid}",
            s.objective
        );
        assert!(s.objective < objective(0.01) / 50.0);
    }
}

#[test]
fn weights_are_checked_by_name() {
    let err = HybridWeights::new(1.0, -2.0, 0.0).unwrap_err().to_string();
    assert!(err.contains("beta") && err.contains("-2"), "{err}");
    let err = HybridWeights::new(f64::NAN, 1.0, 0.0)
        .unwrap_err()
        .to_string();
    assert!(err.contains("alpha"), "{err}");
    let err = HybridWeights::new(0.0, 0.0, 0.0).unwrap_err().to_string();
    assert!(err.contains("all zero"), "{err}");
}

#[test]
fn roles_name_unknown_repeated_and_double_mtus() {
    let names = ["a", "b", "c"];
    let roles = HybridRoles::new(&names, &["a"], &["c"]).unwrap();
    assert_eq!(
        roles.roles(),
        [
            HybridRole::Synthesised,
            HybridRole::Fixed,
            HybridRole::Adjusted
        ]
    );
    assert_eq!(roles.free().collect::<Vec<_>>(), [0, 2]);
    let err = HybridRoles::new(&names, &["x"], &[] as &[&str])
        .unwrap_err()
        .to_string();
    assert!(err.contains("synthesised MTU 'x'"), "{err}");
    let err = HybridRoles::new(&names, &["a"], &["a"])
        .unwrap_err()
        .to_string();
    assert!(err.contains("'a'") && err.contains("both"), "{err}");
    let err = HybridRoles::new(&names, &[] as &[&str], &["b", "b"])
        .unwrap_err()
        .to_string();
    assert!(err.contains("'b'") && err.contains("twice"), "{err}");
}

#[test]
fn hybrid_errors_are_variants_a_caller_can_match() {
    assert!(matches!(
        HybridWeights::new(1.0, -2.0, 0.0),
        Err(ModelError::HybridWeight { weight: "beta", value }) if value == -2.0
    ));
    assert!(matches!(
        HybridWeights::new(0.0, 0.0, 0.0),
        Err(ModelError::HybridWeightsAllZero)
    ));
    let names = ["a", "b", "c"];
    let err = HybridRoles::new(&names, &["x"], &[] as &[&str]).unwrap_err();
    assert!(
        matches!(&err, ModelError::HybridMtu { mtu, problem: HybridMtuProblem::Unknown { role: "synthesised" } } if mtu == "x"),
        "{err:?}"
    );
    let err = HybridRoles::new(&names, &["a"], &["a"]).unwrap_err();
    assert!(
        matches!(&err, ModelError::HybridMtu { mtu, problem: HybridMtuProblem::BothRoles } if mtu == "a"),
        "{err:?}"
    );
    assert!(matches!(
        HybridRoles::new(&names, &[] as &[&str], &[] as &[&str]),
        Err(ModelError::HybridNothingToOptimise)
    ));
}

/// The CEINMS case's inverse-dynamics moments, one column per DOF of `subject` by its name.
fn id_moments(subject: &impulso_model::Subject) -> impulso_core::TimeSeries {
    let id = crate::common::read(crate::common::ceinms("inputs/id.sto"));
    let columns = subject
        .dofs
        .iter()
        .map(|d| id.column(&format!("{d}_moment")).unwrap().to_vec())
        .collect();
    impulso_core::TimeSeries::new(id.time().to_vec(), subject.dofs.clone(), columns).unwrap()
}

#[test]
fn hybrid_trial_equals_stepping_and_tracks_id_better_than_open_loop() {
    use impulso_model::{Model, ModelOptions, Quantity, TendonModel};
    for (tendon, options) in [
        (TendonModel::Rigid, ModelOptions::ceinms_online()),
        (TendonModel::ElasticEquilibrium, ModelOptions::default()),
        (
            TendonModel::ElasticEquilibrium,
            ModelOptions::ceinms_online(),
        ),
    ] {
        let (subject, trial) = crate::ceinms::prepared(tendon);
        // A shorter trial for the elastic tendon (an equilibrium per evaluation).
        let n = if tendon == TendonModel::Rigid {
            trial.len()
        } else {
            150
        };
        let id = id_moments(&subject);
        let mut model = Model::for_trial(&subject, &trial, options).unwrap();
        let names = model.mtu_names().to_vec();
        let synthesised: Vec<&str> = ["glut_max1_r", "iliacus_r", "psoas_r"].to_vec();
        let adjusted: Vec<&str> = ["soleus_r", "tib_ant_r", "vas_lat_r", "rect_fem_r"].to_vec();
        let roles = HybridRoles::new(&names, &synthesised, &adjusted).unwrap();
        let weights = HybridWeights::new(1.0, 2.0, 10.0).unwrap();
        let batch = model
            .simulate_hybrid(&trial, &id, roles.clone(), weights)
            .unwrap();
        let open = model.simulate(&trial).unwrap();
        // Frame by frame: the same numbers, bit for bit.
        let mut run = impulso_model::HybridRun::new(&model, roles, weights).unwrap();
        for j in 0..trial.delay().samples() {
            model.preload(&trial.pre_roll_frame(j)).unwrap();
        }
        let targets = id.resample_at(trial.time()).unwrap();
        let (n_mtus, n_pairs) = (names.len(), trial.geometry().pairs().len());
        let (mut l, mut r, mut e) = (vec![0.0; n_mtus], vec![0.0; n_pairs], vec![0.0; n_mtus]);
        for k in 0..n {
            for m in 0..n_mtus {
                l[m] = trial.geometry().mtu_length(m)[k];
                e[m] = trial.excitation(m)[k];
            }
            for (p, x) in r.iter_mut().enumerate() {
                *x = trial.geometry().moment_arm(p)[k];
            }
            let goal: Vec<f64> = (0..3).map(|d| targets.column_at(d)[k]).collect();
            let frame = model
                .step_hybrid_prescribed(&l, &r, &e, &goal, &mut run)
                .unwrap();
            for d in 0..3 {
                assert_eq!(
                    frame.moments()[d],
                    batch.output.moment(d)[k],
                    "{tendon:?} frame {k}"
                );
            }
            for m in 0..n_mtus {
                let x = frame.get(Quantity::Excitation)[m];
                assert!((0.0..=1.0).contains(&x));
                assert_eq!(x, batch.output.mtu(Quantity::Excitation, m)[k]);
            }
            assert_eq!(run.last().objective, batch.objective[k]);
        }
        if tendon == TendonModel::Rigid {
            for d in 0..3 {
                let rms = |t: &[f64]| {
                    (t.iter()
                        .zip(targets.column_at(d))
                        .map(|(a, b)| (a - b).powi(2))
                        .sum::<f64>()
                        / t.len() as f64)
                        .sqrt()
                };
                let (h, o) = (rms(batch.output.moment(d)), rms(open.moment(d)));
                println!(
                    "{}: RMS vs ID, hybrid {h:.2} N·m, open loop {o:.2} N·m",
                    subject.dofs[d]
                );
                assert!(h < o, "{}: {h} >= {o}", subject.dofs[d]);
            }
            // The MTUs neither synthesised nor adjusted keep the drive's excitation (after the
            // delay) and so their activation.
            let m = names.iter().position(|n| n == "med_gas_r").unwrap();
            let delayed: Vec<f64> = trial.filter_input(m).collect();
            assert_eq!(batch.output.mtu(Quantity::Excitation, m), &delayed[..]);
            assert_eq!(
                batch.output.mtu(Quantity::Activation, m),
                open.mtu(Quantity::Activation, m)
            );
        }
    }
}
