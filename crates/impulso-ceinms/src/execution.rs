//! Execution files (`execution.xsd`): how CEINMS runs the model. Impulso runs what CEINMS
//! runs open loop, offline or online, with exponential or piecewise activation and a stiff or
//! equilibrium-elastic tendon, and the hybrid (EMG-assisted) model online with either tendon;
//! the other choices are read and refused with [`CeinmsError::Unsupported`] when run.

use std::path::{Path, PathBuf};

use crate::error::{CeinmsError, Result};
use crate::xml::{Element, XmlWriter, parse_xml, read_xml_file};

/// CEINMS's tolerance of the elastic-tendon equilibrium when the file gives none: 1e-6 m on
/// the fibre length (`ElasticTendon_BiSec::tolerance_`).
pub const DEFAULT_TENDON_TOLERANCE: f64 = 1e-6;

/// `<NMSmodel><type>`.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelType {
    /// `<openLoop/>`: excitations from the EMG only.
    OpenLoop,
    /// `<hybrid>`: some excitations synthesised, others adjusted, by optimisation per frame.
    Hybrid(HybridSettings),
}

/// `<hybrid>` (`HybridType`): the weights of `MinTorqueTrackEMGs`, the MTUs whose excitations
/// are synthesised and adjusted, and CEINMS's per-frame annealing settings (kept for the
/// round trip; Impulso minimises by Gauss–Newton instead, `impulso_model::FrameSolver`).
#[derive(Debug, Clone, PartialEq)]
pub struct HybridSettings {
    /// `<alpha>`: weight of the squared torque errors.
    pub alpha: f64,
    /// `<beta>`: weight of the sum of squared excitations.
    pub beta: f64,
    /// `<gamma>`: weight of the distance of the adjusted excitations from the EMG.
    pub gamma: f64,
    /// `<synthMTUs>`: MTUs whose excitation is found without EMG.
    pub synthesised: Vec<String>,
    /// `<adjustMTUs>`: MTUs whose EMG is adjusted.
    pub adjusted: Vec<String>,
    /// `<algorithm><simulatedAnnealing>`, in the schema's order: `noEpsilon`, `rt`, `T`,
    /// `NS`, `NT`, `epsilon`, `maxNoEval`.
    pub annealing: [f64; 7],
}

/// The elements of `<simulatedAnnealing>`, in order.
const HYBRID_ANNEALING: [&str; 7] = ["noEpsilon", "rt", "T", "NS", "NT", "epsilon", "maxNoEval"];

/// `<NMSmodel><tendon>`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CeinmsTendon {
    /// `<stiff/>`: rigid tendon.
    Stiff,
    /// `<equilibriumElastic>`: elastic tendon in force equilibrium, solved to `tolerance` m.
    EquilibriumElastic {
        /// Tolerance on the fibre length, m.
        tolerance: f64,
    },
    /// `<integrationElastic>`: elastic tendon integrated in time (read, not run).
    IntegrationElastic {
        /// Tolerance of the integrator.
        tolerance: f64,
    },
}

/// `<NMSmodel><activation>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActivationModel {
    /// `<exponential/>`: the recursive filter and the exponential shape non-linearity.
    Exponential,
    /// `<piecewise/>`: Manal & Buchanan's piecewise shape, logarithmic then linear.
    Piecewise,
}

/// `<online/>` or `<offline/>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// The whole trial is known in advance (fibre velocity from a spline over the trial).
    Offline,
    /// Frames arrive one at a time (fibre velocity from a spline over the last 15 frames).
    Online,
}

/// An execution file.
#[derive(Debug, Clone, PartialEq)]
pub struct Execution {
    /// The file it was read from (for messages), empty when built in code.
    pub path: PathBuf,
    /// Open loop or hybrid.
    pub model_type: ModelType,
    /// The tendon model.
    pub tendon: CeinmsTendon,
    /// The activation model.
    pub activation: ActivationModel,
    /// Offline or online.
    pub mode: Mode,
    /// `elaboratedDoFs`, when given.
    pub elaborated_dofs: Option<Vec<String>>,
}

