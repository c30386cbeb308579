//! [`Subject`]: everything the model knows about one person, as JSON a person can read and
//! edit, validated on load.

use serde::{Deserialize, Serialize};

use impulso_activation::{ActivationParameters, ActivationShape};
use impulso_core::ids::{DofSet, Identity, MtuSet, gait2392};
use impulso_hill::{MtuParameters, TendonModel};
use impulso_kinematics::MtuKinematics;

use crate::curves::SubjectCurves;
use crate::error::MtuPart;
use crate::geometry::{PATH_SCALE_RANGE, PathScale, scale_paths};
use crate::groups::StrengthGroup;
use crate::json::to_readable_json;
use crate::{ModelError, Result};

/// The `format` field of a subject file.
pub const SUBJECT_FORMAT: &str = "impulso-subject";
/// The `version` field of a subject file this build writes and reads.
pub const SUBJECT_VERSION: u32 = 1;

/// One musculotendon unit of a subject: its `impulso-hill` parameters, the DOFs it spans and
/// its `impulso-activation` parameters. SI units: newtons, metres, radians, seconds.
///
/// It dereferences to its [`MtuParameters`], so `mtu.name`, `mtu.tendon_slack_length`,
/// `mtu.strength` read (and set) them directly. The parameters' `optimal_length_change` is the
/// subject's `γ`: [`Subject::hill_parameters`] sets it from
/// [`Subject::optimal_fiber_length_change`], and reading a file fills it in.
#[derive(Debug, Clone, PartialEq)]
pub struct SubjectMtu {
    /// `F_max`, `l_opt`, `l_ts`, `φ0`, `v_max` (optimal fibre lengths per second), the damping
    /// `δ` on the normalised fibre velocity (0 = the paper's Eq. 4) and the strength
    /// coefficient `s`; `name` is the OpenSim name, e.g. `soleus_r`.
    pub parameters: MtuParameters,
    /// Short (paper) name, e.g. `sol`; the name itself when left empty.
    pub short_name: String,
    /// The DOFs of the subject this MTU exerts a moment about (it spans them), by name.
    pub dofs: Vec<String>,
    /// Excitation-to-activation parameters.
    pub activation: ActivationParameters,
}

impl std::ops::Deref for SubjectMtu {
    type Target = MtuParameters;

    fn deref(&self) -> &MtuParameters {
        &self.parameters
    }
}

impl std::ops::DerefMut for SubjectMtu {
    fn deref_mut(&mut self) -> &mut MtuParameters {
        &mut self.parameters
    }
}

/// One MTU as a subject file writes it: the parameters' fields inline, `γ` left to the
/// subject.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct MtuEntry {
    name: String,
    #[serde(default)]
    short_name: String,
    dofs: Vec<String>,
    max_isometric_force: f64,
    optimal_fiber_length: f64,
    tendon_slack_length: f64,
    pennation_angle_at_optimal: f64,
    max_contraction_velocity: f64,
    damping: f64,
    strength: f64,
    activation: ActivationParameters,
}

impl MtuEntry {
    fn new(mtu: &SubjectMtu) -> Self {
        // Every field named: a new parameter must be given its place in the file.
        let MtuParameters {
            name,
            max_isometric_force,
            optimal_fiber_length,
            tendon_slack_length,
            pennation_angle_at_optimal,
            max_contraction_velocity,
            damping,
            strength,
            optimal_length_change: _,
        } = &mtu.parameters;
        MtuEntry {
            name: name.clone(),
            short_name: mtu.short_name.clone(),
            dofs: mtu.dofs.clone(),
            max_isometric_force: *max_isometric_force,
            optimal_fiber_length: *optimal_fiber_length,
            tendon_slack_length: *tendon_slack_length,
            pennation_angle_at_optimal: *pennation_angle_at_optimal,
            max_contraction_velocity: *max_contraction_velocity,
            damping: *damping,
            strength: *strength,
            activation: mtu.activation,
        }
    }

    /// The MTU, with the subject's `γ`.
    fn into_mtu(self, optimal_fiber_length_change: f64) -> SubjectMtu {
        SubjectMtu {
            parameters: MtuParameters::new(
                self.name,
                self.max_isometric_force,
                self.optimal_fiber_length,
                self.tendon_slack_length,
                self.pennation_angle_at_optimal,
            )
            .with_max_contraction_velocity(self.max_contraction_velocity)
            .with_damping(self.damping)
            .with_strength(self.strength)
            .with_optimal_length_change(optimal_fiber_length_change),
            short_name: self.short_name,
            dofs: self.dofs,
            activation: self.activation,
        }
    }
}

