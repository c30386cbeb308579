//! Calibration files (`calibration.xsd`) and CEINMS's setup files (`ceinmsSetup.xsd`,
//! `ceinmsCalibrationSetup.xsd`).
//!
//! A calibration file gives the annealing settings, the model (as in an execution file), the
//! calibration steps (DOFs, objective, parameter set) and the trials. A parameter is one of
//! CEINMS's twelve (`c1`, `c2`, `shapeFactor`, `optimalFibreLength`, `pennationAngle`,
//! `tendonSlackLength`, `maxContractionVelocity`, `maxIsometricForce`, `strengthCoefficient`,
//! `emDelay`, `damping`, `percentageChange`; names compared without case), assigned per MTU
//! (`<single/>`: one value for each MTU of the calibrated DOFs), globally (`<global/>`) or per
//! muscle group (`<muscleGroups>`), with an absolute range or one relative to the subject's
//! value. CEINMS orders the parameter vector by parameter kind in the order above (its
//! `ParametersInterpreter` keeps them in a map keyed by that enumeration), then by MTU or group.

use std::path::{Path, PathBuf};

use crate::error::Result;
use crate::execution::{
    ActivationModel, CeinmsTendon, ModelType, nms_model_from_xml, write_nms_model,
};
use crate::xml::{Element, XmlWriter, parse_xml, read_xml_file};

/// CEINMS's calibratable parameters, in the order of its parameter vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ParameterKind {
    /// Activation filter coefficient C1.
    C1,
    /// Activation filter coefficient C2.
    C2,
    /// Activation shape factor A.
    ShapeFactor,
    /// Optimal fibre length.
    OptimalFibreLength,
    /// Pennation angle at optimal fibre length (CEINMS reads it but does not calibrate it).
    PennationAngle,
    /// Tendon slack length.
    TendonSlackLength,
    /// Maximum contraction velocity.
    MaxContractionVelocity,
    /// Maximum isometric force (CEINMS reads it but does not calibrate it).
    MaxIsometricForce,
    /// Strength coefficient.
    StrengthCoefficient,
    /// Electromechanical delay (CEINMS reads it but does not calibrate it).
    EmDelay,
    /// Damping.
    Damping,
    /// `percentageChange` (CEINMS reads it but does not calibrate it).
    PercentageChange,
}

impl ParameterKind {
    /// Every kind, in CEINMS's order.
    pub const ALL: [ParameterKind; 12] = [
        ParameterKind::C1,
        ParameterKind::C2,
        ParameterKind::ShapeFactor,
        ParameterKind::OptimalFibreLength,
        ParameterKind::PennationAngle,
        ParameterKind::TendonSlackLength,
        ParameterKind::MaxContractionVelocity,
        ParameterKind::MaxIsometricForce,
        ParameterKind::StrengthCoefficient,
        ParameterKind::EmDelay,
        ParameterKind::Damping,
        ParameterKind::PercentageChange,
    ];

    /// CEINMS's name of the parameter.
    pub fn name(self) -> &'static str {
        match self {
            ParameterKind::C1 => "c1",
            ParameterKind::C2 => "c2",
            ParameterKind::ShapeFactor => "shapeFactor",
            ParameterKind::OptimalFibreLength => "optimalFibreLength",
            ParameterKind::PennationAngle => "pennationAngle",
            ParameterKind::TendonSlackLength => "tendonSlackLength",
            ParameterKind::MaxContractionVelocity => "maxContractionVelocity",
            ParameterKind::MaxIsometricForce => "maxIsometricForce",
            ParameterKind::StrengthCoefficient => "strengthCoefficient",
            ParameterKind::EmDelay => "emDelay",
            ParameterKind::Damping => "damping",
            ParameterKind::PercentageChange => "percentageChange",
        }
    }

    /// The kind named `name` (without regard to case, as CEINMS compares).
    pub fn from_name(name: &str) -> Option<ParameterKind> {
        Self::ALL
            .into_iter()
            .find(|k| k.name().eq_ignore_ascii_case(name))
    }

    /// True for the kinds CEINMS's `ParametersInterpreter` actually changes in the subject
    /// (the others it accepts and ignores).
    pub fn is_calibrated_by_ceinms(self) -> bool {
        !matches!(
            self,
            ParameterKind::PennationAngle
                | ParameterKind::MaxIsometricForce
                | ParameterKind::EmDelay
                | ParameterKind::PercentageChange
        )
    }
}