impl Execution {
    /// Open loop, offline, exponential activation, with `tendon`.
    pub fn open_loop(tendon: CeinmsTendon) -> Self {
        Execution {
            path: PathBuf::new(),
            model_type: ModelType::OpenLoop,
            tendon,
            activation: ActivationModel::Exponential,
            mode: Mode::Offline,
            elaborated_dofs: None,
        }
    }

    /// Fails unless Impulso runs this execution as CEINMS does: open loop, offline or online,
    /// exponential or piecewise activation, stiff or equilibrium-elastic tendon.
    pub fn check_supported(&self) -> Result<()> {
        let refuse = |what: &str, why: &str| {
            Err(CeinmsError::Unsupported {
                path: self.path.clone(),
                what: what.to_string(),
                why: why.to_string(),
            })
        };
        if let ModelType::Hybrid(_) = self.model_type
            && self.mode != Mode::Online
        {
            return refuse(
                "<hybrid> with <offline/>",
                "CEINMS runs the hybrid model online only: use <online/>",
            );
        }
        if let CeinmsTendon::IntegrationElastic { .. } = self.tendon {
            return refuse(
                "<integrationElastic>",
                "use <equilibriumElastic/> (or <stiff/>) for the elastic tendon",
            );
        }
        Ok(())
    }
}

/// Reads an execution file.
pub fn read_execution(path: impl AsRef<Path>) -> Result<Execution> {
    let path = path.as_ref();
    read_xml_file(path, |root| execution_from_xml(root, path))
}

/// Parses the text of an execution file; `path` is used in messages only.
pub fn parse_execution(text: &str, path: impl AsRef<Path>) -> Result<Execution> {
    let path = path.as_ref();
    parse_xml(text, path, |root| execution_from_xml(root, path))
}

/// Reads `<NMSmodel>` (shared by the execution and the calibration files).
pub(crate) fn nms_model_from_xml(
    model: Element<'_, '_>,
) -> Result<(ModelType, CeinmsTendon, ActivationModel)> {
    model.only(&["type", "tendon", "activation"])?;
    let type_el = model.required("type")?.choice(&["openLoop", "hybrid"])?;
    let model_type = match type_el.tag() {
        "openLoop" => ModelType::OpenLoop,
        _ => ModelType::Hybrid(hybrid_from_xml(type_el)?),
    };
    let tendon_el =
        model
            .required("tendon")?
            .choice(&["stiff", "equilibriumElastic", "integrationElastic"])?;
    tendon_el.only(&["tolerance"])?;
    let tolerance = tendon_el.optional_number_of("tolerance")?;
    if let Some(t) = tolerance.filter(|t| *t <= 0.0) {
        return Err(tendon_el.error(format!("<tolerance> must be positive, found {t}")));
    }
    let tolerance = tolerance.unwrap_or(DEFAULT_TENDON_TOLERANCE);
    let tendon = match tendon_el.tag() {
        "stiff" => CeinmsTendon::Stiff,
        "equilibriumElastic" => CeinmsTendon::EquilibriumElastic { tolerance },
        _ => CeinmsTendon::IntegrationElastic { tolerance },
    };
    let activation = match model
        .required("activation")?
        .choice(&["exponential", "piecewise"])?
        .tag()
    {
        "exponential" => ActivationModel::Exponential,
        _ => ActivationModel::Piecewise,
    };
    Ok((model_type, tendon, activation))
}