impl SubjectMtu {
    /// An MTU with the four parameters every model gives, spanning `dofs`, and the defaults
    /// for the rest: `v_max = 10 l_opt/s`, damping 0.1 (CEINMS), strength 1, `γ = 0.15`,
    /// CEINMS's uncalibrated activation. Set the other fields directly.
    pub fn new(
        name: impl Into<String>,
        dofs: Vec<String>,
        max_isometric_force: f64,
        optimal_fiber_length: f64,
        tendon_slack_length: f64,
        pennation_angle_at_optimal: f64,
    ) -> Self {
        SubjectMtu {
            parameters: MtuParameters::new(
                name,
                max_isometric_force,
                optimal_fiber_length,
                tendon_slack_length,
                pennation_angle_at_optimal,
            )
            .with_damping(0.1),
            short_name: String::new(),
            dofs,
            activation: ActivationParameters::CEINMS_DEFAULT,
        }
    }

    /// The `impulso-hill` parameters, with the subject's `γ`.
    pub fn hill_parameters(&self, optimal_fiber_length_change: f64) -> MtuParameters {
        self.parameters
            .clone()
            .with_optimal_length_change(optimal_fiber_length_change)
    }

    /// The `impulso-activation` parameters.
    pub fn activation_parameters(&self) -> ActivationParameters {
        self.activation
    }

    /// The MTU's identity (name, short name; gait2392's aliases when it is one of its MTUs).
    pub fn identity(&self) -> Identity {
        let short = if self.short_name.is_empty() {
            &self.name
        } else {
            &self.short_name
        };
        Identity::with_short_name(self.name.clone(), short.clone())
    }
}

/// A subject: its DOFs, MTUs with their parameters, strength groups, the global settings of
/// the model and (optionally) its MTU kinematics.
///
/// Plain data with public fields: edit it, then [`Subject::validate`] (done by
/// [`Subject::from_json`] and by `Model::new`). Without `kinematics`, trials must give the
/// MTU geometry themselves (`TrialGeometry::prescribed`).
#[derive(Debug, Clone)]
pub struct Subject {
    /// A name for reports.
    pub name: String,
    /// The DOFs whose moments the model computes, in output order (OpenSim coordinate
    /// names).
    pub dofs: Vec<String>,
    /// The MTUs, in output order.
    pub mtus: Vec<SubjectMtu>,
    /// MTUs sharing a strength coefficient in calibration.
    pub strength_groups: Vec<StrengthGroup>,
    /// The electromechanical delay `d`, s (global; 0.01 in the paper and CEINMS).
    pub electromechanical_delay: f64,
    /// Rigid or elastic-equilibrium tendons.
    pub tendon: TendonModel,
    /// `γ` of the activation-dependent optimal fibre length `l_opt (1 + γ (1 − a))`
    /// (0.15; CEINMS `percentageChange`).
    pub optimal_fiber_length_change: f64,
    /// The force curves (CEINMS's default points unless given).
    pub curves: SubjectCurves,
    /// MTU lengths and moment arms as B-splines of the joint angles (`impulso-kinematics`).
    pub kinematics: Option<MtuKinematics>,
    /// The MTUs whose path is personalised (issue 20): the factor their length spline in
    /// `kinematics` was scaled by, relative to the model's own geometry. The splines in
    /// `kinematics` are already scaled ([`Subject::set_path_scales`] keeps both in step); this
    /// records by how much. Empty for a subject on the model's own geometry.
    pub path_scales: Vec<PathScale>,
}

/// The subject as written: the kinematics inline, as `impulso-kinematics` writes them.
#[derive(Serialize)]
struct SubjectFile<'a> {
    format: &'static str,
    version: u32,
    name: &'a str,
    dofs: &'a [String],
    electromechanical_delay: f64,
    tendon: TendonModel,
    optimal_fiber_length_change: f64,
    strength_groups: &'a [StrengthGroup],
    mtus: Vec<MtuEntry>,
    curves: &'a SubjectCurves,
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    path_scales: &'a [PathScale],
    #[serde(skip_serializing_if = "Option::is_none")]
    kinematics: Option<&'a MtuKinematics>,
}