/// How a parameter is shared among MTUs.
#[derive(Debug, Clone, PartialEq)]
pub enum CeinmsAssignment {
    /// One value per MTU spanning a calibrated DOF.
    Single,
    /// One value for every MTU spanning a calibrated DOF.
    Global,
    /// One value per group of MTUs.
    Groups(Vec<Vec<String>>),
}

/// The range of a parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CeinmsRange {
    /// `[lower, upper]` in the parameter's units.
    Absolute(f64, f64),
    /// `[lower, upper]` times the subject's value.
    RelativeToSubjectValue(f64, f64),
}

impl CeinmsRange {
    /// The bounds for a subject value `initial`.
    pub fn bounds(self, initial: f64) -> (f64, f64) {
        match self {
            CeinmsRange::Absolute(l, u) => (l, u),
            CeinmsRange::RelativeToSubjectValue(l, u) => {
                let (a, b) = (initial * l, initial * u);
                (a.min(b), a.max(b))
            }
        }
    }
}

/// One calibrated parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct CeinmsParameter {
    /// Which parameter.
    pub kind: ParameterKind,
    /// How it is shared.
    pub assignment: CeinmsAssignment,
    /// Its range.
    pub range: CeinmsRange,
}

/// The objective of a calibration step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CeinmsObjective {
    /// `minimizeTorqueError`: Σ over DOFs of (SSE / variance of the external torque + the
    /// summed MTU penalties), divided by the number of frames, summed over trials.
    MinimizeTorqueError,
}

/// One calibration step.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationStep {
    /// The DOFs whose torques are fitted.
    pub dofs: Vec<String>,
    /// The objective.
    pub objective: CeinmsObjective,
    /// The parameter set.
    pub parameters: Vec<CeinmsParameter>,
}

/// CEINMS's simulated-annealing settings (Goffe, Ferrier & Rogers 1994).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnnealingSettings {
    /// `noEpsilon`: temperatures over which the best value must change by less than
    /// `epsilon` to stop.
    pub no_epsilon: u32,
    /// `rt`: temperature reduction factor.
    pub rt: f64,
    /// `T`: initial temperature.
    pub t: f64,
    /// `NS`: cycles between step-length adjustments.
    pub ns: u32,
    /// `NT`: step-length adjustments between temperature reductions.
    pub nt: u32,
    /// `epsilon`: convergence tolerance.
    pub epsilon: f64,
    /// `maxNoEval`: evaluation budget (checked after each temperature).
    pub max_no_eval: u64,
}

/// A calibration file.
#[derive(Debug, Clone, PartialEq)]
pub struct CeinmsCalibration {
    /// The annealing settings.
    pub annealing: AnnealingSettings,
    /// Open loop or hybrid.
    pub model_type: ModelType,
    /// The tendon model.
    pub tendon: CeinmsTendon,
    /// The activation model.
    pub activation: ActivationModel,
    /// The steps, in order.
    pub steps: Vec<CalibrationStep>,
    /// The trials (`inputData` files), resolved from the calibration file's folder.
    pub trials: Vec<PathBuf>,
}

/// Reads a calibration file; trial paths are resolved from its folder.
pub fn read_calibration(path: impl AsRef<Path>) -> Result<CeinmsCalibration> {
    let path = path.as_ref();
    let base = path.parent().unwrap_or(Path::new("")).to_path_buf();
    read_xml_file(path, |root| calibration_from_xml(root, &base))
}