fn hybrid_from_xml(hybrid: Element<'_, '_>) -> Result<HybridSettings> {
    hybrid.only(&[
        "alpha",
        "beta",
        "gamma",
        "synthMTUs",
        "adjustMTUs",
        "algorithm",
    ])?;
    let mut weights = [0.0; 3];
    for (w, tag) in weights.iter_mut().zip(["alpha", "beta", "gamma"]) {
        *w = hybrid.number_of(tag)?;
        if *w < 0.0 {
            return Err(hybrid
                .required(tag)?
                .error(format!("<{tag}> must be >= 0, found {w}")));
        }
    }
    if weights == [0.0; 3] {
        return Err(hybrid.error("<alpha>, <beta> and <gamma> are all 0"));
    }
    let annealing_el = hybrid
        .required("algorithm")?
        .choice(&["simulatedAnnealing"])?;
    annealing_el.only(&HYBRID_ANNEALING)?;
    let mut annealing = [0.0; 7];
    for (v, tag) in annealing.iter_mut().zip(HYBRID_ANNEALING) {
        *v = annealing_el.number_of(tag)?;
    }
    Ok(HybridSettings {
        alpha: weights[0],
        beta: weights[1],
        gamma: weights[2],
        synthesised: hybrid.required("synthMTUs")?.tokens(),
        adjusted: hybrid.required("adjustMTUs")?.tokens(),
        annealing,
    })
}

fn execution_from_xml(root: Element<'_, '_>, path: &Path) -> Result<Execution> {
    if root.tag() != "execution" {
        return Err(root.error(format!(
            "an execution file starts with <execution>, not <{}>",
            root.tag()
        )));
    }
    root.only(&["NMSmodel", "online", "offline", "elaboratedDoFs", "logging"])?;
    let (model_type, tendon, activation) = nms_model_from_xml(root.required("NMSmodel")?)?;
    let mode = match (root.child("offline"), root.child("online")) {
        (Some(_), None) => Mode::Offline,
        (None, Some(_)) => Mode::Online,
        (Some(_), Some(o)) => return Err(o.error("<online/> and <offline/> are both given")),
        (None, None) => return Err(root.error("<execution> has neither <offline/> nor <online/>")),
    };
    Ok(Execution {
        path: path.to_path_buf(),
        model_type,
        tendon,
        activation,
        mode,
        elaborated_dofs: root.child("elaboratedDoFs").map(|e| e.tokens()),
    })
}

/// Writes `<NMSmodel>` (shared by the execution and the calibration files).
pub(crate) fn write_nms_model(
    w: &mut XmlWriter,
    model_type: &ModelType,
    tendon: CeinmsTendon,
    activation: ActivationModel,
) {
    w.open("NMSmodel", &[]);
    w.open("type", &[]);
    match model_type {
        ModelType::OpenLoop => w.leaf("openLoop", &[], ""),
        ModelType::Hybrid(h) => {
            w.open("hybrid", &[]);
            w.number("alpha", h.alpha);
            w.number("beta", h.beta);
            w.number("gamma", h.gamma);
            w.leaf("synthMTUs", &[], &h.synthesised.join(" "));
            w.leaf("adjustMTUs", &[], &h.adjusted.join(" "));
            w.open("algorithm", &[]);
            w.open("simulatedAnnealing", &[]);
            for (tag, v) in HYBRID_ANNEALING.iter().zip(h.annealing) {
                w.number(tag, v);
            }
            w.close();
            w.close();
            w.close();
        }
    }
    w.close();
    w.open("tendon", &[]);
    let (tag, tolerance) = match tendon {
        CeinmsTendon::Stiff => ("stiff", None),
        CeinmsTendon::EquilibriumElastic { tolerance } => ("equilibriumElastic", Some(tolerance)),
        CeinmsTendon::IntegrationElastic { tolerance } => ("integrationElastic", Some(tolerance)),
    };
    match tolerance {
        Some(t) if t != DEFAULT_TENDON_TOLERANCE => {
            // `open` takes a static tag: the three names above are.
            let tag: &'static str = tag;
            w.open(tag, &[]);
            w.number("tolerance", t);
            w.close();
        }
        _ => w.leaf(tag, &[], ""),
    }
    w.close();
    w.open("activation", &[]);
    match activation {
        ActivationModel::Exponential => w.leaf("exponential", &[], ""),
        ActivationModel::Piecewise => w.leaf("piecewise", &[], ""),
    }
    w.close();
    w.close();
}

