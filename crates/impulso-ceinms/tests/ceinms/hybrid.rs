//! The hybrid (EMG-assisted) run against CEINMS 0.9's own hybrid run
//! (`outputs-modes/hyb_stiff_on_cal/`): at every frame the objective Impulso reaches is at
//! most the one CEINMS's outputs give (its `AdjustedEmgs` and `Torques` against the same ID
//! moments), and the torques track the ID moments at least as well.

use impulso_ceinms::*;
use impulso_core::TimeSeries;
use impulso_model::{
    EmgDrive, HybridRoles, HybridWeights, Model, ModelOptions, PreparedTrial as ModelTrial,
    Quantity, hybrid_objective,
};

use crate::common::{inputs, outputs_mode};

/// The largest error of a number printed with 6 significant digits.
fn printed(x: f64) -> f64 {
    5e-6 * x.abs()
}

/// The shared case, CEINMS's outputs of it, and what the objective needs.
struct Case {
    model: CeinmsModel,
    prepared: ScheduledTrial,
    weights: HybridWeights,
    adjusted: Vec<usize>,
    emgs: TimeSeries,
    torques: TimeSeries,
}

impl Case {
    /// The shared case (only the 11 MTUs with EMG adjusted).
    fn load() -> Self {
        Self::load_from("exec_hyb_stiff_on.xml", "hyb_stiff_on_cal")
    }

    /// The case run with `execution`, against CEINMS's outputs in `outputs-modes/<mode>/`.
    fn load_from(execution: &str, mode: &str) -> Self {
        let subject = read_subject(inputs().join("subject_3dof_calibrated_stiff.xml")).unwrap();
        let generator =
            read_excitation_generator(inputs().join("excitationGenerator.xml")).unwrap();
        let execution = read_execution(inputs().join(execution)).unwrap();
        let trial =
            CeinmsTrial::load_file(inputs().join("trial_3dof.xml"), &subject, &generator).unwrap();
        let model = CeinmsModel::new(&subject, &execution).unwrap();
        let prepared = model.prepare(&trial).unwrap();
        let settings = model.hybrid().unwrap();
        let weights = HybridWeights::new(settings.alpha, settings.beta, settings.gamma).unwrap();
        let adjusted = settings
            .adjusted
            .iter()
            .map(|n| subject.mtu_index(n).unwrap())
            .collect();
        let dir = outputs_mode(mode);
        let read = |f: &str| -> TimeSeries {
            impulso_io::read_storage(dir.join(format!("{f}.sto")))
                .unwrap()
                .series
        };
        Case {
            model,
            prepared,
            weights,
            adjusted,
            emgs: read("AdjustedEmgs"),
            torques: read("Torques"),
        }
    }

    /// The EMG of MTU `m` at frame `k`, as CEINMS sets it (clamped).
    fn emg(&self, m: usize, k: usize) -> f64 {
        self.prepared.excitations[m][self.prepared.pre_roll() + k].clamp(0.0, 1.0)
    }

    /// The objective of frame `k` from torques and excitations.
    fn objective(&self, torque: &dyn Fn(usize) -> f64, e: &dyn Fn(usize) -> f64, k: usize) -> f64 {
        let id = self.prepared.external_torques.as_ref().unwrap();
        hybrid_objective(
            self.weights,
            (0..id.len()).map(|j| torque(j) - id[j][k]),
            (0..self.emgs.n_columns()).map(e),
            self.adjusted.iter().map(|&m| (e(m), self.emg(m, k))),
        )
    }

    /// CEINMS's objective at frame `k` from its outputs, and how far the 6 printed digits of
    /// those outputs can move it.
    fn ceinms(&self, k: usize) -> (f64, f64) {
        let id = self.prepared.external_torques.as_ref().unwrap();
        let w = self.weights;
        let value = self.objective(
            &|j| self.torques.column_at(j)[k],
            &|m| self.emgs.column_at(m)[k],
            k,
        );
        let tolerance = (0..id.len())
            .map(|j| {
                let t = self.torques.column_at(j)[k];
                let d = printed(t);
                w.alpha * (2.0 * (t - id[j][k]).abs() * d + d * d)
            })
            .sum::<f64>()
            + (0..self.emgs.n_columns())
                .map(|m| {
                    let e = self.emgs.column_at(m)[k];
                    w.beta * (2.0 * e * printed(e) + printed(e).powi(2))
                })
                .sum::<f64>()
            + self
                .adjusted
                .iter()
                .map(|&m| w.gamma * printed(self.emgs.column_at(m)[k]))
                .sum::<f64>();
        (value, tolerance)
    }
}

