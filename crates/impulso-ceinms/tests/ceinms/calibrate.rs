//! CEINMS calibrations on impulso-calibration: the starting objective is CEINMS's, and the
//! calibrated subject, written in CEINMS's format, read back and run, gives the objective the
//! annealer reported.

use impulso_calibration::{Calibration as Annealing, RunControl};
use impulso_ceinms::*;

use crate::common::fixtures;

#[test]
fn a_short_calibration_round_trips_through_the_subject_file() {
    let dir = fixtures().join("ceinms");
    let setup = read_calibration_setup(dir.join("ceinmsCalibrationSetup_stiff.xml")).unwrap();
    let subject = read_subject(&setup.subject).unwrap();
    let generator = read_excitation_generator(&setup.excitation_generator).unwrap();
    let mut calibration = read_calibration(&setup.calibration).unwrap();
    // A short anneal: one cycle per temperature, two temperatures.
    calibration.annealing.ns = 1;
    calibration.annealing.nt = 1;
    calibration.annealing.max_no_eval = 200;
    let prepared = prepare_calibration(
        &subject,
        &generator,
        &calibration,
        0,
        CalibrationSolver::Ceinms,
    )
    .unwrap();
    let layout = prepared.layout.clone();
    assert_eq!(layout.len(), 147);
    let settings = calibration_settings(&calibration.annealing, layout.len(), 7);
    assert_eq!(settings.anneal.max_evaluations, 1 + 2 * 147);
    let mut annealing = Annealing::new(layout.clone(), prepared.trials, settings).unwrap();
    let initial = annealing.evaluate(&layout.start()).unwrap();
    assert!(
        (initial - 117.841).abs() < 1e-3,
        "starting objective {initial}"
    );
    let outcome = annealing.run(&mut RunControl::new()).unwrap();
    assert!(outcome.best_value < initial);

    let calibrated =
        calibrated_subject(&subject, &layout, &outcome.best, "start.xml", &["s".into()]);
    let text = format_subject(&calibrated);
    let back = parse_subject(&text, "calibrated.xml").unwrap();
    assert_eq!(back, calibrated);
    let trial = CeinmsTrial::load_file(&calibration.trials[0], &back, &generator).unwrap();
    let model = CeinmsModel::with_tendon(&back, CeinmsTendon::Stiff).unwrap();
    let prepared = model.prepare(&trial).unwrap();
    let run = model.run(&prepared).unwrap();
    let objective =
        TorqueErrorObjective::new(&model, &prepared, &calibration.steps[0].dofs).unwrap();
    let f = objective.evaluate(&run.torques, run.total_penalty());
    assert!(
        (f - outcome.best_value).abs() <= 1e-9 * f,
        "the calibrated subject gives {f}, the annealer reported {}",
        outcome.best_value
    );
}

#[test]
fn ceinms_counts_whole_temperatures() {
    let settings = AnnealingSettings {
        no_epsilon: 4,
        rt: 0.1,
        t: 20.0,
        ns: 10,
        nt: 2,
        epsilon: 1e-5,
        max_no_eval: 20_000,
    };
    // PEERS.md: 20 581 evaluations for 147 parameters.
    assert_eq!(ceinms_budget(&settings, 147), 20_581);
}

/// Newton's solver gives CEINMS's starting objective too (PEERS.md: 101.2 elastic, printed to
/// one decimal), not the same number as Brent's (the fibre lengths differ within the
/// tolerance), and the same number with a stiff tendon, which has no equilibrium to solve.
#[test]
fn newton_s_solver_starts_from_ceinms_s_objective() {
    let dir = fixtures().join("ceinms");
    let start = |setup: &str, solver: CalibrationSolver| {
        let setup = read_calibration_setup(dir.join(setup)).unwrap();
        let subject = read_subject(&setup.subject).unwrap();
        let generator = read_excitation_generator(&setup.excitation_generator).unwrap();
        let calibration = read_calibration(&setup.calibration).unwrap();
        let prepared = prepare_calibration(&subject, &generator, &calibration, 0, solver).unwrap();
        let layout = prepared.layout.clone();
        let settings = calibration_settings(&calibration.annealing, layout.len(), 1);
        Annealing::new(layout.clone(), prepared.trials, settings)
            .unwrap()
            .evaluate(&layout.start())
            .unwrap()
    };
    let brent = start("ceinmsCalibrationSetup_eq.xml", CalibrationSolver::Ceinms);
    let newton = start("ceinmsCalibrationSetup_eq.xml", CalibrationSolver::Newton);
    assert!(
        (newton - 101.2).abs() < 0.05,
        "Newton's starting objective {newton}"
    );
    assert!(newton != brent, "both solvers gave {brent}");
    let stiff = |solver| start("ceinmsCalibrationSetup_stiff.xml", solver);
    assert_eq!(
        stiff(CalibrationSolver::Ceinms),
        stiff(CalibrationSolver::Newton)
    );
}
