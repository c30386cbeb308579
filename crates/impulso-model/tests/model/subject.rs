//! Subject files: readable JSON that round-trips exactly; validation on load with errors that
//! name the MTU, the DOF and the field.

use impulso_core::TimeSeries;
use impulso_model::{
    ActivationParameters, EmgDrive, EmgMapping, Model, ModelError, ModelOptions, MtuPart,
    PreparedTrial, Quantity, Subject, TendonModel, TrialGeometry,
};

use crate::common::{fixtures, synthetic_subject, walk36};

fn json() -> String {
    synthetic_subject(TendonModel::ElasticEquilibrium)
        .to_json()
        .unwrap()
}

/// The error of loading the synthetic subject with `edit` applied to its JSON value.
fn typed_error_after(edit: impl FnOnce(&mut serde_json::Value)) -> ModelError {
    let mut v: serde_json::Value = serde_json::from_str(&json()).unwrap();
    edit(&mut v);
    Subject::from_json(&v.to_string()).unwrap_err()
}

/// Its message.
fn error_after(edit: impl FnOnce(&mut serde_json::Value)) -> String {
    typed_error_after(edit).to_string()
}

fn soleus(v: &mut serde_json::Value) -> &mut serde_json::Value {
    &mut v["mtus"][0]
}

#[test]
fn subject_files_are_readable_and_round_trip_exactly() {
    let s = synthetic_subject(TendonModel::ElasticEquilibrium);
    let text = s.to_json().unwrap();
    let back = Subject::from_json(&text).unwrap();
    assert_eq!(back.to_json().unwrap(), text);
    assert_eq!(back.mtus, s.mtus);
    // Named fields, one per line, in a sensible order; MTUs by name.
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[1].trim(), r#""format": "impulso-subject","#);
    for field in [
        r#""name": "soleus_r","#,
        r#""short_name": "sol","#,
        r#""dofs": ["ankle_angle_r"],"#,
        r#""max_isometric_force": 3549.0,"#,
        r#""tendon_slack_length": 0.25,"#,
        r#""activation": {"c1": -0.5, "c2": -0.5, "shape_factor": -0.5}"#,
        r#""tendon": "elastic_equilibrium","#,
    ] {
        assert!(
            lines.iter().any(|l| l.trim() == field),
            "{field} in\n{text}"
        );
    }
    assert!(text.find("\"mtus\"").unwrap() < text.find("\"kinematics\"").unwrap());
    // Every line is short except none: the coefficients are wrapped.
    if let Some(l) = lines.iter().find(|l| l.len() > 100) {
        panic!("long line: {l}");
    }
    // Curves default to CEINMS's when left out, groups to none.
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let o = v.as_object_mut().unwrap();
    o.remove("curves");
    o.remove("strength_groups");
    o.remove("format");
    o.remove("version");
    let s2 = Subject::from_json(&v.to_string()).unwrap();
    assert_eq!(s2.curves, s.curves);
    assert!(s2.strength_groups.is_empty());
    // Serde embedding works too.
    let embedded: Subject = serde_json::from_str(&text).unwrap();
    assert_eq!(embedded.mtus.len(), 4);
}