/// The text of an execution file; it reads back as `execution` (except for the path).
pub fn format_execution(execution: &Execution) -> String {
    let mut w = XmlWriter::new();
    w.open("execution", &[]);
    write_nms_model(
        &mut w,
        &execution.model_type,
        execution.tendon,
        execution.activation,
    );
    match execution.mode {
        Mode::Offline => w.leaf("offline", &[], ""),
        Mode::Online => w.leaf("online", &[], ""),
    }
    if let Some(d) = &execution.elaborated_dofs {
        w.leaf("elaboratedDoFs", &[], &d.join(" "));
    }
    w.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tolerance_default_and_round_trip() {
        let text = "<execution><NMSmodel><type><openLoop/></type>\
            <tendon><equilibriumElastic/></tendon><activation><exponential/></activation>\
            </NMSmodel><offline/></execution>";
        let e = parse_execution(text, "x.xml").unwrap();
        assert_eq!(
            e.tendon,
            CeinmsTendon::EquilibriumElastic { tolerance: 1e-6 }
        );
        e.check_supported().unwrap();
        let mut tight = e.clone();
        tight.tendon = CeinmsTendon::EquilibriumElastic { tolerance: 1e-9 };
        let again = parse_execution(&format_execution(&tight), "x.xml").unwrap();
        assert_eq!(again, tight);
    }

    #[test]
    fn unsupported_settings_are_named() {
        let mut e = Execution::open_loop(CeinmsTendon::Stiff);
        e.mode = Mode::Online;
        e.activation = ActivationModel::Piecewise;
        e.check_supported().unwrap();
        e.model_type = ModelType::Hybrid(HybridSettings {
            alpha: 1.0,
            beta: 2.0,
            gamma: 10.0,
            synthesised: vec![],
            adjusted: vec!["soleus_r".into()],
            annealing: [4.0, 0.3, 20.0, 15.0, 5.0, 1e-3, 2e5],
        });
        e.check_supported().unwrap();
        let again = parse_execution(&format_execution(&e), "x.xml").unwrap();
        assert_eq!(again.model_type, e.model_type);
        e.mode = Mode::Offline;
        let err = e.check_supported().unwrap_err().to_string();
        assert!(err.contains("<online/>"), "{err}");
        e.mode = Mode::Online;
        e.tendon = CeinmsTendon::EquilibriumElastic { tolerance: 1e-6 };
        e.check_supported().unwrap();
        e.mode = Mode::Offline;
        let err = e.check_supported().unwrap_err().to_string();
        assert!(err.contains("online only"), "{err}");
        let text = "<execution><NMSmodel><type><hybrid><alpha>1</alpha><beta>-2</beta>\
            <gamma>1</gamma><synthMTUs/><adjustMTUs/><algorithm><simulatedAnnealing>\
            <noEpsilon>4</noEpsilon><rt>0.3</rt><T>20</T><NS>15</NS><NT>5</NT>\
            <epsilon>1e-3</epsilon><maxNoEval>200000</maxNoEval></simulatedAnnealing>\
            </algorithm></hybrid></type><tendon><stiff/></tendon>\
            <activation><exponential/></activation></NMSmodel><online/></execution>";
        let err = parse_execution(text, "x.xml").unwrap_err().to_string();
        assert!(err.contains("<beta> must be >= 0"), "{err}");
        let text = "<execution><NMSmodel><type><closedLoop/></type></NMSmodel></execution>";
        let err = parse_execution(text, "x.xml").unwrap_err().to_string();
        assert!(
            err.contains("<closedLoop> in <type> is not one of"),
            "{err}"
        );
    }
}
