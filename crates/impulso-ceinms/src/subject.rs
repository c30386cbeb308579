//! Subject files: CEINMS 0.9's `subject.xml` (`subject.xsd`) and CEINMS-RT's `NMSmodel.xsd`
//! dialect, read into one [`CeinmsSubject`] and written back in the dialect it came from.
//!
//! | | CEINMS 0.9 | CEINMS-RT |
//! |---|---|---|
//! | defaults | `<mtuDefault>`: `emDelay`, `percentageChange`, `damping`, up to four `<curve>` | `<muscleDefault>`: `percentageChange`, `damping`, `<Curve>` (no tendon curve, no delay) |
//! | MTUs | `<mtuSet><mtu>`: `name`, `emDelay`?, `c1`, `c2`, `shapeFactor`, `optimalFibreLength`, `pennationAngle` (radians, or `unit="deg"`), `tendonSlackLength`, `maxContractionVelocity`?, `maxIsometricForce`, `strengthCoefficient` | `<muscles><muscle>`: `name`, `C1`, `C2`, `shapeFactor`, `optimalFiberLength`, `pennationAngle` (**degrees**), `tendonSlackLength`, `maxIsometricForce`, `strengthCoefficient` |
//! | DOFs | `<dofSet><dof>`: `name`, `mtuNameSet` | `<DoFs><DoF>`: `name`, `muscleSequence` |
//! | other | `<calibrationInfo>` (uncalibrated: subject id; calibrated: start file and steps) | `<Channels><Channel>`: EMG channel → MTUs |
//!
//! Angles are radians in [`CeinmsMtu::pennation_angle`] whatever the file holds.

use std::collections::HashSet;
use std::path::Path;

use crate::error::{CeinmsError, Result};
use crate::xml::{Element, XmlWriter, parse_xml, read_xml_file};

/// Which program's subject format a file is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Dialect {
    /// CEINMS 0.9 (`<mtuDefault>`, `<mtuSet>`, `<dofSet>`, `<calibrationInfo>`).
    #[default]
    Ceinms,
    /// CEINMS-RT (`<muscleDefault>`, `<muscles>`, `<DoFs>`, `<Channels>`; pennation in degrees).
    CeinmsRt,
}

/// A curve of the subject: points through which CEINMS draws its spline.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Which of CEINMS's four curves it is.
    pub name: CurveName,
    /// Abscissae, strictly increasing.
    pub x: Vec<f64>,
    /// Ordinates, as many as abscissae.
    pub y: Vec<f64>,
}

/// CEINMS's four curves, under the names its files give them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurveName {
    /// `activeForceLength`.
    ActiveForceLength,
    /// `passiveForceLength`.
    PassiveForceLength,
    /// `forceVelocity`.
    ForceVelocity,
    /// `tendonForceStrain`.
    TendonForceStrain,
}

impl CurveName {
    /// The four, in CEINMS's order.
    pub const ALL: [CurveName; 4] = [
        CurveName::ActiveForceLength,
        CurveName::PassiveForceLength,
        CurveName::ForceVelocity,
        CurveName::TendonForceStrain,
    ];

    /// The name in CEINMS's files.
    pub fn as_str(self) -> &'static str {
        match self {
            CurveName::ActiveForceLength => "activeForceLength",
            CurveName::PassiveForceLength => "passiveForceLength",
            CurveName::ForceVelocity => "forceVelocity",
            CurveName::TendonForceStrain => "tendonForceStrain",
        }
    }

    /// The curve a file names `name`, if CEINMS has one of that name.
    pub fn from_file(name: &str) -> Option<CurveName> {
        CurveName::ALL.into_iter().find(|c| c.as_str() == name)
    }
}

/// What every MTU shares (`<mtuDefault>` / `<muscleDefault>`).
#[derive(Debug, Clone, PartialEq)]
pub struct MtuDefaults {
    /// Global electromechanical delay, s (CEINMS 0.9 only; CEINMS-RT sets it elsewhere).
    pub em_delay: Option<f64>,
    /// `percentageChange`: the activation-dependent optimal-fibre-length factor γ.
    pub percentage_change: f64,
    /// Damping δ of the fibre (multiplies the normalised velocity).
    pub damping: f64,
    /// The curves the file gives (CEINMS's defaults stand for the others).
    pub curves: Vec<Curve>,
}