/// The subject as read, before each MTU and the kinematics are parsed with context.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSubject {
    #[serde(default)]
    format: Option<String>,
    #[serde(default)]
    version: Option<u32>,
    name: String,
    dofs: Vec<String>,
    electromechanical_delay: f64,
    tendon: TendonModel,
    optimal_fiber_length_change: f64,
    #[serde(default)]
    strength_groups: Vec<StrengthGroup>,
    mtus: Vec<serde_json::Value>,
    #[serde(default)]
    curves: SubjectCurves,
    #[serde(default)]
    path_scales: Vec<PathScale>,
    #[serde(default)]
    kinematics: Option<serde_json::Value>,
}

impl TryFrom<RawSubject> for Subject {
    type Error = ModelError;

    fn try_from(raw: RawSubject) -> Result<Self> {
        if let Some(f) = &raw.format
            && f != SUBJECT_FORMAT
        {
            return Err(ModelError::SubjectFile {
                field: "format",
                reason: format!("'{f}': expected '{SUBJECT_FORMAT}'"),
            });
        }
        if let Some(v) = raw.version
            && v != SUBJECT_VERSION
        {
            return Err(ModelError::SubjectFile {
                field: "version",
                reason: format!("{v}: this build reads version {SUBJECT_VERSION}"),
            });
        }
        let mtus = raw
            .mtus
            .into_iter()
            .enumerate()
            .map(|(i, value)| {
                let name = value
                    .get("name")
                    .and_then(|n| n.as_str())
                    .map_or_else(|| format!("MTU #{}", i + 1), |n| format!("MTU '{n}'"));
                serde_json::from_value::<MtuEntry>(value)
                    .map(|e| e.into_mtu(raw.optimal_fiber_length_change))
                    .map_err(|e| ModelError::json(name, e))
            })
            .collect::<Result<Vec<_>>>()?;
        // Read by `impulso-kinematics`' serde, which validates the splines.
        let kinematics = raw
            .kinematics
            .map(|k| {
                MtuKinematics::deserialize(k).map_err(|e| ModelError::SubjectFile {
                    field: "kinematics",
                    reason: e.to_string(),
                })
            })
            .transpose()?;
        let subject = Subject {
            name: raw.name,
            dofs: raw.dofs,
            mtus,
            strength_groups: raw.strength_groups,
            electromechanical_delay: raw.electromechanical_delay,
            tendon: raw.tendon,
            optimal_fiber_length_change: raw.optimal_fiber_length_change,
            curves: raw.curves,
            kinematics,
            path_scales: raw.path_scales,
        };
        subject.validate()?;
        Ok(subject)
    }
}

impl Serialize for Subject {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        SubjectFile {
            format: SUBJECT_FORMAT,
            version: SUBJECT_VERSION,
            name: &self.name,
            dofs: &self.dofs,
            electromechanical_delay: self.electromechanical_delay,
            tendon: self.tendon,
            optimal_fiber_length_change: self.optimal_fiber_length_change,
            strength_groups: &self.strength_groups,
            mtus: self.mtus.iter().map(MtuEntry::new).collect(),
            curves: &self.curves,
            path_scales: &self.path_scales,
            kinematics: self.kinematics.as_ref(),
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for Subject {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        use serde::de::Error as _;
        let raw = RawSubject::deserialize(d)?;
        Subject::try_from(raw).map_err(D::Error::custom)
    }
}

fn duplicates<'a>(names: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let mut seen = std::collections::HashSet::new();
    names.into_iter().find(|n| !seen.insert(*n))
}

impl Subject {
    /// A subject with these DOFs and MTUs and the defaults for the rest: no strength group,
    /// 10 ms delay, elastic-equilibrium tendons, `γ = 0.15`, CEINMS's curves, no kinematics
    /// (prescribed geometry). Set the other fields directly, then [`Subject::validate`].
    pub fn new(name: impl Into<String>, dofs: Vec<String>, mtus: Vec<SubjectMtu>) -> Self {
        Subject {
            name: name.into(),
            dofs,
            mtus,
            strength_groups: Vec::new(),
            electromechanical_delay: 0.01,
            tendon: TendonModel::ElasticEquilibrium,
            optimal_fiber_length_change: 0.15,
            curves: SubjectCurves::default(),
            kinematics: None,
            path_scales: Vec::new(),
        }
    }