/// The RMS of `torque − id` over the frames.
fn rms_error(torque: &[f64], id: &[f64]) -> f64 {
    (torque
        .iter()
        .zip(id)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / torque.len() as f64)
        .sqrt()
}

/// Worst and mean of `ours − theirs` over the frames, and the frame of the worst.
fn differences(ours: &[f64], theirs: &[f64]) -> (f64, f64, usize) {
    let mut worst = (f64::NEG_INFINITY, 0);
    for (k, (o, t)) in ours.iter().zip(theirs).enumerate() {
        if o - t > worst.0 {
            worst = (o - t, k);
        }
    }
    let mean = ours.iter().zip(theirs).map(|(o, t)| o - t).sum::<f64>() / ours.len() as f64;
    (worst.0, mean, worst.1)
}

#[test]
fn hybrid_objective_at_most_ceinms_at_every_frame_from_the_same_state() {
    at_most_ceinms_from_the_same_state(&Case::load(), STIFF);
}

/// CEINMS's run with the 23 MTUs without EMG synthesised (`hyb_synth_stiff_on_cal/`, made with
/// CEINMS 0.9 built here): the same per-frame comparison, and the tracking of both runs.
#[test]
fn hybrid_with_synthesised_mtus_at_most_ceinms_at_every_frame_from_the_same_state() {
    let case = Case::load_from("exec_hyb_synth_stiff_on.xml", "hyb_synth_stiff_on_cal");
    assert_eq!(case.model.hybrid().unwrap().synthesised.len(), 23);
    at_most_ceinms_from_the_same_state(&case, STIFF);
    better_than_ceinms_on_its_own_trajectory(&case, "synthesised");
}

/// Runs the case on its own trajectory: its mean objective below CEINMS's and its torques
/// tracking the ID moments better than CEINMS's at every DOF.
fn better_than_ceinms_on_its_own_trajectory(case: &Case, label: &str) {
    let started = std::time::Instant::now();
    let run = case.model.run(&case.prepared).unwrap();
    let elapsed = started.elapsed();
    let hybrid = run.hybrid.as_ref().unwrap();
    let n = run.time.len();
    let ceinms: Vec<f64> = (0..n).map(|k| case.ceinms(k).0).collect();
    let (worst, mean, at) = differences(&hybrid.objective, &ceinms);
    println!(
        "{label}, own trajectory ({:.2} ms per frame, wall): objective Impulso − CEINMS: worst \
         {worst:.4e} (frame {at}), mean {mean:.4e}; CEINMS mean objective {:.4}",
        elapsed.as_secs_f64() * 1e3 / n as f64,
        ceinms.iter().sum::<f64>() / n as f64
    );
    let id = case.prepared.external_torques.as_ref().unwrap();
    for (j, dof) in run.dof_names.iter().enumerate() {
        let rms = |t: &[f64]| rms_error(t, &id[j]);
        let (ours, theirs) = (rms(&run.torques[j]), rms(case.torques.column_at(j)));
        println!(
            "{label}, {dof}: torque RMS error vs ID, Impulso {ours:.4} N·m, CEINMS {theirs:.4} N·m"
        );
        assert!(ours < theirs, "{dof}: Impulso {ours} vs CEINMS {theirs}");
    }
    assert!(
        mean < 0.0,
        "mean objective above CEINMS's on its own trajectory: {mean}"
    );
}