impl MtuDefaults {
    /// The curve `name`, when the file gives it.
    pub fn curve(&self, name: CurveName) -> Option<&Curve> {
        self.curves.iter().find(|c| c.name == name)
    }
}

/// One MTU of the subject, as the file gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct CeinmsMtu {
    /// The MTU's name (OpenSim's, e.g. `soleus_r`).
    pub name: String,
    /// Its own electromechanical delay, s, when the file gives one (CEINMS 0.9 reads it but
    /// runs with the global delay of `<mtuDefault>`).
    pub em_delay: Option<f64>,
    /// Activation filter coefficient C1.
    pub c1: f64,
    /// Activation filter coefficient C2.
    pub c2: f64,
    /// Activation shape factor A.
    pub shape_factor: f64,
    /// Optimal fibre length, m.
    pub optimal_fibre_length: f64,
    /// Pennation angle at optimal fibre length, radians.
    pub pennation_angle: f64,
    /// Tendon slack length, m.
    pub tendon_slack_length: f64,
    /// Maximum contraction velocity, optimal fibre lengths per second (CEINMS 0.9's default
    /// and CEINMS-RT's fixed value: 10).
    pub max_contraction_velocity: Option<f64>,
    /// Maximum isometric force, N.
    pub max_isometric_force: f64,
    /// Strength coefficient (multiplies the maximum isometric force).
    pub strength_coefficient: f64,
}

/// CEINMS's maximum contraction velocity when the subject gives none, `l_opt`/s.
pub const DEFAULT_MAX_CONTRACTION_VELOCITY: f64 = 10.0;

impl CeinmsMtu {
    /// The maximum contraction velocity, CEINMS's default when the file gives none.
    pub fn max_contraction_velocity(&self) -> f64 {
        self.max_contraction_velocity
            .unwrap_or(DEFAULT_MAX_CONTRACTION_VELOCITY)
    }
}

/// A degree of freedom and the MTUs spanning it, in the file's order (the order of the torque
/// sum and of the moment-arm columns CEINMS uses).
#[derive(Debug, Clone, PartialEq)]
pub struct CeinmsDof {
    /// The DOF's name (OpenSim's coordinate, e.g. `knee_angle_r`).
    pub name: String,
    /// The MTUs acting on it.
    pub mtus: Vec<String>,
}

/// Where a subject comes from (`<calibrationInfo>`, CEINMS 0.9).
#[derive(Debug, Clone, PartialEq)]
pub enum CalibrationInfo {
    /// A subject not calibrated yet.
    Uncalibrated {
        /// `subjectID`.
        subject_id: String,
        /// `additionalInfo`.
        additional_info: String,
    },
    /// A subject written by a calibration.
    Calibrated {
        /// `startSubjectFile`: the uncalibrated subject the calibration started from.
        start_subject_file: String,
        /// `calibrationSequence`: the calibration steps that produced it.
        calibration_sequence: Vec<String>,
    },
}

/// An EMG channel of a CEINMS-RT subject and the MTUs it drives.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// The channel's name.
    pub name: String,
    /// The MTUs it drives.
    pub mtus: Vec<String>,
}

/// A CEINMS subject file.
#[derive(Debug, Clone, PartialEq)]
pub struct CeinmsSubject {
    /// The dialect it was read from (and is written in).
    pub dialect: Dialect,
    /// What the MTUs share.
    pub defaults: MtuDefaults,
    /// The MTUs, in the file's order (CEINMS's order of every per-MTU output).
    pub mtus: Vec<CeinmsMtu>,
    /// The DOFs, in the file's order.
    pub dofs: Vec<CeinmsDof>,
    /// `<calibrationInfo>` (CEINMS 0.9; `None` for CEINMS-RT).
    pub calibration_info: Option<CalibrationInfo>,
    /// EMG channels (CEINMS-RT only).
    pub channels: Vec<Channel>,
}

impl CeinmsSubject {
    /// The MTU named `name`.
    pub fn mtu(&self, name: &str) -> Option<&CeinmsMtu> {
        self.mtus.iter().find(|m| m.name == name)
    }