/// Parses the text of a calibration file; trial paths are resolved from `base`.
pub fn parse_calibration(
    text: &str,
    path: impl AsRef<Path>,
    base: &Path,
) -> Result<CeinmsCalibration> {
    parse_xml(text, path.as_ref(), |root| calibration_from_xml(root, base))
}

fn calibration_from_xml(root: Element<'_, '_>, base: &Path) -> Result<CeinmsCalibration> {
    if root.tag() != "calibration" {
        return Err(root.error(format!(
            "a calibration file starts with <calibration>, not <{}>",
            root.tag()
        )));
    }
    root.only(&["algorithm", "NMSmodel", "calibrationSteps", "trialSet"])?;
    let sa = root
        .required("algorithm")?
        .choice(&["simulatedAnnealing"])?;
    let count = |tag: &str| -> Result<u64> {
        let e = sa.required(tag)?;
        let v = e.number()?;
        if v >= 1.0 && v.fract() == 0.0 {
            Ok(v as u64)
        } else {
            Err(e.error(format!(
                "<{tag}> must be a positive whole number, found {v}"
            )))
        }
    };
    let annealing = AnnealingSettings {
        no_epsilon: count("noEpsilon")? as u32,
        rt: sa.number_of("rt")?,
        t: sa.number_of("T")?,
        ns: count("NS")? as u32,
        nt: count("NT")? as u32,
        epsilon: sa.number_of("epsilon")?,
        max_no_eval: count("maxNoEval")?,
    };
    let (model_type, tendon, activation) = nms_model_from_xml(root.required("NMSmodel")?)?;
    let mut steps = Vec::new();
    for step in root.required("calibrationSteps")?.all("step") {
        step.only(&["dofs", "objectiveFunction", "parameterSet"])?;
        step.required("objectiveFunction")?
            .choice(&["minimizeTorqueError"])?;
        let mut parameters = Vec::new();
        for p in step.required("parameterSet")?.all("parameter") {
            let name_el = p.required("name")?;
            let name = name_el.token()?;
            let kind = ParameterKind::from_name(&name)
                .ok_or_else(|| name_el.error(format!("'{name}' is not a CEINMS parameter")))?;
            let assignment_el = p
                .child_any(&["single", "global", "muscleGroups"])
                .ok_or_else(|| {
                    p.error(format!(
                        "parameter '{name}' has none of <single/>, <global/>, <muscleGroups>"
                    ))
                })?;
            let assignment = match assignment_el.tag() {
                "single" => CeinmsAssignment::Single,
                "global" => CeinmsAssignment::Global,
                _ => CeinmsAssignment::Groups(
                    assignment_el.all("muscles").map(|m| m.tokens()).collect(),
                ),
            };
            let range_el = p
                .child_any(&["absolute", "relativeToSubjectValue"])
                .ok_or_else(|| {
                    p.error(format!(
                        "parameter '{name}' has neither <absolute> nor <relativeToSubjectValue>"
                    ))
                })?;
            let limits_el = range_el.required("range")?;
            let limits = limits_el.numbers()?;
            let [lower, upper] = limits.as_slice() else {
                return Err(limits_el.error(format!(
                    "<range> of '{name}' must hold two numbers, found {}",
                    limits.len()
                )));
            };
            if lower > upper {
                return Err(limits_el.error(format!(
                    "<range> of '{name}': lower limit {lower} is above upper limit {upper}"
                )));
            }
            let range = if range_el.tag() == "absolute" {
                CeinmsRange::Absolute(*lower, *upper)
            } else {
                CeinmsRange::RelativeToSubjectValue(*lower, *upper)
            };
            parameters.push(CeinmsParameter {
                kind,
                assignment,
                range,
            });
        }
        steps.push(CalibrationStep {
            dofs: step.required("dofs")?.tokens(),
            objective: CeinmsObjective::MinimizeTorqueError,
            parameters,
        });
    }
    let trials = root
        .required("trialSet")?
        .tokens()
        .into_iter()
        .map(|t| base.join(t))
        .collect();
    Ok(CeinmsCalibration {
        annealing,
        model_type,
        tendon,
        activation,
        steps,
        trials,
    })
}