/// CEINMS's hybrid run with the equilibrium-elastic tendon (`hyb_eq_on_cal/`, made with CEINMS
/// 0.9 built here): the same per-frame comparison from the same state.
#[test]
fn hybrid_elastic_against_ceinms_from_the_same_state() {
    let case = Case::load_from("exec_hyb_eq_on.xml", "hyb_eq_on_cal");
    // Not to print precision: following CEINMS's printed excitations, the torques differ by
    // up to 0.06 N·m (2 % at an ankle frame, 0.005 N·m at the hip): CEINMS's bisection
    // (`ElasticTendon_BiSec::computeMuscleForce`) adds the trial length to its 4-point trace
    // only when the time advances, so within a frame re-solved many times its first
    // evaluation (Brent's f(0.2 l_opt)) takes its velocity from the previous solve's length
    // and the solve ends elsewhere within its 1e-6 m, which the 15-point spline's slope
    // amplifies; Impulso does not reproduce that; and 9 of the 1000 frames end above CEINMS's
    // objective from its printed outputs (0.21 at frame 468 the largest), every one of them that
    // state difference: scored in Impulso's replay of CEINMS's state, CEINMS's own excitations
    // are never below Impulso's minimum. (Before the solver's single-MTU escapes, frames 6 and 7
    // were local minima, 8.8 above: CEINMS raises five MTUs well above their EMG at once there,
    // e.g. 0.009 → 0.26, which no descent from the EMG or the previous frame crossed.)
    let same_state = SameState {
        torque: (2.5e-2, 6e-2),
        frames_above: 9,
        frames_above_replay: 0,
    };
    at_most_ceinms_from_the_same_state(&case, same_state);
    better_than_ceinms_on_its_own_trajectory(&case, "elastic");
}

/// How close the same-state comparison must come: the torques reproduced from CEINMS's
/// excitations within `rel |τ| + abs`, at most `frames_above` frames whose minimum is above
/// CEINMS's objective (beyond its printed precision), and at most `frames_above_replay` frames
/// whose minimum is above the objective of CEINMS's excitations in Impulso's replay of its state.
#[derive(Clone, Copy)]
struct SameState {
    torque: (f64, f64),
    frames_above: usize,
    frames_above_replay: usize,
}

/// The stiff cases: CEINMS's torques to 1e-4, no frame above CEINMS.
const STIFF: SameState = SameState {
    torque: (1e-4, 1e-4),
    frames_above: 0,
    frames_above_replay: 0,
};

/// Runs Impulso from CEINMS's own state at every frame (following CEINMS's excitations) and
/// asserts each frame's minimum is at most CEINMS's objective, within its printed precision
/// (but for `bounds.frames_above` frames).
fn at_most_ceinms_from_the_same_state(case: &Case, bounds: SameState) {
    let n = case.prepared.frames();
    assert_eq!(case.emgs.len(), n);
    let along: Vec<Vec<f64>> = (0..case.emgs.n_columns())
        .map(|m| case.emgs.column_at(m).to_vec())
        .collect();
    let run = case.model.run_hybrid_along(&case.prepared, &along).unwrap();
    let hybrid = run.hybrid.as_ref().unwrap();
    // Following CEINMS's excitations reproduces CEINMS's torques (the same state).
    for j in 0..run.dof_names.len() {
        for k in 0..n {
            let (o, r) = (run.torques[j][k], case.torques.column_at(j)[k]);
            assert!(
                (o - r).abs() <= bounds.torque.0 * r.abs() + bounds.torque.1,
                "{} frame {k}: {o} vs {r}",
                run.dof_names[j]
            );
        }
    }
    let ceinms: Vec<f64> = (0..n).map(|k| case.ceinms(k).0).collect();
    let above: Vec<String> = (0..n)
        .filter_map(|k| {
            let (value, tolerance) = case.ceinms(k);
            (hybrid.objective[k] > value + tolerance).then(|| {
                format!(
                    "frame {k} (t = {}): Impulso {} > CEINMS {value} (+{tolerance})",
                    run.time[k], hybrid.objective[k]
                )
            })
        })
        .collect();
    println!("{} frames above CEINMS", above.len());
    // The comparison without the printed state: CEINMS's own excitations are a candidate of
    // the very frame Impulso minimised (the state both start from is Impulso's replay of
    // CEINMS's), so its minimum must not be above their objective in Impulso's model.
    let above_replay: Vec<String> = (0..n)
        .filter_map(|k| {
            let theirs = case.objective(&|j| run.torques[j][k], &|m| along[m][k], k);
            (hybrid.objective[k] > theirs + 1e-9 * theirs.max(1.0)).then(|| {
                format!(
                    "frame {k}: Impulso {} > CEINMS's excitations {theirs}",
                    hybrid.objective[k]
                )
            })
        })
        .collect();
    println!(
        "{} frames above CEINMS's excitations in the same model state: {}",
        above_replay.len(),
        above_replay.join("; ")
    );
    assert!(
        above_replay.len() <= bounds.frames_above_replay,
        "{} frames above CEINMS's excitations in the same model state:\n{}",
        above_replay.len(),
        above_replay.join("\n")
    );
    assert!(
        above.len() <= bounds.frames_above,
        "{} frames above CEINMS:\n{}",
        above.len(),
        above.join("\n")
    );
    let (worst, mean, at) = differences(&hybrid.objective, &ceinms);
    println!(
        "same state: objective Impulso − CEINMS over {n} frames: worst {worst:.4e} (frame {at}), \
         mean {mean:.4e}; CEINMS mean objective {:.4}; {:.0} force evaluations per frame",
        ceinms.iter().sum::<f64>() / n as f64,
        hybrid.evaluations as f64 / n as f64
    );
}