    /// The path scale of MTU `m` relative to the model's own geometry (1 when not listed in
    /// [`Subject::path_scales`]).
    ///
    /// # Panics
    ///
    /// If `m` is not below `mtus.len()`.
    pub fn path_scale(&self, m: usize) -> f64 {
        let mtu = &self.mtus[m];
        self.path_scales
            .iter()
            .find(|p| p.mtu == mtu.name || (!mtu.short_name.is_empty() && p.mtu == mtu.short_name))
            .map_or(1.0, |p| p.scale)
    }

    /// Personalises the paths: MTU `m`'s length spline becomes `scales[m]` times the model's
    /// own (one factor per MTU, 1 for the model's geometry), by scaling its B-spline
    /// coefficients by `scales[m] / path_scale(m)`; [`Subject::path_scales`] then lists the
    /// MTUs whose scale is not 1. Needs kinematics (an error names the MTU otherwise) and
    /// scales in [`PATH_SCALE_RANGE`]. MTUs whose scale does not change are left bit for bit.
    pub fn set_path_scales(&mut self, scales: &[f64]) -> Result<()> {
        crate::error::check_len("path scales", self.mtus.len(), scales.len())?;
        let mut factors = Vec::new();
        for (m, &k) in scales.iter().enumerate() {
            check_path_scale(&self.mtus[m].name, k)?;
            let old = self.path_scale(m);
            if k.to_bits() == old.to_bits() {
                continue;
            }
            let kinematics = self.kinematics.as_ref().ok_or_else(|| {
                ModelError::mtu(
                    &self.mtus[m].name,
                    MtuPart::Kinematics,
                    format!(
                        "path scale {k}: the subject has no kinematics (its geometry is \
                         prescribed), so its path cannot be personalised"
                    ),
                )
            })?;
            let km = kinematics_mtu(kinematics, &self.mtus[m]).ok_or_else(|| {
                ModelError::mtu(
                    &self.mtus[m].name,
                    MtuPart::Kinematics,
                    "no spline for this MTU in the kinematics",
                )
            })?;
            factors.push((km, k / old));
        }
        if factors.is_empty() {
            return Ok(());
        }
        if let Some(k) = &self.kinematics {
            self.kinematics = Some(scale_paths(k, &factors)?);
        }
        self.path_scales = self
            .mtus
            .iter()
            .zip(scales)
            .filter(|(_, k)| **k != 1.0)
            .map(|(m, &scale)| PathScale {
                mtu: m.name.clone(),
                scale,
            })
            .collect();
        Ok(())
    }

    /// Reads a subject file (JSON), then validates it. Errors name the field, and the MTU or
    /// DOF concerned; JSON syntax errors give the line and column.
    pub fn from_json(text: &str) -> Result<Subject> {
        let raw: RawSubject =
            serde_json::from_str(text).map_err(|e| ModelError::json("subject file", e))?;
        Subject::try_from(raw)
    }

    /// The subject as readable JSON: one field per line, short lists on one line, the spline
    /// coefficients wrapped; numbers read back exactly.
    pub fn to_json(&self) -> Result<String> {
        to_readable_json(self, "subject")
    }

    /// The MTUs as an identity set (output order).
    pub fn mtu_set(&self) -> Result<MtuSet> {
        Ok(MtuSet::new(
            self.mtus.iter().map(SubjectMtu::identity).collect(),
        )?)
    }

    /// The DOFs as an identity set (output order); gait2392's DOFs answer to their paper
    /// names and aliases too (`KneeFE`, `knee`).
    pub fn dof_set(&self) -> Result<DofSet> {
        let known = gait2392::dofs();
        Ok(DofSet::new(
            self.dofs
                .iter()
                .map(|d| known.find(d).cloned().unwrap_or_else(|| Identity::new(d)))
                .collect(),
        )?)
    }

    /// Index of the MTU called `name` (any of its names).
    pub fn mtu_index(&self, name: &str) -> Option<usize> {
        self.mtus
            .iter()
            .position(|m| m.name == name || (!m.short_name.is_empty() && m.short_name == name))
    }

    /// Index of the DOF called `name`.
    pub fn dof_index(&self, name: &str) -> Option<usize> {
        self.dofs.iter().position(|d| d == name)
    }

    /// Every (MTU, DOF) pair with a moment arm: MTU after MTU, each MTU's DOFs in the order of
    /// its `dofs` list (indices into [`Subject::mtus`] and [`Subject::dofs`]).
    pub fn moment_arm_pairs(&self) -> Vec<(usize, usize)> {
        self.mtus
            .iter()
            .enumerate()
            .flat_map(|(m, mtu)| {
                mtu.dofs
                    .iter()
                    .filter_map(move |d| self.dof_index(d).map(|d| (m, d)))
            })
            .collect()
    }