/// The text of a calibration file; it reads back as `calibration` (trial paths as given).
pub fn format_calibration(c: &CeinmsCalibration) -> String {
    let mut w = XmlWriter::new();
    w.open("calibration", &[]);
    w.open("algorithm", &[]);
    w.open("simulatedAnnealing", &[]);
    let a = &c.annealing;
    w.number("noEpsilon", f64::from(a.no_epsilon));
    w.number("rt", a.rt);
    w.number("T", a.t);
    w.number("NS", f64::from(a.ns));
    w.number("NT", f64::from(a.nt));
    w.number("epsilon", a.epsilon);
    w.leaf("maxNoEval", &[], &a.max_no_eval.to_string());
    w.close();
    w.close();
    write_nms_model(&mut w, &c.model_type, c.tendon, c.activation);
    w.open("calibrationSteps", &[]);
    for s in &c.steps {
        w.open("step", &[]);
        w.leaf("dofs", &[], &s.dofs.join(" "));
        w.open("objectiveFunction", &[]);
        w.leaf("minimizeTorqueError", &[], "");
        w.close();
        w.open("parameterSet", &[]);
        for p in &s.parameters {
            w.open("parameter", &[]);
            w.leaf("name", &[], p.kind.name());
            match &p.assignment {
                CeinmsAssignment::Single => w.leaf("single", &[], ""),
                CeinmsAssignment::Global => w.leaf("global", &[], ""),
                CeinmsAssignment::Groups(groups) => {
                    w.open("muscleGroups", &[]);
                    for g in groups {
                        w.leaf("muscles", &[], &g.join(" "));
                    }
                    w.close();
                }
            }
            let (tag, l, u) = match p.range {
                CeinmsRange::Absolute(l, u) => ("absolute", l, u),
                CeinmsRange::RelativeToSubjectValue(l, u) => ("relativeToSubjectValue", l, u),
            };
            w.open(tag, &[]);
            w.numbers("range", &[l, u]);
            w.close();
            w.close();
        }
        w.close();
        w.close();
    }
    w.close();
    let trials: Vec<String> = c
        .trials
        .iter()
        .map(|t| t.to_string_lossy().into_owned())
        .collect();
    w.leaf("trialSet", &[], &trials.join(" "));
    w.finish()
}

/// `ceinmsSetup.xml`: the files of an open-loop run, resolved from the setup file's folder.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSetup {
    /// `subjectFile`.
    pub subject: PathBuf,
    /// `inputDataFile`.
    pub input_data: PathBuf,
    /// `executionFile`.
    pub execution: PathBuf,
    /// `excitationGeneratorFile`.
    pub excitation_generator: PathBuf,
    /// `outputDirectory`, when given.
    pub output_directory: Option<PathBuf>,
}

/// `ceinmsCalibrationSetup.xml`: the files of a calibration, resolved from its folder.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationSetup {
    /// `subjectFile`: the uncalibrated subject.
    pub subject: PathBuf,
    /// `excitationGeneratorFile` (also spelt `emgGeneratorFile`).
    pub excitation_generator: PathBuf,
    /// `calibrationFile`.
    pub calibration: PathBuf,
    /// `outputSubjectFile`: where the calibrated subject goes.
    pub output_subject: PathBuf,
}