    /// The index of the MTU named `name`.
    pub fn mtu_index(&self, name: &str) -> Option<usize> {
        self.mtus.iter().position(|m| m.name == name)
    }

    /// The MTU names, in order.
    pub fn mtu_names(&self) -> Vec<&str> {
        self.mtus.iter().map(|m| m.name.as_str()).collect()
    }

    /// The DOF names, in order.
    pub fn dof_names(&self) -> Vec<&str> {
        self.dofs.iter().map(|d| d.name.as_str()).collect()
    }

    /// The global electromechanical delay, s (0 when the file gives none, as CEINMS-RT's).
    pub fn em_delay(&self) -> f64 {
        self.defaults.em_delay.unwrap_or(0.0)
    }

    /// The subject restricted to the MTUs that span at least one DOF, in the file's order.
    /// This is what CEINMS-RT builds from its subject file (its `createMuscles` skips every
    /// other muscle); CEINMS 0.9 keeps them all.
    pub fn spanning_only(&self) -> CeinmsSubject {
        let used: HashSet<&str> = self
            .dofs
            .iter()
            .flat_map(|d| d.mtus.iter().map(String::as_str))
            .collect();
        CeinmsSubject {
            mtus: self
                .mtus
                .iter()
                .filter(|m| used.contains(m.name.as_str()))
                .cloned()
                .collect(),
            ..self.clone()
        }
    }
}

/// Reads a subject file in either dialect (told apart by the first element under
/// `<subject>`: `<mtuDefault>` or `<muscleDefault>`).
///
/// Checked on reading, with the line of the element at fault: every required field present
/// and finite; lengths, forces and the strength coefficient positive; curves with as many
/// `x` as `y` points, `x` strictly increasing; MTU names unique; every MTU of a DOF defined.
pub fn read_subject(path: impl AsRef<Path>) -> Result<CeinmsSubject> {
    read_xml_file(path.as_ref(), subject_from_xml)
}

/// Parses the text of a subject file; `path` is used in messages only.
pub fn parse_subject(text: &str, path: impl AsRef<Path>) -> Result<CeinmsSubject> {
    parse_xml(text, path.as_ref(), subject_from_xml)
}

fn subject_from_xml(root: Element<'_, '_>) -> Result<CeinmsSubject> {
    if root.tag() != "subject" {
        return Err(root.error(format!(
            "a subject file starts with <subject>, not <{}>",
            root.tag()
        )));
    }
    let subject = if root.child("muscleDefault").is_some() {
        read_rt(root)?
    } else {
        read_ceinms(root)?
    };
    Ok(subject)
}

/// CEINMS 0.9's element names of an MTU, in `subject.xsd`'s order.
const MTU_TAGS: [&str; 11] = [
    "name",
    "emDelay",
    "c1",
    "c2",
    "shapeFactor",
    "optimalFibreLength",
    "pennationAngle",
    "tendonSlackLength",
    "maxContractionVelocity",
    "maxIsometricForce",
    "strengthCoefficient",
];

fn read_ceinms(root: Element<'_, '_>) -> Result<CeinmsSubject> {
    root.only(&["mtuDefault", "mtuSet", "dofSet", "calibrationInfo"])?;
    let default = root.required("mtuDefault")?;
    default.only(&["emDelay", "percentageChange", "damping", "curve"])?;
    let defaults = MtuDefaults {
        em_delay: Some(non_negative(default.required("emDelay")?)?),
        percentage_change: default.number_of("percentageChange")?,
        damping: default.number_of("damping")?,
        curves: read_curves(default, "curve")?,
    };
    let mut mtus = Vec::new();
    for mtu in root.required("mtuSet")?.all("mtu") {
        mtu.only(&MTU_TAGS)?;
        let angle = mtu.required("pennationAngle")?;
        let pennation = match angle.attribute("unit") {
            None | Some("rad") => angle.number()?,
            Some("deg") => angle.number()?.to_radians(),
            Some(other) => {
                return Err(angle.error(format!(
                    "pennationAngle unit '{other}' is neither 'rad' nor 'deg'"
                )));
            }
        };
        mtus.push(CeinmsMtu {
            name: mtu.required("name")?.token()?,
            em_delay: mtu.child("emDelay").map(non_negative).transpose()?,
            c1: mtu.number_of("c1")?,
            c2: mtu.number_of("c2")?,
            shape_factor: mtu.number_of("shapeFactor")?,
            optimal_fibre_length: positive(mtu.required("optimalFibreLength")?)?,
            pennation_angle: pennation,
            tendon_slack_length: positive(mtu.required("tendonSlackLength")?)?,
            max_contraction_velocity: mtu
                .child("maxContractionVelocity")
                .map(positive)
                .transpose()?,
            max_isometric_force: positive(mtu.required("maxIsometricForce")?)?,
            strength_coefficient: positive(mtu.required("strengthCoefficient")?)?,
        });
    }
    check_unique_mtus(root.required("mtuSet")?, "mtu", &mtus)?;
    let dof_set = root.required("dofSet")?;
    let dofs = read_dofs(dof_set, "dof", "mtuNameSet", &mtus)?;
    let calibration_info = root
        .child("calibrationInfo")
        .map(read_calibration_info)
        .transpose()?;
    Ok(CeinmsSubject {
        dialect: Dialect::Ceinms,
        defaults,
        mtus,
        dofs,
        calibration_info,
        channels: Vec::new(),
    })
}