#[test]
fn invalid_subjects_are_refused_naming_mtu_dof_and_field() {
    let cases: Vec<(String, &[&str])> = vec![
        (
            error_after(|v| soleus(v)["dofs"] = serde_json::json!(["ankle_r"])),
            &["MTU 'soleus_r'", "field 'dofs'", "unknown DOF 'ankle_r'"],
        ),
        (
            error_after(|v| {
                soleus(v)
                    .as_object_mut()
                    .unwrap()
                    .remove("tendon_slack_length");
            }),
            &["MTU 'soleus_r'", "missing field `tendon_slack_length`"],
        ),
        (
            error_after(|v| soleus(v)["pennation_angle_at_optimal"] = serde_json::json!(2.0)),
            &[
                "MTU 'soleus_r'",
                "pennation_angle_at_optimal = 2",
                "[0, pi/2)",
            ],
        ),
        (
            error_after(|v| soleus(v)["tendon_slack_lenght"] = serde_json::json!(0.2)),
            &["MTU 'soleus_r'", "unknown field `tendon_slack_lenght`"],
        ),
        (
            error_after(|v| soleus(v)["activation"]["shape_factor"] = serde_json::json!(0.1)),
            &["MTU 'soleus_r'", "shape_factor = 0.1", "(-3, 0]"],
        ),
        (
            error_after(|v| v["mtus"][1]["max_isometric_force"] = serde_json::json!(-3.0)),
            &["MTU 'tib_ant_r'", "max_isometric_force"],
        ),
        (
            error_after(|v| v["strength_groups"][0]["mtus"] = serde_json::json!(["vasint"])),
            &["strength group", "unknown MTU 'vasint'"],
        ),
        (
            error_after(|v| {
                v["strength_groups"]
                    .as_array_mut()
                    .unwrap()
                    .push(serde_json::json!({"name": "extra", "mtus": ["sol"]}))
            }),
            &[
                "strength group 'extra'",
                "'sol' is already in strength group",
            ],
        ),
        (
            error_after(|v| {
                v["strength_groups"] =
                    serde_json::json!([{"name": "calf", "mtus": ["sol", "gasmed"]}]);
                v["mtus"][2]["strength"] = serde_json::json!(1.5);
            }),
            &["strength group 'calf'", "'sol' has 1", "'gasmed' has 1.5"],
        ),
        (
            // The gastrocnemius' spline depends on the knee, a subject DOF.
            error_after(|v| v["mtus"][2]["dofs"] = serde_json::json!(["ankle_angle_r"])),
            &[
                "MTU 'med_gas_r', kinematics",
                "depends on DOF 'knee_angle_r'",
            ],
        ),
        (
            error_after(|v| {
                v["mtus"][0]["dofs"] = serde_json::json!(["ankle_angle_r", "knee_angle_r"])
            }),
            &["MTU 'soleus_r', kinematics", "spans DOF 'knee_angle_r'"],
        ),
        (
            error_after(|v| {
                v["mtus"][3]["name"] = serde_json::json!("vas_med_r");
                v["mtus"][3]["short_name"] = serde_json::json!("vasmed");
                v["strength_groups"] = serde_json::json!([]);
            }),
            &["MTU 'vas_med_r', kinematics", "no spline"],
        ),
        (
            error_after(|v| v["dofs"] = serde_json::json!(["knee_angle_r", "knee_angle_r"])),
            &["'dofs'", "listed twice"],
        ),
        (
            error_after(|v| v["electromechanical_delay"] = serde_json::json!(-0.01)),
            &["electromechanical_delay", "-0.01"],
        ),
        (
            error_after(|v| v["tendon"] = serde_json::json!("stiff")),
            &["unknown variant `stiff`", "rigid", "elastic_equilibrium"],
        ),
        (
            error_after(|v| v["curves"]["force_velocity"]["y"] = serde_json::json!([0.0, 1.0])),
            &["forceVelocity"],
        ),
    ];
    for (message, needles) in cases {
        for needle in needles {
            assert!(message.contains(needle), "'{needle}' not in: {message}");
        }
    }
    let syntax = Subject::from_json("{\n  \"name\": \"x\",\n  \"dofs\": [,]\n}").unwrap_err();
    assert!(syntax.to_string().contains("line 3"), "{syntax}");
}

/// The subject files of `fixtures/subjects/v0/`, as `impulso subject new` and `impulso
/// calibrate` wrote them before the stage crates had serde (commit d9f1222).
fn v0(name: &str) -> String {
    std::fs::read_to_string(fixtures().join("subjects/v0").join(name)).unwrap()
}

/// 2 s of walk36's angles and a made-up excitation of every MTU, through `subject`.
fn walk36_outputs(subject: &Subject) -> impulso_model::TrialOutput {
    let walk = walk36();
    let angles = walk.angles.slice(0, 200);
    let time = angles.time().to_vec();
    let names: Vec<String> = subject.mtus.iter().map(|m| m.name.clone()).collect();
    let columns = (0..names.len())
        .map(|m| {
            let phase = m as f64;
            time.iter()
                .map(|t| 0.05 + 0.3 * (3.0 * t + phase).sin().powi(2))
                .collect()
        })
        .collect();
    let emg = TimeSeries::new(time, names, columns).unwrap();
    let geometry = TrialGeometry::from_angles(subject, &angles).unwrap();
    let mapping = EmgMapping::by_name(subject, emg.names()).unwrap();
    let mut drive = EmgDrive::new(subject, emg, &mapping).unwrap();
    let trial = PreparedTrial::new(subject, geometry, &mut drive).unwrap();
    Model::for_trial(subject, &trial, ModelOptions::default())
        .unwrap()
        .simulate(&trial)
        .unwrap()
}

