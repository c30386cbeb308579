//! CEINMS files converted for `impulso-model`: the general model, run on them, computes what
//! `CeinmsModel` computes (and so what CEINMS computes) for the stiff tendon.

use impulso_ceinms::*;
use impulso_model::{EmgDrive, Model, ModelOptions, PreparedTrial, Quantity, Tendon};

use crate::common::{ceinms_rt, inputs};
use crate::reproduce::run;

#[test]
fn impulso_model_on_converted_files_matches_the_ceinms_run() {
    let ceinms = run("subject_3dof.xml", "trial_3dof.xml", "exec_stiff.xml");
    let subject = read_subject(inputs().join("subject_3dof.xml")).unwrap();
    let generator = read_excitation_generator(inputs().join("excitationGenerator.xml")).unwrap();
    let trial =
        CeinmsTrial::load_file(inputs().join("trial_3dof.xml"), &subject, &generator).unwrap();
    let converted = to_model_subject(&subject, Tendon::Rigid).unwrap();
    assert!(converted.notes.is_empty(), "{:?}", converted.notes);
    let s = &converted.subject;
    assert_eq!(s.strength_groups.len(), 11);
    let geometry = trial.geometry(s).unwrap();
    let mut drive =
        EmgDrive::new(s, trial.input_signals.clone(), &generator.emg_mapping()).unwrap();
    let prepared = PreparedTrial::new(s, geometry, &mut drive).unwrap();
    let model = Model::for_trial(
        s,
        &prepared,
        ModelOptions::ceinms_offline(impulso_hill::TendonModel::Rigid),
    )
    .unwrap();
    let out = model.simulate(&prepared).unwrap();
    let close = |what: &str, a: &[f64], b: &[f64]| {
        assert_eq!(a.len(), b.len());
        for (k, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(
                (x - y).abs() <= 1e-10 * y.abs().max(1.0),
                "{what} frame {k}: {x} vs {y}"
            );
        }
    };
    for (m, name) in ceinms.mtu_names.iter().enumerate() {
        let t = &ceinms.traces[m];
        close(
            &format!("activation {name}"),
            out.mtu(Quantity::Activation, m),
            &t.activation,
        );
        close(
            &format!("fibre length {name}"),
            out.mtu(Quantity::FiberLength, m),
            &t.fiber_length,
        );
        close(
            &format!("force {name}"),
            out.mtu(Quantity::Force, m),
            &t.force,
        );
    }
    for d in 0..ceinms.dof_names.len() {
        close(
            &format!("torque {}", ceinms.dof_names[d]),
            out.moment(d),
            &ceinms.torques[d],
        );
    }
}

#[test]
fn ceinms_rt_subjects_convert() {
    let s = read_subject(ceinms_rt().join("subjectCalibrated.xml")).unwrap();
    let converted = to_model_subject(&s, Tendon::Rigid).unwrap();
    assert_eq!(converted.subject.mtus.len(), 11);
    assert_eq!(converted.subject.electromechanical_delay, 0.0);
    let soleus = converted
        .subject
        .mtus
        .iter()
        .find(|m| m.name == "soleus_r")
        .unwrap();
    assert_eq!(soleus.dofs, ["ankle_angle_r"]);
    assert_eq!(soleus.damping, 0.5);
    // Shape factors above 0 are noted and taken as linear.
    assert!(
        converted.notes.iter().any(|n| n.contains("shape factor")),
        "{:?}",
        converted.notes
    );
    let mapping = channel_mapping(&s.spanning_only());
    let vas_int = mapping.mtus.iter().find(|m| m.mtu == "vas_int_r").unwrap();
    assert_eq!(vas_int.channels.len(), 2);
    assert!(vas_int.channels.iter().all(|c| c.weight == 0.5));
    assert_eq!(mapping.mtus.len(), 11);
}