fn read_rt(root: Element<'_, '_>) -> Result<CeinmsSubject> {
    let default = root.required("muscleDefault")?;
    let defaults = MtuDefaults {
        em_delay: default.child("emDelay").map(non_negative).transpose()?,
        percentage_change: default.number_of("percentageChange")?,
        damping: default.number_of("damping")?,
        curves: read_curves(default, "Curve")?,
    };
    let muscles = root.required("muscles")?;
    let mut mtus = Vec::new();
    for muscle in muscles.all("muscle") {
        mtus.push(CeinmsMtu {
            name: muscle.required("name")?.token()?,
            em_delay: None,
            c1: muscle.number_of("C1")?,
            c2: muscle.number_of("C2")?,
            shape_factor: muscle.number_of("shapeFactor")?,
            optimal_fibre_length: positive(muscle.required("optimalFiberLength")?)?,
            pennation_angle: muscle.number_of("pennationAngle")?.to_radians(),
            tendon_slack_length: positive(muscle.required("tendonSlackLength")?)?,
            max_contraction_velocity: None,
            max_isometric_force: positive(muscle.required("maxIsometricForce")?)?,
            strength_coefficient: positive(muscle.required("strengthCoefficient")?)?,
        });
    }
    check_unique_mtus(muscles, "muscle", &mtus)?;
    let dofs = read_dofs(root.required("DoFs")?, "DoF", "muscleSequence", &mtus)?;
    let channels = match root.child("Channels") {
        Some(channels) => read_dofs(channels, "Channel", "muscleSequence", &mtus)?
            .into_iter()
            .map(|d| Channel {
                name: d.name,
                mtus: d.mtus,
            })
            .collect(),
        None => Vec::new(),
    };
    Ok(CeinmsSubject {
        dialect: Dialect::CeinmsRt,
        defaults,
        mtus,
        dofs,
        calibration_info: None,
        channels,
    })
}

fn positive(e: Element<'_, '_>) -> Result<f64> {
    let v = e.number()?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(e.error(format!("<{}> must be positive, found {v}", e.tag())))
    }
}

fn non_negative(e: Element<'_, '_>) -> Result<f64> {
    let v = e.number()?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(e.error(format!("<{}> must not be negative, found {v}", e.tag())))
    }
}

fn read_curves(default: Element<'_, '_>, tag: &'static str) -> Result<Vec<Curve>> {
    let mut curves: Vec<Curve> = Vec::new();
    for c in default.all(tag) {
        let name_el = c.required("name")?;
        let token = name_el.token()?;
        let Some(name) = CurveName::from_file(&token) else {
            let known = CurveName::ALL.map(CurveName::as_str).join(", ");
            return Err(name_el.error(format!("unknown curve '{token}' (CEINMS has {known})")));
        };
        if curves.iter().any(|k| k.name == name) {
            return Err(name_el.error(format!("curve '{token}' is given twice")));
        }
        let x_el = c.required("xPoints")?;
        let x = x_el.numbers()?;
        let y = c.required("yPoints")?.numbers()?;
        if x.len() != y.len() || x.len() < 2 {
            return Err(x_el.error(format!(
                "curve '{token}' has {} x and {} y points (they must match, at least 2)",
                x.len(),
                y.len()
            )));
        }
        if let Some(i) = x.windows(2).position(|w| w[1] <= w[0]) {
            return Err(x_el.error(format!(
                "curve '{token}': x points must increase, but point {} ({}) is not above point {} ({})",
                i + 2,
                x[i + 1],
                i + 1,
                x[i]
            )));
        }
        curves.push(Curve { name, x, y });
    }
    Ok(curves)
}