/// Reads `ceinmsSetup.xml`.
pub fn read_run_setup(path: impl AsRef<Path>) -> Result<RunSetup> {
    let path = path.as_ref();
    let base = path.parent().unwrap_or(Path::new("")).to_path_buf();
    read_xml_file(path, |root| {
        root.only(&[
            "subjectFile",
            "inputDataFile",
            "executionFile",
            "excitationGeneratorFile",
            "outputDirectory",
        ])?;
        let file = |tag: &str| -> Result<PathBuf> { Ok(base.join(root.required(tag)?.token()?)) };
        Ok(RunSetup {
            subject: file("subjectFile")?,
            input_data: file("inputDataFile")?,
            execution: file("executionFile")?,
            excitation_generator: file("excitationGeneratorFile")?,
            output_directory: root
                .child("outputDirectory")
                .map(|e| e.token().map(|t| base.join(t)))
                .transpose()?,
        })
    })
}

/// Reads `ceinmsCalibrationSetup.xml`.
pub fn read_calibration_setup(path: impl AsRef<Path>) -> Result<CalibrationSetup> {
    let path = path.as_ref();
    let base = path.parent().unwrap_or(Path::new("")).to_path_buf();
    read_xml_file(path, |root| {
        root.only(&[
            "subjectFile",
            "excitationGeneratorFile",
            "emgGeneratorFile",
            "calibrationFile",
            "outputSubjectFile",
        ])?;
        let file = |e: Element<'_, '_>| -> Result<PathBuf> { Ok(base.join(e.token()?)) };
        Ok(CalibrationSetup {
            subject: file(root.required("subjectFile")?)?,
            excitation_generator: file(
                root.required_any(&["excitationGeneratorFile", "emgGeneratorFile"])?,
            )?,
            calibration: file(root.required("calibrationFile")?)?,
            output_subject: file(root.required("outputSubjectFile")?)?,
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = r#"<calibration>
  <algorithm><simulatedAnnealing><noEpsilon>4</noEpsilon><rt>0.1</rt><T>20</T><NS>10</NS>
    <NT>2</NT><epsilon>1.E-3</epsilon><maxNoEval>20000</maxNoEval></simulatedAnnealing></algorithm>
  <NMSmodel><type><openLoop/></type><tendon><stiff/></tendon><activation><exponential/></activation></NMSmodel>
  <calibrationSteps><step><dofs>knee_angle_r</dofs><objectiveFunction><minimizeTorqueError/></objectiveFunction>
    <parameterSet>
      <parameter><name>C1</name><single/><absolute><range>-0.95 -0.05</range></absolute></parameter>
      <parameter><name>strengthCoefficient</name><muscleGroups><muscles>vas_med_r vas_lat_r</muscles>
        <muscles>rect_fem_r</muscles></muscleGroups><absolute><range>0.5 2</range></absolute></parameter>
      <parameter><name>tendonSlackLength</name><single/><relativeToSubjectValue><range>0.95 1.05</range></relativeToSubjectValue></parameter>
    </parameterSet></step></calibrationSteps>
  <trialSet>trials/walk.xml</trialSet>
</calibration>"#;

    #[test]
    fn read_and_round_trip() {
        let c = parse_calibration(TEXT, "c.xml", Path::new("/cal")).unwrap();
        assert_eq!(c.annealing.ns, 10);
        assert_eq!(c.annealing.epsilon, 1e-3);
        assert_eq!(c.trials, vec![PathBuf::from("/cal/trials/walk.xml")]);
        let p = &c.steps[0].parameters;
        assert_eq!(p[0].kind, ParameterKind::C1);
        assert!(matches!(&p[1].assignment, CeinmsAssignment::Groups(g) if g.len() == 2));
        assert_eq!(p[2].range.bounds(0.2), (0.19, 0.21000000000000002));
        let again = parse_calibration(&format_calibration(&c), "c.xml", Path::new("/x")).unwrap();
        assert_eq!(again, c);
    }

    #[test]
    fn unknown_parameter_is_located() {
        let bad = TEXT.replace("<name>C1</name>", "<name>c3</name>");
        let err = parse_calibration(&bad, "c.xml", Path::new(""))
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("c.xml:7:18:") && err.contains("'c3'"),
            "{err}"
        );
    }
}