    /// The `impulso-hill` parameters of MTU `m`, with the subject's `γ`.
    ///
    /// # Panics
    ///
    /// If `m` is not below `mtus.len()` ([`Subject::mtu_index`] finds it by name).
    pub fn hill_parameters(&self, m: usize) -> MtuParameters {
        self.mtus[m].hill_parameters(self.optimal_fiber_length_change)
    }

    /// The group of MTU `m`, if it is in one.
    ///
    /// # Panics
    ///
    /// If `m` is not below `mtus.len()`.
    pub fn strength_group_of(&self, m: usize) -> Option<&StrengthGroup> {
        let mtu = &self.mtus[m];
        self.strength_groups.iter().find(|g| {
            g.mtus
                .iter()
                .any(|x| *x == mtu.name || (!mtu.short_name.is_empty() && *x == mtu.short_name))
        })
    }

    /// Checks everything a model needs, in this order: DOFs; MTUs (names, DOFs, every Hill and
    /// activation parameter in its range); strength groups (known MTUs, at most one group
    /// per MTU, equal strengths inside a group); the delay; the curves; the kinematics (a
    /// spline for every MTU, over exactly the subject DOFs it spans). The first problem is
    /// returned, naming the field, the MTU and the DOF. The shape factors are checked for the
    /// exponential non-linearity, `(−3, 0]`.
    pub fn validate(&self) -> Result<()> {
        self.validate_for(ActivationShape::Exponential)
    }

    /// [`Subject::validate`] with the shape factors checked for the non-linearity `shape`
    /// (the piecewise one takes `(0, 0.12]`).
    pub fn validate_for(&self, shape: ActivationShape) -> Result<()> {
        if self.dofs.is_empty() {
            return Err(ModelError::subject_field("dofs", "no DOF is given"));
        }
        if let Some(d) = duplicates(self.dofs.iter().map(String::as_str)) {
            return Err(ModelError::subject_field(
                "dofs",
                format!("DOF '{d}' is listed twice"),
            ));
        }
        if self.mtus.is_empty() {
            return Err(ModelError::subject_field("mtus", "no MTU is given"));
        }
        let names = self.mtus.iter().flat_map(|m| {
            std::iter::once(m.name.as_str()).chain(
                (!m.short_name.is_empty() && m.short_name != m.name)
                    .then_some(m.short_name.as_str()),
            )
        });
        if let Some(n) = duplicates(names) {
            return Err(ModelError::subject_field(
                "mtus",
                format!("the name '{n}' is used by two MTUs"),
            ));
        }
        for m in &self.mtus {
            self.validate_mtu(m, shape)?;
        }
        self.validate_groups()?;
        let d = self.electromechanical_delay;
        if !(d.is_finite() && (0.0..=1.0).contains(&d)) {
            return Err(ModelError::subject_field(
                "electromechanical_delay",
                format!("{d} s: must be in [0, 1] s (the paper and CEINMS use 0.01)"),
            ));
        }
        self.curves
            .validate(self.mtus.iter().map(|m| m.name.as_str()))?;
        if let Some(k) = &self.kinematics {
            self.validate_kinematics(k)?;
        }
        self.validate_path_scales()
    }

    fn validate_path_scales(&self) -> Result<()> {
        let mut seen = Vec::new();
        for p in &self.path_scales {
            let field = |reason: String| ModelError::subject_field("path_scales", reason);
            let m = self
                .mtu_index(&p.mtu)
                .ok_or_else(|| field(format!("MTU '{}' is not an MTU of the subject", p.mtu)))?;
            if seen.contains(&m) {
                return Err(field(format!("MTU '{}' is listed twice", p.mtu)));
            }
            seen.push(m);
            check_path_scale(&p.mtu, p.scale)?;
            if self.kinematics.is_none() {
                return Err(ModelError::mtu(
                    &p.mtu,
                    MtuPart::Kinematics,
                    format!(
                        "path scale {}: the subject has no kinematics (its geometry is \
                         prescribed), so its path cannot be personalised",
                        p.scale
                    ),
                ));
            }
        }
        Ok(())
    }