/// MTU names are unique: the second definition of a name is the error, at its line.
fn check_unique_mtus(set: Element<'_, '_>, tag: &'static str, mtus: &[CeinmsMtu]) -> Result<()> {
    let mut seen = HashSet::new();
    for (m, element) in mtus.iter().zip(set.all(tag)) {
        if !seen.insert(m.name.as_str()) {
            return Err(element.error(format!(
                "MTU '{}' is defined twice (MTU names must be unique)",
                m.name
            )));
        }
    }
    Ok(())
}

fn read_dofs(
    set: Element<'_, '_>,
    item: &'static str,
    list: &str,
    mtus: &[CeinmsMtu],
) -> Result<Vec<CeinmsDof>> {
    let mut dofs: Vec<CeinmsDof> = Vec::new();
    for d in set.all(item) {
        let name_el = d.required("name")?;
        let name = name_el.token()?;
        if dofs.iter().any(|k| k.name == name) {
            return Err(name_el.error(format!("{item} '{name}' is given twice")));
        }
        let list_el = d.required(list)?;
        let names = list_el.tokens();
        for m in &names {
            if !mtus.iter().any(|k| &k.name == m) {
                return Err(list_el.error(format!(
                    "{item} '{name}' names MTU '{m}', which the subject does not define"
                )));
            }
        }
        dofs.push(CeinmsDof { name, mtus: names });
    }
    Ok(dofs)
}

fn read_calibration_info(info: Element<'_, '_>) -> Result<CalibrationInfo> {
    let choice = info.choice(&["uncalibrated", "calibrated"])?;
    Ok(if choice.tag() == "uncalibrated" {
        CalibrationInfo::Uncalibrated {
            subject_id: choice.required("subjectID")?.text().to_string(),
            additional_info: choice
                .child("additionalInfo")
                .map(|e| e.text().to_string())
                .unwrap_or_default(),
        }
    } else {
        CalibrationInfo::Calibrated {
            start_subject_file: choice.required("startSubjectFile")?.text().to_string(),
            calibration_sequence: choice.required("calibrationSequence")?.tokens(),
        }
    })
}

/// The text of `subject` in its dialect. Numbers are written so that they read back exactly:
/// [`read_subject`] of the written file gives back `subject`.
pub fn format_subject(subject: &CeinmsSubject) -> String {
    match subject.dialect {
        Dialect::Ceinms => format_ceinms(subject),
        Dialect::CeinmsRt => format_rt(subject),
    }
}

/// Writes `subject` atomically (see [`impulso_io::atomic_write`]).
pub fn write_subject(path: impl AsRef<Path>, subject: &CeinmsSubject) -> Result<()> {
    impulso_io::atomic_write(path.as_ref(), format_subject(subject).as_bytes())
        .map_err(CeinmsError::from)
}

fn write_curves(w: &mut XmlWriter, tag: &'static str, curves: &[Curve]) {
    for c in curves {
        w.open(tag, &[]);
        w.leaf("name", &[], c.name.as_str());
        w.numbers("xPoints", &c.x);
        w.numbers("yPoints", &c.y);
        w.close();
    }
}