#[test]
fn hybrid_run_on_its_own_trajectory() {
    let case = Case::load();
    let run = case.model.run(&case.prepared).unwrap();
    let hybrid = run.hybrid.as_ref().unwrap();
    let n = run.time.len();
    let id = case.prepared.external_torques.as_ref().unwrap();
    for k in 0..n {
        assert!(
            (case.emgs.time()[k] - run.time[k]).abs() < 1e-9,
            "frame {k}: time"
        );
        // What Impulso reports is the objective of what it wrote.
        let ours = case.objective(&|j| run.torques[j][k], &|m| hybrid.excitations[m][k], k);
        assert!(
            (ours - hybrid.objective[k]).abs() <= 1e-9 * ours.max(1.0),
            "frame {k}: reported {} vs recomputed {ours}",
            hybrid.objective[k]
        );
        assert!(hybrid.objective[k] <= hybrid.start_objective[k]);
    }
    let ceinms: Vec<f64> = (0..n).map(|k| case.ceinms(k).0).collect();
    let (worst, mean, at) = differences(&hybrid.objective, &ceinms);
    let worse = hybrid
        .objective
        .iter()
        .zip(&ceinms)
        .filter(|(o, c)| o > c)
        .count();
    println!(
        "own trajectory: objective Impulso − CEINMS: worst {worst:.4e} (frame {at}), mean \
         {mean:.4e}, {worse} of {n} frames above CEINMS"
    );
    assert_eq!(
        run.dof_names,
        ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]
    );
    let mut rms_ratio = Vec::new();
    for (j, dof) in run.dof_names.iter().enumerate() {
        let rms = |t: &[f64]| rms_error(t, &id[j]);
        let (ours, theirs) = (rms(&run.torques[j]), rms(case.torques.column_at(j)));
        println!("{dof}: torque RMS error vs ID, Impulso {ours:.4} N·m, CEINMS {theirs:.4} N·m");
        rms_ratio.push(ours / theirs);
    }
    // Hip and knee track better. The ankle does not (50.76 against 49.63 N·m): each frame's
    // minimum is myopic (the activation filter carries a frame's excitation into the next
    // ones), and at push-off and early swing the exact minimum drives the soleus and tibialis
    // anterior harder than CEINMS's annealing does, which later frames pay for (docs/ceinms.md).
    assert!(rms_ratio[0] < 1.0 && rms_ratio[1] < 1.0, "{rms_ratio:?}");
    // The MTUs neither synthesised nor adjusted keep their EMG, in both runs.
    for m in (0..run.mtu_names.len()).filter(|m| !case.adjusted.contains(m)) {
        for k in 0..n {
            assert_eq!(
                hybrid.excitations[m][k],
                case.emg(m, k),
                "{}",
                run.mtu_names[m]
            );
            assert_eq!(
                case.emgs.column_at(m)[k],
                case.emg(m, k),
                "{}",
                run.mtu_names[m]
            );
        }
    }
}