#[test]
fn subject_files_of_earlier_builds_load_and_write_back_byte_for_byte() {
    for name in ["gait2392_subject_new.json", "ceinmsrt_calibrated.json"] {
        let text = v0(name);
        let subject = Subject::from_json(&text).unwrap();
        // The layout is unchanged: the same text, number for number.
        assert_eq!(subject.to_json().unwrap(), text, "{name}");
        let reread = Subject::from_json(&subject.to_json().unwrap()).unwrap();
        assert_eq!(reread.mtus, subject.mtus, "{name}");
        let (a, b) = (walk36_outputs(&subject), walk36_outputs(&reread));
        for m in 0..subject.mtus.len() {
            assert_eq!(
                a.mtu(Quantity::Force, m),
                b.mtu(Quantity::Force, m),
                "{name}"
            );
        }
        for d in 0..subject.dofs.len() {
            assert_eq!(a.moment(d), b.moment(d), "{name}");
        }
    }
    // The values are the file's (and, for `subject new`, the .osim's: gait2392's soleus).
    let new = Subject::from_json(&v0("gait2392_subject_new.json")).unwrap();
    let soleus = &new.mtus[new.mtu_index("soleus_r").unwrap()];
    assert_eq!(
        (soleus.max_isometric_force, soleus.optimal_fiber_length),
        (3549.0, 0.05)
    );
    assert_eq!((soleus.tendon_slack_length, soleus.damping), (0.25, 0.1));
    assert_eq!(new.tendon, TendonModel::ElasticEquilibrium);
    let calibrated = Subject::from_json(&v0("ceinmsrt_calibrated.json")).unwrap();
    let semimem = &calibrated.mtus[calibrated.mtu_index("semimem_r").unwrap()];
    assert_eq!(semimem.strength, 0.9214357266821733);
    assert_eq!(
        semimem.activation,
        ActivationParameters::new(
            -0.9467000793153277,
            -0.4525032242054147,
            -1.1988371424340725
        )
    );
    assert_eq!(calibrated.tendon, TendonModel::Rigid);
}

#[test]
fn a_caller_can_match_the_mtu_dof_group_and_field_of_an_error() {
    let e = typed_error_after(|v| soleus(v)["dofs"] = serde_json::json!(["ankle_r"]));
    assert!(
        matches!(&e, ModelError::Mtu { mtu, part: MtuPart::Field("dofs"), .. } if mtu == "soleus_r"),
        "{e:?}"
    );
    let e = typed_error_after(|v| v["mtus"][2]["dofs"] = serde_json::json!(["ankle_angle_r"]));
    assert!(
        matches!(&e, ModelError::Mtu { mtu, part: MtuPart::Kinematics, .. } if mtu == "med_gas_r"),
        "{e:?}"
    );
    let e = typed_error_after(|v| v["strength_groups"][0]["mtus"] = serde_json::json!(["vasint"]));
    assert!(
        matches!(&e, ModelError::StrengthGroup { group, .. } if *group == v_group()),
        "{e:?}"
    );
    let e = typed_error_after(|v| v["electromechanical_delay"] = serde_json::json!(2.0));
    assert!(
        matches!(
            &e,
            ModelError::SubjectField {
                field: "electromechanical_delay",
                ..
            }
        ),
        "{e:?}"
    );
    let e = typed_error_after(|v| v["version"] = serde_json::json!(7));
    assert!(
        matches!(
            &e,
            ModelError::SubjectFile {
                field: "version",
                ..
            }
        ),
        "{e:?}"
    );
    // A Hill parameter out of range is the stage's own error, naming the MTU and the field.
    let e = typed_error_after(|v| v["mtus"][1]["max_isometric_force"] = serde_json::json!(-3.0));
    assert!(
        matches!(
            &e,
            ModelError::Hill(impulso_hill::HillError::InvalidParameter { mtu, field: "max_isometric_force", .. })
                if mtu == "tib_ant_r"
        ),
        "{e:?}"
    );
}

/// The name of the synthetic subject's first strength group.
fn v_group() -> String {
    synthetic_subject(TendonModel::ElasticEquilibrium).strength_groups[0]
        .name
        .clone()
}

#[test]
fn replacing_the_parameters_of_an_mtu_the_model_lacks_is_an_error() {
    let subject = synthetic_subject(TendonModel::Rigid);
    let mut model = Model::new(&subject, 100.0, ModelOptions::default()).unwrap();
    let n = subject.mtus.len();
    let e = model
        .set_mtu_parameters(n, subject.hill_parameters(0), subject.mtus[0].activation)
        .unwrap_err();
    assert_eq!(e.to_string(), format!("MTU #{n}: the model has {n} MTUs"));
    assert!(
        model
            .set_mtu_parameters(0, subject.hill_parameters(0), subject.mtus[0].activation)
            .is_ok()
    );
}