    fn validate_mtu(&self, m: &SubjectMtu, shape: ActivationShape) -> Result<()> {
        let invalid = |reason: String| ModelError::mtu(&m.name, MtuPart::Field("dofs"), reason);
        if m.name.is_empty() {
            return Err(ModelError::mtu(
                "",
                MtuPart::Field("name"),
                "its 'name' is empty",
            ));
        }
        if m.dofs.is_empty() {
            return Err(invalid(
                "spans no DOF: list the DOFs of the subject it exerts a moment about".into(),
            ));
        }
        for d in &m.dofs {
            if self.dof_index(d).is_none() {
                return Err(invalid(format!(
                    "unknown DOF '{d}' (the subject's DOFs: {})",
                    self.dofs.join(", ")
                )));
            }
        }
        if let Some(d) = duplicates(m.dofs.iter().map(String::as_str)) {
            return Err(invalid(format!("DOF '{d}' is listed twice")));
        }
        let parameters = m.hill_parameters(self.optimal_fiber_length_change);
        parameters.validate()?;
        parameters.check_plausible()?;
        m.activation_parameters().validate_with(&m.name, shape)?;
        Ok(())
    }

    fn validate_groups(&self) -> Result<()> {
        let mut owner: Vec<Option<&str>> = vec![None; self.mtus.len()];
        for g in &self.strength_groups {
            let invalid = |reason: String| ModelError::strength_group(&g.name, reason);
            if g.mtus.is_empty() {
                return Err(invalid("has no MTU".into()));
            }
            let mut strength: Option<(f64, &str)> = None;
            for name in &g.mtus {
                let m = self
                    .mtu_index(name)
                    .ok_or_else(|| invalid(format!("unknown MTU '{name}'")))?;
                if let Some(other) = owner[m] {
                    return Err(invalid(format!(
                        "MTU '{name}' is already in strength group '{other}'"
                    )));
                }
                owner[m] = Some(&g.name);
                let s = self.mtus[m].strength;
                match strength {
                    Some((first, who)) if first != s => {
                        return Err(invalid(format!(
                            "its MTUs share one strength coefficient, but '{who}' has {first} \
                             and '{name}' has {s}"
                        )));
                    }
                    None => strength = Some((s, name)),
                    _ => {}
                }
            }
        }
        Ok(())
    }

    fn validate_kinematics(&self, k: &MtuKinematics) -> Result<()> {
        for m in &self.mtus {
            let invalid = |reason: String| ModelError::mtu(&m.name, MtuPart::Kinematics, reason);
            let km = kinematics_mtu(k, m)
                .ok_or_else(|| invalid("no spline for this MTU in the kinematics".into()))?;
            let spline_dofs: Vec<&str> = k
                .spline(km)
                .dofs
                .iter()
                .map(|&d| k.dofs()[d].name.as_str())
                .collect();
            for d in &m.dofs {
                if kinematics_dof(k, d).is_none_or(|kd| !k.spline(km).dofs.contains(&kd)) {
                    return Err(invalid(format!(
                        "the MTU spans DOF '{d}' but its spline does not depend on it \
                             (it depends on {})",
                        spline_dofs.join(", ")
                    )));
                }
            }
            for d in &self.dofs {
                let on_spline =
                    kinematics_dof(k, d).is_some_and(|kd| k.spline(km).dofs.contains(&kd));
                if on_spline && !m.dofs.contains(d) {
                    return Err(invalid(format!(
                        "its spline depends on DOF '{d}', a DOF of the subject, but '{d}' is \
                             not in the MTU's 'dofs': its moment would be left out"
                    )));
                }
            }
        }
        Ok(())
    }
}

/// A path scale must be finite and in [`PATH_SCALE_RANGE`].
fn check_path_scale(mtu: &str, k: f64) -> Result<()> {
    let [lo, hi] = PATH_SCALE_RANGE;
    if k.is_finite() && (lo..=hi).contains(&k) {
        Ok(())
    } else {
        Err(ModelError::subject_field(
            "path_scales",
            format!("MTU '{mtu}': path scale {k} must be in [{lo}, {hi}]"),
        ))
    }
}

/// The index in `k` of the subject MTU `m` (by name or short name).
pub(crate) fn kinematics_mtu(k: &MtuKinematics, m: &SubjectMtu) -> Option<usize> {
    k.mtus()
        .index_of(&m.name)
        .or_else(|| (!m.short_name.is_empty()).then(|| k.mtus().index_of(&m.short_name))?)
}

/// The index in `k` of the DOF called `name`.
pub(crate) fn kinematics_dof(k: &MtuKinematics, name: &str) -> Option<usize> {
    k.dofs().index_of(name)
}