#[test]
fn hybrid_run_writes_ceinms_files_and_names_bad_mtus() {
    let subject = read_subject(inputs().join("subject_3dof_calibrated_stiff.xml")).unwrap();
    let mut execution = read_execution(inputs().join("exec_hyb_stiff_on.xml")).unwrap();
    let ModelType::Hybrid(settings) = &mut execution.model_type else {
        panic!("exec_hyb_stiff_on.xml is hybrid");
    };
    settings.synthesised.push("soleus_r".into());
    let err = CeinmsModel::new(&subject, &execution)
        .unwrap_err()
        .to_string();
    assert!(err.contains("soleus_r") && err.contains("both"), "{err}");
    let ModelType::Hybrid(settings) = &mut execution.model_type else {
        unreachable!()
    };
    settings.synthesised = vec!["no_such_mtu".into()];
    let err = CeinmsModel::new(&subject, &execution)
        .unwrap_err()
        .to_string();
    assert!(err.contains("no_such_mtu"), "{err}");
}

#[test]
fn impulso_model_hybrid_on_converted_files_matches_the_ceinms_hybrid_run() {
    let case = Case::load();
    let ceinms = case.model.run(&case.prepared).unwrap();
    let subject = read_subject(inputs().join("subject_3dof_calibrated_stiff.xml")).unwrap();
    let generator = read_excitation_generator(inputs().join("excitationGenerator.xml")).unwrap();
    let trial =
        CeinmsTrial::load_file(inputs().join("trial_3dof.xml"), &subject, &generator).unwrap();
    let converted = to_model_subject(&subject, impulso_model::TendonModel::Rigid).unwrap();
    let s = &converted.subject;
    let geometry = trial.geometry(s).unwrap();
    let mut drive =
        EmgDrive::new(s, trial.input_signals.clone(), &generator.emg_mapping()).unwrap();
    let prepared = ModelTrial::new(s, geometry, &mut drive).unwrap();
    let model = Model::for_trial(s, &prepared, ModelOptions::ceinms_online()).unwrap();
    let id = TimeSeries::new(
        case.prepared.time.clone(),
        s.dofs.clone(),
        case.prepared.external_torques.clone().unwrap(),
    )
    .unwrap();
    let settings = case.model.hybrid().unwrap();
    let roles =
        HybridRoles::new(model.mtu_names(), &settings.synthesised, &settings.adjusted).unwrap();
    let out = model
        .simulate_hybrid(&prepared, &id, roles, case.weights)
        .unwrap();
    let hybrid = ceinms.hybrid.as_ref().unwrap();
    let (mut objective, mut torque, mut excitation) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..prepared.len() {
        objective = objective
            .max((out.objective[k] - hybrid.objective[k]).abs() / hybrid.objective[k].max(1.0));
        for d in 0..3 {
            let (a, b) = (out.output.moment(d)[k], ceinms.torques[d][k]);
            torque = torque.max((a - b).abs() / b.abs().max(1.0));
        }
        for m in 0..s.mtus.len() {
            let (a, b) = (
                out.output.mtu(Quantity::Excitation, m)[k],
                hybrid.excitations[m][k],
            );
            excitation = excitation.max((a - b).abs());
        }
    }
    println!(
        "impulso-model hybrid vs CeinmsModel hybrid, worst: objective {objective:.1e} (relative), \
         torque {torque:.1e} (relative), excitation {excitation:.1e}"
    );
    // Both solve the same frames; the sums run in other orders, and the solver stops where a
    // finite-difference step no longer decreases the objective.
    assert!(objective < 1e-5 && torque < 1e-4 && excitation < 1e-3);
}