fn format_ceinms(s: &CeinmsSubject) -> String {
    let mut w = XmlWriter::new();
    w.open("subject", &[]);
    w.open("mtuDefault", &[]);
    w.number("emDelay", s.em_delay());
    w.number("percentageChange", s.defaults.percentage_change);
    w.number("damping", s.defaults.damping);
    write_curves(&mut w, "curve", &s.defaults.curves);
    w.close();
    w.open("mtuSet", &[]);
    for m in &s.mtus {
        w.open("mtu", &[]);
        w.leaf("name", &[], &m.name);
        if let Some(d) = m.em_delay {
            w.number("emDelay", d);
        }
        w.number("c1", m.c1);
        w.number("c2", m.c2);
        w.number("shapeFactor", m.shape_factor);
        w.number("optimalFibreLength", m.optimal_fibre_length);
        w.number("pennationAngle", m.pennation_angle);
        w.number("tendonSlackLength", m.tendon_slack_length);
        if let Some(v) = m.max_contraction_velocity {
            w.number("maxContractionVelocity", v);
        }
        w.number("maxIsometricForce", m.max_isometric_force);
        w.number("strengthCoefficient", m.strength_coefficient);
        w.close();
    }
    w.close();
    w.open("dofSet", &[]);
    for d in &s.dofs {
        w.open("dof", &[]);
        w.leaf("name", &[], &d.name);
        w.leaf("mtuNameSet", &[], &d.mtus.join(" "));
        w.close();
    }
    w.close();
    let info = s
        .calibration_info
        .clone()
        .unwrap_or(CalibrationInfo::Uncalibrated {
            subject_id: String::new(),
            additional_info: String::new(),
        });
    w.open("calibrationInfo", &[]);
    match info {
        CalibrationInfo::Uncalibrated {
            subject_id,
            additional_info,
        } => {
            w.open("uncalibrated", &[]);
            w.leaf("subjectID", &[], &subject_id);
            w.leaf("additionalInfo", &[], &additional_info);
        }
        CalibrationInfo::Calibrated {
            start_subject_file,
            calibration_sequence,
        } => {
            w.open("calibrated", &[]);
            w.leaf("startSubjectFile", &[], &start_subject_file);
            w.leaf("calibrationSequence", &[], &calibration_sequence.join(" "));
        }
    }
    w.finish()
}

fn format_rt(s: &CeinmsSubject) -> String {
    let mut w = XmlWriter::new();
    w.open("subject", &[]);
    w.open("muscleDefault", &[]);
    if let Some(d) = s.defaults.em_delay {
        w.number("emDelay", d);
    }
    w.number("percentageChange", s.defaults.percentage_change);
    w.number("damping", s.defaults.damping);
    write_curves(&mut w, "Curve", &s.defaults.curves);
    w.close();
    w.open("muscles", &[]);
    for m in &s.mtus {
        w.open("muscle", &[]);
        w.leaf("name", &[], &m.name);
        w.number("C1", m.c1);
        w.number("C2", m.c2);
        w.number("shapeFactor", m.shape_factor);
        w.number("optimalFiberLength", m.optimal_fibre_length);
        w.number("pennationAngle", degrees_reading_back_as(m.pennation_angle));
        w.number("tendonSlackLength", m.tendon_slack_length);
        w.number("maxIsometricForce", m.max_isometric_force);
        w.number("strengthCoefficient", m.strength_coefficient);
        w.close();
    }
    w.close();
    let lists =
        |w: &mut XmlWriter, set: &'static str, item: &'static str, rows: Vec<(&str, &[String])>| {
            w.open(set, &[]);
            for (name, mtus) in rows {
                w.open(item, &[]);
                w.leaf("name", &[], name);
                w.leaf("muscleSequence", &[], &mtus.join(" "));
                w.close();
            }
            w.close();
        };
    lists(
        &mut w,
        "DoFs",
        "DoF",
        s.dofs
            .iter()
            .map(|d| (d.name.as_str(), d.mtus.as_slice()))
            .collect(),
    );
    if !s.channels.is_empty() {
        lists(
            &mut w,
            "Channels",
            "Channel",
            s.channels
                .iter()
                .map(|c| (c.name.as_str(), c.mtus.as_slice()))
                .collect(),
        );
    }
    w.finish()
}

/// An angle in degrees whose conversion to radians gives back exactly `radians` (the plain
/// `to_degrees` can miss by one unit in the last place).
fn degrees_reading_back_as(radians: f64) -> f64 {
    let first = radians.to_degrees();
    let mut candidate = first;
    for step in 0..8 {
        if candidate.to_radians() == radians {
            return candidate;
        }
        // Walk outwards by units in the last place: +1, −1, +2, −2, …
        let k = (step / 2 + 1) as u64;
        let bits = first.to_bits();
        let moved = if step % 2 == 0 { bits + k } else { bits - k };
        candidate = f64::from_bits(moved);
    }
    first
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"<subject>
  <mtuDefault>
    <emDelay>0.01</emDelay><percentageChange>0.15</percentageChange><damping>0.1</damping>
  </mtuDefault>
  <mtuSet>
    <mtu><name>soleus_r</name><c1>-0.5</c1><c2>-0.5</c2><shapeFactor>-0.5</shapeFactor>
      <optimalFibreLength>0.05</optimalFibreLength><pennationAngle unit="deg">25</pennationAngle>
      <tendonSlackLength>0.25</tendonSlackLength><maxIsometricForce>3549</maxIsometricForce>
      <strengthCoefficient>1</strengthCoefficient></mtu>
  </mtuSet>
  <dofSet><dof><name>ankle_angle_r</name><mtuNameSet>soleus_r</mtuNameSet></dof></dofSet>
  <calibrationInfo><uncalibrated><subjectID>s</subjectID><additionalInfo/></uncalibrated></calibrationInfo>
</subject>"#;

    #[test]
    fn degrees_and_defaults() {
        let s = parse_subject(MINIMAL, "s.xml").unwrap();
        assert_eq!(s.mtus[0].pennation_angle, 25f64.to_radians());
        assert_eq!(s.mtus[0].max_contraction_velocity(), 10.0);
        assert_eq!(s.em_delay(), 0.01);
        let again = parse_subject(&format_subject(&s), "again.xml").unwrap();
        assert_eq!(again, s);
    }

    #[test]
    fn errors_name_the_element() {
        let bad = MINIMAL.replace("<mtuNameSet>soleus_r", "<mtuNameSet>soleus_l");
        let err = parse_subject(&bad, "s.xml").unwrap_err().to_string();
        assert!(
            err.starts_with("s.xml:11:") && err.contains("'soleus_l'"),
            "{err}"
        );
        let bad = MINIMAL.replace("<optimalFibreLength>0.05", "<optimalFibreLength>-0.05");
        let err = parse_subject(&bad, "s.xml").unwrap_err().to_string();
        assert!(
            err.contains("s.xml:7:7:") && err.contains("must be positive"),
            "{err}"
        );
        let bad = MINIMAL.replace("<c2>", "<C2>").replace("</c2>", "</C2>");
        let err = parse_subject(&bad, "s.xml").unwrap_err().to_string();
        assert!(err.contains("unexpected <C2> in <mtu>"), "{err}");
    }

    proptest::proptest! {
        /// Any parameter values survive writing and reading, in both dialects (a CEINMS-RT
        /// pennation angle goes through degrees and back: it is one read from degrees, as
        /// every CEINMS-RT angle is; not every radian value is the image of a degree value).
        #[test]
        fn any_subject_round_trips(
            c in -0.99f64..-0.01,
            lengths in (1e-3f64..1.0, 1e-3f64..1.0),
            pennation_degrees in 0.0f64..85.0,
            force in 1.0f64..1e4,
            strength in 0.1f64..3.0,
            rt in proptest::bool::ANY,
        ) {
            let mut s = parse_subject(MINIMAL, "s.xml").unwrap();
            let m = &mut s.mtus[0];
            m.c1 = c;
            m.c2 = c / 3.0;
            m.optimal_fibre_length = lengths.0;
            m.tendon_slack_length = lengths.1;
            m.pennation_angle = pennation_degrees.to_radians();
            m.max_isometric_force = force;
            m.strength_coefficient = strength;
            if rt {
                s.dialect = Dialect::CeinmsRt;
                s.calibration_info = None;
                s.defaults.em_delay = None;
                m.em_delay = None;
                m.max_contraction_velocity = None;
            }
            let again = parse_subject(&format_subject(&s), "again.xml").unwrap();
            proptest::prop_assert_eq!(again, s);
        }
    }

    #[test]
    fn degrees_written_read_back_exactly() {
        for deg in [7.99999999086, 19.0000001215, 0.0, 25.0, 1e-3, 89.999] {
            let rad = f64::to_radians(deg);
            assert_eq!(degrees_reading_back_as(rad).to_radians(), rad);
        }
    }
}
